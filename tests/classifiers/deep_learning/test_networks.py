"""The skorch networks: architectures, parameter counts, labels, reproducibility, errors."""

import warnings

import numpy as np
import pytest
import torch
from sklearn.base import clone

from skcontact import ConvTranClassifier, GRUClassifier, LSTMClassifier
from skcontact.architectures import ConvTranModule, GRUModule, LSTMModule, tape_encoding
from skcontact.presets import PAPER_CONVTRAN_TRAINING

NETWORKS = [GRUClassifier, LSTMClassifier, ConvTranClassifier]


def n_parameters(module):
    return sum(p.numel() for p in module.parameters())


def toy_windows(n=60, n_channels=21, n_timepoints=40, n_classes=3, seed=0):
    rng = np.random.default_rng(seed)
    y = np.arange(n) % n_classes
    X = rng.normal(size=(n, n_channels, n_timepoints)).astype(np.float32)
    X[:, 0, :] += 2.0 * y[:, None]  # class shows in channel 0
    return X, y


def quick(cls, **params):
    settings = {"max_epochs": 2, "verbose": 0, "random_state": 0}
    if cls is ConvTranClassifier:
        settings.update(lr=1e-2, batch_size=32)
    settings.update(params)
    return cls(**settings)


@pytest.mark.parametrize(
    ("cls", "expected"),
    [(ConvTranClassifier, 10_458), (GRUClassifier, 27_363), (LSTMClassifier, 32_595)],
)
def test_paper_parameter_counts_on_21_channels_40_steps_3_classes(cls, expected):
    X, y = toy_windows()
    net = quick(cls, max_epochs=1).fit(X, y)
    assert n_parameters(net.module_) == expected


def test_module_defaults_are_the_papers_best_models():
    gru = GRUModule(21, 3)
    assert (gru.rnn.num_layers, gru.rnn.hidden_size, gru.rnn.dropout) == (3, 40, 0.4)
    lstm = LSTMModule(21, 3)
    assert (lstm.rnn.num_layers, lstm.rnn.hidden_size, lstm.rnn.dropout) == (2, 48, 0.4)
    assert LSTMModule(21, 3, num_layers=1).rnn.dropout == 0.0  # dropout between layers only
    net = ConvTranClassifier()
    assert net.lr == 3e-3 and net.batch_size == 256 and net.gradient_clip == 4.0
    paper = ConvTranClassifier(**PAPER_CONVTRAN_TRAINING)
    assert (paper.lr, paper.batch_size) == (1e-4, 512)  # the paper's, one argument away
    assert net.optimizer is torch.optim.RAdam
    assert net.optimizer__weight_decay == 0.2 and net.optimizer__decoupled_weight_decay
    assert GRUClassifier().optimizer is torch.optim.AdamW and GRUClassifier().lr == 0.01


def test_rnn_head_reads_the_last_time_step_only():
    torch.manual_seed(0)
    module = GRUModule(2, 3, hidden_size=4, num_layers=1, dropout=0.0).eval()
    x = torch.randn(1, 2, 10)
    output, _ = module.rnn(x.transpose(1, 2))
    assert torch.allclose(module(x), module.head(output[:, -1]))


def test_tape_frequencies_scale_with_embedding_over_length():
    enc = tape_encoding(n_timepoints=40, emb_size=8)
    assert enc.shape == (40, 8)
    k = np.arange(4)
    omega = 10000.0 ** (-2 * k / 8) * 8 / 40
    pos = 7
    assert np.allclose(enc[pos, 0::2].numpy(), np.sin(pos * omega), atol=1e-6)
    assert np.allclose(enc[pos, 1::2].numpy(), np.cos(pos * omega), atol=1e-6)


