"""The ConvTran module of the paper (tAPE + eRPE), with its fused embedding and feed-forward.

Every module takes a batch of multivariate series ``(batch, n_channels, n_timepoints)``
and returns class logits ``(batch, n_classes)``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import torch
import torch.nn.functional as F
from torch import nn
from torch.autograd.function import once_differentiable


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


# -- ConvTran, computed fast ------------------------------------------------------------
# ConvTranModule keeps the layers of the paper's formulation (and so its state_dict), but
# computes them without the (batch, 4E, channels, time) tensors of the Conv2d layers:
#
# * temporal Conv2d(1 -> 4E, [1, 8]) + BatchNorm2d is one affine map of the 8 taps of each
#   (sample, step, channel) row: the batch norm is folded into the convolution's weights,
#   its batch statistics computed from the 8 x 8 covariance of the taps (exactly the mean
#   and variance of the convolution's outputs); GELU follows;
# * spatial Conv2d(4E -> E, [C, 1]) is one matmul of (rows, C*4E) by (C*4E, E);
# * both run over chunks of samples that stay in the processor's caches, and the
#   backward pass recomputes a chunk's activations instead of keeping them (the
#   (batch, 4E, C, L) activations of 512 windows take 55 MB each);
# * the feed-forward block runs over chunks of tokens the same way, and dropout masks come
#   from 16-bit random integers (torch's bernoulli_ costs ~10 ns per element on a CPU).

#: Samples per chunk of the convolutional embedding, tokens per chunk of the feed-forward
#: block, per torch thread (measured best on one thread of a 2-core AVX2 machine; more
#: threads share bigger chunks, so that each op still gives every thread that much work).
_EMBED_CHUNK = 16
_TOKEN_CHUNK = 1024


def _chunk(per_thread: int) -> int:
    return per_thread * max(1, torch.get_num_threads())

_gelu_out = torch.ops.aten.gelu.out
_gelu_backward_out = torch.ops.aten.gelu_backward.grad_input


def _exporting() -> bool:
    """Whether a tracer, exporter or compiler runs the module (it gets the layers)."""
    compiler = getattr(torch, "compiler", None)
    compiling = any(
        getattr(compiler, name, lambda: False)() for name in ("is_compiling", "is_exporting")
    )
    return bool(compiling or torch.jit.is_tracing() or torch.onnx.is_in_onnx_export())


def _random_int16(n: int, like: torch.Tensor) -> torch.Tensor:
    """``n`` uniform 16-bit integers (int16) from torch's default generator on ``like``'s
    device: 64 random bits per four values."""
    words = torch.empty((n + 3) // 4, dtype=torch.int64, device=like.device)
    return words.random_(-(2**63), None).view(torch.int16)[:n]


def _keep(bits: torch.Tensor, p: float, dtype: torch.dtype) -> torch.Tensor:
    """1.0 where a random int16 keeps its element (probability 1 - p, with p rounded to a
    multiple of 2**-16), 0.0 where it drops it."""
    threshold = round(p * 65536) - 32768  # dropped: bits < threshold
    return bits.to(dtype).add_(1 - threshold).clamp_(0, 1)


def _dropout(x: torch.Tensor, dropout: nn.Dropout) -> torch.Tensor:
    """``dropout(x)``: zeroes elements with probability ``dropout.p`` (to 2**-16) and scales
    the others by 1 / (1 - p), as nn.Dropout does, from 16-bit random integers."""
    p = dropout.p
    if not dropout.training or p == 0:
        return x
    if p >= 1:
        return x * 0.0
    keep = _keep(_random_int16(x.numel(), x), p, x.dtype).view(x.shape)
    return x * keep.mul_(1.0 / (1.0 - p))


def _unfolded_moments(X: torch.Tensor, padding: tuple[int, int], kernel: int):
    """Mean (K,) and covariance (K, K) of the K taps that a zero-padded length-K kernel sees
    at each (sample, channel, step) of ``X`` (B, C, L), and their number B * C * L.

    Computed from the (L + pad, L + pad) Gram matrix of the padded series, shifted by the
    batch mean against cancellation: no (B * C * L, K) matrix is built.
    """
    batch, channels, length = X.shape
    shift = X.detach().mean()
    padded = (F.pad(X, padding) - shift).reshape(batch * channels, -1)
    count = batch * channels * length
    gram = padded.t() @ padded
    taps = gram.unfold(0, kernel, 1).unfold(1, kernel, 1).diagonal(dim1=0, dim2=1).sum(-1)
    mean = padded.sum(0).unfold(0, length, 1).sum(1) / count
    return mean + shift, taps / count - mean[:, None] * mean[None, :], count


def _norm_affine(norm: nn.modules.batchnorm._BatchNorm, mean, var, count: int):
    """``(scale, shift)`` with ``norm(y) == y * scale + shift`` per feature.

    ``mean``/``var`` are the batch moments of ``y`` (used in training, or when the layer
    keeps no running statistics); running statistics are updated as the layer's own
    forward pass updates them (momentum, unbiased variance, ``num_batches_tracked``).
    """
    factor = 0.0
    if norm.training and norm.track_running_stats and norm.num_batches_tracked is not None:
        norm.num_batches_tracked.add_(1)
        momentum = norm.momentum
        factor = 1.0 / float(norm.num_batches_tracked) if momentum is None else momentum
    if norm.training or norm.running_mean is None:
        if count <= 1:
            raise ValueError(
                f"Expected more than 1 value per channel when training, got {count}"
            )
        if norm.training and norm.running_mean is not None:
            with torch.no_grad():
                norm.running_mean.mul_(1 - factor).add_(mean * factor)
                norm.running_var.mul_(1 - factor).add_(var * (factor * count / (count - 1)))
    else:
        mean, var = norm.running_mean, norm.running_var
    scale = torch.rsqrt(var + norm.eps)
    if norm.weight is not None:
        scale = scale * norm.weight
    shift = -mean * scale
    if norm.bias is not None:
        shift = shift + norm.bias
    return scale, shift


def _rows(Xt, start, stop, center, buffer):
    """Taps of samples ``start:stop`` of the padded, transposed series ``Xt`` (B, L + pad,
    C) as a (K + 1, rows) matrix, rows in (sample, step, channel) order: row r holds tap k
    of its row minus ``center[k]``, and a last row of ones (the bias)."""
    kernel = buffer.shape[0] - 1
    length = buffer.shape[2]
    taps = Xt[start:stop].unfold(1, kernel, 1)[:, :length].permute(3, 0, 1, 2)
    out = buffer[:kernel, : stop - start]
    if center is None:
        out.copy_(taps)
    else:
        torch.sub(taps, center[:, None, None, None], out=out)
    return buffer[:, : stop - start].reshape(kernel + 1, -1)


def _tap_buffer(Xt, chunk, length, kernel):
    buffer = Xt.new_empty(kernel + 1, min(chunk, Xt.shape[0]), length, Xt.shape[2])
    buffer[kernel] = 1.0
    return buffer


def _embed_chunks(Xt, center, Wa, W2t, length, approximate):
    """(E, B * L) spatial-convolution outputs of GELU(taps @ Wa), chunk by chunk."""
    batch = Xt.shape[0]
    outT = Xt.new_empty(W2t.shape[0], batch * length)
    chunk = _chunk(_EMBED_CHUNK)
    buffer = _tap_buffer(Xt, chunk, length, Wa.shape[0] - 1)
    for start in range(0, batch, chunk):
        stop = min(start + chunk, batch)
        y = _rows(Xt, start, stop, center, buffer).t() @ Wa
        z = _gelu_out(y, approximate=approximate, out=y).view(-1, W2t.shape[1])
        torch.mm(W2t, z.t(), out=outT[:, start * length : stop * length])
    return outT


class _ConvEmbedding(torch.autograd.Function):
    """Temporal convolution + batch norm (folded into ``Wa``), GELU, spatial convolution.

    Inputs: ``Xt`` (B, L + pad, C) padded series, ``center`` (K,) or None subtracted from
    the taps, ``Wa`` (K + 1, 4E) folded weights (last row: bias), ``W2t`` (E, C * 4E).
    Output: (B * L, E), rows in (sample, step) order, without the spatial bias.
    """

    @staticmethod
    def forward(ctx, Xt, center, Wa, W2t, length, approximate):
        ctx.save_for_backward(Xt, center, Wa, W2t)
        ctx.config = (length, approximate)
        return _embed_chunks(Xt, center, Wa, W2t, length, approximate).t()

    @staticmethod
    @once_differentiable
    def backward(ctx, dT):
        Xt, center, Wa, W2t = ctx.saved_tensors
        length, approximate = ctx.config
        kernel = Wa.shape[0] - 1
        dWa, dW2t = torch.zeros_like(Wa), torch.zeros_like(W2t)
        dXt = torch.zeros_like(Xt) if ctx.needs_input_grad[0] else None
        chunk = _chunk(_EMBED_CHUNK)
        buffer = _tap_buffer(Xt, chunk, length, kernel)
        for start in range(0, Xt.shape[0], chunk):
            stop = min(start + chunk, Xt.shape[0])
            taps = _rows(Xt, start, stop, center, buffer)
            y = taps.t() @ Wa  # recomputed, as is z: cheaper than keeping them
            z = F.gelu(y, approximate=approximate).view(-1, W2t.shape[1])
            dTc = dT[start * length : stop * length]
            dW2t.addmm_(dTc.t(), z)
            dZ = (dTc @ W2t).view_as(y)
            dY = _gelu_backward_out(dZ, y, approximate=approximate, grad_input=y)
            dWa.addmm_(taps, dY)
            if dXt is not None:
                _fold_taps(dXt[start:stop], dY @ Wa[:kernel].t(), length)
        dcenter = None
        if center is not None and ctx.needs_input_grad[1]:
            dcenter = -(dWa[kernel] @ Wa[:kernel].t())
        return dXt, dcenter, dWa, dW2t, None, None


def _fold_taps(dXt, dtaps, length):
    """Add the gradient of the taps (rows, K) to that of the series they were taken from."""
    batch, _, channels = dXt.shape
    kernel = dtaps.shape[1]
    dtaps = dtaps.view(batch, length, channels, kernel)
    for k in range(kernel):
        dXt[:, k : k + length] += dtaps[..., k]


def _feed_forward_inputs(x, W2, bits, p):
    """Tokens with a column of ones (the first layer's bias), and the output layer's weight
    with the dropout scaling 1 / (1 - p) folded in."""
    xa = torch.cat([x, x.new_ones(x.shape[0], 1)], dim=1)
    return xa, (W2 * (1.0 / (1.0 - p)) if bits is not None else W2)


def _feed_forward_chunks(xa, W1a, W2, bits, p):
    """(E, N) outputs of W2 @ dropout(ReLU(xa @ W1a)), chunk by chunk (no output bias)."""
    n_tokens = xa.shape[0]
    outT = xa.new_empty(W2.shape[0], n_tokens)
    chunk = _chunk(_TOKEN_CHUNK)
    for start in range(0, n_tokens, chunk):
        stop = start + chunk
        hidden = (xa[start:stop] @ W1a).clamp_min_(0)
        if bits is not None:
            hidden.mul_(_keep(bits[start:stop], p, hidden.dtype))
        torch.mm(W2, hidden.t(), out=outT[:, start:stop])
    return outT


class _FeedForward(torch.autograd.Function):
    """Linear(E -> H), ReLU, dropout, Linear(H -> E) over tokens ``x`` (N, E).

    ``W1a`` (E + 1, H): first layer's weight, transposed, and bias as the last row; ``bits``
    (N, H) int16 random integers of the dropout mask, or None (no dropout); ``p`` the
    dropout probability.
    """

    @staticmethod
    def forward(ctx, x, W1a, W2, b2, bits, p):
        xa, W2s = _feed_forward_inputs(x, W2, bits, p)
        ctx.save_for_backward(xa, W1a, W2s, bits)
        ctx.p = p
        return _feed_forward_chunks(xa, W1a, W2s, bits, p).t() + b2

    @staticmethod
    @once_differentiable
    def backward(ctx, dO):
        xa, W1a, W2s, bits = ctx.saved_tensors
        n_tokens, emb = xa.shape[0], W2s.shape[0]
        dW1a, dW2 = torch.zeros_like(W1a), torch.zeros_like(W2s)
        dxT = xa.new_empty(emb, n_tokens)
        chunk = _chunk(_TOKEN_CHUNK)
        for start in range(0, n_tokens, chunk):
            stop = start + chunk
            xc, dOc = xa[start:stop], dO[start:stop]
            hidden = (xc @ W1a).clamp_min_(0)  # recomputed
            if bits is not None:
                hidden.mul_(_keep(bits[start:stop], ctx.p, hidden.dtype))
            dW2.addmm_(dOc.t(), hidden)
            dH = torch.ops.aten.threshold_backward(dOc @ W2s, hidden, 0)
            dW1a.addmm_(xc.t(), dH)
            torch.mm(W1a[:emb], dH.t(), out=dxT[:, start:stop])
        if bits is not None:
            dW2.mul_(1.0 / (1.0 - ctx.p))
        return dxT.t(), dW1a, dW2, dO.sum(0), None, None


class _Folded(NamedTuple):
    """Parameter-derived tensors of one fast forward pass (see ``ConvTranModule._fold``)."""

    center: torch.Tensor | None  # (K,) subtracted from the taps (training), or None
    Wa: torch.Tensor  # (K + 1, 4E) temporal convolution with its batch norm folded in
    W2t: torch.Tensor  # (E, C * 4E) spatial convolution (its batch norm too, in eval mode)
    b2: torch.Tensor  # (E,)
    spatial_norm_folded: bool
    Wqkv: torch.Tensor  # (E, 3E) queries, keys, values
    bias: torch.Tensor  # (heads, L, L) eRPE
    W1a: torch.Tensor  # (E + 1, dim_ff) feed-forward input layer, bias last


def _embedding(Xt, center, Wa, W2t, length, approximate):
    """:class:`_ConvEmbedding`; without autograd, its forward computation alone."""
    if torch.is_grad_enabled():
        return _ConvEmbedding.apply(Xt, center, Wa, W2t, length, approximate)
    return _embed_chunks(Xt, center, Wa, W2t, length, approximate).t()


def _feed_forward_tokens(x, W1a, W2, b2, bits, p):
    """:class:`_FeedForward`; without autograd, its forward computation alone."""
    if torch.is_grad_enabled():
        return _FeedForward.apply(x, W1a, W2, b2, bits, p)
    xa, W2s = _feed_forward_inputs(x, W2, bits, p)
    return _feed_forward_chunks(xa, W1a, W2s, bits, p).t() + b2


def _attend_without_dropout(qkv, bias, scale):
    """eRPE attention ``(softmax(q kᵀ scale) + bias) v`` without dropout on the weights:
    ``softmax(q kᵀ scale) v`` by torch's fused ``scaled_dot_product_attention`` (no
    (batch, heads, L, L) weights kept) plus ``bias v``, one batched matmul over the heads
    with the batch in its columns. ``qkv`` (B, L, 3, heads, E / heads), ``bias``
    (heads, L, L); returns (B, L, E)."""
    batch, length, _, heads, width = qkv.shape
    q, k, v = qkv.permute(2, 0, 3, 1, 4)  # each (B, heads, L, E / heads)
    out = F.scaled_dot_product_attention(q, k, v, scale=scale)
    columns = v.permute(1, 2, 0, 3).reshape(heads, length, batch * width)
    out = out + torch.bmm(bias, columns).view(heads, length, batch, width).permute(2, 0, 1, 3)
    return out.transpose(1, 2).reshape(batch, length, heads * width)


class ConvTranModule(nn.Module):
    """ConvTran (Foumani et al. 2024) as used in the paper.

    1. temporal convolution per channel: Conv2d(1 -> 4E, [1, 8], same) -> BatchNorm -> GELU;
    2. spatial convolution across channels: Conv2d(4E -> E, [C, 1]) -> BatchNorm -> GELU,
       giving L tokens of size E;
    3. tAPE added to the tokens (then dropout); the encoded tokens feed attention only;
    4. eRPE attention; residual with the un-encoded tokens, LayerNorm;
    5. feed-forward E -> dim_ff -> E (ReLU, dropout), residual, LayerNorm;
    6. global average pooling over time -> Linear(E, n_classes).

    The layers (and so the ``state_dict``) are those of this formulation, but ``forward``
    computes the same function without running them one by one: the temporal convolution
    as a matmul of each row's 8 taps with its batch norm folded in (batch statistics from
    the taps' covariance), the spatial convolution as one matmul, both over chunks of
    samples, the backward pass recomputing activations instead of storing them. On one CPU
    thread this trains about 5x faster (``benchmarks/results/training.md``). Dropout masks
    are drawn from 16-bit random integers (probabilities to 2**-16). Tracing, exporting and
    compiling (``torch.jit.trace``, ``torch.onnx.export``, ``torch.compile``) see the
    layers themselves; hooks on the layers run only then.

    Examples
    --------
    >>> import torch
    >>> m = ConvTranModule(n_channels=21, n_timepoints=40, n_classes=3)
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
        if _exporting():
            return self.forward_layers(X)
        if self.training or torch.is_grad_enabled() or not self._running_statistics():
            return self._forward(X, self._fold(X))
        return self._forward(X, self._cached_fold())

    def forward_layers(self, X):
        """The same function computed layer by layer (what exporters and compilers see)."""
        tokens = self.spatial(self.temporal(X.unsqueeze(1)))  # (B, E, 1, L)
        tokens = tokens.squeeze(2).transpose(1, 2)  # (B, L, E)
        encoded = self.position_dropout(tokens + self.position)
        x = self.norm_attention(tokens + self.attention(encoded))
        x = self.norm_feed_forward(x + self.feed_forward(x))
        return self.head(x.mean(dim=1))

    def _forward(self, X, folded: _Folded):
        batch, _, length = X.shape
        pad, _, _, temporal_gelu = self.temporal
        _, spatial_norm, spatial_gelu = self.spatial
        Xt = F.pad(X.transpose(1, 2), (0, 0, *pad.padding[:2]))
        T = _embedding(Xt, folded.center, folded.Wa, folded.W2t, length,
                       temporal_gelu.approximate) + folded.b2
        if not folded.spatial_norm_folded:
            T = spatial_norm(T.view(*T.shape, 1, 1))
        tokens = spatial_gelu(T).view(batch, length, -1)
        encoded = _dropout(tokens + self.position, self.position_dropout)
        x = self.norm_attention(tokens + self._attend(encoded, folded))
        x = self.norm_feed_forward(x + self._feed_forward(x, folded))
        return self.head(x.mean(dim=1))

    def _attend(self, x, folded: _Folded):
        """``self.attention(x)`` with its weights from ``folded``."""
        attention = self.attention
        batch, length, emb = x.shape
        heads = attention.num_heads
        qkv = (x.reshape(-1, emb) @ folded.Wqkv).view(batch, length, 3, heads, -1)
        if not (attention.dropout.training and attention.dropout.p > 0):
            return attention.norm(_attend_without_dropout(qkv, folded.bias, attention.scale))
        q, k, v = (t.reshape(batch * heads, length, -1) for t in qkv.permute(2, 0, 3, 1, 4))
        scores = torch.baddbmm(q.new_zeros(()).expand(batch * heads, length, length), q,
                               k.transpose(1, 2), beta=0.0, alpha=attention.scale)
        weights = torch.softmax(scores, dim=-1).view(batch, heads, length, length)
        weights = _dropout(weights + folded.bias, attention.dropout)
        out = torch.bmm(weights.view(batch * heads, length, length), v)
        out = out.view(batch, heads, length, -1).transpose(1, 2).reshape(batch, length, emb)
        return attention.norm(out)

    def _feed_forward(self, x, folded: _Folded):
        """``self.feed_forward(x)`` with the input layer from ``folded``."""
        _, _, dropout, linear, dropout_out = self.feed_forward
        batch, length, emb = x.shape
        p = dropout.p if dropout.training else 0.0
        if p >= 1:
            return self.feed_forward(x)
        bits = None
        if p:
            bits = _random_int16(batch * length * folded.W1a.shape[1], x).view(
                batch * length, -1)
        out = _feed_forward_tokens(x.reshape(-1, emb), folded.W1a, linear.weight,
                                   linear.bias, bits, p)
        return _dropout(out.view(batch, length, emb), dropout_out)

    def _running_statistics(self) -> bool:
        return all(
            norm.running_mean is not None for norm in (self.temporal[2], self.spatial[1])
        )

    def _fold(self, X) -> _Folded:
        """The parameter-derived tensors of a forward pass on ``X`` (``X`` is read only for
        the temporal batch norm's batch statistics)."""
        pad, conv, norm, _ = self.temporal
        spatial_conv, spatial_norm, _ = self.spatial
        kernel = conv.kernel_size[1]
        w1 = conv.weight.reshape(conv.out_channels, kernel)
        center, offset, mean, var, count = None, 0.0, None, None, 0
        if norm.training or norm.running_mean is None:
            center, cov, count = _unfolded_moments(X, pad.padding[:2], kernel)
            offset = w1 @ center  # the centred taps' outputs are y - mean exactly
            mean, var = offset + conv.bias, ((w1 @ cov) * w1).sum(1).clamp_min(0)
        scale, shift = _norm_affine(norm, mean, var, count)
        bias = (conv.bias + offset) * scale + shift
        Wa = torch.cat([(w1 * scale[:, None]).t(), bias[None]])
        W2t = spatial_conv.weight.squeeze(-1).permute(0, 2, 1)  # (E, C, 4E): row order
        W2t = W2t.reshape(spatial_conv.out_channels, -1)
        b2, folded_norm = spatial_conv.bias, False
        if not (spatial_norm.training or spatial_norm.running_mean is None):
            scale2, shift2 = _norm_affine(spatial_norm, None, None, 0)
            W2t, b2, folded_norm = W2t * scale2[:, None], b2 * scale2 + shift2, True
        attention, linear = self.attention, self.feed_forward[0]
        Wqkv = torch.cat([attention.query.weight, attention.key.weight,
                          attention.value.weight]).t().contiguous()
        bias = attention.relative_bias[attention.relative_index].permute(2, 0, 1)
        W1a = torch.cat([linear.weight.t(), linear.bias[None]])
        return _Folded(center, Wa, W2t, b2, folded_norm, Wqkv, bias, W1a)

    def _fold_inputs(self) -> list[torch.Tensor]:
        """The parameters and buffers that :meth:`_fold` reads (in eval mode)."""
        _, conv, norm, _ = self.temporal
        spatial_conv, spatial_norm, _ = self.spatial
        attention, linear = self.attention, self.feed_forward[0]
        tensors = [conv.weight, conv.bias, spatial_conv.weight, spatial_conv.bias,
                   attention.query.weight, attention.key.weight, attention.value.weight,
                   attention.relative_bias, attention.relative_index, linear.weight,
                   linear.bias]
        for layer in (norm, spatial_norm):
            tensors += [layer.weight, layer.bias, layer.running_mean, layer.running_var]
        return [t for t in tensors if t is not None]

    def _cached_fold(self) -> _Folded:
        """:meth:`_fold` in eval mode without autograd, kept while none of its inputs
        changes (their version counters, storage, dtype and device are compared)."""
        try:
            key = [(t.data_ptr(), t._version, t.dtype, t.device) for t in self._fold_inputs()]
        except RuntimeError:  # inference tensors have no version counter: no cache
            return self._fold(None)
        cached = self.__dict__.get("_fold_cache")
        if cached is None or cached[0] != key:
            cached = (key, self._fold(None))
            self.__dict__["_fold_cache"] = cached
        return cached[1]

    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("_fold_cache", None)  # derived tensors: not pickled, nor deep-copied
        return state
