"""Devices: ``device="auto"`` everywhere, CUDA end to end where a GPU exists (skipped
elsewhere), mixed precision, and models saved for a GPU loading on a CPU."""

import io
import json
import zipfile

import numpy as np
import pytest
import torch

import skcontact
from skcontact import ContactClassifier, ContactWindows, MajorityVote
from skcontact.classifiers.deep_learning import resolve_device
from skcontact.deployment import probability_module
from synthetic_contacts import make_contacts
from tiny_models import tiny_gru

needs_cuda = pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA GPU")


def pipeline(**net_params):
    return ContactClassifier(windows=ContactWindows(offset_ms=15, step=8),
                             estimator=tiny_gru(max_epochs=2, **net_params),
                             vote=MajorityVote(n_predictions=4), random_state=0)


def test_auto_resolves_per_machine_and_stays_auto_as_a_parameter():
    X, y, groups = make_contacts(n_recordings=6)
    clf = pipeline(device="auto").fit(X, y, groups=groups)
    expected = "cuda" if torch.cuda.is_available() else "cpu"
    assert resolve_device("auto") == expected
    assert next(clf.estimator_.module_.parameters()).device.type == expected
    assert clf.estimator_.device == "auto" and clf.get_params()["estimator__device"] == "auto"
    assert clf.predict(X).shape == (len(X),)


def test_mixed_precision_is_a_boolean_and_a_no_op_on_the_cpu():
    X, y, groups = make_contacts(n_recordings=6)
    with pytest.raises(ValueError, match="mixed_precision must be True or False"):
        pipeline(mixed_precision="yes").fit(X, y, groups=groups)
    if not torch.cuda.is_available():
        plain = pipeline().fit(X, y, groups=groups).predict_proba(X)
        mixed = pipeline(mixed_precision=True).fit(X, y, groups=groups).predict_proba(X)
        assert np.array_equal(plain, mixed)


def test_a_model_saved_for_a_gpu_loads_on_a_cpu_with_a_warning(tmp_path, monkeypatch):
    X, y, groups = make_contacts(n_recordings=6)
    clf = pipeline().fit(X, y, groups=groups)
    path = skcontact.save(clf, tmp_path / "model.skc")
    with zipfile.ZipFile(path) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    config = json.loads(members.pop("config.json"))
    # the fitted network's configuration (model format 3), as written on a GPU machine
    config["model"]["state"]["estimator_"]["estimator"]["params"]["device"] = "cuda"
    gpu_file = tmp_path / "gpu.skc"
    with zipfile.ZipFile(gpu_file, "w") as archive:
        archive.writestr("config.json", json.dumps(config))
        for name, data in members.items():  # the weights, as saved
            archive.writestr(name, data)
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    with pytest.warns(UserWarning, match="saved for device='cuda'.*loaded on the CPU"):
        loaded = skcontact.load(gpu_file)
    assert loaded.estimator_.device == "cpu"
    assert np.array_equal(loaded.predict_proba(X), clf.predict_proba(X))


@needs_cuda
@pytest.mark.parametrize("network", ["GRU", "LSTM", "ConvTran"])
def test_every_network_trains_on_cuda_and_exports_to_the_cpu(network):
    from skcontact import ConvTranClassifier, GRUClassifier, LSTMClassifier

    X, y, groups = make_contacts(n_recordings=6, n_channels=4)
    cls = {"GRU": GRUClassifier, "LSTM": LSTMClassifier, "ConvTran": ConvTranClassifier}
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=8),
        estimator=cls[network](max_epochs=2, verbose=0, device="cuda", mixed_precision=True),
        vote=MajorityVote(n_predictions=4), random_state=0).fit(X, y, groups=groups)
    assert next(clf.estimator_.module_.parameters()).is_cuda
    windows = clf.decision_windows(X).reshape(-1, 4, 40)[:8].astype(np.float32)
    module = probability_module(clf)  # the exported module runs on the CPU
    assert next(module.parameters()).device.type == "cpu"
    with torch.no_grad():
        cpu = module(torch.from_numpy(windows)).numpy()
    np.testing.assert_allclose(cpu, clf.window_proba(windows), atol=2e-2)  # bfloat16 on GPU
    buffer = io.BytesIO()
    torch.save(module.state_dict(), buffer)
    assert buffer.tell() > 0
