"""Saving and loading fitted contact classifiers without pickle.

:func:`save` writes one file, a zip archive holding

* ``config.json`` — the classifier's parameters (windows, network, voting), the fitted
  attributes (classes, shapes, training history), the skcontact / torch versions, and the
  SHA-256 of the weights;
* ``weights.pt`` — the network's ``state_dict``, plain tensors only.

:func:`load` rebuilds the classifier from the JSON (importing classes only from
``skcontact``, ``skorch``, ``torch`` and ``sklearn``) and reads the weights with
``torch.load(weights_only=True)``, which refuses any pickle that would run code. Nothing
from the file is executed. A file written by another skcontact version loads with a
warning; a truncated or altered file fails with a :class:`ModelFileError`.
"""

from __future__ import annotations

import hashlib
import inspect
import io
import json
import warnings
import zipfile
import zlib
from pathlib import Path

import numpy as np
import torch
from sklearn.base import clone
from skorch import NeuralNet

from ..classifiers.deep_learning import resolve_device
from ..utils import atomic_write, class_name, import_class

FORMAT = "skcontact-model"
#: Version written; 2 adds the fitted windows and vote (version 1 files still load, with
#: the components their configuration names, or the defaults).
FORMAT_VERSION = 2
READABLE_VERSIONS = (1, 2)
_CONFIG, _WEIGHTS = "config.json", "weights.pt"
_IMPORTABLE = ("skcontact", "skorch", "torch", "sklearn")


class ModelFileError(ValueError):
    """A model file that is not a valid skcontact model (names the file and the problem).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import skcontact
    >>> path = Path(tempfile.mkdtemp()) / "not-a-model.skc"
    >>> _ = path.write_text("hello")
    >>> try:
    ...     skcontact.load(path)
    ... except ValueError as error:  # ModelFileError is a ValueError
    ...     print(type(error).__name__, "not a readable skcontact model file" in str(error))
    ModelFileError True
    """


# what zipfile and zlib raise for a damaged archive (OSError: a seek before the start of a
# file, NotImplementedError: an unknown compression method, RuntimeError: "encrypted"),
# and json for damaged text (ValueError, including UnicodeDecodeError)
_ARCHIVE_ERRORS = (
    zipfile.BadZipFile, zlib.error, KeyError, ValueError, EOFError, OSError,
    NotImplementedError, RuntimeError,
)


# -- values <-> JSON --------------------------------------------------------------------
def _allowed_bases() -> tuple[type, ...]:
    """The kinds of class a model file may name: estimators, callbacks, splits, modules,
    losses, optimizers, schedulers and data sets/loaders. Functions (``torch.save``,
    ``torch.hub.load`` ...) and other classes are refused: they could act on load."""
    from sklearn.base import BaseEstimator
    from skorch.callbacks import Callback
    from skorch.dataset import ValidSplit

    return (
        BaseEstimator, Callback, ValidSplit, torch.nn.Module, torch.optim.Optimizer,
        torch.optim.lr_scheduler.LRScheduler, torch.utils.data.Dataset,
        torch.utils.data.DataLoader,
    )


def _import(path: str):
    return import_class(path, packages=_IMPORTABLE, bases=_allowed_bases(),
                        error=ModelFileError)


