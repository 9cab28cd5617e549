"""The accuracy-latency frontier: decisions under a time budget, rows with intervals, early
deciders' summaries, and the whole-prefix window."""

import numpy as np
import pytest
from sklearn.base import BaseEstimator, ClassifierMixin

from skcontact import ContactClassifier, ContactWindows, MajorityVote
from skcontact.evaluation import (
    early_summary,
    frontier_row,
    harmonic_mean,
    per_class_recall,
    truncated_predictions,
)
from synthetic_contacts import make_contacts
from tiny_models import sliding_pipeline


@pytest.fixture(scope="module")
def fitted():
    X, y, groups = make_contacts(n_recordings=9)
    clf = sliding_pipeline(vote=MajorityVote(n_predictions=6)).fit(X, y, groups=groups)
    return clf, X, y, groups


def test_a_budget_reads_only_the_voting_windows_complete_by_then(fitted):
    clf, X, _, _ = fitted
    ends = clf.decision_schedule_.ends_ms()  # 15, 30, ..., 90 ms
    decided = truncated_predictions(clf, X, decision_ms=(10, ends[0], ends[2] + 4, 300))
    assert decided[10] is None  # not even the first window is complete
    proba = clf.predict_proba_windows(X)
    one = clf.classes_[proba[:, 0].argmax(axis=1)]
    assert np.array_equal(decided[ends[0]], one)
    three = clf.classes_[MajorityVote(n_predictions=3).decide(proba[:, :3])]
    assert np.array_equal(decided[ends[2] + 4], three)
    assert np.array_equal(decided[300], clf.predict(X))  # every window: the full vote


def test_rows_carry_an_interval_the_count_and_recall_human_first(fitted):
    clf, X, y, groups = fitted
    row = frontier_row("m", "skcontact", 90, y, clf.predict(X), groups)
    assert row["ci_low"] <= row["accuracy"] <= row["ci_high"]
    assert row["n_contacts"] == len(y) and row["decision_ms"] == 90.0
    recall = [key for key in row if key.startswith("recall_")]
    assert recall[0] == "recall_human" and len(recall) == 3
    empty = frontier_row("m", "skcontact", 10, y, None, groups)
    assert np.isnan(empty["accuracy"]) and np.isnan(empty["ci_low"])


def test_per_class_recall_puts_the_costly_miss_first():
    recall = per_class_recall(["pvc", "human", "aluminium", "human"],
                              ["pvc", "pvc", "aluminium", "human"])
    assert list(recall) == ["human", "aluminium", "pvc"] and recall["human"] == 0.5


def test_harmonic_mean_follows_sktime():
    assert harmonic_mean(1.0, 0.0) == 1.0 and harmonic_mean(0.0, 1.0) == 0.0
    assert harmonic_mean(0.8, 0.5) == pytest.approx(2 * 0.8 * 0.5 / 1.3)


def test_early_summary_of_per_contact_decision_times():
    row = early_summary("rule", "skcontact", ["a", "a", "b"], ["a", "b", "b"], [30, 60, 900])
    assert row["accuracy"] == pytest.approx(2 / 3) and row["median_decision_ms"] == 60
    assert row["harmonic_mean"] == 0.0 or row["harmonic_mean"] < row["accuracy"]
    with pytest.raises(ValueError, match="one entry per contact"):
        early_summary("rule", "skcontact", ["a"], ["a", "b"], [1.0])


class _Recorder(ClassifierMixin, BaseEstimator):
    def fit(self, X, y):
        self.seen_ = np.array(X)
        self.classes_ = np.unique(y)
        return self

    def predict(self, X):
        return np.full(len(X), self.classes_[0])


def test_the_whole_prefix_window_holds_every_sample_up_to_the_decision_time():
    X = np.tile(np.arange(100, dtype=np.float32), (6, 2, 1))  # value = time index
    clf = ContactClassifier(
        windows=ContactWindows(mode="fixed", length=None, offset_ms=50),
        estimator=_Recorder(), vote=MajorityVote(n_predictions=1), validation_fraction=None,
    ).fit(X, np.tile(["a", "b"], 3))
    seen = clf.estimator_.seen_
    assert seen.shape == (6, 2, 50) and np.array_equal(seen[0, 0], np.arange(50))
    assert clf.decision_latency_ms() == 50.0
    with pytest.raises(ValueError, match="length=None .* needs mode='fixed'"):
        ContactWindows(length=None).fit(X)
