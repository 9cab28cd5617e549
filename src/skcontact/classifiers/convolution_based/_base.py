"""What the convolution-based window classifiers share: a transform drawn or fitted on the
training series, a scikit-learn head on its features, and a torch inference module."""

from __future__ import annotations

from numbers import Integral
from typing import ClassVar

import numpy as np
import torch
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.utils._param_validation import HasMethods
from sklearn.utils.metaestimators import available_if
from sklearn.utils.validation import check_is_fitted, column_or_1d

from ...utils import (
    WindowClassifierMixin,
    check_predict_input,
    check_series,
    encode_labels,
    fresh_head,
    head_has_proba,
    seed_from,
    torch_threads,
)
from ._head import (
    TEMPERATURE_FOLDS,
    DecisionOutput,
    dump_head,
    head_layers,
    head_output,
    load_head,
    with_temperature,
)

#: Samples whose features are computed at once when predicting.
FEATURE_CHUNK = 1024
#: Version of :meth:`FeatureHeadClassifier.fitted_state`'s layout.
STATE_FORMAT = 1


class InferenceModule(torch.nn.Module):
    """A fitted feature-plus-head classifier in torch: features, the head's layers, and
    the decision's output (:class:`~skcontact.classifiers.convolution_based.DecisionOutput`).

    Built by :meth:`FeatureHeadClassifier.inference_module`; maps float32 windows
    ``(batch, n_channels, n_timepoints)`` to float32 class probabilities.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from skcontact.classifiers.convolution_based import HydraClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 2, 16)).astype("float32")
    >>> clf = HydraClassifier(n_kernels=2, n_groups=4, random_state=0).fit(X, np.arange(20) % 2)
    >>> module = clf.inference_module()
    >>> module(torch.from_numpy(X[:3])).shape
    torch.Size([3, 2])
    """

    def __init__(self, features: torch.nn.Module, head: list[torch.nn.Module],
                 output: DecisionOutput):
        super().__init__()
        self.features = features
        self.head = torch.nn.Sequential(*head)
        self.output = output

    def forward(self, x):
        return self.output(self.head(self.features(x)))

    def runtime_node(self, graph, x) -> dict:
        """The deployment bundle's ``chain`` node: the features, the head's layers, the
        output (:class:`~skcontact.deployment.RuntimeGraph`; a features module that does
        not describe itself becomes a ``torchscript`` node)."""
        return {"op": "chain", "steps": graph.nodes([self.features, *self.head, self.output], x)}


