"""The Optuna driver: grouped cross-validation per trial, pruning, workers, refit."""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import socket
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import optuna
from sklearn.base import clone
from sklearn.metrics import check_scoring

from ..contact import ContactClassifier
from ..evaluation.model_selection import check_contact_arrays, cv_splits
from ..presets import MODELS
from ..utils import (
    fit_with_groups,
    seed_from,
    threads_per_worker,
    torch_threads,
    uses_validation_split,
)
from .pruning import PruningCallback, register_trial
from .settings import Run, Scoring, StudyStorage, check_settings
from .spaces import check_space, default_space, suggest
from .storage import make_storage, open_study, quiet_optuna, trial_counts

#: Name of the pruning callback added to the network of every trial.
PRUNING_CALLBACK = "skcontact_pruning"


def default_pruner():
    """The pruner of :func:`tune`: the median rule, applied only to a trial that stalls.

    ``MedianPruner(n_startup_trials=10, n_warmup_steps=10)`` (ten trials complete before any
    is pruned; each trial's first ten epochs are never judged) inside a
    ``PatientPruner(patience=10)``: a trial is judged only once its reported score has not
    improved for ten epochs. The per-epoch validation scores on contact data are noisy and
    good trials often start slowly: replayed on the learning curves of unpruned GRU and LSTM
    studies on the built-in data set, the median rule alone (and quicker rules: successive
    halving, Hyperband, a 25 % percentile) pruned the best trial of each study, the patient
    one kept it while saving 11-15 % of the epochs (``benchmarks/results/tuning.md``).

    Examples
    --------
    >>> default_pruner()  # doctest: +ELLIPSIS
    <optuna.pruners._patient.PatientPruner object at ...>
    """
    with warnings.catch_warnings():  # PatientPruner is "experimental" in Optuna since 2.8
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.pruners.PatientPruner(
            optuna.pruners.MedianPruner(n_startup_trials=10, n_warmup_steps=10), patience=10)


# -- grouped cross-validation ----------------------------------------------------------
def _network_prefix(estimator) -> str | None:
    """Parameter prefix of the skorch network in ``estimator`` ('' or 'estimator__'), if any."""
    if uses_validation_split(estimator):
        return ""
    if isinstance(estimator, ContactClassifier) and uses_validation_split(
        estimator.component("estimator")
    ):
        return "estimator__"
    return None


def cv_score(estimator, X, y, groups=None, *, cv=5, scoring=None) -> np.ndarray:
    """Scores of ``estimator`` in each fold of the grouped cross-validation of :func:`tune`.

    The same folds and fitting as a trial of :func:`tune` (groups reach
    :meth:`ContactClassifier.fit <skcontact.ContactClassifier.fit>`, whatever scikit-learn's
    metadata-routing setting), without pruning: use it to score a reference configuration
    (e.g. :func:`~skcontact.tuning.paper_pipeline`) against a study.

    Parameters
    ----------
    estimator : estimator
        Cloned for every fold.
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
    y : array-like of shape (n_contacts,)
    groups : array-like of shape (n_contacts,), optional
        Recording of each contact (required with an int ``cv``).
    cv : int or splitter, default=5
        See :func:`cv_splits`.
    scoring : str, callable or None
        A scikit-learn scorer; None uses ``estimator.score`` (contact accuracy).

    Returns
    -------
    ndarray of shape (n_folds,)

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> X, y = np.zeros((8, 5)), np.array([0, 0, 0, 1] * 2)
    >>> cv_score(DummyClassifier(), X, y, groups=np.arange(8) // 2, cv=2)
    array([0.75, 0.75])
    """
    X, y, groups = check_contact_arrays(X, y, groups)
    scorer = check_scoring(estimator, scoring=scoring)
    scores = []
    for train, test in cv_splits(X, y, groups, cv):
        model = fit_with_groups(clone(estimator), X[train], y[train], _take(groups, train))
        scores.append(float(scorer(model, X[test], y[test])))
    return np.asarray(scores)


def _take(groups, index):
    return None if groups is None else groups[index]


