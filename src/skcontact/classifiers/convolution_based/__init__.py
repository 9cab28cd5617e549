"""Convolution-based window classifiers: random or competing kernels and a linear head.

:class:`MiniRocketClassifier` and :class:`MultiRocketClassifier` (sktime's transforms, the
``sktime`` extra), :class:`HydraClassifier` (competing kernels, in torch). Their heads are
scikit-learn classifiers (a ridge with a cross-validated penalty by default).
"""

from ._hydra import (
    KERNEL_LENGTH,
    MAX_CHANNELS_PER_GROUP,
    HydraClassifier,
    default_hydra_head,
    hydra_dilations,
)
from ._rocket import (
    FEATURE_CHUNK,
    MiniRocketClassifier,
    MultiRocketClassifier,
    default_minirocket_head,
)

__all__ = [
    "FEATURE_CHUNK",
    "KERNEL_LENGTH",
    "MAX_CHANNELS_PER_GROUP",
    "HydraClassifier",
    "MiniRocketClassifier",
    "MultiRocketClassifier",
    "default_hydra_head",
    "default_minirocket_head",
    "hydra_dilations",
]
