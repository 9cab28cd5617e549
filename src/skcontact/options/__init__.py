"""Training options and the named choices of string parameters.

* the choices (:data:`BACKENDS`, :data:`ON_BAD_SAMPLE`, :data:`WINDOW_CLASSIFIERS`,
  :data:`TRAINING_OPTIONS`), importable without torch or scikit-learn, so that
  ``skcontact <command> --help`` answers without loading the numerical libraries;
* the training options, imported on first use: :class:`ChannelScaler` (per-channel
  scaling), :func:`augment_contacts` and :class:`AugmentedClassifier` (augmented contacts),
  :class:`SeedEnsemble` (seed ensembles).

Examples
--------
>>> from skcontact.options import BACKENDS, ON_BAD_SAMPLE
>>> BACKENDS[-1], ON_BAD_SAMPLE
('onnxruntime', ('skip', 'hold', 'abstain'))
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..utils import lazy_exports
from ._choices import BACKENDS, ON_BAD_SAMPLE, TRAINING_OPTIONS, WINDOW_CLASSIFIERS

__all__ = [
    "BACKENDS",
    "ON_BAD_SAMPLE",
    "TRAINING_OPTIONS",
    "WINDOW_CLASSIFIERS",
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
