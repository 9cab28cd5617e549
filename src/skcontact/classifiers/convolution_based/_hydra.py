"""Hydra (competing convolutional kernels) as a window classifier, written for skcontact."""

from __future__ import annotations

from numbers import Integral
from typing import ClassVar

import numpy as np
import torch
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.linear_model import RidgeClassifierCV
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler
from sklearn.utils.metaestimators import available_if
from sklearn.utils.validation import column_or_1d

from ...utils import (
    HasMethods,
    Interval,
    WindowClassifierMixin,
    check_predict_input,
    check_series,
    encode_labels,
    fresh_head,
    head_has_proba,
    seed_from,
)

#: Length of every Hydra kernel (time points before dilation).
KERNEL_LENGTH = 9
#: Most channels one group of kernels sums over (multivariate input).
MAX_CHANNELS_PER_GROUP = 8


def hydra_dilations(n_timepoints: int) -> np.ndarray:
    """Dilations 1, 2, 4, … up to the largest whose dilated kernel fits ``n_timepoints``.

    Examples
    --------
    >>> hydra_dilations(50).tolist(), hydra_dilations(300).tolist(), hydra_dilations(5).tolist()
    ([1, 2, 4], [1, 2, 4, 8, 16, 32], [1])
    """
    span = (n_timepoints - 1) / (KERNEL_LENGTH - 1)
    top = int(np.floor(np.log2(span))) if span >= 1 else 0
    return 2 ** np.arange(top + 1)


def _signed_sqrt(features):
    return np.sign(features) * np.sqrt(np.abs(features))


def default_hydra_head():
    """The head on Hydra's counts: signed square root, standardisation, a ridge with a
    cross-validated penalty (as the ROCKET models' head, no ``predict_proba``).

    Examples
    --------
    >>> [type(step).__name__ for step in default_hydra_head()]
    ['FunctionTransformer', 'StandardScaler', 'RidgeClassifierCV']
    """
    return make_pipeline(
        FunctionTransformer(_signed_sqrt), StandardScaler(),
        RidgeClassifierCV(alphas=np.logspace(-3, 3, 10)),
    )


