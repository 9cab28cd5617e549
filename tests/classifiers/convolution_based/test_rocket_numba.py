"""skcontact's numba kernels of MiniRocket and MultiRocket against sktime's, whose fitted
parameters they read: the same features, and the classifiers built on them deciding as
the sktime kernels' features decide.

Our kernels compile without fastmath (every operation in sktime's order); sktime's compile
with it, so a compiler may reorder a sum there: the features are compared exactly where
that cannot change them and within stated tolerances elsewhere (on the development
machine they were bit-identical for MiniRocket, and MultiRocket's differed in 4 of
2.5 million, each by one float32 step of a mean of positive values).
"""

import importlib.util

import numpy as np
import pytest

pytestmark = pytest.mark.skipif(importlib.util.find_spec("sktime") is None,
                                reason="needs the sktime extra (and numba)")

#: Largest fraction of MultiRocket's features allowed to differ from sktime's at all.
DIFFERING_FRACTION = 1e-4


@pytest.fixture(autouse=True)
def _torch_threads_kept():
    """Starting numba's parallel threading layer may change torch's thread count; the
    classifiers restore it around their kernels, and so do these tests, which call the
    kernels directly."""
    from skcontact.utils import torch_threads

    with torch_threads(None):
        yield


def _series(shape, seed=0, dtype=np.float32):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=shape)
    X[:, 0] = np.round(X[:, 0])  # ties between a response and a bias
    return X.astype(dtype)


@pytest.mark.parametrize("shape", [(12, 5, 60), (8, 3, 9), (6, 1, 31)])
def test_minirocket_features_equal_sktimes_kernel(shape):
    from sktime.transformations.rocket import MiniRocketMultivariate
    from sktime.transformations.rocket._minirocket_multi_numba import _transform_multi

    from skcontact.classifiers.convolution_based._rocket_numba import (
        TAPS,
        minirocket_transform,
    )

    X = _series(shape)
    parameters = MiniRocketMultivariate(num_kernels=840, random_state=1).fit(X).parameters
    ours, theirs = minirocket_transform(X, parameters, TAPS), _transform_multi(X, parameters)
    assert ours.shape == theirs.shape == (shape[0], 840)
    # proportions of n points: a reordered float sum moves one by 1/n at most
    differ = ours != theirs
    assert differ.mean() <= DIFFERING_FRACTION
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1 / shape[2] + 1e-6)


@pytest.mark.parametrize("shape", [(12, 5, 60), (8, 3, 10), (6, 1, 31)])
def test_multirocket_features_equal_sktimes_kernel(shape):
    from sktime.transformations.rocket import MultiRocketMultivariate
    from sktime.transformations.rocket._multirocket_multi_numba import _transform

    from skcontact.classifiers.convolution_based._rocket_numba import (
        TAPS,
        multirocket_transform,
    )

    X = _series(shape, dtype=np.float64)
    X1 = np.diff(X, 1)
    fitted = MultiRocketMultivariate(num_kernels=168, random_state=1).fit(X)
    ours = multirocket_transform(X, X1, fitted.parameter, fitted.parameter1, TAPS)
    theirs = _transform(X, X1, fitted.parameter, fitted.parameter1, False)
    assert ours.shape == theirs.shape == (shape[0], 8 * 168)
    assert (ours != theirs).mean() <= DIFFERING_FRACTION
    np.testing.assert_allclose(ours, theirs, rtol=1e-6, atol=1e-6)


def test_multirocket_of_the_shortest_series_has_sktimes_undefined_features():
    """Length 9: the first difference (8 points) is shorter than a kernel, its pooled
    segment empty; both kernels give NaN there, which the classifier makes 0."""
    from sktime.transformations.rocket import MultiRocketMultivariate
    from sktime.transformations.rocket._multirocket_multi_numba import _transform

    from skcontact.classifiers.convolution_based._rocket_numba import (
        TAPS,
        multirocket_transform,
    )

    X = _series((5, 2, 9), dtype=np.float64)
    X1 = np.diff(X, 1)
    fitted = MultiRocketMultivariate(num_kernels=84, random_state=0).fit(X)
    ours = multirocket_transform(X, X1, fitted.parameter, fitted.parameter1, TAPS)
    theirs = _transform(X, X1, fitted.parameter, fitted.parameter1, False)
    np.testing.assert_array_equal(np.isnan(ours), np.isnan(theirs))
    np.testing.assert_allclose(np.nan_to_num(ours), np.nan_to_num(theirs), rtol=1e-6,
                               atol=1e-6)


@pytest.mark.parametrize("name", ["MiniRocketClassifier", "MultiRocketClassifier"])
def test_classifiers_decide_as_on_sktimes_features(name):
    """The fitted classifier's head on sktime's features of new windows predicts what the
    classifier predicts (its features come from our kernels)."""
    from sktime.transformations.rocket._minirocket_multi_numba import _transform_multi
    from sktime.transformations.rocket._multirocket_multi_numba import _transform

    from skcontact.classifiers import convolution_based

    X = _series((60, 4, 30), seed=3)
    y = np.where(X[:, 1, 10:].mean(axis=1) > 0, "a", "b")
    clf = getattr(convolution_based, name)(n_kernels=252, random_state=0).fit(X[:40], y[:40])
    new = X[40:]
    transformer = clf.transformer_
    if name == "MiniRocketClassifier":
        theirs = _transform_multi(new, transformer.parameters)
    else:
        new64 = new.astype(np.float64)
        theirs = np.nan_to_num(_transform(new64, np.diff(new64, 1), transformer.parameter,
                                          transformer.parameter1, False)).astype(np.float64)
    np.testing.assert_allclose(clf.features(new), theirs, rtol=1e-6, atol=1e-6)
    np.testing.assert_array_equal(clf.predict(new), clf.head_.predict(theirs))
