"""Saving and loading fitted contact classifiers without pickle.

:func:`save` writes one file (format 3), a zip archive holding

* ``config.json`` — the model's class and parameters and its fitted state as each
  estimator gives it (``fitted_state()``, the deployment contract: windows, vote, classes,
  shapes, a network's training history, a wrapper's members), the skcontact / torch
  versions, and the SHA-256 of the arrays;
* ``arrays/*.npy`` — the named arrays of those states (weights, kernels, heads), plain
  numeric or string arrays only.

:func:`load` rebuilds the model from the JSON (importing classes only from ``skcontact``,
``skorch``, ``torch`` and ``sklearn``, through the package's one codec,
:data:`skcontact.utils.MODEL_CODEC`) and reads the arrays with ``allow_pickle=False``.
Nothing from the file is executed. A file of format 1 or 2 (development versions of 0.1)
is refused with a message saying so; a file written by another skcontact version loads
with a warning; a truncated or altered file fails with a :class:`ModelFileError`.
"""

from __future__ import annotations

import hashlib
import io
import json
import warnings
import zipfile
import zlib
from pathlib import Path

import numpy as np
import torch

from ..utils import (
    MODEL_CODEC,
    NPZ_READ_ERRORS,
    arrays_under,
    atomic_write,
    estimator_state,
    nest_arrays,
    restore_estimator,
)
from ._contract import UndeployableError, deployment_spec

FORMAT = "skcontact-model"
#: Version written; 2 added the fitted windows and vote, 3 the estimators' own states as
#: JSON and plain arrays, for every contact classifier (version 1 files still load, with
#: the components their configuration names, or the defaults).
FORMAT_VERSION = 3
READABLE_VERSIONS = (3,)
_CONFIG = "config.json"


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


# -- the estimator's state <-> JSON and arrays ----------------------------------------
def _model_state(model) -> tuple[dict, dict]:
    """(JSON node, arrays) of a fitted model: its own ``fitted_state`` (the contract), or
    for a scikit-learn Pipeline its steps' one by one."""
    from sklearn.pipeline import Pipeline

    if isinstance(model, Pipeline):
        params = {k: v for k, v in model.get_params(deep=False).items() if k != "steps"}
        steps, arrays = [], {}
        for i, (name, step) in enumerate(model.steps):
            meta, step_arrays = estimator_state(step, f"step {name!r}")
            steps.append([name, meta])
            arrays.update(nest_arrays(f"step{i}", step_arrays))
        params = {k: MODEL_CODEC.encode(v, f"Pipeline {k}") for k, v in params.items()}
        return {"pipeline": params, "steps": steps}, arrays
    return estimator_state(model, "model")


def _restore_model(node: dict, arrays: dict):
    if "pipeline" in node:
        from sklearn.pipeline import Pipeline

        steps = [(name, restore_estimator(meta, arrays_under(f"step{i}", arrays)))
                 for i, (name, meta) in enumerate(node["steps"])]
        params = {k: MODEL_CODEC.decode(v) for k, v in node["pipeline"].items()}
        return Pipeline(steps, **params)
    return restore_estimator(node, arrays)


def _array_bytes(array) -> bytes:
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, np.ascontiguousarray(array), allow_pickle=False)
    return buffer.getvalue()


def _arrays_digest(members: dict[str, bytes]) -> str:
    digest = hashlib.sha256()
    for name in sorted(members):
        digest.update(name.encode() + b"\0" + hashlib.sha256(members[name]).digest())
    return digest.hexdigest()


