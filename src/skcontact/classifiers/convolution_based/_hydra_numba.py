"""Hydra's counting step as a numba kernel: the batch path of
:class:`~skcontact.classifiers.convolution_based.HydraClassifier` where numba is installed
(the ``sktime`` extra; without it the torch module counts).

The kernels' responses come from :meth:`HydraFeatures.responses
<skcontact.classifiers.convolution_based.HydraFeatures.responses>` (torch's convolution,
unchanged); what this replaces is torch's ``max`` / ``min`` with indices over each group's
kernels and the two ``scatter_add`` of the counts, which took three quarters of a fit's
transform on one thread: indexed reductions over a dimension of 8 are slow in torch. The
arithmetic is the module's, operation for operation: the first kernel of largest
(smallest) response wins (loses) a tie, as torch's ``max`` (``min``) with indices picks
it, and each win adds its response to a float32 count in time order, as ``scatter_add``
does, so the features are bit for bit the module's.

The kernel is serial: torch's convolutions use torch's threads, and no numba thread pool
runs beside torch's OpenMP threads (nothing oversubscribes the cores; with both pools of
two threads on a busy 2-core machine, torch's work after a Hydra fit ran several times
slower in some runs).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def hydra_counts(response, n_kernels, slot, out):
    """Add the counts of one representation's ``response`` (n, T, channels) float32 —
    channels in (dilation, group, kernel) order, as the module's convolutions give them —
    to ``out`` (n, dilations, 4, groups × kernels) float32: the wins' responses into
    ``out[:, :, slot]``, the losses into ``out[:, :, slot + 1]``."""
    n, n_timepoints, n_channels = response.shape
    per_dilation = out.shape[3]
    for i in range(n):
        for t in range(n_timepoints):
            row = response[i, t]
            for first in range(0, n_channels, n_kernels):
                largest = row[first]
                smallest = row[first]
                winner = 0
                loser = 0
                for j in range(1, n_kernels):
                    value = row[first + j]
                    if value > largest:
                        largest = value
                        winner = j
                    if value < smallest:
                        smallest = value
                        loser = j
                dilation, group_start = divmod(first, per_dilation)
                out[i, dilation, slot, group_start + winner] += largest
                out[i, dilation, slot + 1, group_start + loser] += np.float32(1.0)
