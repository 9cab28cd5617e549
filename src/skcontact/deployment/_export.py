"""Export fitted models (TorchScript, ONNX) and run them fast: inference backends.

Every exported model takes a float32 batch ``(batch, n_channels, n_timepoints)`` and returns
class *probabilities* ``(batch, n_classes)`` (as ``predict_proba``; one-hot votes for a
head without it), with columns in ``classes_`` order. What is exported is asked of the
model (:mod:`skcontact.deployment`'s contract): a window classifier's
``inference_module()``, or a contact classifier's :func:`deployment_spec` — a
ContactClassifier on any window classifier that has one (the networks, Hydra, MiniRocket,
MultiRocket), an AugmentedClassifier, a SeedEnsemble (the members' mean), a ChannelScaler
pipeline (the scaling folded in).

Backends are callables ``backend(x) -> probabilities`` on float32 numpy arrays, built from
such a model:

* ``"auto"`` (the streaming default): ``"onnxruntime"`` when installed, else ``"torch"``;
  the ``"estimator"`` backend, with a warning naming the reason, for a model without a
  window module (a forest on summary features, an sktime classifier);
* ``"torch"``: the module itself (eager PyTorch);
* ``"torchscript"``: traced, frozen and optimised for inference by TorchScript;
* ``"onnxruntime"``: exported to ONNX and run by onnxruntime (``pip install
  ".[export]"`` in skcontact's source folder);
* ``"estimator"``: the classifier's own ``predict_proba`` — any estimator, slow.

The real-time case is one window at a time on one thread: ``n_threads`` (default 1) sets
onnxruntime's session threads, and PyTorch's intra-op threads around each call (restored
after it: the rest of the process keeps its setting, see :mod:`skcontact.threads`).
"""

from __future__ import annotations

import io
import json
import logging
import os
import warnings

import numpy as np
import torch

from ..choices import BACKENDS
from ..utils import check_choice, check_int, check_threads, torch_threads
from ._contract import single_spec

#: The ONNX exporter :func:`make_backend` uses when it exports a model itself: the
#: TorchScript-based one (``dynamo=False``), which every window module of the package
#: exports with, in well under a second (its models are as fast, streaming_compute.md).
AUTO_DYNAMO = False


class GuaranteeLostWarning(UserWarning):
    """An exported window model leaves out a decision rule of the model it came from (a
    recall guarantee's threshold, a vote's priority rule): only the deployment bundle
    (:func:`~skcontact.deployment.export_bundle`) carries it.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings():   # export a guarded model's window model knowingly
    ...     warnings.simplefilter("ignore", GuaranteeLostWarning)
    >>> issubclass(GuaranteeLostWarning, UserWarning)
    True
    """


def _module_and_shape(model) -> tuple[torch.nn.Module, tuple[int, int]]:
    """The window module of ``model`` (a window classifier's ``inference_module()``, else
    its deployment spec's) and the shape of one window, or TypeError naming why not."""
    method = getattr(model, "inference_module", None)
    if callable(method):
        return method(), tuple(model.input_shape_)
    spec = single_spec(model, "export")
    return spec.module(), spec.input_shape


def _spec_or_none(model):
    """The deployment spec of a contact classifier, None for a window classifier."""
    if callable(getattr(model, "inference_module", None)):
        return None
    return single_spec(model, "export")


def model_metadata(model) -> dict[str, str]:
    """What an exported model's metadata says of ``model``: ``classes`` (a JSON list of
    the labels as strings) and, when its vote has a priority rule, ``priority_class``,
    ``priority_threshold`` and ``min_predictions`` (and ``guarantee``, JSON, for a
    :class:`~skcontact.safety.RecallGuarantee`).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> X, y = np.zeros((4, 3, 100), dtype="float32"), ["human", "pvc", "pvc", "pvc"]
    >>> model_metadata(ContactClassifier(estimator=DummyClassifier()).fit(X, y))
    {'classes': '["human", "pvc"]'}
    """
    spec = _spec_or_none(model)
    classes = model.classes_ if spec is None else spec.classes
    meta = {"classes": json.dumps([str(c) for c in classes])}
    rules = None if spec is None else spec.vote.check_rules(len(spec.classes), spec.classes)
    if rules is not None and rules.priority is not None:
        meta.update(priority_class=str(spec.classes[rules.priority]),
                    priority_threshold=repr(rules.priority_threshold),
                    min_predictions=str(rules.min_predictions))
        if spec.guarantee is not None:
            meta["guarantee"] = json.dumps({k: v if isinstance(v, (int, float)) else str(v)
                                            for k, v in spec.guarantee.items()})
    return meta