# -- save -------------------------------------------------------------------------------
def save(model, path) -> Path:
    """Save a fitted contact classifier without pickle: JSON and plain arrays.

    Parameters
    ----------
    model : fitted estimator
        Any estimator that owns its fitted state (``fitted_state()`` /
        ``restore_fitted_state``, the deployment contract): a
        :class:`~skcontact.ContactClassifier` on a network, Hydra, MiniRocket or
        MultiRocket, an :class:`~skcontact.training.AugmentedClassifier`, a
        :class:`~skcontact.training.SeedEnsemble`, or a scikit-learn ``Pipeline`` of such
        steps (a :class:`~skcontact.training.ChannelScaler` and a contact classifier), an
        :class:`~skcontact.cascade.ExitCascade`; also a contact classifier whose
        ``deployment_spec()`` raises :class:`~skcontact.deployment.UndeployableError` (a
        cascade whose exits vote with early-decision rules: it saves, but does not
        stream).
        Others (a forest on summary features, an sktime classifier) have no pickle-free
        format: save those with joblib and load them only from sources you trust.
    path : str or Path
        File to write (conventionally ``*.skc``); written to a temporary file first and
        renamed, so an interrupted save never leaves a half-written model.

    Returns
    -------
    Path

    Raises
    ------
    TypeError
        If ``model`` (or an estimator inside it) has no pickle-free state, naming it.
    sklearn.exceptions.NotFittedError
        If it is not fitted.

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

    try:  # NotFittedError / TypeError for what is no fitted contact classifier
        deployment_spec(model)
    except UndeployableError:  # a contact classifier that saves but does not stream
        pass
    try:
        node, arrays = _model_state(model)
    except TypeError as error:
        raise TypeError(f"cannot save {type(model).__name__} without pickle: {error}") from None
    members = {f"arrays/{i}.npy": _array_bytes(arrays[name])
               for i, name in enumerate(sorted(arrays))}
    config = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "skcontact_version": __version__,
        "torch_version": torch.__version__,
        "model": node,
        "arrays": {name: f"arrays/{i}.npy" for i, name in enumerate(sorted(arrays))},
        "arrays_sha256": _arrays_digest(members),
    }
    path = Path(path)
    with atomic_write(path) as f, zipfile.ZipFile(f, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr(_CONFIG, json.dumps(config, indent=1))
        for member, data in members.items():
            archive.writestr(member, data)
    return path


# -- load -------------------------------------------------------------------------------
def load(path, *, allow_pickle: bool = False):
    """Load a model written by :func:`save`; predictions are identical.

    Parameters
    ----------
    path : str or Path
    allow_pickle : bool, default=False
        Also read a file that is not a ``.skc`` archive as a joblib pickle of a fitted
        contact classifier (anything :func:`~skcontact.deployment.deployment_spec` takes,
        e.g. a ContactClassifier with an sktime baseline, which has no pickle-free
        format). A pickle can run any code: load only your own files.

    Returns
    -------
    estimator
        Fitted, of the class that was saved (a network's ``history`` holds the per-epoch
        scores of the original fit).

    Raises
    ------
    FileNotFoundError
        If ``path`` is not a file.
    ModelFileError
        If the file is not a skcontact model (with ``allow_pickle``: nor a readable pickle
        of a fitted contact classifier), is truncated or altered, names classes outside
        skcontact / skorch / torch / sklearn, or holds anything but plain arrays.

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
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no model file {path}")
    if allow_pickle and not _is_zip(path):
        return _load_pickle(path)
    member = "zip archive"
    try:
        with zipfile.ZipFile(path) as archive:
            member = _CONFIG
            config = json.loads(archive.read(_CONFIG))
            _check_config(path, config)
            data = {}
            for member in config["arrays"].values():
                data[member] = archive.read(member)
    except (FileNotFoundError, ModelFileError):
        raise
    except _ARCHIVE_ERRORS as error:
        raise ModelFileError(
            f"{path} is not a readable skcontact model file ({member}: {_describe(error)})"
        ) from None
    try:
        return _restore_model(config["model"], _read_arrays(path, config, data))
    except ModelFileError as error:
        raise ModelFileError(f"{path}: {error}") from None
    except _CONFIG_ERRORS as error:
        raise ModelFileError(
            f"{path}: invalid model configuration in {_CONFIG} ({_describe(error)})"
        ) from None


def _check_config(path: Path, config) -> None:
    """ModelFileError unless ``config`` is a readable skcontact model's; version warnings."""
    from .. import __version__

    if not isinstance(config, dict) or config.get("format") != FORMAT:
        raise ModelFileError(f"{path} is not a skcontact model file (format field missing)")
    if config.get("format_version") not in READABLE_VERSIONS:
        raise ModelFileError(
            f"{path} has format version {config.get('format_version')!r}; this skcontact "
            f"reads version {', '.join(map(str, READABLE_VERSIONS))} only (files of versions 1 "
            "and 2 come from skcontact 0.1: load them there and save them again with this "
            "version's skcontact.save)"
        )
    for name, current in (("skcontact_version", __version__), ("torch_version", torch.__version__)):
        if config.get(name) != current:
            warnings.warn(
                f"{path} was written with {name.split('_')[0]} {config.get(name)}, this is "
                f"{current}; check its predictions", UserWarning, stacklevel=3,
            )


def _read_arrays(path: Path, config: dict, data: dict[str, bytes]) -> dict[str, np.ndarray]:
    """The named arrays of a format-3 file, checked against their checksum; plain arrays
    only (``allow_pickle=False``: an object array is refused)."""
    if _arrays_digest(data) != config.get("arrays_sha256"):
        raise ModelFileError("the arrays do not match their checksum (altered file)")
    arrays = {}
    for name, member in config["arrays"].items():
        try:
            arrays[name] = np.lib.format.read_array(io.BytesIO(data[member]),
                                                    allow_pickle=False)
        except NPZ_READ_ERRORS as error:
            raise ModelFileError(
                f"array {name!r} is not a plain array and was refused ({_describe(error)})"
            ) from None
    return arrays


def _is_zip(path: Path) -> bool:
    """Whether the file starts like a zip archive (a .skc file, whole or truncated)."""
    with open(path, "rb") as f:
        return f.read(4) == b"PK\x03\x04"


def _load_pickle(path: Path):
    """A fitted contact classifier from a joblib pickle, or ModelFileError."""
    import joblib
    from sklearn.exceptions import NotFittedError

    try:
        model = joblib.load(path)
    except Exception as error:  # unpickling can raise any exception type
        raise ModelFileError(
            f"{path} is neither a skcontact model file (.skc) nor a readable joblib pickle "
            f"({_describe(error)})"
        ) from None
    try:
        deployment_spec(model)
    except NotFittedError:
        raise ModelFileError(
            f"{path} holds a {type(model).__name__} that is not fitted") from None
    except (TypeError, ValueError) as error:
        raise ModelFileError(
            f"{path} holds a {type(model).__name__}, not a contact classifier ({error})"
        ) from None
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
