"""Where a contact's windows lie: one schedule for the training windows and the vote.

A :class:`WindowSchedule` says, in samples, which windows of a contact segment are read:
``n_windows`` windows of ``length`` samples, the first ending (exclusively) ``offset``
samples after the onset, each next one ``step`` samples later. The same object describes

* the training windows of :class:`~skcontact.ContactWindows` (``step`` = Δstep, up to the
  horizon), from :meth:`ContactWindows.schedule() <skcontact.ContactWindows.schedule>`;
* the voting windows of a :class:`~skcontact.ContactClassifier` (``step`` = the vote's
  stride, ``n_windows`` = N_p), its fitted ``decision_schedule_``: what ``predict`` reads
  offline, what :class:`~skcontact.deployment.StreamingClassifier` predicts on online, and
  when each decision is due (:meth:`WindowSchedule.latency_ms`).

It is a plain value (frozen, validated when built): cutting and checking never re-read
estimator parameters.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class WindowSchedule:
    """A contact's windows, in samples relative to the onset.

    Window k (k = 0 … ``n_windows`` - 1) holds the rows
    ``[onset_index + offset + k * step - length, onset_index + offset + k * step)`` of a
    segment: its exclusive right end lies ``offset + k * step`` samples after the onset.

    Parameters
    ----------
    length : int
        Samples per window (>= 1).
    offset : int
        Exclusive right end of the first window, in samples after the onset (may be 0 or
        negative).
    step : int
        Samples between consecutive windows (>= 1).
    n_windows : int
        Windows per contact (>= 1).
    onset_index : int
        Index of the onset sample in a segment (>= 0).
    sampling_rate : float
        Samples per second (> 0).

    Examples
    --------
    >>> import numpy as np
    >>> schedule = WindowSchedule(length=40, offset=3, step=3, n_windows=15, onset_index=40,
    ...                           sampling_rate=200.0)
    >>> schedule.ends_ms()[[0, -1]].tolist(), schedule.latency_ms(15)
    ([15.0, 225.0], 225.0)
    >>> schedule.cut(np.zeros((2, 21, 100), dtype="float32")).shape
    (2, 15, 21, 40)
    >>> schedule.fits(80), schedule.max_windows(100)
    (False, 20)
    """

    length: int
    offset: int
    step: int
    n_windows: int
    onset_index: int
    sampling_rate: float

    def __post_init__(self):
        for name, minimum in (("length", 1), ("step", 1), ("n_windows", 1), ("onset_index", 0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise ValueError(f"{name} must be an integer, got {value!r}")
            if value < minimum:
                raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
        if not np.isfinite(self.sampling_rate) or self.sampling_rate <= 0:
            raise ValueError(f"sampling_rate must be > 0 Hz, got {self.sampling_rate!r}")

    # -- where the windows are ----------------------------------------------------------
    @property
    def period_ms(self) -> float:
        """Sampling period in ms."""
        return 1000.0 / self.sampling_rate

    @property
    def start(self) -> int:
        """First row of a segment the windows read (the first window's first row)."""
        return self.onset_index + self.offset - self.length

    @property
    def stop(self) -> int:
        """Exclusive end row of the last window (the segment must hold this many rows)."""
        return self.onset_index + self.offset + (self.n_windows - 1) * self.step

    def ends(self) -> np.ndarray:
        """Exclusive right end of each window, in samples after the onset."""
        return self.offset + self.step * np.arange(self.n_windows)

    def ends_ms(self) -> np.ndarray:
        """Exclusive right end of each window, in ms after the onset."""
        return self.ends() * self.period_ms

    def latency_ms(self, n_used, model_time_ms: float = 0.0):
        """Time from the onset to a decision on the first ``n_used`` windows, in ms.

        The ``n_used``-th window is complete ``offset + (n_used - 1) * step`` samples after
        the onset, and its prediction takes ``model_time_ms``. ``n_used`` may be an array
        (one per contact).
        """
        latency = (self.offset + (np.asarray(n_used) - 1) * self.step) * self.period_ms
        latency = latency + model_time_ms
        return float(latency) if np.ndim(latency) == 0 else latency

    def with_windows(self, n_windows: int | None = None, step: int | None = None):
        """The same windows with another count or spacing (e.g. a vote's N_p and stride)."""
        return replace(
            self,
            n_windows=self.n_windows if n_windows is None else n_windows,
            step=self.step if step is None else step,
        )

    # -- whether segments hold them -----------------------------------------------------
    def fits(self, n_timepoints: int) -> bool:
        """Whether segments of ``n_timepoints`` samples hold every window."""
        return self.start >= 0 and self.stop <= n_timepoints

    def max_windows(self, n_timepoints: int) -> int:
        """Most windows of this step that segments of ``n_timepoints`` hold (0 if none)."""
        room = n_timepoints - self.onset_index - self.offset
        if self.start < 0 or room < 0:
            return 0
        return room // self.step + 1

    def check(self, n_timepoints: int, context: str = "") -> None:
        """Raise ValueError, saying what is missing, unless the segments hold every window.

        Parameters
        ----------
        n_timepoints : int
            Length of the segments.
        context : str
            Names the parameters that asked for these windows, for the message.
        """
        why = f" ({context})" if context else ""
        offset_ms = self.offset * self.period_ms
        if self.start < 0:
            raise ValueError(
                f"segments are too short before the onset: a window of length={self.length} "
                f"ending offset_ms={offset_ms:g} after the onset starts "
                f"{self.length - self.offset} samples before it, but onset_index="
                f"{self.onset_index} leaves only {self.onset_index}{why}"
            )
        if self.stop > n_timepoints:
            needed, have = self.stop - self.onset_index, n_timepoints - self.onset_index
            raise ValueError(
                f"segments are too short after the onset: the windows need {needed} samples "
                f"({needed * self.period_ms:g} ms) after onset_index={self.onset_index}, but "
                f"segments of n_timepoints={n_timepoints} hold {have} "
                f"({have * self.period_ms:g} ms){why}; extract longer segments or ask for "
                "fewer/earlier windows"
            )

    # -- cutting ------------------------------------------------------------------------
    def cut(self, X, context: str = "") -> np.ndarray:
        """Read-only, zero-copy view of every contact's windows.

        Parameters
        ----------
        X : ndarray of shape (n_contacts, n_channels, n_timepoints)
            Contact segments (a validated 3-D array).
        context : str
            For the error message of :meth:`check`.

        Returns
        -------
        ndarray of shape (n_contacts, n_windows, n_channels, length)
        """
        self.check(X.shape[-1], context)
        span = X[:, :, self.start : self.stop]
        view = np.lib.stride_tricks.sliding_window_view(span, self.length, axis=2)
        # (n, C, positions, L) -> every step-th position -> (n, windows, C, L)
        return view[:, :, :: self.step].transpose(0, 2, 1, 3)
