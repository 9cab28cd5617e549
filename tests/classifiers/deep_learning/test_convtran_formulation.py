"""The fast ConvTranModule computes the reference formulation's function, state_dict and all.

``reference_convtran.ReferenceConvTranModule`` is the module as it was before it was
rewritten for speed (Conv2d/BatchNorm2d/GELU layers run one by one). With the same
weights, the new module must give the same outputs (eval and train mode), the same
gradients of every parameter and of the input, and the same batch-norm running statistics;
state_dicts load both ways. Float32 agrees to rounding (1e-5; float32 gradients: as
accurate as the reference's own, within 1e-5); float64 agrees to 1e-10, which shows that
the two are one function, not merely close.
"""

from __future__ import annotations

import copy
import pickle

import pytest
import torch

from reference_convtran import ReferenceConvTranModule
from skcontact.architectures._convtran import (
    ConvTranModule,
    _ConvEmbedding,
    _dropout,
    _FeedForward,
    _random_int16,
)
from skcontact.utils import torch_threads

# (n_channels, n_timepoints, emb_size, num_heads, batch): the paper's shape, several heads,
# a batch that does not fill the last chunk of 16 samples, one channel, batch 1
SHAPES = [
    (21, 40, 8, 1, 40),
    (3, 16, 4, 2, 5),
    (7, 9, 6, 3, 33),
    (1, 10, 2, 1, 3),
    (21, 40, 8, 2, 1),
]
TOLERANCE = {torch.float32: 1e-5, torch.float64: 1e-10}


def _pair(n_channels, n_timepoints, emb_size, num_heads, dtype=torch.float32, seed=0,
          **kwargs):
    """A reference module with non-trivial weights and statistics, and the new one with its
    state_dict."""
    torch.manual_seed(seed)
    reference = ReferenceConvTranModule(n_channels, n_timepoints, 3, emb_size=emb_size,
                                        num_heads=num_heads, dim_ff=32, **kwargs)
    with torch.no_grad():  # statistics and affine parameters away from 0 and 1
        for name, tensor in reference.state_dict().items():
            if name.endswith("running_var"):
                tensor.uniform_(0.5, 2.0)
            elif name.endswith("running_mean") or name.endswith("bias"):
                tensor.normal_(0.0, 0.3)
            elif name.endswith("weight") and tensor.dim() == 1:
                tensor.uniform_(0.5, 1.5)
    new = ConvTranModule(n_channels, n_timepoints, 3, emb_size=emb_size,
                         num_heads=num_heads, dim_ff=32, **kwargs)
    new.load_state_dict(reference.state_dict())
    return reference.to(dtype), new.to(dtype)


def _series(batch, n_channels, n_timepoints, dtype=torch.float32, seed=1):
    generator = torch.Generator().manual_seed(seed)
    offsets = torch.randn(1, n_channels, 1, generator=generator) * 20  # torque-like offsets
    X = torch.randn(batch, n_channels, n_timepoints, generator=generator) * 5 + offsets
    return X.to(dtype)


def _train_step(module, X):
    """Outputs, gradients (parameters and input) and state after one train-mode pass."""
    X = X.clone().requires_grad_(True)
    module.train()
    out = module(X)
    weights = torch.linspace(-1, 1, out.numel(), dtype=out.dtype).view_as(out)
    (out * weights).sum().backward()
    grads = {name: p.grad.clone() for name, p in module.named_parameters()}
    grads["input"] = X.grad.clone()
    return out.detach(), grads, copy.deepcopy(module.state_dict())


def _assert_close(actual, expected, tol, what):
    error = _error(actual, expected)
    assert error <= tol, f"{what}: max |difference| {error:.3g} (relative above 1) > {tol}"


