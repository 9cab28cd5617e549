"""Contact segments: a fixed span of samples around each labelled contact onset."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pandas as pd

from .channels import FEATURES, N_JOINTS, channel_names, check_features
from .labelling import MATCH_TOLERANCE, MAX_CONTACTS, MAX_GAP, label_contacts
from .recording import Recording

__all__ = [
    "FEATURES", "SAMPLING_RATE", "ContactSet", "extract_contacts", "sample_recordings",
]

#: Sampling rate (Hz) that contact segments assume.
SAMPLING_RATE = 200.0

# how far a recording's median sampling rate may lie from SAMPLING_RATE (relative)
_RATE_TOLERANCE = 0.05

META_COLUMNS = (
    "recording", "source", "motion", "setup", "label", "contact",
    "onset_time", "onset_index", "start", "end", "duration",
)  # fmt: skip
DROPPED_COLUMNS = ("recording", "source", "label", "contact", "start", "duration", "reason")


@dataclass(frozen=True, eq=False)
class ContactSet:
    """Contact segments in sktime's numpy3D layout, one labelled contact per sample.

    Parameters
    ----------
    X : ndarray of shape (n_contacts, 7 * len(features), before + after)
        Segments, float32. Channels are feature-major: joints 1..7 of the first feature,
        then of the second, ...; ``X[:, :, before]`` is the onset sample.
    meta : pandas.DataFrame
        One row per contact, with at least the columns ``recording`` (the id used as
        :attr:`groups`) and ``label``; :func:`extract_contacts` gives the columns of
        ``META_COLUMNS``.
    dropped : pandas.DataFrame
        Contacts that were found but not kept, with a ``recording`` and a ``reason`` column.
    features : tuple of str, default=("tau_J", "e", "de")
        Feature blocks of the channels, in order.
    before : int, default=40
        Samples before the onset in each segment.

    Attributes
    ----------
    y : ndarray of object, shape (n_contacts,)
        Label of each contact.
    groups : ndarray of int, shape (n_contacts,)
        Recording id of each contact, for group-aware splitters such as ``GroupKFold``.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> X = np.zeros((2, 7, 5), dtype=np.float32)
    >>> meta = pd.DataFrame({"recording": [0, 1], "label": ["human", "pvc"]})
    >>> cs = ContactSet(X=X, meta=meta, dropped=pd.DataFrame(), features=("tau_J",), before=2)
    >>> len(cs), cs.onset_index, cs.after, cs.y.tolist(), cs.groups.tolist()
    (2, 2, 3, ['human', 'pvc'], [0, 1])
    >>> cs.channel_names[:2]
    ('tau_J_1', 'tau_J_2')
    """

    X: np.ndarray
    meta: pd.DataFrame
    dropped: pd.DataFrame
    features: tuple[str, ...] = ("tau_J", "e", "de")
    before: int = 40

    #: Sampling rate of the segments (Hz).
    sampling_rate: ClassVar[float] = SAMPLING_RATE

    def __post_init__(self):
        features = check_features(self.features)
        object.__setattr__(self, "features", features)
        X = np.asarray(self.X, dtype=np.float32)
        if X.ndim != 3 or X.shape[1] != N_JOINTS * len(features):
            raise ValueError(
                f"X must have shape (n_contacts, {N_JOINTS * len(features)}, n_timepoints) for "
                f"features {features}, got {X.shape}"
            )
        object.__setattr__(self, "X", X)
        _check_count("before", self.before)
        if not self.before < X.shape[2]:
            raise ValueError(
                f"before={self.before} must be smaller than the segment length {X.shape[2]}"
            )
        missing = {"recording", "label"} - set(self.meta.columns)
        if missing or len(self.meta) != X.shape[0]:
            raise ValueError(
                f"meta must have one row per contact ({X.shape[0]}) and the columns "
                f"'recording' and 'label'; got {len(self.meta)} rows, missing {sorted(missing)}"
            )

    def __len__(self) -> int:
        return int(self.X.shape[0])

    def __repr__(self) -> str:
        classes = dict(sorted(pd.Series(self.y).value_counts().items()))
        return (
            f"ContactSet(n_contacts={len(self)}, channels={self.X.shape[1]}, "
            f"timepoints={self.X.shape[2]}, before={self.before}, classes={classes}, "
            f"recordings={self.meta['recording'].nunique()}, dropped={len(self.dropped)})"
        )

    @property
    def y(self) -> np.ndarray:
        """Label of each contact (n_contacts,)."""
        return self.meta["label"].to_numpy(dtype=object)

    @property
    def groups(self) -> np.ndarray:
        """Recording id of each contact (n_contacts,)."""
        return self.meta["recording"].to_numpy(dtype=np.int64)

    @property
    def onset_index(self) -> int:
        """Position of the onset sample along the time axis (= ``before``)."""
        return self.before

    @property
    def after(self) -> int:
        """Samples from the onset on (onset included) in each segment."""
        return int(self.X.shape[2]) - self.before

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Name of each channel, e.g. ``"tau_J_1"`` ... ``"de_7"``."""
        return channel_names(self.features)

    def subset(self, index) -> ContactSet:
        """The contacts selected by a boolean mask, integer indices or a slice.

        ``dropped`` keeps the rows of the recordings that still have contacts.

        Examples
        --------
        >>> import numpy as np, pandas as pd
        >>> meta = pd.DataFrame({"recording": [0, 0, 1], "label": ["a", "a", "b"]})
        >>> dropped = pd.DataFrame({"recording": [1], "reason": ["beyond max_contacts=3"]})
        >>> cs = ContactSet(np.zeros((3, 7, 4)), meta, dropped, features=("q",), before=1)
        >>> part = cs.subset(cs.y == "a")
        >>> len(part), part.groups.tolist(), len(part.dropped)
        (2, [0, 0], 0)
        """
        rows = np.arange(len(self))[index]
        meta = self.meta.iloc[rows].reset_index(drop=True)
        dropped = self.dropped
        if "recording" in dropped.columns:
            keep = dropped["recording"].isin(meta["recording"])
            dropped = dropped[keep].reset_index(drop=True)
        return ContactSet(self.X[rows], meta, dropped, self.features, self.before)

    def sample_recordings(self, per_class: int, random_state=None) -> ContactSet:
        """The contacts of ``per_class`` randomly chosen recordings of each class.

        See :func:`sample_recordings`; a quick, class-balanced part of a set.

        Examples
        --------
        >>> import numpy as np, pandas as pd
        >>> meta = pd.DataFrame({"recording": [0, 0, 1, 2, 3], "label": list("aabbb")})
        >>> cs = ContactSet(np.zeros((5, 7, 4)), meta, pd.DataFrame(), ("q",), before=1)
        >>> part = cs.sample_recordings(1, random_state=0)
        >>> sorted(part.y.tolist()).count("b"), len(set(part.groups.tolist()))
        (1, 2)
        """
        return self.subset(sample_recordings(self.y, self.groups, per_class, random_state))

    @classmethod
    def concat(cls, sets: Iterable[ContactSet]) -> ContactSet:
        """Join sets of the same layout, as coming from different recordings.

        The recording ids of each set are shifted past those of the sets before it, so
        that ids stay unique. To join parts of one set, use :meth:`subset` instead.

        Examples
        --------
        >>> import numpy as np, pandas as pd
        >>> meta = pd.DataFrame({"recording": [0, 1], "label": ["a", "b"]})
        >>> cs = ContactSet(np.zeros((2, 7, 4)), meta, pd.DataFrame(), ("q",), before=1)
        >>> ContactSet.concat([cs, cs]).groups.tolist()
        [0, 1, 2, 3]
        """
        sets = list(sets)
        if not sets:
            raise ValueError("concat needs at least one ContactSet")
        first = sets[0]
        for other in sets[1:]:
            if (other.features, other.before, other.X.shape[2]) != (
                first.features,
                first.before,
                first.X.shape[2],
            ):
                raise ValueError(
                    "ContactSets to concat must share features, before and length; got "
                    f"{first.features, first.before, first.X.shape[2]} and "
                    f"{other.features, other.before, other.X.shape[2]}"
                )
        metas, droppeds, offset = [], [], 0
        for s in sets:
            ids = [s.meta["recording"].to_numpy()]
            meta = s.meta.assign(recording=s.meta["recording"] + offset)
            dropped = s.dropped
            if "recording" in dropped.columns:
                ids.append(dropped["recording"].to_numpy())
                dropped = dropped.assign(recording=dropped["recording"] + offset)
            metas.append(meta)
            droppeds.append(dropped)
            ids = np.concatenate(ids)
            offset += int(ids.max()) + 1 if ids.size else 0
        return cls(
            np.concatenate([s.X for s in sets]),
            pd.concat(metas, ignore_index=True),
            pd.concat(droppeds, ignore_index=True),
            first.features,
            first.before,
        )


