"""What wraps a window classifier in training: scaling, augmentation, seed ensembles.

:class:`ChannelScaler` (per-channel scaling), :func:`augment_contacts` and
:class:`AugmentedClassifier` (augmented contacts), :class:`SeedEnsemble` (seed ensembles),
each imported on first use. Their names as tables and the command line spell them are
:data:`skcontact.choices.TRAINING_OPTIONS`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..utils import lazy_exports

__all__ = [
    "AugmentedClassifier",
    "ChannelScaler",
    "SeedEnsemble",
    "augment_contacts",
]

if TYPE_CHECKING:  # static analysers and documentation tools see the plain imports
    from ._augmentation import AugmentedClassifier, augment_contacts
    from ._ensemble import SeedEnsemble
    from ._scaling import ChannelScaler

__getattr__, __dir__ = lazy_exports(__name__, {
    "ChannelScaler": "._scaling",
    "augment_contacts": "._augmentation",
    "AugmentedClassifier": "._augmentation",
    "SeedEnsemble": "._ensemble",
})
