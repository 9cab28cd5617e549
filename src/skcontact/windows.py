"""Windowing of contact segments: where a contact's windows lie, and cutting them.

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

:class:`ContactWindows` is the scikit-learn transformer of the training windows:
fixed or sliding windows placed relative to the onset, described by its
:meth:`~ContactWindows.schedule`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from numbers import Integral, Real
from typing import ClassVar

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils._param_validation import Interval, StrOptions

from .utils import check_like_fit, check_series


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


def ms_to_samples(value_ms, sampling_rate, name: str) -> int:
    """Convert a duration in ms to a whole number of samples, or raise ValueError.

    Examples
    --------
    >>> ms_to_samples(15, 200, "offset_ms")
    3
    """
    if sampling_rate is None or not np.isfinite(sampling_rate) or sampling_rate <= 0:
        raise ValueError(f"sampling_rate must be a positive number of Hz, got {sampling_rate!r}")
    try:
        samples = float(value_ms) * float(sampling_rate) / 1000.0
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number of milliseconds, got {value_ms!r}") from None
    rounded = round(samples)
    if not np.isfinite(samples) or abs(samples - rounded) > 1e-6:
        period = 1000.0 / sampling_rate
        raise ValueError(
            f"{name}={value_ms!r} ms is not on the sample grid: at sampling_rate="
            f"{sampling_rate!r} Hz it must be a multiple of {period:g} ms"
        )
    return int(rounded)


class ContactWindows(TransformerMixin, BaseEstimator):
    """Cut fixed-length windows out of contact segments, relative to the contact onset.

    A contact segment is one contact's signals, ``(n_channels, n_timepoints)``, with the
    onset sample at index ``onset_index``. A window holds ``length`` samples and its
    *exclusive* right end lies ``offset_ms`` after the onset: rows
    ``[onset + o - length, onset + o)`` with ``o = offset_ms * sampling_rate / 1000``.

    * ``mode="fixed"``: one window per contact.
    * ``mode="sliding"``: the window moves right by ``step`` samples while its exclusive
      right end is at most ``horizon_ms`` after the onset, so a contact yields
      ``floor((h - o) / step) + 1`` windows, ``h = horizon_ms * sampling_rate / 1000``
      (60 at Δo = 5 ms, step 1, and the paper's 300 ms horizon).

    Windows come out contact-major: all windows of contact 0 in time order, then contact 1,
    and so on; :meth:`transform_with_index` also returns the contact each window belongs to.

    Parameters
    ----------
    length : int or None, default=40
        Window length in samples (200 ms at 200 Hz). None, with ``mode="fixed"``: the whole
        prefix — one window from the segment's first sample to ``offset_ms`` after the
        onset (``onset_index + offset`` samples), all the history a segment holds.
    offset_ms : float, default=15
        Δoffset: time from the onset to the first window's exclusive right end. Must lie on
        the sample grid (a multiple of 5 ms at 200 Hz); may be negative (windows before the
        onset, e.g. to check for leakage).
    step : int, default=1
        Δstep: samples between consecutive sliding windows.
    mode : {"sliding", "fixed"}, default="sliding"
        One window per contact, or sliding windows up to the horizon.
    horizon_ms : float, default=300
        Latest exclusive right end of a sliding window, after the onset.
    sampling_rate : float, default=200
        Samples per second of the segments.
    onset_index : int, default=40
        Index of the onset sample within each segment (40 = 200 ms of history at 200 Hz).

    Examples
    --------
    >>> import numpy as np
    >>> X = np.zeros((2, 21, 100), dtype=np.float32)   # 2 contacts, onset at index 40
    >>> windows, contact = ContactWindows(offset_ms=15, step=1).transform_with_index(X)
    >>> windows.shape, contact[:3].tolist(), contact[-1].item()
    ((116, 21, 40), [0, 0, 0], 1)
    >>> ContactWindows(mode="fixed").fit_transform(X).shape
    (2, 21, 40)
    """

    def __init__(
        self,
        length=40,
        offset_ms=15,
        step=1,
        mode="sliding",
        horizon_ms=300,
        sampling_rate=200,
        onset_index=40,
    ):
        self.length = length
        self.offset_ms = offset_ms
        self.step = step
        self.mode = mode
        self.horizon_ms = horizon_ms
        self.sampling_rate = sampling_rate
        self.onset_index = onset_index

    _parameter_constraints: ClassVar[dict] = {
        "length": [Interval(Integral, 1, None, closed="left"), None],
        "offset_ms": [Real],
        "step": [Interval(Integral, 1, None, closed="left")],
        "mode": [StrOptions({"sliding", "fixed"})],
        "horizon_ms": [Real],
        "sampling_rate": [Interval(Real, 0, None, closed="neither")],
        "onset_index": [Interval(Integral, 0, None, closed="left")],
    }

    # -- geometry -----------------------------------------------------------------------
    def schedule(self, n_windows: int | None = None, step: int | None = None) -> WindowSchedule:
        """The windows these parameters cut, as a :class:`~skcontact.windows.WindowSchedule`.

        Validates the parameters. With ``n_windows`` and ``step``, the same windows
        (length, Δoffset, onset) with another count and spacing — the voting windows of a
        :class:`MajorityVote` (N_p, stride).

        Examples
        --------
        >>> ContactWindows(offset_ms=15, step=4).schedule().n_windows
        15
        >>> ContactWindows().schedule(n_windows=15, step=3).latency_ms(15)
        225.0
        """
        self._validate_params()
        offset = ms_to_samples(self.offset_ms, self.sampling_rate, "offset_ms")
        length = self.length
        if length is None:  # the whole prefix: from the segment's start to the window's end
            if self.mode != "fixed":
                raise ValueError(
                    "length=None (one window holding everything from the segment's start to "
                    "offset_ms after the onset) needs mode='fixed'; sliding windows need an "
                    "integer length"
                )
            length = self.onset_index + offset
        if self.mode == "fixed":
            step_, count = 1, 1
        else:
            horizon = ms_to_samples(self.horizon_ms, self.sampling_rate, "horizon_ms")
            if offset > horizon:
                raise ValueError(
                    f"offset_ms={self.offset_ms!r} lies after horizon_ms={self.horizon_ms!r}: "
                    "sliding windows need offset_ms <= horizon_ms"
                )
            step_, count = self.step, (horizon - offset) // self.step + 1
        return WindowSchedule(  # checks the integers (booleans are refused there)
            length=length, offset=offset,
            step=step_ if step is None else step,
            n_windows=count if n_windows is None else n_windows,
            onset_index=self.onset_index, sampling_rate=float(self.sampling_rate),
        )

    def n_windows(self) -> int:
        """Number of windows per contact for the current parameters."""
        return self.schedule().n_windows

    def window_ends_ms(self) -> np.ndarray:
        """Exclusive right end of each window of a contact, in ms after the onset."""
        return self.schedule().ends_ms()

    def window_view(self, X, n_windows: int, step: int, *, context: str = "") -> np.ndarray:
        """Read-only, zero-copy view of ``n_windows`` windows per contact, ``step`` apart.

        ``self.schedule(n_windows, step).cut(X)``: the first window's exclusive right end
        lies ``offset_ms`` after the onset, the k-th ``k * step`` samples later, whatever
        ``mode`` and ``horizon_ms`` say.

        Parameters
        ----------
        X : array of shape (n_contacts, n_channels, n_timepoints)
            Contact segments (already validated 3-D float array).
        n_windows, step : int
            Number of windows per contact and their spacing in samples.
        context : str
            Names the parameters that asked for these windows, for error messages.

        Returns
        -------
        ndarray of shape (n_contacts, n_windows, n_channels, length)
        """
        return self.schedule(n_windows, step).cut(X, context)

    # -- transformer API ----------------------------------------------------------------
    def fit(self, X, y=None):
        """Check the parameters and that the segments ``X`` hold the requested windows.

        Parameters
        ----------
        X : array-like of shape (n_contacts, n_channels, n_timepoints)
            Contact segments; 2-D input is read as univariate ``(n_contacts, n_timepoints)``.
        y : ignored

        Returns
        -------
        self

        Attributes
        ----------
        schedule_ : WindowSchedule
            The validated windows, used by :meth:`transform` from then on.
        n_features_in_ : int
        """
        X3, n_features, _ = check_series(X)
        schedule = self.schedule()
        schedule.check(X3.shape[-1], self._context())
        self.schedule_ = schedule
        self.n_features_in_ = n_features
        return self

    def transform(self, X):
        """Return the windows of every contact, contact-major.

        Parameters
        ----------
        X : array-like of shape (n_contacts, n_channels, n_timepoints)
            Contact segments (2-D input: univariate series, and 2-D windows come out).

        Returns
        -------
        ndarray of shape (n_contacts * n_windows, n_channels, length)
            A view of ``X`` when the layout allows it (fixed mode), else a copy.
        """
        return self.transform_with_index(X)[0]

    def transform_with_index(self, X):
        """Return the windows and, for each window, the index of its contact.

        Returns
        -------
        windows : ndarray of shape (n_contacts * n_windows, n_channels, length)
            2-D ``(n_contacts * n_windows, length)`` for 2-D input.
        contact_index : ndarray of int of shape (n_contacts * n_windows,)
        """
        X3, _, univariate = check_like_fit(self, X)
        schedule = getattr(self, "schedule_", None) or self.schedule()  # fit is optional
        view = schedule.cut(X3, self._context())
        n_contacts, n, n_channels, length = view.shape
        windows = view.reshape(n_contacts * n, n_channels, length)
        contact_index = np.repeat(np.arange(n_contacts), n)
        return (windows[:, 0, :] if univariate else windows), contact_index

    def _context(self) -> str:
        if self.mode == "fixed":
            return f"mode='fixed', offset_ms={self.offset_ms!r}"
        return (
            f"mode='sliding', offset_ms={self.offset_ms!r}, step={self.step!r}, "
            f"horizon_ms={self.horizon_ms!r}"
        )

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.requires_fit = False
        tags.transformer_tags.preserves_dtype = ["float64", "float32"]
        return tags