def sample_recordings(y, groups, per_class: int, random_state=None) -> np.ndarray:
    """Boolean mask of the contacts of ``per_class`` random recordings of each class.

    The recordings of a class are those holding a contact of that class; a class with
    fewer recordings gives all of them.

    Parameters
    ----------
    y, groups : array-like of shape (n_contacts,)
        Label and recording of each contact.
    per_class : int
        Recordings to keep per class (>= 1).
    random_state : int, numpy Generator or None
        Seeds the choice.

    Returns
    -------
    ndarray of bool, shape (n_contacts,)

    Examples
    --------
    >>> sample_recordings(["a", "a", "b", "b"], [0, 1, 2, 3], 1, random_state=0).sum()
    np.int64(2)
    """
    _check_count("per_class", per_class)
    y, groups = np.asarray(y), np.asarray(groups)
    rng = np.random.default_rng(random_state)
    keep = [
        rng.choice(recordings, min(per_class, len(recordings)), replace=False)
        for recordings in (np.unique(groups[y == label]) for label in np.unique(y))
    ]
    return np.isin(groups, np.concatenate(keep))


def extract_contacts(
    recordings,
    before: int = 40,
    after: int = 60,
    features=("tau_J", "e", "de"),
    max_contacts: int | None = MAX_CONTACTS,
    *,
    max_gap: float = MAX_GAP,
    tolerance: float = MATCH_TOLERANCE,
    reference_bounds=None,
) -> ContactSet:
    """Cut a segment around the onset of every labelled contact of the recordings.

    Contacts and onsets follow the paper's rules (:func:`~skcontact.datasets.label_contacts`,
    with each recording's ``meta`` for the duration bounds and start time). A kept contact
    whose segment would run past the recording's start or end, or holds a NaN or inf value
    of the features (a gap :func:`~skcontact.datasets.read_rosbag` flagged, say), is
    dropped too. Every dropped contact is listed in :attr:`ContactSet.dropped` with its
    reason.

    Parameters
    ----------
    recordings : Recording or iterable of Recording
        Real or simulated recordings sampled at 200 Hz.
    before : int, default=40
        Samples before the onset in each segment.
    after : int, default=60
        Samples from the onset on (the onset included) in each segment.
    features : sequence of str, default=("tau_J", "e", "de")
        Feature blocks, each 7 channels (joints 1..7), from :data:`FEATURES`:
        a signal of the recording, ``"e"`` (``q_d - q``) or ``"de"`` (``dq_d - dq``).
    max_contacts : int or None, default=3
        Most contacts kept per recording.
    max_gap, tolerance : float
        Sensor-row gap that ends a contact, and the 20 ms matching window (s).
    reference_bounds : (float, float) or None, default=None
        Duration bounds relative to each recording's first contact; None takes them from
        the recording's meta, else (0.85, 1.2).

    Returns
    -------
    ContactSet
        ``groups`` (and ``meta["recording"]``) is the position of the recording in
        ``recordings`` (0-based); ``meta["source"]`` names where it came from.

    Raises
    ------
    ValueError
        If a parameter is invalid, or a recording is not sampled at about 200 Hz (the
        median sample step within 5 % of 5 ms).

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.datasets import Recording
    >>> n = 400
    >>> t = np.arange(n) * 0.005
    >>> z = np.zeros((n, 7))
    >>> rows = np.concatenate([np.arange(0.5, 0.7, 0.01), np.arange(1.9, 2.1, 0.01)])
    >>> rec = Recording(time=t, tau_J=z, tau_J_d=z, q=z, q_d=z, dq=z, dq_d=z, tau_ext=z,
    ...                 sensor_time=rows, label="human", source="demo")
    >>> cs = extract_contacts([rec])
    >>> cs.X.shape, cs.y.tolist(), cs.meta.onset_index.tolist()
    ((1, 21, 100), ['human'], [100])
    >>> print(cs.dropped.reason[0])
    needs 60 samples from onset on, has 20
    """
    if isinstance(recordings, Recording):
        recordings = [recordings]
    _check_count("before", before)
    _check_count("after", after)
    features = check_features(features)
    segments, kept, dropped = [], [], []
    for r, rec in enumerate(recordings):
        if not isinstance(rec, Recording):
            raise TypeError(f"recordings[{r}] must be a Recording, got {type(rec).__name__}")
        _check_sampling(rec, r)
        table = label_contacts(
            rec.time,
            rec.sensor_time,
            meta=rec.meta,
            max_gap=max_gap,
            tolerance=tolerance,
            reference_bounds=reference_bounds,
            max_contacts=max_contacts,
        )
        signals = None
        for c in table.itertuples(index=False):
            reason, onset = c.reason, int(c.onset_index)
            if reason is None and onset < before:
                reason = f"needs {before} samples before onset, has {onset}"
            elif reason is None and rec.n_samples - onset < after:
                reason = f"needs {after} samples from onset on, has {rec.n_samples - onset}"
            if reason is None:
                if signals is None:
                    signals = np.concatenate([rec.feature(f) for f in features], axis=1)
                segment = signals[onset - before : onset + after]
                reason = _non_finite(segment, onset - before)
            if reason is not None:
                dropped.append((r, rec.source, rec.label, c.contact, c.start, c.duration, reason))
                continue
            segments.append(segment.T)
            kept.append(
                (r, rec.source, rec.motion, rec.setup, rec.label, c.contact, c.onset_time,
                 onset, c.start, c.end, c.duration)
            )  # fmt: skip
    n_channels = N_JOINTS * len(features)
    X = (
        np.stack(segments).astype(np.float32)
        if segments
        else np.empty((0, n_channels, before + after), dtype=np.float32)
    )
    return ContactSet(
        X=X,
        meta=_frame(kept, META_COLUMNS),
        dropped=_frame(dropped, DROPPED_COLUMNS),
        features=features,
        before=before,
    )


