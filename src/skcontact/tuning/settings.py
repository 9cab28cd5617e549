"""The settings of a study, in three groups: how a trial is scored, where the study lives,
how it runs.

:func:`~skcontact.tuning.tune` takes what to search (the estimator, the data, ``space``,
``refit``) as arguments and everything else grouped: ``scoring=Scoring(...)``,
``storage=StudyStorage(...)``, ``run=Run(...)`` (None: a group's defaults). Each group
is a frozen dataclass that checks its values when it is made, so a wrong value fails at
once, naming the setting.
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Integral, Real

from ..utils import check_int, check_threads
from .storage import GRACE_PERIOD, HEARTBEAT_INTERVAL


@dataclass(frozen=True)
class Scoring:
    """How a trial is scored and what it reports for pruning.

    Parameters
    ----------
    scoring : str, callable or None, default=None
        A scikit-learn scorer; None uses the estimator's ``score`` (contact accuracy).
    cv : int or splitter, default=5
        Folds of the grouped cross-validation over recordings (``StratifiedGroupKFold``,
        see :func:`~skcontact.evaluation.cv_splits`; needs ``groups``) or a splitter.
    monitor : str, default="valid_acc"
        The networks' per-epoch history column reported to the pruner (``valid_loss`` is
        reported negated, so that higher is better as for the score).
    multi_objective : bool, default=False
        Maximise the score and minimise the decision latency
        (:meth:`~skcontact.ContactClassifier.decision_latency_ms`: Δoffset and N_p).
        Optuna cannot prune multi-objective trials, so the run's ``pruner`` must be None
        or a ``NopPruner``.

    Examples
    --------
    >>> Scoring("f1_macro", cv=3)
    Scoring(scoring='f1_macro', cv=3, monitor='valid_acc', multi_objective=False)
    >>> Scoring(monitor="")
    Traceback (most recent call last):
    ...
    ValueError: Scoring(monitor=) must be a history column name, got ''
    """

    scoring: object = None
    cv: object = 5
    monitor: str = "valid_acc"
    multi_objective: bool = False

    def __post_init__(self):
        if not isinstance(self.monitor, str) or not self.monitor:
            raise ValueError(
                f"Scoring(monitor=) must be a history column name, got {self.monitor!r}")
        if not isinstance(self.multi_objective, bool):
            raise ValueError(
                f"Scoring(multi_objective=) must be True or False, got {self.multi_objective!r}")

    @property
    def directions(self) -> list[str]:
        """The study's directions: the score maximised, then (multi-objective) the decision
        latency minimised.

        Examples
        --------
        >>> Scoring(multi_objective=True).directions
        ['maximize', 'minimize']
        """
        return ["maximize", "minimize"] if self.multi_objective else ["maximize"]


@dataclass(frozen=True)
class StudyStorage:
    """Where the study lives.

    Parameters
    ----------
    storage : str, optuna storage or None, default=None
        None keeps the study in memory. A URL (``sqlite:///study.db``,
        ``postgresql://...``) gets heartbeats (see :mod:`skcontact.tuning.storage`): run
        ``tune`` again with the same storage and ``study_name`` to resume the study, or
        from several processes or machines at once to share it.
    study_name : str or None, default=None
        Name of the study in ``storage`` (created if missing, else resumed).
    heartbeat_interval, grace_period : int or None, default=10, 30
        Seconds between heartbeats of a running trial, and of silence after which it is
        marked failed (a killed worker); only for URL storages (see
        :func:`~skcontact.tuning.make_storage`: ``heartbeat_interval=None`` disables them).

    Examples
    --------
    >>> StudyStorage("sqlite:///study.db", study_name="gru").grace_period
    30
    """

    storage: object = None
    study_name: str | None = None
    heartbeat_interval: int = HEARTBEAT_INTERVAL
    grace_period: int = GRACE_PERIOD

    def __post_init__(self):
        if self.study_name is not None and not isinstance(self.study_name, str):
            raise ValueError(
                f"StudyStorage(study_name=) must be a str or None, got {self.study_name!r}")
        for name in ("heartbeat_interval", "grace_period"):
            if getattr(self, name) is not None:
                check_int(getattr(self, name), f"StudyStorage({name}=)", minimum=1)


@dataclass(frozen=True)
class Run:
    """How the study runs: how many trials, drawn and pruned how, in how many processes.

    Parameters
    ----------
    n_trials : int, default=20
        Complete or pruned trials the study should hold when ``tune`` returns (old ones of
        a resumed study included; with several workers, possibly up to ``n_workers - 1``
        more: they do not wait for each other).
    timeout : float or None, default=None
        Stop starting new trials after this many seconds.
    n_workers : int, default=1
        Worker processes sharing the study (needs a storage). Scripts that start workers
        need the usual ``if __name__ == "__main__":`` guard (processes are spawned).
    n_threads : int or None, default=None
        Torch threads per worker (and for the refit): None leaves the current setting
        with one worker and gives each of several workers ``cpu_count // n_workers``.
        Small networks often train fastest on one thread, much faster on a busy machine.
    sampler : optuna sampler or None, default=None
        None: ``TPESampler`` seeded from ``random_state`` (and the worker index and the
        number of trials already in the study, so resumed runs and parallel workers
        propose distinct trials).
    pruner : optuna pruner or None, default=None
        None: :func:`~skcontact.tuning.default_pruner`; ``optuna.pruners.NopPruner()``
        disables pruning (and the per-epoch reports).
    progress : bool, default=True
        Show a progress bar (Optuna's per-trial log lines are silenced while tuning).
    random_state : int, RandomState or None, default=None
        Seeds the sampler, and the estimator when its own ``random_state`` is None (so
        that every trial trains with the same seed).

    Examples
    --------
    >>> Run(n_trials=40, random_state=0).n_workers
    1
    >>> Run(n_trials=0)
    Traceback (most recent call last):
    ...
    ValueError: Run(n_trials=) must be a positive int, got 0
    """

    n_trials: int = 20
    timeout: float | None = None
    n_workers: int = 1
    n_threads: int | None = None
    sampler: object = None
    pruner: object = None
    progress: bool = True
    random_state: object = None

    def __post_init__(self):
        for name in ("n_trials", "n_workers"):
            value = getattr(self, name)
            if not isinstance(value, Integral) or value < 1:
                raise ValueError(f"Run({name}=) must be a positive int, got {value!r}")
        if self.timeout is not None and (
                not isinstance(self.timeout, Real) or not self.timeout >= 0):
            raise ValueError(
                f"Run(timeout=) must be a number of seconds >= 0 or None, got {self.timeout!r}")
        check_threads(self.n_threads, "Run(n_threads=)")


def check_settings(value, kind, name: str):
    """``value`` if it is a ``kind`` (one group of settings), ``kind()`` (its defaults) for
    None, else a TypeError that names the parameter and shows how to pass it.

    Examples
    --------
    >>> check_settings(None, Run, "run").n_trials
    20
    >>> check_settings("f1_macro", Scoring, "scoring")
    Traceback (most recent call last):
    ...
    TypeError: scoring must be Scoring(...) or None, got 'f1_macro': try scoring=Scoring('f1_macro')
    """
    if value is None:
        return kind()
    if isinstance(value, kind):
        return value
    raise TypeError(f"{name} must be {kind.__name__}(...) or None, got {value!r}: "
                    f"try {name}={kind.__name__}({value!r})")
