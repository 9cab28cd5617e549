"""ConvTran (tAPE + eRPE), the paper's best model, as a skorch classifier."""

from __future__ import annotations

import torch

from ...architectures import ConvTranModule
from ._base import NETWORK_PARAMETERS_DOC, TimeSeriesNet


class ConvTranClassifier(TimeSeriesNet):
    __doc__ = (
        """ConvTran transformer classifier (tAPE + eRPE), the paper's best model —
    :class:`~skcontact.architectures.ConvTranModule` as a skorch classifier.

    The architecture and optimiser are the paper's: E = 8, 1 head, FFN 256, dropout 0.2,
    RAdam with decoupled weight decay 0.2, gradient norm clipped at 4.0 (10,458
    parameters on 21 channels x 40 steps x 3 classes). The learning rate and batch size
    default to 3e-3 and 256 instead of the paper's 1e-4 and 512: inside
    ``ContactClassifier()`` on the built-in data they converge 2.4x faster (median 114 s
    against 276 s on 2 cores) to the same test accuracy (0.744 +- 0.017 against 0.736 +-
    0.046 over 3 seeds; ``benchmarks/results/defaults.md``). The paper's training:
    ``ConvTranClassifier(**skcontact.presets.PAPER_CONVTRAN_TRAINING)``.

    Parameters
    ----------
    module__emb_size, module__num_heads, module__dim_ff, module__dropout
        Embedding size E (even), attention heads (dividing E), feed-forward width, dropout.
    optimizer, lr, max_epochs, batch_size
        Training settings (RAdam, 3e-3, 200, 256).
    optimizer__weight_decay, optimizer__decoupled_weight_decay
        L2 regularisation, decoupled as in AdamW (0.2, True).
"""
        + NETWORK_PARAMETERS_DOC
        + """
    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(40, 3, 16)).astype("float32")
    >>> y = np.where(X[:, 1].mean(axis=1) > 0, "a", "b")
    >>> net = ConvTranClassifier(lr=1e-2, batch_size=16, max_epochs=3, verbose=0,
    ...                          random_state=0).fit(X, y)
    >>> net.predict(X[:3]).shape, net.module_.head.out_features
    ((3,), 2)
    """
    )

    def __init__(
        self,
        module=ConvTranModule,
        *,
        module__emb_size=8,
        module__num_heads=1,
        module__dim_ff=256,
        module__dropout=0.2,
        optimizer=torch.optim.RAdam,
        optimizer__weight_decay=0.2,
        optimizer__decoupled_weight_decay=True,
        lr=3e-3,
        max_epochs=200,
        batch_size=256,
        gradient_clip=4.0,
        **kwargs,
    ):
        super().__init__(
            module,
            module__emb_size=module__emb_size,
            module__num_heads=module__num_heads,
            module__dim_ff=module__dim_ff,
            module__dropout=module__dropout,
            optimizer=optimizer,
            optimizer__weight_decay=optimizer__weight_decay,
            optimizer__decoupled_weight_decay=optimizer__decoupled_weight_decay,
            lr=lr,
            max_epochs=max_epochs,
            batch_size=batch_size,
            gradient_clip=gradient_clip,
            **kwargs,
        )
