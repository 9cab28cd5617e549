"""GramRidgeClassifierCV: scikit-learn's RidgeClassifierCV fitted through the samples' Gram
matrix — the same penalty, coefficients to rounding, the same decisions, its own fit where
the shortcut does not apply, and the same errors."""

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.linear_model import RidgeClassifierCV

from skcontact.classifiers.convolution_based import (
    GramRidgeClassifierCV,
    default_minirocket_head,
    dump_head,
    load_head,
)
from skcontact.classifiers.convolution_based._ridge import MIN_FEATURES_PER_SAMPLE

ALPHAS = np.logspace(-3, 3, 10)


def _data(n, p, n_classes, seed=0, dtype=np.float64):
    rng = np.random.default_rng(seed)
    y = np.arange(n) % n_classes
    X = rng.normal(size=(n, p)) + 0.5 * y[:, None] * (np.arange(p) < 5)
    return X.astype(dtype), np.array(["a", "b", "c"])[y]


def _assert_same_fit(ours, theirs, X):
    assert ours.alpha_ == theirs.alpha_
    assert ours.coef_.shape == theirs.coef_.shape and ours.coef_.dtype == theirs.coef_.dtype
    assert ours.intercept_.dtype == theirs.intercept_.dtype
    assert ours.n_features_in_ == theirs.n_features_in_ == X.shape[1]
    np.testing.assert_array_equal(ours.classes_, theirs.classes_)
    decisions = theirs.decision_function(X)
    tolerance = 1e-5 if X.dtype == np.float32 else 1e-9
    np.testing.assert_allclose(ours.decision_function(X), decisions,
                               atol=tolerance * np.abs(decisions).max())
    np.testing.assert_array_equal(ours.predict(X), theirs.predict(X))


@pytest.mark.parametrize("n_classes", [2, 3])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_the_gram_fit_is_ridgeclassifiercvs_fit(n_classes, dtype):
    X, y = _data(60, 1000, n_classes, dtype=dtype)
    ours = GramRidgeClassifierCV(alphas=ALPHAS).fit(X, y)
    theirs = RidgeClassifierCV(alphas=ALPHAS).fit(X, y)
    _assert_same_fit(ours, theirs, X)
    assert abs(ours.best_score_ - theirs.best_score_) <= 1e-6 * abs(theirs.best_score_)


def test_sample_weights_duplicate_rows_and_other_penalties_choose_alike():
    X, y = _data(40, 700, 3, seed=1)
    X[1] = X[0]  # a rank-deficient Gram matrix
    weights = np.random.default_rng(2).uniform(0.5, 2.0, size=len(y))
    for alphas in (ALPHAS, np.array([0.1, 10.0, 1000.0])):
        ours = GramRidgeClassifierCV(alphas=alphas).fit(X, y, sample_weight=weights)
        theirs = RidgeClassifierCV(alphas=alphas).fit(X, y, sample_weight=weights)
        _assert_same_fit(ours, theirs, X)


def test_fewer_features_per_sample_or_cv_is_ridgeclassifiercvs_own_fit():
    few = _data(30, MIN_FEATURES_PER_SAMPLE * 30 - 1, 3)
    for X, y, params in ((*_data(80, 20, 3), {}), (*few, {}), (*_data(30, 600, 2), {"cv": 3})):
        ours = GramRidgeClassifierCV(alphas=ALPHAS, **params).fit(X, y)
        theirs = RidgeClassifierCV(alphas=ALPHAS, **params).fit(X, y)
        np.testing.assert_array_equal(ours.coef_, theirs.coef_)
        assert ours.alpha_ == theirs.alpha_


def test_parameters_errors_and_storage_are_ridgeclassifiercvs():
    X, y = _data(30, 600, 2)
    ours = clone(GramRidgeClassifierCV(alphas=ALPHAS)).get_params()
    theirs = RidgeClassifierCV(alphas=ALPHAS).get_params()
    assert ours.keys() == theirs.keys()
    np.testing.assert_array_equal(ours.pop("alphas"), theirs.pop("alphas"))
    assert ours == theirs
    X[3, 7] = np.nan
    with pytest.raises(ValueError, match="Input X contains NaN"):
        GramRidgeClassifierCV().fit(X, y)
    X[3, 7] = 0.0
    head = default_minirocket_head().fit(X, y)
    assert isinstance(head[-1], GramRidgeClassifierCV)
    np.testing.assert_array_equal(load_head(dump_head(head)).predict(X), head.predict(X))
