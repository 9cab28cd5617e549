"""Baselines in the estimator slot: the sktime adapter, the fast MiniRocket, the registry."""

import numpy as np
import pytest
import torch

pytest.importorskip("sktime")

from sklearn.base import clone
from sklearn.linear_model import LogisticRegression
from sktime.classification.distance_based import KNeighborsTimeSeriesClassifier
from sktime.classification.kernel_based import RocketClassifier

from skcontact import ContactClassifier, ContactWindows, MajorityVote
from skcontact.classifiers.convolution_based import (
    MiniRocketClassifier,
    MultiRocketClassifier,
)
from skcontact.classifiers.feature_based import SummaryFeatures
from skcontact.interop import SktimeClassifier
from skcontact.registry import BASELINES, make_baseline
from skcontact.utils import torch_threads
from synthetic_contacts import make_contacts


def knn():
    return SktimeClassifier(KNeighborsTimeSeriesClassifier(distance="euclidean"), random_state=0)


@pytest.fixture(scope="module")
def contacts():
    return make_contacts(n_recordings=9, per_recording=2, n_channels=3)


@pytest.fixture(scope="module")
def windows(contacts):
    X, y, _ = contacts
    W, contact = ContactWindows(offset_ms=15, step=6).transform_with_index(X)
    return W, y[contact]


@pytest.fixture(scope="module")
def minirocket(windows):
    """One fitted MiniRocket shared by the tests (the first fit may compile numba code)."""
    W, y = windows
    return MiniRocketClassifier(n_kernels=168, random_state=0).fit(W, y)


def test_sktime_classifier_in_the_estimator_slot(contacts):
    X, y, groups = contacts
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4), estimator=knn(),
        vote=MajorityVote(kind="soft", n_predictions=8), random_state=0,
    ).fit(X, y, groups)
    assert clf.score(X, y) > 0.9
    assert set(clf.predict(X)) <= set(y)
    assert clf.predict_proba_windows(X[:2]).shape == (2, 8, 3)


def test_labels_are_decoded_and_read_only_windows_accepted(windows):
    W, y = windows
    view = np.lib.stride_tricks.as_strided(W, W.shape, W.strides, writeable=False)
    clf = knn().fit(view, y)
    assert clf.predict(view[:5]).tolist() == y[:5].tolist()
    assert clf.classes_.tolist() == ["aluminium", "human", "pvc"]
    assert np.allclose(clf.predict_proba(view[:5]).sum(axis=1), 1.0)


def test_predict_proba_follows_the_sktime_tag_or_has_proba():
    assert not hasattr(SktimeClassifier(RocketClassifier()), "predict_proba")
    assert hasattr(SktimeClassifier(RocketClassifier(), has_proba=True), "predict_proba")
    assert hasattr(knn(), "predict_proba")
    clf = ContactClassifier(estimator=SktimeClassifier(RocketClassifier()),
                            vote=MajorityVote(kind="soft"))
    with pytest.raises(ValueError, match="predict_proba"):
        clf.fit(np.zeros((4, 2, 100)), ["a", "b", "a", "b"])


def test_estimator_must_be_an_sktime_classifier(windows):
    W, y = windows
    with pytest.raises(ValueError, match="estimator must be an sktime classifier"):
        SktimeClassifier(LogisticRegression()).fit(W, y)


def test_shape_mismatch_is_reported(windows):
    W, y = windows
    clf = knn().fit(W, y)
    with pytest.raises(ValueError, match="expecting 3 features"):
        clf.predict(W[:, :2])
    with pytest.raises(ValueError, match="series of shape"):
        clf.predict(W[:, :, :20])


def test_sktime_torch_network_is_seeded_and_leaves_global_rng_alone(windows):
    W, y = windows
    net = make_baseline("convtran-sktime", random_state=3, estimator__num_epochs=1,
                        estimator__batch_size=64)
    state = torch.random.get_rng_state()
    fitted = clone(net).fit(W, y)  # sktime seeds torch's global generator in fit
    assert torch.equal(state, torch.random.get_rng_state())
    first = fitted.predict_proba(W[:6])
    second = clone(net).fit(W, y).predict_proba(W[:6])
    np.testing.assert_allclose(first, second)
    assert first.shape == (6, 3)


