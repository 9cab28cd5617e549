"""The recurrent networks: stacked GRU and LSTM classifiers (the paper's recurrent models)."""

from __future__ import annotations

import torch

from ...architectures import GRUModule, LSTMModule
from ._base import NETWORK_PARAMETERS_DOC, TimeSeriesNet


def _recurrent_doc(name: str, layers: int, units: int, example: str) -> str:
    return (
        f"""Stacked {name} classifier (paper's best: {layers} layers x {units} units, dropout
    0.4, AdamW, lr 0.01) — :class:`~skcontact.architectures.{name}Module` as a skorch classifier.

    Parameters
    ----------
    module__hidden_size, module__num_layers, module__dropout
        Units per layer ({units}), layers ({layers}), dropout between layers (0.4).
    optimizer, lr, max_epochs, batch_size
        Training settings (AdamW, 0.01, 200, 128).
"""
        + NETWORK_PARAMETERS_DOC
        + """
    Examples
    --------
"""
        + example
    )


class _RecurrentNet(TimeSeriesNet):
    """What the GRU and LSTM classifiers share: a stacked recurrent module read at its
    last step, the paper's training settings for both (AdamW, lr 0.01, dropout 0.4)."""

    def __init__(
        self,
        module,
        *,
        module__hidden_size,
        module__num_layers,
        module__dropout=0.4,
        optimizer=torch.optim.AdamW,
        lr=0.01,
        max_epochs=200,
        batch_size=128,
        **kwargs,
    ):
        super().__init__(
            module,
            module__hidden_size=module__hidden_size,
            module__num_layers=module__num_layers,
            module__dropout=module__dropout,
            optimizer=optimizer,
            lr=lr,
            max_epochs=max_epochs,
            batch_size=batch_size,
            **kwargs,
        )


class GRUClassifier(_RecurrentNet):
    __doc__ = _recurrent_doc("GRU", 3, 40, """    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(40, 3, 20)).astype("float32")
    >>> y = np.where(X[:, 0].mean(axis=1) > 0, "up", "down")
    >>> net = GRUClassifier(module__hidden_size=8, max_epochs=3, verbose=0, random_state=0)
    >>> net.fit(X, y).predict(X[:2]).shape
    (2,)
    >>> net.classes_.tolist()
    ['down', 'up']
    """)

    def __init__(self, module=GRUModule, *, module__hidden_size=40, module__num_layers=3,
                 **kwargs):
        super().__init__(module, module__hidden_size=module__hidden_size,
                         module__num_layers=module__num_layers, **kwargs)


class LSTMClassifier(_RecurrentNet):
    __doc__ = _recurrent_doc("LSTM", 2, 48, """    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(40, 3, 20)).astype("float32")
    >>> y = (X[:, 0].mean(axis=1) > 0).astype(int)
    >>> net = LSTMClassifier(max_epochs=3, verbose=0, random_state=0).fit(X, y)
    >>> net.predict_proba(X[:2]).shape
    (2, 2)
    """)

    def __init__(self, module=LSTMModule, *, module__hidden_size=48, module__num_layers=2,
                 **kwargs):
        super().__init__(module, module__hidden_size=module__hidden_size,
                         module__num_layers=module__num_layers, **kwargs)
