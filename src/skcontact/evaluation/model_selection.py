"""Model selection on contacts: every split holds out whole recordings."""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.model_selection import StratifiedGroupKFold, cross_validate
from sklearn.utils.validation import column_or_1d

from ..utils import check_int, seed_from


def recording_cv(n_splits=5, random_state=None) -> StratifiedGroupKFold:
    """Cross-validation splitter that holds out whole recordings, stratified by class.

    Pass the recording ids as ``groups`` to its ``split`` (or to
    :func:`cross_validate_contacts`, scikit-learn's ``cross_validate``,
    ``GridSearchCV.fit``).

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.evaluation import recording_cv
    >>> groups = np.repeat(np.arange(6), 3); y = np.repeat([0, 1, 0, 1, 0, 1], 3)
    >>> for train, test in recording_cv(3, random_state=0).split(groups, y, groups):
    ...     assert not set(groups[train]) & set(groups[test])
    """
    return StratifiedGroupKFold(
        n_splits=check_int(n_splits, "n_splits", minimum=2),
        shuffle=random_state is not None,
        random_state=random_state,
    )


class RepeatedRecordingCV:
    """Repeated grouped cross-validation: :func:`recording_cv` ``n_repeats`` times, the
    recordings shuffled differently each time.

    One k-fold split of a few dozen recordings is one draw of many: its accuracy varies
    with which recordings land together. Repeating with other shuffles and averaging
    tells a real difference between two configurations from that luck. Folds come
    repeat by repeat (``n_splits`` each); every fold holds out whole recordings,
    stratified by class.

    Parameters
    ----------
    n_splits : int, default=5
        Folds per repeat (>= 2).
    n_repeats : int, default=3
        Repeats (>= 1).
    random_state : int, numpy.random.Generator or None, default=0
        Seed of the shuffles (None: unseeded).

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.evaluation import RepeatedRecordingCV
    >>> groups = np.repeat(np.arange(12), 2); y = groups % 3
    >>> cv = RepeatedRecordingCV(n_splits=3, n_repeats=2, random_state=0)
    >>> cv.get_n_splits()
    6
    >>> folds = list(cv.split(groups, y, groups))
    >>> all(not set(groups[train]) & set(groups[test]) for train, test in folds)
    True
    >>> [sorted(np.concatenate([test for _, test in folds[3 * r: 3 * r + 3]])) == list(
    ...     range(24)) for r in (0, 1)]  # each repeat's test folds cover every contact once
    [True, True]
    """

    def __init__(self, n_splits=5, n_repeats=3, random_state=0):
        self.n_splits = n_splits
        self.n_repeats = n_repeats
        self.random_state = random_state

    def get_n_splits(self, X=None, y=None, groups=None) -> int:
        """Number of folds over all repeats."""
        return check_int(self.n_splits, "n_splits", minimum=2) * check_int(
            self.n_repeats, "n_repeats", minimum=1)

    def split(self, X, y, groups):
        """Train / test indices of every fold of every repeat (``groups`` required)."""
        if groups is None:
            raise ValueError("groups (the recording of each contact) is required: contacts of "
                             "one recording must not land on both sides of a split")
        n_repeats = check_int(self.n_repeats, "n_repeats", minimum=1)
        rng = np.random.default_rng(seed_from(self.random_state))
        for _ in range(n_repeats):
            splitter = recording_cv(self.n_splits, int(rng.integers(2**31)))
            yield from splitter.split(X, y, groups)

    def __repr__(self) -> str:
        return (f"RepeatedRecordingCV(n_splits={self.n_splits}, n_repeats={self.n_repeats}, "
                f"random_state={self.random_state!r})")


def recording_folds(y, groups, n_splits=5, random_state=None) -> np.ndarray:
    """Fold number of each contact for :func:`recording_cv`'s folds, as one array.

    Tools that split without ``groups`` — sktime's ``evaluate`` calls ``cv.split(X)`` —
    still split by recording with ``PredefinedSplit(recording_folds(y, groups))``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.model_selection import PredefinedSplit
    >>> from skcontact.evaluation import recording_folds
    >>> groups = np.repeat(np.arange(6), 2); y = np.repeat([0, 1, 2, 0, 1, 2], 2)
    >>> folds = recording_folds(y, groups, n_splits=2, random_state=0)
    >>> all(len(set(folds[groups == g])) == 1 for g in groups)
    True
    >>> PredefinedSplit(folds).get_n_splits()
    2
    """
    y = column_or_1d(y)
    groups = column_or_1d(groups)
    folds = np.full(len(y), -1)
    splitter = recording_cv(n_splits, random_state)
    for fold, (_, test) in enumerate(splitter.split(np.zeros(len(y)), y, groups)):
        folds[test] = fold
    return folds


