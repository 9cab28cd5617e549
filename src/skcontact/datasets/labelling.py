"""The paper's labelling rules: contact sensor rows -> per-sample flags and contact intervals."""

from __future__ import annotations

import numpy as np
import pandas as pd

#: A robot sample is "in contact" when a sensor row lies at most this long before it (s).
MATCH_TOLERANCE = 0.020


def contact_mask(time, sensor_time, tolerance: float = MATCH_TOLERANCE) -> np.ndarray:
    """Flag each robot sample that has a contact-sensor row at most ``tolerance`` before it.

    Parameters
    ----------
    time : array-like of shape (n_samples,)
        Robot sample times (s), increasing.
    sensor_time : array-like of shape (n_rows,)
        Contact-sensor row times (s), increasing; rows exist only while it is pressed.
    tolerance : float, default=0.020
        Matching window in seconds: sample ``t`` is in contact when a row lies in
        ``[t - tolerance, t]`` (with 1 ns of slack for rounded time stamps).

    Returns
    -------
    ndarray of bool, shape (n_samples,)

    Examples
    --------
    >>> contact_mask([0.0, 0.005, 0.010, 0.040], [0.004]).tolist()
    [False, True, True, False]
    """
    if tolerance < 0:
        raise ValueError(f"tolerance must be >= 0 seconds, got {tolerance!r}")
    time = np.asarray(time, dtype=np.float64)
    sensor_time = np.asarray(sensor_time, dtype=np.float64)
    if sensor_time.size == 0:
        return np.zeros(time.shape, dtype=bool)
    # index of the last sensor row at or before each sample
    last = np.searchsorted(sensor_time, time, side="right") - 1
    has_row = last >= 0
    mask = np.zeros(time.shape, dtype=bool)
    # 1 ns of slack so that rounding of decimal time stamps does not move the boundary
    mask[has_row] = time[has_row] - sensor_time[last[has_row]] <= tolerance + 1e-9
    return mask


#: A gap longer than this between contact-sensor rows ends a contact (s).
MAX_GAP = 0.050

#: Kept durations of later contacts, as multiples of the reference (first) contact's.
REFERENCE_BOUNDS = (0.85, 1.2)

#: Contacts kept per recording.
MAX_CONTACTS = 3

# slack for comparisons of times that went through decimal text (s)
_SLACK = 1e-9

#: Columns of :func:`label_contacts`'s table.
CONTACT_COLUMNS = ("contact", "start", "end", "duration", "onset_index", "onset_time", "reason")


def contact_intervals(sensor_time, max_gap: float = MAX_GAP) -> np.ndarray:
    """Group contact-sensor rows into contacts: a gap longer than ``max_gap`` ends one.

    Parameters
    ----------
    sensor_time : array-like of shape (n_rows,)
        Contact-sensor row times (s), sorted; rows exist only while the sensor is pressed.
    max_gap : float, default=0.050
        Longest gap (s) between consecutive rows of one contact; a gap of exactly
        ``max_gap`` (with 1 ns of slack) does not end a contact.

    Returns
    -------
    ndarray of shape (n_contacts, 2)
        ``[start, end]`` of each contact: the times of its first and last row. A contact of
        a single row has ``start == end``.

    Examples
    --------
    >>> contact_intervals([1.0, 1.01, 1.06, 1.2, 1.25]).tolist()
    [[1.0, 1.06], [1.2, 1.25]]
    >>> contact_intervals([]).shape
    (0, 2)
    """
    if not max_gap >= 0:
        raise ValueError(f"max_gap must be >= 0 seconds, got {max_gap!r}")
    sensor_time = np.asarray(sensor_time, dtype=np.float64)
    if sensor_time.ndim != 1:
        raise ValueError(f"sensor_time must be 1-D, got shape {sensor_time.shape}")
    if sensor_time.size == 0:
        return np.empty((0, 2))
    gaps = np.diff(sensor_time)
    if np.any(gaps < 0):
        raise ValueError("sensor_time must be sorted in increasing order")
    breaks = np.flatnonzero(gaps > max_gap + _SLACK)
    first = np.concatenate(([0], breaks + 1))
    last = np.concatenate((breaks, [sensor_time.size - 1]))
    return np.column_stack((sensor_time[first], sensor_time[last]))


