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

import numpy as np


def load(quick: bool, seed: int):
    from skcontact.commands.tune import quick_subset
    from skcontact.datasets import load_panda_contacts

    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    data = (train.X, train.y, train.groups), (test.X, test.y, test.groups)
    if quick:
        data = quick_subset(*data[0], 3, seed), quick_subset(*data[1], 2, seed)
    return data


def run_study(spec):
    """One study in its own process; returns a JSON-ready summary."""
    import optuna
    import torch

    from skcontact.tuning import default_space, paper_pipeline, tune

    torch.set_num_threads(1)
    (X, y, groups), _ = load(spec["quick"], spec["seed"])
    estimator = paper_pipeline(spec["model"], max_epochs=spec["max_epochs"],
                               patience=spec["patience"], verbose=0)
    start = time.perf_counter()
    result = tune(
        estimator, X, y, groups, space=default_space(spec["model"]),
        n_trials=spec["n_trials"], cv=spec["cv"], storage=spec["storage"],
        study_name=spec["name"], random_state=spec["seed"], progress=False, refit=False,
        pruner=None if spec["pruning"] else optuna.pruners.NopPruner(),
        timeout=spec["timeout"],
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
            **trial.params,
        })
    best = result.study.best_trial
    return {"name": spec["name"], "wall_s": wall, "trials": trials, "best_number": best.number,
            "best_value": best.value, "best_params": best.params,
            "best_cv_scores": best.user_attrs["cv_scores"],
            "best_latency_ms": best.user_attrs.get("latency_ms")}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--model", default="lstm", choices=["gru", "lstm", "convtran"])
    parser.add_argument("--n-trials", type=int, default=30)
    parser.add_argument("--cv", type=int, default=3)
    parser.add_argument("--max-epochs", type=int, default=15)
    parser.add_argument("--patience", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timeout", type=float, default=None,
                        help="each study starts no new trial after this many seconds")
    parser.add_argument("--quick", action="store_true", help="tiny subset, 1 epoch, 3 trials")
    parser.add_argument("--out", default=None, help="directory for tuning.md and .csv")
    args = parser.parse_args(argv)
    if args.quick:
        args.n_trials, args.cv, args.max_epochs, args.patience = 3, 2, 1, 1

    import pandas as pd
    import torch

    from skcontact.tuning import cv_score, paper_pipeline

    workdir = Path(tempfile.mkdtemp(prefix="bench-tuning-"))
    specs = [
        {"name": f"{args.model}-{kind}", "pruning": kind == "pruned",
         "storage": f"sqlite:///{workdir / (kind + '.db')}", "model": args.model,
         "n_trials": args.n_trials, "cv": args.cv, "max_epochs": args.max_epochs,
         "patience": args.patience, "seed": args.seed, "quick": args.quick,
         "timeout": args.timeout}
        for kind in ("pruned", "unpruned")
    ]
    print(f"{args.model}: {args.n_trials} trials, {args.cv}-fold grouped CV, <= "
          f"{args.max_epochs} epochs (patience {args.patience}); two studies side by side "
          f"(pruning on / off), load average {os.getloadavg()[0]:.1f}", flush=True)
    start = time.perf_counter()
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        pruned, unpruned = pool.map(run_study, specs)
    studies_wall = time.perf_counter() - start

    torch.set_num_threads(1)
    (X, y, groups), (X_test, y_test, _) = load(args.quick, args.seed)
    paper = paper_pipeline(args.model, max_epochs=args.max_epochs, patience=args.patience,
                           verbose=0).set_params(random_state=args.seed)
    start = time.perf_counter()
    paper_scores = cv_score(paper, X, y, groups, cv=args.cv)
    paper_wall = time.perf_counter() - start
    best = paper_pipeline(args.model, max_epochs=args.max_epochs, patience=args.patience,
                          verbose=0).set_params(random_state=args.seed, **pruned["best_params"])
    paper_test = paper.fit(X, y, groups=groups).score(X_test, y_test)
    best_test = best.fit(X, y, groups=groups).score(X_test, y_test)

    trials = pd.DataFrame(pruned["trials"] + unpruned["trials"])
    report = summarise(args, pruned, unpruned, trials, paper_scores, paper_wall, studies_wall,
                       paper_test, best_test, best.decision_latency_ms(),
                       paper.decision_latency_ms())
    print(report)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        suffix = "_quick" if args.quick else ""
        (out / f"tuning{suffix}.md").write_text(report + "\n")
        trials.assign(cv_scores=trials["cv_scores"].map(json.dumps)).to_csv(
            out / f"tuning_trials{suffix}.csv", index=False)
        print(f"wrote {out / f'tuning{suffix}.md'} and {out / f'tuning_trials{suffix}.csv'}")
    return 0


