"""skcontact estimators as sktime classifiers: sktime's own checks and evaluation tools."""

import numpy as np
import pytest

pytest.importorskip("sktime")

from sklearn.model_selection import PredefinedSplit
from sktime.classification.model_evaluation import evaluate
from sktime.utils.estimator_checks import check_estimator

from skcontact import ContactWindows, MajorityVote
from skcontact.evaluation import recording_folds
from skcontact.interop import AsSktimeClassifier
from synthetic_contacts import make_contacts
from tiny_models import sliding_pipeline, tiny_gru


def failures(results):
    return {name: result for name, result in results.items() if result != "PASSED"}


def test_sktime_check_estimator_passes_on_every_test_parameter_set():
    """sktime's own suite over all of ``get_test_params`` (networks, an sktime baseline,
    MiniRocket), ``test_set_params`` included: skorch's callbacks round trip."""
    results = check_estimator(AsSktimeClassifier, verbose=False)
    assert len(results) > 300
    assert sum(name.startswith("test_set_params[") for name in results) == 4
    assert failures(results) == {}


@pytest.fixture(scope="module")
def contacts():
    return make_contacts(n_recordings=9, per_recording=2, n_channels=3)


def small_contact_classifier():
    return sliding_pipeline(windows=ContactWindows(offset_ms=15, step=6),
                            estimator=tiny_gru(lr=0.05), vote=MajorityVote(n_predictions=8),
                            validation_fraction=None)


def test_sktime_evaluate_accepts_a_contact_classifier_split_by_recording(contacts):
    X, y, groups = contacts
    # sktime's evaluate calls cv.split(instance index) with no groups (and, despite its
    # docstring, takes no list of splits): fix each recording's fold up front instead
    by_recording = PredefinedSplit(recording_folds(y, groups, n_splits=3, random_state=0))
    scores = evaluate(AsSktimeClassifier(small_contact_classifier()), cv=by_recording, X=X,
                      y=y, error_score="raise")
    assert len(scores) == 3
    assert scores.filter(like="test_").iloc[:, 0].mean() > 0.5  # chance: 1/3


def test_predictions_and_probabilities_follow_the_wrapped_classifier(contacts):
    X, y, _ = contacts
    wrapped = AsSktimeClassifier(small_contact_classifier()).fit(X, y)
    assert wrapped.classes_.tolist() == ["aluminium", "human", "pvc"]
    np.testing.assert_array_equal(wrapped.predict(X), wrapped.estimator_.predict(X))
    np.testing.assert_allclose(wrapped.predict_proba(X), wrapped.estimator_.predict_proba(X))
    assert wrapped.get_params()["estimator__vote__n_predictions"] == 8


def test_predict_proba_tag_follows_the_estimator():
    from sklearn.linear_model import RidgeClassifier

    assert AsSktimeClassifier().get_tag("capability:predict_proba")
    assert not AsSktimeClassifier(RidgeClassifier()).get_tag("capability:predict_proba")
