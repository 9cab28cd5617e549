"""The one JSON codec of estimator configurations and fitted states, for every file the
package writes (model files, tuning exports): values and estimators to JSON data and back,
classes named by dotted path and imported only from allowed packages and bases."""

from __future__ import annotations

import inspect

import numpy as np

from ._io import class_name, import_class


class JsonCodec:
    """Parameters, estimators and classes as JSON data, and back, without pickle.

    ``encode`` writes numbers, strings, None and lists as they are, a tuple as
    ``{"tuple": [...]}``, a class as ``{"class": "dotted.path"}``
    (:func:`~skcontact.utils.class_name`) and an object with ``get_params`` (or one rebuilt
    from its constructor arguments, e.g. skorch's ``ValidSplit``) as
    ``{"object": path, "params": {...}}``, a numeric array of at most 10,000 values as
    ``{"ndarray": ...}`` (:meth:`array`); ``decode`` rebuilds them, importing classes only
    through :func:`~skcontact.utils.import_class`. ``array`` / ``unarray`` write a
    small array as JSON values with its dtype.

    Parameters
    ----------
    packages : tuple of str
        Top-level packages a decoded class may come from.
    bases : tuple of type or callable
        The classes (or a function returning them, read on first use) a decoded class must
        derive from.
    error : type of Exception, default=ValueError
        Raised for a refused class or an unexpected entry.

    Examples
    --------
    >>> from sklearn.base import BaseEstimator
    >>> from skcontact import ContactWindows
    >>> codec = JsonCodec(packages=("skcontact",), bases=(BaseEstimator,))
    >>> data = codec.encode(ContactWindows(step=4, mode="fixed"), "windows")
    >>> data["object"], data["params"]["step"]
    ('skcontact.ContactWindows', 4)
    >>> codec.decode(data).step, codec.decode(codec.encode((1, "a"), "x"))
    (4, (1, 'a'))
    >>> codec.unarray(codec.array(np.array(["a", "b"]))).tolist()
    ['a', 'b']
    """

    def __init__(self, *, packages: tuple[str, ...], bases, error=ValueError):
        self.packages = tuple(packages)
        self.bases = bases
        self.error = error

    def import_class(self, path: str) -> type:
        """The class ``path`` names, if allowed (else ``error``)."""
        bases = self.bases() if callable(self.bases) else self.bases
        return import_class(path, packages=self.packages, bases=tuple(bases), error=self.error)

    def encode(self, value, where: str):
        """JSON data for ``value``, or TypeError naming ``where`` (the parameter)."""
        if isinstance(value, np.generic):
            value = value.item()
        if value is None or isinstance(value, (bool, int, float, str)):
            return value
        if isinstance(value, list):
            return [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]
        if isinstance(value, tuple):
            return {"tuple": [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]}
        if isinstance(value, type):
            return {"class": class_name(value)}
        if isinstance(value, np.ndarray) and value.dtype.kind in "biuf" and value.size <= 10_000:
            return {"ndarray": self.array(value)}  # e.g. a ridge's grid of penalties
        if hasattr(value, "get_params"):
            params = value.get_params(deep=False)
            return {"object": class_name(type(value)),
                    "params": {k: self.encode(v, f"{where}__{k}") for k, v in params.items()}}
        init = inspect.signature(type(value)).parameters
        attributes = getattr(value, "__dict__", None)
        if attributes is not None and set(init) <= set(attributes):
            # plain objects rebuilt from their constructor arguments (skorch's ValidSplit)
            return {"object": class_name(type(value)),
                    "params": {k: self.encode(attributes[k], f"{where}__{k}") for k in init}}
        raise TypeError(
            f"cannot save parameter {where}: {type(value).__name__} values are not supported "
            "(use classes, numbers, strings, lists and estimators)"
        )

    def decode(self, data):
        """The value :meth:`encode` wrote (objects rebuilt from their parameters)."""
        if isinstance(data, list):
            return [self.decode(v) for v in data]
        if not isinstance(data, dict):
            return data
        if "tuple" in data:
            return tuple(self.decode(v) for v in data["tuple"])
        if "class" in data:
            return self.import_class(data["class"])
        if "ndarray" in data:
            return self.unarray(data["ndarray"])
        if "object" in data:
            params = {k: self.decode(v) for k, v in data["params"].items()}
            return self.import_class(data["object"])(**params)
        raise self.error(f"unexpected entry {sorted(data)} in the configuration")

    @staticmethod
    def array(values) -> dict:
        """A small array (labels, shapes) as JSON: its values and its dtype."""
        values = np.asarray(values)
        return {"values": values.tolist(), "dtype": values.dtype.str}

    @staticmethod
    def unarray(data) -> np.ndarray:
        """The array :meth:`array` wrote."""
        return np.asarray(data["values"], dtype=np.dtype(data["dtype"]))


