"""Read and write the published raw layout (humanObjectDetectionDataset).

One recording is a folder holding three files:

``all_data.txt``
    ``franka_interface_msgs/RobotState`` messages dumped as text without a separator. Each
    message is 131 lines, ``header:`` first and ``is_fresh: True`` last; as the last line of
    one message runs into the first line of the next, the file repeats every 130 lines and,
    from the second block on, a block's line 0 reads ``is_fresh: Trueheader:``. Only these
    0-based lines of a block are read (and checked): 3 ``    secs: N``, 4 ``    nsecs: N``,
    25 ``tau_J: [7 floats]``, 26 ``tau_J_d``, 28 ``q``, 29 ``q_d``, 30 ``dq``, 31 ``dq_d``
    and 37 ``tau_ext_hat_filtered``. The file holds whole blocks, optionally followed by the
    last message's closing ``is_fresh: True`` line. Sample time is
    ``(secs mod 1e6) + nsecs / 1e9`` seconds.
``true_label.csv``
    Header ``time_sec,time_nsec,timestamp,DATA0`` and one row per contact-sensor reading,
    present only while the sensor is pressed. ``time_nsec`` is a *fraction of a second*;
    the row's time is ``(time_sec mod 1e6) + time_nsec``. All four fields must be numbers.
``meta.json``
    ``date``, ``contact_type`` (``soft``, ``hard`` or ``pvc_tube``; required), ``dynamic``,
    ``start_from_time`` (``-1`` for none), ``motion_filename`` and
    ``reference_duration_multiplier_lower`` / ``_upper`` (``null`` for the defaults).

A data set root holds the subsets ``rawData``, ``testData`` and ``testData/online``, each a
folder of recording folders; folders named ``_ignore`` are skipped.

Every problem with a file raises :class:`RecordingFormatError`, which names the file and,
where it applies, the 1-based line.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import re
from pathlib import Path, PurePath
from typing import Any, NoReturn

import numpy as np

from .recording import N_JOINTS, Recording

__all__ = [
    "CONTACT_TYPES",
    "LABELS",
    "SUBSETS",
    "RecordingFormatError",
    "read_dataset",
    "read_recording",
    "write_recording",
]

#: Label of each published ``contact_type``.
LABELS = {"soft": "human", "hard": "aluminium", "pvc_tube": "pvc"}

#: ``contact_type`` written for each label (the inverse of :data:`LABELS`).
CONTACT_TYPES = {"human": "soft", "aluminium": "hard", "pvc": "pvc_tube"}

#: Subsets of a published data set root, relative to it.
SUBSETS = ("rawData", "testData", "testData/online")

ALL_DATA = "all_data.txt"
TRUE_LABEL = "true_label.csv"
META = "meta.json"
CSV_HEADER = ("time_sec", "time_nsec", "timestamp", "DATA0")
IGNORED_FOLDER = "_ignore"

#: Lines per repeating block of ``all_data.txt``.
BLOCK_LINES = 130
#: Time stamps are taken modulo this many seconds, as in the published code.
SECONDS_MODULUS = 1_000_000

# (0-based line in a block, key prefix) of the integer and float lines that are read
_INT_LINES = ((3, b"    secs: "), (4, b"    nsecs: "))
_FLOAT_LINES = (
    (25, "tau_J", b"tau_J: ["),
    (26, "tau_J_d", b"tau_J_d: ["),
    (28, "q", b"q: ["),
    (29, "q_d", b"q_d: ["),
    (30, "dq", b"dq: ["),
    (31, "dq_d", b"dq_d: ["),
    (37, "tau_ext", b"tau_ext_hat_filtered: ["),
)
_CLOSING_LINE = b"is_fresh: True"
_MAX_INT_DIGITS = 18  # int64 holds every 18-digit number
_CHUNK_BYTES = 32 * 2**20  # read all_data.txt in pieces of about this size

# grammar of a number on a float line: optional spaces, a decimal float, nan or inf
_FLOAT_FIELD = re.compile(
    rb" *[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity) *", re.IGNORECASE
)
_INT_FIELD = re.compile(rb"\d{1,%d}" % _MAX_INT_DIGITS)
# bytes that may appear after the key of a float line (a superset of the grammar's)
_FLOAT_CHARS = b"0123456789.eE+-, ]\nnanNANinfINFtyTY"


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


# ----------------------------------------------------------------------------- reading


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
    if rest.strip() not in (b"", _CLOSING_LINE):
        n_rest = rest.count(b"\n") + (not rest.endswith(b"\n"))
        raise RecordingFormatError(
            path,
            lines_before + 1,
            f"truncated last block: the file has {lines_before + n_rest} lines, not a whole "
            f"number of {BLOCK_LINES}-line blocks (plus the closing {_CLOSING_LINE.decode()!r}); "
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
        name: np.ascontiguousarray(floats[:, j, :]) for j, (_, name, _) in enumerate(_FLOAT_LINES)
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
    ints = _parse_ints(values(_INT_LINES), n_blocks * len(_INT_LINES))
    floats = _parse_floats(
        values([(k, p) for k, _, p in _FLOAT_LINES]), n_blocks * len(_FLOAT_LINES)
    )
    if ints is None or floats is None:
        _raise_first_error(data, starts, newlines, lines_before, path)
    return ints[0::2], ints[1::2], floats.reshape(n_blocks, len(_FLOAT_LINES), N_JOINTS)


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
    checked = sorted([*_INT_LINES, *((k, p) for k, _, p in _FLOAT_LINES)])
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


# ----------------------------------------------------------------------------- writing


def write_recording(recording: Recording, folder, precision: int | None = None) -> Path:
    """Write a recording in the published raw layout, so that :func:`read_recording` reads it.

    Parameters
    ----------
    recording : Recording
        What to write. Times must be >= 0; they are written as whole seconds plus
        nanoseconds (``secs = floor(t)``, ``nsecs = round(frac * 1e9)``), so they come back
        to the nearest nanosecond (modulo 1e6 s). Sensor rows are written exactly.
    folder : str or path-like
        Recording folder to create (with its parents); existing files are replaced.
    precision : int or None, default=None
        Significant digits of the joint signals; None writes ``repr`` (exact round trip).
    Returns
    -------
    Path
        ``folder``.

    Raises
    ------
    ValueError
        If ``precision`` is not a positive integer, a time is negative or two times round
        to the same nanosecond, the label has no ``contact_type`` (see
        :data:`CONTACT_TYPES`) and ``recording.meta`` gives none, or ``recording.meta``
        contradicts the label or motion.

    Notes
    -----
    ``meta.json`` is ``recording.meta`` with ``contact_type``, ``motion_filename``
    (``<motion>.csv`` unless the meta already names a file of that motion) and ``setup``
    set from the recording, and the published keys it lacks added with their "none" values
    (``date``, ``dynamic`` and the multipliers null, ``start_from_time`` -1). The message
    fields that are not read are written with constant plausible values (``theta`` and
    ``dtheta`` copy ``q`` and ``dq``).

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> t = np.arange(3) * 0.005
    >>> z = np.full((3, 7), 0.1)
    >>> rec = Recording(time=t, tau_J=z, tau_J_d=z, q=z, q_d=z, dq=z, dq_d=z, tau_ext=z,
    ...                 sensor_time=np.array([0.004]), label="aluminium")
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     folder = write_recording(rec, f"{tmp}/run")
    ...     lines = (folder / "all_data.txt").read_text().splitlines()
    ...     meta = (folder / "meta.json").read_text()
    >>> len(lines), lines[130], lines[25][:13], lines[-1]
    (391, 'is_fresh: Trueheader: ', 'tau_J: [0.1, ', 'is_fresh: True')
    >>> '"contact_type": "hard"' in meta
    True
    """
    if precision is not None and (
        not isinstance(precision, (int, np.integer)) or isinstance(precision, bool)
        or precision < 1
    ):
        raise ValueError(f"precision must be None or an integer >= 1, got {precision!r}")
    meta = _meta_to_write(recording)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    _write_all_data(recording, folder / ALL_DATA, precision)
    _write_true_label(recording.sensor_time, folder / TRUE_LABEL)
    (folder / META).write_text(json.dumps(meta, indent=4) + "\n", encoding="utf-8")
    return folder


def _meta_to_write(recording: Recording) -> dict[str, Any]:
    meta = dict(recording.meta)
    given = meta.get("contact_type")
    if recording.label in CONTACT_TYPES:
        contact_type = CONTACT_TYPES[recording.label]
        if given is not None and given != contact_type:
            raise ValueError(
                f"label {recording.label!r} is written as contact_type {contact_type!r}, but "
                f"recording.meta gives contact_type {given!r}"
            )
    elif given in LABELS:
        contact_type = given
    else:
        raise ValueError(
            f"label {recording.label!r} has no published contact_type (known labels: "
            f"{sorted(CONTACT_TYPES)}) and recording.meta gives no valid 'contact_type' "
            f"(one of {sorted(LABELS)})"
        )
    motion_file = meta.get("motion_filename")
    if recording.motion is None:
        motion_file = None
    elif motion_file is None or PurePath(motion_file).stem != recording.motion:
        if motion_file is not None:
            raise ValueError(
                f"recording.meta's motion_filename {motion_file!r} is not of motion "
                f"{recording.motion!r}"
            )
        motion_file = f"{recording.motion}.csv"
    defaults = {
        "date": None,
        "dynamic": None,
        "start_from_time": -1,
        "reference_duration_multiplier_lower": None,
        "reference_duration_multiplier_upper": None,
    }
    meta = {**defaults, **meta}
    meta.update(contact_type=contact_type, motion_filename=motion_file, setup=recording.setup)
    return meta


def _vector(values) -> str:
    return ", ".join(map(repr, values))


_ERROR_FLAGS = (
    "joint_position_limits_violation", "cartesian_position_limits_violation",
    "self_collision_avoidance_violation", "joint_velocity_violation",
    "cartesian_velocity_violation", "force_control_safety_violation", "joint_reflex",
    "cartesian_reflex", "max_goal_pose_deviation_violation", "max_path_pose_deviation_violation",
    "cartesian_velocity_profile_safety_violation",
    "joint_position_motion_generator_start_pose_invalid",
    "joint_motion_generator_position_limits_violation",
    "joint_motion_generator_velocity_limits_violation",
    "joint_motion_generator_velocity_discontinuity",
    "joint_motion_generator_acceleration_discontinuity",
    "cartesian_position_motion_generator_start_pose_invalid",
    "cartesian_motion_generator_elbow_limit_violation",
    "cartesian_motion_generator_velocity_limits_violation",
    "cartesian_motion_generator_velocity_discontinuity",
    "cartesian_motion_generator_acceleration_discontinuity",
    "cartesian_motion_generator_elbow_sign_inconsistent",
    "cartesian_motion_generator_start_elbow_invalid",
    "cartesian_motion_generator_joint_position_limits_violation",
    "cartesian_motion_generator_joint_velocity_limits_violation",
    "cartesian_motion_generator_joint_velocity_discontinuity",
    "cartesian_motion_generator_joint_acceleration_discontinuity",
    "cartesian_position_motion_generator_invalid_frame",
    "force_controller_desired_force_tolerance_violation", "controller_torque_discontinuity",
    "start_elbow_sign_inconsistent", "communication_constraints_violation",
    "power_limit_violation", "joint_p2p_insufficient_torque_for_planning",
    "tau_j_range_violation", "instability_detected", "joint_move_in_wrong_direction",
    "cartesian_spline_motion_generator_violation",
    "joint_via_motion_generator_planning_joint_limit_violation",
    "base_acceleration_initialization_timeout",
)


def _message_template() -> str:
    """``%``-template of one 131-line message, without a newline after its last line.

    Its placeholders are seq, secs, nsecs, then tau_J, tau_J_d, q, q_d, dq, dq_d,
    tau_ext_hat_filtered, theta and dtheta; the other fields hold constant plausible values.
    """
    c, s = math.cos(0.3), math.sin(0.3)
    pose = [1.0, 0.0, 0.0, 0.0, 0.0, -c, -s, 0.0, 0.0, s, -c, 0.0, 0.30689, -0.0015, 0.48647, 1.0]
    r = math.sqrt(0.5)
    flange = [r, -r, 0.0, 0.0, r, r, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.1034, 1.0]
    identity = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    inertia = [0.001, 0.0, 0.0, 0.0, 0.0025, 0.0, 0.0, 0.0, 0.0017]
    elbow = [-0.0017453292519943296, -1.0]
    read = None  # a field filled per message
    fields = [
        ("O_T_EE", pose), ("O_T_EE_d", pose), ("F_T_EE", flange), ("F_T_NE", flange),
        ("NE_T_EE", identity), ("EE_T_K", identity), ("m_ee", 0.73), ("I_ee", inertia),
        ("F_x_Cee", [-0.01, 0.0, 0.03]), ("m_load", 0.0), ("I_load", [0.0] * 9),
        ("F_x_Cload", [0.0] * 3), ("m_total", 0.73), ("I_total", inertia),
        ("F_x_Ctotal", [-0.01, 0.0, 0.03]), ("elbow", elbow), ("elbow_d", elbow),
        ("elbow_c", [0.0, 0.0]), ("delbow_c", [0.0, 0.0]),
        ("tau_J", read), ("tau_J_d", read), ("dtau_J", [0.0] * 7), ("q", read), ("q_d", read),
        ("dq", read), ("dq_d", read), ("ddq_d", [0.0] * 7), ("joint_contact", [0.0] * 7),
        ("cartesian_contact", [0.0] * 6), ("joint_collision", [0.0] * 7),
        ("cartesian_collision", [0.0] * 6), ("tau_ext_hat_filtered", read),
        ("O_F_ext_hat_K", [0.5126, -0.3157, 1.2083, -0.0412, 0.0934, 0.0071]),
        ("K_F_ext_hat_K", [0.4813, 0.2975, -1.2211, 0.0388, -0.0915, 0.0069]),
        ("O_dP_EE_d", [0.0] * 6), ("O_T_EE_c", pose), ("O_dP_EE_c", [0.0] * 6),
        ("O_ddP_EE_c", [0.0] * 6), ("theta", read), ("dtheta", read),
    ]
    body = "".join(
        f"{key}: [%s]\n" if value is read
        else f"{key}: [{_vector(value)}]\n" if isinstance(value, list)
        else f"{key}: {value!r}\n"
        for key, value in fields
    )
    flags = "".join(f"  {name}: False\n" for name in _ERROR_FLAGS)
    return (
        "header: \n  seq: %d\n  stamp: \n    secs: %d\n    nsecs: %d\n  frame_id: ''\n"
        + body
        + f"current_errors: \n{flags}last_motion_errors: \n{flags}"
        + "control_command_success_rate: 1.0\nrobot_mode: 2\n"
        + _CLOSING_LINE.decode()
    )


def _write_all_data(recording: Recording, path: Path, precision: int | None) -> None:
    time = recording.time
    if time.size == 0:
        raise ValueError("cannot write a recording without samples")
    if time[0] < 0:
        raise ValueError(f"times must be >= 0 to be written as ROS time stamps, got {time[0]!r}")
    secs = np.floor(time).astype(np.int64)
    nsecs = np.rint((time - secs) * 1e9).astype(np.int64)
    carry = nsecs >= 1_000_000_000
    secs[carry] += 1
    nsecs[carry] -= 1_000_000_000
    stamps = secs * 1_000_000_000 + nsecs
    if np.any(np.diff(stamps) <= 0):
        i = int(np.flatnonzero(np.diff(stamps) <= 0)[0]) + 1
        raise ValueError(f"samples {i - 1} and {i} round to the same nanosecond")
    if precision is None:
        fmt = _vector
    else:
        number = f"{{:.{int(precision)}g}}".format

        def fmt(values):
            return ", ".join(map(number, values))

    names = ("tau_J", "tau_J_d", "q", "q_d", "dq", "dq_d", "tau_ext")
    columns = [[fmt(row) for row in getattr(recording, n).tolist()] for n in names]
    columns += [columns[2], columns[4]]  # theta and dtheta repeat q and dq
    rows = zip(range(time.size), secs.tolist(), nsecs.tolist(), *columns, strict=True)
    template = _message_template()
    with open(path, "w", encoding="ascii", newline="\n") as f:
        while batch := list(itertools.islice(rows, 2000)):
            f.write("".join(template % row for row in batch))
        f.write("\n")


def _write_true_label(sensor_time: np.ndarray, path: Path) -> None:
    whole = np.floor(sensor_time)
    with open(path, "w", encoding="ascii", newline="") as f:
        f.write(",".join(CSV_HEADER) + "\n")
        f.writelines(
            f"{int(s)},{frac!r},{t!r},1\n"
            for s, frac, t in zip(
                whole.tolist(), (sensor_time - whole).tolist(), sensor_time.tolist(), strict=True
            )
        )
