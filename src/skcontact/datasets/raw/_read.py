"""Reading the published raw layout: a recording folder, or a data set root's subset."""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path, PurePath
from typing import Any, NoReturn

import numpy as np

from ..exceptions import RecordingFormatError
from ..recording import N_JOINTS, Recording
from ._layout import (
    ALL_DATA,
    BLOCK_LINES,
    CLOSING_LINE,
    CSV_HEADER,
    FLOAT_LINES,
    IGNORED_FOLDER,
    INT_LINES,
    LABELS,
    META,
    SECONDS_MODULUS,
    SUBSETS,
    TRUE_LABEL,
)

_MAX_INT_DIGITS = 18  # int64 holds every 18-digit number
_CHUNK_BYTES = 32 * 2**20  # read all_data.txt in pieces of about this size

# grammar of a number on a float line: optional spaces, a decimal float, nan or inf
_FLOAT_FIELD = re.compile(
    rb" *[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity) *", re.IGNORECASE
)
_INT_FIELD = re.compile(rb"\d{1,%d}" % _MAX_INT_DIGITS)
# bytes that may appear after the key of a float line (a superset of the grammar's)
_FLOAT_CHARS = b"0123456789.eE+-, ]\nnanNANinfINFtyTY"


def read_recording(folder) -> Recording:
    """Read one recording folder of the published raw layout.

    Parameters
    ----------
    folder : str or path-like
        Folder holding ``all_data.txt``, ``true_label.csv`` and ``meta.json``.

    Returns
    -------
    Recording
        ``label`` from ``contact_type``, ``motion`` from ``motion_filename`` without its
        extension (None when null or absent), ``setup`` from ``meta.json``'s ``setup`` key
        when given, otherwise the folder's name, ``source`` the folder path and ``meta`` the
        whole parsed ``meta.json``.

    Raises
    ------
    RecordingFormatError
        If a file is missing or malformed; the error names the file and the line.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from skcontact.datasets import write_recording
    >>> t = 100 + np.arange(4) * 0.005
    >>> z = np.zeros((4, 7))
    >>> rec = Recording(time=t, tau_J=z + 1.5, tau_J_d=z, q=z, q_d=z, dq=z, dq_d=z,
    ...                 tau_ext=z, sensor_time=np.array([100.007]), label="pvc",
    ...                 motion="a2", setup="setup1")
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     back = read_recording(write_recording(rec, f"{tmp}/setup1"))
    >>> back.label, back.motion, back.setup, float(back.tau_J[0, 0]), back.contact.tolist()
    ('pvc', 'a2', 'setup1', 1.5, [False, False, True, True])
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise RecordingFormatError(folder, None, "recording folder does not exist")
    meta = _read_meta(folder / META)
    sensor_time = _read_true_label(folder / TRUE_LABEL)
    time, signals = _read_all_data(folder / ALL_DATA)
    setup = meta.get("setup")
    motion_file = meta.get("motion_filename")
    return Recording(
        time=time,
        **signals,
        sensor_time=sensor_time,
        label=LABELS[meta["contact_type"]],
        motion=None if motion_file is None else PurePath(motion_file).stem,
        setup=setup if setup is not None else folder.name,
        source=str(folder),
        meta=meta,
    )


def read_dataset(root, subset: str = "rawData") -> list[Recording]:
    """Read every recording of one subset of a published data set root.

    Parameters
    ----------
    root : str or path-like
        Data set root holding ``rawData``, ``testData`` and ``testData/online``.
    subset : {"rawData", "testData", "testData/online"}, default="rawData"
        Which subset to read. ``"testData"`` does not include its ``online`` folder.

    Returns
    -------
    list of Recording
        One per recording folder, sorted by folder name; folders named ``_ignore`` are
        skipped. Any other entry that is not a valid recording folder raises.

    Raises
    ------
    ValueError
        If ``subset`` is not one of :data:`SUBSETS`.
    RecordingFormatError
        If the subset folder is missing or a recording folder is malformed.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from skcontact.datasets import write_recording
    >>> t = np.arange(4) * 0.005
    >>> z = np.zeros((4, 7))
    >>> rec = Recording(time=t, tau_J=z, tau_J_d=z, q=z, q_d=z, dq=z, dq_d=z, tau_ext=z,
    ...                 sensor_time=np.array([]), label="human")
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     for name in ("s2", "s1", "_ignore"):
    ...         _ = write_recording(rec, f"{tmp}/rawData/{name}")
    ...     [r.setup for r in read_dataset(tmp)]
    ['s1', 's2']
    """
    if subset not in SUBSETS:
        raise ValueError(f"subset must be one of {SUBSETS}, got {subset!r}")
    folder = Path(root) / subset
    if not folder.is_dir():
        raise RecordingFormatError(folder, None, f"subset folder {subset!r} does not exist")
    skipped = {IGNORED_FOLDER, "online"} if subset == "testData" else {IGNORED_FOLDER}
    entries = sorted(p for p in folder.iterdir() if p.name not in skipped)
    for entry in entries:
        if not entry.is_dir():
            raise RecordingFormatError(
                entry, None, f"expected only recording folders in {folder}, found a file"
            )
    return [read_recording(entry) for entry in entries]


def _json_key_line(text: str, key: str) -> int | None:
    """1-based line where ``"key"`` first appears in JSON text, or None."""
    at = text.find(f'"{key}"')
    return None if at < 0 else text.count("\n", 0, at) + 1


def _read_text(path: Path) -> str:
    """The UTF-8 text of a file of the layout that must exist."""
    if not path.is_file():
        raise RecordingFormatError(path, None, f"missing {path.name}")
    raw = path.read_bytes()
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise RecordingFormatError(path, line, f"not UTF-8 text: {exc.reason}") from None


def _read_meta(path: Path) -> dict[str, Any]:
    text = _read_text(path)
    try:
        meta = json.loads(text)
    except json.JSONDecodeError as exc:
        raise RecordingFormatError(path, exc.lineno, f"malformed JSON: {exc.msg}") from exc
    if not isinstance(meta, dict):
        raise RecordingFormatError(path, 1, f"expected a JSON object, got {type(meta).__name__}")

    def fail(key, message):
        raise RecordingFormatError(path, _json_key_line(text, key), message)

    if "contact_type" not in meta:
        fail("contact_type", f"missing key 'contact_type'; expected one of {sorted(LABELS)}")
    if meta["contact_type"] not in LABELS:
        fail(
            "contact_type",
            f"unknown contact_type {meta['contact_type']!r}; expected one of {sorted(LABELS)}",
        )
    start = meta.get("start_from_time", -1)
    if not _is_number(start) or not (start == -1 or start >= 0):
        fail("start_from_time", f"start_from_time must be -1 or a time >= 0, got {start!r}")
    for key in ("reference_duration_multiplier_lower", "reference_duration_multiplier_upper"):
        value = meta.get(key)
        if value is not None and (not _is_number(value) or value < 0):
            fail(key, f"{key} must be null or a number >= 0, got {value!r}")
    for key in ("motion_filename", "setup"):
        value = meta.get(key)
        if value is not None and (not isinstance(value, str) or not value):
            fail(key, f"{key} must be null or a non-empty string, got {value!r}")
    return meta


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _read_true_label(path: Path) -> np.ndarray:
    header_text = ",".join(CSV_HEADER)
    reader = csv.reader(io.StringIO(_read_text(path), newline=""))
    header = next(reader, None)
    if header is None:
        raise RecordingFormatError(path, 1, f"empty file; expected the header {header_text!r}")
    if tuple(header) != CSV_HEADER:
        raise RecordingFormatError(
            path, 1, f"expected the header {header_text!r}, got {','.join(header)!r}"
        )
    times = []
    for row in reader:
        line = reader.line_num
        if len(row) != len(CSV_HEADER):
            raise RecordingFormatError(
                path, line, f"expected {len(CSV_HEADER)} fields, got {len(row)}: {row!r}"
            )
        values = []
        for name, field in zip(CSV_HEADER, row, strict=True):
            try:
                values.append(float(field))
            except ValueError:
                raise RecordingFormatError(
                    path, line, f"{name} must be a number, got {field!r}"
                ) from None
        sec, frac = values[0], values[1]
        if not 0.0 <= frac < 1.0:
            raise RecordingFormatError(
                path, line, f"time_nsec must be a fraction of a second in [0, 1), got {frac!r}"
            )
        time = sec % SECONDS_MODULUS + frac
        if times and time < times[-1]:
            raise RecordingFormatError(
                path, line, f"row time {time!r} s is earlier than the previous {times[-1]!r} s"
            )
        times.append(time)
    return np.asarray(times, dtype=np.float64)


def _read_all_data(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Parse ``all_data.txt`` in chunks of whole blocks; return time and the signals."""
    if not path.is_file():
        raise RecordingFormatError(path, None, f"missing {ALL_DATA}")
    parts = []
    lines_before = 0  # lines of the file before `rest`
    rest = b""
    with open(path, "rb") as f:
        while chunk := f.read(_CHUNK_BYTES):
            buf = rest + chunk if rest else chunk
            data = np.frombuffer(buf, dtype=np.uint8)
            newlines = np.flatnonzero(data == ord("\n"))
            n_blocks = newlines.size // BLOCK_LINES
            if n_blocks:
                newlines = newlines[: n_blocks * BLOCK_LINES]
                parts.append(_parse_blocks(buf, data, newlines, lines_before, path))
                rest = buf[int(newlines[-1]) + 1 :]
                lines_before += n_blocks * BLOCK_LINES
            else:
                rest = buf
            if len(rest) > _CHUNK_BYTES:
                raise RecordingFormatError(
                    path,
                    lines_before + 1,
                    f"no complete {BLOCK_LINES}-line block within {len(rest)} bytes from "
                    "here; is this a RobotState text dump?",
                )
    if rest.strip() not in (b"", CLOSING_LINE):
        n_rest = rest.count(b"\n") + (not rest.endswith(b"\n"))
        raise RecordingFormatError(
            path,
            lines_before + 1,
            f"truncated last block: the file has {lines_before + n_rest} lines, not a whole "
            f"number of {BLOCK_LINES}-line blocks (plus the closing {CLOSING_LINE.decode()!r}); "
            f"the block from this line has only {n_rest} lines",
        )
    if not parts:
        raise RecordingFormatError(path, None, "no RobotState messages (empty file)")
    secs = np.concatenate([p[0] for p in parts])
    nsecs = np.concatenate([p[1] for p in parts])
    floats = np.concatenate([p[2] for p in parts])
    first_line = np.arange(secs.size) * BLOCK_LINES + 1  # 1-based first line of each block
    bad = np.flatnonzero(nsecs >= 1_000_000_000)
    if bad.size:
        raise RecordingFormatError(
            path,
            int(first_line[bad[0]]) + 4,
            f"nsecs must be below 1e9, got {int(nsecs[bad[0]])}",
        )
    time = (secs % SECONDS_MODULUS) + nsecs / 1e9
    bad = np.flatnonzero(np.diff(time) <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise RecordingFormatError(
            path,
            int(first_line[i]) + 3,
            f"time must increase: message {i + 1} is at {time[i]!r} s, the previous one at "
            f"{time[i - 1]!r} s",
        )
    signals = {
        name: np.ascontiguousarray(floats[:, j, :]) for j, (_, name, _) in enumerate(FLOAT_LINES)
    }
    return time, signals


def _key_ok(data: np.ndarray, starts: np.ndarray, prefix: bytes) -> bool:
    """Whether every line starting at ``starts`` begins with ``prefix``."""
    expected = np.frombuffer(prefix, dtype=np.uint8)
    # a line shorter than the prefix fails at its '\n', so clipping at the end is harmless
    at = np.minimum(starts[:, None] + np.arange(len(prefix)), data.size - 1)
    return bool((data[at] == expected).all())


def _parse_blocks(buf: bytes, data: np.ndarray, newlines, lines_before, path):
    """Parse whole blocks; ``data`` views ``buf``, ``newlines`` holds their line ends."""
    starts = np.concatenate(([0], newlines[:-1] + 1))
    first = np.arange(newlines.size // BLOCK_LINES)[:, None] * BLOCK_LINES

    def values(lines):
        """The text after the keys of these lines of every block, newlines kept, or None."""
        offsets, prefixes = zip(*lines, strict=True)
        index = first + np.asarray(offsets)  # (n_blocks, n_lines), in file order
        begin = starts[index]
        if not all(_key_ok(data, begin[:, j], p) for j, p in enumerate(prefixes)):
            return None
        begin = (begin + np.array([len(p) for p in prefixes])).ravel().tolist()
        end = (newlines[index] + 1).ravel().tolist()
        return b"".join([buf[b:e] for b, e in zip(begin, end, strict=True)])

    n_blocks = first.shape[0]
    ints = _parse_ints(values(INT_LINES), n_blocks * len(INT_LINES))
    floats = _parse_floats(
        values([(k, p) for k, _, p in FLOAT_LINES]), n_blocks * len(FLOAT_LINES)
    )
    if ints is None or floats is None:
        _raise_first_error(data, starts, newlines, lines_before, path)
    return ints[0::2], ints[1::2], floats.reshape(n_blocks, len(FLOAT_LINES), N_JOINTS)


def _parse_ints(text: bytes | None, n_lines: int) -> np.ndarray | None:
    """Parse ``N\\nN\\n...``; None unless each of the lines is 1 to 18 digits."""
    if text is None or text.translate(None, b"0123456789\n"):
        return None
    lengths = np.diff(np.flatnonzero(np.frombuffer(text, np.uint8) == ord("\n")), prepend=-1)
    if lengths.size != n_lines or lengths.min() < 2 or lengths.max() > _MAX_INT_DIGITS + 1:
        return None
    return np.fromstring(text, dtype=np.int64, sep=" ")


def _parse_floats(text: bytes | None, n_lines: int) -> np.ndarray | None:
    """Parse ``a, b, ...]\\na, b, ...]\\n...``; None unless each line holds 7 numbers."""
    if text is None or text.translate(None, _FLOAT_CHARS):
        return None
    data = np.frombuffer(text, dtype=np.uint8)
    closing = np.flatnonzero(data == ord("]"))
    # one bracket per line, at its end (each line has exactly one newline, at its end)
    if closing.size != n_lines or text.count(b"]\n") != n_lines:
        return None
    commas = np.flatnonzero(data == ord(","))
    if np.any(np.diff(np.searchsorted(commas, closing), prepend=0) != N_JOINTS - 1):
        return None
    text = text.replace(b"]\n", b",")
    data = np.frombuffer(text, dtype=np.uint8)
    # numpy reads an empty field as -1: refuse two separators with only spaces between
    separator = data[data != ord(" ")] == ord(",")
    if separator[0] or np.any(separator[1:] & separator[:-1]):
        return None
    try:
        values = np.fromstring(text, dtype=np.float64, sep=",")
    except ValueError:  # something that is not a number
        return None
    return values if values.size == N_JOINTS * n_lines else None


def _raise_first_error(data, starts, newlines, lines_before, path) -> NoReturn:
    """Find the first malformed line of a chunk the fast parser refused, and raise."""
    checked = sorted([*INT_LINES, *((k, p) for k, _, p in FLOAT_LINES)])
    for block in range(newlines.size // BLOCK_LINES):
        for offset, prefix in checked:
            i = block * BLOCK_LINES + offset
            message = _line_error(data[starts[i] : newlines[i]].tobytes(), prefix, offset)
            if message:
                raise RecordingFormatError(path, lines_before + i + 1, message)
    raise RecordingFormatError(  # pragma: no cover - the fast parser refused a valid chunk
        path, lines_before + 1, "could not parse the blocks from this line on"
    )


def _line_error(line: bytes, prefix: bytes, offset: int) -> str | None:
    """What is wrong with a line that should start with ``prefix``, or None if nothing."""
    field = prefix.decode().strip(" :[")
    shown = line[:60].decode(errors="replace")
    if not line.startswith(prefix):
        return (
            f"expected a line starting with {prefix.decode()!r} (line {offset} of each "
            f"{BLOCK_LINES}-line block, 0-based), got {shown!r}"
        )
    body = line[len(prefix) :]
    if not prefix.endswith(b"["):
        if _INT_FIELD.fullmatch(body) is None:
            return f"expected {field} to be an integer of 1 to {_MAX_INT_DIGITS} digits: {shown!r}"
        return None
    if not body.endswith(b"]"):
        return f"expected {field} to end with ']': {shown!r}"
    values = body[:-1].split(b",")
    if len(values) != N_JOINTS:
        return f"expected {N_JOINTS} comma-separated numbers in {field}, got {len(values)}"
    for j, value in enumerate(values):
        if _FLOAT_FIELD.fullmatch(value) is None:
            shown = value.decode(errors="replace")
            return f"expected a number as value {j + 1} of {field}, got {shown!r}"
    return None
