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
    """Pooled random-kernel features of one or more representations of a series (the
    series, its first difference), each from sktime's fitted parameter tuple
    ``(n_channels_per_combination, channel_indices, dilations, n_features_per_dilation,
    biases)`` for its length, computed together.

    The channel subsets are summed by one matrix product per representation (a kernel's
    weights are the same on each of its channels); every (representation, dilation,
    kernel) row's dilated response is one gather of shifted copies and a weighted sum,
    over the longest representation's length (a shorter one is zero-padded at the end,
    its pooled segments ending where it ends). Each response is sorted once: the values
    above a bias are its largest, so the counts come by binary search and the sums from
    prefix sums; LSPV from the best window minimum of each width (see
    :meth:`longest_stretch`).

    Parameters
    ----------
    parameters : sequence of tuples of 5 ndarrays
        One per representation.
    n_channels : int
    n_timepoints : sequence of int
        Each representation's length.
    pooling : {"ppv", "multi"}
        PPV only (MiniRocket), or PPV, LSPV, MPV, MIPV (MultiRocket's order). The
        features come representation by representation, pooling by pooling.

    Examples
    --------
    >>> import numpy as np, torch
    >>> parameters = (np.full(84, 1, np.int32), np.zeros(84, np.int32),
    ...               np.array([1], np.int32), np.array([1], np.int32), np.zeros(84, np.float32))
    >>> module = RandomKernelResponses([parameters], n_channels=1, n_timepoints=[12])
    >>> module(torch.zeros(2, 1, 12)).shape   # a constant series: no positive response
    torch.Size([2, 84])
    """

    def __init__(self, parameters, n_channels: int, n_timepoints, pooling: str = "ppv"):
        super().__init__()
        if pooling not in ("ppv", "multi"):
            raise ValueError(f"pooling must be 'ppv' or 'multi', got {pooling!r}")
        parameters = [tuple(np.asarray(p) for p in each) for each in parameters]
        lengths_of = [int(n) for n in n_timepoints]
        if len(parameters) != len(lengths_of):
            raise ValueError(
                f"parameters and n_timepoints must have one entry per representation, got "
                f"{len(parameters)} and {len(lengths_of)}")
        self.pooling = pooling
        self.n_timepoints = max(lengths_of)
        self.n_rows = []  # rows per representation
        rows = [_rows(p, n_channels) for p in parameters]
        for i, layout in enumerate(rows):
            self.register_buffer(f"channel_sums{i}", torch.from_numpy(layout["sums"]))
            self.n_rows.append(len(layout["sums"]))
        row_dilations = np.concatenate([layout["dilations"] for layout in rows])
        self._register_taps(row_dilations)
        width = max(layout["biases"].shape[1] for layout in rows)
        biases = np.concatenate([np.pad(layout["biases"], ((0, 0), (0, width - layout[
            "biases"].shape[1]))) for layout in rows])
        starts = np.concatenate([layout["starts"] for layout in rows])[:, None]
        ends = np.concatenate([np.full(len(layout["starts"]), n)
                               for layout, n in zip(rows, lengths_of, strict=True)])[:, None]
        ends = ends - starts
        t = np.arange(self.n_timepoints)
        inside = (t >= starts) & (t < ends)
        lengths = inside.sum(1)[:, None]
        self.register_buffer("biases", torch.from_numpy(biases.astype(np.float32))[:, :, None])
        self.register_buffer("keep", torch.tensor(
            _kept(rows, width, 1 if pooling == "ppv" else 4), dtype=torch.int64))
        self.register_buffer("inside", torch.from_numpy(inside))
        self.register_buffer("lengths", torch.tensor(np.maximum(lengths, 1),
                                                     dtype=torch.float32))
        self.register_buffer("offsets", torch.tensor((t - starts) * inside,
                                                     dtype=torch.float32))
        # LSPV looks at the points strictly inside the segment (its first and last do
        # not count); segments of one point have none of its gaps
        self.register_buffer("interior", torch.from_numpy((t > starts) & (t < ends - 1)))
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

    def responses(self, *series):
        """Every row's response, one series per representation: (batch, rows, time)."""
        summed = torch.cat([
            F.pad(torch.matmul(getattr(self, f"channel_sums{i}"), x),
                  (0, self.n_timepoints - x.shape[-1]))
            for i, x in enumerate(series)], dim=1)
        summed = F.pad(summed, (self.pad, self.pad))
        index = self.taps.expand(summed.shape[0], -1, -1)
        shifted = torch.gather(summed, 2, index).reshape(
            summed.shape[0], self.taps.shape[0], self.n_timepoints, 9)
        return torch.einsum("brtk,rk->brt", shifted, self.weights)  # 2x (x * w).sum(-1)

    def forward(self, *series):
        c = self.responses(*series)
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
        return pooled.flatten(1).index_select(1, self.keep)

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


def _rows(parameters, n_channels: int) -> dict:
    """One representation's rows (dilation-major, then kernel): the channels each sums,
    its dilation, its biases (padded to the most per row) and its pooled segment's start
    (kernel ``k`` at the ``i``-th dilation skips the padded ends when ``i + k`` is odd)."""
    per_combination, channel_indices, dilations, per_dilation, biases = parameters
    n_kernels = len(KERNEL_TAPS)
    ends = np.cumsum(per_combination)
    sums = np.zeros((len(per_combination), n_channels), dtype=np.float32)
    for row, (end, count) in enumerate(zip(ends, per_combination, strict=True)):
        sums[row, channel_indices[end - count : end]] = 1
    row_dilations = np.repeat(dilations, n_kernels)
    padded = np.zeros((len(sums), int(per_dilation.max())), dtype=np.float32)
    counts = np.repeat(per_dilation.astype(int), n_kernels)
    for row, start in enumerate(np.concatenate([[0], np.cumsum(counts)[:-1]])):
        padded[row, : counts[row]] = biases[start : start + counts[row]]
    index = np.arange(len(sums))
    starts = np.where((index // n_kernels + index % n_kernels) % 2, 4 * row_dilations, 0)
    return {"sums": sums, "dilations": row_dilations, "biases": padded, "counts": counts,
            "starts": starts}


def _kept(rows, width: int, n_poolings: int) -> list[int]:
    """Where each feature sits in the pooled (poolings, all rows, width) values, in the
    order representation, pooling, row, bias."""
    total = sum(len(layout["counts"]) for layout in rows) * width
    keep, first = [], 0
    for layout in rows:
        for pooling in range(n_poolings):
            for row, count in enumerate(layout["counts"]):
                begin = pooling * total + (first + row) * width
                keep += range(begin, begin + count)
        first += len(layout["counts"])
    return keep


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
        self.transform = RandomKernelResponses([parameters], n_channels,
                                               [n_timepoints + self.padding])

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
        self.transform = RandomKernelResponses([parameter, parameter1], n_channels,
                                               [length, length - 1], "multi")

    def forward(self, x):
        if self.padding:
            x = F.pad(x, (0, self.padding))
        return self.transform(x, x[:, :, 1:] - x[:, :, :-1])