def summarise(args, pruned, unpruned, trials, paper_scores, paper_wall, studies_wall,
              paper_test, best_test, best_latency, paper_latency) -> str:
    def counts(name):
        states = trials[trials["study"] == name]
        infeasible = int(states["infeasible"].sum())
        return (int((states["state"] == "COMPLETE").sum()),
                int((states["state"] == "PRUNED").sum()) - infeasible, infeasible)

    params = [c for c in trials.columns if "__" in c]
    first = trials[trials["number"] < 10].pivot(index="number", columns="study",
                                                values="seconds")
    by_study = [trials[(trials["study"] == r["name"]) & (trials["number"] < 10)]
                for r in (pruned, unpruned)]
    same_start = len(by_study[0]) == len(by_study[1]) and (
        by_study[0][params].reset_index(drop=True).equals(by_study[1][params].reset_index(
            drop=True)))
    lines = [
        f"# Tuning benchmark: {args.model}, {args.n_trials} trials"
        + (" (quick)" if args.quick else ""),
        "",
        f"Built-in data set, training split; {args.cv}-fold StratifiedGroupKFold over "
        f"recordings; up to {args.max_epochs} epochs, early-stopping patience "
        f"{args.patience}; default joint space of `{args.model}` "
        "(`skcontact.tuning.default_space`); TPE seeded with "
        f"{args.seed}; one torch thread per study, both studies side by side on one shared "
        f"machine. Reproduce: `python benchmarks/bench_tuning.py --model {args.model} "
        + ("--quick" if args.quick else f"--n-trials {args.n_trials} --cv {args.cv} "
           f"--max-epochs {args.max_epochs} --patience {args.patience}")
        + (f" --timeout {args.timeout:g}" if args.timeout else "") + "`.",
        "",
        "## Best trial vs the paper's configuration (same folds, same seed)",
        "",
        "| configuration | CV accuracy (mean ± sd) | folds | test accuracy | decision latency |",
        "|---|---|---|---|---|",
        f"| best trial #{pruned['best_number']} (pruned study) | "
        f"{np.mean(pruned['best_cv_scores']):.4f} ± {np.std(pruned['best_cv_scores']):.4f} | "
        f"{', '.join(f'{s:.3f}' for s in pruned['best_cv_scores'])} | {best_test:.4f} | "
        f"{best_latency:g} ms |",
        f"| paper's {args.model} configuration | {paper_scores.mean():.4f} ± "
        f"{paper_scores.std():.4f} | {', '.join(f'{s:.3f}' for s in paper_scores)} | "
        f"{paper_test:.4f} | {paper_latency:g} ms |",
        f"| best trial #{unpruned['best_number']} (unpruned study) | "
        f"{np.mean(unpruned['best_cv_scores']):.4f} | | | |",
        "",
        "Best parameters (pruned study):",
        "",
        *[f"- `{name}` = {value!r}" for name, value in sorted(pruned["best_params"].items())],
        "",
        "## Pruning",
        "",
        "| study | wall time | complete | pruned | infeasible | median s / trial |",
        "|---|---|---|---|---|---|",
    ]
    for result in (pruned, unpruned):
        name = result["name"]
        complete, pruned_n, infeasible = counts(name)
        seconds = trials.loc[trials["study"] == name, "seconds"].median()
        lines.append(f"| {name} | {result['wall_s']:.0f} s | {complete} | {pruned_n} | "
                     f"{infeasible} | {seconds:.1f} |")
    ratio = pruned["wall_s"] / unpruned["wall_s"]
    lines += [
        "",
        f"Wall time with pruning / without: {ratio:.2f}. Both studies ran at the same time "
        f"({studies_wall:.0f} s for both); the paper configuration's CV took "
        f"{paper_wall:.0f} s.",
    ]
    if same_start and len(first):
        a, b = (first[f"{args.model}-pruned"], first[f"{args.model}-unpruned"])
        lines.append(
            f"The first {len(first)} trials are the same configurations in both studies "
            f"(TPE's random start-up): {a.sum():.0f} s with pruning, {b.sum():.0f} s without "
            f"(median ratio per trial {np.median(a / b):.2f}).")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
