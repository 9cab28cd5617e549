"""The paper's experiments on the built-in data set, trained to convergence, beside baselines.

Trained on the built-in training recordings, scored on the test recordings (other object
placements); every network fit follows ``common.py`` (the package defaults, early stopping
on validation recordings, a cap no fit reaches):

1. the preprocessing grid — fixed vs sliding windows × Δoffset × Δstep (the paper's 18
   configurations, ``skcontact.presets.paper_grid``) — for LSTM, GRU and ConvTran, seed 0;
2. selection without the test recordings: per model the ``--shortlist`` configurations with
   the best validation-recording accuracy are cross-validated by recording on the
   training recordings; the (configuration, voting rule) with the best out-of-fold
   accuracy wins;
3. the selected configurations refitted with ``--seeds`` seeds: test accuracy (mean ± std
   over seeds, and a 95 % interval by recording-level bootstrap of seed 0), voting table,
   per-class table and confusion matrix of the best model;
4. baselines (the class-prior floor, MiniRocket, Arsenal, 1-NN DTW, a summary-statistics
   forest, sktime's ConvTran) on the best network's windows, each with its own voting rule
   chosen by the same grouped cross-validation, and a paired comparison (recording-level
   bootstrap on the same test contacts) of the best network against each.

Writes ``paper*.csv``, ``paper*.png`` and ``paper.md`` into ``--out``::

    python benchmarks/bench_paper.py                        # full run into benchmarks/results
    python benchmarks/bench_paper.py --quick --out /tmp/b   # smoke test (about a minute)
    skcontact benchmark --part paper                        # the same, from the command line
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import common
import numpy as np
import pandas as pd

RESULTS = Path(__file__).resolve().parent / "results"
MODELS = ("LSTM", "GRU", "ConvTran")
#: N_p = 1 (no voting) is reported beside the paper's N_p values.
VOTE_COUNTS = (1, 8, 10, 12, 15)
BASELINES = ("dummy", "minirocket", "arsenal", "knn-dtw", "summary", "convtran-sktime")


@dataclass
class Settings(common.Settings):
    """What one run does: the full run, or its quick variant."""

    offsets_ms: tuple = (5, 15, 25, 50, 75, 100)
    steps: tuple = (1, 4)
    seeds: tuple = (0, 1, 2)
    shortlist: int = 2
    cv_folds: int = 3
    baselines: tuple = BASELINES
    baseline_params: dict = field(default_factory=lambda: {
        "arsenal": {"estimator__n_estimators": 5},
        "convtran-sktime": {"estimator__num_epochs": 60, "estimator__lr": 1e-3,
                            "estimator__batch_size": 128},
    })
    QUICK: ClassVar[dict] = {
        "offsets_ms": (15,), "steps": (4,), "seeds": (0, 1), "shortlist": 1, "cv_folds": 2,
        "baselines": ("dummy", "summary", "convtran-sktime"),
        "baseline_params": {"summary": {"randomforestclassifier__n_estimators": 10},
                            "convtran-sktime": {"estimator__num_epochs": 1}}}


# -- fits ---------------------------------------------------------------------------------
def config_name(config: dict) -> str:
    if config["windows__mode"] == "fixed":
        return f"fixed Δo={config['windows__offset_ms']}"
    return f"sliding Δo={config['windows__offset_ms']} Δs={config['windows__step']}"


def pipeline(model: str, config: dict, data, settings: Settings, seed: int):
    """A ContactClassifier on ``config``'s windows with a network or a baseline; hard vote
    over as many predictions (at most 15) as the segments hold."""
    from skcontact import ContactClassifier, ContactWindows, MajorityVote
    from skcontact.evaluation import max_n_predictions
    from skcontact.registry import make_baseline

    if model in MODELS:
        estimator = common.network(model, seed, quick=settings.quick)
    else:
        params = settings.baseline_params.get(model, {})
        estimator = make_baseline(model, random_state=seed, **params)
    windows = ContactWindows(**{k.removeprefix("windows__"): v for k, v in config.items()})
    clf = ContactClassifier(windows=windows, estimator=estimator, random_state=seed)
    n_vote = min(15, max_n_predictions(clf, data.X.shape[2]))
    return clf.set_params(vote=MajorityVote(n_predictions=n_vote))


def _fit_one(model, config, data, settings, seed):
    from skcontact.utils import torch_threads

    with torch_threads(settings.threads):
        return common.fit(pipeline(model, config, data, settings, seed), data)


def fit_many(jobs: list[tuple], data, settings: Settings) -> list:
    """Fit ``(model, config, seed)`` jobs, ``settings.jobs`` at a time (one process each)."""
    from joblib import Parallel, delayed

    return Parallel(n_jobs=settings.jobs)(
        delayed(_fit_one)(model, config, data, settings, seed) for model, config, seed in jobs)


def vote_rows(clf, X, y, **columns) -> list[dict]:
    from skcontact.evaluation import voting_table

    table = voting_table(clf, X, y, n_predictions=VOTE_COUNTS)
    return [{**columns, **row} for row in table.to_dict("records")]


def best_rule(table, key: str = "accuracy"):
    """Best of the paper's voting rules (N_p 8-15) in (kind, n_predictions, accuracy) rows;
    ties go to the smaller N_p (lower latency), then to hard voting."""
    table = table[table.n_predictions > 1].dropna(subset=[key])
    ranked = table.sort_values([key, "n_predictions", "kind"], ascending=[False, True, True],
                               kind="stable")
    return ranked.iloc[0]


# -- stages -------------------------------------------------------------------------------
def grid_stage(train, test, grid, settings):
    """Every model on every configuration, seed 0: fits, and voting accuracy on the
    validation recordings (for selection) and the test recordings (reported only)."""
    jobs = [(model, config, settings.seeds[0]) for model in MODELS for config in grid]
    fitted, rows, votes = {}, [], []
    for (model, config, seed), result in zip(jobs, fit_many(jobs, train, settings),
                                             strict=True):
        clf, name = result.clf, config_name(config)
        fitted[model, name] = result
        label = {"model": model, "config": name, "mode": config["windows__mode"],
                 "offset_ms": config["windows__offset_ms"], "step": config.get("windows__step"),
                 "seed": seed}
        valid = clf.validation_contacts_
        votes += vote_rows(clf, train.X[valid], train.y[valid], split="validation", **label)
        votes += vote_rows(clf, test.X, test.y, split="test", **label)
        rows.append({**label, "dataset_size": clf.windows_.n_windows() * len(train),
                     "training_windows": clf.n_training_windows_,
                     "epochs_run": result.epochs_run, "best_epoch": result.best_epoch,
                     "capped": result.capped, "fit_s": round(result.fit_s, 1)})
        print(f"grid {model:8s} {name:24s} epochs {result.epochs_run} (best {result.best_epoch})"
              f" fit {result.fit_s:6.1f} s", flush=True)
    return fitted, pd.DataFrame(rows), pd.DataFrame(votes)


def pooled(cv, keys: list[str]):
    """Out-of-fold accuracy over all held-out contacts (folds weighted by their size)."""
    weighted = cv.assign(correct=cv.accuracy * cv.n)
    sums = weighted.groupby(keys, as_index=False)[["correct", "n"]].sum(min_count=1)
    return pd.DataFrame({**{k: sums[k] for k in keys}, "accuracy": sums.correct / sums.n})


def cross_validate(model: str, config: dict, data, settings) -> list[dict]:
    """Out-of-fold voting accuracy of one configuration, folds by training recording."""
    from skcontact.evaluation import recording_cv

    splitter = recording_cv(settings.cv_folds, random_state=0)
    folds = list(splitter.split(data.X, data.y, data.groups))
    rows = []
    for fold, (fit_idx, held_idx) in enumerate(folds):
        result = _fit_one(model, config, data.subset(fit_idx), settings, settings.seeds[0])
        held = data.subset(held_idx)
        rows += vote_rows(result.clf, held.X, held.y, model=model, config=config_name(config),
                          fold=fold, n=len(held_idx))
        print(f"cv   {model:8s} {config_name(config):24s} fold {fold} "
              f"fit {result.fit_s:6.1f} s", flush=True)
    return rows


def selection_stage(train, grid, votes, settings):
    """Per model: the shortlist by validation accuracy, then grouped CV picks the winner."""
    rows = []
    for model in MODELS:
        valid = votes[(votes.model == model) & (votes.split == "validation")
                      & (votes.n_predictions > 1)]
        ranked = valid.groupby("config").accuracy.max().sort_values(ascending=False,
                                                                     kind="stable")
        for name in ranked.index[: settings.shortlist]:
            config = next(c for c in grid if config_name(c) == name)
            rows += cross_validate(model, config, train, settings)
    cv_table = pd.DataFrame(rows)
    scores = pooled(cv_table, ["model", "config", "kind", "n_predictions"])
    selected = {}
    for model in MODELS:
        best = best_rule(scores[scores.model == model])
        selected[model] = {"config": best.config, "kind": best.kind,
                           "n_predictions": int(best.n_predictions),
                           "cv_accuracy": float(best.accuracy)}
        print(f"selected {model}: {best.config}, {best.kind} N_p={int(best.n_predictions)} "
              f"(CV accuracy {best.accuracy:.3f})", flush=True)
    return selected, cv_table


def final_row(model, choice, result, test, seed) -> dict:
    """Test scores of one fitted configuration under its chosen voting rule."""
    from skcontact.evaluation import model_time_ms, revoted

    clf = revoted(result.clf, choice["kind"], choice["n_predictions"])
    predicted = clf.predict(test.X)
    return {"model": model, "seed": seed, **choice,
            "accuracy": float(np.mean(predicted == test.y)),
            "epochs_run": result.epochs_run, "best_epoch": result.best_epoch,
            "capped": result.capped, "fit_s": round(result.fit_s, 1),
            "model_ms": model_time_ms(clf, test.X, n_repeats=30),
            "latency_ms": clf.decision_latency_ms(), "predicted": predicted}


def final_stage(train, test, grid, fitted, selected, settings):
    """The selected configuration of each model refitted with every seed: test rows, and
    the voting table of those fits."""
    jobs = [(model, next(c for c in grid if config_name(c) == selected[model]["config"]), seed)
            for model in MODELS for seed in settings.seeds[1:]]
    refits = dict(zip([(m, s) for m, _, s in jobs], fit_many(jobs, train, settings),
                      strict=True))
    rows, votes = [], []
    for model in MODELS:
        for seed in settings.seeds:
            result = (fitted[model, selected[model]["config"]] if seed == settings.seeds[0]
                      else refits[model, seed])
            rows.append(final_row(model, selected[model], result, test, seed))
            votes += vote_rows(result.clf, test.X, test.y, model=model, seed=seed)
    return rows, pd.DataFrame(votes)


def baseline_config(grid, selected, best_model, settings) -> dict:
    """The best network's windows, at the largest Δstep when it slides at Δstep 1 (the
    baselines' cost grows with the number of windows: 1-NN DTW quadratically)."""
    config = dict(next(c for c in grid if config_name(c) == selected[best_model]["config"]))
    if config["windows__mode"] == "sliding" and config["windows__step"] == 1:
        config["windows__step"] = max(settings.steps)
    return config


