"""Export of a study's best pipeline: ``best_params.json`` and the fitted model next to it.

``best_params.json`` names the estimator and component classes and lists every parameter
that differs from their defaults, so :func:`load_pipeline` rebuilds the unfitted pipeline
without unpickling anything::

    ContactClassifier(windows=ContactWindows(), estimator=GRUClassifier(),
                      vote=MajorityVote()).set_params(**params)

The refitted model goes to ``best_model.skc`` (:func:`skcontact.save`: JSON and plain
arrays, no pickle; read it with :func:`skcontact.load`) when skcontact.save takes it (a
contact classifier whose estimators own a pickle-free state), else to
``best_model.joblib`` — a pickle, which runs code when loaded: load only files you made
yourself.
"""

from __future__ import annotations

import json
from pathlib import Path

import joblib
from sklearn.base import BaseEstimator

from ..deployment import save
from ..utils import JsonCodec, atomic_write, class_name
from .storage import trial_counts

#: Names of the parameter file and of the fitted model written by :func:`export_best`.
PARAMS_FILE = "best_params.json"
MODEL_FILE = "best_model.skc"
PICKLE_FILE = "best_model.joblib"


#: The package's one JSON codec (:class:`skcontact.utils.JsonCodec`, also that of model
#: files), allowing estimator classes of skcontact and scikit-learn only.
CODEC = JsonCodec(packages=("skcontact", "sklearn"), bases=(BaseEstimator,))


def _plain(value, where: str):
    """``value`` as JSON data that :data:`CODEC` reads back, or raise TypeError."""
    data = CODEC.encode(value, where)
    try:
        CODEC.decode(data)
    except (ValueError, TypeError) as error:
        raise TypeError(f"{where}: {error}") from None
    return data


def _same(a, b) -> bool:
    """Equal values of one type; plain objects (e.g. a cloned ``ValidSplit``) by attributes."""
    if a is b:
        return True
    if type(a) is not type(b):
        return False
    try:
        if bool(a == b):
            return True
    except (TypeError, ValueError):
        return False
    return hasattr(a, "__dict__") and not isinstance(a, type) and vars(a) == vars(b)


def _non_default_params(obj, prefix, params, skipped):
    defaults = type(obj)().get_params(deep=False)
    for name, value in obj.get_params(deep=False).items():
        if name in defaults and _same(value, defaults[name]):
            continue
        try:
            params[prefix + name] = _plain(value, prefix + name)
        except TypeError:
            skipped.append(prefix + name)


def pipeline_config(estimator) -> dict:
    """A JSON-ready description of an (unfitted or fitted) estimator's configuration.

    Components (parameters holding estimators, such as a ContactClassifier's ``windows``,
    ``estimator`` and ``vote``) are named by class; every other parameter that differs
    from its class default is listed, flat, under ``params`` — except values JSON cannot
    hold (callbacks, optimizer classes ...), which are named under ``not_exported``.

    Examples
    --------
    >>> from skcontact.tuning import paper_pipeline
    >>> config = pipeline_config(paper_pipeline("lstm", max_epochs=30))
    >>> config["components"]["estimator"], config["params"]["estimator__max_epochs"]
    ('skcontact.LSTMClassifier', 30)
    >>> config["params"]["vote__n_predictions"]
    8
    """
    components, params, skipped = {}, {}, []
    top = estimator.get_params(deep=False)
    for name, value in top.items():
        if hasattr(value, "get_params") and not isinstance(value, type):
            components[name] = class_name(type(value))
            _non_default_params(value, f"{name}__", params, skipped)
    defaults = type(estimator)().get_params(deep=False)
    for name, value in top.items():
        if name in components or _same(value, defaults.get(name)):
            continue
        try:
            params[name] = _plain(value, name)
        except TypeError:
            skipped.append(name)
    return {
        "estimator": class_name(type(estimator)),
        "components": components,
        "params": params,
        "not_exported": skipped,
    }