def test_erpe_bias_is_added_after_softmax_indexed_by_relative_position():
    torch.manual_seed(0)
    module = ConvTranModule(3, 5, 2, emb_size=4, num_heads=2, dropout=0.0).eval()
    attention = module.attention
    with torch.no_grad():
        attention.relative_bias.copy_(torch.arange(9 * 2, dtype=torch.float32).view(9, 2))
    x = torch.randn(1, 5, 4)
    q = attention.query(x).view(1, 5, 2, 2).transpose(1, 2)
    k = attention.key(x).view(1, 5, 2, 2).transpose(1, 2)
    v = attention.value(x).view(1, 5, 2, 2).transpose(1, 2)
    weights = torch.softmax(q @ k.transpose(-2, -1) * 4**-0.5, dim=-1)
    i, j = np.meshgrid(np.arange(5), np.arange(5), indexing="ij")
    bias = attention.relative_bias[torch.as_tensor(i - j + 4)].permute(2, 0, 1)
    expected = attention.norm(((weights + bias) @ v).transpose(1, 2).reshape(1, 5, 4))
    assert torch.allclose(attention(x), expected, atol=1e-5)


@pytest.mark.parametrize("cls", NETWORKS)
def test_string_labels_round_trip_and_proba_columns(cls):
    X, y = toy_windows()
    labels = np.array(["aluminium", "human", "pvc"])[y]
    net = quick(cls).fit(X, labels)
    assert net.classes_.tolist() == ["aluminium", "human", "pvc"]
    assert set(net.predict(X)) <= set(labels)
    proba = net.predict_proba(X)
    assert proba.shape == (len(X), 3) and np.allclose(proba.sum(axis=1), 1, atol=1e-5)
    assert np.array_equal(net.predict(X), net.classes_[proba.argmax(axis=1)])


@pytest.mark.parametrize("cls", NETWORKS)
def test_module_hyperparameters_are_tunable_params(cls):
    net = cls()
    params = net.get_params()
    module_keys = {k for k in params if k.startswith("module__")}
    expected = (
        {"module__emb_size", "module__num_heads", "module__dim_ff", "module__dropout"}
        if cls is ConvTranClassifier
        else {"module__hidden_size", "module__num_layers", "module__dropout"}
    )
    assert expected <= module_keys
    assert "random_state" in params and "patience" in params
    assert not any(k.startswith("_") for k in params)
    cloned = clone(net)
    assert cloned.get_params(deep=False).keys() == net.get_params(deep=False).keys()


def test_set_params_changes_the_module():
    X, y = toy_windows()
    net = quick(GRUClassifier).set_params(module__hidden_size=7, module__num_layers=1)
    net.fit(X, y)
    assert net.module_.rnn.hidden_size == 7 and net.module_.rnn.num_layers == 1
    net = quick(ConvTranClassifier).set_params(module__emb_size=4, module__num_heads=2)
    net.fit(X, y)
    assert net.module_.attention.num_heads == 2


@pytest.mark.parametrize("cls", NETWORKS)
def test_same_seed_same_predictions_other_seed_other_weights(cls):
    X, y = toy_windows()
    a = quick(cls, random_state=3).fit(X, y).predict_proba(X)
    b = quick(cls, random_state=3).fit(X, y).predict_proba(X)
    c = quick(cls, random_state=4).fit(X, y).predict_proba(X)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_seeding_does_not_touch_the_callers_random_streams():
    X, y = toy_windows()
    np.random.seed(123)  # noqa: NPY002 - the global streams are what is tested
    torch.manual_seed(123)
    quick(GRUClassifier).fit(X, y)
    after_numpy, after_torch = np.random.rand(), torch.rand(1).item()  # noqa: NPY002
    np.random.seed(123)  # noqa: NPY002
    torch.manual_seed(123)
    assert np.random.rand() == after_numpy and torch.rand(1).item() == after_torch  # noqa: NPY002


def test_early_stopping_restores_the_best_epoch():
    X, y = toy_windows(n=90)
    net = quick(LSTMClassifier, max_epochs=60, patience=3, lr=0.05).fit(X, y)
    losses = net.history[:, "valid_loss"]
    assert len(losses) < 60  # stopped early
    best = int(np.argmin(losses))
    assert len(losses) - 1 - best == 3  # stopped after `patience` epochs without improvement
    assert "early_stopping" in dict(net.callbacks_)
    no_stop = quick(LSTMClassifier, max_epochs=4, patience=None).fit(X, y)
    assert len(no_stop.history) == 4 and "early_stopping" not in dict(no_stop.callbacks_)