def baseline_stage(train, test, config, names, settings) -> list[dict]:
    """Each baseline (and the best network, when the windows differ from its own) on
    ``config``'s windows, its voting rule chosen by grouped CV, refitted per seed."""
    rows = []
    for name in names:
        cv = pd.DataFrame(cross_validate(name, config, train, settings))
        rule = best_rule(pooled(cv, ["kind", "n_predictions"]))
        choice = {"config": config_name(config), "kind": rule.kind,
                  "n_predictions": int(rule.n_predictions), "cv_accuracy": float(rule.accuracy)}
        deterministic = name in ("dummy", "knn-dtw")
        seeds = settings.seeds[:1] if deterministic else settings.seeds
        for seed, result in zip(seeds, fit_many([(name, config, s) for s in seeds], train,
                                                settings), strict=True):
            rows.append(final_row(name, choice, result, test, seed))
        print(f"baseline {name}: {rule.kind} N_p={int(rule.n_predictions)} test "
              f"{common.mean_std([r['accuracy'] for r in rows if r['model'] == name])}",
              flush=True)
    return rows


# -- report -------------------------------------------------------------------------------
def intervals(rows, test) -> pd.DataFrame:
    """Per model: seed-0 test accuracy with its 95 % recording-bootstrap interval."""
    from skcontact.evaluation.statistics import bootstrap_accuracy

    table = []
    for row in rows:
        if row["seed"] != rows[0]["seed"]:
            continue
        ci = bootstrap_accuracy(test.y, row["predicted"], test.groups, random_state=0)
        table.append({"model": row["model"], "accuracy (seed 0)":
                      common.interval(ci.estimate, ci.ci_low, ci.ci_high),
                      "n contacts": ci.n_contacts, "n recordings": ci.n_groups})
    return pd.DataFrame(table)