# -- one trial --------------------------------------------------------------------------------
class TrialObjective:
    """Score one Optuna trial: suggest parameters, then grouped cross-validation.

    For each fold the network (a skorch net, alone or inside a
    :class:`~skcontact.ContactClassifier`) gets a :class:`PruningCallback` that reports its
    per-epoch ``scoring.monitor`` score at step ``fold * max_epochs + epoch``; the trial is
    pruned when the study's pruner finds it behind the other trials. Parameter
    combinations whose voting windows do not fit the contact segments (e.g. Δoffset 100 ms
    with N_p = 15 on 300 ms segments) are pruned before training, with the reason in the
    trial's ``infeasible`` user attribute.

    Trial user attributes: ``cv_scores`` (per fold), ``latency_ms`` (decision latency of a
    ContactClassifier without model time), ``pruned_in_fold``, ``infeasible`` and
    ``worker`` (``host:pid`` of the process that ran it).

    Parameters
    ----------
    estimator, X, y, groups, space
        As in :func:`tune`.
    scoring : Scoring or None, default=None
        The folds, the scorer, the reported history column and whether the trial returns
        ``(score, latency_ms)`` instead of the score (multi-objective: no pruning); None
        means ``Scoring()``.
    prune : bool, default=True
        Attach the pruning callback (single objective only).

    Examples
    --------
    >>> import numpy as np, optuna
    >>> from sklearn.linear_model import LogisticRegression
    >>> from optuna.distributions import FloatDistribution
    >>> rng = np.random.default_rng(0)
    >>> X, y = rng.normal(size=(20, 3)), np.tile([0, 1], 10)
    >>> objective = TrialObjective(LogisticRegression(), X, y, np.arange(20) // 2,
    ...                            {"C": FloatDistribution(0.1, 10, log=True)},
    ...                            scoring=Scoring(cv=2))
    >>> 0 <= objective(optuna.trial.FixedTrial({"C": 1.0})) <= 1
    True
    """

    def __init__(self, estimator, X, y, groups, space, *, scoring=None, prune=True):
        self.estimator = estimator
        self.X, self.y, self.groups = check_contact_arrays(X, y, groups)
        self.space = check_space(space)
        scoring = check_settings(scoring, Scoring, "scoring")
        self.splits = cv_splits(self.X, self.y, self.groups, scoring.cv)
        self.scoring = scoring.scoring
        self.multi_objective = scoring.multi_objective
        if self.multi_objective and not isinstance(estimator, ContactClassifier):
            raise ValueError(
                "Scoring(multi_objective=True) optimises the decision latency of a "
                f"ContactClassifier; got a {type(estimator).__name__}"
            )
        self.prune = prune and not self.multi_objective
        self.monitor = scoring.monitor

    def __call__(self, trial):
        trial.set_user_attr("worker", f"{socket.gethostname()}:{os.getpid()}")
        model = clone(self.estimator).set_params(**suggest(trial, self.space))
        reason = self._infeasibility(model)
        if reason is not None:
            trial.set_user_attr("infeasible", reason)
            raise optuna.TrialPruned(f"infeasible parameters: {reason}")
        latency = None
        if isinstance(model, ContactClassifier):
            latency = model.decision_latency_ms()
            trial.set_user_attr("latency_ms", latency)
        scorer = check_scoring(model, scoring=self.scoring)
        prefix = _network_prefix(model) if self.prune else None
        scores = []
        registered = register_trial(trial) if prefix is not None else contextlib.nullcontext()
        with registered as key:
            for fold, (train, test) in enumerate(self.splits):
                fold_model = clone(model)
                if prefix is not None:
                    self._add_pruning(fold_model, prefix, key, fold)
                try:
                    fit_with_groups(
                        fold_model, self.X[train], self.y[train], _take(self.groups, train)
                    )
                except optuna.TrialPruned:
                    trial.set_user_attr("pruned_in_fold", fold)
                    trial.set_user_attr("cv_scores", scores)
                    raise
                scores.append(float(scorer(fold_model, self.X[test], self.y[test])))
        trial.set_user_attr("cv_scores", scores)
        score = float(np.mean(scores))
        return (score, latency) if self.multi_objective else score

    def _add_pruning(self, model, prefix, key, fold):
        params = model.get_params()
        callbacks = params[f"{prefix}callbacks"]
        if callbacks is not None and not isinstance(callbacks, (list, tuple)):
            raise ValueError(
                f"pruning adds a callback to the network's callbacks list; got "
                f"{prefix}callbacks={callbacks!r} (use a list, or disable pruning)"
            )
        step_offset = fold * int(params[f"{prefix}max_epochs"])
        pruning = PruningCallback(key, monitor=self.monitor, step_offset=step_offset)
        model.set_params(
            **{f"{prefix}callbacks": [*(callbacks or []), (PRUNING_CALLBACK, pruning)]}
        )

    def _infeasibility(self, model) -> str | None:
        """Why the voting windows of ``model`` do not fit the segments, or None."""
        if not isinstance(model, ContactClassifier):
            return None
        _, n_predictions, stride = model.component("vote").check_params()
        windows = model.component("windows")
        windows.schedule()  # invalid geometry is a user error: raise it
        try:
            windows.schedule(n_windows=n_predictions, step=stride).check(
                self.X.shape[-1], f"vote.n_predictions={n_predictions}")
        except ValueError as error:
            return str(error)
        return None


