"""Packages whose names are imported on first use (``import skcontact`` stays light)."""

from __future__ import annotations

import importlib
import sys


def lazy_exports(package: str, sources: dict[str, str]):
    """The module-level ``__getattr__`` and ``__dir__`` of a package that imports each of
    its public names from ``sources`` (name -> module, relative to the package) on first
    use, and keeps it.

    Examples
    --------
    >>> import types
    >>> sys.modules["demo_pkg"] = demo = types.ModuleType("demo_pkg")
    >>> demo.__getattr__, demo.__dir__ = lazy_exports("demo_pkg", {"dumps": "json"})
    >>> demo.dumps([1])
    '[1]'
    >>> del sys.modules["demo_pkg"]
    """

    def __getattr__(name: str):
        if name not in sources:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        source = sources[name]
        value = getattr(importlib.import_module(source, package if source.startswith(".")
                                                else None), name)
        setattr(sys.modules[package], name, value)  # import once
        return value

    def __dir__() -> list[str]:
        return sorted({*vars(sys.modules[package]), *sources})

    return __getattr__, __dir__