def _model_file_bases() -> tuple[type, ...]:
    """The kinds of class a model file may name: estimators, cross-validation splitters
    (a calibrated head's folds), callbacks, splits, modules,
    losses, optimizers, schedulers and data sets/loaders. Functions (``torch.save``,
    ``torch.hub.load`` ...) and other classes are refused: they could act on load."""
    import torch
    from sklearn.base import BaseEstimator
    from sklearn.model_selection import BaseCrossValidator
    from skorch.callbacks import Callback
    from skorch.dataset import ValidSplit

    return (
        BaseEstimator, BaseCrossValidator, Callback, ValidSplit, torch.nn.Module,
        torch.optim.Optimizer,
        torch.optim.lr_scheduler.LRScheduler, torch.utils.data.Dataset,
        torch.utils.data.DataLoader,
    )


#: The codec of model files (:func:`skcontact.save`) and of the fitted states estimators
#: nest in them (:func:`estimator_state`): classes of skcontact, skorch, torch and
#: scikit-learn, of the kinds a model holds.
MODEL_CODEC = JsonCodec(packages=("skcontact", "skorch", "torch", "sklearn"),
                        bases=_model_file_bases)


def estimator_state(estimator, where: str = "estimator") -> tuple[dict, dict]:
    """A fitted estimator as JSON (its class, parameters and fitted state) and arrays.

    What a container's ``fitted_state`` stores for each estimator it holds: the
    estimator's own ``fitted_state()`` (the deployment contract, see
    ``docs/architecture.md``) beside its configuration (:data:`MODEL_CODEC`). Read it
    back with :func:`restore_estimator`.

    Raises
    ------
    TypeError
        If the estimator has no ``fitted_state`` (no pickle-free state), naming it.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.training import ChannelScaler
    >>> scaler = ChannelScaler().fit(np.arange(12.0).reshape(2, 2, 3))
    >>> meta, arrays = estimator_state(scaler, "scaler")
    >>> meta["estimator"]["object"], sorted(arrays)
    ('skcontact.training.ChannelScaler', ['mean_', 'scale_'])
    >>> restore_estimator(meta, arrays).mean_.tolist() == scaler.mean_.tolist()
    True
    """
    method = getattr(estimator, "fitted_state", None)
    if not callable(method):
        raise TypeError(
            f"{where} is a {type(estimator).__name__}, which has no fitted_state(): it has "
            "no pickle-free model file (save it with joblib and load such files only from "
            "sources you trust)"
        )
    from sklearn.base import clone

    meta, arrays = method()
    return {"estimator": MODEL_CODEC.encode(clone(estimator), where), "state": meta}, arrays


def restore_estimator(meta: dict, arrays: dict):
    """The fitted estimator :func:`estimator_state` described (a clone with its parameters,
    then ``restore_fitted_state``).

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.training import ChannelScaler
    >>> meta, arrays = estimator_state(ChannelScaler(with_mean=False).fit(np.ones((2, 3, 4))))
    >>> restored = restore_estimator(meta, arrays)
    >>> restored.with_mean, restored.scale_.tolist()
    (False, [1.0, 1.0, 1.0])
    """
    estimator = MODEL_CODEC.decode(meta["estimator"])
    return estimator.restore_fitted_state(meta["state"], arrays)


def nest_arrays(prefix: str, arrays: dict) -> dict:
    """``arrays`` under ``prefix/`` (a container's member's arrays in one namespace).

    Examples
    --------
    >>> nest_arrays("member0", {"w": 1})
    {'member0/w': 1}
    >>> arrays_under("member0", {"member0/w": 1, "member1/w": 2})
    {'w': 1}
    """
    return {f"{prefix}/{name}": value for name, value in arrays.items()}


def arrays_under(prefix: str, arrays: dict) -> dict:
    """The arrays :func:`nest_arrays` put under ``prefix/``, without it.

    Examples
    --------
    >>> arrays_under("a", {"a/x": 1, "b/x": 2, "a/y/z": 3})
    {'x': 1, 'y/z': 3}
    """
    start = f"{prefix}/"
    return {name[len(start):]: value for name, value in arrays.items()
            if name.startswith(start)}