# -- workers ----------------------------------------------------------------------------------
def _work(study, objective, n_trials, *, deadline=None, callbacks=()):
    """Run trials until the study holds ``n_trials`` complete or pruned trials.

    Optuna's own mechanisms: ``MaxTrialsCallback`` stops this worker once the study (all
    workers) holds enough finished trials, the storage's heartbeat marks the trials of
    dead workers failed when the next trial starts. Concurrent workers may therefore end
    the study with up to ``n_workers - 1`` trials more than asked (they do not wait for
    each other); a single worker runs exactly the missing ones.
    """
    finished = _n_finished(study)
    if finished >= n_trials:
        return
    timeout = None if deadline is None else max(0.0, deadline - time.time())
    stop = optuna.study.MaxTrialsCallback(n_trials, states=_FINISHED)
    study.optimize(objective, n_trials=n_trials - finished, timeout=timeout,
                   callbacks=[stop, *callbacks])


_FINISHED = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)


def _n_finished(study) -> int:
    return len(study.get_trials(deepcopy=False, states=_FINISHED))


def _sampler(sampler, random_state, offset):
    if sampler is not None:
        return sampler
    return optuna.samplers.TPESampler(seed=seed_from(random_state, offset))


def _worker_main(spec):
    """Entry point of a worker process (see :func:`tune`)."""
    import torch

    torch.set_num_threads(spec["torch_threads"])
    with quiet_optuna():
        storage = make_storage(spec["storage"], heartbeat_interval=spec["heartbeat_interval"],
                               grace_period=spec["grace_period"])
        sampler = spec["sampler"]
        if sampler is not None:
            sampler.reseed_rng()  # copies of one sampler would propose identical trials
        study = optuna.load_study(
            study_name=spec["study_name"], storage=storage,
            sampler=_sampler(sampler, spec["random_state"], spec["seed_offset"]),
            pruner=spec["pruner"],
        )
        _work(study, spec["objective"], spec["n_trials"], deadline=spec["deadline"])


class _Progress:
    """A tqdm bar over the study's finished trials (all workers), with the best value."""

    def __init__(self, study, n_trials, enabled):
        self.study = study
        self.bar = None
        if enabled:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=n_trials, desc=f"tuning {study.study_name}", unit="trial")
            self.refresh()

    def refresh(self, *_):
        if self.bar is None:
            return
        counts = trial_counts(self.study)
        self.bar.n = min(counts["COMPLETE"] + counts["PRUNED"], self.bar.total)
        postfix = {"pruned": counts["PRUNED"], "running": counts["RUNNING"]}
        if counts["COMPLETE"] and len(self.study.directions) == 1:
            postfix["best"] = f"{self.study.best_value:.4f}"
        self.bar.set_postfix(postfix, refresh=False)
        self.bar.refresh()

    def close(self):
        if self.bar is not None:
            self.refresh()
            self.bar.close()