def comparisons(best_model, final_rows, base_rows, test) -> pd.DataFrame:
    """The best network against every other model, paired on the same test contacts."""
    from skcontact.evaluation.statistics import mcnemar, paired_bootstrap

    first = final_rows[0]["seed"]
    best = next(r for r in final_rows if r["model"] == best_model and r["seed"] == first)
    table = []
    for other in final_rows + base_rows:
        if other["seed"] != first or other["model"] == best_model:
            continue
        paired = paired_bootstrap(test.y, best["predicted"], other["predicted"], test.groups,
                                  random_state=0)
        exact = mcnemar(test.y, best["predicted"], other["predicted"])
        table.append({
            "against": other["model"],
            f"{best_model} − it": common.interval(paired.difference, paired.ci_low,
                                                    paired.ci_high, signed=True),
            "bootstrap p": f"{paired.p_value:.3f}", "McNemar p": f"{exact.p_value:.3f}",
            "only best right": exact.a_only, "only it right": exact.b_only,
        })
    return pd.DataFrame(table)


def summarise(rows) -> pd.DataFrame:
    frame = pd.DataFrame(rows)
    out = []
    for model, group in frame.groupby("model", sort=False):
        first = group.iloc[0]
        out.append({
            "model": model, "test accuracy (mean ± std over seeds)": common.mean_std(
                group.accuracy),
            "CV accuracy (train)": f"{first.cv_accuracy:.3f}", "windows": first.config,
            "voting": f"{first.kind}, N_p={first.n_predictions}",
            "epochs (median; best)": f"{group.epochs_run.median():.0f}; "
                                     f"{group.best_epoch.median():.0f}"
            if group.epochs_run.notna().all() else "—",
            "cap reached": int(group.capped.sum()),
            "fit s (median)": f"{group.fit_s.median():.0f}",
            "ms / window": f"{group.model_ms.median():.2f}",
            "latency ms": f"{first.latency_ms:.0f} + model", "seeds": len(group),
        })
    return pd.DataFrame(out)


