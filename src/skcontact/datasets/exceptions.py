"""The errors of the data sets' files: each names the file at fault and what was expected.

The readers raise them: :class:`RecordingFormatError` the published raw layout
(:mod:`skcontact.datasets.raw`), :class:`ContactSetFileError` contact-set files
(:func:`~skcontact.datasets.read_contact_set`), :class:`RosbagError` ROS bags and labels
files (:mod:`skcontact.datasets.rosbag`, :mod:`skcontact.datasets.labels`). Each is a
:class:`ValueError`; :class:`RosbagNotFoundError` a :class:`FileNotFoundError` too. They
sit below the readers, so that the bag reader, the resampling onto the grid and the labels
reader raise the same classes without importing each other.
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "ContactSetFileError",
    "RecordingFormatError",
    "RosbagError",
    "RosbagNotFoundError",
    "one_line_message",
]


class RecordingFormatError(ValueError):
    """A file of the raw layout is missing or malformed.

    Parameters
    ----------
    path : str or path-like
        The file (or folder) at fault.
    line : int or None
        1-based line number in ``path``, or None where no single line is at fault.
    message : str
        What is wrong and what was expected.

    Examples
    --------
    >>> err = RecordingFormatError("run/all_data.txt", 29, "expected 'q: [', got 'x'")
    >>> print(err)
    run/all_data.txt, line 29: expected 'q: [', got 'x'
    >>> err.line
    29
    """

    def __init__(self, path, line: int | None, message: str):
        self.path = Path(path)
        self.line = line
        self.message = message
        where = str(self.path) if line is None else f"{self.path}, line {line}"
        super().__init__(f"{where}: {message}")

    def __reduce__(self):
        return type(self), (self.path, self.line, self.message)


class ContactSetFileError(ValueError):
    """A contact-set file that :func:`~skcontact.datasets.read_contact_set` cannot read
    (names file and field).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from skcontact.datasets import read_contact_set
    >>> path = Path(tempfile.mkdtemp()) / "broken.npz"
    >>> _ = path.write_bytes(b"not an archive")
    >>> try:
    ...     read_contact_set(path)
    ... except ValueError as error:  # ContactSetFileError is a ValueError
    ...     print(type(error).__name__, "is not a readable contact-set file" in str(error))
    ContactSetFileError True
    """


class RosbagError(ValueError):
    """A bag, one of its topics or a labels file cannot be read as a robot run.

    Parameters
    ----------
    path : str or path-like
        The bag (or labels file) at fault.
    message : str
        What is wrong and what was expected.

    Examples
    --------
    >>> err = RosbagError("run.bag", "no topic '/state'; the bag has: /joint_states")
    >>> print(err)
    run.bag: no topic '/state'; the bag has: /joint_states
    """

    def __init__(self, path, message: str):
        self.path = Path(path)
        self.message = message
        super().__init__(f"{self.path}: {message}")

    def __reduce__(self):
        return type(self), (self.path, self.message)


class RosbagNotFoundError(RosbagError, FileNotFoundError):
    """The bag (or labels file) does not exist; a :class:`FileNotFoundError` too.

    Examples
    --------
    >>> err = RosbagNotFoundError("missing.bag", "no such file or folder")
    >>> isinstance(err, FileNotFoundError), isinstance(err, ValueError)
    (True, True)
    """


def one_line_message(error: BaseException) -> str:
    """An exception's message on one line, or its type's name if it has none.

    Examples
    --------
    >>> one_line_message(ValueError("bad   value")), one_line_message(KeyError())
    ('bad value', 'KeyError')
    """
    return " ".join(str(error).split()) or type(error).__name__
