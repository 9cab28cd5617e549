"""Window classifiers by family: each takes ``(n_windows, n_channels, length)`` windows
and goes into :class:`~skcontact.ContactClassifier` as its ``estimator``.

* :mod:`~skcontact.classifiers.deep_learning` — the skorch networks (GRU, LSTM, ConvTran);
* :mod:`~skcontact.classifiers.convolution_based` — MiniRocket, MultiRocket, Hydra;
* :mod:`~skcontact.classifiers.feature_based` — summary features.

sktime's classifiers join through :mod:`skcontact.interop`.

A family does not import another family. Every classifier is also reachable by name
through :mod:`skcontact.registry`. The names below are imported on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..utils import lazy_exports

_FAMILIES = {
    ".deep_learning": ("ConvTranClassifier", "GRUClassifier", "LSTMClassifier",
                       "TimeSeriesNet"),
    ".convolution_based": ("HydraClassifier", "MiniRocketClassifier",
                           "MultiRocketClassifier"),
    ".feature_based": ("SummaryFeatures",),
}

__all__ = [
    "ConvTranClassifier",
    "GRUClassifier",
    "HydraClassifier",
    "LSTMClassifier",
    "MiniRocketClassifier",
    "MultiRocketClassifier",
    "SummaryFeatures",
    "TimeSeriesNet",
]

if TYPE_CHECKING:  # static analysers and documentation tools see the plain imports
    from .convolution_based import HydraClassifier, MiniRocketClassifier, MultiRocketClassifier
    from .deep_learning import ConvTranClassifier, GRUClassifier, LSTMClassifier, TimeSeriesNet
    from .feature_based import SummaryFeatures

__getattr__, __dir__ = lazy_exports(
    __name__, {name: family for family, names in _FAMILIES.items() for name in names})
