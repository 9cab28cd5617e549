"""The convolution family's torch inference modules and pickle-free fitted states.

The modules compute the estimators' features in float32 with other summation orders, so
features are compared with stated tolerances and decisions only where the head's margin
is clear (MiniRocket / MultiRocket's counts of comparisons flip where a value sits at a
bias: a stated small fraction of features may differ by one comparison step).
"""

import importlib.util
import io
import json
import warnings

import numpy as np
import pytest
import torch
from sklearn.base import clone
from sklearn.linear_model import LogisticRegression, RidgeClassifier
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler

from skcontact.classifiers.convolution_based import (
    FeatureHeadClassifier,
    HydraClassifier,
    load_head,
    signed_sqrt,
)
from synthetic_contacts import make_contacts

HAS_SKTIME = importlib.util.find_spec("sktime") is not None
#: Decisions are compared where the head's margin exceeds this (float32 vs float64 heads).
MARGIN = 1e-3


def _proba_head():
    return make_pipeline(StandardScaler(), LogisticRegression(max_iter=300))


def _estimators():
    cases = {
        "Hydra": lambda: HydraClassifier(n_kernels=4, n_groups=8, random_state=0),
        "Hydra-logistic": lambda: HydraClassifier(
            n_kernels=4, n_groups=8, head=make_pipeline(
                FunctionTransformer(signed_sqrt), StandardScaler(),
                LogisticRegression(max_iter=300)),
            random_state=1),
        "Hydra-ridge": lambda: HydraClassifier(n_kernels=4, n_groups=4,
                                               head=RidgeClassifier(), random_state=2),
    }
    if HAS_SKTIME:
        from skcontact.classifiers.convolution_based import (
            MiniRocketClassifier,
            MultiRocketClassifier,
        )

        cases.update({
            "MiniRocket": lambda: MiniRocketClassifier(n_kernels=168, random_state=0),
            "MiniRocket-logistic": lambda: MiniRocketClassifier(
                n_kernels=84, head=_proba_head(), random_state=1),
            "MultiRocket": lambda: MultiRocketClassifier(n_kernels=84, random_state=0),
            "MultiRocket-logistic": lambda: MultiRocketClassifier(
                n_kernels=84, head=_proba_head(), random_state=2),
        })
    return cases


ESTIMATORS = _estimators()


@pytest.fixture(scope="module")
def contacts():
    X, y, _ = make_contacts(n_recordings=12, per_recording=3, n_channels=4, n_timepoints=40)
    return X[::2], y[::2], X[1::2], y[1::2]


@pytest.fixture(scope="module", params=sorted(ESTIMATORS))
def fitted(request, contacts):
    X, y, _, _ = contacts
    return request.param, ESTIMATORS[request.param]().fit(X, y)


def _binary(contacts):
    X, y, X_test, y_test = contacts
    keep, keep_test = y != "pvc", y_test != "pvc"
    return X[keep], y[keep], X_test[keep_test], y_test[keep_test]


def _clear_margin(estimator, X) -> np.ndarray:
    """Rows whose head decision is clear by :data:`MARGIN`."""
    decision = np.atleast_2d(estimator.head_.decision_function(estimator.features(X)))
    if decision.shape[0] != len(X):
        decision = decision.T
    if decision.shape[1] == 1:
        return np.abs(decision[:, 0]) > MARGIN
    top = np.sort(decision, axis=1)
    return top[:, -1] - top[:, -2] > MARGIN


def _module_output(estimator, X) -> np.ndarray:
    with torch.inference_mode():
        return estimator.inference_module()(torch.from_numpy(X)).numpy()


def test_module_gives_predicts_decision_or_the_heads_probabilities(fitted, contacts):
    _, estimator = fitted
    X_test = contacts[2]
    out = _module_output(estimator, X_test)
    assert out.dtype == np.float32 and out.shape == (len(X_test), len(estimator.classes_))
    clear = _clear_margin(estimator, X_test)
    assert clear.mean() > 0.9
    decided = estimator.classes_[out.argmax(1)]
    np.testing.assert_array_equal(decided[clear], estimator.predict(X_test)[clear])
    if hasattr(estimator, "predict_proba"):
        np.testing.assert_allclose(out, estimator.predict_proba(X_test), atol=1e-4)
    else:
        assert set(np.unique(out)) <= {0.0, 1.0} and np.all(out.sum(1) == 1)