def _run_workers(spec, n_workers, progress, n_threads):
    context = multiprocessing.get_context("spawn")
    threads = n_threads or threads_per_worker(n_workers)
    processes = []
    for worker in range(n_workers):
        worker_spec = dict(spec, torch_threads=threads,
                           seed_offset=spec["seed_offset"] + 7919 * (worker + 1))
        process = context.Process(target=_worker_main, args=(worker_spec,),
                                  name=f"skcontact-tune-{worker}")
        process.start()
        processes.append(process)
    try:
        while any(process.is_alive() for process in processes):
            progress.refresh()
            time.sleep(0.5)
    except BaseException:
        for process in processes:
            process.terminate()
        raise
    finally:
        for process in processes:
            process.join()
    failed = [p.exitcode for p in processes if p.exitcode != 0]
    if failed:
        raise RuntimeError(
            f"{len(failed)} of {n_workers} tuning workers failed (exit codes {failed}); their "
            "tracebacks are above. Finished trials are kept in the study: run again to resume"
        )


# -- the driver -------------------------------------------------------------------------------
@dataclass
class TuningResult:
    """What :func:`tune` returns.

    Attributes
    ----------
    study : optuna.Study
        The study (reload it later with ``optuna.load_study``).
    best_trial : optuna.trial.FrozenTrial
        The best trial; with two objectives, the Pareto-optimal trial refitted (highest
        score, then lowest latency, unless ``refit`` chose another).
    best_params : dict
        Its parameters, ready for ``estimator.set_params(**best_params)``.
    best_estimator : estimator or None
        A clone of the estimator with ``best_params``, refitted on all data (None if
        ``refit=False``).
    pareto_front : list of FrozenTrial
        Pareto-optimal trials (score vs latency) sorted by latency; ``[best_trial]`` for a
        single objective.
    wall_time_s : float
        Seconds spent in :func:`tune` (trials and refit).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.tuning import VOTE_SPACE, Run, Scoring, tune
    >>> X = np.zeros((12, 3, 100), dtype="float32")
    >>> y, groups = np.repeat(["a", "b"], 6), np.repeat(np.arange(6), 2)
    >>> result = tune(ContactClassifier(estimator=DummyClassifier()), X, y, groups,
    ...               space=VOTE_SPACE, scoring=Scoring(cv=2),
    ...               run=Run(n_trials=2, random_state=0, progress=False))
    >>> len(result.study.trials), result.pareto_front == [result.best_trial]
    (2, True)
    >>> result.best_estimator.vote_.n_predictions == result.best_params["vote__n_predictions"]
    True
    """

    study: optuna.Study
    best_trial: optuna.trial.FrozenTrial
    best_params: dict
    best_estimator: object = None
    pareto_front: list = field(default_factory=list)
    wall_time_s: float = 0.0

    def summary(self) -> str:
        """A printable report: trial counts, the best trial and (two objectives) the front."""
        counts = trial_counts(self.study)
        infeasible = sum("infeasible" in t.user_attrs for t in self.study.get_trials(
            deepcopy=False, states=(optuna.trial.TrialState.PRUNED,)))
        lines = [
            f"study {self.study.study_name!r}: {counts['COMPLETE']} complete, "
            f"{counts['PRUNED']} pruned ({infeasible} infeasible), {counts['FAIL']} failed, "
            f"{counts['RUNNING']} running; {self.wall_time_s:.1f} s",
            _describe(self.best_trial, "best trial"),
        ]
        lines += [f"    {name} = {value!r}" for name, value in sorted(self.best_params.items())]
        if len(self.study.directions) > 1:
            lines.append(f"Pareto front (score vs decision latency), {len(self.pareto_front)} "
                         "trials:")
            lines += ["  " + _describe(trial, "trial") for trial in self.pareto_front]
        return "\n".join(lines)


def _describe(trial, label):
    scores = trial.user_attrs.get("cv_scores", [])
    spread = f" ± {np.std(scores):.4f} over {len(scores)} folds" if scores else ""
    latency = trial.user_attrs.get("latency_ms")
    latency = "" if latency is None else f", decision latency {latency:g} ms"
    return f"{label} #{trial.number}: score {trial.values[0]:.4f}{spread}{latency}"


def _infer_space(estimator):
    if isinstance(estimator, ContactClassifier):
        network_class = type(estimator.component("estimator"))
        for model, model_class in MODELS.items():
            if network_class is model_class:
                return default_space(model)
    raise ValueError(
        "space is required unless the estimator is a ContactClassifier around one of "
        f"{[cls.__name__ for cls in MODELS.values()]} (got {type(estimator).__name__}); "
        "see skcontact.tuning.default_space"
    )