def test_fast_minirocket_features_equal_sktimes_transform(minirocket, windows):
    W, _ = windows
    ours = minirocket.features(W[:7])
    theirs = minirocket.transformer_.transform(W[:7].astype(np.float64)).to_numpy()
    np.testing.assert_allclose(ours, theirs, rtol=1e-6)
    assert ours.shape == (7, 168)


@pytest.mark.parametrize("n_timepoints", [5, 40])
def test_multirocket_features_equal_sktimes_transform(windows, n_timepoints):
    # the numba kernel called directly must give sktime's transform bit for bit (the
    # same kernel on the same float64 input: short series zero-padded to 9 points)
    W, y = windows
    W = W[:, :, :n_timepoints].copy()
    W[0] = 1.0  # a constant series
    clf = MultiRocketClassifier(n_kernels=84, random_state=0).fit(W, y)
    ours = clf.features(W[:7])
    padded = np.pad(W[:7], ((0, 0), (0, 0), (0, max(0, 9 - n_timepoints))))
    theirs = clf.transformer_.transform(padded.astype(np.float64)).to_numpy()
    assert ours.dtype == np.float64 and ours.shape == theirs.shape
    np.testing.assert_array_equal(ours, theirs)


def test_minirocket_predicts_and_needs_a_proba_head_for_soft_voting(minirocket, windows):
    W, y = windows
    assert np.mean(minirocket.predict(W) == y) > 0.9
    assert not hasattr(minirocket, "predict_proba")
    soft = MiniRocketClassifier(n_kernels=84, head=LogisticRegression(), random_state=0)
    assert soft.fit(W, y).predict_proba(W[:3]).shape == (3, 3)


def test_minirocket_pads_short_series_and_checks_parameters():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(12, 2, 5)).astype(np.float32)
    y = np.repeat([0, 1], 6)
    clf = MiniRocketClassifier(n_kernels=84, random_state=0).fit(X, y)
    assert clf.features(X).shape == (12, 84)
    with pytest.raises(ValueError, match="n_jobs"):
        MiniRocketClassifier(n_jobs=0).fit(X, y)
    with pytest.raises(ValueError, match="n_kernels"):
        MiniRocketClassifier(n_kernels=0).fit(X, y)


def test_make_baseline_builds_every_baseline_with_its_seed():
    for name in BASELINES:
        estimator = make_baseline(name, random_state=7)
        seeds = {k: v for k, v in estimator.get_params().items() if k.endswith("random_state")}
        assert 7 in seeds.values(), (name, seeds)
        assert hasattr(estimator, "fit")
    assert make_baseline("minirocket", n_kernels=840).n_kernels == 840
    with pytest.raises(ValueError, match="name must be one of"):
        make_baseline("rocket")


def test_summary_features_are_sktimes(windows):
    from sktime.transformations.summarize import SummaryTransformer

    W, _ = windows
    ours = SummaryFeatures().fit_transform(W[:2]).reshape(2, 3, 7)
    transformer = SummaryTransformer(quantiles=(0.25, 0.5, 0.75))  # SummaryClassifier's
    theirs = transformer.fit_transform(W[:2].astype(np.float64)).to_numpy().reshape(2, 3, 7)
    n = W.shape[2]
    ours[:, :, 1] *= np.sqrt(n / (n - 1))  # pandas' std has ddof=1
    np.testing.assert_allclose(ours, theirs, rtol=1e-5)


def test_summary_and_dummy_baselines_fit(windows):
    W, y = windows
    summary = make_baseline("summary", random_state=0, randomforestclassifier__n_estimators=10)
    assert np.mean(summary.fit(W, y).predict(W) == y) > 0.9
    assert make_baseline("dummy").fit(W, y).predict_proba(W[:2]).shape == (2, 3)


@pytest.mark.parametrize("threads", [1, 2])
def test_random_kernel_features_leave_torch_threads_alone(threads):
    # numba's OpenMP layer shares torch's runtime: its set_num_threads used to leave torch
    # with numba's default (every core) after a MiniRocket fit
    X = np.random.default_rng(0).normal(size=(12, 3, 30))
    with torch_threads(threads):
        MiniRocketClassifier(random_state=0).fit(X, np.arange(12) % 2).predict(X)
        assert torch.get_num_threads() == threads