def _encode(value, where: str):
    """JSON data for a parameter value, or TypeError naming the parameter."""
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, list):
        return [_encode(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, tuple):
        return {"tuple": [_encode(v, f"{where}[{i}]") for i, v in enumerate(value)]}
    if isinstance(value, type):
        return {"class": class_name(value)}
    if hasattr(value, "get_params"):
        params = value.get_params(deep=False)
        return {"object": class_name(type(value)),
                "params": {k: _encode(v, f"{where}__{k}") for k, v in params.items()}}
    init = inspect.signature(type(value)).parameters
    attributes = getattr(value, "__dict__", None)
    if attributes is not None and set(init) <= set(attributes):
        # plain objects rebuilt from their constructor arguments (e.g. skorch's ValidSplit)
        return {"object": class_name(type(value)),
                "params": {k: _encode(attributes[k], f"{where}__{k}") for k in init}}
    raise TypeError(
        f"cannot save parameter {where}: {type(value).__name__} values are not supported "
        "(use classes, numbers, strings, lists and estimators)"
    )


def _decode(data):
    if isinstance(data, list):
        return [_decode(v) for v in data]
    if not isinstance(data, dict):
        return data
    if "tuple" in data:
        return tuple(_decode(v) for v in data["tuple"])
    if "class" in data:
        return _import(data["class"])
    if "object" in data:
        params = {k: _decode(v) for k, v in data["params"].items()}
        return _import(data["object"])(**params)
    raise ModelFileError(f"unexpected entry {sorted(data)} in the model configuration")


def _array(values) -> dict:
    values = np.asarray(values)
    return {"values": values.tolist(), "dtype": values.dtype.str}


def _unarray(data) -> np.ndarray:
    return np.asarray(data["values"], dtype=np.dtype(data["dtype"]))


# -- save -------------------------------------------------------------------------------
def save(model, path) -> Path:
    """Save a fitted :class:`~skcontact.ContactClassifier` whose estimator is a skorch net.

    Parameters
    ----------
    model : ContactClassifier
        Fitted, with one of the skcontact networks (or another skorch classifier) as
        ``estimator``. Other estimators have no pickle-free format: use joblib for those,
        and load such files only from sources you trust.
    path : str or Path
        File to write (conventionally ``*.skc``); written to a temporary file first and
        renamed, so an interrupted save never leaves a half-written model.

    Returns
    -------
    Path

    Examples
    --------
    >>> import numpy as np, tempfile
    >>> from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
    >>> import skcontact
    >>> rng = np.random.default_rng(0)
    >>> X, y = rng.normal(size=(12, 2, 100)).astype("float32"), np.tile(["a", "b"], 6)
    >>> clf = ContactClassifier(
    ...     windows=ContactWindows(step=8), vote=MajorityVote(n_predictions=3),
    ...     estimator=GRUClassifier(module__hidden_size=4, max_epochs=1, verbose=0),
    ...     random_state=0).fit(X, y)
    >>> path = skcontact.save(clf, tempfile.mkdtemp() + "/model.skc")
    >>> np.array_equal(skcontact.load(path).predict_proba(X), clf.predict_proba(X))
    True
    """
    from .. import __version__
    from ..classifier import ContactClassifier

    if not isinstance(model, ContactClassifier) or not hasattr(model, "estimator_"):
        raise TypeError("save expects a fitted ContactClassifier")
    net = model.estimator_
    if not isinstance(net, NeuralNet):
        raise TypeError(
            f"save stores skorch networks only; the estimator is {type(net).__name__} "
            "(save it with joblib and load such files only from sources you trust)"
        )
    weights = io.BytesIO()
    torch.save({k: v.detach().cpu() for k, v in net.module_.state_dict().items()}, weights)
    weights = weights.getvalue()
    config = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "skcontact_version": __version__,
        "torch_version": torch.__version__,
        "model": _encode(clone(model), "model"),
        "fitted": {
            "windows_": _encode(model.windows_, "windows_"),
            "vote_": _encode(model.vote_, "vote_"),
            "classes_": _array(model.classes_),
            "n_features_in_": model.n_features_in_,
            "n_training_windows_": model.n_training_windows_,
            "validation_contacts_": model.validation_contacts_.tolist(),
            "estimator": _encode(clone(net), "estimator_"),
            "estimator_classes_": _array(net.classes_),
            "estimator_input_shape_": list(net.input_shape_),
            "estimator_n_features_in_": net.n_features_in_,
            "history": _jsonable_history(net),
        },
        "weights_sha256": hashlib.sha256(weights).hexdigest(),
    }
    path = Path(path)
    with atomic_write(path) as f, zipfile.ZipFile(f, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr(_CONFIG, json.dumps(config, indent=1))
        archive.writestr(_WEIGHTS, weights)
    return path


def _jsonable_history(net) -> list:
    """The training history's per-epoch scalars (batch details dropped)."""
    rows = []
    for epoch in net.history_ or []:
        rows.append({k: v for k, v in epoch.items()
                     if k != "batches" and isinstance(v, (bool, int, float, str))})
    return rows


# -- load -------------------------------------------------------------------------------
def load(path, *, allow_pickle: bool = False):
    """Load a classifier written by :func:`save`; predictions are identical.

    Parameters
    ----------
    path : str or Path
    allow_pickle : bool, default=False
        Also read a file that is not a ``.skc`` archive as a joblib pickle of a fitted
        :class:`~skcontact.ContactClassifier` (e.g. one with an sktime baseline, which has
        no pickle-free format). A pickle can run any code: load only your own files.

    Returns
    -------
    ContactClassifier
        Fitted. ``estimator_.history`` holds the per-epoch scores of the original fit.

    Raises
    ------
    FileNotFoundError
        If ``path`` is not a file.
    ModelFileError
        If the file is not a skcontact model (with ``allow_pickle``: nor a readable pickle
        of a fitted ContactClassifier), is truncated or altered, names classes outside
        skcontact / skorch / torch / sklearn, or holds anything but plain tensors.

    Warns
    -----
    UserWarning
        If the file was written by another skcontact or torch version.

    Examples
    --------
    >>> import numpy as np, tempfile
    >>> import skcontact
    >>> from skcontact import ContactClassifier, ContactWindows, LSTMClassifier, MajorityVote
    >>> X = np.random.default_rng(0).normal(size=(8, 2, 100)).astype("float32")
    >>> clf = ContactClassifier(
    ...     windows=ContactWindows(step=10), vote=MajorityVote(n_predictions=2),
    ...     estimator=LSTMClassifier(module__hidden_size=4, max_epochs=2, verbose=0),
    ...     random_state=0).fit(X, np.tile(["human", "pvc"], 4))
    >>> loaded = skcontact.load(skcontact.save(clf, tempfile.mkdtemp() + "/clf.skc"))
    >>> loaded.classes_.tolist(), len(loaded.estimator_.history)
    (['human', 'pvc'], 2)
    >>> bool((loaded.predict(X) == clf.predict(X)).all())
    True
    """
    from .. import __version__

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no model file {path}")
    if allow_pickle and not _is_zip(path):
        return _load_pickle(path)
    member = "zip archive"
    try:
        with zipfile.ZipFile(path) as archive:
            member = _CONFIG
            config = archive.read(_CONFIG)
            member = _WEIGHTS
            weights = archive.read(_WEIGHTS)
        member = _CONFIG
        config = json.loads(config)
    except FileNotFoundError:
        raise
    except _ARCHIVE_ERRORS as error:
        raise ModelFileError(
            f"{path} is not a readable skcontact model file ({member}: {_describe(error)})"
        ) from None
    if not isinstance(config, dict) or config.get("format") != FORMAT:
        raise ModelFileError(f"{path} is not a skcontact model file (format field missing)")
    if config.get("format_version") not in READABLE_VERSIONS:
        raise ModelFileError(
            f"{path} has format version {config.get('format_version')!r}; this skcontact "
            f"reads versions {', '.join(map(str, READABLE_VERSIONS))} (save it again with the "
            "skcontact that wrote it, or a newer one that reads both)"
        )
    if hashlib.sha256(weights).hexdigest() != config.get("weights_sha256"):
        raise ModelFileError(f"{path}: the weights do not match their checksum (altered file)")
    for name, current in (("skcontact_version", __version__), ("torch_version", torch.__version__)):
        if config.get(name) != current:
            warnings.warn(
                f"{path} was written with {name.split('_')[0]} {config.get(name)}, this is "
                f"{current}; check its predictions", UserWarning, stacklevel=2,
            )
    try:
        return _rebuild(config, weights)
    except ModelFileError as error:
        raise ModelFileError(f"{path}: {error}") from None
    except _CONFIG_ERRORS as error:
        raise ModelFileError(
            f"{path}: invalid model configuration in {_CONFIG} ({_describe(error)})"
        ) from None


def _is_zip(path: Path) -> bool:
    """Whether the file starts like a zip archive (a .skc file, whole or truncated)."""
    with open(path, "rb") as f:
        return f.read(4) == b"PK\x03\x04"


def _load_pickle(path: Path):
    """A fitted ContactClassifier from a joblib pickle, or ModelFileError."""
    import joblib
    from sklearn.exceptions import NotFittedError
    from sklearn.utils.validation import check_is_fitted

    from ..classifier import ContactClassifier

    try:
        model = joblib.load(path)
    except Exception as error:  # unpickling can raise any exception type
        raise ModelFileError(
            f"{path} is neither a skcontact model file (.skc) nor a readable joblib pickle "
            f"({_describe(error)})"
        ) from None
    if not isinstance(model, ContactClassifier):
        raise ModelFileError(
            f"{path} holds a {type(model).__name__}, not a ContactClassifier"
        )
    try:
        check_is_fitted(model, "estimator_")
    except NotFittedError:
        raise ModelFileError(f"{path} holds a ContactClassifier that is not fitted") from None
    return model


# what rebuilding from a damaged but well-formed configuration raises (a field missing or
# of the wrong type, a parameter a class does not take, weights of another shape)
_CONFIG_ERRORS = (
    KeyError, TypeError, ValueError, RuntimeError, AttributeError, IndexError, OverflowError,
)


def _describe(error: BaseException) -> str:
    if isinstance(error, KeyError) and error.args:
        return f"missing field or member {error.args[0]!r}"
    first_line = str(error).strip().splitlines()[0] if str(error).strip() else ""
    return f"{type(error).__name__}: {first_line[:300]}"


def _rebuild(config, weights: bytes):
    fitted = config["fitted"]
    model = _decode(config["model"])
    net = _decode(fitted["estimator"])
    if str(resolve_device(net.device)).startswith("cuda") and not torch.cuda.is_available():
        warnings.warn(
            f"the model was saved for device={net.device!r}, which this machine does not "
            "have: loaded on the CPU (device='cpu')", UserWarning, stacklevel=3,
        )
        net.set_params(device="cpu")
    net.initialize_for(fitted["estimator_input_shape_"], _unarray(fitted["estimator_classes_"]),
                       fitted["estimator_n_features_in_"])
    try:
        state = torch.load(io.BytesIO(weights), weights_only=True,
                           map_location=resolve_device(net.device))
    except Exception as error:  # torch raises UnpicklingError and others for unsafe data
        raise ModelFileError(
            f"the weights are not plain tensors and were refused ({_describe(error)})"
        ) from None
    net.module_.load_state_dict(state)
    for epoch in fitted["history"]:
        net.history_.new_epoch()
        for key, value in epoch.items():
            net.history_.record(key, value)
    # format 1 stored no fitted windows and vote: its model's own (or default) components
    windows, vote = (
        (_decode(fitted["windows_"]), _decode(fitted["vote_"])) if "windows_" in fitted
        else (clone(model.component("windows")), clone(model.component("vote")))
    )
    return model.restore_fitted(
        classes=_unarray(fitted["classes_"]), n_features_in=fitted["n_features_in_"],
        windows=windows, vote=vote, estimator=net,
        n_training_windows=fitted["n_training_windows_"],
        validation_contacts=fitted["validation_contacts_"],
    )
