"""The recurrent modules of the paper: stacked GRU and LSTM layers read at the last step.

Every module takes a batch of multivariate series ``(batch, n_channels, n_timepoints)``
and returns class logits ``(batch, n_classes)``.
"""

from __future__ import annotations

from torch import nn


class _RecurrentModule(nn.Module):
    """``num_layers`` recurrent layers, then a Linear layer on the top layer's last step."""

    rnn_class: type[nn.RNNBase]

    def __init__(self, n_channels, n_classes, hidden_size, num_layers, dropout):
        super().__init__()
        if not 0.0 <= dropout < 1.0:
            raise ValueError(f"module__dropout must be in [0, 1), got {dropout!r}")
        self.rnn = self.rnn_class(
            input_size=n_channels,
            hidden_size=hidden_size,
            num_layers=num_layers,
            batch_first=True,
            # dropout acts between layers only, as in the paper (none after the last one)
            dropout=dropout if num_layers > 1 else 0.0,
        )
        self.head = nn.Linear(hidden_size, n_classes)

    def forward(self, X):
        output, _ = self.rnn(X.transpose(1, 2))  # (B, C, T) -> (B, T, C)
        return self.head(output[:, -1])


class GRUModule(_RecurrentModule):
    """Stacked GRU classifier (paper's best: 3 layers x 40 units, dropout 0.4).

    Examples
    --------
    >>> import torch
    >>> m = GRUModule(n_channels=21, n_classes=3)
    >>> m(torch.zeros(2, 21, 40)).shape, sum(p.numel() for p in m.parameters())
    (torch.Size([2, 3]), 27363)
    """

    rnn_class = nn.GRU

    def __init__(self, n_channels, n_classes, hidden_size=40, num_layers=3, dropout=0.4):
        super().__init__(n_channels, n_classes, hidden_size, num_layers, dropout)


class LSTMModule(_RecurrentModule):
    """Stacked LSTM classifier (paper's best: 2 layers x 48 units, dropout 0.4).

    Examples
    --------
    >>> import torch
    >>> m = LSTMModule(n_channels=21, n_classes=3)
    >>> m(torch.zeros(2, 21, 40)).shape, sum(p.numel() for p in m.parameters())
    (torch.Size([2, 3]), 32595)
    """

    rnn_class = nn.LSTM

    def __init__(self, n_channels, n_classes, hidden_size=48, num_layers=2, dropout=0.4):
        super().__init__(n_channels, n_classes, hidden_size, num_layers, dropout)
