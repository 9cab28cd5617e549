"""The deployment contract: every recommended configuration kind saves, streams
and exports, on real built-in contacts, with the offline decisions.

Each configuration is fitted once (module scope) on the contacts of a few training
recordings, with small kernels / members / epochs: the checks compare the deployed model
with the estimator it came from, so accuracy does not matter. Probabilities of the
exported modules agree with the estimator's within ``TOLERANCE``; decisions are compared
exactly (the models' float32 paths are the estimator's own)."""

import warnings

import numpy as np
import pytest
import torch
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.exceptions import NotFittedError
from sklearn.pipeline import make_pipeline
from sklearn.utils.validation import check_is_fitted

import skcontact
from skcontact import GRUClassifier
from skcontact.classifiers.convolution_based import HydraClassifier, MultiRocketClassifier
from skcontact.deployment import (
    StreamingClassifier,
    deployment_spec,
    export_onnx,
    export_torchscript,
    make_backend,
    mean_spec,
)
from skcontact.presets import decide_at, with_option
from skcontact.training import ChannelScaler

TOLERANCE = 1e-5
BACKENDS = ("auto", "torch", "torchscript", "onnxruntime", "estimator")


@pytest.fixture(scope="module")
def contacts():
    """(training X, y, groups) of 4 recordings per class, 6 test contacts (2 per class)."""
    from skcontact.datasets import load_panda_contacts

    train = load_panda_contacts("train").sample_recordings(4, random_state=0)
    test = load_panda_contacts("test")
    keep = np.concatenate([np.flatnonzero(test.y == label)[:2] for label in np.unique(test.y)])
    return train.X, train.y, train.groups, test.X[keep]


def hydra(**params):
    return HydraClassifier(n_groups=8, random_state=0, **params)


#: The recommended configuration kinds of the deployable recommendations (small), a
#: ChannelScaler pipeline and a network.
CONFIGURATIONS = {
    "prefix Hydra": lambda: decide_at(100, hydra(), prefix=True, random_state=0),
    "sliding Hydra": lambda: decide_at(150, hydra(), span_ms=15, random_state=0),
    "augmented MultiRocket": lambda: with_option(
        decide_at(50, MultiRocketClassifier(n_kernels=84, random_state=0), prefix=True,
                  random_state=0), "augmented", random_state=0),
    "seed ensemble": lambda: with_option(
        decide_at(75, hydra(), prefix=True, random_state=0), "seed ensemble",
        random_state=0, n_members=3),
    "ChannelScaler pipeline": lambda: make_pipeline(
        ChannelScaler(), decide_at(100, hydra(), prefix=True, random_state=0)),
    "GRU": lambda: decide_at(100, GRUClassifier(module__hidden_size=6, max_epochs=2,
                                                 verbose=0), span_ms=10, random_state=0),
}


@pytest.fixture(scope="module", params=sorted(CONFIGURATIONS))
def fitted(request, contacts):
    X, y, groups, _ = contacts
    model = CONFIGURATIONS[request.param]()
    fit_params = ({"contactclassifier__groups": groups} if hasattr(model, "steps")
                  else {"groups": groups})
    return request.param, model.fit(X, y, **fit_params)


def test_streamed_decisions_are_predict_for_every_backend(fitted, contacts):
    name, model = fitted
    X = contacts[3]
    expected = model.predict(X).tolist()
    for backend in BACKENDS:
        with warnings.catch_warnings():
            warnings.simplefilter("error", UserWarning)  # each has a window module
            stream = StreamingClassifier(model, backend=backend)
        decisions = stream.replay_contacts(X)
        assert [d.label for d in decisions] == expected, (name, backend)
    assert stream.backend.name == "estimator"
    auto = StreamingClassifier(model).backend
    assert auto.name == "onnxruntime"  # onnxruntime is installed in the test environment