class FeatureHeadClassifier(WindowClassifierMixin, ClassifierMixin, BaseEstimator):
    """Base of the convolution-based window classifiers: a transform and a head.

    ``fit`` validates the parameters (``_parameter_constraints``), encodes the labels,
    seeds, lets the subclass draw or fit its transform (``_fit_transform``) and fits a
    clone of ``head`` (the subclass's ``_default_head()`` when None) on the transform's
    features (``_features``). Prediction computes the features :data:`FEATURE_CHUNK`
    windows at a time. :meth:`inference_module` gives the fitted classifier as a torch
    module (the subclass's ``_feature_module`` and the head folded into linear layers);
    :meth:`fitted_state` and :meth:`restore_fitted_state` store and rebuild it without
    pickle (the subclass's ``_transform_state`` / ``_restore_transform``).

    Subclasses define ``__init__`` (storing ``head`` and ``random_state`` among their
    parameters) and the methods named above; they are
    :class:`~skcontact.classifiers.convolution_based.MiniRocketClassifier`,
    :class:`~skcontact.classifiers.convolution_based.MultiRocketClassifier` and
    :class:`~skcontact.classifiers.convolution_based.HydraClassifier`.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from sklearn.base import clone
    >>> from skcontact.classifiers.convolution_based import HydraClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 2, 16)).astype("float32")
    >>> clf = HydraClassifier(n_kernels=2, n_groups=4, random_state=0).fit(X, np.arange(20) % 2)
    >>> isinstance(clf, FeatureHeadClassifier)
    True
    >>> meta, arrays = clf.fitted_state()    # JSON-able meta, numpy arrays
    >>> copy = clone(clf).restore_fitted_state(meta, arrays)
    >>> bool((copy.predict(X) == clf.predict(X)).all())
    True
    >>> clf.inference_module()(torch.from_numpy(X)).sum(1).unique().tolist()   # one-hot rows
    [1.0]
    """

    _parameter_constraints: ClassVar[dict] = {
        "head": [HasMethods(["fit", "predict"]), None],
        "random_state": ["random_state"],
    }

    def fit(self, X, y):
        """Draw or fit the transform on ``X``, then the head on its features.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_channels, n_timepoints)
            2-D input is read as univariate series.
        y : array-like of shape (n_samples,)

        Returns
        -------
        self
        """
        self._validate_params()
        self._check_parameters()
        X3, n_features, _ = check_series(X)
        self._check_fit_input(X3)
        encode_labels(self, X3, y)
        y = column_or_1d(y)
        seed = seed_from(self.random_state)
        head = fresh_head(self.head, self._default_head, seed)
        with torch_threads(None):  # the transforms may change numba's (and torch's) threads
            self._fit_transform(X3, seed)
            features = self._features(X3)
        self.n_features_in_ = int(n_features)
        self.input_shape_ = tuple(X3.shape[1:])
        self.head_ = head.fit(features, y)
        return self

    def _check_parameters(self) -> None:
        """Checks beyond ``_parameter_constraints`` (none by default)."""

    def _check_fit_input(self, X3) -> None:
        """Checks of the training series beyond :func:`~skcontact.utils.check_series`."""

    def features(self, X) -> np.ndarray:
        """The transform's features of ``X``, shape (n_samples, n_features)."""
        X3 = check_predict_input(self, X)
        with torch_threads(None):
            return self._features(X3)

    def _in_chunks(self, method: str, X) -> np.ndarray:
        """The head's ``method`` on the features of ``X``, :data:`FEATURE_CHUNK` samples at a
        time (MultiRocket's features of 10,000 windows would take 4 GB at once)."""
        X3 = check_predict_input(self, X)
        head = getattr(self.head_, method)
        with torch_threads(None):
            return np.concatenate([head(self._features(X3[i : i + FEATURE_CHUNK]))
                                   for i in range(0, len(X3), FEATURE_CHUNK)])

    @available_if(head_has_proba)
    def predict_proba(self, X):
        """The head's class probabilities (only with a head that has ``predict_proba``).

        The features are computed as at ``fit``, by the fastest implementation the
        package has for a batch (Hydra: its torch module in inference mode, a few windows
        at a time; MiniRocket, MultiRocket: the fitted transform's numba kernel), bit for
        bit those of the formulations they replaced: the probabilities are exactly the
        head's on them (tolerance 0; :meth:`inference_module`'s float32 head differs).
        """
        return self._in_chunks("predict_proba", X)

    def predict(self, X):
        """The head's label per sample (features as for :meth:`predict_proba`)."""
        return self._in_chunks("predict", X)

    def graded(self, n_folds: int = TEMPERATURE_FOLDS):
        """An unfitted copy whose head gives graded probabilities: :func:`with_temperature`
        of ``head`` (of the default head when None). Its decisions are this classifier's;
        it has ``predict_proba``, so a vote over it is soft and a threshold can move.

        Examples
        --------
        >>> from skcontact.classifiers.convolution_based import HydraClassifier
        >>> clf = HydraClassifier(random_state=0)
        >>> hasattr(clf, "predict_proba"), hasattr(clf.graded(), "predict_proba")
        (False, True)
        >>> type(clf.graded().head[-1]).__name__
        'CalibratedClassifierCV'
        """
        head = self._default_head() if self.head is None else self.head
        return clone(self).set_params(head=with_temperature(head, n_folds))

    def inference_module(self) -> torch.nn.Module:
        """A new torch module computing this fitted classifier's class probabilities.

        The module (eval mode, CPU, sharing no memory with the estimator) maps float32
        ``x`` of shape ``(batch, n_channels, n_timepoints)`` — ``input_shape_`` — to
        float32 ``(batch, n_classes)``, columns in ``classes_`` order. Without
        ``predict_proba`` (the default ridge heads) its rows are one-hot: the decision
        ``predict`` makes (argmax of the head's decision values, ties as ``predict``);
        with it, the head's probabilities. It traces (``torch.jit.trace``) and exports
        to ONNX. The features are float32 computations of the estimator's; see the class
        docstrings for how closely they agree.

        Raises
        ------
        TypeError
            For a head other than StandardScaler / FunctionTransformer(signed_sqrt) steps
            and a final RidgeClassifier(CV) or LogisticRegression: use the estimator
            backend for it.
        """
        check_is_fitted(self, "head_")
        layers, last = head_layers(self.head_)
        module = InferenceModule(self._feature_module(), layers,
                                 DecisionOutput(head_output(last), len(self.classes_)))
        return module.eval()

    def fitted_state(self) -> tuple[dict, dict[str, np.ndarray]]:
        """JSON-able metadata and named arrays from which :meth:`restore_fitted_state`
        rebuilds this fitted classifier (no pickle: the head is stored with skops).

        Returns
        -------
        meta : dict
        arrays : dict of str to ndarray
        """
        check_is_fitted(self, "head_")
        transform_meta, arrays = self._transform_state()
        meta = {
            "format": STATE_FORMAT,
            "class": type(self).__name__,
            "params": _plain_params(self),
            "n_features_in": int(self.n_features_in_),
            "input_shape": [int(n) for n in self.input_shape_],
            "classes_kind": _classes_kind(self.classes_),
            "transform": transform_meta,
        }
        arrays = {f"transform/{name}": np.asarray(a) for name, a in arrays.items()}
        arrays["classes"] = np.asarray(self.classes_).astype(
            str if meta["classes_kind"] == "str" else self.classes_.dtype)
        arrays["head"] = dump_head(self.head_)
        return meta, arrays

    def restore_fitted_state(self, meta: dict, arrays: dict[str, np.ndarray]):
        """Make this unfitted classifier (the same parameters as the saved one) fitted
        from :meth:`fitted_state`'s output; its predictions then equal the saved one's.

        Raises
        ------
        ValueError
            If ``meta`` was saved by another class, format, or parameters.

        Returns
        -------
        self
        """
        expected = {"format": STATE_FORMAT, "class": type(self).__name__,
                    "params": _plain_params(self)}
        for key, value in expected.items():
            if meta.get(key) != value:
                raise ValueError(
                    f"meta['{key}'] is {meta.get(key)!r}, this {type(self).__name__} "
                    f"expects {value!r}: restore a state on an estimator with the saved "
                    "one's class and parameters"
                )
        classes = np.asarray(arrays["classes"])
        self.classes_ = classes.astype(object) if meta["classes_kind"] == "str" else classes
        self.n_features_in_ = int(meta["n_features_in"])
        self.input_shape_ = tuple(int(n) for n in meta["input_shape"])
        prefix = "transform/"
        self._restore_transform(meta["transform"], {
            name[len(prefix):]: a for name, a in arrays.items() if name.startswith(prefix)})
        self.head_ = load_head(arrays["head"])
        return self


def _classes_kind(classes) -> str:
    """``"str"`` for labels stored as an object array of strings, else ``"array"``."""
    if classes.dtype == object:
        if not all(isinstance(c, str) for c in classes):
            raise TypeError(
                "fitted_state stores labels that are numbers or strings; classes_ holds "
                f"other objects: {classes.tolist()!r}"
            )
        return "str"
    return "array"


def _plain_params(estimator) -> dict:
    """The JSON-able parameters (the head by its class name)."""
    params = {}
    for name, value in estimator.get_params(deep=False).items():
        if name == "head":
            value = None if value is None else type(value).__name__
        elif isinstance(value, (Integral, np.integer)) and not isinstance(value, bool):
            value = int(value)
        elif isinstance(value, np.random.RandomState):
            value = "RandomState"
        elif value is not None and not isinstance(value, (bool, float, str)):
            value = repr(value)
        params[name] = value
    return params