def figures(out, grid_scored, voting, confusion, best_model, selected, n_seeds) -> list[Path]:
    import matplotlib.pyplot as plt

    from skcontact.evaluation.plotting import (
        plot_confusion_matrix,
        plot_preprocessing,
        plot_voting,
    )

    figure, axes = plt.subplots(1, len(MODELS), figsize=(4.6 * len(MODELS), 3.6),
                                layout="constrained", sharey=True, squeeze=False)
    for ax, model in zip(axes[0], MODELS, strict=True):
        choice = selected[model]
        rows = grid_scored[grid_scored.model == model].rename(
            columns={"test_accuracy": "accuracy"})
        rule = "HV" if choice["kind"] == "hard" else "SV"
        plot_preprocessing(rows, ax=ax, title=f"{model} ({rule}, N_p={choice['n_predictions']})")
    axes[0][0].set_ylabel("test accuracy (seed 0)")
    paths = [common.save_figure(figure, out / "paper_preprocessing.png")]
    figure, ax = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    plot_voting(voting[voting.n_predictions > 1], ax=ax,
                title="Voting on each model's selected configuration (test)")
    paths.append(common.save_figure(figure, out / "paper_voting.png"))
    ax = plot_confusion_matrix(confusion, title=f"{best_model}, test, {n_seeds} seeds pooled")
    paths.append(common.save_figure(ax.figure, out / "paper_confusion.png"))
    return paths


def grid_under_rules(grid_table, votes, selected) -> pd.DataFrame:
    """The grid scored under each model's selected voting rule (validation and test)."""
    chosen = pd.concat([votes[(votes.model == m) & (votes.kind == c["kind"])
                              & (votes.n_predictions == c["n_predictions"])]
                        for m, c in selected.items()])
    scores = chosen.pivot_table(index=["model", "config"], columns="split",
                                values="accuracy").reset_index()
    return grid_table.merge(scores, on=["model", "config"]).rename(
        columns={"test": "test_accuracy", "validation": "validation_accuracy"})


