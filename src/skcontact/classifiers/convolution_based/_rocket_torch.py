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

    The channel subsets are summed by one matrix product (a kernel's weights are the same
    on each of its channels), every kernel's dilated response is one gather of shifted
    copies and a weighted sum, and the comparisons with the biases are laid out
    ``(batch, kernel, bias, time)``: the counts and sums the poolings need come from one
    sort of each response (the values above a bias are its largest), LSPV from the
    best window minimum of each width (see :meth:`longest_stretch`).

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
        n_kernels = len(KERNEL_TAPS)
        ends = np.cumsum(per_combination)
        sums = np.zeros((len(per_combination), n_channels), dtype=np.float32)
        for row, (end, count) in enumerate(zip(ends, per_combination, strict=True)):
            sums[row, channel_indices[end - count : end]] = 1
        self.register_buffer("channel_sums", torch.from_numpy(sums))
        self._register_taps(np.repeat(dilations, n_kernels))
        # per (dilation, kernel) row: its biases (padded to the most per row) and segment
        width = int(per_dilation.max())
        padded = np.zeros((len(sums), width), dtype=np.float32)
        keep, start = [], 0
        for i, n_biases in enumerate(per_dilation.astype(int)):
            for k in range(n_kernels):
                row = i * n_kernels + k
                padded[row, :n_biases] = biases[start : start + n_biases]
                keep += range(row * width, row * width + n_biases)
                start += n_biases
        t = np.arange(n_timepoints)
        starts = np.array([4 * d if (row // n_kernels + row % n_kernels) % 2 else 0
                           for row, d in enumerate(np.repeat(dilations, n_kernels))])
        ends = n_timepoints - starts[:, None]
        inside = (t >= starts[:, None]) & (t < ends)
        lengths = inside.sum(1)[:, None]
        self.register_buffer("biases", torch.from_numpy(padded)[:, :, None])
        self.register_buffer("keep", torch.tensor(keep, dtype=torch.int64))
        self.register_buffer("inside", torch.from_numpy(inside))
        self.register_buffer("lengths", torch.tensor(np.maximum(lengths, 1),
                                                     dtype=torch.float32))
        self.register_buffer("offsets", torch.tensor((t - starts[:, None]) * inside,
                                                     dtype=torch.float32))
        # LSPV looks at the points strictly inside the segment (its first and last do
        # not count); segments of one point have none of its gaps
        self.register_buffer("interior", torch.from_numpy(
            (t > starts[:, None]) & (t < ends - 1)))
        self.register_buffer("has_gaps", torch.tensor(lengths >= 2, dtype=torch.float32))

    def _register_taps(self, row_dilations) -> None:
        """Where each row's 9 taps read the zero-padded sums: (rows, time * 9)."""
        t = np.arange(self.n_timepoints)
        self.pad = 4 * int(row_dilations.max())
        taps = np.arange(9) - 4
        index = self.pad + t[None, :, None] + taps[None, None, :] * row_dilations[:, None, None]
        self.register_buffer("taps", torch.tensor(index.reshape(len(row_dilations), -1)))
        self.register_buffer("weights", torch.tensor(
            np.tile(kernel_weights(), (len(row_dilations) // len(KERNEL_TAPS), 1)),
            dtype=torch.float32))

    def responses(self, x):
        """Every (dilation, kernel) row's response: (batch, rows, n_timepoints)."""
        summed = F.pad(torch.matmul(self.channel_sums, x), (self.pad, self.pad))
        index = self.taps.expand(x.shape[0], -1, -1)
        shifted = torch.gather(summed, 2, index).reshape(
            x.shape[0], self.taps.shape[0], self.n_timepoints, 9)
        return torch.einsum("brtk,rk->brt", shifted, self.weights)  # 2x (x * w).sum(-1)

    def forward(self, x):
        c = self.responses(x)
        values = torch.where(self.inside, c, torch.full_like(c, -float("inf")))
        # each response sorted, the values above a bias are its `count` largest: the
        # counts by binary search, the sums from prefix sums
        ordered, order = torch.sort(values, dim=-1, descending=True)
        at = _count_passing(ordered, self.biases[..., 0], self.n_timepoints, strict=True)
        count = at.to(torch.float32)
        ppv = count / self.lengths  # (batch, rows, biases)
        if self.pooling == "ppv":
            return ppv.flatten(1).index_select(1, self.keep)
        ordered = torch.where(torch.isinf(ordered), torch.zeros_like(ordered), ordered)
        total = _prefix_sums(ordered).gather(-1, at)
        index_sum = _prefix_sums(self.offsets.expand_as(c).gather(-1, order)).gather(-1, at)
        some = count > 0
        safe = torch.clamp(count, min=1.0)
        mpv = torch.where(some, (total + self.biases[..., 0] * count) / safe,
                          torch.zeros_like(count))
        mipv = torch.where(some, index_sum / safe, -torch.ones_like(count))
        pooled = torch.stack([ppv, self.longest_stretch(c), mpv, mipv], 1)
        kept = pooled.reshape(-1, self.biases.shape[0] * self.biases.shape[1])
        return kept.index_select(1, self.keep).reshape(x.shape[0], -1)

    def longest_stretch(self, c):
        """sktime's LSPV: the longest gap between consecutive points below the bias (the
        segment's first point counts as one, and its last ends the final gap).

        A gap of ``w + 1`` exists where ``w`` consecutive inner points of the segment all
        reach the bias, so LSPV = 1 + the number of widths ``w`` whose best window (the
        largest minimum over ``w`` consecutive inner points) reaches it: one loop over
        the widths, the same for every bias.
        """
        values = torch.where(self.interior, c, torch.full_like(c, -float("inf")))
        # time first: each step's maximum over starts runs across contiguous rows (twice
        # as fast as reducing the short last axis)
        values = values.transpose(1, 2).contiguous()  # (batch, time, rows)
        window = values
        best = [window.amax(1)]
        for width in range(2, self.n_timepoints - 1):
            window = torch.minimum(window[:, :-1], values[:, width - 1 :])
            best.append(window.amax(1))
        best = torch.stack(best, -1)  # (batch, rows, widths), not increasing with the width
        reached = _count_passing(best, self.biases[..., 0], self.n_timepoints - 2,
                                 strict=False)
        return (1 + reached.to(torch.float32)) * self.has_gaps


def _count_passing(ordered, thresholds, n: int, *, strict: bool):
    """How many of each row's first ``n`` values (in descending order) exceed
    (``strict``) or reach each of its thresholds: a binary search, log2(n) gathers of one
    value per threshold instead of comparing every value with every threshold.

    ``ordered`` (batch, rows, n), ``thresholds`` (rows, k) -> int64 (batch, rows, k).
    """
    count = ordered.new_zeros((ordered.shape[0], *thresholds.shape), dtype=torch.int64)
    step = 1 << (n.bit_length() - 1) if n > 0 else 0
    while step:
        candidate = count + step
        value = ordered.gather(-1, torch.clamp(candidate - 1, max=n - 1))
        passes = value > thresholds if strict else value >= thresholds
        count = torch.where(passes & (candidate <= n), candidate, count)
        step //= 2
    return count


def _prefix_sums(x):
    """Sums of the first 0, 1, …, n values along the last axis: (…, n + 1)."""
    return F.pad(torch.cumsum(x, dim=-1), (1, 0))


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
