"""Tune windowing, network and voting jointly with an Optuna study (resumable, parallel).

The study lives in --storage (a SQLite file by default): run the same command again to
resume it, or start it several times (or with --n-workers) to share it; any Optuna RDB
URL (postgresql://...) lets workers on many machines share one study. Watch it with
``optuna-dashboard <storage>``. The best pipeline is refitted on all contacts and written
to --output as best_params.json (rebuild the unfitted pipeline with
skcontact.tuning.load_pipeline) and best_model.skc (load it with skcontact.load; no
pickle).
"""

from __future__ import annotations

import argparse

import numpy as np

from .quick import QUICK_EPOCHS, QUICK_NOTE, QUICK_RECORDINGS_PER_CLASS

#: Settings of --quick: a tiny subset of the data, few epochs and trials.
QUICK = {"max_epochs": QUICK_EPOCHS, "patience": 1, "cv": 2, "n_trials": 3}
DEFAULTS = {"max_epochs": 50, "patience": 10, "cv": 5, "n_trials": 50}


def _model_name(text: str) -> str:
    """--model's value as the registry names it (``GRU`` -> ``gru``); unknown names are
    left for argparse's choices to refuse."""
    from .. import registry

    try:
        return registry.spec(text, role="paper").name
    except ValueError:
        return text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from .. import registry

    parser.add_argument("--model", choices=registry.names("paper"), default="convtran",
                        type=_model_name,
                        help="window-level network, any case (default: convtran)")
    parser.add_argument("--n-trials", type=int, default=None,
                        help="complete or pruned trials the study should hold "
                             f"(default {DEFAULTS['n_trials']}, --quick {QUICK['n_trials']})")
    parser.add_argument("--storage", default="sqlite:///skcontact-tune.db",
                        help="Optuna storage URL (default: sqlite:///skcontact-tune.db)")
    parser.add_argument("--study-name", default=None,
                        help="study to create or resume (default: skcontact-<model>[-quick])")
    parser.add_argument("--n-workers", type=int, default=1,
                        help="worker processes sharing the study (default 1)")
    parser.add_argument("--cv", type=int, default=None,
                        help="grouped cross-validation folds over recordings "
                             f"(default {DEFAULTS['cv']}, --quick {QUICK['cv']})")
    parser.add_argument("--max-epochs", type=int, default=None,
                        help=f"epochs per fit (default {DEFAULTS['max_epochs']}, "
                             f"--quick {QUICK['max_epochs']})")
    parser.add_argument("--patience", type=int, default=None,
                        help="early-stopping patience in epochs "
                             f"(default {DEFAULTS['patience']}, --quick {QUICK['patience']})")
    parser.add_argument("--multi-objective", action="store_true",
                        help="maximise accuracy and minimise decision latency; print the "
                             "Pareto front (no pruning)")
    parser.add_argument("--no-pruning", action="store_true", help="train every trial fully")
    parser.add_argument("--timeout", type=float, default=None,
                        help="start no new trial after this many seconds")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--data", default=None,
                        help="a .npz file with arrays X (n, channels, time), y, groups "
                             "(default: the built-in Panda contact set, training split)")
    parser.add_argument("--quick", action="store_true",
                        help=f"a tiny subset ({QUICK_RECORDINGS_PER_CLASS} recordings per "
                             "class), few epochs and trials: a smoke test")
    parser.add_argument("--output", default=None,
                        help="directory for best_params.json and best_model.skc "
                             "(default: <study-name>-best)")
    parser.add_argument("--threads", type=int, default=None,
                        help="torch threads per worker (default: torch's choice with one "
                             "worker, cores / workers with several); 1 is often fastest "
                             "for these small networks on a busy machine")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def load_data(path):
    """``X, y, groups`` from a .npz file, or the built-in set's training split."""
    if path is not None:
        from ..utils import NPZ_READ_ERRORS

        try:
            with np.load(path, allow_pickle=False) as data:
                files = set(getattr(data, "files", ()))
                missing = {"X", "y", "groups"} - files
                if not missing:
                    return data["X"], data["y"], data["groups"]
        except FileNotFoundError:
            raise
        except NPZ_READ_ERRORS as error:
            raise ValueError(f"--data {path}: not a readable .npz file of arrays X, y, groups "
                             f"({type(error).__name__})") from None
        raise ValueError(f"--data {path}: missing arrays {sorted(missing)} "
                         "(needs X, y and groups)")
    from ..datasets import load_panda_contacts

    try:
        contacts = load_panda_contacts(split="train")
    except FileNotFoundError as error:
        raise FileNotFoundError(
            f"{error}; or pass --data FILE.npz with arrays X, y and groups"
        ) from None
    return contacts.X, contacts.y, contacts.groups


def run(args) -> int:
    from ..tuning import (  # needs Optuna
        Run,
        Scoring,
        StudyStorage,
        default_space,
        export_best,
        paper_pipeline,
        tune,
    )

    settings = {**(QUICK if args.quick else DEFAULTS)}
    for name in ("n_trials", "cv", "max_epochs", "patience"):
        if getattr(args, name) is not None:
            settings[name] = getattr(args, name)
    X, y, groups = load_data(args.data)
    if args.quick:
        from ..datasets import sample_recordings

        print(QUICK_NOTE)
        keep = sample_recordings(y, groups, QUICK_RECORDINGS_PER_CLASS, args.seed)
        X, y, groups = X[keep], y[keep], groups[keep]
    study_name = args.study_name or "-".join(
        ["skcontact", args.model] + ["quick"] * args.quick + ["latency"] * args.multi_objective
    )
    print(f"data: {len(X)} contacts from {len(np.unique(groups))} recordings, classes "
          f"{np.unique(y).tolist()}, segments {X.shape[1:]}")
    print(f"study {study_name!r} in {args.storage}: {args.model}, {settings['n_trials']} "
          f"trials, {settings['cv']}-fold grouped CV, up to {settings['max_epochs']} epochs, "
          f"{args.n_workers} worker(s), pruning "
          f"{'off' if args.no_pruning or args.multi_objective else 'on'}")
    from optuna.pruners import NopPruner

    estimator = paper_pipeline(args.model, max_epochs=settings["max_epochs"],
                               patience=settings["patience"], verbose=0)
    result = tune(
        estimator, X, y, groups, space=default_space(args.model),
        scoring=Scoring(cv=settings["cv"], multi_objective=args.multi_objective),
        storage=StudyStorage(args.storage, study_name=study_name),
        run=Run(n_trials=settings["n_trials"], timeout=args.timeout,
                n_workers=args.n_workers, n_threads=args.threads,
                pruner=NopPruner() if args.no_pruning else None,
                progress=not args.no_progress, random_state=args.seed),
    )
    print(result.summary())
    paths = export_best(result, args.output or f"{study_name}-best")
    print(f"best pipeline: {paths['params']} (parameters) and {paths['model']} (fitted; "
          "load it with skcontact.load)")
    print(f"dashboard: optuna-dashboard {args.storage}")
    return 0
