"""Deep-learning window classifiers: skorch networks over ``(n, C, T)`` windows.

:class:`TimeSeriesNet` is their skorch base (label encoding, input checks, early stopping
on a grouped validation split, seeding, the batched data path) with the callbacks
:class:`StopEarly` and :class:`EpochLog`; :class:`GRUClassifier` and
:class:`LSTMClassifier` are the paper's recurrent networks, :class:`ConvTranClassifier`
its best model. Their torch modules are in :mod:`skcontact.architectures`. Their
``init_from`` starts training from pretrained weights (:class:`PretrainedWeights`; the
shipped ones: :func:`pretrained_path`), and ``trainable="head"`` fine-tunes only their
output layer.
"""

from ._base import (
    DEFAULT_TRAIN_SPLIT,
    MIN_STEPS_PER_EPOCH,
    NETWORK_PARAMETERS_DOC,
    PREDICT_CHUNK,
    TRAINABLE,
    TimeSeriesNet,
)
from ._callbacks import EpochLog, StopEarly
from ._convtran import ConvTranClassifier
from ._device import resolve_device
from ._pretrained import PRETRAINED_MODELS, PretrainedWeights, network_of, pretrained_path
from ._recurrent import GRUClassifier, LSTMClassifier

__all__ = [
    "DEFAULT_TRAIN_SPLIT",
    "MIN_STEPS_PER_EPOCH",
    "NETWORK_PARAMETERS_DOC",
    "PREDICT_CHUNK",
    "PRETRAINED_MODELS",
    "TRAINABLE",
    "ConvTranClassifier",
    "EpochLog",
    "GRUClassifier",
    "LSTMClassifier",
    "PretrainedWeights",
    "StopEarly",
    "TimeSeriesNet",
    "network_of",
    "pretrained_path",
    "resolve_device",
]
