"""Convolution-based window classifiers: random or competing kernels and a linear head.

:class:`MiniRocketClassifier` and :class:`MultiRocketClassifier` (sktime's transforms, the
``sktime`` extra), :class:`HydraClassifier` (competing kernels, in torch), all
:class:`FeatureHeadClassifier`: a transform, a scikit-learn head on its features (a ridge
with a cross-validated penalty by default; :func:`with_temperature` gives it graded
probabilities), a torch inference module
(:meth:`FeatureHeadClassifier.inference_module`) and a pickle-free fitted state
(:meth:`FeatureHeadClassifier.fitted_state`).
"""

from ._base import FEATURE_CHUNK, STATE_FORMAT, FeatureHeadClassifier, InferenceModule
from ._head import (
    LINEAR_HEADS,
    TEMPERATURE_FOLDS,
    TRUSTED_HEAD_TYPES,
    DecisionOutput,
    LinearLayer,
    SignedSqrt,
    SignedSquareRoot,
    dump_head,
    head_layers,
    head_output,
    load_head,
    signed_sqrt,
    with_temperature,
)
from ._hydra import (
    KERNEL_LENGTH,
    MAX_CHANNELS_PER_GROUP,
    HydraClassifier,
    HydraFeatures,
    default_hydra_head,
    hydra_dilations,
)
from ._ridge import GramRidgeClassifierCV
from ._rocket import (
    MiniRocketClassifier,
    MultiRocketClassifier,
    default_minirocket_head,
)
from ._rocket_torch import (
    KERNEL_TAPS,
    MiniRocketFeatures,
    MultiRocketFeatures,
    RandomKernelResponses,
    kernel_weights,
)

__all__ = [
    "FEATURE_CHUNK",
    "KERNEL_LENGTH",
    "KERNEL_TAPS",
    "LINEAR_HEADS",
    "MAX_CHANNELS_PER_GROUP",
    "STATE_FORMAT",
    "TEMPERATURE_FOLDS",
    "TRUSTED_HEAD_TYPES",
    "DecisionOutput",
    "FeatureHeadClassifier",
    "GramRidgeClassifierCV",
    "HydraClassifier",
    "HydraFeatures",
    "InferenceModule",
    "LinearLayer",
    "MiniRocketClassifier",
    "MiniRocketFeatures",
    "MultiRocketClassifier",
    "MultiRocketFeatures",
    "RandomKernelResponses",
    "SignedSqrt",
    "SignedSquareRoot",
    "default_hydra_head",
    "default_minirocket_head",
    "dump_head",
    "head_layers",
    "head_output",
    "hydra_dilations",
    "kernel_weights",
    "load_head",
    "signed_sqrt",
    "with_temperature",
]
