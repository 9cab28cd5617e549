"""Windowing of contact segments: fixed or sliding windows placed relative to the onset."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin

from ._validation import check_choice, check_int, check_like_fit, check_series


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
    length : int, default=40
        Window length in samples (200 ms at 200 Hz).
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

    # -- geometry -----------------------------------------------------------------------
    def _geometry(self) -> tuple[int, int, int, int]:
        """Validated ``(length, offset, step, n_windows)`` in samples."""
        length = check_int(self.length, "length", minimum=1)
        check_int(self.onset_index, "onset_index", minimum=0)
        mode = check_choice(self.mode, "mode", ("sliding", "fixed"))
        offset = ms_to_samples(self.offset_ms, self.sampling_rate, "offset_ms")
        if mode == "fixed":
            return length, offset, 1, 1
        step = check_int(self.step, "step", minimum=1)
        horizon = ms_to_samples(self.horizon_ms, self.sampling_rate, "horizon_ms")
        if offset > horizon:
            raise ValueError(
                f"offset_ms={self.offset_ms!r} lies after horizon_ms={self.horizon_ms!r}: "
                "sliding windows need offset_ms <= horizon_ms"
            )
        return length, offset, step, (horizon - offset) // step + 1

    def n_windows(self) -> int:
        """Number of windows per contact for the current parameters."""
        return self._geometry()[3]

    def window_ends_ms(self) -> np.ndarray:
        """Exclusive right end of each window of a contact, in ms after the onset."""
        _, offset, step, n = self._geometry()
        return (offset + step * np.arange(n)) * 1000.0 / self.sampling_rate

    def window_view(self, X, n_windows: int, step: int, *, context: str = "") -> np.ndarray:
        """Read-only, zero-copy view of ``n_windows`` windows per contact, ``step`` apart.

        The first window's exclusive right end lies ``offset_ms`` after the onset, the
        k-th ``k * step`` samples later, whatever ``mode`` and ``horizon_ms`` say; this is
        the primitive behind :meth:`transform` and behind the windows a voter reads.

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
        length, offset, _, _ = self._geometry()
        onset = self.onset_index
        start = onset + offset - length
        stop = onset + offset + (n_windows - 1) * step
        n_timepoints = X.shape[-1]
        why = f" ({context})" if context else ""
        if start < 0:
            raise ValueError(
                f"segments are too short before the onset: a window of length={length} "
                f"ending offset_ms={self.offset_ms!r} after the onset starts "
                f"{length - offset} samples before it, but onset_index={onset} leaves only "
                f"{onset}{why}"
            )
        if stop > n_timepoints:
            needed_ms = (stop - onset) * 1000.0 / self.sampling_rate
            have_ms = (n_timepoints - onset) * 1000.0 / self.sampling_rate
            raise ValueError(
                f"segments are too short after the onset: the windows need {stop - onset} "
                f"samples ({needed_ms:g} ms) after onset_index={onset}, but segments of "
                f"n_timepoints={n_timepoints} hold {n_timepoints - onset} ({have_ms:g} ms)"
                f"{why}; extract longer segments or ask for fewer/earlier windows"
            )
        span = X[:, :, start:stop]
        view = np.lib.stride_tricks.sliding_window_view(span, length, axis=2)
        # (n, C, positions, L) -> every step-th position -> (n, windows, C, L)
        return view[:, :, ::step].transpose(0, 2, 1, 3)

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
        """
        X3, n_features, _ = check_series(X)
        self._windows(X3)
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
        windows, contact_index = self._windows(X3)
        return (windows[:, 0, :] if univariate else windows), contact_index

    def _windows(self, X3):
        _, _, step, n = self._geometry()
        view = self.window_view(X3, n, step, context=self._context())
        n_contacts, _, n_channels, length = view.shape
        windows = view.reshape(n_contacts * n, n_channels, length)
        return windows, np.repeat(np.arange(n_contacts), n)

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
