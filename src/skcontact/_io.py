"""File plumbing shared by the modules that read and write files."""

from __future__ import annotations

import tokenize
import zipfile
import zlib

#: What numpy and zipfile raise for a damaged ``.npz`` archive or array (MemoryError: a
#: damaged array header announcing an absurd shape; TokenError / SyntaxError: a damaged
#: array header's text; EOFError: an empty file).
NPZ_READ_ERRORS = (
    OSError, ValueError, TypeError, KeyError, EOFError, zipfile.BadZipFile, zlib.error,
    NotImplementedError, RuntimeError, MemoryError, tokenize.TokenError, SyntaxError,
)
