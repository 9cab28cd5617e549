"""Distribution shift: evaluation protocols for unseen motions, and how far signals move.

* :class:`LeaveOneMotionOut` — a scikit-learn splitter over one contact set whose every
  fold holds out all contacts of one motion (the ``motion`` column of a
  :class:`~skcontact.datasets.ContactSet`'s ``meta``);
* :func:`motion_holdout` — the cross-set version: fit on a training set without one
  motion, predict that motion's contacts of a test set (unseen) and the other motions'
  (seen), for every motion;
* :func:`channel_shift` — per-channel mean and spread of two sets of contact segments and
  how far the second moves from the first (in the first's standard deviations): the size
  of a shift, and a drift check on incoming signals.

The *robot-B* protocol (another arm) is a simulated split: see
:data:`skcontact.simulation.ROBOT_B` and ``load_simulated_contacts("robot-b", n)``
(:func:`skcontact.datasets.load_simulated_contacts`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.base import clone
from sklearn.utils import column_or_1d
from sklearn.utils.parallel import Parallel, delayed

from .statistics import bootstrap_accuracy


class LeaveOneMotionOut:
    """Splitter: each fold tests on every contact of one motion, trains on the others.

    Like scikit-learn's ``PredefinedSplit``, it is built with the per-contact motions, so
    it can be passed as ``cv=`` anywhere (``cross_val_score``, ``cross_validate``,
    :func:`~skcontact.evaluation.cross_validate_contacts`) while ``groups`` stays free
    for the recordings (a recording holds one motion, so no recording is ever split).

    Parameters
    ----------
    motions : array-like of shape (n_contacts,)
        Each contact's motion, e.g. ``contacts.meta["motion"]``.

    Examples
    --------
    >>> from skcontact.evaluation import LeaveOneMotionOut
    >>> cv = LeaveOneMotionOut(["a2", "a2", "c4", "b11", "c4"])
    >>> cv.get_n_splits()
    3
    >>> [test.tolist() for _, test in cv.split(range(5))]
    [[0, 1], [3], [2, 4]]
    >>> from sklearn.dummy import DummyClassifier
    >>> from sklearn.model_selection import cross_val_score
    >>> cross_val_score(DummyClassifier(), [[0]] * 5, list("aabba"), cv=cv).round(2).tolist()
    [0.0, 0.0, 0.5]
    """

    def __init__(self, motions):
        self.motions = motions

    def _motions(self, n=None) -> np.ndarray:
        motions = column_or_1d(np.asarray(self.motions, dtype=object))
        if len(np.unique(motions)) < 2:
            raise ValueError("motions must hold at least two distinct motions to leave one "
                             f"out, got {np.unique(motions).tolist()}")
        if n is not None and n != len(motions):
            raise ValueError(f"X has {n} contacts but motions has {len(motions)}: pass one "
                             "motion per contact")
        return motions

    def get_n_splits(self, X=None, y=None, groups=None) -> int:
        """Number of folds: the number of distinct motions."""
        return len(np.unique(self._motions()))

    def split(self, X, y=None, groups=None):
        """Yield ``(train, test)`` index arrays, one fold per motion in sorted order."""
        motions = self._motions(len(X))
        for motion in np.unique(motions):
            held = motions == motion
            yield np.flatnonzero(~held), np.flatnonzero(held)

    def __repr__(self) -> str:
        return f"LeaveOneMotionOut(n_motions={self.get_n_splits()})"


@dataclass
class MotionHoldout:
    """What :func:`motion_holdout` measured.

    Attributes
    ----------
    unseen_pred : ndarray of shape (n_test,)
        Each test contact predicted by the model fitted without its motion.
    per_motion : DataFrame
        One row per motion: ``motion``, ``unseen_accuracy`` (its test contacts, by the
        model that never saw it), ``seen_accuracy`` (the other motions' test contacts, by
        the same model), ``n_unseen``, ``n_seen``, ``train_contacts``.
    estimators : dict
        Motion held out -> the estimator fitted without it (for other predictions, e.g.
        :func:`~skcontact.evaluation.truncated_predictions` at several decision times).

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> from skcontact.evaluation import MotionHoldout
    >>> held = MotionHoldout(np.array(["pvc", "human"], dtype=object), pd.DataFrame(), {})
    >>> held.unseen_accuracy(["pvc", "pvc"], groups=[0, 1]).estimate
    0.5
    """

    unseen_pred: np.ndarray
    per_motion: pd.DataFrame
    estimators: dict

    def unseen_accuracy(self, y_true, groups, *, random_state=0):
        """Pooled unseen-motion accuracy with its recording-bootstrap interval
        (:func:`~skcontact.evaluation.statistics.bootstrap_accuracy`)."""
        return bootstrap_accuracy(y_true, self.unseen_pred, groups, random_state=random_state)


def motion_holdout(estimator, train, test, *, n_jobs=None) -> MotionHoldout:
    """Fit ``estimator`` once per motion on ``train`` without it; score ``test`` by motion.

    Parameters
    ----------
    estimator : classifier
        Unfitted; cloned per motion and fitted with the training recordings as ``groups``
        (:func:`skcontact.utils.fit_with_groups`).
    train, test : ContactSet
        Contact sets with a ``motion`` column in ``meta``; every motion of ``test`` must be
        in ``train`` (otherwise it is unseen whatever is held out).
    n_jobs : int or None
        Motions fitted in parallel (joblib; None is one at a time). The fits and so the
        result are the same for every ``n_jobs``.

    Returns
    -------
    MotionHoldout

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.pipeline import make_pipeline
    >>> from sklearn.preprocessing import FunctionTransformer, StandardScaler
    >>> from sklearn.linear_model import LogisticRegression
    >>> from skcontact.datasets import load_panda_contacts
    >>> from skcontact.evaluation import motion_holdout
    >>> train, test = load_panda_contacts("train"), load_panda_contacts("test")
    >>> flat = FunctionTransformer(lambda X: np.asarray(X)[:, :, 40:60].mean(axis=2))
    >>> result = motion_holdout(make_pipeline(flat, StandardScaler(), LogisticRegression()),
    ...                         train, test)
    >>> result.per_motion.motion.tolist(), result.unseen_pred.shape
    (['a2', 'a4', 'b11', 'c3', 'c4'], (120,))
    """
    train_motions = train.meta["motion"].to_numpy(dtype=object)
    test_motions = test.meta["motion"].to_numpy(dtype=object)
    missing = sorted(set(test_motions) - set(train_motions))
    if missing:
        raise ValueError(f"test holds motions that train lacks: {missing}")
    y_test = np.asarray(test.y, dtype=object)
    unseen_pred = np.empty(len(y_test), dtype=object)
    motions = np.unique(test_motions)
    fits = Parallel(n_jobs=n_jobs)(
        delayed(_fit_without)(estimator, train, train_motions != motion)
        for motion in motions)
    rows, estimators = [], {}
    for motion, (fitted, n_train) in zip(motions, fits, strict=True):
        estimators[motion] = fitted
        pred = np.asarray(fitted.predict(test.X), dtype=object)
        held = test_motions == motion
        unseen_pred[held] = pred[held]
        rows.append({"motion": motion,
                     "unseen_accuracy": float(np.mean(pred[held] == y_test[held])),
                     "seen_accuracy": float(np.mean(pred[~held] == y_test[~held])),
                     "n_unseen": int(held.sum()), "n_seen": int((~held).sum()),
                     "train_contacts": n_train})
    return MotionHoldout(unseen_pred=unseen_pred, per_motion=pd.DataFrame(rows),
                         estimators=estimators)


def _fit_without(estimator, train, keep):
    """A clone of ``estimator`` fitted on ``train``'s contacts where ``keep``, and their count."""
    from ..utils import fit_with_groups

    keep = np.flatnonzero(keep)
    fitted = clone(estimator)
    fit_with_groups(fitted, train.X[keep], np.asarray(train.y)[keep],
                    np.asarray(train.groups)[keep])
    return fitted, len(keep)