def load_pipeline(config):
    """Rebuild the unfitted estimator described by :func:`pipeline_config`.

    Parameters
    ----------
    config : dict, str or Path
        The configuration, or a ``best_params.json`` written by :func:`export_best`.

    Returns
    -------
    estimator
        Unfitted; parameters listed under ``not_exported`` keep their defaults.

    Raises
    ------
    ValueError
        If the configuration lacks a key, or names something other than an estimator
        class of skcontact or scikit-learn.

    Examples
    --------
    >>> from skcontact.tuning import paper_pipeline
    >>> clf = load_pipeline(pipeline_config(paper_pipeline("gru", max_epochs=30)))
    >>> clf.windows.offset_ms, clf.get_params()["estimator__max_epochs"]
    (50, 30)
    """
    if isinstance(config, (str, Path)):
        config = json.loads(Path(config).read_text())
    try:
        estimator_class = CODEC.import_class(config["estimator"])
        components = {name: CODEC.import_class(path)()
                      for name, path in config["components"].items()}
        params = {name: CODEC.decode(value) for name, value in config["params"].items()}
    except (KeyError, TypeError) as error:
        raise ValueError(
            "config must hold 'estimator', 'components' and 'params' as written by "
            f"pipeline_config ({error!r})"
        ) from None
    return estimator_class(**components).set_params(**params)


def export_best(result, directory) -> dict:
    """Write the best pipeline of a tuning run: ``best_params.json`` and the fitted model.

    Parameters
    ----------
    result : TuningResult
        From :func:`~skcontact.tuning.tune`, with its refitted ``best_estimator``.
    directory : str or Path
        Created if missing; files in it are overwritten. Each file is written to a
        temporary file first and renamed, so an interrupted export never leaves a
        half-written one.

    Returns
    -------
    dict
        ``{"params": Path, "model": Path}``; the model is ``best_model.skc``
        (:func:`skcontact.load`) when :func:`skcontact.save` takes it, else
        ``best_model.joblib`` (:func:`joblib.load`, trusted files only).

    Examples
    --------
    >>> import json, tempfile, numpy as np
    >>> from skcontact import ContactClassifier, ContactWindows, GRUClassifier
    >>> from skcontact.tuning import Run, Scoring, tune, VOTE_SPACE
    >>> X = np.random.default_rng(0).normal(size=(12, 2, 100)).astype("float32")
    >>> y, groups = np.tile(["a", "b"], 6), np.arange(12) // 2
    >>> clf = ContactClassifier(windows=ContactWindows(step=4), estimator=GRUClassifier(
    ...     module__hidden_size=4, module__num_layers=1, max_epochs=1, verbose=0))
    >>> result = tune(clf, X, y, groups, space=VOTE_SPACE, scoring=Scoring(cv=2),
    ...               run=Run(n_trials=1, random_state=0, progress=False))
    >>> paths = export_best(result, tempfile.mkdtemp())
    >>> sorted(json.loads(paths["params"].read_text())["params"])[:2]
    ['estimator__max_epochs', 'estimator__module__hidden_size']
    >>> paths["model"].name
    'best_model.skc'
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    trial = result.best_trial
    estimator = result.best_estimator
    if estimator is None:
        raise ValueError("result has no best_estimator (tune(..., refit=False)); refit first")
    document = {
        **pipeline_config(estimator),
        "study_name": result.study.study_name,
        "trial": trial.number,
        "values": list(trial.values),
        "cv_scores": trial.user_attrs.get("cv_scores"),
        "latency_ms": trial.user_attrs.get("latency_ms"),
        "trial_counts": {k: v for k, v in trial_counts(result.study).items() if v},
        "tuned_params": {name: _plain(value, name)
                         for name, value in result.best_params.items()},
    }
    try:
        model_path = save(estimator, directory / MODEL_FILE)
        document["model_file"] = {"name": MODEL_FILE, "load_with": "skcontact.load"}
    except TypeError:  # no pickle-free state (or not a contact classifier)
        model_path = directory / PICKLE_FILE
        with atomic_write(model_path) as f:
            joblib.dump(estimator, f)
        document["model_file"] = {"name": PICKLE_FILE,
                                  "load_with": "joblib.load (a pickle: trusted files only)"}
    text = json.dumps(document, indent=2) + "\n"
    params_path = directory / PARAMS_FILE
    with atomic_write(params_path, "w") as f:
        f.write(text)
    return {"params": params_path, "model": model_path}
