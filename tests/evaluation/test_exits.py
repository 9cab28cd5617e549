"""calibrate_confidence: the confidence exit chosen by grouped CV for a target accuracy."""

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline

from skcontact import ContactClassifier, ContactWindows, MajorityVote
from skcontact.classifiers.feature_based import SummaryFeatures
from skcontact.evaluation import calibrate_confidence, cv_splits


def _data(shift=1.0, n=60, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, 2, 100)).astype("float32")
    y = np.tile(["human", "pvc"], n // 2)
    X[y == "pvc", :, 40:] += shift
    return X, y, np.arange(n) // 2


def _classifier():
    return ContactClassifier(windows=ContactWindows(offset_ms=15, step=4),
                             estimator=make_pipeline(SummaryFeatures(), LogisticRegression()),
                             vote=MajorityVote(kind="soft", n_predictions=8), random_state=0)


@pytest.fixture(scope="module")
def found():
    X, y, groups = _data()
    return calibrate_confidence(_classifier(), X, y, groups, target_accuracy=0.8,
                                thresholds=(0.95, 0.6, 0.8))


def test_the_plain_row_is_the_classifiers_own_cross_validated_vote(found):
    X, y, groups = _data()
    correct = 0
    for train, held in cv_splits(X, y, groups, 3):
        fitted = clone(_classifier()).fit(X[train], y[train], groups=groups[train])
        correct += int(np.sum(fitted.predict(X[held]) == y[held]))
    plain = found.table.iloc[0]
    assert np.isnan(plain.confidence) and plain.n_contacts == 60
    assert plain.accuracy == pytest.approx(correct / 60)
    # the 8th voting window: offset 15 ms + 7 strides of 3 samples (15 ms) at 200 Hz
    assert plain.mean_decision_ms == plain.median_decision_ms == 15 + 7 * 15
    assert list(found.table.columns[4:6]) == ["recall_human", "recall_pvc"]


def test_exits_never_decide_later_and_the_choice_is_the_earliest_that_keeps_the_target(found):
    table = found.table
    assert table.confidence.iloc[1:].tolist() == [0.6, 0.8, 0.95]  # sorted
    assert (table.mean_decision_ms.iloc[1:] <= table.mean_decision_ms.iloc[0]).all()
    reached = table.iloc[1:][table.accuracy.iloc[1:] >= 0.8]
    if len(reached):
        assert found.confidence == reached.sort_values("mean_decision_ms").confidence.iloc[0]
        assert found.vote_params() == {"vote__confidence": found.confidence,
                                       "vote__min_predictions": 2}
    else:
        assert found.confidence is None


def test_an_unreachable_target_chooses_no_exit():
    X, y, groups = _data(shift=0.0)
    found = calibrate_confidence(_classifier(), X, y, groups, target_accuracy=1.0,
                                 thresholds=(0.6,))
    assert found.confidence is None and found.vote_params() == {}
    assert len(found.table) == 2


def test_a_maximal_drop_sets_the_target_below_the_plain_vote(found):
    X, y, groups = _data()
    relative = calibrate_confidence(_classifier(), X, y, groups, max_drop=0.05,
                                    thresholds=(0.95, 0.6, 0.8))
    plain = relative.table.accuracy.iloc[0]
    assert relative.target_accuracy == pytest.approx(plain - 0.05)
    assert relative.table.equals(found.table)  # same folds, same fits


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"target_accuracy": None}, "give exactly one of target_accuracy and max_drop"),
    ({"max_drop": 0.1}, "give exactly one of target_accuracy and max_drop"),
    ({"target_accuracy": None, "max_drop": 1.0}, r"max_drop must be in \[0, 1\)"),
    ({"groups": None}, "groups is required"),
    ({"target_accuracy": 0}, "target_accuracy must be in \\(0, 1\\]"),
    ({"target_accuracy": 1.5}, "target_accuracy must be in \\(0, 1\\]"),
    ({"thresholds": ()}, "thresholds must be numbers in \\(0, 1\\]"),
    ({"thresholds": (0.5, 1.2)}, "thresholds must be numbers in \\(0, 1\\]"),
])
def test_calibration_names_bad_arguments(kwargs, message):
    X, y, groups = _data(n=12)
    arguments = {"groups": groups, "target_accuracy": 0.9, **kwargs}
    groups = arguments.pop("groups")
    with pytest.raises(ValueError, match=message):
        calibrate_confidence(_classifier(), X, y, groups, **arguments)
