"""decide_at: classifiers that read nothing after the decision time, and decide then."""

import numpy as np
import pytest
from sklearn.dummy import DummyClassifier
from sklearn.ensemble import RandomForestClassifier
from sklearn.linear_model import RidgeClassifier
from sklearn.pipeline import make_pipeline

from skcontact.baselines import SummaryFeatures
from skcontact.budgets import decide_at
from synthetic_contacts import make_contacts


def _forest():
    return make_pipeline(SummaryFeatures(), RandomForestClassifier(50, random_state=0))


@pytest.mark.parametrize(("decision_ms", "first_end"), [(25, 5.0), (50, 10.0), (200, 160.0)])
def test_sliding_windows_end_in_the_last_40_ms_one_per_sample(decision_ms, first_end):
    clf = decide_at(decision_ms, _forest())
    ends = clf.component("windows").window_ends_ms()
    np.testing.assert_allclose(ends, np.arange(first_end, decision_ms + 1, 5.0))
    vote = clf.component("vote")
    assert (vote.kind, vote.n_predictions, vote.stride) == ("soft", len(ends), 1)
    assert decide_at(50, RidgeClassifier()).component("vote").kind == "hard"


@pytest.mark.parametrize("prefix", [False, True])
def test_nothing_after_the_decision_time_changes_a_decision(prefix):
    X, y, groups = make_contacts(n_recordings=12, per_recording=3)
    clf = decide_at(50, _forest(), prefix=prefix, random_state=0).fit(X, y, groups=groups)
    later = X.copy()
    later[:, :, 40 + 10:] = np.random.default_rng(1).normal(size=later[:, :, 50:].shape)
    np.testing.assert_array_equal(clf.predict(later), clf.predict(X))
    assert clf.decision_latency_ms() == 50.0
    earlier = X.copy()
    earlier[:, :, 45:50] += 5.0  # the last samples before d do count
    assert not np.array_equal(clf.predict_proba(earlier), clf.predict_proba(X))


def test_a_prefix_window_starts_at_the_segments_first_sample():
    X, y, groups = make_contacts(n_recordings=6, per_recording=2)
    clf = decide_at(75, DummyClassifier(), prefix=True).fit(X, y, groups=groups)
    windows = clf.component("windows")
    assert windows.length is None and windows.mode == "fixed"
    assert clf.windows_.transform(X).shape == (len(X), X.shape[1], 40 + 15)
