"""Decide as early as it is safe: a cascade of exits with a controlled risk.

:class:`ExitCascade` holds contact classifiers that decide at increasing times after the
onset (by default two seeds of graded Hydra on the whole prefix up to 20, 25, 30, 40, 50,
60, 75, 100 and 150 ms). A contact is decided at the first exit whose top probability
reaches the stopping threshold λ, and at the last exit otherwise. λ is chosen on
calibration recordings by Learn-then-Test over a fixed grid (the arithmetic of
:mod:`skcontact.safety`: Hoeffding-Bentkus p-values, fixed-sequence testing from "never
stop early" on), so that

    with probability at least ``confidence`` over the draw of the calibration
    recordings, the expected fraction of a new recording's contacts that the cascade gets
    wrong and its last exit gets right is at most ``max_excess_error`` — so the cascade's
    error rate exceeds the last exit's by at most that much.

With ``recall`` set, a guard keeps the recall of ``target_class`` (``"human"``) as
:class:`~skcontact.safety.RecallGuarantee` does, jointly with the statement above: an
early exit may decide ``target_class`` but decides another class only while its
probability of ``target_class`` is below the guard threshold τ (otherwise the contact
waits for a later exit); the last exit calls ``target_class`` from τ on. Each τ of a
fixed grid opens one fixed sequence over λ, tested at ``(1 - confidence) / len(grid)``
(Bonferroni); a rule (λ, τ) is certified when both risks are, and the certified rule with
the earliest mean decision on the calibration contacts is kept. Then, with probability at
least ``confidence``, the expected recall of ``target_class`` is at least ``recall``
*and* the excess error over the guarded last exit at most ``max_excess_error``.

Assumptions (as for :class:`~skcontact.safety.RecallGuarantee`): recordings are the unit
(each contributes the mean loss of its contacts); the calibration recordings and the new
ones are drawn independently from the same distribution — the same robot, motions,
objects and sensor; the statement is about the expectation over new recordings, not
about any one contact. It is exact for exits fitted on other recordings than the
calibration ones (``cv`` a fraction); with ``cv`` an integer the calibration reads the
exits' out-of-fold probabilities and the exits are then refitted on every recording, the
usual cross-fitting approximation (the refitted exits are not the calibrated ones).

The decision arithmetic is :class:`~skcontact.exit_rule.ExitRule` (offline here, one
exit at a time in a stream). A fitted cascade deploys through its
:meth:`ExitCascade.deployment_spec` (a :class:`~skcontact.deployment.CascadeSpec`):
:class:`~skcontact.deployment.StreamingClassifier` decides as
:meth:`ExitCascade.predict_with_latency` does, and
:func:`~skcontact.deployment.export_bundle` writes the exits, λ and τ for a runtime.
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.utils.validation import check_is_fitted

from .deployment import CascadeSpec, deployment_spec
from .evaluation.model_selection import cv_splits
from .exit_rule import ExitRule
from .presets import decide_at, fast_classifier, with_option
from .safety import (
    fixed_sequence,
    recording_risks,
    required_recordings,
    risk_p_values,
    risk_upper_bound,
)
from .utils import (
    arrays_under,
    estimator_state,
    fit_with_groups,
    nest_arrays,
    restore_estimator,
)

__all__ = ["DEFAULT_EXIT_MEMBERS", "DEFAULT_EXIT_MS", "DEFAULT_GUARD_THRESHOLDS",
           "DEFAULT_MAX_EXCESS_ERROR", "DEFAULT_STOP_THRESHOLDS", "CascadeCalibration",
           "ExitCascade", "calibrate_exits", "check_guard_thresholds",
           "check_stop_thresholds", "default_exits", "early_classifier"]

#: Decision times of the default exits (ms after the onset).
DEFAULT_EXIT_MS = (20, 25, 30, 40, 50, 60, 75, 100, 150)
#: Seeds averaged in each default exit (:func:`default_exits`; 1: one Hydra per exit).
DEFAULT_EXIT_MEMBERS = 2
#: ε by default: the stronger statement (the exits and the guard grid were chosen on the
#: built-in training split alone; that choice's ε for a mean decision within 60 ms was 0.12).
DEFAULT_MAX_EXCESS_ERROR = 0.05
#: λ tested on an exit's top probability, strictest first, fixed before any data: 1 - 80
#: geometrically spaced values from 1e-4 to 0.5 (after "never stop early").
DEFAULT_STOP_THRESHOLDS = 1.0 - np.geomspace(1e-4, 0.5, 80)
#: The guard thresholds τ on P(``target_class``), one fixed sequence each, sharing δ.
DEFAULT_GUARD_THRESHOLDS = (0.02,)


@dataclass(frozen=True)
class CascadeCalibration:
    """What :func:`calibrate_exits` chose, and on what.

    Attributes
    ----------
    threshold : float
        The stopping threshold λ (``inf``: never stop early).
    guard_threshold : float or None
        τ, the guard on the probability of the target class (None without ``recall``).
    excess_error : float
        On the calibration recordings: the recording-averaged fraction of contacts the
        cascade gets wrong and the (guarded) last exit right.
    excess_error_bound : float
        Its upper confidence bound at the tested level (at most ``max_excess_error``).
    recall : float or None
        The recording-averaged recall of the target class on the calibration contacts.
    mean_decision_ms : float
        The mean decision time of the calibration contacts.
    n_recordings, n_contacts : int
        Calibration recordings and contacts.

    Examples
    --------
    >>> CascadeCalibration(0.9, None, 0.0, 0.04, None, 40.0, 60, 180).threshold
    0.9
    """

    threshold: float
    guard_threshold: float | None
    excess_error: float
    excess_error_bound: float
    recall: float | None
    mean_decision_ms: float
    n_recordings: int
    n_contacts: int


def calibrate_exits(proba, y, recordings, exit_ms, classes, *,
                    max_excess_error=DEFAULT_MAX_EXCESS_ERROR, confidence=0.9, thresholds=None,
                    target_class="human", recall=None,
                    guard_thresholds=None) -> CascadeCalibration:
    """Choose the cascade's stopping rule by Learn-then-Test on calibration contacts (what
    :meth:`ExitCascade.fit` does after predicting; also for repeated calibration draws
    from probabilities computed once).

    Parameters
    ----------
    proba : array-like of shape (n_exits, n_contacts, n_classes)
        Each exit's probabilities of the calibration contacts (never fitted on them).
    y : array-like of shape (n_contacts,)
    recordings : array-like of shape (n_contacts,)
        Recording of each contact (the unit of the statement).
    exit_ms : array-like of shape (n_exits,)
        The exits' decision times, increasing.
    classes : array-like of shape (n_classes,)
        The columns' classes.
    max_excess_error : float, default=0.05
        ε, in (0, 1).
    confidence : float, default=0.9
        1 - δ, in (0, 1).
    thresholds : array-like or None
        λ tested, strictly decreasing in (0, 1] (after "never"); None:
        :data:`DEFAULT_STOP_THRESHOLDS`.
    target_class : label, default="human"
    recall : float or None, default=None
        The recall of ``target_class`` to guarantee as well (the guard); None: no guard.
    guard_thresholds : array-like or None
        τ tested with ``recall``, in (0, 1); None: :data:`DEFAULT_GUARD_THRESHOLDS`.

    Returns
    -------
    CascadeCalibration

    Raises
    ------
    ValueError
        With too few calibration recordings (naming how many are needed), when no rule
        is certified (not even the last exit alone with a guard), or on mismatched
        inputs.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> y = rng.integers(0, 2, 300)                       # 300 recordings, one contact each
    >>> clear = rng.random(300) < 0.7      # clear and right at the first exit, else wrong
    >>> right = np.where(clear, 0.97, 0.4)[:, None]
    >>> first = right * np.eye(2)[y] + (1 - right) * np.eye(2)[1 - y]
    >>> proba = np.stack([first, 0.9 * np.eye(2)[y] + 0.05])   # the last exit: all right
    >>> found = calibrate_exits(proba, y, np.arange(300), [25, 100], [0, 1])
    >>> bool(0.6 < found.threshold <= 0.97), found.excess_error   # waits for the unclear
    (True, 0.0)
    >>> bool(found.mean_decision_ms == 25 + 75 * np.mean(~clear))
    True
    """
    proba, y, recordings, exit_ms, classes = _check_calibration_inputs(
        proba, y, recordings, exit_ms, classes)
    _check_level("max_excess_error", max_excess_error)
    _check_level("confidence", confidence)
    stops = np.concatenate([[np.inf], check_stop_thresholds(thresholds)])
    if recall is None:
        guards, target = [None], None
    else:
        _check_level("recall", recall)
        guards = [float(g) for g in check_guard_thresholds(guard_thresholds)]
        target = _target_column(classes, target_class)
    delta = (1.0 - confidence) / len(guards)
    _check_enough_recordings(recordings, y, classes, target, max_excess_error, recall,
                             delta, target_class)
    best = None
    for guard in guards:
        rules = [_score_rule(proba, y, recordings, exit_ms, stop, guard, target)
                 for stop in stops]
        p_values = risk_p_values([r["excess"] for r in rules], rules[0]["n_units"],
                                 max_excess_error, binary=rules[0]["binary"])
        if recall is not None:
            p_values = np.maximum(p_values, risk_p_values(
                [r["miss"] for r in rules], rules[0]["n_target_units"], 1.0 - recall,
                binary=rules[0]["target_binary"]))
        last = fixed_sequence(p_values, delta)
        for rule in rules[:last + 1]:
            if best is None or rule["mean_ms"] < best["mean_ms"]:
                best = {**rule, "delta": delta}
    if best is None and recall is None:
        raise ValueError("no rule is certified, not even deciding at the last exit alone: "
                         "too few calibration recordings")
    if best is None:
        raise ValueError(
            f"no rule is certified: even deciding at the last exit alone, the recall of "
            f"{target_class!r} does not reach recall={recall} with confidence={confidence} "
            "at any guard threshold (more calibration recordings, a lower recall or "
            "smaller guard_thresholds)")
    bound = risk_upper_bound(best["excess"], best["n_units"], 1.0 - best["delta"],
                             best["binary"])
    return CascadeCalibration(
        threshold=float(best["stop"]), guard_threshold=best["guard"],
        excess_error=float(best["excess"]), excess_error_bound=float(bound),
        recall=None if recall is None else float(1.0 - best["miss"]),
        mean_decision_ms=float(best["mean_ms"]), n_recordings=int(best["n_units"]),
        n_contacts=len(y))


def _score_rule(proba, y, recordings, exit_ms, stop, guard, target) -> dict:
    """The recording-level risks and the mean decision time of one rule (λ, τ)."""
    exits, labels = ExitRule(stop, guard, target).decide(proba)
    _, last_labels = ExitRule(np.inf, guard, target).decide(proba)
    excess = (labels != y) & (last_labels == y)
    (risk,), n_units, binary = recording_risks(excess[None, :], recordings)
    rule = {"stop": stop, "guard": guard, "excess": float(risk), "n_units": n_units,
            "binary": binary, "mean_ms": float(np.mean(exit_ms[exits])), "miss": 0.0,
            "n_target_units": 0, "target_binary": True}
    if target is not None:
        is_target = y == target
        (miss,), n_target, target_binary = recording_risks(
            (labels[is_target] != target)[None, :], recordings[is_target])
        rule.update(miss=float(miss), n_target_units=n_target, target_binary=target_binary)
    return rule


def _check_enough_recordings(recordings, y, classes, target, max_excess_error, recall,
                             delta, target_class) -> None:
    needed = required_recordings(1.0 - max_excess_error, 1.0 - delta)
    have = np.unique(recordings).size
    if have < needed:
        raise ValueError(
            f"calibration data hold {have} recordings; max_excess_error={max_excess_error} "
            f"tested at level {delta:.4g} needs at least {needed} (with no excess error at "
            "all)")
    if target is not None:
        needed = required_recordings(recall, 1.0 - delta)
        have = np.unique(recordings[y == target]).size
        if have < needed:
            raise ValueError(
                f"calibration data hold {have} recordings with {target_class!r} contacts; "
                f"recall={recall} tested at level {delta:.4g} (the confidence shared by "
                f"the guard thresholds) needs at least {needed} (with no miss at all)")


def _check_calibration_inputs(proba, y, recordings, exit_ms, classes):
    proba = np.asarray(proba, dtype=float)
    classes = np.asarray(classes)
    exit_ms = np.asarray(exit_ms, dtype=float)
    y, recordings = np.asarray(y), np.asarray(recordings)
    if proba.ndim != 3 or proba.shape[0] != len(exit_ms) or proba.shape[2] != len(classes):
        raise ValueError(
            f"proba must have shape (n_exits={len(exit_ms)}, n_contacts, "
            f"n_classes={len(classes)}), got {proba.shape}")
    if not (y.shape == recordings.shape == (proba.shape[1],)):
        raise ValueError(f"y and recordings must hold one entry per contact "
                         f"({proba.shape[1]}), got shapes {y.shape} and {recordings.shape}")
    if np.any(np.diff(exit_ms) <= 0):
        raise ValueError(f"exit_ms must increase, got {exit_ms.tolist()}")
    codes = np.searchsorted(classes, y) if np.all(classes[:-1] < classes[1:]) else None
    if codes is None or np.any(codes >= len(classes)) or np.any(classes[codes] != y):
        unknown = sorted(set(y.tolist()) - set(classes.tolist()), key=str)
        raise ValueError(f"y holds labels outside the sorted classes "
                         f"{classes.tolist()}: {unknown}")
    return proba, codes, recordings, exit_ms, classes


def check_stop_thresholds(thresholds) -> np.ndarray:
    """``thresholds`` as a validated grid of λ (1-D, strictly decreasing, in (0, 1]);
    None: :data:`DEFAULT_STOP_THRESHOLDS`.

    Examples
    --------
    >>> check_stop_thresholds([0.99, 0.9]).tolist()
    [0.99, 0.9]
    """
    grid = DEFAULT_STOP_THRESHOLDS if thresholds is None else np.asarray(thresholds, float)
    if grid.ndim != 1 or len(grid) == 0 or np.any(np.diff(grid) >= 0) or \
            not (0 < grid[-1] and grid[0] <= 1):
        raise ValueError("thresholds must be a 1-D strictly decreasing sequence in (0, 1] "
                         f"(the strictest first), got {thresholds!r}")
    return grid


def check_guard_thresholds(thresholds) -> np.ndarray:
    """``thresholds`` as a validated grid of τ (1-D, in (0, 1), distinct); None: the default.

    Examples
    --------
    >>> check_guard_thresholds(None).tolist()
    [0.02]
    """
    grid = np.asarray(DEFAULT_GUARD_THRESHOLDS if thresholds is None else thresholds, float)
    if grid.ndim != 1 or len(grid) == 0 or np.any((grid <= 0) | (grid >= 1)) or \
            len(np.unique(grid)) != len(grid):
        raise ValueError("guard_thresholds must be a 1-D sequence of distinct numbers in "
                         f"(0, 1), got {thresholds!r}")
    return grid


def _check_level(name, value):
    if isinstance(value, bool) or not isinstance(value, Real) or not 0.0 < value < 1.0:
        raise ValueError(f"{name} must be a number strictly between 0 and 1, got {value!r}")


def _target_column(classes, target_class) -> int:
    matches = np.flatnonzero(np.asarray(classes) == target_class)
    if len(matches) == 0:
        raise ValueError(f"target_class={target_class!r} is not among the classes "
                         f"{np.asarray(classes).tolist()}")
    return int(matches[0])


class ExitCascade(ClassifierMixin, BaseEstimator):
    """A contact classifier that decides at the first exit whose rule says stop, and at
    the last exit otherwise, with the stopping rule's risk controlled on calibration
    recordings (see the module's docstring for the statement and what it assumes).

    Parameters
    ----------
    exits : list of contact classifiers or None, default=None
        Unfitted, with ``predict_proba`` (graded probabilities: a threshold on one-hot
        rows can only choose all or nothing) and ``decision_latency_ms()``, deciding at
        increasing times; None: :func:`default_exits` at :data:`DEFAULT_EXIT_MS`.
    max_excess_error : float, default=0.05
        ε: the most the cascade's error rate may exceed the last exit's, in (0, 1).
    confidence : float, default=0.9
        1 - δ: the probability over the calibration recordings, in (0, 1).
    cv : int or float, default=5
        Where the calibration probabilities come from. A float in (0, 1): that fraction
        of the recordings is held out (a seeded ``GroupShuffleSplit``), the exits are
        fitted on the rest and calibrated on it (the statement then holds for these
        exits). An int >= 2: that many grouped folds give out-of-fold probabilities of
        every recording, and the exits are refitted on all of them (cross-fitting).
    thresholds : array-like or None, default=None
        λ tested, strictly decreasing in (0, 1], fixed before the data are seen; None:
        :data:`DEFAULT_STOP_THRESHOLDS`.
    target_class : label, default="human"
        The class whose recall ``recall`` guards.
    recall : float or None, default=None
        The recall of ``target_class`` to guarantee jointly (an early exit decides another
        class only while the probability of ``target_class`` is below the guard τ; the
        last exit calls ``target_class`` from τ on); None: no guard.
    guard_thresholds : array-like or None, default=None
        τ tested with ``recall``; None: :data:`DEFAULT_GUARD_THRESHOLDS`.
    random_state : int or None, default=None
        Seeds the default exits, each exit's fit and the held-out split.

    Attributes
    ----------
    exits_ : list of fitted contact classifiers
    classes_ : ndarray
    exit_ms_ : ndarray of float
        Each exit's decision time (ms after the onset).
    threshold_ : float
        λ (``inf``: the calibration certified no early stop; every contact waits for the
        last exit).
    guard_threshold_ : float or None
        τ (None without ``recall``).
    calibration_ : CascadeCalibration
        What the calibration chose, its risks, bound and mean decision time.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.linear_model import LogisticRegression
    >>> from sklearn.pipeline import make_pipeline
    >>> from skcontact.classifiers.feature_based import SummaryFeatures
    >>> rng = np.random.default_rng(0)
    >>> y = np.tile(["human", "pvc"], 120)
    >>> X = rng.normal(size=(240, 2, 100)).astype("float32")
    >>> X[y == "human", :, 20:] += 3.0                   # clear from 20 samples on
    >>> head = make_pipeline(SummaryFeatures(), LogisticRegression())
    >>> from skcontact.presets import decide_at
    >>> exits = [decide_at(d, head, prefix=True) for d in (25, 100)]
    >>> cascade = ExitCascade(exits, cv=0.5,
    ...                       random_state=0).fit(X, y, groups=np.arange(240) // 2)
    >>> labels, decided_ms = cascade.predict_with_latency(X)
    >>> bool(np.mean(labels == y) > 0.95), bool(decided_ms.mean() < 100)
    (True, True)
    """

    def __init__(self, exits=None, *, max_excess_error=DEFAULT_MAX_EXCESS_ERROR, confidence=0.9,
                 cv=5, thresholds=None, target_class="human", recall=None,
                 guard_thresholds=None, random_state=None):
        self.exits = exits
        self.max_excess_error = max_excess_error
        self.confidence = confidence
        self.cv = cv
        self.thresholds = thresholds
        self.target_class = target_class
        self.recall = recall
        self.guard_thresholds = guard_thresholds
        self.random_state = random_state

    def fit(self, X, y, groups=None):
        """Fit the exits and calibrate the stopping rule on recordings they never saw.

        Parameters
        ----------
        X : array-like of shape (n_contacts, n_channels, n_timepoints)
        y : array-like of shape (n_contacts,)
        groups : array-like of shape (n_contacts,)
            Recording of each contact (required: recordings are the unit).

        Raises
        ------
        ValueError
            With too few calibration recordings (naming how many are needed), exits not
            deciding at increasing times, or a bad parameter.
        """
        X, y = np.asarray(X), np.asarray(y)
        if groups is None:
            raise ValueError("groups is required: the calibration holds out whole "
                             "recordings and counts them as its unit")
        groups = np.asarray(groups)
        if not len(X) == len(y) == len(groups):
            raise ValueError(f"X, y and groups must hold one entry per contact, got "
                             f"{len(X)}, {len(y)} and {len(groups)}")
        exits = self._unfitted_exits()
        exit_ms = np.array([e.decision_latency_ms() for e in exits], dtype=float)
        if np.any(np.diff(exit_ms) <= 0):
            raise ValueError(f"exits must decide at increasing times, got "
                             f"{exit_ms.tolist()} ms")
        self._check_parameters()
        held_out = isinstance(self.cv, Real) and not isinstance(self.cv, Integral)
        train, held = self._split(X, y, groups) if held_out else (None, slice(None))
        y_cal, g_cal = y[held], groups[held]
        self._check_calibration_size(y_cal, g_cal)  # before any fit
        if held_out:
            fitted = [fit_with_groups(e, X[train], y[train], groups[train]) for e in exits]
            proba = self._exit_proba(fitted, X[held])
        else:
            proba = self._out_of_fold_proba(exits, X, y, groups)
            fitted = [fit_with_groups(e, X, y, groups) for e in exits]
        self.exits_, self.exit_ms_ = fitted, exit_ms
        self.classes_ = np.asarray(fitted[0].classes_)
        for exit_ in fitted:
            if not np.array_equal(exit_.classes_, self.classes_):
                raise ValueError(f"the exits learned different classes: "
                                 f"{np.asarray(exit_.classes_).tolist()} and "
                                 f"{self.classes_.tolist()}")
        self.calibration_ = calibrate_exits(
            proba, y_cal, g_cal, exit_ms, self.classes_,
            max_excess_error=self.max_excess_error, confidence=self.confidence,
            thresholds=self.thresholds, target_class=self.target_class, recall=self.recall,
            guard_thresholds=self.guard_thresholds)
        self.threshold_ = self.calibration_.threshold
        self.guard_threshold_ = self.calibration_.guard_threshold
        return self

    def predict_with_latency(self, X):
        """Each contact's class and decision time (ms after the onset: its exit's).

        Returns
        -------
        labels : ndarray of shape (n_contacts,)
        decision_ms : ndarray of float of shape (n_contacts,)
        """
        exits, labels = self._decide(self.exit_proba(X))
        return self.classes_[labels], self.exit_ms_[exits]

    def predict(self, X):
        """Each contact's class, decided at its exit."""
        return self.predict_with_latency(X)[0]

    def predict_proba(self, X):
        """The probabilities of the exit each contact is decided at (the guard may call
        ``target_class`` at the last exit where it is not the most probable)."""
        proba = self.exit_proba(X)
        exits, _ = self._decide(proba)
        return proba[exits, np.arange(proba.shape[1])]

    def decision_exits(self, X) -> np.ndarray:
        """The index of the exit each contact is decided at."""
        return self._decide(self.exit_proba(X))[0]

    def exit_proba(self, X) -> np.ndarray:
        """Every exit's probabilities, shape ``(n_exits, n_contacts, n_classes)``."""
        check_is_fitted(self, "threshold_")
        return self._exit_proba(self.exits_, X)

    def exit_rule(self) -> ExitRule:
        """The fitted stopping rule (λ, τ and the target's column), the one arithmetic of
        :meth:`predict` and of the stream."""
        check_is_fitted(self, "threshold_")
        target = (None if self.guard_threshold_ is None
                  else _target_column(self.classes_, self.target_class))
        return ExitRule(self.threshold_, self.guard_threshold_, target)

    def deployment_spec(self) -> CascadeSpec:
        """What deployment needs (:class:`~skcontact.deployment.CascadeSpec`): each exit's
        :class:`~skcontact.deployment.DeploymentSpec`, the exit times, the rule and the
        calibration's statement; streaming, save / load and the bundle take it.

        Raises
        ------
        skcontact.deployment.UndeployableError
            If an exit's spec cannot be one of the cascade's (early-decision rules in its
            vote, other channels, sampling rate, onset or classes), naming the exit.
        """
        check_is_fitted(self, "threshold_")
        calibration = self.calibration_
        guarded = self.guard_threshold_ is not None
        statement = {"max_excess_error": float(self.max_excess_error),
                     "confidence": float(self.confidence),
                     "recall": float(self.recall) if guarded else None,
                     "target_class": self.target_class if guarded else None,
                     "n_calibration_recordings": int(calibration.n_recordings)}
        owner = f"ExitCascade({', '.join(f'{ms:g}' for ms in self.exit_ms_)} ms)"
        return CascadeSpec(
            owner=owner, classes=self.classes_,
            exits=tuple(deployment_spec(e) for e in self.exits_),
            exit_ms=tuple(float(ms) for ms in self.exit_ms_), rule=self.exit_rule(),
            guarantee=statement)

    def fitted_state(self) -> tuple[dict, dict]:
        """The exits' states (:func:`skcontact.utils.estimator_state`) and the
        calibration, as JSON data and arrays (no pickle): :func:`skcontact.save`."""
        check_is_fitted(self, "threshold_")
        metas, arrays = [], {}
        for i, exit_ in enumerate(self.exits_):
            meta, exit_arrays = estimator_state(exit_, f"exits_[{i}]")
            metas.append(meta)
            arrays.update(nest_arrays(f"exit{i}", exit_arrays))
        calibration = {name: _json_number(value)
                       for name, value in vars(self.calibration_).items()}
        return {"exits_": metas, "exit_ms_": self.exit_ms_.tolist(),
                "calibration": calibration}, arrays

    def restore_fitted_state(self, meta: dict, arrays: dict):
        """Make this cascade the one :meth:`fitted_state` described; returns self."""
        self.exits_ = [restore_estimator(m, arrays_under(f"exit{i}", arrays))
                       for i, m in enumerate(meta["exits_"])]
        self.exit_ms_ = np.asarray(meta["exit_ms_"], dtype=float)
        self.classes_ = np.asarray(self.exits_[0].classes_)
        values = {name: (float("inf") if value == "inf" else value)
                  for name, value in meta["calibration"].items()}
        self.calibration_ = CascadeCalibration(**values)
        self.threshold_ = self.calibration_.threshold
        self.guard_threshold_ = self.calibration_.guard_threshold
        return self

    def _decide(self, proba):
        return self.exit_rule().decide(proba)

    def _unfitted_exits(self) -> list:
        if self.exits is None:
            return default_exits(DEFAULT_EXIT_MS, self.random_state)
        exits = list(self.exits)
        if len(exits) < 2:
            raise ValueError(f"exits must hold at least two contact classifiers, got "
                             f"{len(exits)}")
        for i, exit_ in enumerate(exits):
            if not (hasattr(exit_, "predict_proba") and hasattr(exit_, "decision_latency_ms")):
                raise ValueError(f"exits[{i}] ({type(exit_).__name__}) must have "
                                 "predict_proba and decision_latency_ms (a contact "
                                 "classifier deciding at a fixed time)")
        return [clone(e) for e in exits]

    def _check_parameters(self) -> None:
        _check_level("max_excess_error", self.max_excess_error)
        _check_level("confidence", self.confidence)
        if self.recall is not None:
            _check_level("recall", self.recall)
        cv = self.cv
        if isinstance(cv, bool) or not isinstance(cv, Real) or (
                isinstance(cv, Integral) and cv < 2) or (
                not isinstance(cv, Integral) and not 0.0 < cv < 1.0):
            raise ValueError(f"cv must be an int >= 2 (folds) or a float in (0, 1) (the "
                             f"fraction of recordings held out), got {cv!r}")

    def _split(self, X, y, groups):
        from sklearn.model_selection import GroupShuffleSplit

        split = GroupShuffleSplit(n_splits=1, test_size=self.cv,
                                  random_state=self.random_state)
        return next(iter(split.split(X, y, groups)))

    def _check_calibration_size(self, y, groups) -> None:
        """The refusal of :func:`calibrate_exits` for too few recordings, before fitting."""
        classes = np.unique(y)
        target = None
        if self.recall is not None:
            target = _target_column(classes, self.target_class)
        n_tests = 1 if self.recall is None else len(check_guard_thresholds(
            self.guard_thresholds))
        _check_enough_recordings(groups, np.searchsorted(classes, y), classes, target,
                                 self.max_excess_error, self.recall,
                                 (1.0 - self.confidence) / n_tests, self.target_class)

    def _out_of_fold_proba(self, exits, X, y, groups) -> np.ndarray:
        classes = np.unique(y)
        proba = np.zeros((len(exits), len(y), len(classes)))
        for train, held in cv_splits(X, y, groups, self.cv):
            for k, exit_ in enumerate(exits):
                fitted = fit_with_groups(clone(exit_), X[train], y[train], groups[train])
                columns = np.searchsorted(classes, fitted.classes_)
                proba[k][np.ix_(held, columns)] = fitted.predict_proba(X[held])
        return proba

    @staticmethod
    def _exit_proba(exits, X) -> np.ndarray:
        return np.stack([np.asarray(e.predict_proba(X), dtype=float) for e in exits])


def _json_number(value):
    """A calibration value as JSON data (``inf`` as the string "inf")."""
    if isinstance(value, float) and np.isinf(value):
        return "inf"
    return value


def default_exits(decision_ms, random_state=None, *, n_members=None) -> list:
    """The default exits, unfitted: at each time of ``decision_ms``, graded Hydra on the
    whole prefix (:func:`skcontact.presets.decide_at`, ``prefix=True``) in a
    :class:`~skcontact.training.SeedEnsemble` of ``n_members`` seeds from ``random_state``
    on (None: :data:`DEFAULT_EXIT_MEMBERS`; 1: one Hydra, no ensemble).

    Examples
    --------
    >>> [clf.decision_latency_ms() for clf in default_exits((25, 50), n_members=1)]
    [25.0, 50.0]
    """
    n = DEFAULT_EXIT_MEMBERS if n_members is None else n_members
    if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
        raise ValueError(f"n_members must be an int >= 1, got {n_members!r}")
    exits = [decide_at(d, fast_classifier("Hydra", random_state=random_state, graded=True),
                       prefix=True, random_state=random_state) for d in decision_ms]
    return exits if n == 1 else [with_option(e, "seed ensemble", random_state=random_state,
                                             n_members=n) for e in exits]


def early_classifier(budget_ms, *, random_state=None, max_excess_error=DEFAULT_MAX_EXCESS_ERROR,
                     confidence=0.9, recall=None):
    """The classifier that decides as early as it is safe within a budget, unfitted: an
    :class:`ExitCascade` over the exits of :func:`default_exits` at each time of
    :data:`DEFAULT_EXIT_MS` up to ``budget_ms`` (at least 25 ms: two exits), so its last
    exit decides no later than the budget; ``max_excess_error``, ``confidence`` and
    ``recall`` as in :class:`ExitCascade`. Fit it with ``groups=`` (the recordings).

    Examples
    --------
    >>> cascade = early_classifier(120, random_state=0)
    >>> [exit_.decision_latency_ms() for exit_ in cascade.exits]
    [20.0, 25.0, 30.0, 40.0, 50.0, 60.0, 75.0, 100.0]
    """
    times = [d for d in DEFAULT_EXIT_MS if d <= budget_ms]
    if len(times) < 2:
        raise ValueError(f"budget_ms must be at least {DEFAULT_EXIT_MS[1]} ms (two exits of "
                         f"{list(DEFAULT_EXIT_MS)}), got {budget_ms!r}")
    return ExitCascade(default_exits(times, random_state), max_excess_error=max_excess_error,
                       confidence=confidence, recall=recall, random_state=random_state)