def test_exported_probabilities_are_the_estimators(fitted, contacts, tmp_path):
    ort = pytest.importorskip("onnxruntime")
    name, model = fitted
    spec = deployment_spec(model)
    windows = spec.schedule.cut(spec.check_segments(contacts[3]))
    windows = np.ascontiguousarray(windows.reshape(-1, *windows.shape[2:]), dtype=np.float32)
    expected = spec.window_proba(windows)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # TorchScript, torch 2.13
        scripted = export_torchscript(model, tmp_path / "m.pt")
        with torch.no_grad():
            for module in (scripted, torch.jit.load(str(tmp_path / "m.pt"))):
                proba = module(torch.from_numpy(windows)).numpy()
                np.testing.assert_allclose(proba, expected, atol=TOLERANCE, err_msg=name)
    session = ort.InferenceSession(export_onnx(model, dynamo=False),
                                   providers=["CPUExecutionProvider"])
    np.testing.assert_allclose(session.run(None, {"x": windows})[0], expected,
                               atol=TOLERANCE, err_msg=name)


def test_save_load_gives_identical_predictions_and_replays(fitted, contacts, tmp_path):
    from skcontact.cli import main

    name, model = fitted
    X = contacts[3]
    path = skcontact.save(model, tmp_path / "model.skc")
    loaded = skcontact.load(path)
    assert type(loaded) is type(model)
    assert np.array_equal(loaded.predict(X), model.predict(X)), name
    if hasattr(model, "predict_proba"):
        np.testing.assert_array_equal(loaded.predict_proba(X), model.predict_proba(X))
    assert main(["replay", "test", "--model", str(path), "--quick", "--quiet"]) == 0


def test_a_fitted_wrapper_counts_as_fitted_and_an_unfitted_one_is_refused(contacts,
                                                                          tmp_path):
    import joblib

    X, y, groups, X_test = contacts
    ensemble = CONFIGURATIONS["seed ensemble"]()
    with pytest.raises(NotFittedError):
        StreamingClassifier(ensemble)
    with pytest.raises(NotFittedError):
        skcontact.save(ensemble, tmp_path / "m.skc")
    ensemble.set_params(n_members=2).fit(X, y, groups=groups)
    check_is_fitted(ensemble)
    assert StreamingClassifier(ensemble, backend="torch").n_predictions == 1
    joblib.dump(ensemble, tmp_path / "m.joblib")  # a trusted pickle loads too
    loaded = skcontact.load(tmp_path / "m.joblib", allow_pickle=True)
    assert np.array_equal(loaded.predict(X_test), ensemble.predict(X_test))


def test_without_a_window_module_streaming_falls_back_export_and_save_refuse(contacts,
                                                                             tmp_path):
    from sklearn.ensemble import RandomForestClassifier

    from skcontact.classifiers.feature_based import SummaryFeatures

    X, y, groups, X_test = contacts
    forest = make_pipeline(SummaryFeatures(), RandomForestClassifier(n_estimators=5,
                                                                     random_state=0))
    model = decide_at(100, forest, prefix=True, random_state=0).fit(X, y, groups=groups)
    with pytest.warns(UserWarning, match=r"ContactClassifier\(Pipeline\) streams with the "
                                         "estimator backend.*Pipeline has no inference_module"):
        stream = StreamingClassifier(model)
    assert [d.label for d in stream.replay_contacts(X_test)] == model.predict(X_test).tolist()
    with pytest.raises(TypeError, match="backend .torch. runs a window module.*has no "
                                        "inference_module"):
        make_backend("torch", model)
    with pytest.raises(TypeError, match="export_onnx cannot export ContactClassifier: the "
                                        "window estimator Pipeline has no inference_module"):
        export_onnx(model)
    with pytest.raises(TypeError, match="without pickle: estimator_ is a Pipeline, which has "
                                        "no fitted_state.*joblib"):
        skcontact.save(model, tmp_path / "m.skc")


def test_a_pipeline_step_without_a_module_is_named(contacts):
    from sklearn.preprocessing import FunctionTransformer

    X, y, groups, _ = contacts
    pipe = make_pipeline(FunctionTransformer(), CONFIGURATIONS["prefix Hydra"]())
    pipe.fit(X, y, contactclassifier__groups=groups)
    with pytest.raises(TypeError, match="step 'functiontransformer' \\(FunctionTransformer\\) "
                                        "has no inference_module"):
        deployment_spec(pipe)


