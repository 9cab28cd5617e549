"""MiniRocket's and MultiRocket's fitted transforms in torch, from sktime's fitted
parameters (written for skcontact from the papers' definitions and the layout of sktime's
parameter tuples; no code copied).

A fitted transform is, per dilation ``d``, the 84 kernels of length 9 whose weights are
2 at three of the nine taps (every choice of three) and -1 at the others, applied with
``4 d`` zeros of padding to the sum of a random subset of channels (one subset per kernel
and dilation); each feature compares the response with one bias. Kernel ``k`` at the
``i``-th dilation pools over the whole response when ``i + k`` is even and over the
response without its ``4 d`` padded points at either end otherwise. MiniRocket pools
the proportion of positive values (PPV); MultiRocket pools PPV, the longest stretch of
positive values (LSPV), the mean of positive values (MPV, sktime sums ``value + bias``)
and their mean index (MIPV), on the series and on its first difference.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
import torch
import torch.nn.functional as F

#: The taps weighted 2 of the 84 kernels (the others weigh -1).
KERNEL_TAPS = np.array(list(combinations(range(9), 3)), dtype=np.int64)


def kernel_weights() -> np.ndarray:
    """The 84 kernels' weights, shape (84, 9).

    Examples
    --------
    >>> w = kernel_weights()
    >>> w.shape, w[0].tolist(), float(w.sum(1).max())
    ((84, 9), [2.0, 2.0, 2.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0], 0.0)
    """
    weights = -np.ones((len(KERNEL_TAPS), 9))
    np.put_along_axis(weights, KERNEL_TAPS, 2.0, axis=1)
    return weights


class RandomKernelResponses(torch.nn.Module):
    """One representation's pooled features from sktime's fitted parameter tuple
    ``(n_channels_per_combination, channel_indices, dilations, n_features_per_dilation,
    biases)``, for series of ``n_timepoints``.

    Parameters
    ----------
    parameters : tuple of 5 ndarrays
    n_channels, n_timepoints : int
    pooling : {"ppv", "multi"}
        PPV only (MiniRocket), or PPV, LSPV, MPV, MIPV (MultiRocket's order).

    Examples
    --------
    >>> import numpy as np, torch
    >>> parameters = (np.full(84, 1, np.int32), np.zeros(84, np.int32),
    ...               np.array([1], np.int32), np.array([1], np.int32), np.zeros(84, np.float32))
    >>> module = RandomKernelResponses(parameters, n_channels=1, n_timepoints=12)
    >>> module(torch.zeros(2, 1, 12)).shape   # a constant series: no positive response
    torch.Size([2, 84])
    """

    def __init__(self, parameters, n_channels: int, n_timepoints: int, pooling: str = "ppv"):
        super().__init__()
        per_combination, channel_indices, dilations, per_dilation, biases = (
            np.asarray(p) for p in parameters)
        if pooling not in ("ppv", "multi"):
            raise ValueError(f"pooling must be 'ppv' or 'multi', got {pooling!r}")
        self.pooling = pooling
        self.n_timepoints = int(n_timepoints)
        self.dilations = [int(d) for d in dilations]
        n_kernels = len(KERNEL_TAPS)
        ends = np.cumsum(per_combination)
        sums = np.zeros((len(per_combination), n_channels), dtype=np.float32)
        for row, (end, count) in enumerate(zip(ends, per_combination, strict=True)):
            sums[row, channel_indices[end - count : end]] = 1
        self.register_buffer("channel_sums", torch.from_numpy(sums))
        self.register_buffer("kernels", torch.tensor(kernel_weights()[:, None],
                                                     dtype=torch.float32))
        # per feature: its response row (dilation, kernel), bias and pooled segment
        rows, starts = [], []
        for i, (dilation, n_biases) in enumerate(zip(self.dilations, per_dilation,
                                                     strict=True)):
            for k in range(n_kernels):
                rows += [i * n_kernels + k] * int(n_biases)
                starts += [4 * dilation if (i + k) % 2 else 0] * int(n_biases)
        starts = np.asarray(starts)
        t = np.arange(n_timepoints)
        inside = (t >= starts[:, None]) & (t < n_timepoints - starts[:, None])
        self.register_buffer("rows", torch.tensor(rows, dtype=torch.int64))
        self.register_buffer("biases", torch.tensor(biases, dtype=torch.float32)[:, None])
        self.register_buffer("inside", torch.from_numpy(inside))
        self.register_buffer("lengths", torch.tensor(np.maximum(inside.sum(1), 1),
                                                     dtype=torch.float32))
        self.register_buffer("index", torch.tensor((t - starts[:, None]) * inside,
                                                   dtype=torch.float32))
        self.register_buffer("start", torch.tensor(starts[:, None], dtype=torch.float32))
        self.register_buffer("time", torch.tensor(t, dtype=torch.float32))

    def responses(self, x):
        """Every kernel's response, per feature: (batch, n_features, n_timepoints)."""
        summed = torch.matmul(self.channel_sums, x)  # (batch, combinations, time)
        n_kernels = self.kernels.shape[0]
        per_dilation = [
            F.conv1d(summed[:, i * n_kernels : (i + 1) * n_kernels], self.kernels,
                     dilation=d, padding=4 * d, groups=n_kernels)
            for i, d in enumerate(self.dilations)]
        return torch.cat(per_dilation, dim=1).index_select(1, self.rows)

    def forward(self, x):
        c = self.responses(x)
        positive = (c > self.biases) & self.inside
        count = positive.sum(-1, dtype=torch.float32)
        ppv = count / self.lengths
        if self.pooling == "ppv":
            return ppv
        weights = positive.to(torch.float32)
        some = count > 0
        safe = torch.clamp(count, min=1.0)
        mpv = torch.where(some, ((c * weights).sum(-1) + self.biases[:, 0] * count) / safe,
                          torch.zeros_like(count))
        mipv = torch.where(some, (weights * self.index).sum(-1) / safe,
                           -torch.ones_like(count))
        return torch.cat([ppv, self.longest_stretch(c), mpv, mipv], dim=1)

    def longest_stretch(self, c):
        """sktime's LSPV: the longest gap between consecutive points below the bias (the
        segment's first point counts as one, and its last ends the final gap)."""
        negative = (c < self.biases) & self.inside
        last = torch.where(negative, self.time, self.start)  # >= the segment's start
        step = 1
        while step < self.n_timepoints:  # the running maximum, doubling (ONNX has no cummax)
            last = torch.maximum(last, F.pad(last[..., :-step], (step, 0)))
            step *= 2
        before = F.pad(last[..., :-1], (1, 0))  # the last such point before t
        gaps = (self.time - before) * self.inside
        return gaps.amax(-1)


class MiniRocketFeatures(torch.nn.Module):
    """A fitted ``MiniRocketMultivariate``'s features in torch: float32 ``(batch,
    n_channels, n_timepoints)`` to ``(batch, n_features)``; series shorter than 9 points
    are zero-padded at the end, as :class:`MiniRocketClassifier` pads them.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from skcontact.classifiers.convolution_based import MiniRocketClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 3, 30)).astype("float32")
    >>> clf = MiniRocketClassifier(n_kernels=84, random_state=0).fit(X, np.arange(20) % 2)
    >>> module = MiniRocketFeatures(clf.transformer_.parameters, 3, 30)
    >>> bool(np.abs(module(torch.from_numpy(X)).numpy() - clf.features(X)).max() < 0.1)
    True
    """

    def __init__(self, parameters, n_channels: int, n_timepoints: int):
        super().__init__()
        self.padding = max(0, 9 - n_timepoints)
        self.transform = RandomKernelResponses(parameters, n_channels,
                                               n_timepoints + self.padding)

    def forward(self, x):
        if self.padding:
            x = F.pad(x, (0, self.padding))
        return self.transform(x)


class MultiRocketFeatures(torch.nn.Module):
    """A fitted ``MultiRocketMultivariate``'s features in torch (PPV, LSPV, MPV, MIPV of
    the series, then of its first difference): float32 ``(batch, n_channels,
    n_timepoints)`` to ``(batch, 8 × n_kernels)``.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from skcontact.classifiers.convolution_based import MultiRocketClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 3, 30)).astype("float32")
    >>> clf = MultiRocketClassifier(n_kernels=84, random_state=0).fit(X, np.arange(20) % 2)
    >>> t = clf.transformer_
    >>> module = MultiRocketFeatures(t.parameter, t.parameter1, 3, 30)
    >>> module(torch.from_numpy(X)).shape == clf.features(X).shape
    True
    """

    def __init__(self, parameter, parameter1, n_channels: int, n_timepoints: int):
        super().__init__()
        self.padding = max(0, 9 - n_timepoints)
        length = n_timepoints + self.padding
        self.series = RandomKernelResponses(parameter, n_channels, length, "multi")
        self.difference = RandomKernelResponses(parameter1, n_channels, length - 1, "multi")

    def forward(self, x):
        if self.padding:
            x = F.pad(x, (0, self.padding))
        return torch.cat([self.series(x), self.difference(x[:, :, 1:] - x[:, :, :-1])],
                         dim=1)