def _warn_lost_rule(model, what: str) -> None:
    """Warn (:class:`GuaranteeLostWarning`) when ``model``'s vote has a priority rule,
    which an exported window model leaves out."""
    try:
        spec = _spec_or_none(model)
    except TypeError:  # no spec: the export says so, naming the exporter
        return
    rules = None if spec is None else spec.vote.check_rules(len(spec.classes), spec.classes)
    if rules is None or rules.priority is None:
        return
    guarantee = spec.guarantee
    rule = (f"its recall guarantee (recall {guarantee['recall']} of {guarantee['target_class']!r} "
            f"at confidence {guarantee['confidence']}, threshold {guarantee['threshold']!r})"
            if guarantee is not None else "its vote's priority rule")
    warnings.warn(
        f"{what}: {spec.owner} decides {str(spec.classes[rules.priority])!r} once the mean "
        f"probability over its predictions reaches {rules.priority_threshold!r}: {rule}. The "
        "exported window model gives probabilities only; their arg-max loses that rule (the "
        "threshold is in the model's metadata). skcontact.deployment.export_bundle writes "
        "the whole decision (vote, threshold, schedule) for a runtime", GuaranteeLostWarning,
        stacklevel=3)


def probability_module(model) -> torch.nn.Module:
    """A new torch module, eval mode, CPU, computing a fitted model's window probabilities.

    Parameters
    ----------
    model : fitted window classifier, contact classifier or DeploymentSpec
        A window classifier with ``inference_module()`` (the networks, Hydra, MiniRocket,
        MultiRocket), or anything :func:`deployment_spec` takes (ContactClassifier,
        AugmentedClassifier, SeedEnsemble, a ChannelScaler pipeline): then the module of
        its voting windows, scaling folded in, columns in ``classes_`` order.

    Returns
    -------
    torch.nn.Module
        ``(batch, n_channels, n_timepoints)`` float32 -> ``(batch, n_classes)``
        probabilities, on the CPU.

    Raises
    ------
    TypeError
        If the model has no such module (e.g. a forest on summary features), naming it
        and why.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from skcontact import LSTMClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 3, 10)).astype("float32")
    >>> net = LSTMClassifier(module__hidden_size=4, max_epochs=1, verbose=0).fit(
    ...     X, np.arange(20) % 2)
    >>> module = probability_module(net)
    >>> with torch.no_grad():
    ...     p = module(torch.from_numpy(X[:2])).numpy()
    >>> bool(np.allclose(p, net.predict_proba(X[:2]), atol=1e-6))
    True
    """
    return _module_and_shape(model)[0].to("cpu").eval()


def _exportable(model, what: str):
    """(module, example input) of ``model``, or TypeError naming it and why not."""
    try:
        module, shape = _module_and_shape(model)
    except TypeError as error:
        raise TypeError(f"{what} cannot export {type(model).__name__}: {error}") from None
    return module.to("cpu").eval(), torch.zeros((1, *shape), dtype=torch.float32)


def export_torchscript(model, path=None, *, optimize: bool = True):
    """Trace a fitted network into TorchScript (probabilities out), optionally save it.

    Parameters
    ----------
    model : fitted window classifier, contact classifier or DeploymentSpec
        See :func:`probability_module`.
    path : str or path-like, optional
        Where to save the frozen module (``torch.jit.save``; load it with
        ``torch.jit.load``). The file never holds the inference-optimised module, which is
        specific to this machine and process (PyTorch cannot always reload it).
    optimize : bool, default=True
        Freeze and optimise for inference (``torch.jit.optimize_for_inference``: constant
        folding, batch-norm folding); otherwise the frozen trace.

    Returns
    -------
    torch.jit.ScriptModule
        Any batch size works; the series shape is the training one. The file holds
        :func:`model_metadata` as the extra file ``skcontact.json``.

    Warns
    -----
    GuaranteeLostWarning
        For a model whose vote has a priority rule (a
        :class:`~skcontact.safety.RecallGuarantee`): the window model leaves it out;
        :func:`~skcontact.deployment.export_bundle` carries it.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from skcontact import GRUClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 3, 10)).astype("float32")
    >>> net = GRUClassifier(module__hidden_size=4, max_epochs=1, verbose=0).fit(
    ...     X, np.arange(20) % 2)
    >>> scripted = export_torchscript(net)
    >>> with torch.no_grad():
    ...     scripted(torch.from_numpy(X[:5])).shape
    torch.Size([5, 2])
    """
    _warn_lost_rule(model, "export_torchscript")
    return _torchscript(model, path, optimize)