def channel_shift(reference, other, channel_names=None) -> pd.DataFrame:
    """Per-channel mean and spread of two sets of segments, and the shift between them.

    Statistics pool contacts and time steps. ``mean_shift`` is the change of the mean in
    the reference's standard deviations, ``std_ratio`` the other set's spread over the
    reference's: 0 and 1 for the same distribution. On incoming signals (the pre-onset
    samples of new contacts, say) against the training set's, a large ``mean_shift`` or a
    ``std_ratio`` far from 1 on some channel is a drift to check before trusting the model.

    Parameters
    ----------
    reference, other : array-like of shape (n, n_channels, n_samples) or (n, n_channels)
        Contact segments (``ContactSet.X``) or per-contact values.
    channel_names : sequence of str or None
        Names (``ContactSet.channel_names``); None numbers the channels.

    Returns
    -------
    DataFrame
        One row per channel: ``channel``, ``mean_ref``, ``std_ref``, ``mean_other``,
        ``std_other``, ``mean_shift``, ``std_ratio``.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.evaluation import channel_shift
    >>> rng = np.random.default_rng(0)
    >>> a = rng.normal(0, 1, (200, 2, 50))
    >>> b = a * [[[1.0], [2.0]]] + [[[0.5], [0.0]]]
    >>> channel_shift(a, b, ["tau", "e"])[["channel", "mean_shift", "std_ratio"]].round(1)
      channel  mean_shift  std_ratio
    0     tau         0.5        1.0
    1       e        -0.0        2.0
    """
    ref, oth = _segments(reference, "reference"), _segments(other, "other")
    if ref.shape[1] != oth.shape[1]:
        raise ValueError(f"reference has {ref.shape[1]} channels but other has "
                         f"{oth.shape[1]}: compare the same channels")
    names = [f"channel {i}" for i in range(ref.shape[1])] if channel_names is None \
        else list(channel_names)
    if len(names) != ref.shape[1]:
        raise ValueError(f"channel_names has {len(names)} names for {ref.shape[1]} channels")
    mean_ref, std_ref = ref.mean(axis=(0, 2)), ref.std(axis=(0, 2))
    mean_oth, std_oth = oth.mean(axis=(0, 2)), oth.std(axis=(0, 2))
    scale = np.where(std_ref > 0, std_ref, np.nan)
    return pd.DataFrame({"channel": names, "mean_ref": mean_ref, "std_ref": std_ref,
                         "mean_other": mean_oth, "std_other": std_oth,
                         "mean_shift": (mean_oth - mean_ref) / scale,
                         "std_ratio": std_oth / scale})


def _segments(values, name: str) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim == 2:
        array = array[:, :, None]
    if array.ndim != 3 or array.shape[0] == 0:
        raise ValueError(f"{name} must be an array of shape (n, n_channels[, n_samples]) with "
                         f"n >= 1, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} holds NaN or infinite values")
    return array
