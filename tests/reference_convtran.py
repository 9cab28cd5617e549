"""The first ConvTran formulation of the package, kept as a reference.

A verbatim copy of ``ConvTranModule`` (and the ``RelativeAttention`` and ``tape_encoding``
it uses) as they were before the module was rewritten for speed: Conv2d layers on
``(B, 4E, C, L)`` tensors, BatchNorm2d and GELU modules. Used only by
``tests/classifiers/deep_learning/test_convtran_formulation.py`` (the new module must
compute the same function, with the same state_dict) and by
``benchmarks/bench_training.py`` (the "before" figures).
Do not edit: it is the definition the fast module is checked against.
"""

from __future__ import annotations

import math

import torch
from torch import nn


def tape_encoding(n_timepoints: int, emb_size: int) -> torch.Tensor:
    """Time absolute position encoding (tAPE, Foumani et al. 2024), shape (L, E).

    Sinusoids ``sin/cos(pos * w_k)`` with ``w_k = 10000^(-2k/E) * E / L``: the usual
    transformer frequencies rescaled by the embedding size over the series length, so that
    short series keep distance-aware, distinct position codes.

    Examples
    --------
    >>> codes = tape_encoding(40, 8)
    >>> tuple(codes.shape), float(codes[0, 1])        # position 0: sin 0 = 0, cos 0 = 1
    ((40, 8), 1.0)
    """
    position = torch.arange(n_timepoints, dtype=torch.float32)[:, None]
    k = torch.arange(0, emb_size, 2, dtype=torch.float32)
    omega = torch.exp(-k * (math.log(10000.0) / emb_size)) * (emb_size / n_timepoints)
    encoding = torch.zeros(n_timepoints, emb_size)
    encoding[:, 0::2] = torch.sin(position * omega)
    encoding[:, 1::2] = torch.cos(position * omega)
    return encoding


class RelativeAttention(nn.Module):
    """Multi-head self-attention with efficient relative position embedding (eRPE).

    A learned table of ``2L - 1`` scalars per head, indexed by ``i - j + L - 1``, is added
    to the *softmaxed* attention weights; queries, keys and values have no bias, scores are
    scaled by ``E ** -0.5``, and the output is layer-normalised.

    Examples
    --------
    >>> import torch
    >>> attention = RelativeAttention(emb_size=8, num_heads=2, n_timepoints=40, dropout=0.0)
    >>> tuple(attention(torch.zeros(3, 40, 8)).shape)   # (batch, L, E) in and out
    (3, 40, 8)
    >>> tuple(attention.relative_bias.shape)             # 2L - 1 scalars per head
    (79, 2)
    """

    def __init__(self, emb_size, num_heads, n_timepoints, dropout):
        super().__init__()
        self.num_heads = num_heads
        self.scale = emb_size**-0.5
        self.query = nn.Linear(emb_size, emb_size, bias=False)
        self.key = nn.Linear(emb_size, emb_size, bias=False)
        self.value = nn.Linear(emb_size, emb_size, bias=False)
        self.relative_bias = nn.Parameter(torch.zeros(2 * n_timepoints - 1, num_heads))
        steps = torch.arange(n_timepoints)
        self.register_buffer(
            "relative_index", steps[:, None] - steps[None, :] + n_timepoints - 1, persistent=False
        )
        self.dropout = nn.Dropout(dropout)
        self.norm = nn.LayerNorm(emb_size)

    def forward(self, x):
        batch, length, emb = x.shape
        heads = self.num_heads

        def split(t):  # (B, L, E) -> (B, h, L, E/h)
            return t.reshape(batch, length, heads, emb // heads).transpose(1, 2)

        q, k, v = split(self.query(x)), split(self.key(x)), split(self.value(x))
        attention = torch.softmax(q @ k.transpose(-2, -1) * self.scale, dim=-1)
        bias = self.relative_bias[self.relative_index]  # (L, L, h)
        attention = self.dropout(attention + bias.permute(2, 0, 1).unsqueeze(0))
        out = (attention @ v).transpose(1, 2).reshape(batch, length, emb)
        return self.norm(out)


class ReferenceConvTranModule(nn.Module):
    """ConvTran (Foumani et al. 2024) as used in the paper.

    1. temporal convolution per channel: Conv2d(1 -> 4E, [1, 8], same) -> BatchNorm -> GELU;
    2. spatial convolution across channels: Conv2d(4E -> E, [C, 1]) -> BatchNorm -> GELU,
       giving L tokens of size E;
    3. tAPE added to the tokens (then dropout); the encoded tokens feed attention only;
    4. eRPE attention; residual with the un-encoded tokens, LayerNorm;
    5. feed-forward E -> dim_ff -> E (ReLU, dropout), residual, LayerNorm;
    6. global average pooling over time -> Linear(E, n_classes).

    Examples
    --------
    >>> import torch
    >>> m = ReferenceConvTranModule(n_channels=21, n_timepoints=40, n_classes=3)
    >>> m(torch.zeros(2, 21, 40)).shape, sum(p.numel() for p in m.parameters())
    (torch.Size([2, 3]), 10458)
    """

    def __init__(
        self, n_channels, n_timepoints, n_classes, emb_size=8, num_heads=1, dim_ff=256,
        dropout=0.2,
    ):
        super().__init__()
        if emb_size < 2 or emb_size % 2:
            raise ValueError(f"module__emb_size must be an even integer >= 2, got {emb_size!r}")
        if num_heads < 1 or emb_size % num_heads:
            raise ValueError(
                f"module__num_heads={num_heads!r} must be >= 1 and divide "
                f"module__emb_size={emb_size!r}"
            )
        if not 0.0 <= dropout < 1.0:
            raise ValueError(f"module__dropout must be in [0, 1), got {dropout!r}")
        self.temporal = nn.Sequential(
            nn.ZeroPad2d((3, 4, 0, 0)),  # "same" padding of a length-8 kernel, as torch pads
            nn.Conv2d(1, 4 * emb_size, kernel_size=(1, 8)),
            nn.BatchNorm2d(4 * emb_size),
            nn.GELU(),
        )
        self.spatial = nn.Sequential(
            nn.Conv2d(4 * emb_size, emb_size, kernel_size=(n_channels, 1), padding="valid"),
            nn.BatchNorm2d(emb_size),
            nn.GELU(),
        )
        self.register_buffer(
            "position", tape_encoding(n_timepoints, emb_size), persistent=False
        )
        self.position_dropout = nn.Dropout(dropout)
        self.attention = RelativeAttention(emb_size, num_heads, n_timepoints, dropout)
        self.norm_attention = nn.LayerNorm(emb_size)
        self.feed_forward = nn.Sequential(
            nn.Linear(emb_size, dim_ff),
            nn.ReLU(),
            nn.Dropout(dropout),
            nn.Linear(dim_ff, emb_size),
            nn.Dropout(dropout),
        )
        self.norm_feed_forward = nn.LayerNorm(emb_size)
        self.head = nn.Linear(emb_size, n_classes)

    def forward(self, X):
        tokens = self.spatial(self.temporal(X.unsqueeze(1)))  # (B, E, 1, L)
        tokens = tokens.squeeze(2).transpose(1, 2)  # (B, L, E)
        encoded = self.position_dropout(tokens + self.position)
        x = self.norm_attention(tokens + self.attention(encoded))
        x = self.norm_feed_forward(x + self.feed_forward(x))
        return self.head(x.mean(dim=1))