def _default_refit_trial(study):
    if len(study.directions) == 1:
        return study.best_trial
    return min(study.best_trials, key=lambda t: (-t.values[0], t.values[1], t.number))


def tune(
    estimator, X, y, groups=None, *, space=None, scoring=None, storage=None, run=None,
    refit=True,
):
    """Tune windowing, network and voting jointly with an Optuna study.

    Every trial draws parameters from ``space``, sets them on a clone of ``estimator`` and
    scores it by grouped cross-validation on recordings (:func:`cv_score`'s folds); the
    networks' per-epoch validation accuracy is reported to the trial, and the pruner stops
    trials that fall behind. The study lives in ``storage``: run ``tune`` again with the
    same storage and study name to resume it (``run.n_trials`` counts the study's complete
    and pruned trials, old ones included), or start it from several processes or machines
    at once. Finally the best parameters are refitted on all contacts.

    What to search is given as arguments; the other settings come in three groups
    (:mod:`skcontact.tuning.settings`): how a trial is scored, where the study lives and
    how it runs.

    Parameters
    ----------
    estimator : ContactClassifier or estimator
        The pipeline to tune; components and parameters not in ``space`` stay as given.
        A ``random_state=None`` is replaced by ``run.random_state`` so that every trial
        trains with the same seed.
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
    y : array-like of shape (n_contacts,)
    groups : array-like of shape (n_contacts,)
        Recording of each contact: the folds and the networks' early-stopping splits hold
        out whole recordings. Required unless ``scoring.cv`` is a splitter.
    space : dict or None
        ``{parameter: optuna distribution}``; None means
        :func:`~skcontact.tuning.default_space` of the estimator's network.
    scoring : Scoring or None, default=None
        How a trial is scored: ``scoring``, ``cv``, ``monitor``, ``multi_objective``
        (:class:`~skcontact.tuning.Scoring`; None: its defaults, contact accuracy over 5
        grouped folds).
    storage : StudyStorage or None, default=None
        Where the study lives: ``storage``, ``study_name``, ``heartbeat_interval``,
        ``grace_period`` (:class:`~skcontact.tuning.StudyStorage`; None: in memory).
    run : Run or None, default=None
        How it runs: ``n_trials``, ``timeout``, ``n_workers``, ``n_threads``, ``sampler``,
        ``pruner``, ``progress``, ``random_state`` (:class:`~skcontact.tuning.Run`; None:
        its defaults, 20 trials in this process).
    refit : bool or callable, default=True
        Refit the best trial on all data; a callable ``refit(study) -> FrozenTrial``
        picks the trial (e.g. a point of the Pareto front).

    Returns
    -------
    TuningResult
        ``study``, ``best_trial``, ``best_params``, ``best_estimator``, ``pareto_front``,
        ``wall_time_s`` and a printable :meth:`~TuningResult.summary`.

    Raises
    ------
    ~skcontact.tuning.storage.StudyStorageError
        (a ValueError) If the storage cannot be opened or read, e.g. a damaged SQLite file.
    ValueError
        If a setting is invalid, several workers have no storage to share, a
        multi-objective study has a pruner, or the study exists with other directions.
    TypeError
        If ``scoring``, ``storage`` or ``run`` is not its group of settings.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import ContactClassifier, ContactWindows, GRUClassifier
    >>> from skcontact.tuning import Run, Scoring, tune, VOTE_SPACE
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(24, 4, 100)).astype("float32")
    >>> y, groups = np.repeat(["human", "pvc"], 12), np.repeat(np.arange(8), 3)
    >>> X[y == "pvc", 0, 40:] += 1.0
    >>> clf = ContactClassifier(windows=ContactWindows(step=4), estimator=GRUClassifier(
    ...     module__hidden_size=8, module__num_layers=1, max_epochs=3, verbose=0))
    >>> result = tune(clf, X, y, groups, space=VOTE_SPACE, scoring=Scoring(cv=2),
    ...               run=Run(n_trials=3, random_state=0, progress=False))
    >>> len(result.study.trials), sorted(result.best_params)
    (3, ['vote__kind', 'vote__n_predictions'])
    >>> result.best_estimator.predict(X[:2]).shape
    (2,)
    """
    start = time.monotonic()
    scoring = check_settings(scoring, Scoring, "scoring")
    storage = check_settings(storage, StudyStorage, "storage")
    run = check_settings(run, Run, "run")
    if space is None:
        space = _infer_space(estimator)
    if scoring.multi_objective and not isinstance(
            run.pruner, (type(None), optuna.pruners.NopPruner)):
        raise ValueError("Scoring(multi_objective=True) cannot prune (Optuna prunes "
                         "single-objective trials only): pass Run(pruner=None), got "
                         f"{run.pruner!r}")
    estimator = _seeded(clone(estimator), run.random_state)
    pruner = (optuna.pruners.NopPruner() if scoring.multi_objective
              else (run.pruner or default_pruner()))
    objective = TrialObjective(estimator, X, y, groups, space, scoring=scoring,
                               prune=not isinstance(pruner, optuna.pruners.NopPruner))
    storage_object = make_storage(storage.storage,
                                  heartbeat_interval=storage.heartbeat_interval,
                                  grace_period=storage.grace_period)
    if run.n_workers > 1 and storage_object is None:
        raise ValueError("Run(n_workers > 1) needs a storage the workers share, e.g. "
                         "storage=StudyStorage('sqlite:///study.db')")
    deadline = None if run.timeout is None else time.time() + float(run.timeout)
    with quiet_optuna(), torch_threads(run.n_threads):
        study = open_study(storage_object, storage.study_name, directions=scoring.directions,
                           sampler=_sampler(run.sampler, run.random_state, 0), pruner=pruner)
        _check_directions(study, scoring)
        existing = len(study.get_trials(deepcopy=False))
        if existing and run.sampler is None:
            study.sampler = _sampler(None, run.random_state, existing)
        bar = _Progress(study, run.n_trials, run.progress)
        try:
            if run.n_workers == 1:
                _work(study, objective, run.n_trials, deadline=deadline,
                      callbacks=[bar.refresh])
            else:
                spec = {
                    "storage": (storage.storage if isinstance(storage.storage, str)
                                else storage_object),
                    "heartbeat_interval": storage.heartbeat_interval,
                    "grace_period": storage.grace_period,
                    "study_name": study.study_name, "objective": objective,
                    "n_trials": run.n_trials, "sampler": run.sampler, "pruner": pruner,
                    "random_state": run.random_state, "seed_offset": existing,
                    "deadline": deadline,
                }
                _run_workers(spec, run.n_workers, bar, run.n_threads)
        finally:
            bar.close()
        return _result(study, estimator, X, y, groups, refit, start)