def test_validation_accuracy_uses_encoded_labels():
    X, y = toy_windows(n=90)
    labels = np.array(["a", "b", "c"])[y]
    net = quick(LSTMClassifier, max_epochs=15, lr=0.05).fit(X, labels)
    assert net.history[-1, "valid_acc"] > 0.5


def test_gradient_clipping_callback_for_convtran():
    X, y = toy_windows()
    net = quick(ConvTranClassifier).fit(X, y)
    assert dict(net.callbacks_)["gradient_clip"].gradient_clip_value == 4.0


def test_warm_start_and_partial_fit_continue_training():
    X, y = toy_windows()
    net = quick(GRUClassifier, warm_start=True).fit(X, y)
    net.fit(X, y)
    assert len(net.history) == 4
    net.partial_fit(X, y)
    assert len(net.history) == 6
    with pytest.raises(ValueError, match=r"labels \[7\] not among the classes"):
        net.partial_fit(X, np.full(len(X), 7))


def test_two_dimensional_input_is_read_as_univariate():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(40, 30))
    y = (X.mean(axis=1) > 0).astype(int)
    net = quick(LSTMClassifier).fit(X, y)
    assert net.input_shape_ == (1, 30) and net.n_features_in_ == 30
    assert net.predict(X).shape == (40,)


def test_float64_input_is_accepted():
    X, y = toy_windows()
    net = quick(GRUClassifier).fit(X.astype(np.float64), y)
    assert net.predict(np.asfortranarray(X.astype(np.float64))).shape == (len(X),)


def test_input_errors():
    X, y = toy_windows()
    net = quick(GRUClassifier).fit(X, y)
    with pytest.raises(ValueError, match="X has 20 features, but GRUClassifier is expecting 21"):
        net.predict(X[:, :20])
    with pytest.raises(ValueError, match=r"fitted on \(21, 40\)"):
        net.predict(X[:, :, :30])
    bad = X.copy()
    bad[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        quick(GRUClassifier).fit(bad, y)
    with pytest.raises(ValueError, match="only 1 class"):
        quick(GRUClassifier).fit(X, np.zeros(len(X)))
    with pytest.raises(ValueError, match="holds 60 samples but y holds 59"):
        quick(GRUClassifier).fit(X, y[:-1])
    with pytest.raises(TypeError, match="sample_weight"):
        quick(GRUClassifier).fit(X, y, sample_weight=np.ones(len(X)))


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"module__emb_size": 7}, "module__emb_size must be an even integer"),
        ({"module__num_heads": 3}, "module__num_heads=3 must be >= 1 and divide"),
        ({"module__dropout": 1.0}, r"module__dropout must be in \[0, 1\)"),
    ],
)
def test_convtran_bad_module_params(params, message):
    X, y = toy_windows()
    with pytest.raises(ValueError, match=message):
        quick(ConvTranClassifier, **params).fit(X, y)


def test_cpu_default_and_device_parameter():
    assert GRUClassifier().device == "cpu"
    X, y = toy_windows()
    net = quick(GRUClassifier, device="cpu").fit(X, y)
    assert next(net.module_.parameters()).device.type == "cpu"


def test_the_epoch_table_is_plain_text_off_a_terminal(capsys, monkeypatch):
    X, y = toy_windows()
    quick(GRUClassifier, verbose=1).fit(X, y)
    plain = capsys.readouterr().out
    assert "train_loss" in plain and "\x1b[" not in plain  # captured: not a terminal
    monkeypatch.setattr("skcontact.classifiers.deep_learning._callbacks._is_terminal", lambda: True)
    quick(GRUClassifier, verbose=1).fit(X, y)
    assert "\x1b[" in capsys.readouterr().out  # a terminal keeps skorch's colours


def test_early_stopping_ends_training_normally_and_says_so():
    X, y = toy_windows()
    net = quick(GRUClassifier, max_epochs=50, patience=1, lr=1e-6).fit(X, y)
    assert net.stopped_early_ and not net.interrupted_ and len(net.history) < 50


