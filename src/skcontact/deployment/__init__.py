"""Deployment: model files, export, inference backends and the real-time loop.

* :func:`deployment_spec` / :class:`DeploymentSpec` — the contract: what every shipped
  contact classifier gives deployment (see ``docs/architecture.md``);
* :func:`save` / :func:`load` — pickle-free model files (JSON and arrays);
* :func:`export_torchscript`, :func:`export_onnx`, :func:`make_backend` and the backends
  — the window model outside Python or behind one ``predict_proba`` interface;
* :class:`StreamingClassifier` — the contact classifier one 200 Hz sample at a time;
* :func:`export_bundle` — the whole decision (model graph, ONNX, manifest, golden vectors)
  for a runtime outside Python (``docs/bundle-schema.md``), :func:`read_stream_csv` /
  :func:`write_stream_csv` its stream files.

Deployment asks estimators for what it needs (``deployment_spec()``,
``inference_module()``, ``fitted_state()``); it never tests for a class.
"""

from ._bundle import (
    BUNDLE_SCHEMA,
    BUNDLE_SCHEMA_VERSION,
    GOLDEN_SEED,
    ROBOT_RATE_HZ,
    export_bundle,
    golden_recordings,
    with_bad_samples,
)
from ._contract import (
    CascadeSpec,
    DeploymentSpec,
    UndeployableError,
    deployment_spec,
    mean_spec,
    window_module_of,
)
from ._cpp import cpp_dir
from ._decision import Decision
from ._export import (
    AUTO_DYNAMO,
    EstimatorBackend,
    GuaranteeLostWarning,
    OnnxRuntimeBackend,
    TorchBackend,
    TorchScriptBackend,
    export_onnx,
    export_torchscript,
    fastest_backend,
    make_backend,
    model_metadata,
    probability_module,
)
from ._graph import RuntimeGraph, iter_nodes, model_graph
from ._persistence import FORMAT, FORMAT_VERSION, READABLE_VERSIONS, ModelFileError, load, save
from ._stream_csv import (
    STREAM_COLUMNS,
    decision_columns,
    read_decisions_csv,
    read_stream_csv,
    stream_arrays,
    write_decisions_csv,
    write_stream_csv,
)
from ._streaming import COMPUTE_LOG, FLAGS, StreamingClassifier

__all__ = [
    "AUTO_DYNAMO",
    "BUNDLE_SCHEMA",
    "BUNDLE_SCHEMA_VERSION",
    "COMPUTE_LOG",
    "FLAGS",
    "FORMAT",
    "FORMAT_VERSION",
    "GOLDEN_SEED",
    "READABLE_VERSIONS",
    "ROBOT_RATE_HZ",
    "STREAM_COLUMNS",
    "CascadeSpec",
    "Decision",
    "DeploymentSpec",
    "EstimatorBackend",
    "GuaranteeLostWarning",
    "ModelFileError",
    "OnnxRuntimeBackend",
    "RuntimeGraph",
    "StreamingClassifier",
    "TorchBackend",
    "TorchScriptBackend",
    "UndeployableError",
    "cpp_dir",
    "decision_columns",
    "deployment_spec",
    "export_bundle",
    "export_onnx",
    "export_torchscript",
    "fastest_backend",
    "golden_recordings",
    "iter_nodes",
    "load",
    "make_backend",
    "mean_spec",
    "model_graph",
    "model_metadata",
    "probability_module",
    "read_decisions_csv",
    "read_stream_csv",
    "save",
    "stream_arrays",
    "window_module_of",
    "with_bad_samples",
    "write_decisions_csv",
    "write_stream_csv",
]