def test_an_ensemble_of_members_with_early_rules_is_refused(contacts):
    X, y, groups, _ = contacts
    members = [CONFIGURATIONS["prefix Hydra"]().fit(X, y, groups=groups) for _ in range(2)]
    members[1].vote_.set_params(early_stop=True)
    with pytest.raises(ValueError, match="member 1 .* has early-decision rules"):
        mean_spec([deployment_spec(m) for m in members], "SeedEnsemble")


class CentroidWindows(ClassifierMixin, BaseEstimator):
    """A test double: a window classifier that joins the contract by its three methods
    only (softmax of minus the distance of the channel means to each class's)."""

    def fit(self, X, y):
        self.classes_, codes = np.unique(y, return_inverse=True)
        means = X.mean(axis=2)
        self.centroids_ = np.stack([means[codes == k].mean(0) for k in range(len(self.classes_))])
        self.input_shape_ = X.shape[1:]
        return self

    def predict_proba(self, X):
        with torch.no_grad():
            return self.inference_module()(torch.as_tensor(X, dtype=torch.float32)).numpy()

    def predict(self, X):
        return self.classes_[self.predict_proba(X).argmax(1)]

    def inference_module(self):
        return _Centroids(torch.as_tensor(self.centroids_, dtype=torch.float32)).eval()

    def fitted_state(self):
        return {"classes_": self.classes_.tolist()}, {"centroids_": self.centroids_}

    def restore_fitted_state(self, meta, arrays):
        self.classes_, self.centroids_ = np.asarray(meta["classes_"]), arrays["centroids_"]
        return self


class _Centroids(torch.nn.Module):
    def __init__(self, centroids):
        super().__init__()
        self.register_buffer("centroids", centroids)

    def forward(self, x):
        return torch.softmax(-torch.cdist(x.mean(2), self.centroids), dim=-1)


def test_a_new_window_classifier_joins_by_its_methods(contacts):
    X, y, groups, X_test = contacts
    model = decide_at(100, CentroidWindows(), span_ms=10, random_state=0).fit(X, y, groups)
    assert model.vote_.kind == "soft"
    expected = model.predict(X_test).tolist()
    for backend in ("auto", "torch", "onnxruntime"):
        stream = StreamingClassifier(model, backend=backend)
        assert [d.label for d in stream.replay_contacts(X_test)] == expected, backend
    meta, arrays = model.fitted_state()
    assert sorted(arrays) == ["estimator_/centroids_"]
    assert meta["estimator_"]["state"]["classes_"] == [0, 1, 2]


def test_deployment_asks_the_estimator_and_tests_no_estimator_type():
    """No ``isinstance`` of an estimator class (a scikit-learn Pipeline aside), no
    ``hasattr`` and no fitted attribute of an estimator read in skcontact.deployment: it
    asks the contract's methods (a window classifier's ``input_shape_``, the shape its
    ``inference_module`` takes, is part of the contract)."""
    import ast
    from pathlib import Path

    allowed = {"Pipeline", "bytes", "str", "dict", "int", "float", "KeyError", "Mapping",
               "PathLike"}
    fitted = {"estimator_", "module_", "members_", "classifier_", "vote_", "windows_",
              "decision_schedule_", "history_"}
    found = []
    for path in sorted((Path(skcontact.__file__).parent / "deployment").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and getattr(node.func, "id", None) == "isinstance"):
                kinds = node.args[1].elts if isinstance(node.args[1], ast.Tuple) else [
                    node.args[1]]
                found += [f"{path.name}: isinstance {ast.unparse(k)}" for k in kinds
                          if ast.unparse(k).rpartition(".")[2] not in allowed]
            elif isinstance(node, ast.Attribute) and node.attr in fitted:
                found.append(f"{path.name}: .{node.attr}")
            elif (isinstance(node, ast.Call) and getattr(node.func, "id", None) == "hasattr"):
                found.append(f"{path.name}: hasattr {ast.unparse(node.args[1])}")
    assert found == []
