"""The linear heads of the convolution-based classifiers as torch layers, and their
pickle-free storage (skops) with an explicit list of trusted types."""

from __future__ import annotations

import numpy as np
import torch
from sklearn.base import BaseEstimator, OneToOneFeatureMixin, TransformerMixin, clone
from sklearn.calibration import CalibratedClassifierCV
from sklearn.linear_model import LogisticRegression, RidgeClassifier, RidgeClassifierCV
from sklearn.model_selection import StratifiedKFold
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler
from sklearn.utils.validation import check_is_fitted, validate_data

#: Final steps of a head that :func:`head_layers` folds into one linear layer.
LINEAR_HEADS = (RidgeClassifier, RidgeClassifierCV, LogisticRegression)

#: Types that :func:`load_head` trusts beyond skops' defaults: what the default heads and
#: the supported heads (:data:`LINEAR_HEADS` after scalers and :func:`signed_sqrt`) hold.
#: (skops trusts scikit-learn's estimators and numpy's arrays by default; the package's
#: own are Hydra's :class:`SignedSquareRoot` and :func:`signed_sqrt` and the default
#: heads' :class:`GramRidgeClassifierCV`.)
TRUSTED_HEAD_TYPES = (
    "skcontact.classifiers.convolution_based._head.SignedSquareRoot",
    "skcontact.classifiers.convolution_based._ridge.GramRidgeClassifierCV",
    "skcontact.classifiers.convolution_based._head.signed_sqrt",
    # a head of with_temperature: scikit-learn's calibration internals and its folds
    "sklearn.calibration._CalibratedClassifier",
    "sklearn.calibration._TemperatureScaling",
    "sklearn.model_selection._split.StratifiedKFold",
)
#: Folds of :func:`with_temperature`'s out-of-fold decision values.
TEMPERATURE_FOLDS = 5


def with_temperature(head, n_folds: int = TEMPERATURE_FOLDS):
    """``head`` with graded probabilities: its final classifier inside scikit-learn's
    ``CalibratedClassifierCV(method="temperature", ensemble=False)``.

    The ridge heads of the convolution-based classifiers decide without probabilities
    (one-hot votes). Wrapped, the final classifier is fitted on all training features and
    its probabilities are ``softmax(z / T)`` of its decision values ``z`` (two classes:
    the logistic of ``2 z / T``), the temperature ``T`` minimising the log loss of the
    decision values of ``n_folds`` out-of-fold fits: the decisions stay those of the
    unwrapped head, the probabilities rank and can be thresholded, averaged by a soft vote
    or a seed ensemble. The folds are ``StratifiedKFold(n_folds)`` without shuffling:
    each class's training windows in their order, split into contiguous blocks, so that
    the windows a :class:`~skcontact.ContactClassifier` cuts contact by contact (from
    contacts in recording order, as the built-in splits are) fall into one fold with
    their contact's other windows, nearly always with their recording's.

    Parameters
    ----------
    head : classifier or Pipeline
        Unfitted; its last step must have ``decision_function`` (e.g.
        :func:`default_hydra_head`, :func:`default_minirocket_head`).
    n_folds : int, default=5
        Folds of the out-of-fold decision values (at least 2).

    Returns
    -------
    Pipeline or CalibratedClassifierCV
        A new head, the given one's steps cloned.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.classifiers.convolution_based import HydraClassifier, default_hydra_head
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(60, 2, 20)).astype("float32")
    >>> y = np.where(X[:, 0, 5:].mean(axis=1) > 0, "a", "b")
    >>> clf = HydraClassifier(head=with_temperature(default_hydra_head()), random_state=0)
    >>> proba = clf.fit(X, y).predict_proba(X[:3])
    >>> proba.shape, bool(np.allclose(proba.sum(axis=1), 1.0)), bool(0 < proba.min() < 0.5)
    ((3, 2), True, True)
    """
    if isinstance(n_folds, bool) or not isinstance(n_folds, (int, np.integer)) or n_folds < 2:
        raise ValueError(f"n_folds must be an integer of at least 2, got {n_folds!r}")
    head = clone(head)
    final = head.steps[-1][1] if isinstance(head, Pipeline) else head
    if not hasattr(final, "decision_function"):
        raise TypeError(
            f"with_temperature needs a head whose last step has decision_function; "
            f"{type(final).__name__} has none")
    calibrated = CalibratedClassifierCV(final, method="temperature", ensemble=False,
                                        cv=StratifiedKFold(int(n_folds)))
    if isinstance(head, Pipeline):
        head.steps[-1] = (head.steps[-1][0], calibrated)
        return head
    return calibrated


