"""Hydra (competing convolutional kernels) as a window classifier, written for skcontact."""

from __future__ import annotations

import importlib.util
from numbers import Integral
from typing import ClassVar

import numpy as np
import torch
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils._param_validation import Interval

from ._base import FeatureHeadClassifier
from ._head import SignedSquareRoot
from ._ridge import GramRidgeClassifierCV

#: Length of every Hydra kernel (time points before dilation).
KERNEL_LENGTH = 9
#: Most channels one group of kernels sums over (multivariate input).
MAX_CHANNELS_PER_GROUP = 8
#: Bytes of one representation's responses that :class:`HydraClassifier` computes at
#: once per torch thread (windows per :class:`HydraFeatures` call: this times the
#: threads over one window's responses).
RESPONSE_BYTES = 4 * 2**20
#: Whether :func:`batch_features` counts with numba (installed with the ``sktime`` extra).
HAS_NUMBA = importlib.util.find_spec("numba") is not None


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


def default_hydra_head():
    """The head on Hydra's counts: signed square root, standardisation, a ridge with a
    cross-validated penalty (as the ROCKET models' head, no ``predict_proba``; scikit-learn's
    ``RidgeClassifierCV`` fitted through the samples' Gram matrix,
    :class:`GramRidgeClassifierCV`).

    Examples
    --------
    >>> [type(step).__name__ for step in default_hydra_head()]
    ['SignedSquareRoot', 'StandardScaler', 'GramRidgeClassifierCV']
    """
    return make_pipeline(
        SignedSquareRoot(), StandardScaler(),
        GramRidgeClassifierCV(alphas=np.logspace(-3, 3, 10)),
    )


