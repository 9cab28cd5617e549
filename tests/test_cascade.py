"""The exit cascade: its decisions, the Learn-then-Test calibration of its stopping rule
(refusals, the risk statement over repeated draws, the human guard), the estimator's
contract and saving (its deployment: tests/deployment/test_cascade_stream.py)."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline

import skcontact
from skcontact.cascade import (
    ExitCascade,
    calibrate_exits,
    check_stop_thresholds,
    default_exits,
    early_classifier,
)
from skcontact.classifiers.convolution_based import HydraClassifier
from skcontact.classifiers.feature_based import SummaryFeatures
from skcontact.deployment import StreamingClassifier, deployment_spec
from skcontact.exit_rule import ExitRule
from skcontact.presets import decide_at
from skcontact.safety import recording_risks, required_recordings
from skcontact.training import SeedEnsemble

CLASSES = np.array(["aluminium", "human", "pvc"])
GRID = 1.0 - np.geomspace(1e-3, 0.5, 25)


def synthetic(n_recordings, rng, clear=0.7, first_wrong=0.2, per_recording=3):
    """Probabilities of two exits: the first right with 0.95 on clear contacts, else
    a coin with top probability 0.7 wrong ``first_wrong`` of the time; the last exit
    right 90 % of the time."""
    n = n_recordings * per_recording
    y = rng.integers(0, 3, n)
    is_clear = rng.random(n) < clear
    wrong = ~is_clear & (rng.random(n) < first_wrong / (1 - clear))
    first_label = np.where(wrong, (y + 1) % 3, y)
    first = np.where(is_clear, 0.025, 0.15)[:, None] * np.ones((n, 3))
    first[np.arange(n), first_label] = np.where(is_clear, 0.95, 0.7)
    last_label = np.where(rng.random(n) < 0.9, y, (y + 2) % 3)
    last = np.full((n, 3), 0.1)
    last[np.arange(n), last_label] = 0.8
    return np.stack([first, last]), CLASSES[y], np.arange(n) // per_recording


def excess_of(proba, y, recordings, threshold):
    codes = np.searchsorted(CLASSES, y)
    _, labels = ExitRule(threshold).decide(proba)
    _, last = ExitRule().decide(proba)
    (risk,), _, _ = recording_risks(((labels != codes) & (last == codes))[None], recordings)
    return risk


def test_calibration_stops_early_on_clear_contacts_within_the_excess():
    rng = np.random.default_rng(0)
    proba, y, recordings = synthetic(200, rng)
    found = calibrate_exits(proba, y, recordings, [25, 200], CLASSES,
                            max_excess_error=0.05, thresholds=GRID)
    assert 0.7 < found.threshold <= 0.95                        # clear ones stop early
    assert found.mean_decision_ms < 0.5 * (25 + 200)
    assert found.excess_error <= found.excess_error_bound <= 0.05
    assert found.n_recordings == 200 and found.n_contacts == 600


def test_risk_statement_holds_over_repeated_draws():
    """Calibrate on 100 recordings, measure the excess on 2,000 new ones: the excess may
    exceed ε in at most δ of the draws (plus the noise of 200 draws). Deciding every
    contact at the first exit costs an excess of about 0.105, just above ε: a rule chosen
    on the empirical risk alone would take it in about half of the draws."""
    rng = np.random.default_rng(1)
    epsilon, delta = 0.1, 0.1
    test = synthetic(2000, rng, first_wrong=0.117)
    assert 0.1 < excess_of(*test, 0.5) < 0.11
    failures = early = 0
    for _ in range(200):
        proba, y, recordings = synthetic(100, rng, first_wrong=0.117)
        found = calibrate_exits(proba, y, recordings, [25, 200], CLASSES,
                                max_excess_error=epsilon, confidence=1 - delta,
                                thresholds=GRID[::3])
        failures += excess_of(*test, found.threshold) > epsilon
        early += found.threshold < np.inf
    assert failures <= 200 * delta + 3 * np.sqrt(200 * delta * (1 - delta))
    assert early > 150  # and the rule is mostly not "never": the clear ones decide early


def test_refuses_too_few_recordings_naming_how_many():
    rng = np.random.default_rng(2)
    proba, y, recordings = synthetic(30, rng)
    needed = required_recordings(0.95, 0.9)
    with pytest.raises(ValueError, match=f"30 recordings.*at least {needed}"):
        calibrate_exits(proba, y, recordings, [25, 200], CLASSES, max_excess_error=0.05)


def test_guard_refuses_too_few_target_recordings_naming_how_many():
    rng = np.random.default_rng(3)
    proba, y, recordings = synthetic(120, rng)
    n_human = np.unique(recordings[y == "human"]).size
    needed = required_recordings(0.99, 1 - 0.1)          # the default grid: one τ
    assert n_human < needed
    with pytest.raises(ValueError, match=f"{n_human} recordings with 'human'.*{needed}"):
        calibrate_exits(proba, y, recordings, [25, 200], CLASSES, recall=0.99)
    shared = required_recordings(0.99, 1 - 0.1 / 5)      # five τ share δ
    with pytest.raises(ValueError, match=f"level 0.02 .*at least {shared}"):
        calibrate_exits(proba, y, recordings, [25, 200], CLASSES, recall=0.99,
                        guard_thresholds=[0.003, 0.01, 0.03, 0.1, 0.3])


def test_guard_keeps_the_recall_of_the_target():
    rng = np.random.default_rng(4)
    proba, y, recordings = synthetic(400, rng, per_recording=1)
    # humans are sometimes called pvc at the first exit with a visible P(human)
    humans = np.flatnonzero(y == "human")[::3]
    proba[0, humans] = [0.05, 0.2, 0.75]
    found = calibrate_exits(proba, y, recordings, [25, 200], CLASSES, recall=0.85,
                            max_excess_error=0.1, thresholds=GRID)
    assert found.guard_threshold is not None and found.recall >= 0.85
    exits, labels = ExitRule(found.threshold, found.guard_threshold, 1).decide(proba)
    assert not np.any((exits[humans] == 0) & (labels[humans] != 1))  # they wait


@pytest.mark.parametrize("bad, match", [
    ({"max_excess_error": 0}, "max_excess_error"), ({"confidence": 1.0}, "confidence"),
    ({"thresholds": [0.5, 0.9]}, "strictly decreasing"),
    ({"recall": 0.9, "guard_thresholds": [0, 0.1]}, "guard_thresholds"),
    ({"recall": 0.9, "target_class": "cat"}, "target_class='cat'"),
])
def test_calibration_checks_its_parameters(bad, match):
    rng = np.random.default_rng(5)
    proba, y, recordings = synthetic(100, rng)
    with pytest.raises(ValueError, match=match):
        calibrate_exits(proba, y, recordings, [25, 200], CLASSES, **bad)


def test_calibration_checks_its_inputs():
    rng = np.random.default_rng(6)
    proba, y, recordings = synthetic(60, rng)
    with pytest.raises(ValueError, match="exit_ms must increase"):
        calibrate_exits(proba, y, recordings, [200, 25], CLASSES)
    with pytest.raises(ValueError, match="shape"):
        calibrate_exits(proba[:1], y, recordings, [25, 200], CLASSES)
    with pytest.raises(ValueError, match="outside the sorted classes"):
        calibrate_exits(proba, np.where(y == "pvc", "wood", y), recordings, [25, 200],
                        CLASSES)
    assert check_stop_thresholds(None)[0] > check_stop_thresholds(None)[-1]


# -- the estimator ------------------------------------------------------------------------
def contacts(n_recordings=60, seed=0):
    """Human contacts clear from 10 ms on; aluminium and pvc apart only after 60 ms."""
    rng = np.random.default_rng(seed)
    y = np.repeat(CLASSES, n_recordings)
    X = rng.normal(size=(len(y), 2, 100)).astype("float32")
    X[y == "human", :, 22:] += 3.0
    X[y == "pvc", :, 33:] += 2.0
    return X, y, np.arange(len(y))


def head():
    return make_pipeline(SummaryFeatures(), LogisticRegression(max_iter=500))


def hydra():
    """A small Hydra with graded probabilities: it saves (fitted_state)."""
    return HydraClassifier(n_groups=8, random_state=0).graded()


@pytest.fixture(scope="module")
def fitted():
    X, y, groups = contacts()
    exits = [decide_at(d, hydra(), prefix=True) for d in (10, 100)]
    return ExitCascade(exits, cv=0.5, max_excess_error=0.1, random_state=0).fit(
        X, y, groups=groups), X, y


def test_cascade_decides_the_clear_class_early(fitted):
    cascade, X, y = fitted
    labels, decided_ms = cascade.predict_with_latency(X)
    assert set(np.unique(decided_ms)) <= {10.0, 100.0}
    assert np.mean(decided_ms[y == "human"] == 10.0) > 0.8
    assert np.mean(labels == y) > 0.9
    assert np.array_equal(cascade.predict(X), labels)
    proba = cascade.predict_proba(X)
    assert proba.shape == (len(y), 3) and np.allclose(proba.sum(axis=1), 1.0)
    exits = cascade.decision_exits(X)
    assert np.array_equal(cascade.exit_ms_[exits], decided_ms)
    assert cascade.calibration_.excess_error_bound <= 0.1


def test_cross_fitted_cascade_refits_every_exit_on_all_recordings():
    X, y, groups = contacts(50, seed=1)
    exits = [decide_at(d, head(), prefix=True) for d in (10, 100)]
    cascade = ExitCascade(exits, cv=3, max_excess_error=0.1).fit(X, y, groups=groups)
    alone = clone(exits[1]).fit(X, y)
    assert np.array_equal(cascade.exits_[1].predict_proba(X), alone.predict_proba(X))
    assert cascade.threshold_ < np.inf


def test_cascade_saves_and_loads_identically(fitted, tmp_path):
    cascade, X, _ = fitted
    loaded = skcontact.load(skcontact.save(cascade, tmp_path / "cascade.skc"))
    assert type(loaded) is ExitCascade
    assert loaded.threshold_ == cascade.threshold_
    assert loaded.calibration_ == cascade.calibration_
    for a, b in zip(loaded.predict_with_latency(X), cascade.predict_with_latency(X),
                    strict=True):
        assert np.array_equal(a, b)


def test_cascade_never_stopping_early_saves_its_infinite_threshold(tmp_path):
    X, y, groups = contacts(50, seed=2)
    exits = [decide_at(d, hydra(), prefix=True) for d in (10, 100)]
    cascade = ExitCascade(exits, cv=0.5, thresholds=[1.0], random_state=0).fit(
        X, y, groups=groups)
    assert cascade.threshold_ in (np.inf, 1.0)
    loaded = skcontact.load(skcontact.save(cascade, tmp_path / "never.skc"))
    assert loaded.threshold_ == cascade.threshold_


@pytest.mark.parametrize("params, match", [
    ({"cv": 1}, "cv must be"), ({"cv": 1.5}, "cv must be"),
    ({"exits": [decide_at(d, head(), prefix=True) for d in (100, 10)]}, "increasing times"),
    ({"exits": [decide_at(10, head(), prefix=True)]}, "at least two"),
    ({"exits": [head(), head()]}, "decision_latency_ms"),
])
def test_cascade_checks_its_parameters(params, match):
    X, y, groups = contacts(20)
    params = {"exits": [decide_at(d, head(), prefix=True) for d in (10, 100)], **params}
    with pytest.raises(ValueError, match=match):
        ExitCascade(**params).fit(X, y, groups=groups)


def test_cascade_requires_recordings_and_refuses_too_few():
    X, y, groups = contacts(20)
    exits = [decide_at(d, head(), prefix=True) for d in (10, 100)]
    with pytest.raises(ValueError, match="groups is required"):
        ExitCascade(exits).fit(X, y)
    with pytest.raises(ValueError, match="30 recordings; max_excess_error=0.05.*at least 45"):
        ExitCascade(exits, cv=0.5, max_excess_error=0.05, random_state=0).fit(
            X, y, groups=groups)


def test_cascade_is_a_scikit_learn_estimator():
    cascade = ExitCascade(max_excess_error=0.1, recall=0.9)
    assert clone(cascade).get_params()["recall"] == 0.9
    assert ExitCascade().set_params(cv=0.3).cv == 0.3
    (exit_,) = default_exits([25])                     # a seed ensemble of prefix classifiers
    assert exit_.classifier.component("windows").length is None


def test_default_exits_average_seeds_when_asked(tmp_path):
    (single,) = default_exits([25], random_state=4, n_members=1)
    (ensemble,) = default_exits([25], random_state=4, n_members=3)
    assert type(ensemble).__name__ == "SeedEnsemble" and ensemble.n_members == 3
    assert repr(ensemble.classifier) == repr(single) and ensemble.random_state == 4
    assert ensemble.decision_latency_ms() == 25.0
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="n_members must be an int >= 1"):
            default_exits([25], n_members=bad)
    X, y, groups = contacts(50, seed=3)
    exits = [SeedEnsemble(decide_at(d, hydra(), prefix=True), n_members=2, random_state=0)
             for d in (10, 100)]
    cascade = ExitCascade(exits, cv=0.5, max_excess_error=0.1, random_state=0).fit(
        X, y, groups=groups)
    assert cascade.exit_ms_.tolist() == [10.0, 100.0]
    loaded = skcontact.load(skcontact.save(cascade, tmp_path / "ensembles.skc"))
    for a, b in zip(loaded.predict_with_latency(X), cascade.predict_with_latency(X),
                    strict=True):
        assert np.array_equal(a, b)
    assert all(deployment_spec(e).unavailable_reason() is None for e in cascade.exits_)
    streamed = StreamingClassifier(cascade, backend="torch").replay_contacts(X)
    assert [d.label for d in streamed] == cascade.predict(X).tolist()
    assert [d.exit for d in streamed] == cascade.decision_exits(X).tolist()


def test_the_budget_preset_takes_the_default_exits_up_to_the_budget():
    cascade = early_classifier(120, random_state=3, max_excess_error=0.1)
    assert [repr(e) for e in cascade.exits] == [
        repr(e) for e in default_exits((20, 25, 30, 40, 50, 60, 75, 100), random_state=3)]
    assert cascade.max_excess_error == 0.1 and cascade.random_state == 3
    with pytest.raises(ValueError, match="budget_ms must be at least 25"):
        early_classifier(24)