def per_class(final_rows, model, test) -> pd.DataFrame:
    from skcontact.evaluation import per_class_table

    tables = [per_class_table(test.y, r["predicted"], labels=np.unique(test.y))
              for r in final_rows if r["model"] == model]
    stacked = pd.concat(tables, keys=range(len(tables)))
    mean = stacked.groupby(level=1, sort=False).mean()
    std = stacked.groupby(level=1, sort=False).std(ddof=0)
    text = mean.round(3).astype(str) + " ± " + std.round(3).astype(str)
    text.loc["support"] = mean.loc["support"].astype(int).astype(str)
    return text.reset_index(names="")


def findings(grid_scored, voting) -> list[str]:
    lines = []
    for model, rows in grid_scored.groupby("model", sort=False):
        fixed = rows[rows["mode"] == "fixed"].test_accuracy.mean()
        sliding = rows[rows["mode"] == "sliding"].test_accuracy.mean()
        lines.append(f"- sliding vs fixed windows, {model}: mean test accuracy over the grid "
                     f"{sliding:.3f} (sliding) vs {fixed:.3f} (fixed).")
    for model, rows in voting.groupby("model", sort=False):
        single = rows[rows.n_predictions == 1].accuracy
        voted = rows[(rows.n_predictions == 15) & (rows.kind == "hard")].accuracy
        lines.append(f"- voting, {model}: one window {common.mean_std(single)} → hard vote "
                     f"over 15 {common.mean_std(voted)} (mean ± std over seeds).")
    return lines


def report(settings, train, test, tables, best_model, total_s) -> str:
    """The markdown summary (``paper.md``)."""
    ranked = tables["intervals"].assign(
        _order=tables["intervals"]["accuracy (seed 0)"].str.split().str[0].astype(float)
    ).sort_values("_order", ascending=False).drop(columns="_order")
    lines = [
        "# The paper's experiments on the built-in (simulated) data set, trained to "
        "convergence",
        "",
        f"Command: `python benchmarks/bench_paper.py{' --quick' if settings.quick else ''}"
        f"{f' --jobs {settings.jobs}' if settings.jobs > 1 else ''}`. "
        f"{common.environment(settings.threads)}. Total {total_s / 60:.0f} min.",
        "",
        f"Training: {len(train)} contacts of {len(set(train.groups))} recordings; test: "
        f"{len(test)} contacts of {len(set(test.groups))} recordings (other object "
        "placements). Every network trains with its class defaults until early stopping on "
        "10 % of the training recordings (patience "
        f"{common.fit_params(settings.quick)['patience']} epochs, best "
        "weights restored; cap "
        f"{common.fit_params(settings.quick)['max_epochs']} epochs — the "
        "'cap reached' column counts fits that hit it).",
        "",
        f"Selection never looks at the test recordings: per model the {settings.shortlist} "
        "configurations with the best validation-recording accuracy are cross-validated "
        f"({settings.cv_folds} folds by recording, training recordings only); the "
        "(configuration, voting rule) with the best out-of-fold accuracy is refitted with "
        f"seeds {', '.join(map(str, settings.seeds))}. The best network ({best_model}) is the "
        "one with the best CV accuracy; the baselines use its windows and choose their own "
        "voting rule by the same CV.",
        "",
        "## Ranking on the test recordings (seed 0, 95 % interval: bootstrap over recordings)",
        "",
        common.markdown_table(ranked),
        "",
        f"## {best_model} (best by CV) against every other method, paired on the same contacts",
        "",
        "Difference of accuracy with its 95 % paired-bootstrap interval (recordings "
        "resampled jointly) and two paired tests. An interval that excludes 0 ranks the two; "
        "one that contains 0 means this test set cannot tell them apart.",
        "",
        common.markdown_table(tables["comparisons"]),
        "",
        "## Best configuration per model (mean ± std over seeds)",
        "",
        common.markdown_table(summarise(tables["final"])),
        "",
        "## Baselines on the same windows and splits, each under its CV-chosen voting",
        "",
        common.markdown_table(summarise(tables["baselines"])),
        "",
        f"## Per-class scores of {best_model} (mean ± std over seeds)",
        "",
        common.markdown_table(tables["per_class"]),
        "",
        "## Preprocessing grid (test accuracy, seed 0, each model's selected voting rule)",
        "",
        common.markdown_table(tables["grid"].pivot_table(
            index="config", columns="model", values="test_accuracy", sort=False)
            .reset_index().round(3)),
        "",
        "![preprocessing](paper_preprocessing.png)",
        "",
        "## Voting (test, each model's selected configuration, mean over seeds)",
        "",
        common.markdown_table(tables["voting"].pivot_table(
            index=["kind", "n_predictions"], columns="model", values="accuracy", sort=False)
            .reset_index().round(3)),
        "",
        "![voting](paper_voting.png) ![confusion](paper_confusion.png)",
        "",
        "## The paper's qualitative findings on this data",
        "",
        *findings(tables["grid"], tables["voting"]),
        "",
    ]
    return "\n".join(lines)