class HydraFeatures(torch.nn.Module):
    """Hydra's transform in torch: float32 ``(batch, n_channels, n_timepoints)`` to the
    counts ``(batch, 2 × n_groups × n_kernels × dilations)``.

    :class:`HydraClassifier` computes its features with it (:func:`batch_features`: its
    :meth:`responses`, counted by numba where installed) and its inference module holds
    it (it traces and exports to ONNX, opset 16 or later: the counts are summed
    with ScatterElements' addition).

    Parameters
    ----------
    dilations : sequence of int
    kernels : sequence of ndarray
        Per dilation, weights ``(2, n_groups // 2 * n_kernels, 1, 9)`` (series, first
        difference).
    channels : sequence of ndarray
        Per dilation, the channels each group sums, ``(2, n_groups // 2, c)``.

    Examples
    --------
    >>> import numpy as np, torch
    >>> kernels = [np.random.default_rng(0).normal(size=(2, 4, 1, 9)).astype("float32")]
    >>> module = HydraFeatures([1], kernels, [np.array([[[0, 1]], [[1, 0]]])])
    >>> module(torch.zeros(3, 2, 12)).shape  # 1 group of 4 kernels per representation
    torch.Size([3, 16])
    """

    def __init__(self, dilations, kernels, channels):
        super().__init__()
        self.dilations = [int(d) for d in dilations]
        for i, weights in enumerate(kernels):
            self.register_buffer(f"kernels{i}", torch.tensor(np.asarray(weights, np.float32)))
        chosen = np.stack([np.asarray(c, np.int64) for c in channels])  # (dilations, 2, ...)
        if len(chosen) != len(self.dilations) or len(kernels) != len(self.dilations):
            raise ValueError(
                f"HydraFeatures needs kernels and channels for each of the "
                f"{len(self.dilations)} dilations, got {len(kernels)} and {len(chosen)}"
            )
        self.n_groups = int(chosen.shape[2])
        # every dilation's groups of a representation in one gather: (dilations × groups, c)
        for r in range(2):
            self.register_buffer(f"groups{r}", torch.tensor(
                chosen[:, r].reshape(-1, chosen.shape[-1])))
        self.n_kernels = int(np.asarray(kernels[0]).shape[1]) // self.n_groups

    def responses(self, x) -> list:
        """The kernels' responses to the series ``x`` and to its first difference: per
        representation, a float32 tensor (batch, dilations × groups × kernels, 1, T) in
        channels-last memory (T: the representation's length), channels in (dilation,
        group, kernel) order. :meth:`forward` counts them; the classifier's batch path
        counts them with a numba kernel where numba is installed."""
        half = self.n_groups
        out = []
        for r, series in enumerate((x, x[:, :, 1:] - x[:, :, :-1])):
            groups = getattr(self, f"groups{r}")  # (dils × groups, c)
            summed = series.index_select(1, groups.flatten()).unflatten(
                1, groups.shape).sum(2)  # (n, dils × groups, t)
            # a grouped convolution of one channel per group, as a 2-D one on channels-last
            # input: the same sums of the same products, 3x faster than conv1d's path
            summed = summed[:, :, None].contiguous(memory_format=torch.channels_last)
            out.append(torch.cat([
                torch.nn.functional.conv2d(
                    part, getattr(self, f"kernels{i}")[r][:, :, None], dilation=(1, dilation),
                    padding=(0, (KERNEL_LENGTH - 1) * dilation // 2), groups=half)
                for i, (dilation, part) in enumerate(zip(self.dilations, summed.split(half, 1),
                                                         strict=True))
            ], dim=1))
        return out

    def forward(self, x):
        # the dilations' responses are stacked so that one max, one min and two counts
        # per representation serve them all (the graph is bound by its number of ops);
        # each element is computed as with one dilation at a time
        n, half, k, n_dilations = x.shape[0], self.n_groups, self.n_kernels, len(self.dilations)
        features = []
        for response in self.responses(x):
            response = response.reshape(n, n_dilations * half, k, -1)
            largest, winner = response.max(2)
            loser = response.min(2).indices  # argmin(2): the same, 20x slower
            wins = response.new_zeros((n, n_dilations * half, k)).scatter_add(
                -1, winner, largest)
            losses = torch.zeros_like(wins).scatter_add(-1, loser, torch.ones_like(largest))
            features += [wins.reshape(n, n_dilations, -1), losses.reshape(n, n_dilations, -1)]
        # per dilation: series wins, losses, then the difference's
        return torch.cat(features, dim=2).reshape(n, -1)

    def runtime_node(self, graph, x) -> dict:
        """The deployment bundle's ``hydra`` node (:class:`~skcontact.deployment.RuntimeGraph`;
        ``docs/bundle-schema.md`` spells out the arithmetic)."""
        return {
            "op": "hydra", "dilations": list(self.dilations), "n_groups": self.n_groups,
            "n_kernels": self.n_kernels, "kernel_length": KERNEL_LENGTH,
            "kernels": [graph.array(f"hydra.kernels{i}", getattr(self, f"kernels{i}"))
                        for i in range(len(self.dilations))],
            "groups": [graph.array(f"hydra.groups{r}", getattr(self, f"groups{r}"))
                       for r in range(2)],
        }


def batch_features(module: HydraFeatures, x: torch.Tensor) -> torch.Tensor:
    """``module(x)`` by the fastest path the package has: where numba is installed
    (:data:`HAS_NUMBA`), the module's :meth:`~HydraFeatures.responses` counted by a numba
    kernel, bit for bit the module's counts in 1/8 of the time of torch's indexed ``max``
    and ``min``; else the module itself. The numba kernel runs on one thread (torch's
    convolutions use torch's threads).

    Examples
    --------
    >>> import numpy as np, torch
    >>> rng = np.random.default_rng(0)  # kernels in eighths, integer series: exact sums
    >>> kernels = [np.round(rng.normal(size=(2, 4, 1, 9)) * 8) / 8]
    >>> module = HydraFeatures([1], kernels, [np.array([[[0, 1]], [[1, 0]]])])
    >>> x = torch.from_numpy(rng.integers(-3, 4, size=(3, 2, 12)).astype("float32"))
    >>> bool(torch.equal(batch_features(module, x), module(x)))
    True
    """
    if not HAS_NUMBA:
        return module(x)
    from ._hydra_numba import hydra_counts

    n = x.shape[0]
    out = np.zeros((n, len(module.dilations), 4, module.n_groups * module.n_kernels),
                   dtype=np.float32)
    for r, response in enumerate(module.responses(x)):
        # channels-last (n, channels, 1, T) is (n, T, channels) in memory: no copy
        timepoints = np.ascontiguousarray(response.permute(0, 2, 3, 1).numpy())
        hydra_counts(timepoints.reshape(n, response.shape[-1], -1), module.n_kernels,
                     2 * r, out)
    return torch.from_numpy(out.reshape(n, -1))


class HydraClassifier(FeatureHeadClassifier):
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
        **FeatureHeadClassifier._parameter_constraints,
        "n_kernels": [Interval(Integral, 2, None, closed="left")],
        "n_groups": [Interval(Integral, 2, None, closed="left")],
    }

    def __init__(self, n_kernels=8, n_groups=64, head=None, random_state=None):
        self.n_kernels = n_kernels
        self.n_groups = n_groups
        self.head = head
        self.random_state = random_state

    _default_head = staticmethod(default_hydra_head)

    def _check_parameters(self) -> None:
        if self.n_groups % 2:
            raise ValueError(
                f"n_groups must be even (half of the groups see the first difference), "
                f"got {self.n_groups}"
            )

    def _check_fit_input(self, X3) -> None:
        if X3.shape[2] < 2:
            raise ValueError(
                f"X holds series of {X3.shape[2]} time point: Hydra needs at least 2 (it "
                "also convolves the first difference)"
            )

    def _fit_transform(self, X3, seed) -> None:
        """Draw the kernels and channel subsets for the series shape of ``X3``."""
        n_channels, n_timepoints = X3.shape[1:]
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

    def _feature_module(self) -> HydraFeatures:
        return HydraFeatures(self.dilations_, self.kernels_, self.channels_)

    def _features(self, X3) -> np.ndarray:
        # a few windows at a time, so that each representation's responses stay in the
        # processor's caches (the max, min and counts are passes over them): 1.5x faster
        # than all windows at once, every window's counts the same
        x = torch.as_tensor(np.ascontiguousarray(X3, dtype=np.float32))
        per_window = 4 * len(self.dilations_) * self.n_groups // 2 * self.n_kernels * x.shape[2]
        step = max(1, RESPONSE_BYTES * torch.get_num_threads() // per_window)
        module = self._feature_module()
        with torch.inference_mode():
            return torch.cat([batch_features(module, x[i : i + step])
                              for i in range(0, max(len(x), 1), step)]).numpy().astype(np.float64)

    def features(self, X) -> np.ndarray:
        """Hydra's counts for ``X``, shape (n_samples, 2 × n_groups × n_kernels × dilations)."""
        return super().features(X)

    def _transform_state(self):
        arrays = {"dilations": np.asarray(self.dilations_)}
        for i, (kernels, channels) in enumerate(zip(self.kernels_, self.channels_,
                                                    strict=True)):
            arrays[f"kernels{i}"], arrays[f"channels{i}"] = kernels, channels
        return {"n_dilations": len(self.dilations_)}, arrays

    def _restore_transform(self, meta, arrays) -> None:
        self.dilations_ = np.asarray(arrays["dilations"])
        self.kernels_ = [np.asarray(arrays[f"kernels{i}"], dtype=np.float32)
                         for i in range(meta["n_dilations"])]
        self.channels_ = [np.asarray(arrays[f"channels{i}"])
                          for i in range(meta["n_dilations"])]