def _torchscript(model, path, optimize):
    module, example = _exportable(model, "export_torchscript")
    extra = {"skcontact.json": json.dumps(model_metadata(model))}
    with torch.no_grad(), warnings.catch_warnings():
        # tracing the recurrent modules warns about batch-size-dependent shapes it records
        # dynamically anyway
        warnings.simplefilter("ignore", torch.jit.TracerWarning)
        # PyTorch 2.13 deprecates TorchScript as a whole; it still works and is asked for
        warnings.simplefilter("ignore", DeprecationWarning)
        frozen = torch.jit.freeze(torch.jit.trace(module, example))
        if path is not None:
            torch.jit.save(frozen, os.fspath(path), _extra_files=extra)
        return torch.jit.optimize_for_inference(frozen) if optimize else frozen


def export_onnx(model, path=None, *, dynamo: bool = True, opset_version: int | None = None,
                batch_size: int | None = None):
    """Export a fitted network to ONNX (input ``"x"``, output ``"proba"``).

    Parameters
    ----------
    model : fitted window classifier, contact classifier or DeploymentSpec
        See :func:`probability_module`.
    path : str or path-like, optional
        Where to write the ``.onnx`` file.
    dynamo : bool, default=True
        Use PyTorch's ``torch.export``-based exporter (needs ``onnxscript``; slower to
        export, faster models for ConvTran); False uses the legacy TorchScript-based
        exporter, which PyTorch deprecates but which exports in well under a second.
    opset_version : int or None
        ONNX opset; None takes the exporter's default.
    batch_size : int or None, default=None
        None: any batch size. A number fixes it: a shorter graph (no shape arithmetic,
        constants folded), faster per call — what the streaming backends use (1); the
        model then refuses other batch sizes.

    Returns
    -------
    bytes
        The serialised ONNX model (what ``onnxruntime.InferenceSession`` takes); its
        ``metadata_props`` hold :func:`model_metadata` (the class names, and a priority
        rule's class and threshold).

    Warns
    -----
    GuaranteeLostWarning
        For a model whose vote has a priority rule (a
        :class:`~skcontact.safety.RecallGuarantee`): the window model leaves it out;
        :func:`~skcontact.deployment.export_bundle` carries it.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import LSTMClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 3, 10)).astype("float32")
    >>> net = LSTMClassifier(module__hidden_size=4, max_epochs=1, verbose=0).fit(
    ...     X, np.arange(20) % 2)
    >>> data = export_onnx(net, dynamo=False)
    >>> import onnxruntime
    >>> session = onnxruntime.InferenceSession(data, providers=["CPUExecutionProvider"])
    >>> session.run(None, {"x": X[:4]})[0].shape
    (4, 2)
    """
    _warn_lost_rule(model, "export_onnx")
    data = _onnx(model, dynamo, opset_version, batch_size)
    if path is not None:
        with open(path, "wb") as file:
            file.write(data)
    return data


def _onnx(model, dynamo, opset_version, batch_size) -> bytes:
    """:func:`export_onnx`'s bytes, without its warning (the streaming backend's)."""
    module, example = _exportable(model, "export_onnx")
    if batch_size is not None:
        batch_size = check_int(batch_size, "batch_size", minimum=1)
        example = example.expand(batch_size, *example.shape[1:]).contiguous()
    example = (example,)
    names = {"input_names": ["x"], "output_names": ["proba"]}
    if opset_version is not None:
        names["opset_version"] = check_int(opset_version, "opset_version", minimum=7)
    exporter_log = logging.getLogger("torch.onnx")
    level = exporter_log.level
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # exporter chatter (deprecations, RNN batch notes)
        exporter_log.setLevel(logging.ERROR)  # "torchvision is not installed" notes
        try:
            data = _export_onnx(module, example, names, dynamo, batch_size is None)
        finally:
            exporter_log.setLevel(level)
    return _with_metadata(data, model_metadata(model))


def _with_metadata(data: bytes, meta: dict[str, str]) -> bytes:
    try:
        import onnx
    except ImportError as error:
        raise ImportError('ONNX export writes the model\'s metadata with onnx: pip install '
                          '".[export]"') from error

    proto = onnx.load_from_string(data)
    onnx.helper.set_model_props(proto, meta)
    return proto.SerializeToString()


