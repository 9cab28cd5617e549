"""skcontact.presets.recommend: decide_at (classifiers that read nothing after the decision
time, and decide then) and the recommended classifier per budget and aim."""

import numpy as np
import pytest
from sklearn.dummy import DummyClassifier
from sklearn.ensemble import RandomForestClassifier
from sklearn.linear_model import RidgeClassifier
from sklearn.pipeline import make_pipeline

from skcontact.classifiers.feature_based import SummaryFeatures
from skcontact.presets import decide_at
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


def test_every_budget_has_a_recommendation_built_as_its_row_says():
    pytest.importorskip("sktime")
    from skcontact.presets import AIMS, builtin_recommendations, recommended_classifier
    from skcontact.training import AugmentedClassifier, SeedEnsemble

    wrappers = {None: type(None), "augmented": AugmentedClassifier,
                "seed ensemble": SeedEnsemble}
    rows = builtin_recommendations().rows
    for aim, budget, row in [(a, b, r) for a in AIMS for b, r in rows[a].items()]:
        clf = recommended_classifier(budget, aim, random_state=0)
        inner = clf if row.option is None else clf.classifier
        if row.option is not None:
            assert isinstance(clf, wrappers[row.option])
        assert row.decides_at_ms <= budget
        assert inner.decision_latency_ms() == row.decides_at_ms
        assert (inner.component("windows").length is None) == row.prefix
        assert type(inner.component("estimator")).__name__ == (
            f"{row.window_classifier}Classifier")
        assert (inner.component("vote").kind == "soft") == (aim == "human_recall")
    assert repr(recommended_classifier(1000)) == repr(recommended_classifier(300))


def test_a_budget_below_the_frontier_is_refused_with_the_way_out():
    from skcontact.presets import recommended_classifier

    with pytest.raises(ValueError, match="budget_ms must be at least 25 ms.*decide_at"):
        recommended_classifier(20)


def test_options_and_window_classifiers_by_name():
    from sklearn.pipeline import Pipeline

    from skcontact.presets import fast_classifier, with_option

    base = decide_at(50, _forest())
    assert isinstance(with_option(base, "channel scaling"), Pipeline)
    assert with_option(base, "seed ensemble", n_members=3, random_state=1).n_members == 3
    with pytest.raises(ValueError, match="option must be one of"):
        with_option(base, "dropout")
    with pytest.raises(ValueError, match="name must be one of"):
        fast_classifier("LSTM")


def test_the_deployable_rows_are_within_the_cap_and_differ_where_measured():
    from skcontact.presets import AIMS, COMPUTE_CAP_MS, builtin_recommendations

    builtin = builtin_recommendations()
    deployable = builtin.rows["deployable"]
    assert COMPUTE_CAP_MS == 1.0 and set(AIMS) == set(builtin.rows)
    assert set(deployable) == set(builtin.rows["accuracy"]) == set(builtin.rows["human_recall"])
    # within the cap: no MultiRocket (10-14 ms per decision), no seed ensemble (3-4 ms)
    assert {r.window_classifier for r in deployable.values()} == {"Hydra"}
    assert all(r.option != "seed ensemble" for r in deployable.values())
    assert builtin.row(100) == builtin.row(100, aim="accuracy")
    assert builtin.row(250).decides_at_ms == 150
    assert builtin.row(250, aim="accuracy").decides_at_ms == 200
    assert builtin.row(75) != builtin.row(75, aim="accuracy")
    # the stored choice is checked against choose_recommendations in presets/test_choose.py
