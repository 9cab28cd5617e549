"""Pruning of Optuna trials from a skorch network's per-epoch validation scores.

The callback's only parameters are plain values (a registry key, a history column, a step
offset), so it survives :func:`sklearn.base.clone` — which every search and
:class:`~skcontact.ContactClassifier` apply to their estimator — and pickling. The trial
itself stays in a process-local registry (:func:`register_trial`), looked up by key at
every epoch.
"""

from __future__ import annotations

import contextlib

import optuna
from skorch.callbacks import Callback

_TRIALS: dict[str, optuna.trial.Trial] = {}


@contextlib.contextmanager
def register_trial(trial):
    """Make ``trial`` reachable to :class:`PruningCallback` under a key, inside the block.

    Parameters
    ----------
    trial : optuna.trial.Trial or optuna.trial.FixedTrial
        A single-objective trial (Optuna does not prune multi-objective trials).

    Yields
    ------
    str
        The key to give :class:`PruningCallback`: ``"<study name>#<trial number>"``.

    Examples
    --------
    >>> import optuna
    >>> optuna.logging.set_verbosity(optuna.logging.WARNING)
    >>> study = optuna.create_study(study_name="demo", direction="maximize")
    >>> trial = study.ask()
    >>> with register_trial(trial) as key:
    ...     print(key)
    demo#0
    """
    study = getattr(trial, "study", None)  # a FixedTrial has none (and never prunes)
    key = f"{study.study_name if study else f'fixed-{id(trial)}'}#{trial.number}"
    if key in _TRIALS and _TRIALS[key] is not trial:
        raise ValueError(f"another trial is registered under {key!r} in this process")
    _TRIALS[key] = trial
    try:
        yield key
    finally:
        _TRIALS.pop(key, None)


class PruningCallback(Callback):
    """Report a per-epoch score of a skorch network to an Optuna trial; prune on request.

    At the end of every epoch the callback reads ``net.history[-1, monitor]``, reports it
    to the trial registered under ``trial_key`` at step ``step_offset + epoch index`` and
    raises :class:`optuna.TrialPruned` when the study's pruner says so. Inside a grouped
    cross-validation, fold ``k`` uses ``step_offset = k * max_epochs``: every fold's epochs
    get their own steps, so the pruner compares trials fold by fold, epoch by epoch.

    Pruners compare reported values in the study's direction, so a score the study
    minimises while the study maximises (a loss in an accuracy study) is reported negated:
    ``lower_is_better=True`` reports ``-valid_loss``.

    Parameters
    ----------
    trial_key : str
        Key of the trial, from :func:`register_trial` (in the process that trains).
    monitor : str, default="valid_acc"
        History column to report; ``valid_*`` columns need validation data (a
        :class:`~skcontact.ContactClassifier` with ``validation_fraction`` set, or a
        network's ``train_split``).
    step_offset : int, default=0
        Added to the 0-based epoch index to give the reported step.
    lower_is_better : bool or None, default=None
        Report the negated value; None means True for a monitor ending in ``_loss``.

    Examples
    --------
    >>> import numpy as np, optuna
    >>> from skcontact import GRUClassifier
    >>> optuna.logging.set_verbosity(optuna.logging.WARNING)
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(60, 3, 10)).astype("float32")
    >>> y = (X[:, 0].mean(axis=1) > 0).astype(int)
    >>> study = optuna.create_study(direction="maximize")
    >>> trial = study.ask()
    >>> with register_trial(trial) as key:
    ...     net = GRUClassifier(module__hidden_size=4, max_epochs=3, verbose=0,
    ...                         callbacks=[("prune", PruningCallback(key))]).fit(X, y)
    >>> sorted(study.trials[0].intermediate_values)
    [0, 1, 2]
    """

    def __init__(self, trial_key, monitor="valid_acc", step_offset=0, lower_is_better=None):
        self.trial_key = trial_key
        self.monitor = monitor
        self.step_offset = step_offset
        self.lower_is_better = lower_is_better

    def _trial(self):
        try:
            return _TRIALS[self.trial_key]
        except KeyError:
            raise RuntimeError(
                f"PruningCallback: no trial is registered under trial_key={self.trial_key!r} "
                "in this process (use skcontact.tuning.register_trial in the process that "
                "trains the network)"
            ) from None

    def on_train_begin(self, net, X=None, y=None, **kwargs):
        self._trial()  # fail before the first epoch, not after it

    def on_epoch_end(self, net, dataset_train=None, dataset_valid=None, **kwargs):
        trial = self._trial()
        row = net.history[-1]
        if self.monitor not in row:
            raise ValueError(
                f"PruningCallback: monitor={self.monitor!r} is not in the network's history "
                f"(columns: {sorted(row)}); validation scores need validation data "
                "(ContactClassifier's validation_fraction or the network's train_split)"
            )
        step = int(self.step_offset) + len(net.history) - 1
        negate = (self.monitor.endswith("_loss") if self.lower_is_better is None
                  else self.lower_is_better)
        trial.report(-float(row[self.monitor]) if negate else float(row[self.monitor]), step)
        if trial.should_prune():
            raise optuna.TrialPruned(
                f"{self.monitor}={row[self.monitor]:.4g} at step {step} (epoch "
                f"{len(net.history)}) judged unpromising by the pruner"
            )