def test_state_dict_keys_shapes_and_parameter_count_are_the_references():
    reference, new = _pair(21, 40, 8, 1)
    shapes = {name: tuple(t.shape) for name, t in reference.state_dict().items()}
    assert {name: tuple(t.shape) for name, t in new.state_dict().items()} == shapes
    assert list(new.state_dict()) == list(reference.state_dict())
    paper = ConvTranModule(21, 40, 3)
    assert sum(p.numel() for p in paper.parameters()) == 10_458
    assert list(paper.state_dict()) == list(ReferenceConvTranModule(21, 40, 3).state_dict())
    reference.load_state_dict(new.state_dict())  # and back: strict in both directions


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_eval_outputs_equal_the_reference(shape, dtype):
    *sizes, batch = shape
    reference, new = _pair(*sizes, dtype=dtype)
    X = _series(batch, sizes[0], sizes[1], dtype)
    reference.eval(), new.eval()
    with torch.no_grad():
        expected = reference(X)
        _assert_close(new(X), expected, TOLERANCE[dtype], "eval, no_grad")
    with torch.inference_mode():
        _assert_close(new(X), expected, TOLERANCE[dtype], "eval, inference_mode")
    _assert_close(new(X).detach(), expected, TOLERANCE[dtype], "eval, autograd on")
    _assert_close(new.forward_layers(X).detach(), expected, TOLERANCE[dtype], "layers")


def _error(actual, expected):
    """Max |difference|, relative to the expected values' scale when it exceeds 1."""
    scale = max(1.0, float(expected.abs().max()))
    return float((actual.double() - expected.double()).abs().max()) / scale


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
@pytest.mark.parametrize("shape", SHAPES, ids=str)
def test_train_outputs_gradients_and_running_statistics_equal_the_reference(shape, dtype):
    """Float32 gradients: the reference's own rounding error (against float64) reaches
    8e-5 on the paper's shape. A weight's gradient sums one term per (sample, step,
    channel), in an order that depends on the chunk size (so on torch's thread count) and
    the BLAS kernels: the new module's error must be within 4 eps sqrt(terms) of the
    reference's (8.7e-5 on the paper's shape; 1.4e-5 measured with 2 threads). Everything
    else within TOLERANCE of the reference itself."""
    *sizes, batch = shape
    summation = 4 * torch.finfo(torch.float32).eps * (batch * sizes[0] * sizes[1]) ** 0.5
    reference, new = _pair(*sizes, dtype=dtype, dropout=0.0)
    exact, _ = _pair(*sizes, dtype=torch.float64, dropout=0.0)
    X = _series(batch, sizes[0], sizes[1], dtype)
    tol = TOLERANCE[dtype]
    for step in range(2):  # the second pass starts from updated running statistics
        expected, expected_grads, expected_state = _train_step(reference, X + step)
        out, grads, state = _train_step(new, X + step)
        _, exact_grads, _ = _train_step(exact, X.double() + step)
        for module in (reference, new, exact):
            module.zero_grad()
        _assert_close(out, expected, tol, "train output")
        for name, grad in expected_grads.items():
            if dtype == torch.float64:
                _assert_close(grads[name], grad, tol, f"gradient of {name}")
            else:
                error, reference_error = (_error(g, exact_grads[name]) for g in (grads[name], grad))
                assert error <= reference_error + summation, (name, error, reference_error)
        for name, value in expected_state.items():
            if name.endswith("num_batches_tracked"):
                assert int(state[name]) == int(value) == step + 1
            else:
                _assert_close(state[name], value, tol, name)


def test_cumulative_batch_norm_statistics_match_too():
    reference, new = _pair(4, 12, 4, 1, dropout=0.0)
    for module in (reference, new):
        module.temporal[2].momentum = None  # running average over all batches
        module.spatial[1].momentum = None
    for step in range(3):
        X = _series(6, 4, 12, seed=step)
        _, _, expected = _train_step(reference, X)
        _, _, state = _train_step(new, X)
    for name, value in expected.items():
        _assert_close(state[name], value, 1e-5, name)


def test_train_mode_without_autograd_equals_train_mode_with_it():
    _, new = _pair(21, 40, 8, 1, dropout=0.2)
    X = _series(20, 21, 40)
    new.train()
    torch.manual_seed(5)
    with_grad = new(X).detach()
    torch.manual_seed(5)
    with torch.no_grad():
        without = new(X)
    assert torch.equal(with_grad, without)


