"""Deployment: model files, export, inference backends and the real-time loop.

* :func:`deployment_plan` / :class:`DeploymentPlan` — the contract: what every shipped
  contact classifier gives deployment (see ``docs/architecture.md``);
* :func:`save` / :func:`load` — pickle-free model files (JSON and arrays);
* :func:`export_torchscript`, :func:`export_onnx`, :func:`make_backend` and the backends
  — the window model outside Python or behind one ``predict_proba`` interface;
* :class:`StreamingClassifier` — the contact classifier one 200 Hz sample at a time.

Deployment asks estimators for what it needs (``deployment_plan()``,
``inference_module()``, ``fitted_state()``); it never tests for a class.
"""

from ._contract import DeploymentPlan, deployment_plan, mean_plan, window_module_of
from ._export import (
    AUTO_DYNAMO,
    EstimatorBackend,
    OnnxRuntimeBackend,
    TorchBackend,
    TorchScriptBackend,
    export_onnx,
    export_torchscript,
    fastest_backend,
    make_backend,
    probability_module,
)
from ._persistence import FORMAT, FORMAT_VERSION, READABLE_VERSIONS, ModelFileError, load, save
from ._streaming import COMPUTE_LOG, FLAGS, Decision, StreamingClassifier

__all__ = [
    "AUTO_DYNAMO",
    "COMPUTE_LOG",
    "FLAGS",
    "FORMAT",
    "FORMAT_VERSION",
    "READABLE_VERSIONS",
    "Decision",
    "DeploymentPlan",
    "EstimatorBackend",
    "ModelFileError",
    "OnnxRuntimeBackend",
    "StreamingClassifier",
    "TorchBackend",
    "TorchScriptBackend",
    "deployment_plan",
    "export_onnx",
    "export_torchscript",
    "fastest_backend",
    "load",
    "make_backend",
    "mean_plan",
    "probability_module",
    "save",
    "window_module_of",
]
