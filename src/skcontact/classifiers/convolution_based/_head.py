"""The linear heads of the convolution-based classifiers as torch layers, and their
pickle-free storage (skops) with an explicit list of trusted types."""

from __future__ import annotations

import numpy as np
import torch
from sklearn.linear_model import LogisticRegression, RidgeClassifier, RidgeClassifierCV
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler

#: Final steps of a head that :func:`head_layers` folds into one linear layer.
LINEAR_HEADS = (RidgeClassifier, RidgeClassifierCV, LogisticRegression)

#: Types that :func:`load_head` trusts beyond skops' defaults: what the default heads and
#: the supported heads (:data:`LINEAR_HEADS` after scalers and :func:`signed_sqrt`) hold.
#: (skops trusts scikit-learn's estimators and numpy's arrays by default; Hydra's
#: :func:`signed_sqrt` is the one function to add.)
TRUSTED_HEAD_TYPES = ("skcontact.classifiers.convolution_based._head.signed_sqrt",)


def signed_sqrt(features):
    """``sign(x) * sqrt(|x|)``, elementwise: Hydra's head squashes its counts with it.

    Examples
    --------
    >>> import numpy as np
    >>> signed_sqrt(np.array([-4.0, 0.0, 9.0])).tolist()
    [-2.0, 0.0, 3.0]
    """
    return np.sign(features) * np.sqrt(np.abs(features))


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


def _unsupported(step, why: str) -> TypeError:
    return TypeError(
        f"the head's step {step!r} {why}: inference_module supports a head of "
        "StandardScaler / FunctionTransformer(signed_sqrt) steps and a final "
        f"{' / '.join(t.__name__ for t in LINEAR_HEADS)}; use the estimator backend "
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
    if not isinstance(last, LINEAR_HEADS):
        raise _unsupported(last, "is not a linear model the module can express")
    layers = []
    scale = shift = None  # the pending affine map x * scale + shift
    for step in transforms:
        if isinstance(step, StandardScaler):
            a = 1 / step.scale_ if step.with_std else np.ones(step.n_features_in_)
            c = -step.mean_ * a if step.with_mean else np.zeros_like(a)
            scale, shift = (a, c) if scale is None else (scale * a, shift * a + c)
        elif isinstance(step, FunctionTransformer) and step.func is signed_sqrt \
                and not step.kw_args:
            if scale is not None:
                layers.append(_Affine(scale, shift))
                scale = shift = None
            layers.append(SignedSqrt())
        else:
            raise _unsupported(step, "is not a step the module can express")
    weight = np.atleast_2d(last.coef_).astype(np.float64)
    bias = np.broadcast_to(np.asarray(last.intercept_, np.float64), weight.shape[:1]).copy()
    if scale is not None:
        weight, bias = weight * scale, bias + weight @ shift
    linear = torch.nn.Linear(weight.shape[1], weight.shape[0])
    with torch.no_grad():
        linear.weight.copy_(torch.as_tensor(weight))
        linear.bias.copy_(torch.as_tensor(bias))
    return [*layers, linear], last


class _Affine(torch.nn.Module):
    """x * scale + shift, elementwise (a scaler before a signed square root)."""

    def __init__(self, scale, shift):
        super().__init__()
        self.register_buffer("scale", torch.as_tensor(scale, dtype=torch.float32))
        self.register_buffer("shift", torch.as_tensor(shift, dtype=torch.float32))

    def forward(self, x):
        return x * self.scale + self.shift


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
