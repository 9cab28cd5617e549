"""Evaluation helpers: per-contact scores, latency, voting tables, splits by recording, plots."""

import subprocess
import sys
import time

import matplotlib
import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.linear_model import LogisticRegression, RidgeClassifier
from sklearn.metrics import classification_report
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer

from skcontact import ContactClassifier, ContactWindows, MajorityVote
from skcontact.evaluation import (
    RepeatedRecordingCV,
    confusion_table,
    cross_validate_contacts,
    decision_latency,
    evaluate_contacts,
    max_n_predictions,
    median_call_ms,
    model_time_ms,
    per_class_table,
    recording_cv,
    revoted,
    voting_table,
)
from skcontact.evaluation.plotting import plot_confusion_matrix, plot_preprocessing, plot_voting
from skcontact.presets import paper_grid
from synthetic_contacts import make_contacts

matplotlib.use("Agg")


def flatten(X):
    return X.reshape(len(X), -1)


def linear(head=None):
    """A fast, deterministic window classifier on 3-D windows."""
    return make_pipeline(FunctionTransformer(flatten), head or LogisticRegression(C=0.05))


def contact_classifier(vote=None, head=None, **windows):
    return ContactClassifier(
        windows=ContactWindows(**{"offset_ms": 15, "step": 4, **windows}),
        estimator=linear(head), vote=vote or MajorityVote(n_predictions=15), random_state=0,
    )


@pytest.fixture(scope="module")
def data():
    train = make_contacts(n_recordings=12, per_recording=3, n_channels=3, seed=0)
    test = make_contacts(n_recordings=6, per_recording=3, n_channels=3, seed=1)
    return train, test


@pytest.fixture(scope="module")
def fitted(data):
    (X, y, groups), _ = data
    return contact_classifier().fit(X, y, groups)


def test_per_class_table_matches_scikit_learn():
    rng = np.random.default_rng(0)
    y_true = rng.choice(["aluminium", "human", "pvc"], size=60)
    y_pred = np.where(rng.random(60) < 0.7, y_true, rng.choice(["human", "pvc"], size=60))
    table = per_class_table(y_true, y_pred)
    report = classification_report(y_true, y_pred, output_dict=True)
    for label in ["aluminium", "human", "pvc"]:
        assert table.loc["precision", label] == pytest.approx(report[label]["precision"])
        assert table.loc["recall", label] == pytest.approx(report[label]["recall"])
        assert table.loc["f1", label] == pytest.approx(report[label]["f1-score"])
        assert table.loc["support", label] == report[label]["support"]


def test_confusion_table_rows_are_true_classes():
    table = confusion_table(["a", "a", "b", "c"], ["a", "c", "b", "c"], labels=["a", "b", "c"])
    assert table.loc["a", "c"] == 1 and table.loc["c", "a"] == 0
    normalized = confusion_table(["a", "a", "b"], ["a", "b", "b"], normalize="true")
    np.testing.assert_allclose(normalized.sum(axis=1), 1.0)
    with pytest.raises(ValueError, match="normalize"):
        confusion_table(["a"], ["a"], normalize="rows")
    with pytest.raises(ValueError, match="y_pred holds 1"):
        confusion_table(["a", "b"], ["a"])


def test_voting_table_equals_classifiers_fitted_with_each_vote(data, fitted):
    (X, y, groups), (X_test, y_test, _) = data
    table = voting_table(fitted, X_test, y_test, n_predictions=(1, 8, 15))
    assert len(table) == 6
    for row in table.itertuples():
        vote = MajorityVote(kind=row.kind, n_predictions=row.n_predictions)
        refit = contact_classifier(vote=vote).fit(X, y, groups)
        assert row.accuracy == pytest.approx(refit.score(X_test, y_test))
        again = revoted(fitted, row.kind, row.n_predictions)
        assert again.score(X_test, y_test) == pytest.approx(row.accuracy)
        assert row.data_latency_ms == refit.decision_latency_ms()


