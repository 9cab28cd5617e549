"""File plumbing shared by the modules that read and write files: atomic writes, the
allow-listed class codec, and what numpy raises for a damaged archive."""

from __future__ import annotations

import contextlib
import importlib
import inspect
import os
import tempfile
import tokenize
import zipfile
import zlib
from pathlib import Path

#: What numpy and zipfile raise for a damaged ``.npz`` archive or array (MemoryError: a
#: damaged array header announcing an absurd shape; TokenError / SyntaxError: a damaged
#: array header's text; EOFError: an empty file).
NPZ_READ_ERRORS = (
    OSError, ValueError, TypeError, KeyError, EOFError, zipfile.BadZipFile, zlib.error,
    NotImplementedError, RuntimeError, MemoryError, tokenize.TokenError, SyntaxError,
)


@contextlib.contextmanager
def atomic_write(path, mode: str = "wb"):
    """Write a file so that it is never half written: a temporary file, then a rename.

    The block writes to a file object opened on a temporary file in the target's folder;
    when the block ends normally the temporary file replaces ``path`` (an atomic rename),
    when it raises (or is interrupted) the temporary file is removed and ``path`` is left
    as it was.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "note.txt"
    >>> with atomic_write(path, "w") as f:
    ...     _ = f.write("hello")
    >>> path.read_text()
    'hello'
    """
    path = Path(path)
    handle, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, mode) as file:
            yield file
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def class_name(cls) -> str:
    """The dotted name a file stores for a class: skcontact's public name where the
    package exports it (``skcontact.GRUClassifier``), else the public package that exports
    it (``skcontact.architectures.ConvTranModule``, not the private module that defines
    it), else module and qualified name.

    Examples
    --------
    >>> from skcontact.windows import ContactWindows
    >>> from skcontact.architectures import ConvTranModule
    >>> class_name(ContactWindows), class_name(zipfile.ZipFile)
    ('skcontact.ContactWindows', 'zipfile.ZipFile')
    >>> class_name(ConvTranModule)
    'skcontact.architectures.ConvTranModule'
    """
    module = cls.__module__
    if module.startswith("skcontact."):
        if getattr(importlib.import_module("skcontact"), cls.__name__, None) is cls:
            return f"skcontact.{cls.__qualname__}"
        parts = module.split(".")
        while len(parts) > 1 and parts[-1].startswith("_"):
            parts.pop()
            package = importlib.import_module(".".join(parts))
            if getattr(package, cls.__name__, None) is cls:
                module = package.__name__
                break
    return f"{module}.{cls.__qualname__}"


def import_class(path, *, packages: tuple[str, ...], bases: tuple[type, ...], error=ValueError):
    """The class a file names, if it lies in ``packages`` and derives from ``bases``.

    Nothing else is imported: a function (``os.system``, a command's ``main``) or a class
    of another kind could act when a file is loaded.

    Parameters
    ----------
    path : str
        Dotted name as :func:`class_name` writes it.
    packages : tuple of str
        Top-level packages the class may come from, e.g. ``("skcontact", "sklearn")``.
    bases : tuple of type
        The class must be a subclass of one of these.
    error : type of Exception, default=ValueError
        Raised, with a message naming ``path``, when the name is refused.

    Examples
    --------
    >>> from sklearn.base import BaseEstimator
    >>> import_class("skcontact.ContactWindows", packages=("skcontact",), bases=(BaseEstimator,))
    <class 'skcontact.windows.ContactWindows'>
    >>> import_class("os.system", packages=("skcontact",), bases=(BaseEstimator,))
    Traceback (most recent call last):
    ...
    ValueError: refusing to import 'os.system': files may name classes of skcontact only
    """
    if not isinstance(path, str) or not path.startswith(tuple(f"{p}." for p in packages)):
        raise error(
            f"refusing to import {path!r}: files may name classes of {', '.join(packages)} only"
        )
    module, _, name = path.rpartition(".")
    try:
        found = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError) as exc:
        raise error(f"cannot import {path!r}: {exc}") from None
    if not (inspect.isclass(found) and issubclass(found, bases)):
        kinds = ", ".join(base.__name__ for base in bases)
        raise error(f"refusing {path!r}: files may name subclasses of {kinds} only")
    return found
