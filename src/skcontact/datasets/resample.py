"""Irregular robot-state messages onto the classifier's uniform grid (200 Hz).

:func:`resample_to_grid` interpolates linearly, and leaves every grid sample strictly
inside a gap (two messages more than ``max_gap_ms`` apart) NaN, so the recording keeps its
uniform grid and sample indices stay times; :func:`resample_messages` does it for a bag
topic's messages (header stamps, with bag time where a stamp is zero) and reports what it
read, resampled and flagged (:class:`ResampleReport`, a recording's ``meta["resample"]``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .channels import N_JOINTS, SIGNALS
from .contacts import SAMPLING_RATE
from .exceptions import RosbagError
from .recording import Recording

__all__ = [
    "MAX_GAP_MS",
    "ResampleReport",
    "check_resampling",
    "resample_messages",
    "resample_to_grid",
]

#: Longest interval between two state messages (ms) that resampling interpolates across:
#: two periods of the 200 Hz classifier. A longer one is a gap (NaN samples, reported).
MAX_GAP_MS = 10.0


@dataclass(frozen=True)
class ResampleReport:
    """What :func:`~skcontact.datasets.read_rosbag` read from the state topic, resampled
    and flagged.

    Attributes
    ----------
    topic : str
        The state topic.
    n_messages : int
        State messages read.
    n_samples : int
        Samples of the recording (on the ``sampling_rate`` grid).
    sampling_rate : float
        Rate of the recording (Hz).
    median_rate : float
        1 / the median interval between messages (Hz).
    jitter_ms : float
        Standard deviation of the intervals between messages, gaps left out (ms).
    max_interval_ms : float
        Longest interval between two messages (ms).
    max_gap_ms : float
        Intervals longer than this were gaps.
    gaps : tuple of (float, float)
        Each gap's last message before and first after, in recording time (s).
    n_flagged : int
        Samples inside gaps, NaN in every signal.
    n_repeated : int
        Messages left out because their time stamp repeated an earlier message's.
    n_reordered : int
        Messages that came earlier than one before them in the bag (sorted in).
    n_bag_time : int
        Messages with a zero header stamp, placed at their bag time.
    clock_offset_ms : float
        Median (bag time - header stamp) of the state messages (0 without stamps); the
        contact rows' bag times are moved by it.

    Examples
    --------
    >>> report = ResampleReport("/state", 1001, 201, 200.0, 1000.0, 0.02, 13.0, 10.0,
    ...                         ((0.5, 0.513),), 2, 0, 0, 0, 0.4)
    >>> print(report.summary().replace("; ", ";\\n"))
    /state: 1001 messages, median 1000.0 Hz (jitter 0.020 ms), resampled to 201 samples at 200 Hz;
    1 gap > 10 ms flagged (2 samples NaN): 0.500-0.513 s
    >>> ResampleReport.from_dict(report.to_dict()) == report
    True
    """

    topic: str
    n_messages: int
    n_samples: int
    sampling_rate: float
    median_rate: float
    jitter_ms: float
    max_interval_ms: float
    max_gap_ms: float
    gaps: tuple[tuple[float, float], ...]
    n_flagged: int
    n_repeated: int
    n_reordered: int
    n_bag_time: int
    clock_offset_ms: float

    def to_dict(self) -> dict[str, Any]:
        """The report as plain JSON-able values (as ``meta["resample"]`` holds it)."""
        values = dataclasses.asdict(self)
        values["gaps"] = [list(gap) for gap in self.gaps]
        return values

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> ResampleReport:
        """The report back from :meth:`to_dict`'s values."""
        values = dict(values)
        values["gaps"] = tuple((float(a), float(b)) for a, b in values["gaps"])
        return cls(**values)

    @classmethod
    def of(cls, recording: Recording) -> ResampleReport:
        """The report of a recording :func:`~skcontact.datasets.read_rosbag` made (its
        ``meta["resample"]``)."""
        if "resample" not in recording.meta:
            raise ValueError(
                f"recording {recording.source!r} has no resampling report: it was not read "
                "from a bag by read_rosbag"
            )
        return cls.from_dict(recording.meta["resample"])

    def summary(self) -> str:
        """One line: messages, rate and jitter, the grid, and the gaps flagged."""
        line = (
            f"{self.topic}: {self.n_messages} messages, median {self.median_rate:.1f} Hz "
            f"(jitter {self.jitter_ms:.3f} ms), resampled to {self.n_samples} samples at "
            f"{self.sampling_rate:g} Hz"
        )
        notes = [
            f"{n} {what}"
            for n, what in ((self.n_repeated, "repeated stamps left out"),
                            (self.n_reordered, "out-of-order messages sorted in"),
                            (self.n_bag_time, "messages at bag time (zero stamp)"))
            if n
        ]  # fmt: skip
        if self.gaps:
            shown = ", ".join(f"{a:.3f}-{b:.3f} s" for a, b in self.gaps[:5])
            more = f" and {len(self.gaps) - 5} more" if len(self.gaps) > 5 else ""
            plural = "s" if len(self.gaps) > 1 else ""
            notes.append(
                f"{len(self.gaps)} gap{plural} > {self.max_gap_ms:g} ms flagged "
                f"({self.n_flagged} samples NaN): {shown}{more}"
            )
        else:
            notes.append(f"no gap > {self.max_gap_ms:g} ms")
        return "; ".join([line, *notes])


