"""Calibrated confidence exits: the earliest confidence threshold that keeps an accuracy.

:class:`~skcontact.MajorityVote`'s confidence rule decides a contact as soon as the running
posterior of one class reaches ``confidence``: a low threshold decides early and errs
more. :func:`calibrate_confidence` chooses the threshold for a target accuracy by grouped
cross-validation on the *training* recordings (the classifier fitted once per fold, every
threshold scored on the same out-of-fold window predictions), so that the choice never
sees the contacts it is judged on.
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Real

import numpy as np
import pandas as pd
from joblib import Parallel, delayed
from sklearn.base import clone

from ..utils import fit_with_groups
from ..voting import MajorityVote
from .frontier import per_class_recall
from .model_selection import check_contact_arrays, cv_splits
from .statistics import bootstrap_accuracy

#: Thresholds :func:`calibrate_confidence` tries by default.
CONFIDENCE_GRID = (0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 0.99)


@dataclass(frozen=True)
class ExitCalibration:
    """What :func:`calibrate_confidence` found.

    Attributes
    ----------
    confidence : float or None
        The threshold of the earliest mean decision among those whose out-of-fold accuracy
        reaches ``target_accuracy``; None when none does (then decide without the exit,
        or lower the target: ``table`` says what each threshold gives).
    target_accuracy : float
    table : pandas.DataFrame
        One row per threshold: ``confidence, accuracy, ci_low, ci_high, recall_<class>``
        (human first), ``mean_decision_ms, median_decision_ms, n_contacts``; plus the row
        ``confidence = NaN`` of the plain vote (no exit).

    Examples
    --------
    >>> import pandas as pd
    >>> from skcontact import ContactClassifier
    >>> found = ExitCalibration(0.8, 0.9, pd.DataFrame())
    >>> ContactClassifier().set_params(**found.vote_params()).vote.confidence
    0.8
    """

    confidence: float | None
    target_accuracy: float
    table: pd.DataFrame

    def vote_params(self, min_predictions: int = 2) -> dict:
        """``set_params`` keywords of a :class:`~skcontact.ContactClassifier` that adds
        the chosen exit (empty when none reached the target)."""
        if self.confidence is None:
            return {}
        return {"vote__confidence": self.confidence,
                "vote__min_predictions": min_predictions}


def calibrate_confidence(
    classifier, X, y, groups, *, target_accuracy=None, max_drop=None,
    thresholds=CONFIDENCE_GRID, min_predictions=2, cv=3, n_jobs=None,
) -> ExitCalibration:
    """Choose the confidence exit of a contact classifier for a target accuracy.

    Parameters
    ----------
    classifier : ContactClassifier
        Unfitted; cloned and fitted on each fold's training recordings. Its vote's kind,
        N_p, stride and priority rules are kept; only the confidence exit varies.
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
    y : array-like of shape (n_contacts,)
    groups : array-like of shape (n_contacts,)
        Recording of each contact: folds hold out whole recordings.
    target_accuracy : float in (0, 1], optional
        Out-of-fold accuracy the exit must keep.
    max_drop : float in [0, 1), optional
        Instead of ``target_accuracy``: the accuracy of the plain vote (no exit) minus
        ``max_drop`` — "decide earlier, lose at most this much". Give exactly one of the
        two.
    thresholds : sequence of float in (0, 1], default=CONFIDENCE_GRID
    min_predictions : int, default=2
        Predictions read before the exit may fire.
    cv : int or splitter, default=3
        As in :func:`~skcontact.evaluation.cv_splits` (an int: that many folds of whole
        recordings, classes balanced across folds).
    n_jobs : int or None, default=None
        Folds fitted at once (joblib processes; None: one at a time).

    Returns
    -------
    ExitCalibration

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.linear_model import LogisticRegression
    >>> from sklearn.pipeline import make_pipeline
    >>> from skcontact import ContactClassifier, ContactWindows, MajorityVote
    >>> from skcontact.classifiers.feature_based import SummaryFeatures
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(60, 2, 100)).astype("float32"); y = np.tile(["a", "b"], 30)
    >>> X[y == "b", :, 40:] += 1.5
    >>> clf = ContactClassifier(
    ...     windows=ContactWindows(offset_ms=15, step=4),
    ...     estimator=make_pipeline(SummaryFeatures(), LogisticRegression()),
    ...     vote=MajorityVote(kind="soft", n_predictions=8), random_state=0)
    >>> found = calibrate_confidence(clf, X, y, np.arange(60) // 2, target_accuracy=0.85)
    >>> plain = found.table.iloc[0]                         # the vote without the exit
    >>> chosen = found.table[found.table.confidence == found.confidence].iloc[0]
    >>> float(plain.mean_decision_ms), bool(chosen.accuracy >= 0.85)
    (120.0, True)
    >>> bool(chosen.mean_decision_ms < plain.mean_decision_ms)  # decides earlier
    True
    >>> sorted(found.vote_params())
    ['vote__confidence', 'vote__min_predictions']
    """
    X, y, groups = check_contact_arrays(X, y, groups)
    if groups is None:
        raise ValueError("groups is required: the folds hold out whole recordings")
    if (target_accuracy is None) == (max_drop is None):
        raise ValueError("give exactly one of target_accuracy and max_drop")
    if target_accuracy is not None and not (
            isinstance(target_accuracy, Real) and 0 < target_accuracy <= 1):
        raise ValueError(f"target_accuracy must be in (0, 1], got {target_accuracy!r}")
    if max_drop is not None and not (isinstance(max_drop, Real) and 0 <= max_drop < 1):
        raise ValueError(f"max_drop must be in [0, 1), got {max_drop!r}")
    thresholds = tuple(thresholds)
    if not thresholds or not all(isinstance(t, Real) and 0 < t <= 1 for t in thresholds):
        raise ValueError(f"thresholds must be numbers in (0, 1], got {thresholds!r}")
    rules = (None, *sorted(set(thresholds)))
    predicted = {rule: np.empty(len(y), dtype=object) for rule in rules}
    latency = {rule: np.empty(len(y)) for rule in rules}
    folds = cv_splits(X, y, groups, cv)
    fits = Parallel(n_jobs=n_jobs)(
        delayed(_fold_windows)(classifier, X, y, groups, train, held) for train, held in folds)
    for (_, held), (fitted, proba) in zip(folds, fits, strict=True):
        for rule in rules:
            vote = _with_exit(fitted.vote_, rule, min_predictions)
            decisions, n_used = vote.decide_sequential(proba, classes=fitted.classes_)
            predicted[rule][held] = fitted.classes_[decisions]
            latency[rule][held] = fitted.decision_schedule_.latency_ms(n_used)
    table = pd.DataFrame([_row(rule, y, predicted[rule], latency[rule], groups)
                          for rule in rules])
    if target_accuracy is None:
        target_accuracy = float(table.accuracy.iloc[0]) - max_drop
    reached = table[table.confidence.notna() & (table.accuracy >= target_accuracy - 1e-12)]
    confidence = None
    if len(reached):
        earliest = reached.sort_values(["mean_decision_ms", "confidence"]).iloc[0]
        confidence = float(earliest.confidence)
    return ExitCalibration(confidence, float(target_accuracy), table)


def _fold_windows(classifier, X, y, groups, train, held):
    """A clone fitted on ``train`` and its window probabilities of the ``held`` contacts."""
    fitted = fit_with_groups(clone(classifier), X[train], y[train], groups[train])
    return fitted, fitted.predict_proba_windows(X[held])


def _with_exit(vote: MajorityVote, confidence, min_predictions) -> MajorityVote:
    params = vote.get_params()
    if confidence is not None:
        params.update(confidence=confidence, min_predictions=min_predictions)
    return MajorityVote(**params).fit()


def _row(confidence, y, y_pred, latency_ms, groups) -> dict:
    ci = bootstrap_accuracy(y, y_pred, groups, random_state=0)
    return {"confidence": np.nan if confidence is None else confidence,
            "accuracy": ci.estimate, "ci_low": ci.ci_low, "ci_high": ci.ci_high,
            **{f"recall_{c}": r for c, r in per_class_recall(y, y_pred).items()},
            "mean_decision_ms": float(np.mean(latency_ms)),
            "median_decision_ms": float(np.median(latency_ms)), "n_contacts": len(y)}