def signed_sqrt(features):
    """``sign(x) * sqrt(|x|)``, elementwise: Hydra's head squashes its counts with it.

    Examples
    --------
    >>> import numpy as np
    >>> signed_sqrt(np.array([-4.0, 0.0, 9.0])).tolist()
    [-2.0, 0.0, 3.0]
    """
    return np.sign(features) * np.sqrt(np.abs(features))


class SignedSquareRoot(OneToOneFeatureMixin, TransformerMixin, BaseEstimator):
    """:func:`signed_sqrt` as a stateless scikit-learn transformer: the first step of
    Hydra's default head. A class rather than ``FunctionTransformer(signed_sqrt)``, so
    that a model file stores a head holding it by its class, without naming a function.

    Examples
    --------
    >>> import numpy as np
    >>> SignedSquareRoot().fit_transform(np.array([[-4.0, 9.0]])).tolist()
    [[-2.0, 3.0]]
    """

    def fit(self, X, y=None):
        """Check ``X`` (2-D, finite); nothing is learnt."""
        validate_data(self, X)
        return self

    def transform(self, X):
        """:func:`signed_sqrt` of ``X``."""
        check_is_fitted(self, "n_features_in_")
        return signed_sqrt(validate_data(self, X, reset=False))

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.requires_fit = False
        return tags


class SignedSqrt(torch.nn.Module):
    """:func:`signed_sqrt` as a torch layer.

    Examples
    --------
    >>> import torch
    >>> SignedSqrt()(torch.tensor([-4.0, 9.0])).tolist()
    [-2.0, 3.0]
    """

    def forward(self, x):
        return torch.sign(x) * torch.sqrt(torch.abs(x))

    def runtime_node(self, graph, x) -> dict:
        """The deployment bundle's ``signed_sqrt`` node
        (:class:`~skcontact.deployment.RuntimeGraph`)."""
        return {"op": "signed_sqrt"}


class LinearLayer(torch.nn.Linear):
    """``torch.nn.Linear`` that describes itself to a deployment bundle: the head's folded
    linear layer (:func:`head_layers`).

    Examples
    --------
    >>> import torch
    >>> LinearLayer(3, 2)(torch.zeros(1, 3)).shape
    torch.Size([1, 2])
    """

    def runtime_node(self, graph, x) -> dict:
        """The bundle's ``linear`` node: ``weight @ v + bias``."""
        return {"op": "linear", "weight": graph.array("linear.weight", self.weight),
                "bias": graph.array("linear.bias", self.bias)}


def _unsupported(step, why: str) -> TypeError:
    return TypeError(
        f"the head's step {step!r} {why}: inference_module supports a head of "
        "StandardScaler / FunctionTransformer(signed_sqrt) steps and a final "
        f"{' / '.join(t.__name__ for t in LINEAR_HEADS)} (or one in with_temperature's "
        "CalibratedClassifierCV); use the estimator backend "
        "(the estimator's own predict / predict_proba) for this head"
    )


