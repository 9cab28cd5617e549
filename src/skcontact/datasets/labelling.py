"""The paper's labelling rules: contact sensor rows -> per-sample flags and contact intervals."""

from __future__ import annotations

import numpy as np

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
