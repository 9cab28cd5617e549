"""Tuning benchmark: a joint Optuna study on the built-in set against the paper's configuration,
and the time pruning saves.

Two studies with the same space, sampler seed, folds and trial budget run side by side, in
two processes of one torch thread each (so both see the same machine load): one with the
default median pruner, one without pruning. Their first 10 trials (TPE's random start-up)
are the same configurations, so that part compares like with like. Then the paper's
configuration of the same model is scored by the same grouped cross-validation, and the
best trial and the paper's configuration are refitted on the training split and scored on
the test split.

    python benchmarks/bench_tuning.py --model lstm --n-trials 30 --cv 3 --max-epochs 15 \\
        --patience 5 --out benchmarks/results
    python benchmarks/bench_tuning.py --quick        # a smoke test (seconds to minutes)

Writes ``tuning.md`` (summary) and ``tuning_trials.csv`` (every trial of both studies).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import tempfile
import time
from pathlib import Path

import common
import numpy as np


def load(quick: bool, seed: int):
    train, test = common.load_splits("train", "test", quick=quick, seed=seed)
    return (train.X, train.y, train.groups), (test.X, test.y, test.groups)


def run_study(spec):
    """One study in its own process; returns a JSON-ready summary."""
    import optuna
    import torch

    from skcontact.tuning import Run, Scoring, StudyStorage, default_space, paper_pipeline, tune

    torch.set_num_threads(1)
    (X, y, groups), _ = load(spec["quick"], spec["seed"])
    estimator = paper_pipeline(spec["model"], max_epochs=spec["max_epochs"],
                               patience=spec["patience"], verbose=0)
    start = time.perf_counter()
    result = tune(
        estimator, X, y, groups, space=default_space(spec["model"]),
        scoring=Scoring(cv=spec["cv"], monitor=spec["monitor"]),
        storage=StudyStorage(spec["storage"], study_name=spec["name"]),
        run=Run(n_trials=spec["n_trials"], random_state=spec["seed"], progress=False,
                # without pruning: report every epoch like the pruned study (same storage
                # writes, learning curves for the replay below) but never prune
                pruner=None if spec["pruning"] else optuna.pruners.ThresholdPruner(lower=-1e9),
                timeout=spec["timeout"]),
        refit=False,
    )
    wall = time.perf_counter() - start
    trials = []
    for trial in result.study.get_trials():
        trials.append({
            "study": spec["name"], "number": trial.number, "state": trial.state.name,
            "value": trial.value, "seconds": trial.duration.total_seconds(),
            "infeasible": "infeasible" in trial.user_attrs,
            "pruned_in_fold": trial.user_attrs.get("pruned_in_fold"),
            "cv_scores": trial.user_attrs.get("cv_scores"),
            "latency_ms": trial.user_attrs.get("latency_ms"),
            "curve": sorted(trial.intermediate_values.items()),
            **trial.params,
        })
    best = result.study.best_trial
    return {"name": spec["name"], "wall_s": wall, "trials": trials, "best_number": best.number,
            "best_value": best.value, "best_params": best.params,
            "best_cv_scores": best.user_attrs["cv_scores"],
            "best_latency_ms": best.user_attrs.get("latency_ms")}


def candidate_pruners():
    """Pruners replayed on the learning curves of the study without pruning."""
    import optuna

    P = optuna.pruners
    return {
        "MedianPruner(5 trials, warm-up 3)": P.MedianPruner(5, 3),
        "MedianPruner(10 trials, warm-up 10)": P.MedianPruner(10, 10),
        "PatientPruner(MedianPruner(10, 10), patience 10) (default)": P.PatientPruner(
            P.MedianPruner(10, 10), patience=10),
        "PercentilePruner(25 %, 10 trials, warm-up 10)": P.PercentilePruner(25.0, 10, 10),
        "SuccessiveHalvingPruner()": P.SuccessiveHalvingPruner(),
        "HyperbandPruner()": P.HyperbandPruner(),
    }


def replay(trials, pruner):
    """Feed recorded learning curves, in trial order, to ``pruner``.

    Returns (trials pruned, share of epochs trained, best value kept, rank-1 trial kept).
    """
    import optuna

    study = optuna.create_study(direction="maximize", pruner=pruner)
    run = total = pruned = 0
    kept = []
    for row in trials.sort_values("number").itertuples():
        trial, curve = study.ask(), row.curve
        total += len(curve)
        for index, (step, value) in enumerate(curve):
            trial.report(value, step)
            if trial.should_prune():
                run += index + 1
                pruned += 1
                study.tell(trial, state=optuna.trial.TrialState.PRUNED)
                break
        else:
            run += len(curve)
            study.tell(trial, row.value)
            kept.append(row.value)
    best = trials["value"].max()
    return pruned, run / max(total, 1), max(kept, default=float("nan")), best in kept


def replay_table(trials, monitor) -> list:
    """Markdown lines: the candidate pruners replayed on the complete trials' curves."""
    curves = trials[trials["state"] == "COMPLETE"]
    if not len(curves) or curves["curve"].map(len).min() == 0:
        return []
    lines = [
        "",
        f"Pruners replayed on the {len(curves)} learning curves of the study without pruning "
        f"(per-epoch `{monitor}`" + (", negated" if monitor.endswith("_loss") else "")
        + ", in trial order; epochs trained as a proxy for time; the best of all is "
        f"{curves['value'].max():.4f}):",
        "",
        "| pruner | trials pruned | epochs trained | best kept | overall best kept |",
        "|---|---|---|---|---|",
    ]
    for name, pruner in candidate_pruners().items():
        n_pruned, share, best_kept, top = replay(curves, pruner)
        lines.append(f"| {name} | {n_pruned} | {share:.0%} | {best_kept:.4f} | "
                     f"{'yes' if top else 'no'} |")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--model", default="lstm", choices=["gru", "lstm", "convtran"])
    parser.add_argument("--n-trials", type=int, default=30)
    parser.add_argument("--cv", type=int, default=3)
    parser.add_argument("--max-epochs", type=int, default=15)
    parser.add_argument("--patience", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timeout", type=float, default=None,
                        help="each study starts no new trial after this many seconds")
    parser.add_argument("--monitor", default="valid_acc", choices=["valid_acc", "valid_loss"],
                        help="per-epoch score reported for pruning (valid_loss negated)")
    parser.add_argument("--quick", action="store_true", help="tiny subset, 1 epoch, 3 trials")
    parser.add_argument("--out", default=None, help="directory for tuning.md and .csv")
    parser.add_argument("--replay", default=None, metavar="CSV",
                        help="only replay the candidate pruners on a tuning_trials.csv")
    args = parser.parse_args(argv)
    if args.replay:
        import optuna
        import pandas as pd

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        trials = pd.read_csv(args.replay)
        trials["curve"] = trials["curve"].map(json.loads)
        print("\n".join(replay_table(trials[trials["study"].str.endswith("-unpruned")],
                                      args.monitor)))
        return 0
    if args.quick:
        args.n_trials, args.cv, args.max_epochs, args.patience = 3, 2, 1, 1

    import optuna
    import pandas as pd
    import torch

    from skcontact.tuning import cv_score, paper_pipeline

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    workdir = Path(tempfile.mkdtemp(prefix="bench-tuning-"))
    specs = [
        {"name": f"{args.model}-{kind}", "pruning": kind == "pruned",
         "storage": f"sqlite:///{workdir / (kind + '.db')}", "model": args.model,
         "n_trials": args.n_trials, "cv": args.cv, "max_epochs": args.max_epochs,
         "patience": args.patience, "seed": args.seed, "quick": args.quick,
         "timeout": args.timeout, "monitor": args.monitor}
        for kind in ("pruned", "unpruned")
    ]
    print(f"{args.model}: {args.n_trials} trials, {args.cv}-fold grouped CV, <= "
          f"{args.max_epochs} epochs (patience {args.patience}); two studies side by side "
          f"(pruning on / off), load average {os.getloadavg()[0]:.1f}", flush=True)
    start = time.perf_counter()
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        studies = pool.map(run_study, specs)
    studies_wall = time.perf_counter() - start

    torch.set_num_threads(1)
    (X, y, groups), (X_test, y_test, groups_test) = load(args.quick, args.seed)
    args.train_size = f"{len(np.unique(groups))} recordings, {len(y)} contacts"
    args.test_size = f"{len(np.unique(groups_test))} recordings, {len(y_test)} contacts"

    def pipeline(**params):
        return paper_pipeline(args.model, max_epochs=args.max_epochs, patience=args.patience,
                              verbose=0).set_params(random_state=args.seed, **params)

    start = time.perf_counter()
    paper_scores = cv_score(pipeline(), X, y, groups, cv=args.cv)
    paper_wall = time.perf_counter() - start
    rows = [("paper's configuration", pipeline(), list(paper_scores))] + [
        (f"best of the study {study['name']} (trial #{study['best_number']})",
         pipeline(**study["best_params"]), study["best_cv_scores"]) for study in studies]
    table = [(label, scores, model.fit(X, y, groups=groups).score(X_test, y_test),
              model.decision_latency_ms()) for label, model, scores in rows]

    trials = pd.DataFrame(studies[0]["trials"] + studies[1]["trials"])
    report = summarise(args, studies, trials, table, paper_wall, studies_wall)
    print(report)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        suffix = "_quick" if args.quick else ""
        (out / f"tuning{suffix}.md").write_text(report + "\n")
        trials.assign(cv_scores=trials["cv_scores"].map(json.dumps),
                      curve=trials["curve"].map(json.dumps)).to_csv(
            out / f"tuning_trials{suffix}.csv", index=False)
        print(f"wrote {out / f'tuning{suffix}.md'} and {out / f'tuning_trials{suffix}.csv'}")
    return 0


