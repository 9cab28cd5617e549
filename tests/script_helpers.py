"""Loading a script of ``benchmarks/`` or ``verification/`` as a module in a test."""

from __future__ import annotations

import contextlib
import importlib.util
import sys
from pathlib import Path


@contextlib.contextmanager
def loaded_script(path: Path, name: str):
    """The script at ``path`` executed as module ``name``, its folder on ``sys.path`` (the
    benchmarks import their folder's ``common``) and the module in ``sys.modules``
    (dataclasses look their module up) while the block runs; both undone after it."""
    folder = str(Path(path).parent)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, folder)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop(name, None)
        sys.path.remove(folder)
