"""Export: TorchScript and ONNX models agree with torch (max |Δprob| <= 1e-5); backends."""

import numpy as np
import pytest
import torch

from skcontact import (
    ContactClassifier,
    ContactWindows,
    ConvTranClassifier,
    GRUClassifier,
    LSTMClassifier,
)
from skcontact.choices import BACKENDS
from skcontact.deployment import (
    EstimatorBackend,
    TorchBackend,
    TorchScriptBackend,
    export_onnx,
    export_torchscript,
    make_backend,
    probability_module,
)
from skcontact.utils import torch_threads

TOLERANCE = 1e-5

# the paper's best configurations, trained one epoch on random windows (weights only need
# to be non-trivial for the parity checks)
QUICK = {"max_epochs": 1, "train_split": None, "batch_size": 32, "verbose": 0,
         "random_state": 0}
NETWORKS = {
    "lstm": lambda: LSTMClassifier(**QUICK),
    "gru": lambda: GRUClassifier(**QUICK),
    "convtran": lambda: ConvTranClassifier(lr=1e-2, **QUICK),
}


@pytest.fixture(scope="module")
def windows():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(30, 21, 40)).astype(np.float32)
    X[:10, 0] += 2.0
    return X, np.repeat(["aluminium", "human", "pvc"], 10)


@pytest.fixture(scope="module", params=sorted(NETWORKS))
def net(request, windows):
    return NETWORKS[request.param]().fit(*windows)


@pytest.fixture(scope="module")
def contact_classifier(windows):
    """The paper's ContactClassifier (ConvTran), fitted on segments built from windows."""
    X, y = windows
    segments = np.concatenate([X, X[:, :, :20], X], axis=2)  # 100 samples, onset at 40
    return ContactClassifier(windows=ContactWindows(mode="fixed"),
                             estimator=ConvTranClassifier(lr=1e-2, **QUICK),
                             validation_fraction=None, random_state=0).fit(segments, y)


def reference(net, X):
    return net.predict_proba(X)


def test_probability_module_is_predict_proba(net, windows):
    X = windows[0][:7]
    with torch.no_grad():
        proba = probability_module(net)(torch.from_numpy(X)).numpy()
    assert np.abs(proba - reference(net, X)).max() <= TOLERANCE
    assert probability_module(net).module is not net.module_  # a copy: training goes on


@pytest.mark.filterwarnings("ignore:`torch.jit:DeprecationWarning")
def test_torchscript_parity_and_round_trip(net, windows, tmp_path):
    X = windows[0]
    path = tmp_path / "model.pt"
    scripted = export_torchscript(net, path)
    loaded = torch.jit.load(str(path))
    with torch.no_grad():
        for batch in (X[:1], X[:9]):
            for module in (scripted, loaded):
                proba = module(torch.from_numpy(batch)).numpy()
                assert np.abs(proba - reference(net, batch)).max() <= TOLERANCE
    plain = export_torchscript(net, optimize=False)
    with torch.no_grad():
        assert np.abs(plain(torch.from_numpy(X[:3])).numpy() - reference(net, X[:3])).max() \
            <= TOLERANCE


def test_onnx_parity_legacy_exporter(net, windows, tmp_path):
    ort = pytest.importorskip("onnxruntime")
    onnx = pytest.importorskip("onnx")
    from skcontact.deployment import OnnxRuntimeBackend

    X = windows[0]
    path = tmp_path / "model.onnx"
    data = export_onnx(net, path, dynamo=False)
    onnx.checker.check_model(onnx.load_from_string(data))
    assert path.read_bytes() == data
    session = ort.InferenceSession(data, providers=["CPUExecutionProvider"])
    for batch in (X[:1], X[:9]):
        proba = session.run(None, {"x": batch})[0]
        assert np.abs(proba - reference(net, batch)).max() <= TOLERANCE
    from_file = OnnxRuntimeBackend(path)
    assert np.abs(from_file(X[:4]) - reference(net, X[:4])).max() <= TOLERANCE


def test_backends_by_name(contact_classifier, windows):
    batch = windows[0][:9]
    expected = contact_classifier.window_proba(batch)
    for name in BACKENDS:
        if name == "onnxruntime":  # the default dynamo exporter (seconds per model)
            pytest.importorskip("onnxruntime")
            pytest.importorskip("onnxscript")
        backend = make_backend(name, contact_classifier, n_threads=None)
        one_window = getattr(backend, "name", None) == "onnxruntime"  # exported for batch 1
        for x in (batch[:1],) if one_window else (batch[:1], batch):
            assert np.abs(backend(x) - expected[: len(x)]).max() <= TOLERANCE, name
    assert isinstance(make_backend("torch", contact_classifier, None), TorchBackend)
    assert isinstance(make_backend("torchscript", contact_classifier, None),
                      TorchScriptBackend)
    assert isinstance(make_backend("estimator", contact_classifier), EstimatorBackend)


def test_one_thread_during_each_call_by_default_and_restored_after():
    net = LSTMClassifier(**QUICK).fit(np.zeros((8, 2, 5), np.float32), np.arange(8) % 2)
    backend = TorchBackend(net)
    seen = []
    backend.module.register_forward_pre_hook(lambda *_: seen.append(torch.get_num_threads()))
    with torch_threads(2):
        backend(np.zeros((1, 2, 5), np.float32))
        assert torch.get_num_threads() == 2  # the caller's setting, restored
    assert seen == [1]


def test_the_estimator_backend_runs_on_the_threads_it_is_given(contact_classifier, windows):
    seen = []
    net = contact_classifier.estimator_
    hook = net.module_.register_forward_pre_hook(
        lambda *_: seen.append(torch.get_num_threads()))
    try:
        with torch_threads(2):
            make_backend("estimator", contact_classifier)(windows[0][:1])  # n_threads=1
            assert torch.get_num_threads() == 2
            EstimatorBackend(contact_classifier)(windows[0][:1])  # None: the caller's
    finally:
        hook.remove()
    assert seen == [1, 2]


def test_errors_name_the_problem():
    from sklearn.exceptions import NotFittedError

    with pytest.raises(TypeError, match="export_onnx cannot export object: object has no "
                                        "deployment spec"):
        export_onnx(object())
    with pytest.raises(NotFittedError):
        export_torchscript(LSTMClassifier())
    with pytest.raises(ValueError, match="backend must be one of"):
        make_backend("tensorrt", None)
    with pytest.raises(TypeError, match="LSTMClassifier has no deployment spec"):
        EstimatorBackend(LSTMClassifier())
    with pytest.raises(ValueError, match="n_threads must be >= 1"):
        TorchBackend(LSTMClassifier(), n_threads=0)


def test_fixed_batch_export_is_the_same_model_and_refuses_other_batches(net, windows):
    X = windows[0]
    ort = pytest.importorskip("onnxruntime")
    fixed = export_onnx(net, dynamo=False, batch_size=1)
    session = ort.InferenceSession(fixed, providers=["CPUExecutionProvider"])
    assert np.abs(session.run(None, {"x": X[:1]})[0] - reference(net, X[:1])).max() <= TOLERANCE
    with pytest.raises(Exception, match="(?i)dim|shape"):
        session.run(None, {"x": X[:2]})
    with pytest.raises(ValueError, match="batch_size"):
        export_onnx(net, dynamo=False, batch_size=0)
