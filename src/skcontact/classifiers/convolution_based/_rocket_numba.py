"""MiniRocket's and MultiRocket's fitted transforms as numba kernels, from sktime's fitted
parameter tuples (written for skcontact from the papers' definitions and the arithmetic of
sktime's transforms; no code copied): the same features as sktime's kernels, 2.3x
(MiniRocket) and 3.4x (MultiRocket) less CPU for 900 windows of 21 x 60 on one thread.

The arithmetic is sktime's, operation for operation, in the same order and the same
precision: per series and dilation ``d``, the ``-x`` sum over the nine taps
(``-x[t] - x[t - 4d] - ... - x[t + 4d]``, float32) and ``3x`` zero-padded by ``4 d`` on
either side; per kernel, the response ``C[t] = sum over its channels of
(((alpha + 3x[t + i0 d]) + 3x[t + i1 d]) + 3x[t + i2 d])`` (float32, channels in their
stored order from zero). What changes is the work around it: no array is allocated per
kernel or per bias, and the pooling of a response runs over all its biases at once
(MiniRocket: a count per bias, vectorised over time; MultiRocket: the four statistics of
every bias of a dilation updated per time point, vectorised over the biases, each bias's
sums still taken in time order). Compiled without ``fastmath``: no operation is
reordered. sktime's kernels are compiled with it, so a compiler may reorder a sum there:
on the development machine MiniRocket's features were bit-identical and 4 in 2.5 million
of MultiRocket's (means of positive values) one float32 step apart.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._rocket_torch import KERNEL_TAPS

#: The three taps weighted 2 of each of the 84 kernels, as the kernels take them.
TAPS = KERNEL_TAPS.astype(np.int64)


@njit(cache=True, error_model="numpy")
def _dilated_terms(A, G, dilation, alpha, gamma):
    """Fill ``alpha`` (n_channels, T) with the nine taps' sum of ``A`` at ``dilation``
    (the centre first, then the taps before it from the farthest, then those after it
    from the nearest, each where it lies inside the series) and ``gamma``
    (n_channels, T + 8 d) with ``G`` at offset ``4 d`` and zeros around it."""
    n_channels, T = A.shape
    width = T + 8 * dilation
    for c in range(n_channels):
        for t in range(T):
            alpha[c, t] = A[c, t]
        for shift in range(4, 0, -1):  # taps before the centre: t - 4d, ..., t - d
            s = shift * dilation
            for t in range(s, T):
                alpha[c, t] = alpha[c, t] + A[c, t - s]
        for shift in range(1, 5):  # taps after it: t + d, ..., t + 4d
            s = shift * dilation
            for t in range(T - s):
                alpha[c, t] = alpha[c, t] + A[c, t + s]
        for t in range(width):
            gamma[c, t] = 0.0
        for t in range(T):
            gamma[c, 4 * dilation + t] = G[c, t]


@njit(cache=True, error_model="numpy")
def _response(alpha, gamma, channels, taps, dilation, C):
    """``C`` (T,) = the kernel with weight-2 ``taps`` at ``dilation``, summed over
    ``channels`` in order."""
    T = C.shape[0]
    o0, o1, o2 = taps[0] * dilation, taps[1] * dilation, taps[2] * dilation
    C[:] = 0.0
    for channel in channels:
        a = alpha[channel]
        g0, g1, g2 = gamma[channel, o0 : o0 + T], gamma[channel, o1 : o1 + T], \
            gamma[channel, o2 : o2 + T]
        for t in range(T):
            C[t] = C[t] + (((a[t] + g0[t]) + g1[t]) + g2[t])


@njit(cache=True, error_model="numpy")
def _ppv(C, lo, hi, biases, out):
    """``out[k]`` = the proportion of ``C[lo:hi]`` above ``biases[k]``."""
    pooled = C[lo:hi]
    n = pooled.shape[0]
    for k in range(biases.shape[0]):
        b = biases[k]
        count = 0
        for t in range(n):
            count += pooled[t] > b
        out[k] = count / n


@njit(cache=True, error_model="numpy", parallel=True)
def minirocket_transform(X, parameters, taps):
    """MiniRocket's features of float32 ``X`` (n, n_channels, T), sktime's
    ``_transform_multi`` of the same ``parameters``."""
    n_channels_per_combination, channel_indices, dilations, n_per_dilation, biases = \
        parameters
    n, n_channels, T = X.shape
    n_kernels = taps.shape[0]
    n_features = n_kernels * n_per_dilation.sum()
    features = np.zeros((n, n_features), dtype=np.float32)
    max_width = T + 8 * dilations.max()
    for i in prange(n):
        A = -X[i]
        G = X[i] + X[i] + X[i]
        alpha = np.empty((n_channels, T), dtype=np.float32)
        gamma = np.empty((n_channels, max_width), dtype=np.float32)
        C = np.empty(T, dtype=np.float32)
        feature = 0
        combination = 0
        channel_start = 0
        for dilation_index in range(dilations.shape[0]):
            dilation = dilations[dilation_index]
            padding = 4 * dilation
            n_biases = n_per_dilation[dilation_index]
            _dilated_terms(A, G, dilation, alpha, gamma)
            for kernel in range(n_kernels):
                channel_end = channel_start + n_channels_per_combination[combination]
                _response(alpha, gamma, channel_indices[channel_start:channel_end],
                          taps[kernel], dilation, C)
                whole = (dilation_index + kernel) % 2 == 0
                lo, hi = (0, T) if whole else (padding, T - padding)
                _ppv(C, lo, hi, biases[feature : feature + n_biases],
                     features[i, feature : feature + n_biases])
                feature += n_biases
                combination += 1
                channel_start = channel_end
    return features


@njit(cache=True, error_model="numpy")
def _multi_pooling(responses, lo, hi, biases, out, stride):
    """MultiRocket's four statistics of each bias ``q`` against ``responses[t, q]`` for
    ``lo[q] <= t < hi[q]``, into ``out[q]``, ``out[q + stride]``, ``out[q + 2 stride]``,
    ``out[q + 3 stride]``: PPV; the longest stretch between values below the bias (and
    from the last to the end); the mean of ``value + bias`` (float32 sums, added in
    float64, in time order) over the values above it (0 without any); their mean index
    from ``lo`` (-1 without any). One pass over time, every bias updated per time point
    (no branch: the loop over the biases is vectorised)."""
    T, m = responses.shape
    count = np.zeros(m, dtype=np.int32)
    index_sum = np.zeros(m, dtype=np.int64)  # up to T² / 2
    total = np.zeros(m, dtype=np.float64)
    last = lo.copy()
    longest = np.zeros(m, dtype=np.int32)
    for time_point in range(T):
        t = np.int32(time_point)  # int32 counters: twice the biases per vector
        row = responses[t]
        for q in range(m):
            c = row[q]
            b = biases[q]
            inside = (t >= lo[q]) & (t < hi[q])
            above = inside & (c > b)
            below = inside & (c < b)
            count[q] += np.int32(1) if above else np.int32(0)
            index_sum[q] += t if above else 0
            total[q] += np.float64(c + b) if above else 0.0
            stretch = np.int32(t - last[q])
            longest[q] = stretch if below & (stretch > longest[q]) else longest[q]
            last[q] = t if below else last[q]
    for q in range(m):
        n = hi[q] - lo[q]
        stretch = hi[q] - 1 - last[q]
        out[q] = count[q] / n
        out[q + stride] = stretch if stretch > longest[q] else longest[q]
        out[q + 2 * stride] = total[q] / count[q] if count[q] > 0 else 0.0
        out[q + 3 * stride] = ((index_sum[q] - count[q] * lo[q]) / count[q]
                               if count[q] > 0 else -1.0)


@njit(cache=True, error_model="numpy")
def _multi_representation(x, parameters, taps, features, offset, stride):
    """MultiRocket's features of one representation ``x`` (n_channels, T) of a series,
    written from ``features[offset]`` on, the pooling operators ``stride`` apart: per
    dilation, the 84 kernels' responses, then every bias of the dilation pooled at once
    (each bias's column holds its kernel's response)."""
    n_channels_per_combination, channel_indices, dilations, n_per_dilation, biases = \
        parameters
    n_channels, T = x.shape
    n_kernels = taps.shape[0]
    A = -x
    G = x + x + x
    alpha = np.empty((n_channels, T), dtype=np.float32)
    gamma = np.empty((n_channels, T + 8 * dilations.max()), dtype=np.float32)
    C = np.empty(T, dtype=np.float32)
    feature = 0
    combination = 0
    channel_start = 0
    for dilation_index in range(dilations.shape[0]):
        dilation = dilations[dilation_index]
        padding = 4 * dilation
        n_biases = n_per_dilation[dilation_index]
        m = n_kernels * n_biases
        responses = np.empty((T, m), dtype=np.float32)
        lo = np.empty(m, dtype=np.int32)
        hi = np.empty(m, dtype=np.int32)
        _dilated_terms(A, G, dilation, alpha, gamma)
        for kernel in range(n_kernels):
            channel_end = channel_start + n_channels_per_combination[combination]
            _response(alpha, gamma, channel_indices[channel_start:channel_end],
                      taps[kernel], dilation, C)
            whole = (dilation_index + kernel) % 2 == 0
            first = kernel * n_biases
            for q in range(first, first + n_biases):
                lo[q], hi[q] = (0, T) if whole else (padding, T - padding)
                for t in range(T):
                    responses[t, q] = C[t]
            combination += 1
            channel_start = channel_end
        _multi_pooling(responses, lo, hi, biases[feature : feature + m],
                       features[offset + feature :], stride)
        feature += m


@njit(cache=True, error_model="numpy", parallel=True)
def multirocket_transform(X, X1, parameters, parameters1, taps):
    """MultiRocket's features of float64 ``X`` (n, n_channels, T) and its first
    difference ``X1``, sktime's ``_transform`` of the same parameters (its default
    formulation, ``original_implementation=False``)."""
    n = X.shape[0]
    n_kernels = taps.shape[0]
    n_base = n_kernels * parameters[3].sum()
    n_diff = n_kernels * parameters1[3].sum()
    features = np.zeros((n, (n_base + n_diff) * 4), dtype=np.float32)
    for i in prange(n):
        _multi_representation(X[i], parameters, taps, features[i], 0, n_base)
        _multi_representation(X1[i], parameters1, taps, features[i], 2 * (n_base + n_diff),
                              n_base)
    return features