def head_layers(head) -> tuple[list[torch.nn.Module], LogisticRegression | RidgeClassifier]:
    """The torch layers computing a fitted head's decision values, and its final step.

    Scalers before the final linear model are folded into one ``Linear`` layer (a
    :func:`signed_sqrt` step stays a layer of its own).

    Parameters
    ----------
    head : fitted Pipeline or classifier

    Raises
    ------
    TypeError
        Naming the step, for a head the layers cannot express.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from sklearn.linear_model import RidgeClassifier
    >>> from sklearn.pipeline import make_pipeline
    >>> from sklearn.preprocessing import StandardScaler
    >>> X = np.random.default_rng(0).normal(size=(30, 4)); y = np.arange(30) % 3
    >>> head = make_pipeline(StandardScaler(), RidgeClassifier()).fit(X, y)
    >>> layers, last = head_layers(head)
    >>> z = torch.nn.Sequential(*layers)(torch.tensor(X, dtype=torch.float32))
    >>> bool(np.allclose(z.numpy(), head.decision_function(X), atol=1e-5)), type(last).__name__
    (True, 'RidgeClassifier')
    """
    steps = [step for _, step in head.steps] if isinstance(head, Pipeline) else [head]
    *transforms, last = [s for s in steps if s is not None and s != "passthrough"]
    linear, factor = _temperature_scaled(last)
    layers = []
    scale = shift = None  # the pending affine map x * scale + shift
    for step in transforms:
        if isinstance(step, StandardScaler):
            a = 1 / step.scale_ if step.with_std else np.ones(step.n_features_in_)
            c = -step.mean_ * a if step.with_mean else np.zeros_like(a)
            scale, shift = (a, c) if scale is None else (scale * a, shift * a + c)
        elif isinstance(step, SignedSquareRoot) or (
                isinstance(step, FunctionTransformer) and step.func is signed_sqrt
                and not step.kw_args):
            if scale is not None:
                layers.append(_Affine(scale, shift))
                scale = shift = None
            layers.append(SignedSqrt())
        else:
            raise _unsupported(step, "is not a step the module can express")
    weight = np.atleast_2d(linear.coef_).astype(np.float64) * factor
    bias = np.broadcast_to(np.asarray(linear.intercept_, np.float64) * factor,
                           weight.shape[:1]).copy()
    if scale is not None:
        weight, bias = weight * scale, bias + weight @ shift
    layer = LinearLayer(weight.shape[1], weight.shape[0])
    with torch.no_grad():
        layer.weight.copy_(torch.as_tensor(weight))
        layer.bias.copy_(torch.as_tensor(bias))
    layer.requires_grad_(False)  # inference only
    return [*layers, layer], last


def _temperature_scaled(last) -> tuple:
    """The linear model computing ``last``'s decision values, and the factor that makes
    them the logits of its probabilities (1 for a plain linear head; for a head of
    :func:`with_temperature`, 1 / T, and 2 / T for two classes: scikit-learn scales the
    logits (-z, z), :class:`DecisionOutput` takes the logistic of one column)."""
    if not isinstance(last, CalibratedClassifierCV):
        if not isinstance(last, LINEAR_HEADS):
            raise _unsupported(last, "is not a linear model the module can express")
        return last, 1.0
    fitted = getattr(last, "calibrated_classifiers_", [])
    if last.method != "temperature" or len(fitted) != 1:
        raise _unsupported(last, "is not a temperature scaling with ensemble=False")
    inner, (calibrator,) = fitted[0].estimator, fitted[0].calibrators
    if not isinstance(inner, LINEAR_HEADS):
        raise _unsupported(inner, "is not a linear model the module can express")
    return inner, float(calibrator.beta_) * (2.0 if len(last.classes_) == 2 else 1.0)


class _Affine(torch.nn.Module):
    """x * scale + shift, elementwise (a scaler before a signed square root)."""

    def __init__(self, scale, shift):
        super().__init__()
        self.register_buffer("scale", torch.as_tensor(scale, dtype=torch.float32))
        self.register_buffer("shift", torch.as_tensor(shift, dtype=torch.float32))

    def forward(self, x):
        return x * self.scale + self.shift

    def runtime_node(self, graph, x) -> dict:
        """The bundle's ``affine`` node."""
        return {"op": "affine", "scale": graph.array("affine.scale", self.scale),
                "shift": graph.array("affine.shift", self.shift)}