def onset_indices(
    time, sensor_time, intervals, tolerance: float = MATCH_TOLERANCE
) -> np.ndarray:
    """Index of each contact's onset sample: the first sample in contact at or after its start.

    Parameters
    ----------
    time : array-like of shape (n_samples,)
        Robot sample times (s), increasing.
    sensor_time : array-like of shape (n_rows,)
        Contact-sensor row times (s), sorted.
    intervals : array-like of shape (n_contacts, 2)
        ``[start, end]`` of each contact, as :func:`contact_intervals` returns.
    tolerance : float, default=0.020
        Matching window of :func:`contact_mask`, which flags the samples in contact.

    Returns
    -------
    ndarray of int, shape (n_contacts,)
        Sample index of each onset, or -1 where no sample at or after the start and at most
        ``tolerance`` after the end is flagged in contact.

    Examples
    --------
    >>> time = [0.0, 0.005, 0.010, 0.015, 0.020]
    >>> onset_indices(time, [0.007, 0.012], [[0.007, 0.012]]).tolist()
    [2]
    >>> onset_indices(time, [0.5], [[0.5, 0.5]]).tolist()
    [-1]
    """
    time = np.asarray(time, dtype=np.float64)
    intervals = _as_intervals(intervals)
    flagged = np.flatnonzero(contact_mask(time, sensor_time, tolerance))
    first = np.searchsorted(time, intervals[:, 0] - _SLACK, side="left")
    at = np.searchsorted(flagged, first)
    onset = np.full(intervals.shape[0], -1, dtype=np.int64)
    found = at < flagged.size
    onset[found] = flagged[at[found]]
    # a flagged sample after the contact's end (and tolerance) belongs to a later contact
    late = found & (time[onset] > intervals[:, 1] + tolerance + _SLACK)
    onset[late] = -1
    return onset


def select_contacts(
    intervals,
    *,
    reference_bounds=REFERENCE_BOUNDS,
    not_before: float | None = None,
    max_contacts: int | None = MAX_CONTACTS,
) -> list[str | None]:
    """Apply the paper's contact rules in order and say why each dropped contact was dropped.

    1. A contact starting before ``not_before`` is dropped.
    2. The first remaining contact is the reference, always kept; a later one whose duration
       lies outside ``[lower, upper] x`` the reference's is dropped (bounds inclusive, 1 ns
       of slack).
    3. Of the contacts left, those after the first ``max_contacts`` are dropped.

    Parameters
    ----------
    intervals : array-like of shape (n_contacts, 2)
        ``[start, end]`` of each contact in time order, as :func:`contact_intervals` returns.
    reference_bounds : (float, float), default=(0.85, 1.2)
        ``(lower, upper)`` multipliers of the reference duration, ``0 <= lower <= upper``.
    not_before : float or None, default=None
        Absolute time (s) before which contacts are dropped; None drops none.
    max_contacts : int or None, default=3
        Most contacts kept; None keeps all.

    Returns
    -------
    list of (str or None)
        Per contact: None if kept, otherwise the reason it was dropped.

    Examples
    --------
    >>> intervals = [[0.0, 0.2], [1.0, 1.3], [2.0, 2.19], [3.0, 3.2], [4.0, 4.2]]
    >>> for reason in select_contacts(intervals):
    ...     print(reason)
    None
    duration 0.300 s outside [0.85, 1.2] x reference 0.200 s
    None
    None
    beyond max_contacts=3
    """
    intervals = _as_intervals(intervals)
    lower, upper = _check_bounds(reference_bounds)
    if max_contacts is not None and (
        isinstance(max_contacts, bool) or not isinstance(max_contacts, (int, np.integer))
        or max_contacts < 1
    ):
        raise ValueError(f"max_contacts must be None or an integer >= 1, got {max_contacts!r}")
    reasons: list[str | None] = []
    reference = None
    kept = 0
    for start, end in intervals.tolist():
        duration = end - start
        if not_before is not None and start < not_before - _SLACK:
            reasons.append(f"starts at {start:.3f} s, before start_from_time ({not_before:.3f} s)")
            continue
        if reference is None:
            reference = duration
        elif not lower * reference - _SLACK <= duration <= upper * reference + _SLACK:
            reasons.append(
                f"duration {duration:.3f} s outside [{lower:g}, {upper:g}] x reference "
                f"{reference:.3f} s"
            )
            continue
        if max_contacts is not None and kept >= max_contacts:
            reasons.append(f"beyond max_contacts={max_contacts}")
            continue
        kept += 1
        reasons.append(None)
    return reasons