def test_voting_table_marks_what_cannot_be_computed(data):
    (X, y, groups), (X_test, y_test, _) = data
    # fit itself refuses N_p = 15 at Δoffset = 100 ms: the windows would end at 310 ms
    late = contact_classifier(vote=MajorityVote(n_predictions=8), offset_ms=100)
    late.fit(X, y, groups)
    assert max_n_predictions(late, X.shape[2]) == 14
    table = voting_table(late, X_test, y_test, n_predictions=(8, 15)).set_index(
        ["kind", "n_predictions"]
    )
    assert np.isnan(table.loc[("hard", 15), "accuracy"])
    assert not np.isnan(table.loc[("hard", 8), "accuracy"])
    ridge = contact_classifier(head=RidgeClassifier()).fit(X, y, groups)
    table = voting_table(ridge, X_test, y_test, n_predictions=(8,))
    assert table.set_index("kind").accuracy.isna().tolist() == [False, True]


def test_latency_is_data_time_plus_model_time(data, fitted):
    (X, _, _), _ = data
    assert model_time_ms(fitted, X, n_repeats=5) > 0
    latency = decision_latency(fitted, X, n_repeats=5)
    assert latency["data_ms"] == 15 + 14 * 15
    assert latency["latency_ms"] == pytest.approx(latency["data_ms"] + latency["model_ms"])


def test_median_call_ms_cycles_inputs_after_warmup_and_refuses_none():
    seen = []
    assert 0 <= median_call_ms(seen.append, ["a", "b", "c"], n_repeats=5, warmup=2) < 1000
    assert seen == ["a", "a", "a", "b", "c", "a", "b"]
    assert median_call_ms(time.sleep, [0.02], n_repeats=3, warmup=0) >= 20
    with pytest.raises(ValueError, match="inputs must hold at least one"):
        median_call_ms(seen.append, [])
    with pytest.raises(ValueError, match="n_repeats"):
        median_call_ms(seen.append, [1], n_repeats=0)


def test_evaluate_contacts(data, fitted):
    _, (X_test, y_test, _) = data
    result = evaluate_contacts(fitted, X_test, y_test, n_repeats=3)
    assert result.accuracy == pytest.approx(fitted.score(X_test, y_test))
    assert result.confusion.to_numpy().sum() == result.n_contacts == len(y_test)
    assert list(result.per_class.columns) == fitted.classes_.tolist()
    assert set(result.latency) == {"data_ms", "model_ms", "latency_ms"}


class RecordingGroups(ContactClassifier):
    """Remembers the recordings each fit saw (class attribute: clones share it)."""

    seen: list = []  # noqa: RUF012

    def fit(self, X, y, groups=None):
        RecordingGroups.seen.append(set(groups))
        return super().fit(X, y, groups)


def test_cross_validation_holds_out_whole_recordings(data):
    (X, y, groups), _ = data
    RecordingGroups.seen = []
    clf = RecordingGroups(windows=ContactWindows(step=4), estimator=linear(),
                          vote=MajorityVote(n_predictions=8), random_state=0)
    scores = cross_validate_contacts(clf, X, y, groups, cv=3, random_state=0)
    assert len(scores) == 3 and scores.test_score.between(0, 1).all()
    assert len(RecordingGroups.seen) == 3
    assert set().union(*RecordingGroups.seen) == set(groups)
    for train, test in recording_cv(3, random_state=0).split(X, y, groups):
        assert not set(groups[train]) & set(groups[test])
    with pytest.raises(ValueError, match="groups"):
        cross_validate_contacts(clf, X, y, None)


@given(n_recordings=st.integers(6, 30), n_splits=st.integers(2, 3),
       n_repeats=st.integers(1, 4), seed=st.integers(0, 2**31 - 1))