class HydraClassifier(WindowClassifierMixin, ClassifierMixin, BaseEstimator):
    """Hydra features — kernels competing within groups, their wins counted — and a head.

    The method of Dempster, Schmidt and Webb (2023), implemented here in torch (sktime 1.3
    has none; aeon's ``HydraClassifier`` is the benchmarks' anchor). ``n_groups`` groups of
    ``n_kernels`` random kernels of length 9 (normal weights, zero mean, unit absolute
    sum) are applied at dilations 1, 2, 4, … (:func:`hydra_dilations`), half of the
    groups to the series and half to its first difference; a group sums a random subset
    of up to 8 channels first. At every time point the kernels of a group compete: the
    one of largest response adds that response to its count, the one of smallest adds
    one to another count. The ``2 × n_groups × n_kernels`` counts per dilation are the
    features of a scikit-learn head (:func:`default_hydra_head`). Any series length of at
    least 2 time points; the kernels are drawn at fit for the length seen there.

    Parameters
    ----------
    n_kernels : int, default=8
        Kernels per group.
    n_groups : int, default=64
        Groups of kernels per dilation (an even number: half on the first difference).
    head : classifier or None, default=None
        Fitted on the features; None means :func:`default_hydra_head` (a ridge: hard
        voting only). A head with ``predict_proba`` makes soft voting possible.
    random_state : int, RandomState or None
        Seeds the kernels and channel subsets and, when its own ``random_state`` is None,
        the head.

    Attributes
    ----------
    dilations_ : ndarray of int
    kernels_ : list of ndarray
        Per dilation, the weights of shape ``(2, n_groups // 2 * n_kernels, 1, 9)``
        (series, first difference).
    channels_ : list of ndarray
        Per dilation, the channels each group sums, shape ``(2, n_groups // 2, c)``.
    head_ : classifier
    classes_, n_features_in_, input_shape_
        As for the other window classifiers.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.classifiers.convolution_based import HydraClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(40, 3, 30)).astype("float32")
    >>> y = np.where(X[:, 0, 10:].mean(axis=1) > 0, "a", "b")
    >>> clf = HydraClassifier(random_state=0).fit(X, y)
    >>> bool((clf.predict(X) == y).mean() > 0.9), clf.features(X[:2]).shape
    (True, (2, 2048))
    """

    _parameter_constraints: ClassVar[dict] = {
        "n_kernels": [Interval(Integral, 2, None, closed="left")],
        "n_groups": [Interval(Integral, 2, None, closed="left")],
        "head": [HasMethods(["fit", "predict"]), None],
        "random_state": ["random_state"],
    }

    def __init__(self, n_kernels=8, n_groups=64, head=None, random_state=None):
        self.n_kernels = n_kernels
        self.n_groups = n_groups
        self.head = head
        self.random_state = random_state

    def fit(self, X, y):
        """Draw the kernels for the series length of ``X``; fit the head on the features.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_channels, n_timepoints)
            2-D input is read as univariate series.
        y : array-like of shape (n_samples,)

        Returns
        -------
        self
        """
        self._validate_params()
        if self.n_groups % 2:
            raise ValueError(
                f"n_groups must be even (half of the groups see the first difference), "
                f"got {self.n_groups}"
            )
        X3, n_features, _ = check_series(X)
        if X3.shape[2] < 2:
            raise ValueError(
                f"X holds series of {X3.shape[2]} time point: Hydra needs at least 2 (it "
                "also convolves the first difference)"
            )
        encode_labels(self, X3, y)
        seed = seed_from(self.random_state)
        self._draw_kernels(X3.shape[1], X3.shape[2], seed)
        head = fresh_head(self.head, default_hydra_head, seed)
        self.n_features_in_ = int(n_features)
        self.input_shape_ = tuple(X3.shape[1:])
        self.head_ = head.fit(self._features(X3), column_or_1d(y))
        return self

    def _draw_kernels(self, n_channels: int, n_timepoints: int, seed) -> None:
        generator = torch.Generator()
        if seed is None:
            generator.seed()
        else:
            generator.manual_seed(seed)
        half = self.n_groups // 2
        per_group = min(n_channels, max(2, min(MAX_CHANNELS_PER_GROUP, n_channels // 2)))
        self.dilations_ = hydra_dilations(n_timepoints)
        self.kernels_, self.channels_ = [], []
        for _ in self.dilations_:
            weights = torch.randn(2, half * self.n_kernels, 1, KERNEL_LENGTH,
                                  generator=generator)
            weights -= weights.mean(-1, keepdim=True)
            weights /= weights.abs().sum(-1, keepdim=True)
            channels = torch.stack([
                torch.stack([torch.randperm(n_channels, generator=generator)[:per_group]
                             for _ in range(half)])
                for _ in range(2)])
            self.kernels_.append(weights.numpy())
            self.channels_.append(channels.numpy())

    def _features(self, X3) -> np.ndarray:
        x = torch.as_tensor(np.ascontiguousarray(X3, dtype=np.float32))
        representations = (x, torch.diff(x, dim=2))
        n, half, k = len(x), self.n_groups // 2, self.n_kernels
        features = []
        with torch.no_grad():
            for dilation, kernels, channels in zip(self.dilations_, self.kernels_,
                                                   self.channels_, strict=True):
                for series, weights, chosen in zip(representations, kernels, channels,
                                                   strict=True):
                    summed = series[:, torch.as_tensor(chosen)].sum(2)  # (n, groups, time)
                    response = torch.nn.functional.conv1d(
                        summed, torch.as_tensor(weights), dilation=int(dilation),
                        padding=(KERNEL_LENGTH - 1) * int(dilation) // 2, groups=half,
                    ).view(n, half, k, -1)
                    largest, winner = response.max(2)
                    loser = response.min(2).indices  # argmin(2): the same, 20x slower
                    wins = torch.zeros(n, half, k).scatter_add_(-1, winner, largest)
                    losses = torch.zeros(n, half, k).scatter_add_(
                        -1, loser, torch.ones_like(loser, dtype=torch.float32))
                    features += [wins.reshape(n, -1), losses.reshape(n, -1)]
        return torch.cat(features, dim=1).numpy().astype(np.float64)

    def features(self, X) -> np.ndarray:
        """Hydra's counts for ``X``, shape (n_samples, 2 × n_groups × n_kernels × dilations)."""
        return self._features(check_predict_input(self, X))

    @available_if(head_has_proba)
    def predict_proba(self, X):
        """The head's class probabilities (only with a head that has ``predict_proba``)."""
        features = self.features(X)
        return self.head_.predict_proba(features)

    def predict(self, X):
        """The head's label per sample."""
        features = self.features(X)
        return self.head_.predict(features)