def start_threshold(start_from_time: float | None, first_time: float) -> float | None:
    """Absolute time that ``meta.json``'s ``start_from_time`` stands for.

    The rule: ``None`` or ``-1`` means no threshold; a value at or after the recording's
    first sample time is an absolute time on the recording's own time base; a smaller value
    (which as an absolute time would drop nothing) counts in seconds from the first sample.
    On recordings whose time starts at 0, as simulated ones do, both readings agree.

    Parameters
    ----------
    start_from_time : float or None
        ``-1``, None or a time >= 0 (s).
    first_time : float
        Time of the recording's first robot sample (s).

    Returns
    -------
    float or None

    Examples
    --------
    >>> start_threshold(685012.5, first_time=685000.0)
    685012.5
    >>> start_threshold(12.5, first_time=685000.0)
    685012.5
    >>> start_threshold(-1, first_time=685000.0) is None
    True
    """
    if start_from_time is None or start_from_time == -1:
        return None
    if not start_from_time >= 0:
        raise ValueError(f"start_from_time must be -1 or a time >= 0, got {start_from_time!r}")
    start_from_time = float(start_from_time)
    return start_from_time if start_from_time >= first_time else first_time + start_from_time


def label_contacts(
    time,
    sensor_time,
    *,
    meta=None,
    max_gap: float = MAX_GAP,
    tolerance: float = MATCH_TOLERANCE,
    reference_bounds=None,
    start_from_time: float | None = None,
    max_contacts: int | None = MAX_CONTACTS,
) -> pd.DataFrame:
    """Find a recording's contacts, apply the paper's rules and locate each onset sample.

    Contacts come from :func:`contact_intervals`; the rules of :func:`select_contacts` are
    applied first, then a contact still kept is dropped if it starts before the first robot
    sample or has no onset sample (:func:`onset_indices`).

    Parameters
    ----------
    time : array-like of shape (n_samples,)
        Robot sample times (s), increasing.
    sensor_time : array-like of shape (n_rows,)
        Contact-sensor row times (s), sorted.
    meta : dict or None, default=None
        A recording's ``meta.json`` keys. Its non-null ``reference_duration_multiplier_lower``
        and ``_upper`` replace the default bounds, and its ``start_from_time`` (``-1`` for
        none) is used unless the arguments below are given.
    max_gap : float, default=0.050
        See :func:`contact_intervals`.
    tolerance : float, default=0.020
        See :func:`contact_mask`.
    reference_bounds : (float, float) or None, default=None
        Duration bounds relative to the reference contact; None takes them from ``meta``,
        else :data:`REFERENCE_BOUNDS` (0.85, 1.2).
    start_from_time : float or None, default=None
        Drop contacts starting before this time, read by :func:`start_threshold`; ``-1``
        means none; None takes ``meta``'s value.
    max_contacts : int or None, default=3
        Most contacts kept.

    Returns
    -------
    pandas.DataFrame
        One row per contact in time order, with the columns ``contact`` (1-based number in
        the recording, counting dropped ones), ``start``, ``end``, ``duration`` (s),
        ``onset_index`` (-1 if none), ``onset_time`` (NaN if none) and ``reason`` (None if
        kept, otherwise why it was dropped).

    Examples
    --------
    >>> import numpy as np
    >>> time = np.arange(400) * 0.005
    >>> rows = np.concatenate([np.arange(0.1, 0.3, 0.01), np.arange(1.0, 1.4, 0.01)])
    >>> table = label_contacts(time, rows)
    >>> table[["contact", "onset_index", "duration"]].round(3).values.tolist()
    [[1.0, 20.0, 0.19], [2.0, 200.0, 0.39]]
    >>> print(table.reason[1])
    duration 0.390 s outside [0.85, 1.2] x reference 0.190 s
    >>> table.reason[0] is None
    True
    """
    time = np.asarray(time, dtype=np.float64)
    if time.ndim != 1 or time.size == 0:
        raise ValueError(f"time must be 1-D with at least one sample, got shape {time.shape}")
    lower, upper, meta_start = _rules_from_meta(meta or {})
    if reference_bounds is None:
        reference_bounds = (lower, upper)
    if start_from_time is None:
        start_from_time = meta_start
    intervals = contact_intervals(sensor_time, max_gap)
    threshold = start_threshold(start_from_time, float(time[0]))
    reasons = select_contacts(
        intervals, reference_bounds=reference_bounds, not_before=threshold,
        max_contacts=max_contacts,
    )
    onset = onset_indices(time, sensor_time, intervals, tolerance)
    for i, (start, _) in enumerate(intervals.tolist()):
        if reasons[i] is None and start < time[0] - _SLACK:
            reasons[i] = f"starts at {start:.3f} s, before the first robot sample ({time[0]:.3f} s)"
        elif reasons[i] is None and onset[i] < 0:
            reasons[i] = "no robot sample in contact at or after its start"
    return pd.DataFrame(
        {
            "contact": np.arange(1, intervals.shape[0] + 1),
            "start": intervals[:, 0],
            "end": intervals[:, 1],
            "duration": intervals[:, 1] - intervals[:, 0],
            "onset_index": onset,
            "onset_time": np.where(onset >= 0, time[np.maximum(onset, 0)], np.nan),
            "reason": pd.Series(reasons, dtype=object),
        },
        columns=list(CONTACT_COLUMNS),
    )