def _frame(rows, columns) -> pd.DataFrame:
    """A table of ``rows`` whose integer columns stay integer when it is empty."""
    frame = pd.DataFrame(rows, columns=list(columns))
    ints = {c: np.int64 for c in ("recording", "contact", "onset_index") if c in columns}
    return frame.astype(ints)


def _non_finite(segment: np.ndarray, first: int) -> str | None:
    """Why a segment cannot be kept if it holds NaN or inf (e.g. a gap a reader flagged)."""
    bad = ~np.isfinite(segment).all(axis=1)
    if not bad.any():
        return None
    where = np.flatnonzero(bad) + first
    return (f"segment holds non-finite values (NaN/inf) at {where.size} sample(s), "
            f"{where[0]}-{where[-1]} (a gap in the recording?)")


def _check_count(name: str, value) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {value!r}")


def _check_sampling(rec: Recording, r: int) -> None:
    """Raise unless the recording's median sample step is about 1 / SAMPLING_RATE."""
    name = f"recording {r} (source={rec.source!r}, setup={rec.setup!r})"
    if rec.n_samples < 2:
        raise ValueError(f"{name} has {rec.n_samples} sample(s); its sampling rate is unknown")
    rate = 1.0 / float(np.median(np.diff(rec.time)))
    if abs(rate - SAMPLING_RATE) > _RATE_TOLERANCE * SAMPLING_RATE:
        raise ValueError(
            f"{name} is sampled at about {rate:.4g} Hz (median step); contact segments need "
            f"{SAMPLING_RATE:g} Hz within {_RATE_TOLERANCE:.0%}"
        )
