"""The bundle's CSV files: robot-state streams and the decisions made on them.

One definition of both formats (``docs/bundle-schema.md``) for the exporter's golden
vectors, the tests and any runtime written in Python; the C++ runtime reads the same
files.

* a **stream**: header ``time,contact,`` then ``<signal>_<joint>`` for the signals
  :data:`~skcontact.datasets.SIGNALS` and joints 1-7, one row per sample; read as a dict
  of arrays (``time`` (n,), ``contact`` (n,) bool, each signal (n, 7));
* the **decisions**: ``onset,decided,label,n_predictions,reason,p_1,…,p_k``, one row per
  decision (a cascade's: then ``exit``, the deciding exit's index).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..datasets.channels import N_JOINTS, SIGNALS

#: Columns of a stream CSV.
STREAM_COLUMNS = ("time", "contact", *(f"{s}_{j}" for s in SIGNALS
                                       for j in range(1, N_JOINTS + 1)))
#: Significant digits of the decisions' probabilities.
PROBABILITY_DIGITS = 9


def stream_arrays(recording) -> dict[str, np.ndarray]:
    """A :class:`~skcontact.datasets.Recording` as the arrays of a stream: ``time``,
    ``contact`` (its per-sample flags, :attr:`Recording.contact`) and every signal.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.datasets import Recording
    >>> z = np.zeros((3, 7))
    >>> rec = Recording(time=np.arange(3) * 0.005, tau_J=z, tau_J_d=z, q=z, q_d=z, dq=z,
    ...                 dq_d=z, tau_ext=z, sensor_time=np.array([0.006]), label="pvc")
    >>> stream_arrays(rec)["contact"].tolist(), stream_arrays(rec)["q"].shape
    ([False, False, True], (3, 7))
    """
    return {"time": np.asarray(recording.time, dtype=np.float64),
            "contact": np.asarray(recording.contact, dtype=bool),
            **{name: np.asarray(getattr(recording, name), dtype=np.float64)
               for name in SIGNALS}}


def write_stream_csv(path, stream) -> Path:
    """Write a stream CSV: a :class:`~skcontact.datasets.Recording`, or a mapping of
    arrays as :func:`read_stream_csv` returns (which may hold bad samples: NaN, repeated
    or skipped time stamps).

    Values are written with Python's shortest exact representation (``repr``), so that
    :func:`read_stream_csv` reads back the same float64 numbers (``nan`` for NaN).

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        If an array is missing or of the wrong shape, naming it.

    Examples
    --------
    >>> import numpy as np, tempfile
    >>> stream = {"time": np.array([0.0, 0.005]), "contact": np.array([False, True]),
    ...           **{s: np.full((2, 7), 0.5) for s in SIGNALS}}
    >>> stream["q"][1, 0] = np.nan
    >>> back = read_stream_csv(write_stream_csv(tempfile.mkdtemp() + "/s.csv", stream))
    >>> back["contact"].tolist(), bool(np.isnan(back["q"][1, 0])), float(back["tau_J"][0, 6])
    ([False, True], True, 0.5)
    """
    arrays = stream if isinstance(stream, dict) else stream_arrays(stream)
    n = _check_stream(arrays, "stream")
    values = np.column_stack([arrays[name] for name in SIGNALS])
    path = Path(path)
    with open(path, "w", newline="") as file:
        writer = csv.writer(file, lineterminator="\n")
        writer.writerow(STREAM_COLUMNS)
        for i in range(n):
            writer.writerow([repr(float(arrays["time"][i])), int(bool(arrays["contact"][i])),
                             *(repr(float(v)) for v in values[i])])
    return path


def _check_stream(arrays, what: str) -> int:
    missing = [name for name in ("time", "contact", *SIGNALS) if name not in arrays]
    if missing:
        raise ValueError(f"{what} lacks {missing}: a stream holds time, contact and "
                         f"{SIGNALS}")
    n = len(arrays["time"])
    for name, shape in (("time", (n,)), ("contact", (n,)),
                        *((s, (n, N_JOINTS)) for s in SIGNALS)):
        if np.shape(arrays[name]) != shape:
            raise ValueError(f"{what}: {name} has shape {np.shape(arrays[name])}, expected "
                             f"{shape}")
    return n


def read_stream_csv(path) -> dict[str, np.ndarray]:
    """Read a stream CSV (:func:`write_stream_csv`, the bundle's golden streams).

    Returns
    -------
    dict of str to ndarray
        ``time`` (n,) float64, ``contact`` (n,) bool, and each signal of
        :data:`~skcontact.datasets.SIGNALS` (n, 7) float64 (NaN where the file says
        ``nan``).

    Raises
    ------
    ValueError
        If the header is not :data:`STREAM_COLUMNS`, a row has another number of fields, a
        value is not a number or a contact flag not 0 / 1 (naming the file and line).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> path = Path(tempfile.mkdtemp()) / "s.csv"
    >>> rows = [",".join(STREAM_COLUMNS), ",".join(["0.005", "1"] + ["0.25"] * 49)]
    >>> _ = path.write_text("".join(row + chr(10) for row in rows))
    >>> stream = read_stream_csv(path)
    >>> stream["time"].tolist(), stream["contact"].tolist(), stream["dq_d"].shape
    ([0.005], [True], (1, 7))
    """
    path = Path(path)
    with open(path, newline="") as file:
        rows = list(csv.reader(file))
    if not rows or tuple(rows[0]) != STREAM_COLUMNS:
        raise ValueError(f"{path}: the header must be {','.join(STREAM_COLUMNS[:4])},… "
                         f"({len(STREAM_COLUMNS)} columns), got {rows[0][:4] if rows else []}")
    table = np.empty((len(rows) - 1, len(STREAM_COLUMNS)))
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(STREAM_COLUMNS):
            raise ValueError(f"{path}, line {line}: {len(row)} fields, expected "
                             f"{len(STREAM_COLUMNS)}")
        try:
            table[line - 2] = [float(v) for v in row]
        except ValueError:
            raise ValueError(f"{path}, line {line}: a value is not a number") from None
        if row[1] not in ("0", "1"):
            raise ValueError(f"{path}, line {line}: contact must be 0 or 1, got {row[1]!r}")
    stream = {"time": table[:, 0], "contact": table[:, 1] == 1}
    for i, name in enumerate(SIGNALS):
        stream[name] = table[:, 2 + i * N_JOINTS : 2 + (i + 1) * N_JOINTS].copy()
    return stream


def decision_columns(n_classes: int, *, exits: bool = False) -> tuple[str, ...]:
    """The header of a decisions CSV for ``n_classes`` classes (``exits``: a cascade's,
    with the deciding exit last).

    Examples
    --------
    >>> decision_columns(2)
    ('onset', 'decided', 'label', 'n_predictions', 'reason', 'p_1', 'p_2')
    >>> decision_columns(2, exits=True)[-2:]
    ('p_2', 'exit')
    """
    return ("onset", "decided", "label", "n_predictions", "reason",
            *(f"p_{k}" for k in range(1, n_classes + 1)), *(("exit",) if exits else ()))


def write_decisions_csv(path, decisions, n_classes: int, *, exits: bool = False) -> Path:
    """Write :class:`~skcontact.deployment.Decision` objects as a decisions CSV
    (probabilities with :data:`PROBABILITY_DIGITS` significant digits; an abstention has
    an empty label and empty probabilities, and its reason). ``exits``: a cascade's
    decisions, with the column ``exit`` (``Decision.exit``; empty for an abstention).

    Examples
    --------
    >>> import tempfile
    >>> from skcontact.deployment import Decision
    >>> d = Decision(None, -1, None, 0, 0.0, 0.0, 0.0, 12, 14, reason="history")
    >>> path = write_decisions_csv(tempfile.mkdtemp() + "/d.csv", [d], 3)
    >>> path.read_text().splitlines()[1]
    '12,14,,0,history,,,'
    """
    path = Path(path)
    with open(path, "w", newline="") as file:
        writer = csv.writer(file, lineterminator="\n")
        writer.writerow(decision_columns(n_classes, exits=exits))
        for d in decisions:
            proba = ([""] * n_classes if d.proba is None
                     else [f"{p:.{PROBABILITY_DIGITS}g}" for p in d.proba])
            writer.writerow([d.onset_sample, d.decided_sample,
                             "" if d.label is None else str(d.label), d.n_predictions,
                             d.reason or "", *proba,
                             *((("" if d.exit is None else d.exit),) if exits else ())])
    return path


def read_decisions_csv(path) -> list[dict]:
    """Read a decisions CSV: one dict per row, ``onset``, ``decided``, ``n_predictions``
    as int, ``label`` and ``reason`` as str or None, ``proba`` a float64 array or None,
    and for a cascade's file ``exit`` (int, None for an abstention).

    Examples
    --------
    >>> import tempfile
    >>> from skcontact.deployment import Decision
    >>> d = Decision("pvc", 1, np.array([0.25, 0.75]), 3, 30.0, 0.1, 0.1, 40, 49)
    >>> path = write_decisions_csv(tempfile.mkdtemp() + "/d.csv", [d], 2)
    >>> row = read_decisions_csv(path)[0]
    >>> row["onset"], row["label"], row["proba"].tolist(), row["reason"]
    (40, 'pvc', [0.25, 0.75], None)
    """
    with open(path, newline="") as file:
        rows = list(csv.DictReader(file))
    out = []
    for row in rows:
        proba = [row[k] for k in row if k.startswith("p_")]
        if "exit" in row:
            exit_ = {"exit": int(row["exit"]) if row["exit"] else None}
        else:
            exit_ = {}
        out.append({**exit_, "onset": int(row["onset"]), "decided": int(row["decided"]),
                    "label": row["label"] or None, "n_predictions": int(row["n_predictions"]),
                    "reason": row["reason"] or None,
                    "proba": None if not proba or proba[0] == "" else np.array(
                        proba, dtype=np.float64)})
    return out