def _export_onnx(module, example, names, dynamo, any_batch) -> bytes:
    if not dynamo:
        buffer = io.BytesIO()
        axes = {"x": {0: "batch"}, "proba": {0: "batch"}} if any_batch else None
        torch.onnx.export(module, example, buffer, dynamo=False, dynamic_axes=axes, **names)
        return buffer.getvalue()
    try:
        import onnxscript  # noqa: F401
    except ImportError as error:
        raise ImportError(
            'export_onnx(dynamo=True) needs onnxscript: pip install ".[export]" (or '
            "pass dynamo=False)"
        ) from error
    program = torch.onnx.export(
        module, example, dynamo=True, dynamic_shapes=({0: "batch"},) if any_batch else None,
        verbose=False, **names,
    )
    return program.model_proto.SerializeToString()


class TorchBackend:
    """Eager PyTorch inference: ``backend(x)`` -> probabilities (float32 numpy).

    Parameters
    ----------
    model : fitted window classifier, contact classifier or DeploymentSpec
        See :func:`probability_module`.
    n_threads : int or None, default=1
        PyTorch intra-op threads during each call (set around it and restored, see
        :mod:`skcontact.threads`); None leaves them alone.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import LSTMClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 3, 10)).astype("float32")
    >>> net = LSTMClassifier(module__hidden_size=4, max_epochs=1, verbose=0).fit(
    ...     X, np.arange(20) % 2)
    >>> TorchBackend(net, n_threads=None)(X[:1]).shape
    (1, 2)
    """

    name = "torch"

    def __init__(self, model, n_threads=1):
        self.n_threads = check_threads(n_threads)
        self.module = self._build(model)

    def _build(self, model):
        return probability_module(model)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        with torch_threads(self.n_threads), torch.inference_mode():
            return self.module(torch.from_numpy(x)).numpy()


class TorchScriptBackend(TorchBackend):
    """TorchScript inference (:func:`export_torchscript`, optimised); see
    :class:`TorchBackend` for the parameters.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import GRUClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 3, 10)).astype("float32")
    >>> net = GRUClassifier(module__hidden_size=4, max_epochs=1, verbose=0).fit(
    ...     X, np.arange(20) % 2)
    >>> TorchScriptBackend(net, n_threads=None)(X[:3]).shape
    (3, 2)
    """

    name = "torchscript"

    def _build(self, model):
        return _torchscript(model, None, True)


class OnnxRuntimeBackend:
    """onnxruntime inference of an exported network: ``backend(x)`` -> probabilities.

    Parameters
    ----------
    model : fitted model (see :func:`probability_module`), bytes or path
        A model to export (:func:`export_onnx`), or an exported ONNX model (its bytes or
        the path of a ``.onnx`` file) with input ``"x"``.
    n_threads : int or None, default=1
        onnxruntime intra-op threads (inter-op: 1, sequential execution); None leaves
        onnxruntime's default (one per core).
    dynamo : bool, default=True
        Exporter, when ``model`` is a network (see :func:`export_onnx`).
    batch_size : int or None, default=None
        The batch size to export for (see :func:`export_onnx`), when ``model`` is a
        network: :func:`make_backend` exports for 1, as the streaming classifier calls.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import ConvTranClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 3, 10)).astype("float32")
    >>> net = ConvTranClassifier(max_epochs=1, verbose=0).fit(X, np.arange(20) % 2)
    >>> backend = OnnxRuntimeBackend(net, dynamo=False)
    >>> bool(np.allclose(backend(X[:2]), net.predict_proba(X[:2]), atol=1e-5))
    True
    """

    name = "onnxruntime"

    def __init__(self, model, n_threads=1, *, dynamo: bool = True, batch_size=None):
        try:
            import onnxruntime
        except ImportError as error:
            raise ImportError(
                'the onnxruntime backend needs onnxruntime: pip install ".[export]"'
            ) from error
        n_threads = check_threads(n_threads)
        if isinstance(model, (bytes, str, os.PathLike)):
            data = model if isinstance(model, bytes) else os.fspath(model)
        else:
            data = _onnx(model, dynamo, None, batch_size)
        options = onnxruntime.SessionOptions()
        if n_threads is not None:
            options.intra_op_num_threads = n_threads
        options.inter_op_num_threads = 1
        options.execution_mode = onnxruntime.ExecutionMode.ORT_SEQUENTIAL
        options.graph_optimization_level = onnxruntime.GraphOptimizationLevel.ORT_ENABLE_ALL
        self.session = onnxruntime.InferenceSession(
            data, options, providers=["CPUExecutionProvider"]
        )
        self._input = self.session.get_inputs()[0].name
        self._outputs = [self.session.get_outputs()[0].name]

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.session.run(self._outputs, {self._input: x})[0]


