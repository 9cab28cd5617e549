"""A calibrated lower bound on the recall of one class: "never miss a human".

:class:`RecallGuarantee` wraps a fitted contact classifier and chooses, on calibration
recordings it never saw, the threshold on the classifier's probability of
``target_class`` above which a contact is called ``target_class``. The threshold is the
strictest one of a fixed grid that Learn-then-Test (Angelopoulos et al. 2021; MAPIE's
Hoeffding-Bentkus p-values and fixed-sequence testing) certifies:

    on a new recording from the same robot and setups, the expected fraction of its
    ``target_class`` contacts that are missed is at most 1 - ``recall``, with probability
    at least ``confidence`` over the draw of the calibration recordings.

Recordings are the unit: the contacts of one recording share the robot's state, the object
and its placement and are not independent, so each calibration recording contributes one
loss, the fraction of its ``target_class`` contacts missed. When recordings hold the same
number of such contacts (three in the built-in data), that is the contact-level recall.
The statement assumes that the calibration recordings and the new ones are drawn
independently from the same distribution: it says nothing about another robot, motion or
sensor (check it there with new calibration recordings).

:func:`skcontact.datasets.simulated_fit_and_calibration` gives disjoint recordings to fit
and to calibrate on beside the built-in splits: the training split with simulated
"training" recordings, and simulated "calibration" ones.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, MetaEstimatorMixin, clone
from sklearn.frozen import FrozenEstimator
from sklearn.utils.validation import check_is_fitted

from ..deployment import UndeployableError, deployment_spec
from ..utils import estimator_state, fit_with_groups, restore_estimator
from .learn_then_test import fixed_sequence, recording_risks, risk_p_values, risk_upper_bound

#: The thresholds tested, from the safest (0: every contact is called the target class) on:
#: 0, then 240 geometrically spaced from 1e-6 to 1 (a classifier that misses the target
#: class gives some of its contacts probabilities far below 0.005).
DEFAULT_THRESHOLDS = np.concatenate([[0.0], np.geomspace(1e-6, 1.0, 240)])


def required_recordings(recall: float, confidence: float) -> int:
    """The fewest calibration recordings of the target class that can certify ``recall``
    with ``confidence``: with no miss at all, n >= log(1 - confidence) / log(recall).

    Examples
    --------
    >>> required_recordings(0.9, 0.9), required_recordings(0.99, 0.95)
    (22, 299)
    """
    _check_level("recall", recall)
    _check_level("confidence", confidence)
    return math.ceil(math.log(1.0 - confidence) / math.log(recall) - 1e-12)


def recall_p_values(miss_rates, n_recordings: int, recall: float, binary: bool) -> np.ndarray:
    """Hoeffding-Bentkus p-values (MAPIE's) of "the miss rate exceeds 1 - ``recall``", one
    per empirical miss rate (the mean over ``n_recordings`` of each recording's fraction of
    target contacts missed). ``binary`` when every recording holds one such contact: the
    tighter Bentkus bound for binary losses then holds.

    Examples
    --------
    >>> round(float(recall_p_values([0.0], 22, 0.9, binary=True)[0]), 4)  # 0.9 ** 22
    0.0985
    """
    return risk_p_values(miss_rates, n_recordings, 1.0 - recall, binary=binary)


def _check_level(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not (
        0.0 < value < 1.0
    ):
        raise ValueError(f"{name} must be a number strictly between 0 and 1, got {value!r}")


@dataclass(frozen=True)
class RecallCalibration:
    """What :func:`calibrate_threshold` chose, and on what.

    Attributes
    ----------
    threshold : float
        The probability of the target class from which a contact is called it.
    calibration_recall : float
        The recording-averaged recall on the calibration contacts at ``threshold``.
    recall_bound : float
        Its lower confidence bound (at least the requested recall).
    n_recordings, n_contacts : int
        Calibration recordings and contacts of the target class.

    Examples
    --------
    >>> import numpy as np
    >>> result = calibrate_threshold(np.linspace(0.5, 1.0, 30), np.ones(30, bool),
    ...                              np.arange(30), recall=0.9, confidence=0.9)
    >>> result.calibration_recall, result.n_recordings   # the own decisions find all
    (1.0, 30)
    """

    threshold: float
    calibration_recall: float
    recall_bound: float
    n_recordings: int
    n_contacts: int


def calibrate_threshold(scores, decided, recordings, *, recall=0.95, confidence=0.9,
                        thresholds=None, target_class="human") -> RecallCalibration:
    """The strictest threshold of a fixed grid that Learn-then-Test certifies, from the
    scores of the calibration contacts of the target class (what
    :meth:`RecallGuarantee.fit` does after predicting; also for repeated calibrations
    from scores computed once).

    A contact is missed at threshold λ when its score is below λ and the classifier's own
    decision is not the target class either; each recording's loss is the fraction of its
    target contacts missed.

    Parameters
    ----------
    scores : array-like of shape (n_contacts,)
        The classifier's probability of the target class, per target contact.
    decided : array-like of bool of shape (n_contacts,)
        Whether the classifier's own decision is the target class.
    recordings : array-like of shape (n_contacts,)
        Recording of each contact (the unit of the guarantee).
    recall, confidence : float
        1 - alpha and 1 - delta, in (0, 1).
    thresholds : array-like or None
        Ascending from 0; None: :data:`DEFAULT_THRESHOLDS`.
    target_class : label, default="human"
        Named in the refusal only.

    Returns
    -------
    RecallCalibration

    Raises
    ------
    ValueError
        When the recordings are fewer than :func:`required_recordings` (naming how many
        are needed), or the arrays do not match.

    Examples
    --------
    >>> import numpy as np
    >>> scores = np.linspace(0.05, 1.0, 40)            # 40 recordings, one contact each
    >>> result = calibrate_threshold(scores, scores > 0.5, np.arange(40), recall=0.9,
    ...                              confidence=0.9)
    >>> result.n_recordings, result.calibration_recall, result.recall_bound >= 0.9
    (40, 0.975, True)
    >>> bool(0.05 < result.threshold < 0.1)          # the lowest score is missed
    True
    """
    _check_level("recall", recall)
    _check_level("confidence", confidence)
    scores = np.asarray(scores, dtype=float)
    decided = np.asarray(decided, dtype=bool)
    recordings = np.asarray(recordings)
    if not (scores.ndim == 1 and scores.shape == decided.shape == recordings.shape):
        raise ValueError(
            f"scores, decided and recordings must be 1-D of one length, got shapes "
            f"{scores.shape}, {decided.shape} and {recordings.shape}")
    if not np.all(np.isfinite(scores)):
        raise ValueError("scores must be finite probabilities")
    units = np.unique(recordings)
    _check_enough(len(units), recall, confidence, target_class)
    grid = check_thresholds(thresholds)
    missed = (scores[None, :] < grid[:, None]) & ~decided[None, :]
    risks, _, binary = recording_risks(missed, recordings)
    chosen = fixed_sequence(recall_p_values(risks, len(units), recall, binary),
                            1.0 - confidence)
    if chosen < 0:  # index 0 holds no miss; only too few recordings get here
        raise ValueError("no threshold certifies the recall: too few calibration recordings")
    return RecallCalibration(
        threshold=float(grid[chosen]), calibration_recall=float(1.0 - risks[chosen]),
        recall_bound=_recall_bound(risks[chosen], len(units), confidence, binary),
        n_recordings=len(units), n_contacts=len(scores),
    )


def check_thresholds(thresholds) -> np.ndarray:
    """``thresholds`` as a validated grid (1-D, ascending, from 0); None:
    :data:`DEFAULT_THRESHOLDS`.

    Examples
    --------
    >>> check_thresholds([0, 0.5, 0.9]).tolist()
    [0.0, 0.5, 0.9]
    """
    grid = DEFAULT_THRESHOLDS if thresholds is None else np.asarray(thresholds, dtype=float)
    if grid.ndim != 1 or len(grid) == 0 or grid[0] != 0.0 or np.any(np.diff(grid) <= 0):
        raise ValueError("thresholds must be a 1-D ascending sequence starting at 0, "
                         f"got {thresholds!r}")
    return grid


def _check_enough(n_recordings, recall, confidence, target_class) -> None:
    needed = required_recordings(recall, confidence)
    if n_recordings < needed:
        raise ValueError(
            f"calibration data hold {n_recordings} recordings with {target_class!r} "
            f"contacts; recall={recall} with confidence={confidence} needs at least "
            f"{needed} (with no miss at all)")


class RecallGuarantee(MetaEstimatorMixin, ClassifierMixin, BaseEstimator):
    """A contact classifier whose recall of ``target_class`` is certified on calibration
    recordings (see the module's docstring for the statement and what it assumes).

    Parameters
    ----------
    estimator : classifier
        A fitted contact classifier wrapped in :class:`sklearn.frozen.FrozenEstimator`
        (``fit`` then only calibrates), or an unfitted one with ``cv``.
    target_class : label, default="human"
        The class whose recall is guaranteed.
    recall : float, default=0.95
        The guaranteed recall 1 - alpha, in (0, 1).
    confidence : float, default=0.9
        The probability 1 - delta over the calibration recordings, in (0, 1).
    cv : splitter, float or None, default=None
        For an unfitted ``estimator``: a grouped splitter (its first split; the estimator
        is fitted on the training recordings and calibrated on the others), or the
        fraction of recordings to calibrate on (a seeded ``GroupShuffleSplit``). The
        guarantee then holds for the classifier fitted on the training part. None: the
        estimator must be frozen.
    thresholds : array-like or None, default=None
        The thresholds tested, ascending from 0 (fixed before the calibration data are
        seen, as Learn-then-Test requires); None: :data:`DEFAULT_THRESHOLDS`.
    random_state : int or None, default=None
        Seeds the split when ``cv`` is a fraction.

    Attributes
    ----------
    estimator_ : classifier
        The fitted classifier (frozen or fitted here).
    classes_ : ndarray
        Its classes.
    threshold_ : float
        The probability of ``target_class`` from which a contact is called it.
    n_calibration_recordings_, n_calibration_contacts_ : int
        Calibration recordings and contacts of ``target_class``.
    calibration_recall_ : float
        The recall on those contacts at ``threshold_`` (recording-averaged).
    recall_bound_ : float
        The lower confidence bound (level ``confidence``) on the recall at
        ``threshold_``; at least ``recall``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.frozen import FrozenEstimator
    >>> from sklearn.linear_model import LogisticRegression
    >>> rng = np.random.default_rng(0)
    >>> y = np.tile(["human", "pvc"], 150)
    >>> X = rng.normal(size=(300, 2)) + 2.0 * (y == "human")[:, None]
    >>> clf = LogisticRegression().fit(X[:100], y[:100])
    >>> guard = RecallGuarantee(FrozenEstimator(clf), recall=0.9, confidence=0.9)
    >>> guard = guard.fit(X[100:], y[100:], groups=np.arange(200))
    >>> bool(guard.recall_bound_ >= 0.9), guard.n_calibration_recordings_
    (True, 100)
    >>> bool(np.mean(guard.predict(X[y == "human"]) == "human") > 0.9)
    True
    """

    def __init__(self, estimator, *, target_class="human", recall=0.95, confidence=0.9,
                 cv=None, thresholds=None, random_state=None):
        self.estimator = estimator
        self.target_class = target_class
        self.recall = recall
        self.confidence = confidence
        self.cv = cv
        self.thresholds = thresholds
        self.random_state = random_state

    def fit(self, X, y, groups=None):
        """Calibrate the threshold on ``X, y`` (recordings ``groups``); with ``cv``, fit
        the estimator on part of the recordings first.

        Raises ``ValueError`` when the calibration recordings of ``target_class`` are
        too few for ``recall`` and ``confidence`` (the message names how many are needed).
        """
        _check_level("recall", self.recall)
        _check_level("confidence", self.confidence)
        X, y = np.asarray(X), np.asarray(y)
        if len(X) != len(y):
            raise ValueError(f"X has {len(X)} contacts and y {len(y)} labels")
        if groups is None:
            warnings.warn(
                "RecallGuarantee.fit without groups treats every contact as its own "
                "recording: the guarantee then assumes independent contacts", UserWarning,
                stacklevel=2)
            groups = np.arange(len(y))
        groups = np.asarray(groups)
        if len(groups) != len(y):
            raise ValueError(f"groups has {len(groups)} entries for {len(y)} contacts")
        thresholds = check_thresholds(self.thresholds)
        estimator, calibration = self._fitted_estimator(X, y, groups)
        self.estimator_ = estimator
        self.classes_ = np.asarray(estimator.classes_)
        column = self._target_column()
        X_cal = X[calibration] if calibration is not None else X
        y_cal = y if calibration is None else y[calibration]
        g_cal = groups if calibration is None else groups[calibration]
        is_target = y_cal == self.target_class
        _check_enough(np.unique(g_cal[is_target]).size, self.recall, self.confidence,
                      self.target_class)
        X_target = X_cal[is_target]
        scores = np.asarray(estimator.predict_proba(X_target))[:, column]
        own = np.asarray(estimator.predict(X_target)) == self.target_class
        if len(np.unique(scores)) <= 2:
            warnings.warn(
                f"the estimator's probabilities of {self.target_class!r} take at most two "
                "values on the calibration contacts (one-hot, e.g. a ridge head or a vote "
                "over one window): a threshold can only choose between its argmax and "
                "calling every contact the target class", UserWarning, stacklevel=2)
        result = calibrate_threshold(scores, own, g_cal[is_target], recall=self.recall,
                                     confidence=self.confidence, thresholds=thresholds)
        self.threshold_ = result.threshold
        self.n_calibration_recordings_ = result.n_recordings
        self.n_calibration_contacts_ = result.n_contacts
        self.calibration_recall_ = result.calibration_recall
        self.recall_bound_ = result.recall_bound
        return self

    def predict(self, X):
        """``target_class`` where its probability reaches ``threshold_``, else the
        estimator's own decision (the threshold only ever adds ``target_class``)."""
        check_is_fitted(self, "threshold_")
        proba = np.asarray(self.estimator_.predict_proba(X), dtype=float)
        labels = np.asarray(self.estimator_.predict(X)).copy()
        labels[proba[:, self._target_column()] >= self.threshold_] = self.target_class
        return labels

    def deployment_spec(self):
        """The guarded decision for :func:`skcontact.save`, streaming and export.

        The estimator's :class:`~skcontact.deployment.DeploymentSpec` (any contact
        classifier of the package: a ``ContactClassifier``, an ``AugmentedClassifier``, a
        ``SeedEnsemble``, a ``ChannelScaler`` pipeline) with its soft vote deciding
        ``target_class`` once the mean probability over all N_p predictions reaches
        ``threshold_`` (``priority_class``, ``priority_threshold``, ``min_predictions =
        n_predictions``): the decisions of :meth:`predict`, sample by sample in a
        :class:`~skcontact.deployment.StreamingClassifier`. The spec's ``guarantee``
        names the target class, recall, confidence, threshold and calibration recordings
        (what :func:`~skcontact.deployment.export_bundle` writes and the exporters warn
        about).

        Raises
        ------
        skcontact.deployment.UndeployableError
            For an :class:`~skcontact.cascade.ExitCascade` estimator (its guard is
            ``ExitCascade(recall=...)``); the guarantee still saves and loads.
        ValueError
            For a hard vote or one with early-decision rules (its vote fractions are not
            the probability the threshold was calibrated on), or a threshold of 0 (every
            contact is ``target_class``: no classifier decides that).
        """
        check_is_fitted(self, "threshold_")
        spec = deployment_spec(_unfrozen(self.estimator_))
        if spec.decision == "cascade":
            raise UndeployableError(
                f"the guarantee deploys on one vote, and {spec.owner} decides at one of "
                f"{len(spec.exits)} exits: its threshold has no place in the cascade's "
                "stream or bundle. Guard the cascade itself, ExitCascade(recall=...), "
                "whose guard streams and exports; this guarantee still saves, loads and "
                "predicts")
        vote = spec.vote
        if vote.kind != "soft" or vote.check_rules(len(spec.classes), spec.classes).active:
            raise ValueError(
                f"the guarantee deploys on a soft vote without early-decision rules; "
                f"{spec.owner} has kind={vote.kind!r}, early_stop={vote.early_stop}, "
                f"confidence={vote.confidence}, priority_class={vote.priority_class!r} "
                "(graded probabilities: skcontact.presets.recommended_classifier(..., "
                "graded=True))")
        if self.threshold_ <= 0:
            raise ValueError("threshold_ is 0: the guarantee calls every contact "
                             f"{self.target_class!r}, no classifier decides that")
        guarded = clone(vote).set_params(priority_class=self.target_class,
                                         priority_threshold=self.threshold_,
                                         min_predictions=spec.schedule.n_windows).fit()
        guarantee = {"target_class": self.target_class, "recall": float(self.recall),
                     "confidence": float(self.confidence), "threshold": float(self.threshold_),
                     "n_calibration_recordings": int(self.n_calibration_recordings_)}
        return replace(spec, owner=f"RecallGuarantee({spec.owner})", vote=guarded,
                       guarantee=guarantee)

    def fitted_state(self) -> tuple[dict, dict]:
        """The estimator's own state (:func:`skcontact.utils.estimator_state`) and the
        calibration, as JSON data and arrays (no pickle): :func:`skcontact.save`."""
        check_is_fitted(self, "threshold_")
        meta, arrays = estimator_state(_unfrozen(self.estimator_), "estimator_")
        calibration = {name: kind(getattr(self, name)) for name, kind in _CALIBRATION.items()}
        return {"estimator_": meta, "frozen": isinstance(self.estimator_, FrozenEstimator),
                "calibration": calibration}, arrays

    def restore_fitted_state(self, meta: dict, arrays: dict):
        """Make this guarantee the one :meth:`fitted_state` described; returns self."""
        estimator = restore_estimator(meta["estimator_"], arrays)
        self.estimator_ = FrozenEstimator(estimator) if meta["frozen"] else estimator
        self.classes_ = np.asarray(estimator.classes_)
        for name, kind in _CALIBRATION.items():
            setattr(self, name, kind(meta["calibration"][name]))
        return self

    def predict_proba(self, X):
        """The estimator's probabilities (the threshold changes decisions only)."""
        check_is_fitted(self, "threshold_")
        return self.estimator_.predict_proba(X)

    def _target_column(self) -> int:
        matches = np.flatnonzero(self.classes_ == self.target_class)
        if len(matches) == 0:
            raise ValueError(f"target_class={self.target_class!r} is not among the "
                             f"estimator's classes {self.classes_.tolist()}")
        return int(matches[0])

    def _fitted_estimator(self, X, y, groups):
        if isinstance(self.estimator, FrozenEstimator):
            if self.cv is not None:
                raise ValueError("cv must be None for a FrozenEstimator (it is fitted "
                                 "already: fit only calibrates)")
            return self.estimator, None
        if self.cv is None:
            raise ValueError(
                "estimator must be a fitted classifier wrapped in sklearn.frozen."
                "FrozenEstimator, or give cv (a grouped splitter or a fraction of recordings "
                f"to calibrate on); got {type(self.estimator).__name__} with cv=None")
        train, calibration = self._split(X, y, groups)
        estimator = fit_with_groups(clone(self.estimator), X[train], y[train], groups[train])
        return estimator, calibration

    def _split(self, X, y, groups):
        from sklearn.model_selection import GroupShuffleSplit

        cv = self.cv
        if isinstance(cv, float):
            if not 0.0 < cv < 1.0:
                raise ValueError(f"cv as a fraction must be in (0, 1), got {cv!r}")
            cv = GroupShuffleSplit(n_splits=1, test_size=cv, random_state=self.random_state)
        if not hasattr(cv, "split"):
            raise ValueError(f"cv must be None, a fraction or a splitter, got {cv!r}")
        train, calibration = next(iter(cv.split(X, y, groups)))
        if np.intersect1d(groups[train], groups[calibration]).size:
            raise ValueError("cv must keep each recording on one side (a grouped splitter)")
        return train, calibration


def _recall_bound(risk: float, n_units: int, confidence: float, binary: bool) -> float:
    """1 - the upper confidence bound on the miss rate."""
    return 1.0 - risk_upper_bound(risk, n_units, confidence, binary)


#: The fitted calibration attributes a model file stores.
_CALIBRATION = {"threshold_": float, "n_calibration_recordings_": int,
                "n_calibration_contacts_": int, "calibration_recall_": float,
                "recall_bound_": float}


def _unfrozen(estimator):
    """The classifier inside a FrozenEstimator (the estimator itself otherwise)."""
    return estimator.estimator if isinstance(estimator, FrozenEstimator) else estimator