@settings(max_examples=40, deadline=None)
def test_repeated_recording_cv_partitions_every_repeat(n_recordings, n_splits, n_repeats,
                                                       seed):
    groups = np.repeat(np.arange(n_recordings), 3)
    y = groups % 2
    cv = RepeatedRecordingCV(n_splits, n_repeats, random_state=seed)
    folds = list(cv.split(groups, y, groups))
    assert len(folds) == cv.get_n_splits() == n_splits * n_repeats
    for repeat in range(n_repeats):
        tests = [test for _, test in folds[repeat * n_splits:(repeat + 1) * n_splits]]
        assert sorted(np.concatenate(tests)) == list(range(len(groups)))
    for train, test in folds:
        assert not set(groups[train]) & set(groups[test])
    again = list(RepeatedRecordingCV(n_splits, n_repeats, random_state=seed).split(
        groups, y, groups))
    assert all(np.array_equal(a[1], b[1]) for a, b in zip(folds, again, strict=True))


def test_repeats_shuffle_the_recordings_differently():
    groups = np.repeat(np.arange(30), 2)
    folds = list(RepeatedRecordingCV(3, 2, random_state=0).split(groups, groups % 3, groups))
    first = {frozenset(groups[test]) for _, test in folds[:3]}
    second = {frozenset(groups[test]) for _, test in folds[3:]}
    assert first != second
    with pytest.raises(ValueError, match="groups"):
        next(RepeatedRecordingCV().split(groups, groups, None))
    with pytest.raises(ValueError, match="n_repeats"):
        RepeatedRecordingCV(3, 0).get_n_splits()


def test_repeated_cross_validation_numbers_the_repeats(data):
    (X, y, groups), _ = data
    clf = ContactClassifier(windows=ContactWindows(step=4), estimator=linear(),
                            vote=MajorityVote(n_predictions=8), random_state=0)
    scores = cross_validate_contacts(clf, X, y, groups, cv=2, n_repeats=2)
    assert scores.repeat.tolist() == [0, 0, 1, 1]
    assert scores.test_score.between(0, 1).all()
    with pytest.raises(ValueError, match="n_repeats needs an int cv"):
        cross_validate_contacts(clf, X, y, groups, cv=recording_cv(2), n_repeats=2)


def test_paper_grid_configures_a_contact_classifier():
    grid = paper_grid()
    assert len(grid) == 18
    assert sum(p["windows__mode"] == "fixed" for p in grid) == 6
    for params in grid:
        ContactClassifier().set_params(**params).windows.n_windows()


def test_plots_draw_means_and_spreads():
    confusion = confusion_table(["a", "b", "b"], ["a", "b", "a"])
    ax = plot_confusion_matrix(confusion, title="test")
    assert ax.get_title() == "test" and len(ax.texts) == 4
    grid = pd.DataFrame([
        {"mode": p["windows__mode"], "offset_ms": p["windows__offset_ms"],
         "step": p.get("windows__step"), "accuracy": acc, "seed": seed}
        for p in paper_grid(offsets_ms=(5, 50)) for seed, acc in enumerate((0.7, 0.8))
    ])
    ax = plot_preprocessing(grid)
    assert len(ax.get_lines()) >= 3
    voting = pd.DataFrame({"model": ["GRU"] * 4, "kind": ["hard", "hard", "soft", "soft"],
                           "n_predictions": [8, 15, 8, 15], "accuracy": [0.8, 0.9, 0.7, 0.9]})
    labels = [t.get_text() for t in plot_voting(voting).get_legend().get_texts()]
    assert labels == ["GRU HV", "GRU SV"]


def test_optional_dependencies_are_imported_lazily():
    """``import skcontact`` and these modules need neither sktime nor matplotlib."""
    code = (
        "import sys, skcontact, skcontact.evaluation, skcontact.registry, "
        "skcontact.classifiers.convolution_based, skcontact.interop; "
        "assert 'matplotlib' not in sys.modules and 'sktime' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