class EstimatorBackend:
    """A fitted model's own window probabilities (its estimators' ``predict_proba`` or
    one-hot ``predict``, columns in ``classes_`` order): works for any contact classifier,
    the reference for the others; slow.

    Parameters
    ----------
    classifier : fitted contact classifier or DeploymentSpec
        Anything :func:`deployment_spec` takes.
    n_threads : int or None, default=None
        PyTorch intra-op threads during each call (set around it and restored, as for
        :class:`TorchBackend`: a torch-based estimator such as Hydra otherwise runs on
        every core); None leaves them alone.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
    >>> X = np.random.default_rng(0).normal(size=(12, 3, 60)).astype("float32")
    >>> clf = ContactClassifier(
    ...     windows=ContactWindows(length=10, step=4, horizon_ms=50, onset_index=20),
    ...     estimator=GRUClassifier(module__hidden_size=4, max_epochs=1, verbose=0),
    ...     vote=MajorityVote(n_predictions=3), random_state=0,
    ... ).fit(X, np.arange(12) % 2)
    >>> EstimatorBackend(clf)(X[:2, :, :10]).shape
    (2, 2)
    """

    name = "estimator"

    def __init__(self, classifier, n_threads=None):
        self.n_threads = check_threads(n_threads)
        self.classifier = classifier
        self.spec = single_spec(classifier, "a backend")

    def __call__(self, x: np.ndarray) -> np.ndarray:
        with torch_threads(self.n_threads):
            return self.spec.window_proba(x)


def fastest_backend() -> str:
    """The fastest backend this installation has for a model with a window module:
    ``"onnxruntime"`` when onnxruntime imports, else ``"torch"`` (what ``"auto"`` picks).

    Examples
    --------
    >>> fastest_backend() in ("onnxruntime", "torch")
    True
    """
    try:
        import onnxruntime  # noqa: F401
    except ImportError:
        return "torch"
    return "onnxruntime"


def make_backend(backend, classifier, n_threads=1):
    """Build an inference backend by name for a fitted contact classifier.

    Parameters
    ----------
    backend : {"auto", "torch", "torchscript", "onnxruntime", "estimator"} or callable
        A name of :data:`BACKENDS`, or a backend already built (any callable
        ``x -> probabilities``), returned as it is. ``"auto"``: :func:`fastest_backend`
        when the model has a window module (:meth:`DeploymentSpec.module`), else the
        ``"estimator"`` backend, with a warning naming the reason.
    classifier : fitted contact classifier or DeploymentSpec
        Anything :func:`deployment_spec` takes.
    n_threads : int or None, default=1
        Inference threads (see the backends).

    Returns
    -------
    callable
        ``backend(x)``: float32 ``(batch, n_channels, length)`` -> probabilities
        ``(batch, n_classes)``. The ``"onnxruntime"`` backend is exported for one window
        per call (``batch_size=1``, as :class:`StreamingClassifier` calls it; a shorter,
        faster graph); build :class:`OnnxRuntimeBackend` yourself for batches.

    Raises
    ------
    TypeError
        If a backend other than "auto" and "estimator" is named for a model without a
        window module (the message names the model and why).

    Warns
    -----
    UserWarning
        ``"auto"`` for a model without a window module: the estimator backend is used.

    Examples
    --------
    >>> uniform = lambda x: np.full((len(x), 3), 1 / 3, dtype=np.float32)
    >>> make_backend(uniform, None) is uniform       # a backend of your own passes through
    True
    """
    if callable(backend):
        return backend
    name = check_choice(backend, "backend", BACKENDS)
    spec = single_spec(classifier, "a backend")
    if name == "estimator":
        return EstimatorBackend(spec, n_threads)
    if name == "auto":
        reason = spec.unavailable_reason()
        if reason is not None:
            warnings.warn(
                f"{spec.owner} streams with the estimator backend (slow): {reason}",
                UserWarning, stacklevel=2,
            )
            return EstimatorBackend(spec, n_threads)
        name = fastest_backend()
    try:
        if name == "onnxruntime":
            return OnnxRuntimeBackend(spec, n_threads, dynamo=AUTO_DYNAMO, batch_size=1)
        return (TorchBackend if name == "torch" else TorchScriptBackend)(spec, n_threads)
    except TypeError as error:
        raise TypeError(
            f"backend {name!r} runs a window module, which {spec.owner} has not ({error}); "
            "use backend='estimator' or 'auto'"
        ) from None