def _as_intervals(intervals) -> np.ndarray:
    intervals = np.asarray(intervals, dtype=np.float64)
    if intervals.size == 0:
        return intervals.reshape(0, 2)
    if intervals.ndim != 2 or intervals.shape[1] != 2:
        raise ValueError(f"intervals must have shape (n_contacts, 2), got {intervals.shape}")
    return intervals


def _check_bounds(bounds) -> tuple[float, float]:
    try:
        lower, upper = (float(b) for b in bounds)
    except (TypeError, ValueError):
        raise ValueError(
            f"reference_bounds must be two numbers (lower, upper), got {bounds!r}"
        ) from None
    if not 0 <= lower <= upper < np.inf:
        raise ValueError(
            f"reference_bounds must satisfy 0 <= lower <= upper < inf, got {bounds!r}"
        )
    return lower, upper


def _rules_from_meta(meta) -> tuple[float, float, float | None]:
    """Duration bounds and start time that a recording's ``meta.json`` keys ask for."""
    bounds = []
    for key, default in zip(
        ("reference_duration_multiplier_lower", "reference_duration_multiplier_upper"),
        REFERENCE_BOUNDS,
        strict=True,
    ):
        value = meta.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise ValueError(f"meta[{key!r}] must be null or a number, got {value!r}")
        bounds.append(default if value is None else float(value))
    start = meta.get("start_from_time")
    if start is not None and (isinstance(start, bool) or not isinstance(start, (int, float))):
        raise ValueError(f"meta['start_from_time'] must be -1 or a time >= 0, got {start!r}")
    return bounds[0], bounds[1], start
