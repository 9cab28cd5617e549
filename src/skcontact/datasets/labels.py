"""Labels files: a CSV of contact onsets (and ends, and labels) for a run that has no
contact-sensor topic.

:func:`read_labels` reads one; :func:`sensor_rows` turns its contacts into the rows a
contact sensor pressed at 1 kHz would report, which
:func:`~skcontact.datasets.read_rosbag` gives a recording (its ``labels=`` parameter);
:func:`run_label` reconciles the file's ``label`` column with the run's label.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from .exceptions import RosbagError, RosbagNotFoundError, one_line_message

__all__ = ["LABEL_ROW_STEP", "read_labels", "run_label", "sensor_rows"]

#: Spacing of the contact rows made from a labels CSV's ``onset``-``end`` spans (s), as
#: a contact sensor pressed at 1 kHz reports them.
LABEL_ROW_STEP = 0.001


def read_labels(path) -> tuple[np.ndarray, np.ndarray | None, list[str]]:
    """Read a labels CSV: a header, then one row per contact.

    Columns: ``onset`` (s, on the recording's time axis: seconds since the bag's first
    state message), optionally ``end`` (s) and ``label``; other columns are ignored.

    Returns
    -------
    onset, end : ndarray of shape (n_contacts,), end None without an ``end`` column
    labels : list of str
        The ``label`` column (empty without one).

    Raises
    ------
    RosbagNotFoundError
        If the file does not exist.
    RosbagError
        If it is not CSV text, has no ``onset`` column or no row, a time is not a number,
        an onset is not finite or an end comes before its onset.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
    ...     _ = f.write("onset,end,label\\n1.5,1.7,human\\n4.0,4.2,human\\n")
    >>> onset, end, labels = read_labels(f.name)
    >>> onset.tolist(), end.tolist(), labels
    ([1.5, 4.0], [1.7, 4.2], ['human', 'human'])
    """
    path = Path(path)
    if not path.is_file():
        raise RosbagNotFoundError(path, "no such labels file")
    try:
        rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
    except (UnicodeDecodeError, csv.Error) as error:
        raise RosbagError(path, f"not a CSV text file: {one_line_message(error)}") from None
    columns = set(rows[0]) if rows else set()
    if "onset" not in columns:
        raise RosbagError(path, "a labels CSV needs a header with an 'onset' column (s) and "
                                "at least one row; optional columns: end, label")
    values = {}
    for column in ("onset", "end"):
        if column in columns:
            try:
                values[column] = np.array([float(row[column]) for row in rows])
            except (TypeError, ValueError):
                raise RosbagError(path, f"column {column!r} must hold numbers (s)") from None
    onset, end = values["onset"], values.get("end")
    if not np.all(np.isfinite(onset)) or (end is not None and not np.all(end >= onset)):
        raise RosbagError(path, "onsets must be finite and each end at or after its onset")
    labels = [str(row["label"]).strip() for row in rows] if "label" in columns else []
    return onset, end, labels


def sensor_rows(onset: np.ndarray, end: np.ndarray | None) -> np.ndarray:
    """Contact-sensor rows for labelled contacts, sorted: one per onset without ends, else
    every :data:`LABEL_ROW_STEP` from each onset to its end (the end included).

    Examples
    --------
    >>> sensor_rows(np.array([2.0, 1.0]), None).tolist()
    [1.0, 2.0]
    >>> rows = sensor_rows(np.array([1.0]), np.array([1.0025]))
    >>> rows.size, float(rows[0]), float(rows[-1])
    (4, 1.0, 1.0025)
    """
    if end is None:
        return np.sort(onset)
    pieces = [np.append(np.arange(a, b, LABEL_ROW_STEP), b) for a, b in zip(onset, end,
                                                                              strict=True)]
    return np.sort(np.concatenate(pieces)) if pieces else np.empty(0)


def run_label(label, labels_file, labels: list[str]) -> str:
    """The label of a run: ``label``, or the one label of a labels file's ``label`` column.

    Parameters
    ----------
    label : str or None
        What the robot touched, as the caller gave it; None takes the column's.
    labels_file : str, path-like or None
        The labels file (named by the error where the column contradicts ``label``).
    labels : list of str
        Its ``label`` column (:func:`read_labels`; empty without one).

    Raises
    ------
    ValueError
        If ``label`` is None and the column gives none or several, or ``label`` is not a
        non-empty string.
    RosbagError
        If the column gives another label than ``label``.

    Examples
    --------
    >>> run_label(None, "labels.csv", ["human", "human"]), run_label("pvc", None, [])
    ('human', 'pvc')
    """
    given = sorted(set(labels) - {""})
    if label is None:
        if len(given) == 1:
            return given[0]
        raise ValueError(
            "label is required: what the robot touched in this run (e.g. 'human'); pass "
            "label=..., or a labels CSV whose 'label' column gives one"
            + (f" (the CSV gives several: {given}; a Recording is one run of one label)"
               if given else "")
        )
    if not isinstance(label, str) or not label:
        raise ValueError(f"label must be a non-empty string, got {label!r}")
    if given and given != [label]:
        raise RosbagError(labels_file, f"the 'label' column gives {given}, but label={label!r}")
    return label