def resample_to_grid(time, values, *, sampling_rate: float = SAMPLING_RATE,
                     max_gap_ms: float = MAX_GAP_MS):
    """Linearly interpolate irregular samples onto a uniform grid, NaN across gaps.

    Parameters
    ----------
    time : array-like of shape (n,)
        Sample times (s), strictly increasing, at least 2.
    values : array-like of shape (n, n_channels)
        The samples.
    sampling_rate : float, default=200
        Rate of the grid (Hz); the grid starts at ``time[0]`` and ends at or before
        ``time[-1]``.
    max_gap_ms : float, default=10
        Grid points strictly between two samples more than this apart (with 1 ns of
        slack) are NaN.

    Returns
    -------
    grid : ndarray of shape (n_grid,)
        Grid times (s).
    resampled : ndarray of shape (n_grid, n_channels)
    gaps : ndarray of int, shape (n_gaps,)
        Index ``i`` of each gap (between ``time[i]`` and ``time[i + 1]``).

    Examples
    --------
    >>> t = [0.0, 0.004, 0.010, 0.030, 0.031]
    >>> grid, x, gaps = resample_to_grid(t, [[0.0], [4.0], [10.0], [30.0], [31.0]])
    >>> grid.tolist(), x[:, 0].tolist(), gaps.tolist()
    ([0.0, 0.005, 0.01, 0.015, 0.02, 0.025, 0.03], [0.0, 5.0, 10.0, nan, nan, nan, 30.0], [2])
    """
    time = np.asarray(time, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if time.ndim != 1 or time.size < 2 or values.shape[:1] != time.shape:
        raise ValueError(
            f"time must be 1-D with at least 2 samples and values (n, n_channels) with the "
            f"same n; got {time.shape} and {values.shape}"
        )
    if not np.all(np.diff(time) > 0):
        raise ValueError("time must be strictly increasing")
    check_resampling(sampling_rate, max_gap_ms)
    n_grid = math.floor((time[-1] - time[0]) * sampling_rate + 1e-9) + 1
    grid = time[0] + np.arange(n_grid) / sampling_rate
    left = np.clip(np.searchsorted(time, grid, side="right") - 1, 0, time.size - 2)
    step = time[left + 1] - time[left]
    weight = ((grid - time[left]) / step)[:, None]
    resampled = values[left] * (1.0 - weight) + values[left + 1] * weight
    is_gap = np.diff(time) > max_gap_ms / 1000.0 + 1e-9  # 1 ns of slack for rounding
    inside = is_gap[left] & (grid > time[left]) & (grid < time[left + 1])
    resampled[inside] = np.nan
    return grid, resampled, np.flatnonzero(is_gap)


def check_resampling(sampling_rate, max_gap_ms) -> None:
    """Raise a ValueError naming the parameter unless both are numbers > 0.

    Examples
    --------
    >>> check_resampling(200, 10.0)
    >>> check_resampling(200, 0)
    Traceback (most recent call last):
    ...
    ValueError: max_gap_ms must be a number > 0, got 0
    """
    for value, name in ((sampling_rate, "sampling_rate"), (max_gap_ms, "max_gap_ms")):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) or not (
            0 < value < math.inf
        ):
            raise ValueError(f"{name} must be a number > 0, got {value!r}")


