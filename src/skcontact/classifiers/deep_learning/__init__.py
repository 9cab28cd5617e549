"""Deep-learning window classifiers: skorch networks over ``(n, C, T)`` windows.

:class:`TimeSeriesNet` is their skorch base (label encoding, input checks, early stopping
on a grouped validation split, seeding, the batched data path) with the callbacks
:class:`StopEarly` and :class:`EpochLog`; :class:`GRUClassifier` and
:class:`LSTMClassifier` are the paper's recurrent networks, :class:`ConvTranClassifier`
its best model. Their torch modules are in :mod:`skcontact.architectures`.
"""

from ._base import (
    DEFAULT_TRAIN_SPLIT,
    NETWORK_PARAMETERS_DOC,
    EpochLog,
    StopEarly,
    TimeSeriesNet,
    resolve_device,
)
from ._convtran import ConvTranClassifier
from ._recurrent import GRUClassifier, LSTMClassifier

__all__ = [
    "DEFAULT_TRAIN_SPLIT",
    "NETWORK_PARAMETERS_DOC",
    "ConvTranClassifier",
    "EpochLog",
    "GRUClassifier",
    "LSTMClassifier",
    "StopEarly",
    "TimeSeriesNet",
    "resolve_device",
]
