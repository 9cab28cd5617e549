"""Deployment: model files, export, inference backends and the real-time loop.

* :func:`save` / :func:`load` — pickle-free model files (JSON and tensors);
* :func:`export_torchscript`, :func:`export_onnx`, :func:`make_backend` and the backends
  — the network outside Python or behind one ``predict_proba`` interface;
* :class:`StreamingClassifier` — the contact classifier one 200 Hz sample at a time.

Deployment reads estimators through the public names of :mod:`skcontact` and its
families only.
"""

from ._export import (
    EstimatorBackend,
    OnnxRuntimeBackend,
    TorchBackend,
    TorchScriptBackend,
    export_onnx,
    export_torchscript,
    make_backend,
    probability_module,
)
from ._persistence import FORMAT, FORMAT_VERSION, READABLE_VERSIONS, ModelFileError, load, save
from ._streaming import COMPUTE_LOG, FLAGS, Decision, StreamingClassifier

__all__ = [
    "COMPUTE_LOG",
    "FLAGS",
    "FORMAT",
    "FORMAT_VERSION",
    "READABLE_VERSIONS",
    "Decision",
    "EstimatorBackend",
    "ModelFileError",
    "OnnxRuntimeBackend",
    "StreamingClassifier",
    "TorchBackend",
    "TorchScriptBackend",
    "export_onnx",
    "export_torchscript",
    "load",
    "make_backend",
    "probability_module",
    "save",
]
