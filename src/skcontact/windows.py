"""Windowing of contact segments: fixed or sliding windows placed relative to the onset."""

from __future__ import annotations

from numbers import Integral, Real
from typing import ClassVar

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin

from .geometry import WindowSchedule
from .utils import Interval, StrOptions, check_like_fit, check_series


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
        """The windows these parameters cut, as a :class:`~skcontact.geometry.WindowSchedule`.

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