def resample_messages(bag, topic: str, stamps, bag_time, signals, *,
                      sampling_rate: float = SAMPLING_RATE, max_gap_ms: float = MAX_GAP_MS):
    """Put a topic's messages onto the grid: the recording's time, signals and report.

    Each message is placed at its header stamp, or where the stamp is zero at its bag time
    moved onto the header clock by the topic's median (bag time - header stamp); the
    messages are sorted (the first of each repeated time kept) and resampled by
    :func:`resample_to_grid` from the first message on.

    Parameters
    ----------
    bag : str or path-like
        The bag the messages come from (named by the errors).
    topic : str
        Their topic (named by the errors and the report).
    stamps, bag_time : ndarray of int of shape (n,)
        Header stamps (0 where unset) and bag times of the messages, ns since the epoch.
    signals : mapping of str to ndarray of shape (n, 7)
        Every signal of :data:`~skcontact.datasets.SIGNALS`, per message.
    sampling_rate : float, default=200
        Rate of the grid (Hz).
    max_gap_ms : float, default=10
        Longest interval between messages that is interpolated across.

    Returns
    -------
    time : ndarray of shape (n_samples,)
        Grid times, s since the first message.
    columns : dict of str to ndarray of shape (n_samples, 7)
        The resampled signals.
    report : ResampleReport
    origin : int
        Time of the first message (ns since the epoch).
    offset : int
        Median (bag time - header stamp) of the stamped messages (ns; 0 without stamps).

    Raises
    ------
    RosbagError
        If fewer than 2 messages have distinct times, or the median interval between them
        is longer than ``max_gap_ms`` (the topic is published too slowly).

    Examples
    --------
    >>> stamps = 10**9 + np.arange(0, 20_000_000, 1_000_000)       # 20 ms at 1 kHz
    >>> signals = {s: np.zeros((20, 7)) for s in ("tau_J", "tau_J_d", "q", "q_d", "dq",
    ...                                           "dq_d", "tau_ext")}
    >>> time, columns, report, origin, offset = resample_messages(
    ...     "run.bag", "/state", stamps, stamps + 500_000, signals)
    >>> time.tolist(), columns["q"].shape, origin, offset, report.clock_offset_ms
    ([0.0, 0.005, 0.01, 0.015], (4, 7), 1000000000, 500000, 0.5)
    """
    zero = stamps == 0
    offset = int(np.median(bag_time[~zero] - stamps[~zero])) if np.any(~zero) else 0
    times = np.where(zero, bag_time - offset, stamps)
    order, reordered, repeated = _time_order(times)
    if order.size < 2:
        raise RosbagError(bag, f"topic {topic!r} (state_topic) has {order.size} message(s) "
                               "with distinct times; resampling needs at least 2")
    times = times[order]
    origin = int(times[0])
    time = (times - origin) / 1e9
    intervals = np.diff(times) / 1e6  # ms, from the integer stamps
    median = float(np.median(intervals))
    if median > max_gap_ms:
        raise RosbagError(
            bag, f"topic {topic!r} (state_topic) is published at {1000.0 / median:.4g} Hz "
                 f"(median interval {median:.3g} ms), slower than max_gap_ms={max_gap_ms:g} "
                 f"allows: publish the robot state at {sampling_rate:g} Hz or more (franka_ros: "
                 "franka_state_controller's publish_rate) or raise max_gap_ms"
        )
    stacked = np.concatenate([signals[s][order] for s in SIGNALS], axis=1)
    grid, resampled, gaps = resample_to_grid(time, stacked, sampling_rate=sampling_rate,
                                             max_gap_ms=max_gap_ms)
    flagged = np.isnan(resampled).all(axis=1)
    regular = intervals[np.diff(time) <= max_gap_ms / 1000.0 + 1e-9]  # as resample_to_grid
    report = ResampleReport(
        topic=topic, n_messages=int(stamps.size), n_samples=int(grid.size),
        sampling_rate=float(sampling_rate), median_rate=1000.0 / median,
        jitter_ms=float(regular.std()) if regular.size else 0.0,
        max_interval_ms=float(intervals.max()), max_gap_ms=float(max_gap_ms),
        gaps=tuple((float(time[i]), float(time[i + 1])) for i in gaps),
        n_flagged=int(flagged.sum()), n_repeated=repeated, n_reordered=reordered,
        n_bag_time=int(zero.sum()), clock_offset_ms=offset / 1e6,
    )  # fmt: skip
    columns = {s: resampled[:, i * N_JOINTS : (i + 1) * N_JOINTS] for i, s in enumerate(SIGNALS)}
    return grid, columns, report, origin, offset


def _time_order(stamps: np.ndarray) -> tuple[np.ndarray, int, int]:
    """Indices that sort the stamps, first of each repeated stamp only; counts of
    out-of-order and repeated messages."""
    reordered = int(np.sum(stamps < np.maximum.accumulate(stamps)))
    order = np.argsort(stamps, kind="stable")
    keep = np.concatenate(([True], np.diff(stamps[order]) > 0))
    return order[keep], reordered, int(np.sum(~keep))
