"""Graded probabilities for the ridge heads (with_temperature): the decisions stay the
ridge's, the probabilities are a temperature softmax of its decision values, and they reach
every deployment path (torch module, fitted state)."""

import numpy as np
import pytest
import torch
from sklearn.base import clone
from sklearn.linear_model import LogisticRegression

from skcontact.classifiers.convolution_based import (
    HydraClassifier,
    MiniRocketClassifier,
    default_hydra_head,
    default_minirocket_head,
    with_temperature,
)


def data(n_classes, n=90, seed=0):
    rng = np.random.default_rng(seed)
    y = np.arange(n) % n_classes
    X = rng.normal(size=(n, 3, 24)).astype(np.float32)
    X[:, 0, 8:] += 0.6 * y[:, None]          # overlapping classes: probabilities in between
    return X, np.array(["human", "pvc", "aluminium"])[y]


def hydra(head=None):
    return HydraClassifier(n_kernels=4, n_groups=8, head=head, random_state=0)


@pytest.mark.parametrize("n_classes", [2, 3])
def test_decisions_are_the_ridges_and_probabilities_are_graded(n_classes):
    X, y = data(n_classes)
    plain = hydra().fit(X, y)
    graded = hydra(with_temperature(default_hydra_head())).fit(X, y)
    assert not hasattr(plain, "predict_proba") and hasattr(graded, "predict_proba")
    np.testing.assert_array_equal(graded.predict(X), plain.predict(X))
    proba = graded.predict_proba(X)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-12)
    assert len(np.unique(proba.round(6))) > 20 and 0.0 < proba.min() and proba.max() < 1.0
    np.testing.assert_array_equal(graded.classes_[proba.argmax(axis=1)], graded.predict(X))


@pytest.mark.filterwarnings("ignore:`torch.jit:DeprecationWarning")
@pytest.mark.parametrize("n_classes", [2, 3])
def test_the_torch_module_gives_the_temperature_probabilities(n_classes):
    X, y = data(n_classes)
    graded = hydra(with_temperature(default_hydra_head())).fit(X, y)
    module = graded.inference_module()
    with torch.inference_mode():
        p = module(torch.from_numpy(X)).numpy()
    # float32 features and layers against scikit-learn's float64 head
    np.testing.assert_allclose(p, graded.predict_proba(X), atol=1e-4)
    traced = torch.jit.trace(module, torch.from_numpy(X[:1]))
    with torch.inference_mode():
        np.testing.assert_allclose(traced(torch.from_numpy(X[:5])).numpy(), p[:5], atol=1e-6)


def test_the_fitted_state_restores_the_temperature_head_without_pickle():
    X, y = data(3)
    graded = hydra(with_temperature(default_hydra_head())).fit(X, y)
    meta, arrays = graded.fitted_state()
    restored = clone(graded).restore_fitted_state(meta, arrays)
    np.testing.assert_array_equal(restored.predict_proba(X), graded.predict_proba(X))


def test_minirocket_takes_a_temperature_head_too():
    pytest.importorskip("sktime")
    X, y = data(3)
    clf = MiniRocketClassifier(n_kernels=84, head=with_temperature(default_minirocket_head()),
                               random_state=0).fit(X, y)
    plain = MiniRocketClassifier(n_kernels=84, random_state=0).fit(X, y)
    np.testing.assert_array_equal(clf.predict(X), plain.predict(X))
    with torch.inference_mode():
        p = clf.inference_module()(torch.from_numpy(X)).numpy()
    np.testing.assert_allclose(p, clf.predict_proba(X), atol=1e-4)


def test_with_temperature_errors_name_the_input():
    with pytest.raises(ValueError, match="n_folds must be an integer of at least 2"):
        with_temperature(default_hydra_head(), n_folds=1)
    from sklearn.neighbors import KNeighborsClassifier

    with pytest.raises(TypeError, match="KNeighborsClassifier has none"):
        with_temperature(KNeighborsClassifier())
    # a bare classifier is wrapped as it is; the given head is not modified
    head = LogisticRegression()
    wrapped = with_temperature(head, n_folds=3)
    assert wrapped.estimator is not head and wrapped.cv.n_splits == 3


