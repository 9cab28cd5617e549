"""HydraClassifier: the counts' invariants, seeding, errors, and use inside ContactClassifier."""

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from skcontact import ContactClassifier, ContactWindows, MajorityVote
from skcontact.classifiers.convolution_based import (
    KERNEL_LENGTH,
    HydraClassifier,
    HydraFeatures,
    hydra_dilations,
)
from skcontact.utils import torch_threads
from synthetic_contacts import make_contacts


def _fitted(X, y=None, **params):
    y = np.arange(len(X)) % 2 if y is None else y
    return HydraClassifier(random_state=0, **params).fit(X, y)


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 4), st.integers(1, 5), st.integers(2, 80), st.integers(0, 2**16),
       st.sampled_from([2, 4, 8]), st.sampled_from([2, 4]))
def test_every_time_point_has_one_loser_per_group(n, n_channels, n_timepoints, seed,
                                                  n_groups, n_kernels):
    X = np.random.default_rng(seed).normal(size=(n, n_channels, n_timepoints))
    clf = _fitted(X, n_groups=n_groups, n_kernels=n_kernels)
    features = clf.features(X)
    n_dilations = len(hydra_dilations(n_timepoints))
    assert features.shape == (n, 2 * n_groups * n_kernels * n_dilations)
    # per dilation and representation: wins (half × k), then losses (half × k)
    blocks = features.reshape(n, n_dilations, 2, 2, n_groups // 2, n_kernels)
    losses = blocks[:, :, :, 1].sum(-1)  # (n, dilations, series/difference, groups)
    np.testing.assert_array_equal(losses[:, :, 0], n_timepoints)
    np.testing.assert_array_equal(losses[:, :, 1], n_timepoints - 1)


def _reference_features(clf, X):
    """Hydra's counts one dilation, representation and group at a time, in float64 numpy."""
    n, k = len(X), clf.n_kernels
    out = []
    for dilation, kernels, channels in zip(clf.dilations_, clf.kernels_, clf.channels_,
                                           strict=True):
        for r, series in enumerate((X, np.diff(X, axis=2))):
            pad = (KERNEL_LENGTH - 1) * dilation // 2
            wins = np.zeros((n, clf.n_groups // 2, k))
            losses = np.zeros_like(wins)
            margins = []
            for g, chosen in enumerate(channels[r]):
                summed = np.pad(series[:, chosen].sum(1), ((0, 0), (pad, pad)))
                taps = np.stack([summed[:, j * dilation: j * dilation + series.shape[2]]
                                 for j in range(KERNEL_LENGTH)], axis=-1)  # (n, t, 9)
                weights = kernels[r, g * k:(g + 1) * k, 0].astype(np.float64)  # (k, 9)
                response = taps @ weights.T  # (n, t, k)
                ordered = np.sort(response, axis=-1)
                margins.append(min((ordered[..., -1] - ordered[..., -2]).min(),
                                   (ordered[..., 1] - ordered[..., 0]).min()))
                for i in range(n):
                    np.add.at(wins[i, g], response[i].argmax(-1), response[i].max(-1))
                    np.add.at(losses[i, g], response[i].argmin(-1), 1)
            assert min(margins) > 1e-4  # no near tie: float32 and float64 decide alike
            out += [wins.reshape(n, -1), losses.reshape(n, -1)]
    return np.concatenate(out, axis=1)


def test_features_match_a_per_dilation_reference():
    X = np.random.default_rng(5).normal(size=(3, 5, 40))
    clf = _fitted(X, n_groups=4, n_kernels=4)
    features = clf.features(X)
    expected = _reference_features(clf, X.astype(np.float32).astype(np.float64))
    n_wins = features.shape[1] // 2
    np.testing.assert_allclose(features, expected, rtol=1e-4, atol=1e-4)
    assert features.shape == expected.shape and n_wins > 0


def _conv1d_features(module, x):
    """HydraFeatures' counts with the formulation it had before the channels-last 2-D
    convolution: the channel subsets gathered by indexing, a grouped conv1d per dilation."""
    n, half, k = x.shape[0], module.n_groups, module.n_kernels
    features = []
    for r, series in enumerate((x, x[:, :, 1:] - x[:, :, :-1])):
        summed = series[:, getattr(module, f"groups{r}")].sum(2)
        response = torch.cat([
            torch.nn.functional.conv1d(part, getattr(module, f"kernels{i}")[r],
                                       dilation=d, padding=4 * d, groups=half)
            for i, (d, part) in enumerate(zip(module.dilations, summed.split(half, 1),
                                              strict=True))
        ], dim=1).reshape(n, len(module.dilations) * half, k, -1)
        largest, winner = response.max(2)
        loser = response.min(2).indices
        wins = torch.zeros((*largest.shape[:2], k)).scatter_add(-1, winner, largest)
        losses = torch.zeros_like(wins).scatter_add(-1, loser, torch.ones_like(largest))
        features += [wins.reshape(n, len(module.dilations), -1),
                     losses.reshape(n, len(module.dilations), -1)]
    return torch.cat(features, dim=2).reshape(n, -1)


@pytest.mark.parametrize("n_timepoints", [2, 9, 37, 60])
def test_features_equal_the_conv1d_formulation(n_timepoints):
    # small integers and kernels in eighths: every sum is exact whatever its order, so
    # the two formulations must agree bit for bit, ties (frequent here) included
    rng = np.random.default_rng(n_timepoints)
    clf = _fitted(rng.normal(size=(4, 5, n_timepoints)), n_groups=6, n_kernels=4)
    kernels = [np.round(w * 16) / 8 for w in clf.kernels_]
    module = HydraFeatures(clf.dilations_, kernels, clf.channels_)
    x = torch.from_numpy(rng.integers(-8, 9, size=(7, 5, n_timepoints)).astype(np.float32))
    with torch.inference_mode():
        np.testing.assert_array_equal(module(x).numpy(), _conv1d_features(module, x).numpy())
        # random weights and data: the same up to float32 rounding
        module = clf.inference_module().features
        x = torch.from_numpy(rng.normal(size=(7, 5, n_timepoints)).astype(np.float32))
        np.testing.assert_allclose(module(x).numpy(), _conv1d_features(module, x).numpy(),
                                   rtol=1e-5, atol=1e-5)


def test_features_of_a_few_windows_at_a_time_equal_all_at_once(monkeypatch):
    # exact arithmetic (integers, kernels in eighths): the chunks must change nothing
    rng = np.random.default_rng(1)
    clf = _fitted(rng.normal(size=(4, 3, 30)), n_groups=4, n_kernels=4)
    clf.kernels_ = [np.round(w * 16) / 8 for w in clf.kernels_]
    X = rng.integers(-8, 9, size=(9, 3, 30)).astype(np.float32)
    with torch.inference_mode():
        whole = clf.inference_module().features(torch.from_numpy(X)).numpy()
    per_window = 4 * len(clf.dilations_) * 2 * 4 * 30
    monkeypatch.setattr("skcontact.classifiers.convolution_based._hydra.RESPONSE_BYTES",
                        2 * per_window)  # chunks of 2 windows per thread
    with torch_threads(1):
        np.testing.assert_array_equal(clf.features(X), whole)  # 2, 2, 2, 2, 1
    with torch_threads(2):
        np.testing.assert_array_equal(clf.features(X), whole)  # 4, 4, 1
    assert clf.features(X[:1]).shape == (1, whole.shape[1])


def test_ties_go_to_the_first_kernel():
    # a zero series: every kernel responds 0 at every time point
    clf = _fitted(np.random.default_rng(0).normal(size=(4, 3, 20)), n_groups=2, n_kernels=4)
    blocks = clf.features(np.zeros((1, 3, 20))).reshape(-1, 2, 2, 1, 4)  # dil, rep, w/l
    np.testing.assert_array_equal(blocks[:, :, 0], 0)
    np.testing.assert_array_equal(blocks[:, 0, 1, 0], [[20, 0, 0, 0]] * len(blocks))
    np.testing.assert_array_equal(blocks[:, 1, 1, 0], [[19, 0, 0, 0]] * len(blocks))


def test_dilations_grow_until_the_dilated_kernel_fills_the_series():
    for n_timepoints in (2, 9, 17, 40, 100, 300):
        dilations = hydra_dilations(n_timepoints)
        assert dilations[0] == 1 and np.all(np.diff(np.log2(dilations)) == 1)
        assert (KERNEL_LENGTH - 1) * dilations[-1] <= max(n_timepoints - 1, 8)
        assert (KERNEL_LENGTH - 1) * dilations[-1] * 2 > n_timepoints - 1


def test_kernels_have_zero_mean_and_unit_absolute_sum_and_follow_the_seed():
    X, y, _ = make_contacts(n_recordings=6, per_recording=2)
    clf = HydraClassifier(random_state=3).fit(X, y)
    for weights in clf.kernels_:
        np.testing.assert_allclose(weights.sum(-1), 0, atol=1e-6)
        np.testing.assert_allclose(np.abs(weights).sum(-1), 1, rtol=1e-5)
    same = HydraClassifier(random_state=3).fit(X, y)
    other = HydraClassifier(random_state=4).fit(X, y)
    np.testing.assert_array_equal(clf.features(X), same.features(X))
    assert not np.array_equal(clf.features(X), other.features(X))
    assert all(c.shape == (2, 32, 2) for c in clf.channels_)  # 4 channels: 2 per group


def test_hydra_learns_the_synthetic_contacts_inside_a_contact_classifier():
    X, y, groups = make_contacts(n_recordings=12, per_recording=3)
    clf = ContactClassifier(windows=ContactWindows(mode="fixed", offset_ms=50, length=None),
                            estimator=HydraClassifier(), vote=MajorityVote(kind="hard",
                                                                           n_predictions=1),
                            random_state=0).fit(X[::2], y[::2], groups=groups[::2])
    assert clf.score(X[1::2], y[1::2]) > 0.9


def test_hydra_names_bad_parameters_and_inputs():
    X, y, _ = make_contacts(n_recordings=3, per_recording=2)
    with pytest.raises(ValueError, match="n_groups must be even"):
        HydraClassifier(n_groups=5).fit(X, y)
    with pytest.raises(ValueError, match="n_kernels"):
        HydraClassifier(n_kernels=1).fit(X, y)
    with pytest.raises(ValueError, match="1 time point: Hydra needs at least 2"):
        HydraClassifier().fit(X[:, :, :1], y)
    clf = HydraClassifier(random_state=0).fit(X, y)
    with pytest.raises(ValueError, match="was fitted on"):
        clf.predict(X[:, :, :50])
    assert not hasattr(clf, "predict_proba")