def test_two_class_heads_decide_as_predict(contacts):
    X, y, X_test, _ = _binary(contacts)
    for head in (None, _proba_head()):
        estimator = HydraClassifier(n_kernels=4, n_groups=4, head=head, random_state=0)
        estimator.fit(X, y)
        out = _module_output(estimator, X_test)
        clear = _clear_margin(estimator, X_test)
        assert out.shape == (len(X_test), 2) and clear.mean() > 0.9
        np.testing.assert_array_equal(estimator.classes_[out.argmax(1)][clear],
                                      estimator.predict(X_test)[clear])
        if head is not None:
            np.testing.assert_allclose(out, estimator.predict_proba(X_test), atol=1e-4)


def test_module_features_equal_the_estimators_within_the_stated_tolerance(fitted, contacts):
    """Within 1e-4 (relative above 1), except where one comparison with a bias flipped:
    at most 0.5 % of the features, a PPV by one step 1/L of its segment's length L."""
    name, estimator = fitted
    X_test = contacts[2]
    with torch.inference_mode():
        features = estimator.inference_module().features(torch.from_numpy(X_test)).numpy()
    expected = estimator.features(X_test)
    assert features.shape == expected.shape
    off = np.abs(features - expected) > 1e-4 * np.maximum(1, np.abs(expected))
    if name.startswith("Hydra"):
        assert not off.any()
        return
    assert off.mean() <= 5e-3
    n_ppv = expected.shape[1] // (1 if name.startswith("Mini") else 8)
    ppv_step = np.abs(features - expected)[:, :n_ppv][off[:, :n_ppv]]
    assert np.all(ppv_step <= 1 / 8 + 1e-6)  # segments of >= 8 points here


def test_hydra_estimator_and_module_share_one_feature_computation(contacts):
    estimator = HydraClassifier(n_kernels=4, n_groups=8, random_state=0).fit(*contacts[:2])
    module = estimator.inference_module()
    with torch.inference_mode():
        features = module.features(torch.from_numpy(contacts[2])).numpy()
    np.testing.assert_array_equal(features.astype(np.float64), estimator.features(contacts[2]))


def test_module_is_independent_of_the_estimator_in_eval_mode_on_cpu(contacts):
    estimator = HydraClassifier(n_kernels=4, n_groups=8, random_state=0).fit(*contacts[:2])
    module = estimator.inference_module()
    before = _module_output(estimator, contacts[2])
    estimator.kernels_[0][...] = 0  # the estimator's arrays changed in place
    estimator.head_[-1].coef_[...] = 0
    with torch.inference_mode():
        after = module(torch.from_numpy(contacts[2])).numpy()
    np.testing.assert_array_equal(after, before)
    assert not module.training
    assert {t.device.type for t in [*module.parameters(), *module.buffers()]} == {"cpu"}


def test_module_traces_and_exports_to_onnx_with_the_same_output(fitted, contacts):
    ort = pytest.importorskip("onnxruntime")
    _, estimator = fitted
    module = estimator.inference_module()
    x = torch.from_numpy(contacts[2])
    with torch.inference_mode():
        eager = module(x).numpy()
    with warnings.catch_warnings():
        warnings.simplefilter("error", torch.jit.TracerWarning)
        traced = torch.jit.trace(module, x[:1])
    with torch.inference_mode():
        np.testing.assert_array_equal(traced(x).numpy(), eager)
    buffer = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # the legacy exporter
        torch.onnx.export(module, (x[:1],), buffer, dynamo=False, opset_version=17,
                          input_names=["x"], output_names=["p"],
                          dynamic_axes={"x": {0: "batch"}, "p": {0: "batch"}})
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    session = ort.InferenceSession(buffer.getvalue(), options,
                                   providers=["CPUExecutionProvider"])
    onnx_out = session.run(None, {"x": contacts[2]})[0]
    clear = _clear_margin(estimator, contacts[2])
    np.testing.assert_array_equal(onnx_out.argmax(1)[clear], eager.argmax(1)[clear])
    if hasattr(estimator, "predict_proba"):
        np.testing.assert_allclose(onnx_out, eager, atol=1e-4)