def cross_validate_contacts(
    clf, X, y, groups, *, cv=5, scoring="accuracy", random_state=None, n_jobs=None,
    n_repeats=1,
) -> pd.DataFrame:
    """Cross-validate a contact classifier with folds that hold out whole recordings.

    Each fold's ``fit`` receives the training recordings' ids as ``groups`` too, so a
    network's early-stopping split also holds out recordings.

    Parameters
    ----------
    clf : ContactClassifier (unfitted)
    X, y : contact segments and labels
    groups : array-like of shape (n_contacts,)
        Recording id of each contact (required: splits are by recording).
    cv : int or splitter, default=5
        Number of folds (:func:`recording_cv`) or a group-aware splitter.
    scoring : str or callable, default="accuracy"
    random_state : int or None
        Shuffles the recordings before building folds (with an int ``cv``).
    n_jobs : int or None
    n_repeats : int, default=1
        With an int ``cv``: repeat it with other shuffles (:class:`RepeatedRecordingCV`,
        seeded by ``random_state``, 0 when None).

    Returns
    -------
    DataFrame
        One row per fold: ``repeat``, ``test_score``, ``fit_time``, ``score_time``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import cross_validate_contacts
    >>> X = np.zeros((12, 3, 100), dtype="float32")
    >>> y = np.repeat(["a", "b"], 6); groups = np.repeat(np.arange(6), 2)
    >>> scores = cross_validate_contacts(ContactClassifier(estimator=DummyClassifier()),
    ...                                  X, y, groups, cv=3)
    >>> len(scores), scores.test_score.between(0, 1).all()
    (3, np.True_)
    """
    if groups is None:
        raise ValueError("groups (the recording of each contact) is required: contacts of "
                         "one recording must not land on both sides of a split")
    groups = column_or_1d(groups)
    n_repeats = check_int(n_repeats, "n_repeats", minimum=1)
    if not isinstance(cv, int):
        if n_repeats != 1:
            raise ValueError("n_repeats needs an int cv (the number of folds); a splitter "
                             "given as cv repeats itself, e.g. RepeatedRecordingCV")
        splitter = cv
    elif n_repeats == 1:
        splitter = recording_cv(cv, random_state)
    else:
        splitter = RepeatedRecordingCV(cv, n_repeats, 0 if random_state is None else
                                       random_state)
    result = pd.DataFrame(cross_validate(
        clf, X, y, groups=groups, cv=splitter, scoring=scoring, n_jobs=n_jobs,
        params={"groups": groups},
    ))
    per_repeat = len(result) // n_repeats
    result.insert(0, "repeat", np.arange(len(result)) // per_repeat)
    return result


def check_contact_arrays(X, y, groups=None):
    """``X``, ``y`` (1-D) and ``groups`` (1-D or None) of one length, or ValueError naming
    them (the estimator validates their contents when it fits).

    Examples
    --------
    >>> X, y, groups = check_contact_arrays([[0], [1]], [0, 1], [7, 7])
    >>> X.shape, groups.tolist()
    ((2, 1), [7, 7])
    """
    X = np.asarray(X)
    y = column_or_1d(y, warn=True)
    if len(y) != len(X):
        raise ValueError(f"X holds {len(X)} contacts but y holds {len(y)} labels")
    if groups is not None:
        groups = column_or_1d(groups)
        if len(groups) != len(X):
            raise ValueError(f"groups holds {len(groups)} entries but X holds {len(X)} contacts")
    return X, y, groups


def cv_splits(X, y, groups=None, cv=5) -> list:
    """Train/test index pairs of a grouped cross-validation (by recording).

    Parameters
    ----------
    X, y : arrays of n_contacts
    groups : array-like of shape (n_contacts,) or None
        Recording of each contact. Required unless ``cv`` is a splitter object.
    cv : int or cross-validation splitter, default=5
        An int means :func:`recording_cv` with that many folds: whole recordings per fold,
        classes balanced across folds, no shuffling (every trial of a study sees the same
        folds).

    Returns
    -------
    list of (train, test) index arrays

    Examples
    --------
    >>> import numpy as np
    >>> groups = np.repeat(np.arange(6), 3)
    >>> splits = cv_splits(np.zeros((18, 1, 5)), np.tile([0, 1], 9), groups, cv=3)
    >>> [np.unique(groups[test]).size for _, test in splits]
    [2, 2, 2]
    """
    X, y, groups = check_contact_arrays(X, y, groups)  # lengths checked here, with their names
    if isinstance(cv, (int, np.integer)) and not isinstance(cv, bool):
        if groups is None:
            raise ValueError(
                "groups (the recording of each contact) is required for the grouped "
                "cross-validation; pass groups=..., or a splitter as cv=... to choose the "
                "folds yourself"
            )
        if cv < 2:
            raise ValueError(f"cv must be at least 2 folds, got {cv!r}")
        cv = recording_cv(int(cv))
    if not hasattr(cv, "split"):
        raise ValueError(f"cv must be an int or a splitter with a split method, got {cv!r}")
    return list(cv.split(X, y, groups))