@pytest.mark.parametrize("cls", NETWORKS)
def test_set_params_of_get_params_round_trips_with_the_callbacks_in_use(cls):
    net = quick(cls)
    params = net.get_params()
    net.set_params(**params)
    again = net.get_params()
    assert again.keys() == params.keys()
    assert all(again[name] is params[name] for name in params if name.startswith("callbacks__")
               and "__" not in name[len("callbacks__"):])
    net.set_params(callbacks__print_log__floatfmt=".2f")
    assert net.get_params()["callbacks__print_log__floatfmt"] == ".2f"  # skorch alone: .4f
    X, y = toy_windows()
    net.fit(X, y)
    assert net.get_params()["callbacks__print_log__floatfmt"] == ".2f"
    assert dict(net.callbacks_)["print_log"].floatfmt == ".2f"


#: How far a window's probabilities may move with the windows that share its batch: BLAS
#: kernels (and ConvTran's chunks of samples) sum in an order that depends on the matrix
#: sizes and the CPU's instruction set; measured <= 1.8e-7 for every network (default,
#: AVX2 and AVX-512 kernels, 1 and 2 threads).
BATCH_ROUNDING_BOUND = 1e-5


@pytest.mark.parametrize("cls", NETWORKS)
def test_probabilities_do_not_depend_on_batch_companions_beyond_rounding(cls):
    X, y = toy_windows(n=70, n_channels=3, n_timepoints=9)  # > one ConvTran chunk (16)
    net = quick(cls, batch_size=64, max_epochs=4).fit(X, y)
    reference = net.predict_proba(X)
    order = np.random.default_rng(0).permutation(len(X))
    views = {
        "permuted": net.predict_proba(X[order])[np.argsort(order)],
        "one by one": np.concatenate([net.predict_proba(X[i : i + 1]) for i in range(len(X))]),
        "batches of 7": net.set_params(batch_size=7).predict_proba(X),
    }
    top2 = np.sort(reference, axis=1)[:, -2:]
    clear = top2[:, 1] - top2[:, 0] > 2 * BATCH_ROUNDING_BOUND
    for name, proba in views.items():
        assert np.abs(proba - reference).max() <= BATCH_ROUNDING_BOUND, name
        assert np.array_equal(proba[clear].argmax(1), reference[clear].argmax(1)), name


@pytest.mark.parametrize("cls", NETWORKS)
def test_chunked_inference_equals_skorchs_batched_evaluation(cls, monkeypatch):
    # predict_proba runs PREDICT_CHUNK windows per pass under inference_mode: skorch's
    # batch-by-batch evaluation to float32 rounding, the same decisions where clear
    from skorch import NeuralNetClassifier

    X, y = toy_windows(n=70, n_channels=3, n_timepoints=9)
    net = quick(cls, batch_size=16, max_epochs=3).fit(X, y)
    skorchs = NeuralNetClassifier.predict_proba(net, X.astype(np.float32))
    monkeypatch.setattr("skcontact.classifiers.deep_learning._base.PREDICT_CHUNK", 32)
    chunked = net.predict_proba(X)  # three chunks: 32, 32, 6
    assert chunked.shape == skorchs.shape == (70, len(net.classes_))
    assert np.abs(chunked - skorchs).max() <= BATCH_ROUNDING_BOUND
    top2 = np.sort(skorchs, axis=1)[:, -2:]
    clear = top2[:, 1] - top2[:, 0] > 2 * BATCH_ROUNDING_BOUND
    assert clear.mean() > 0.5
    assert np.array_equal(chunked[clear].argmax(1), skorchs[clear].argmax(1))
    assert np.array_equal(net.predict(X), net.classes_[chunked.argmax(1)])


def test_a_fit_of_few_steps_per_epoch_warns_and_names_a_batch_size():
    X = np.random.default_rng(0).normal(size=(100, 2, 8)).astype("float32")
    y = np.arange(100) % 2
    small = {"module__hidden_size": 4, "max_epochs": 1, "verbose": 0}
    with pytest.warns(UserWarning, match=r"100 training samples with batch_size=128 make 1 "
                                         r"optimizer step.*at most 25 \(e\.g\. 25\)"):
        GRUClassifier(**small).fit(X, y)
    for batch_size in (25, -1):  # four steps per epoch; the whole set, deliberately
        with warnings.catch_warnings():
            warnings.simplefilter("error", UserWarning)
            GRUClassifier(**small, batch_size=batch_size).fit(X, y)
