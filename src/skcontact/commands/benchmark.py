"""Reproduce the paper's experiments on the built-in data set, beside baselines.

Part ``paper`` (trained on the built-in training recordings, scored on the test ones):

1. the preprocessing grid — fixed vs sliding windows × Δoffset × Δstep — for LSTM, GRU and
   ConvTran, one fit per configuration (seed 0);
2. model selection without the test recordings: per model, the configurations with the best
   accuracy on the early-stopping validation recordings are cross-validated by recording
   on the training recordings; the best (configuration, voting rule) by out-of-fold
   accuracy wins;
3. the selected configurations refitted with several seeds: voting comparison (soft /
   hard × N_p), best-model table, per-class table and confusion matrix of the best model;
4. the baselines (sktime classifiers, the fast MiniRocket, a class-prior floor) on the
   windows of the best network's configuration, each under its own voting rule chosen by
   the same grouped cross-validation.

Part ``uea``: the three networks beside MiniRocket (fast path and sktime's) and sktime's
ConvTran on sktime's BasicMotions and JapaneseVowels (their own train/test splits):
accuracy, fit and predict time.

Every fit gets the same training budget of window presentations (``--budget``): epochs =
budget / training windows, within [min, max] epochs, with early stopping on recordings
held out of the training set. Each part writes CSV and PNG files and a markdown summary
into ``--out``.
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

#: Window presentations per fit (epochs x training windows) in the full run.
BUDGET = 40_000
#: Epoch bounds per fit: sliding Δstep = 1 sets (~13k windows) get 3, fixed windows 150.
MIN_EPOCHS, MAX_EPOCHS = 3, 150
#: Networks of the paper with the paper's architecture; learning rate and batch size
#: chosen for the budget (ConvTran: the paper's lr 1e-4 at batch 512 barely moves in
#: ~300 updates, so lr 1e-3 at batch 128, as in ``skcontact demo``).
NETWORK_SETTINGS = {
    "LSTM": {"lr": 0.01, "batch_size": 128},
    "GRU": {"lr": 0.01, "batch_size": 128},
    "ConvTran": {"lr": 1e-3, "batch_size": 128},
}
#: N_p of the paper's voting comparison (selection picks among these × hard/soft); N_p = 1
#: (no voting) is reported beside them as the reference for "voting stabilises".
PAPER_VOTES = (8, 10, 12, 15)
VOTE_COUNTS = (1, *PAPER_VOTES)
PARTS = ("paper", "uea")


@dataclass
class Settings:
    """What one run does; :func:`settings` builds the full and the quick one."""

    models: tuple = ("LSTM", "GRU", "ConvTran")
    offsets_ms: tuple = (5, 15, 25, 50, 75, 100)
    steps: tuple = (1, 4)
    seeds: tuple = (0, 1, 2)
    budget: int = BUDGET
    min_epochs: int = MIN_EPOCHS
    max_epochs: int = MAX_EPOCHS
    shortlist: int = 2
    cv_folds: int = 3
    baselines: tuple = ("dummy", "minirocket", "arsenal", "knn-dtw", "summary",
                        "convtran-sktime")
    train_recordings: int | None = None
    test_recordings: int | None = None
    uea_sets: tuple = ("BasicMotions", "JapaneseVowels")
    uea_epochs: int = 50
    uea_seeds: tuple = (0, 1, 2)
    uea_minirocket: bool = True
    #: torch threads, set again before every fit: numba's OpenMP layer (MiniRocket,
    #: Arsenal) can change the OpenMP thread count that torch reads
    threads: int = 1
    #: Arsenal with 5 ensemble members of 1,000 MiniRocket kernels (make_baseline: 10)
    baseline_params: dict = field(
        default_factory=lambda: {"arsenal": {"estimator__n_estimators": 5}})


def settings(quick: bool, seeds: int | None = None, budget: int | None = None) -> Settings:
    """Full-run settings, or the quick smoke-test ones (tiny grid, few epochs, CI)."""
    chosen = Settings()
    if quick:
        chosen = replace(
            chosen, offsets_ms=(15,), steps=(4,), seeds=(0, 1), budget=300,
            min_epochs=1, max_epochs=2, shortlist=1, cv_folds=2,
            baselines=("dummy", "summary", "convtran-sktime"),
            baseline_params={"summary": {"randomforestclassifier__n_estimators": 10},
                             "convtran-sktime": {"estimator__num_epochs": 1}},
            train_recordings=12, test_recordings=6,
            uea_sets=("BasicMotions",), uea_epochs=2, uea_seeds=(0,), uea_minirocket=False,
        )
    if seeds is not None:
        chosen = replace(chosen, seeds=tuple(range(seeds)), uea_seeds=tuple(range(seeds)))
    if budget is not None:
        chosen = replace(chosen, budget=budget)
    return chosen


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--part", choices=(*PARTS, "all"), default="all",
                        help="which experiments (default: all)")
    parser.add_argument("--quick", action="store_true",
                        help="tiny grid, a few recordings and epochs: a smoke test (< 2 min)")
    parser.add_argument("--out", type=Path, default=Path("skcontact-benchmark"),
                        help="folder for CSV, PNG and markdown (default ./skcontact-benchmark)")
    parser.add_argument("--seeds", type=int, default=None,
                        help="seeds for the final fits (default 3; quick: 2)")
    parser.add_argument("--budget", type=int, default=None,
                        help=f"window presentations per fit (default {BUDGET})")
    parser.add_argument("--threads", type=int, default=1,
                        help="torch threads (default 1: on a busy 2-core machine two threads "
                             "trained 4-20x slower than one)")


def run(args) -> int:
    if args.seeds is not None and args.seeds < 1:
        raise ValueError(f"--seeds must be >= 1, got {args.seeds}")
    if args.budget is not None and args.budget < 1:
        raise ValueError(f"--budget must be >= 1, got {args.budget}")
    if args.threads < 1:
        raise ValueError(f"--threads must be >= 1, got {args.threads}")
    import matplotlib
    import torch

    torch.set_num_threads(args.threads)

    matplotlib.use("Agg")
    chosen = replace(settings(args.quick, args.seeds, args.budget), threads=args.threads)
    args.out.mkdir(parents=True, exist_ok=True)
    command = "skcontact benchmark" + (" --quick" if args.quick else "")
    parts = PARTS if args.part == "all" else (args.part,)
    for part in parts:
        start = time.perf_counter()
        written = (run_paper if part == "paper" else run_uea)(chosen, args.out, command)
        print(f"part {part}: {time.perf_counter() - start:.0f} s; wrote "
              + ", ".join(str(path) for path in written))
    return 0


# -- shared helpers ---------------------------------------------------------------------
def _environment(start_load: float, threads: int) -> str:
    import os

    import torch

    load = os.getloadavg()[0]
    return (f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}"
            f", torch {torch.__version__} ({threads} thread{'s' if threads > 1 else ''} per fit)"
            "; 1-minute load "
            f"average {start_load:.1f} at the start, {load:.1f} at the end (the machine is "
            "shared: times are wall-clock under that load)")


def _set_threads(settings: Settings) -> None:
    import torch

    torch.set_num_threads(settings.threads)


def _load_average() -> float:
    import os

    return os.getloadavg()[0]


def _epochs(settings: Settings, n_windows: int) -> int:
    return int(min(settings.max_epochs,
                   max(settings.min_epochs, math.ceil(settings.budget / max(n_windows, 1)))))


def _mean_std(values) -> str:
    import numpy as np

    values = np.asarray(values, dtype=float)
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{values.mean():.3f} ± {values.std(ddof=0):.3f}"


def _config_name(config: dict) -> str:
    if config["windows__mode"] == "fixed":
        return f"fixed Δo={config['windows__offset_ms']}"
    return f"sliding Δo={config['windows__offset_ms']} Δs={config['windows__step']}"


def _window_params(config: dict) -> dict:
    return {key.removeprefix("windows__"): value for key, value in config.items()}


# -- part "paper" -----------------------------------------------------------------------
@dataclass
class Fitted:
    """One fitted configuration and what it costs."""

    clf: object
    fit_s: float
    epochs: int
    epochs_run: int | None


def _network(name: str, epochs: int, seed: int):
    from .. import ConvTranClassifier, GRUClassifier, LSTMClassifier

    network = {"LSTM": LSTMClassifier, "GRU": GRUClassifier, "ConvTran": ConvTranClassifier}
    patience = max(3, epochs // 4)
    return network[name](max_epochs=epochs, patience=patience, verbose=0, random_state=seed,
                         **NETWORK_SETTINGS[name])


def _contact_classifier(config: dict, estimator, n_timepoints: int, seed: int,
                        validation_fraction=0.1):
    from .. import ContactClassifier, ContactWindows, MajorityVote
    from ..evaluation import max_n_predictions

    clf = ContactClassifier(windows=ContactWindows(**_window_params(config)),
                            estimator=estimator, validation_fraction=validation_fraction,
                            random_state=seed)
    n_vote = min(15, max_n_predictions(clf, n_timepoints))
    return clf.set_params(vote=MajorityVote(kind="hard", n_predictions=n_vote))


def _fit(model: str, config: dict, data, settings: Settings, seed: int) -> Fitted:
    """Fit a network (``model`` in NETWORK_SETTINGS) or a baseline (a name of BASELINES)."""
    from .. import ContactWindows
    from ..baselines import make_baseline

    n_windows = ContactWindows(**_window_params(config)).n_windows() * len(data.y)
    if model in NETWORK_SETTINGS:
        epochs = _epochs(settings, int(0.9 * n_windows))
        estimator = _network(model, epochs, seed)
    else:
        epochs = _epochs(settings, n_windows) if model == "convtran-sktime" else None
        params = dict(settings.baseline_params.get(model, {}))
        if epochs is not None:
            params.setdefault("estimator__num_epochs", epochs)
            epochs = params["estimator__num_epochs"]
        estimator = make_baseline(model, random_state=seed, **params)
    clf = _contact_classifier(config, estimator, data.X.shape[2], seed)
    _set_threads(settings)
    start = time.perf_counter()
    clf.fit(data.X, data.y, groups=data.groups)
    fit_s = time.perf_counter() - start
    history = getattr(clf.estimator_, "history", None)
    return Fitted(clf, fit_s, epochs, len(history) if history is not None else None)


def _vote_rows(clf, X, y, **columns) -> list[dict]:
    from ..evaluation import voting_table

    table = voting_table(clf, X, y, n_predictions=VOTE_COUNTS)
    return [{**columns, **row} for row in table.to_dict("records")]


def _best_rule(table, key: str = "accuracy"):
    """Best of the paper's voting rules in a table of (kind, n_predictions, accuracy) rows;
    ties go to the smaller N_p (lower latency), then to hard voting."""
    table = table[table.n_predictions.isin(PAPER_VOTES)]
    ranked = table.dropna(subset=[key]).sort_values(
        [key, "n_predictions", "kind"], ascending=[False, True, True], kind="stable"
    )
    return ranked.iloc[0]


def run_paper(settings: Settings, out: Path, command: str) -> list[Path]:
    import numpy as np
    import pandas as pd

    from ..datasets import load_panda_contacts
    from ..evaluation import paper_grid

    start_load = _load_average()
    run_start = time.perf_counter()
    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    if settings.train_recordings:
        train = train.subset(np.isin(train.groups,
                                     np.unique(train.groups)[: settings.train_recordings]))
        test = test.subset(np.isin(test.groups,
                                   np.unique(test.groups)[: settings.test_recordings]))
    print(f"training data: {train}\ntest data:     {test}")
    grid = paper_grid(settings.offsets_ms, settings.steps)

    # 1. the grid, one seed ---------------------------------------------------------------
    grid_rows, grid_votes, fitted = [], [], {}
    for model in settings.models:
        for config in grid:
            result = _fit(model, config, train, settings, settings.seeds[0])
            clf = result.clf
            fitted[model, _config_name(config)] = result
            valid = clf.validation_contacts_
            label = {"model": model, "config": _config_name(config),
                     "mode": config["windows__mode"], "offset_ms": config["windows__offset_ms"],
                     "step": config.get("windows__step"), "seed": settings.seeds[0]}
            grid_votes += _vote_rows(clf, train.X[valid], train.y[valid], split="validation",
                                     **label)
            grid_votes += _vote_rows(clf, test.X, test.y, split="test", **label)
            grid_rows.append({**label, "dataset_size": clf.windows_.n_windows() * len(train),
                              "training_windows": clf.n_training_windows_,
                              "epochs_cap": result.epochs, "epochs_run": result.epochs_run,
                              "fit_s": round(result.fit_s, 1)})
            print(f"grid {model:8s} {_config_name(config):24s} epochs {result.epochs_run}/"
                  f"{result.epochs} fit {result.fit_s:6.1f} s", flush=True)
    grid_table = pd.DataFrame(grid_rows)
    votes = pd.DataFrame(grid_votes)

    # 2. selection by grouped CV on the training recordings --------------------------------
    cv_rows = []
    for model in settings.models:
        valid_votes = votes[(votes.model == model) & (votes.split == "validation")
                            & votes.n_predictions.isin(PAPER_VOTES)]
        best_valid = valid_votes.groupby("config").accuracy.max().sort_values(
            ascending=False, kind="stable")
        for name in best_valid.index[: settings.shortlist]:
            config = next(c for c in grid if _config_name(c) == name)
            cv_rows += _cross_validate(model, config, train, settings)
    cv_table = pd.DataFrame(cv_rows)
    pooled = _pool(cv_table, ["model", "config", "kind", "n_predictions"])
    selected = {}
    for model in settings.models:
        best = _best_rule(pooled[pooled.model == model])
        selected[model] = {"config": best.config, "kind": best.kind,
                           "n_predictions": int(best.n_predictions), "cv_accuracy": best.accuracy}
        print(f"selected {model}: {best.config}, {best.kind} N_p={int(best.n_predictions)} "
              f"(CV accuracy {best.accuracy:.3f})", flush=True)

    # 3. final fits of the selected configurations with every seed --------------------------
    final_rows, final_votes, predictions = [], [], {}
    for model in settings.models:
        choice = selected[model]
        config = next(c for c in grid if _config_name(c) == choice["config"])
        for seed in settings.seeds:
            result = (fitted[model, choice["config"]] if seed == settings.seeds[0]
                      else _fit(model, config, train, settings, seed))
            final_rows.append(_final_row(model, choice, config, result, train, test, seed))
            final_votes += _vote_rows(result.clf, test.X, test.y, model=model, seed=seed)
            predictions[model, seed] = final_rows[-1].pop("predicted")
    final_table = pd.DataFrame(final_rows)
    voting = pd.DataFrame(final_votes)
    best_model = max(settings.models, key=lambda m: selected[m]["cv_accuracy"])

    # 4. baselines on the best network's windows (at Δstep 4 rather than 1: the baselines'
    # cost grows with the number of windows, the networks' with the budget) ------------------
    base_config = dict(next(c for c in grid
                            if _config_name(c) == selected[best_model]["config"]))
    if base_config["windows__mode"] == "sliding" and base_config["windows__step"] == 1:
        base_config["windows__step"] = max(settings.steps)
    base_rows, base_votes, base_cv = [], [], []
    if _config_name(base_config) != selected[best_model]["config"]:
        same = _cross_validate(best_model, base_config, train, settings)
        rules = _pool(pd.DataFrame(same), ["kind", "n_predictions"])
        rule = _best_rule(rules)
        choice = {"config": _config_name(base_config), "kind": rule.kind,
                  "n_predictions": int(rule.n_predictions), "cv_accuracy": rule.accuracy}
        for seed in settings.seeds:
            result = (fitted[best_model, choice["config"]]
                      if seed == settings.seeds[0] and (best_model, choice["config"]) in fitted
                      else _fit(best_model, base_config, train, settings, seed))
            row = _final_row(best_model, choice, base_config, result, train, test, seed)
            row.pop("predicted")
            base_rows.append({**row, "model": f"{best_model} (these windows)"})
    for name in settings.baselines:
        cv = pd.DataFrame(_cross_validate(name, base_config, train, settings))
        base_cv.append(cv)
        rule = _best_rule(_pool(cv, ["kind", "n_predictions"]))
        choice = {"config": _config_name(base_config), "kind": rule.kind,
                  "n_predictions": int(rule.n_predictions), "cv_accuracy": rule.accuracy}
        seeds = settings.seeds if name not in ("dummy", "knn-dtw") else settings.seeds[:1]
        for seed in seeds:
            result = _fit(name, base_config, train, settings, seed)
            row = _final_row(name, choice, base_config, result, train, test, seed)
            row.pop("predicted")
            base_rows.append(row)
            base_votes += _vote_rows(result.clf, test.X, test.y, model=name, seed=seed)
        print(f"baseline {name}: {rule.kind} N_p={int(rule.n_predictions)} test "
              f"{_mean_std([r['accuracy'] for r in base_rows if r['model'] == name])}",
              flush=True)
    base_table = pd.DataFrame(base_rows)

    written = _write_paper(out, command, settings, train, test, grid_table, votes, cv_table,
                           selected, final_table, voting, predictions, best_model, base_table,
                           pd.DataFrame(base_votes), start_load,
                           time.perf_counter() - run_start)
    return written


def _pool(cv, keys: list[str]):
    """Out-of-fold accuracy over all held-out contacts (folds weighted by their size)."""
    import pandas as pd

    weighted = cv.assign(correct=cv.accuracy * cv.n)
    sums = weighted.groupby(keys, as_index=False)[["correct", "n"]].sum(min_count=1)
    return pd.DataFrame({**{k: sums[k] for k in keys}, "accuracy": sums.correct / sums.n})


def _cross_validate(model: str, config: dict, data, settings: Settings) -> list[dict]:
    """Out-of-fold voting accuracy of one configuration, folds by training recording."""
    from ..evaluation import recording_cv

    rows = []
    splitter = recording_cv(settings.cv_folds, random_state=0)
    for fold, (fit_idx, held_idx) in enumerate(splitter.split(data.X, data.y, data.groups)):
        result = _fit(model, config, data.subset(fit_idx), settings, settings.seeds[0])
        held = data.subset(held_idx)
        rows += _vote_rows(result.clf, held.X, held.y, model=model,
                           config=_config_name(config), fold=fold, n=len(held_idx))
        print(f"cv   {model:8s} {_config_name(config):24s} fold {fold} fit {result.fit_s:6.1f} s",
              flush=True)
    return rows


def _final_row(model, choice, config, result, train, test, seed) -> dict:
    import numpy as np

    from ..evaluation import model_time_ms, revoted

    clf = revoted(result.clf, choice["kind"], choice["n_predictions"])
    start = time.perf_counter()
    predicted = clf.predict(test.X)
    predict_s = time.perf_counter() - start
    return {
        "model": model, "seed": seed, "config": choice["config"],
        "mode": config["windows__mode"], "offset_ms": config["windows__offset_ms"],
        "step": config.get("windows__step"), "kind": choice["kind"],
        "n_predictions": choice["n_predictions"], "cv_accuracy": choice["cv_accuracy"],
        "accuracy": float(np.mean(predicted == test.y)),
        "dataset_size": clf.windows_.n_windows() * len(train),
        "training_windows": clf.n_training_windows_, "epochs_cap": result.epochs,
        "epochs_run": result.epochs_run, "fit_s": result.fit_s,
        "predict_test_s": predict_s, "model_ms": model_time_ms(clf, test.X, n_repeats=30),
        "latency_ms": clf.decision_latency_ms(), "predicted": predicted,
    }


def _per_class(predictions: dict, model: str, y_true, labels):
    import pandas as pd

    from ..evaluation import per_class_table

    tables = [per_class_table(y_true, predicted, labels=labels)
              for (name, _), predicted in predictions.items() if name == model]
    stacked = pd.concat(tables, keys=range(len(tables)))
    mean = stacked.groupby(level=1, sort=False).mean()
    std = stacked.groupby(level=1, sort=False).std(ddof=0)
    text = mean.copy().astype(object)
    for row in mean.index:
        for column in mean.columns:
            text.loc[row, column] = (f"{mean.loc[row, column]:.0f}" if row == "support" else
                                     f"{mean.loc[row, column]:.3f} ± {std.loc[row, column]:.3f}")
    return mean, text


def _write_paper(out, command, settings, train, test, grid_table, votes, cv_table, selected,
                 final_table, voting, predictions, best_model, base_table, base_votes,
                 start_load, total_s) -> list[Path]:
    import matplotlib.pyplot as plt
    import numpy as np
    import pandas as pd

    from ..evaluation import confusion_table
    from ..plotting import plot_confusion_matrix, plot_preprocessing, plot_voting

    labels = np.unique(train.y)
    written = []

    def save_csv(frame, name):
        path = out / name
        frame.to_csv(path, index=False)
        written.append(path)

    # the grid under each model's selected voting rule
    rule_votes = []
    for model, choice in selected.items():
        rows = votes[(votes.model == model) & (votes.kind == choice["kind"])
                     & (votes.n_predictions == choice["n_predictions"])]
        rule_votes.append(rows)
    grid_scored = grid_table.merge(
        pd.concat(rule_votes).pivot_table(index=["model", "config"], columns="split",
                                          values="accuracy").reset_index(),
        on=["model", "config"])
    grid_scored = grid_scored.rename(columns={"test": "test_accuracy",
                                              "validation": "validation_accuracy"})
    save_csv(grid_scored, "paper_grid.csv")
    save_csv(votes, "paper_grid_voting.csv")
    save_csv(cv_table, "paper_cv.csv")
    save_csv(final_table, "paper_best_models.csv")
    save_csv(voting, "paper_voting.csv")
    save_csv(base_table, "paper_baselines.csv")
    save_csv(base_votes, "paper_baselines_voting.csv")

    models = list(selected)
    figure, axes = plt.subplots(1, len(models), figsize=(4.6 * len(models), 3.6),
                                layout="constrained", sharey=True, squeeze=False)
    for ax, model in zip(axes[0], models, strict=True):
        choice = selected[model]
        rows = grid_scored[grid_scored.model == model].rename(
            columns={"test_accuracy": "accuracy"})
        rule = "HV" if choice["kind"] == "hard" else "SV"
        plot_preprocessing(rows, ax=ax, title=f"{model} ({rule}, N_p={choice['n_predictions']})")
    axes[0][0].set_ylabel("test accuracy (seed 0)")
    written.append(_save(figure, out / "paper_preprocessing.png"))

    figure, ax = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    plot_voting(voting[voting.n_predictions > 1], ax=ax,
                title="Voting on each model's selected configuration (test)")
    written.append(_save(figure, out / "paper_voting.png"))

    confusion = sum(confusion_table(test.y, predicted, labels=labels)
                    for (name, _), predicted in predictions.items() if name == best_model)
    ax = plot_confusion_matrix(confusion, title=f"{best_model}, test, {len(settings.seeds)} "
                               "seeds pooled")
    written.append(_save(ax.figure, out / "paper_confusion.png"))

    per_class_mean, per_class_text = _per_class(predictions, best_model, test.y, labels)
    save_csv(per_class_mean.reset_index(names="metric"), "paper_per_class.csv")

    summary = _paper_markdown(command, settings, train, test, grid_scored, votes, selected,
                              final_table, voting, best_model, per_class_text, base_table,
                              start_load, total_s)
    path = out / "paper.md"
    path.write_text(summary)
    written.append(path)
    return written


def _save(figure, path: Path) -> Path:
    import matplotlib.pyplot as plt

    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def _table(frame) -> str:
    return frame.to_markdown(index=False)


def _paper_markdown(command, settings, train, test, grid_scored, votes, selected, final_table,
                    voting, best_model, per_class_text, base_table, start_load,
                    total_s) -> str:
    import pandas as pd

    def summarise(frame):
        rows = []
        for model, group in frame.groupby("model", sort=False):
            first = group.iloc[0]
            window = ("fixed" if first["mode"] == "fixed"
                      else f"sliding, Δstep {int(first['step'])}")
            rows.append({
                "model": model,
                "test accuracy": _mean_std(group.accuracy),
                "CV accuracy (train)": f"{first.cv_accuracy:.3f}",
                "Δoffset": f"{first.offset_ms} ms", "windows": window,
                "voting": f"{'hard' if first.kind == 'hard' else 'soft'}, "
                          f"N_p={first.n_predictions}",
                "data-set size": int(first.dataset_size),
                "fit s (median)": f"{group.fit_s.median():.0f}",
                "ms / window": f"{group.model_ms.median():.2f}",
                "latency ms": f"{first.latency_ms:.0f} + model",
                "seeds": len(group),
            })
        return pd.DataFrame(rows)

    best = summarise(final_table)
    baselines = summarise(base_table)
    lines = [
        "# The paper's experiments on the built-in (simulated) data set",
        "",
        f"Command: `{command}`. {_environment(start_load, settings.threads)}. "
        f"Total {total_s / 60:.0f} min.",
        "",
        f"Training: {len(train)} contacts of {len(set(train.groups))} recordings; test: "
        f"{len(test)} contacts of {len(set(test.groups))} recordings (other object "
        "placements). Every fit sees the same budget of "
        f"{settings.budget:,} window presentations (epochs = budget / training windows, "
        f"within [{settings.min_epochs}, {settings.max_epochs}]), with early stopping "
        "(patience a quarter of the epochs, at least 3; best weights restored) on 10 % of "
        "the training recordings. LSTM 2×48 and GRU 3×40: AdamW, lr 0.01, batch 128; "
        "ConvTran (E=8, 1 head): RAdam, decoupled weight decay 0.2, lr 1e-3, batch 128, "
        "gradient clip 4.",
        "",
        "Selection never looks at the test recordings: per model, the "
        f"{settings.shortlist} configurations with the best validation-recording accuracy "
        f"(any voting rule) are cross-validated with {settings.cv_folds} folds by recording "
        "on the training recordings; the (configuration, voting rule) with the best "
        "out-of-fold accuracy is refitted with seeds "
        f"{', '.join(map(str, settings.seeds))} and scored on the test recordings. The best "
        f"model overall ({best_model}) is the one with the best CV accuracy; the baselines "
        "use its windows and choose their own voting rule by the same grouped CV.",
        "",
        "## Best configuration per model (test recordings, mean ± std over seeds)",
        "",
        _table(best),
        "",
        "## Baselines on the same windows and splits, each under its CV-chosen voting",
        "",
        _table(baselines),
        "",
        f"## Per-class scores of the best model ({best_model}, mean ± std over seeds)",
        "",
        per_class_text.reset_index(names="").to_markdown(index=False),
        "",
        "## Preprocessing grid (test accuracy, seed 0, each model's selected voting rule)",
        "",
        _table(grid_scored.pivot_table(index="config", columns="model",
                                       values="test_accuracy", sort=False)
               .reset_index().round(3)),
        "",
        "![preprocessing](paper_preprocessing.png)",
        "",
        "## Voting (test, each model's selected configuration, mean over seeds)",
        "",
        _table(voting.pivot_table(index=["kind", "n_predictions"], columns="model",
                                  values="accuracy", sort=False).reset_index().round(3)),
        "",
        "![voting](paper_voting.png) ![confusion](paper_confusion.png)",
        "",
        "## The paper's qualitative findings on this data",
        "",
        *_findings(grid_scored, voting),
        "",
    ]
    return "\n".join(lines)


def _findings(grid_scored, voting) -> list[str]:
    lines = []
    for model, rows in grid_scored.groupby("model", sort=False):
        fixed = rows[rows["mode"] == "fixed"].test_accuracy.mean()
        sliding = rows[rows["mode"] == "sliding"].test_accuracy.mean()
        lines.append(f"- sliding vs fixed, {model}: mean test accuracy over Δoffset "
                     f"{sliding:.3f} (sliding) vs {fixed:.3f} (fixed), "
                     f"{'sliding higher' if sliding > fixed else 'fixed higher or equal'} "
                     f"by {abs(sliding - fixed):.3f}.")
    for model, rows in voting.groupby("model", sort=False):
        single = rows[rows.n_predictions == 1].accuracy
        voted = rows[(rows.n_predictions == 15) & (rows.kind == "hard")].accuracy
        hard = rows[(rows.kind == "hard") & (rows.n_predictions > 1)].accuracy.mean()
        soft = rows[(rows.kind == "soft") & (rows.n_predictions > 1)].accuracy.mean()
        lines.append(
            f"- voting, {model}: one window {_mean_std(single)} → hard N_p=15 "
            f"{_mean_std(voted) if len(voted.dropna()) else 'n/a'}; hard vs soft over "
            f"N_p 8-15: {hard:.3f} vs {soft:.3f}.")
    return lines


# -- part "uea" -------------------------------------------------------------------------
def _pad_end(nested, length: int):
    """sktime nested frame -> (n, C, length) float32, zero-padded at the end."""
    import numpy as np

    out = np.zeros((len(nested), nested.shape[1], length), dtype=np.float32)
    for i, row in enumerate(nested.itertuples(index=False)):
        for c, series in enumerate(row):
            values = np.asarray(series, dtype=np.float32)
            out[i, c, : len(values)] = values
    return out


def load_uea(name: str):
    """BasicMotions or JapaneseVowels as float32 numpy3D train/test arrays.

    JapaneseVowels is variable-length (7-29 steps): zero-padded at the end to 29, the
    longest *test* series (the training maximum is 26).
    """
    import numpy as np
    from sktime.datasets import load_basic_motions, load_japanese_vowels

    if name == "BasicMotions":
        X_train, y_train = load_basic_motions(split="train", return_type="numpy3D")
        X_test, y_test = load_basic_motions(split="test", return_type="numpy3D")
        return X_train.astype(np.float32), y_train, X_test.astype(np.float32), y_test
    X_train, y_train = load_japanese_vowels(split="train", return_type="nested_univ")
    X_test, y_test = load_japanese_vowels(split="test", return_type="nested_univ")
    length = int(X_test.iloc[:, 0].map(len).max())
    return (_pad_end(X_train, length), np.asarray(y_train), _pad_end(X_test, length),
            np.asarray(y_test))


def uea_models(settings: Settings, seed: int) -> dict:
    """Settings for small UEA sets: fixed epochs (no validation split: 40 training series
    are too few to hold some out), larger learning rates and smaller batches than the
    contact defaults; sktime's ConvTran gets our ConvTran's size and training."""
    from sktime.classification.deep_learning.convtran import ConvTranClassifierTorch

    from .. import ConvTranClassifier, GRUClassifier, LSTMClassifier
    from ..baselines import MiniRocketClassifier, SktimeClassifier

    epochs = settings.uea_epochs
    common = {"train_split": None, "verbose": 0, "random_state": seed, "batch_size": 16,
              "max_epochs": epochs}
    models = {
        "LSTM": LSTMClassifier(lr=5e-3, **common),
        "GRU": GRUClassifier(lr=5e-3, **common),
        "ConvTran": ConvTranClassifier(module__emb_size=16, module__num_heads=8, lr=1e-3,
                                       **common),
        "ConvTran (sktime)": SktimeClassifier(ConvTranClassifierTorch(
            emb_size=16, num_heads=8, dim_ff=256, dropout=0.2, num_epochs=epochs,
            batch_size=16, optimizer="RAdam",
            optimizer_kwargs={"weight_decay": 0.2, "decoupled_weight_decay": True},
            callbacks=None, lr=1e-3, random_state=None), has_proba=True, random_state=seed),
    }
    if settings.uea_minirocket:
        from sktime.classification.kernel_based import RocketClassifier

        models["MiniRocket (fast path)"] = MiniRocketClassifier(random_state=seed)
        models["MiniRocket (sktime)"] = SktimeClassifier(
            RocketClassifier(rocket_transform="minirocket"), random_state=seed)
    return models


def run_uea(settings: Settings, out: Path, command: str) -> list[Path]:
    import numpy as np
    import pandas as pd

    start_load = _load_average()
    run_start = time.perf_counter()
    rows = []
    for dataset in settings.uea_sets:
        X_train, y_train, X_test, y_test = load_uea(dataset)
        for seed in settings.uea_seeds:
            for name, model in uea_models(settings, seed).items():
                _set_threads(settings)
                start = time.perf_counter()
                model.fit(X_train, y_train)
                fit_s = time.perf_counter() - start
                start = time.perf_counter()
                accuracy = float(np.mean(model.predict(X_test) == y_test))
                predict_s = time.perf_counter() - start
                one = []
                for _ in range(5):
                    start = time.perf_counter()
                    model.predict(X_test[:1])
                    one.append(time.perf_counter() - start)
                rows.append({"dataset": dataset, "model": name, "seed": seed,
                             "accuracy": accuracy, "fit_s": fit_s, "predict_s": predict_s,
                             "predict_one_ms": float(np.median(one) * 1000)})
                print(f"{dataset:15s} {name:24s} seed {seed}: accuracy {accuracy:.3f}  fit "
                      f"{fit_s:6.1f} s  predict {predict_s:5.2f} s", flush=True)
    results = pd.DataFrame(rows)
    grouped = results.groupby(["dataset", "model"], sort=False)
    summary = pd.DataFrame({
        "accuracy": grouped.accuracy.apply(_mean_std),
        "fit s (median)": grouped.fit_s.median().round(2),
        "predict test s (median)": grouped.predict_s.median().round(3),
        "predict 1 series ms (median)": grouped.predict_one_ms.median().round(2),
        "seeds": grouped.seed.count(),
    }).reset_index()
    csv = out / "uea.csv"
    results.to_csv(csv, index=False)
    md = out / "uea.md"
    md.write_text("\n".join([
        "# Networks beside MiniRocket and sktime's ConvTran on sktime's UEA data sets",
        "",
        f"Command: `{command} --part uea`. {_environment(start_load, settings.threads)}. Total "
        f"{(time.perf_counter() - run_start) / 60:.0f} min.",
        "",
        "Each data set's own train/test split; accuracy mean ± std over seeds "
        f"{', '.join(map(str, settings.uea_seeds))}; networks trained for "
        f"{settings.uea_epochs} epochs without validation split (batch 16; LSTM/GRU lr "
        "5e-3, ConvTran E=16, 8 heads, lr 1e-3), sktime's ConvTranClassifierTorch with the "
        "same size, optimiser, learning rate, batch and epochs (its data loader does not "
        "shuffle; SktimeClassifier shuffles once). JapaneseVowels is zero-padded to 29 "
        "steps. 'predict 1 series' is one call on one series: sktime's RocketClassifier "
        "pays its input checks on every call.",
        "",
        summary.to_markdown(index=False),
        "",
    ]))
    return [csv, md]