def run(settings: Settings, out: Path) -> list[Path]:
    from skcontact.evaluation import confusion_table
    from skcontact.presets import paper_grid

    start = time.perf_counter()
    train, test = common.load_splits("train", "test", quick=settings.quick)
    print(f"training data: {train}\ntest data:     {test}", flush=True)
    grid = paper_grid(settings.offsets_ms, settings.steps)
    fitted, grid_table, votes = grid_stage(train, test, grid, settings)
    selected, cv_table = selection_stage(train, grid, votes, settings)
    final_rows, voting = final_stage(train, test, grid, fitted, selected, settings)
    best_model = max(MODELS, key=lambda m: selected[m]["cv_accuracy"])
    base_names = list(settings.baselines)
    config = baseline_config(grid, selected, best_model, settings)
    if config_name(config) != selected[best_model]["config"]:
        base_names.insert(0, best_model)  # the best network on the baselines' windows too
    base_rows = baseline_stage(train, test, config, base_names, settings)
    for row in base_rows:
        if row["model"] == best_model:
            row["model"] = f"{best_model} ({row['config']})"
    tables = {"grid": grid_under_rules(grid_table, votes, selected), "cv": cv_table,
              "final": final_rows, "baselines": base_rows, "voting": voting,
              "intervals": intervals(final_rows + base_rows, test),
              "comparisons": comparisons(best_model, final_rows, base_rows, test),
              "per_class": per_class(final_rows, best_model, test)}
    confusion = sum(confusion_table(test.y, r["predicted"], labels=np.unique(test.y))
                    for r in final_rows if r["model"] == best_model)
    return write(out, settings, train, test, tables, votes, best_model, selected, confusion,
                 time.perf_counter() - start)


def write(out, settings, train, test, tables, votes, best_model, selected, confusion,
          total_s) -> list[Path]:
    """Every CSV, figure and the markdown summary into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    csvs = {"paper_grid.csv": tables["grid"], "paper_grid_voting.csv": votes,
            "paper_cv.csv": tables["cv"], "paper_voting.csv": tables["voting"],
            "paper_best_models.csv": pd.DataFrame(tables["final"]).drop(columns="predicted"),
            "paper_baselines.csv": pd.DataFrame(tables["baselines"]).drop(columns="predicted"),
            "paper_per_class.csv": tables["per_class"],
            "paper_comparisons.csv": tables["comparisons"]}
    written = []
    for name, frame in csvs.items():
        frame.to_csv(out / name, index=False)
        written.append(out / name)
    written += figures(out, tables["grid"], tables["voting"], confusion, best_model, selected,
                       len(settings.seeds))
    summary = out / "paper.md"
    summary.write_text(report(settings, train, test, tables, best_model, total_s))
    return [*written, summary]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="one configuration, a few recordings and epochs: a smoke test")
    parser.add_argument("--out", type=Path, default=RESULTS,
                        help="folder for CSV, PNG and markdown (default benchmarks/results)")
    parser.add_argument("--seeds", type=common.positive_int, default=None,
                        help="seeds of the final fits (3)")
    common.add_run_options(parser, jobs="fits run at once, each in its own process")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    start = time.perf_counter()
    written = run(Settings.from_args(args), args.out)
    print(f"paper: {time.perf_counter() - start:.0f} s; wrote "
          + ", ".join(str(p) for p in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