class DecisionOutput(torch.nn.Module):
    """Decision values to class probabilities: one-hot rows of the decision (``"onehot"``:
    the argmax, first on ties; two classes have one column, positive meaning the second
    class, as scikit-learn's linear classifiers decide), the logistic of the one column
    (``"sigmoid"``) or the softmax.

    Examples
    --------
    >>> import torch
    >>> DecisionOutput("onehot", 2)(torch.tensor([[0.5], [-1.0], [0.0]])).tolist()
    [[0.0, 1.0], [1.0, 0.0], [1.0, 0.0]]
    """

    def __init__(self, kind: str, n_classes: int):
        super().__init__()
        if kind not in ("onehot", "sigmoid", "softmax"):
            raise ValueError(f"kind must be 'onehot', 'sigmoid' or 'softmax', got {kind!r}")
        self.kind = kind
        self.binary = n_classes == 2
        self.register_buffer("classes", torch.arange(n_classes))

    def forward(self, z):
        if self.kind == "onehot":
            if self.binary:
                z = torch.cat([torch.zeros_like(z), z], dim=1)
            return (z.argmax(1, keepdim=True) == self.classes).to(torch.float32)
        if self.kind == "sigmoid":
            p = torch.sigmoid(z)
            return torch.cat([1 - p, p], dim=1)
        return torch.softmax(z, dim=1)

    def runtime_node(self, graph, x) -> dict:
        """The bundle's ``decision`` node."""
        return {"op": "decision", "kind": self.kind, "n_classes": int(self.classes.numel())}


def head_output(last) -> str:
    """The :class:`DecisionOutput` kind of a head ending in ``last``: ``"onehot"`` for the
    ridges (no ``predict_proba``), the logistic's probabilities otherwise.

    Examples
    --------
    >>> from sklearn.linear_model import LogisticRegression, RidgeClassifierCV
    >>> head_output(RidgeClassifierCV()), head_output(LogisticRegression())
    ('onehot', 'softmax')
    """
    if not hasattr(last, "predict_proba"):
        return "onehot"
    if len(getattr(last, "classes_", ())) == 2:
        return "sigmoid"
    return "softmax"


def dump_head(head) -> np.ndarray:
    """A fitted head as skops bytes in a uint8 array (no pickle).

    Examples
    --------
    >>> from sklearn.linear_model import RidgeClassifier
    >>> dump_head(RidgeClassifier().fit([[0.0], [1.0]], [0, 1])).dtype
    dtype('uint8')
    """
    import skops.io as sio

    return np.frombuffer(sio.dumps(head), dtype=np.uint8).copy()


def load_head(data: np.ndarray):
    """The head :func:`dump_head` stored, loaded trusting skops' defaults and
    :data:`TRUSTED_HEAD_TYPES` only.

    Raises
    ------
    TypeError
        Naming the types that are not trusted.

    Examples
    --------
    >>> from sklearn.linear_model import RidgeClassifier
    >>> head = load_head(dump_head(RidgeClassifier().fit([[0.0], [1.0]], [0, 1])))
    >>> head.predict([[2.0]]).tolist()
    [1]
    """
    import skops.io as sio

    raw = np.asarray(data, dtype=np.uint8).tobytes()
    untrusted = sorted(set(sio.get_untrusted_types(data=raw)) - set(TRUSTED_HEAD_TYPES))
    if untrusted:
        raise TypeError(
            f"the stored head holds types skcontact does not trust: {untrusted}; only the "
            "default heads and StandardScaler / FunctionTransformer(signed_sqrt) / "
            f"{' / '.join(t.__name__ for t in LINEAR_HEADS)} heads are restored without "
            "pickle"
        )
    return sio.loads(raw, trusted=list(TRUSTED_HEAD_TYPES))