def _seeded(estimator, random_state):
    """``estimator`` with ``random_state`` where its own is None."""
    params = estimator.get_params(deep=False)
    if "random_state" in params and params["random_state"] is None:
        estimator.set_params(random_state=random_state)
    return estimator


def _check_directions(study, scoring) -> None:
    directions = [d.name.lower() for d in study.directions]
    if directions != scoring.directions:
        raise ValueError(
            f"study {study.study_name!r} exists with directions {directions}, not "
            f"{scoring.directions} (Scoring(multi_objective={scoring.multi_objective})); "
            "choose another study_name"
        )


def _result(study, estimator, X, y, groups, refit, start):
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if not complete:
        raise RuntimeError(
            f"study {study.study_name!r} has no complete trial (all pruned or failed): widen "
            "the space, relax the pruner or run more trials"
        )
    chosen = refit(study) if callable(refit) else _default_refit_trial(study)
    best_params = dict(chosen.params)
    best_estimator = None
    if refit:
        X, y, groups = check_contact_arrays(X, y, groups)
        best_estimator = fit_with_groups(clone(estimator).set_params(**best_params), X, y, groups)
    if len(study.directions) == 1:
        front = [chosen]
    else:
        front = sorted(study.best_trials, key=lambda t: (t.values[1], -t.values[0]))
    return TuningResult(
        study=study, best_trial=chosen, best_params=best_params,
        best_estimator=best_estimator, pareto_front=front,
        wall_time_s=time.monotonic() - start,
    )