def test_dropout_is_seeded_and_drops_with_probability_p():
    _, new = _pair(21, 40, 8, 1, dropout=0.2)
    X = _series(8, 21, 40)
    new.train()
    outs = []
    for seed in (3, 3, 4):
        torch.manual_seed(seed)
        outs.append(new(X).detach())
    assert torch.equal(outs[0], outs[1]) and not torch.equal(outs[0], outs[2])
    dropout = torch.nn.Dropout(0.2)
    torch.manual_seed(0)
    ones = torch.ones(1_000_000)
    out = _dropout(ones, dropout)
    assert abs(float((out == 0).double().mean()) - 0.2) < 0.002
    assert torch.allclose(out[out != 0], torch.tensor(1 / 0.8))
    assert _dropout(ones, dropout.eval()) is ones


def test_custom_backward_passes_match_numerical_gradients():
    torch.manual_seed(0)
    batch, n_channels, length, kernel, features, emb = 3, 2, 5, 8, 4, 3
    Xt = torch.randn(batch, length + 7, n_channels, dtype=torch.float64, requires_grad=True)
    center = torch.randn(kernel, dtype=torch.float64, requires_grad=True)
    Wa = torch.randn(kernel + 1, features, dtype=torch.float64, requires_grad=True)
    W2t = torch.randn(emb, n_channels * features, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(
        lambda *a: _ConvEmbedding.apply(*a, length, "none"), (Xt, center, Wa, W2t))
    x = torch.randn(7, emb, dtype=torch.float64, requires_grad=True)
    W1a = torch.randn(emb + 1, 6, dtype=torch.float64, requires_grad=True)
    W2 = torch.randn(emb, 6, dtype=torch.float64, requires_grad=True)
    b2 = torch.randn(emb, dtype=torch.float64, requires_grad=True)
    bits = _random_int16(7 * 6, x).view(7, 6)
    for mask, p in ((None, 0.0), (bits, 0.3)):
        assert torch.autograd.gradcheck(
            lambda *a, mask=mask, p=p: _FeedForward.apply(*a, mask, p), (x, W1a, W2, b2))


def test_eval_cache_follows_parameter_changes_and_is_not_pickled():
    reference, new = _pair(5, 12, 4, 1)
    X = _series(4, 5, 12)
    reference.eval(), new.eval()
    with torch.no_grad():
        new(X)
        assert "_fold_cache" in new.__dict__
        for module in (reference, new):
            module.temporal[1].weight.mul_(1.5)  # in place, as an optimizer step
            module.spatial[1].running_var.add_(0.5)
        _assert_close(new(X), reference(X), 1e-5, "after in-place changes")
        other = ReferenceConvTranModule(5, 12, 3, emb_size=4, dim_ff=32).eval()
        new.load_state_dict(other.state_dict())
        _assert_close(new(X), other(X), 1e-5, "after load_state_dict")
        double = new.double()(X.double())
        _assert_close(double, other.double()(X.double()), 1e-10, "after .double()")
    copied = pickle.loads(pickle.dumps(new))
    assert "_fold_cache" not in copied.__dict__ and "_fold_cache" not in copy.deepcopy(
        new).__dict__
    assert list(copied.state_dict()) == list(reference.state_dict())


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # torch.jit.trace
def test_tracing_sees_the_layers():
    reference, new = _pair(21, 40, 8, 1)
    new.eval()
    X = _series(3, 21, 40)
    with torch.no_grad():
        traced = torch.jit.trace(new, X[:1])
        _assert_close(traced(X), reference.eval()(X), 1e-5, "traced")
    assert "conv" in str(traced.inlined_graph).lower()


def test_two_threads_share_bigger_chunks_and_compute_the_same():
    reference, new = _pair(21, 40, 8, 1, dropout=0.0)
    exact, _ = _pair(21, 40, 8, 1, dtype=torch.float64, dropout=0.0)
    X = _series(40, 21, 40)  # chunks of 32 samples: one full, one partial
    with torch_threads(2):
        expected, expected_grads, _ = _train_step(reference, X)
        out, grads, _ = _train_step(new, X)
    _, exact_grads, _ = _train_step(exact, X.double())
    _assert_close(out, expected, 1e-5, "train output, 2 threads")
    for name, grad in expected_grads.items():
        error, reference_error = (_error(g, exact_grads[name]) for g in (grads[name], grad))
        assert error <= reference_error + 1e-5, (name, error, reference_error)