def test_graded_copies_keep_parameters_and_wrap_the_default_head():
    clf = HydraClassifier(n_kernels=4, n_groups=8, random_state=3)
    graded = clf.graded(n_folds=4)
    assert clf.head is None and graded.get_params()["n_groups"] == 8
    assert graded.head[-1].cv.n_splits == 4 and graded.random_state == 3


@pytest.mark.parametrize("budget", [25, 75, 100, 150])
def test_graded_recommendations_vote_softly_on_graded_window_classifiers(budget):
    from skcontact.presets import recommended_classifier

    clf = recommended_classifier(budget, random_state=0, graded=True)
    inner = getattr(clf, "classifier", clf)             # AugmentedClassifier / SeedEnsemble
    assert inner.component("vote").kind == "soft"
    assert hasattr(inner.component("estimator"), "predict_proba")


def test_a_graded_prefix_recommendation_decides_as_the_plain_one():
    from skcontact.cli.quick import quick_subset
    from skcontact.datasets import load_panda_contacts
    from skcontact.presets import recommended_classifier

    train = quick_subset(load_panda_contacts("train"))
    test = quick_subset(load_panda_contacts("test"))
    plain = recommended_classifier(100, random_state=0).fit(train.X, train.y, groups=train.groups)
    graded = recommended_classifier(100, random_state=0, graded=True).fit(
        train.X, train.y, groups=train.groups)
    np.testing.assert_array_equal(graded.predict(test.X), plain.predict(test.X))
    proba = graded.predict_proba(test.X)
    assert len(np.unique(proba.round(6))) > 10        # no longer one-hot


def test_a_graded_pipeline_saves_and_loads_without_pickle(tmp_path):
    """Its head's parameters (the ridge's grid of penalties, an array; the calibration's
    folds, a splitter; Hydra's SignedSquareRoot) go through the model file's JSON."""
    from skcontact import load, save
    from skcontact.presets import decide_at

    X, y = data(3)
    X = np.concatenate([X, X[:, :, :16]], axis=2)       # 40 samples: a 30 ms prefix + more
    clf = decide_at(100, hydra().graded(), prefix=True, random_state=0)
    clf.set_params(windows__onset_index=10).fit(X, y)
    loaded = load(save(clf, tmp_path / "graded.skc"))
    np.testing.assert_array_equal(loaded.predict_proba(X), clf.predict_proba(X))
    head = loaded.estimator_.head
    assert type(head[0]).__name__ == "SignedSquareRoot"
    assert type(head[-1].cv).__name__ == "StratifiedKFold"
    np.testing.assert_array_equal(head[-1].estimator.alphas, np.logspace(-3, 3, 10))


def test_recommended_for_human_recall_is_the_measured_choice_graded():
    from skcontact.presets import builtin_recommendations, recommended_classifier

    rows = builtin_recommendations().rows
    # the human-recall row decides when the accuracy row does; only at 25 ms it differs
    assert {b: r.decides_at_ms for b, r in rows["human_recall"].items()} == {
        b: r.decides_at_ms for b, r in rows["accuracy"].items()}
    assert [b for b in rows["accuracy"] if rows["human_recall"][b] != rows["accuracy"][b]] \
        == [25]
    at200 = recommended_classifier(250, "human_recall", random_state=0)  # accuracy's 200
    assert at200.decision_latency_ms() == 200.0
    at25 = recommended_classifier(30, "human_recall", random_state=0)
    assert type(at25).__name__ == "SeedEnsemble"
    assert type(at25.classifier.component("estimator")).__name__ == "HydraClassifier"
    assert at25.classifier.component("vote").kind == "soft"
    at100 = recommended_classifier(120, "human_recall", random_state=0)
    assert at100.decision_latency_ms() == 100.0 and hasattr(
        at100.component("estimator"), "predict_proba")
    for bad in (1, "yes"):
        with pytest.raises(ValueError, match="graded must be True, False or None"):
            recommended_classifier(100, "human_recall", graded=bad)