def test_fitted_state_restores_the_same_predictions_without_pickle(fitted, contacts):
    _, estimator = fitted
    meta, arrays = estimator.fitted_state()
    meta = json.loads(json.dumps(meta))
    stored = io.BytesIO()
    np.savez(stored, **arrays)
    stored.seek(0)
    with np.load(stored, allow_pickle=False) as loaded:
        arrays = dict(loaded)
    restored = clone(estimator).restore_fitted_state(meta, arrays)
    assert restored.get_params() .keys() == estimator.get_params().keys()
    X_test = contacts[2]
    np.testing.assert_array_equal(restored.predict(X_test), estimator.predict(X_test))
    np.testing.assert_array_equal(restored.features(X_test), estimator.features(X_test))
    if hasattr(estimator, "predict_proba"):
        np.testing.assert_array_equal(restored.predict_proba(X_test),
                                      estimator.predict_proba(X_test))
    np.testing.assert_array_equal(restored.classes_, estimator.classes_)
    assert restored.input_shape_ == estimator.input_shape_


def test_restore_refuses_another_class_or_parameters(contacts):
    estimator = HydraClassifier(n_kernels=4, n_groups=8, random_state=0).fit(*contacts[:2])
    meta, arrays = estimator.fitted_state()
    with pytest.raises(ValueError, match=r"meta\['params'\].*n_groups"):
        HydraClassifier(n_kernels=4, n_groups=4, random_state=0).restore_fitted_state(
            meta, arrays)
    with pytest.raises(ValueError, match=r"meta\['format'\]"):
        HydraClassifier(n_kernels=4, n_groups=8, random_state=0).restore_fitted_state(
            {**meta, "format": 99}, arrays)


def test_unsupported_head_is_refused_naming_it(contacts):
    head = make_pipeline(StandardScaler(), KNeighborsClassifier(n_neighbors=3))
    estimator = HydraClassifier(n_kernels=4, n_groups=4, head=head, random_state=0)
    estimator.fit(*contacts[:2])
    with pytest.raises(TypeError, match="KNeighborsClassifier.*estimator backend"):
        estimator.inference_module()
    squashed = make_pipeline(FunctionTransformer(np.tanh), RidgeClassifier())
    estimator = HydraClassifier(n_kernels=4, n_groups=4, head=squashed, random_state=0)
    with pytest.raises(TypeError, match="FunctionTransformer.*estimator backend"):
        estimator.fit(*contacts[:2]).inference_module()


def _halve(x):
    return x / 2


def test_a_head_holding_an_untrusted_type_is_not_loaded(contacts):
    head = make_pipeline(FunctionTransformer(_halve), RidgeClassifier())
    estimator = HydraClassifier(n_kernels=4, n_groups=4, head=head, random_state=0)
    meta, arrays = estimator.fit(*contacts[:2]).fitted_state()
    with pytest.raises(TypeError, match="does not trust.*_halve"):
        clone(estimator).restore_fitted_state(meta, arrays)
    with pytest.raises(TypeError, match="does not trust"):
        load_head(arrays["head"])


def test_every_class_of_the_family_shares_the_base():
    assert issubclass(HydraClassifier, FeatureHeadClassifier)
    if HAS_SKTIME:
        from skcontact.classifiers.convolution_based import (
            MiniRocketClassifier,
            MultiRocketClassifier,
        )

        assert issubclass(MiniRocketClassifier, FeatureHeadClassifier)
        assert issubclass(MultiRocketClassifier, FeatureHeadClassifier)