def summarise(args, studies, trials, table, paper_wall, studies_wall) -> str:
    pruned, unpruned = studies
    params = [c for c in trials.columns if "__" in c]
    lines = [
        f"# Tuning benchmark: {args.model}, {args.n_trials} trials"
        + (" (quick)" if args.quick else ""),
        "",
        f"Built-in data set, training split ({args.train_size}); {args.cv}-fold "
        f"StratifiedGroupKFold over recordings; up to {args.max_epochs} epochs, early-stopping "
        f"patience {args.patience}; default joint space of `{args.model}` "
        f"(`skcontact.tuning.default_space`); TPE seeded with {args.seed}; one torch thread "
        "per study, both studies side by side on one shared 2-core machine. Test: refitted "
        f"on the training split, scored on the built-in test split ({args.test_size}). "
        "Reproduce: "
        f"`python benchmarks/bench_tuning.py --model {args.model} "
        + ("--quick" if args.quick else f"--n-trials {args.n_trials} --cv {args.cv} "
           f"--max-epochs {args.max_epochs} --patience {args.patience}")
        + (f" --timeout {args.timeout:g}" if args.timeout else "")
        + (f" --monitor {args.monitor}" if args.monitor != "valid_acc" else "") + "`.",
        "",
        "## Best trials vs the paper's configuration (same folds, same seed)",
        "",
        "| configuration | CV accuracy (mean ± sd) | folds | test accuracy | decision latency |",
        "|---|---|---|---|---|",
    ]
    for label, scores, test, latency in table:
        lines.append(f"| {label} | {np.mean(scores):.4f} ± {np.std(scores):.4f} | "
                     f"{', '.join(f'{v:.3f}' for v in scores)} | {test:.4f} | {latency:g} ms |")
    for study in studies:
        lines += ["", f"Best parameters of {study['name']} (trial #{study['best_number']}):", ""]
        lines += [f"- `{k}` = {v!r}" for k, v in sorted(study["best_params"].items())]
    lines += [
        "",
        "## Pruning",
        "",
        "| study | wall time | complete | pruned | infeasible | median s / trial |",
        "|---|---|---|---|---|---|",
    ]
    for study in studies:
        rows = trials[trials["study"] == study["name"]]
        infeasible = int(rows["infeasible"].sum())
        lines.append(
            f"| {study['name']} | {study['wall_s']:.0f} s | "
            f"{int((rows['state'] == 'COMPLETE').sum())} | "
            f"{int((rows['state'] == 'PRUNED').sum()) - infeasible} | {infeasible} | "
            f"{rows['seconds'].median():.1f} |")
    lines += [
        "",
        f"Wall time with pruning / without: {pruned['wall_s'] / unpruned['wall_s']:.2f}. Both "
        f"studies ran at the same time ({studies_wall:.0f} s for both; the study without "
        "pruning reports every epoch too, with a pruner that never prunes); the paper "
        f"configuration's cross-validation took {paper_wall:.0f} s.",
    ]
    first = [trials[(trials["study"] == s["name"]) & (trials["number"] < 10)] for s in studies]
    if len(first[0]) == len(first[1]) and first[0][params].reset_index(drop=True).equals(
            first[1][params].reset_index(drop=True)):
        a, b = (f["seconds"].to_numpy() for f in first)
        lines.append(
            f"The first {len(a)} trials are the same configurations in both studies (TPE's "
            f"random start-up): {a.sum():.0f} s with pruning, {b.sum():.0f} s without.")
    lines += replay_table(trials[trials["study"] == unpruned["name"]], args.monitor)
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
