"""Hydra's numba counting kernel (the batch path where numba is installed) against the
torch module's max / min / scatter_add counting, which it replaces in ``features``,
``predict`` and ``fit``: the same counts, ties included, and the torch path where numba is
missing."""

import importlib.util

import numpy as np
import pytest
import torch

from skcontact.classifiers.convolution_based import HydraClassifier, HydraFeatures, _hydra
from skcontact.utils import torch_threads

pytestmark = pytest.mark.skipif(importlib.util.find_spec("numba") is None,
                                reason="needs numba (the sktime extra)")


def _module(n_channels, n_timepoints, seed=0, exact=False, **params):
    X = np.random.default_rng(seed).normal(size=(4, n_channels, n_timepoints))
    clf = HydraClassifier(random_state=seed, **params).fit(X, np.arange(4) % 2)
    kernels = [np.round(w * 16) / 8 if exact else w for w in clf.kernels_]
    return HydraFeatures(clf.dilations_, kernels, clf.channels_)


@pytest.mark.parametrize("n_timepoints", [2, 9, 37, 60])
def test_numba_counts_equal_the_modules_bit_for_bit_ties_included(n_timepoints):
    # small integers and kernels in eighths: every response is exact, so both count the
    # same responses, and ties (frequent here, all-zero windows throughout) go to the
    # first kernel in both
    rng = np.random.default_rng(n_timepoints)
    module = _module(5, n_timepoints, exact=True, n_groups=6, n_kernels=4)
    x = rng.integers(-2, 3, size=(7, 5, n_timepoints)).astype(np.float32)
    x[:2] = 0.0
    x = torch.from_numpy(x)
    with torch.inference_mode():
        np.testing.assert_array_equal(_hydra.batch_features(module, x).numpy(),
                                      module(x).numpy())


def test_numba_counts_equal_the_modules_on_random_series_and_threads():
    module = _module(21, 60)
    x = torch.from_numpy(np.random.default_rng(1).normal(size=(9, 21, 60)).astype(np.float32))
    with torch.inference_mode():
        expected = module(x).numpy()
        for threads in (1, 2):
            with torch_threads(threads):
                got = _hydra.batch_features(module, x).numpy()
            # the same float32 responses, compared and added in the same order
            np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-6)
            # one loser per group and time point: (windows, dilations, representation, group)
            n_losses = got.reshape(9, 3, 2, 2, 32, 8)[:, :, :, 1].sum(-1)
            np.testing.assert_array_equal(n_losses[:, :, 0], 60)
            np.testing.assert_array_equal(n_losses[:, :, 1], 59)


def test_classifier_without_numba_counts_with_the_module(monkeypatch):
    rng = np.random.default_rng(2)
    X = rng.normal(size=(30, 3, 25)).astype(np.float32)
    y = np.where(X[:, 0].mean(1) > 0, "a", "b")
    clf = HydraClassifier(n_groups=8, random_state=0).fit(X, y)
    with_numba, decisions = clf.features(X), clf.predict(X)
    monkeypatch.setattr(_hydra, "HAS_NUMBA", False)
    np.testing.assert_allclose(clf.features(X), with_numba, rtol=1e-6, atol=1e-6)
    np.testing.assert_array_equal(clf.predict(X), decisions)
