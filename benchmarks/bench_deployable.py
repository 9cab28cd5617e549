"""The deployable recommendation: per budget, the best cross-validated candidate whose
streamed per-decision compute stays within the cap (issue 20, item 4).

``skcontact.budgets.RECOMMENDED`` was the frontier's choice by grouped cross-validation
on the training recordings alone (``bench_frontier.py``, ``results/frontier_cv.csv``).
Some of those choices — MultiRocket on the prefix, a Hydra seed ensemble — cost several
milliseconds per decision in the real-time loop (``results/streaming_recommended.md``),
more than :data:`skcontact.budgets.COMPUTE_CAP_MS`. Here:

1. ``--step cv``: the frontier's cross-validation (the same 3 folds of training
   recordings, ``protocol.cross_validated``) of the candidates the frontier did not try
   (:data:`NEW_CANDIDATES`), beside the committed ``frontier_cv.csv``;
2. ``--step choose``: per budget, ``choose_per_decision_time`` over every candidate, then
   over the ones left after any whose compute is over the cap is struck out: each
   candidate it picks is fitted on the training split and its compute measured —
   ``skcontact.evaluation.streamed_compute`` on ``--contacts`` benchmark contacts, the
   default backend, one thread, pinned to one CPU, ``--repeats`` replays; its p99 is the
   median of the replays' 99th percentiles (the worst is recorded beside it) — until one
   is within the cap. Both the unconstrained and the capped choice are then scored once
   on the 900 benchmark contacts.

On this shared 2-core VM the same model's compute varies between back-to-back replays by
up to 2x in the median (0.34-0.72 ms for Hydra on the 100 ms prefix, 2026-12-22), and
CPU 1 takes most of the VM's interrupts (ten times CPU 0's softirq time): the default
``--cpu 0`` pins to CPU 0, and the median over replays is the statistic; a candidate whose
median p99 is near the cap can fall either side of it in another run.

-> ``results/deployable.{md,csv}``. Fitted models and measured compute are cached under
``benchmarks/.cache/deployable/`` (delete ``compute.csv`` to measure again). Measure on
idle cores: the page records the load average.

Run::

    python benchmarks/bench_deployable.py --step cv --jobs 2
    python benchmarks/bench_deployable.py --step choose
    python benchmarks/bench_deployable.py --step measure --runs 3

``--step measure`` streams the capped choices again, in fresh runs under default
scheduling and under SCHED_FIFO (needs the privilege to set it), pinned to one CPU ->
``results/deployable_measured.{md,csv}``.
"""

from __future__ import annotations

import argparse
import os
import re
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import protocol

import skcontact
from skcontact.budgets import COMPUTE_CAP_MS
from skcontact.evaluation import choose_per_decision_time, frontier_row, streamed_compute

RESULTS = Path(__file__).resolve().parent / "results"
CACHE = Path(__file__).resolve().parent / ".cache" / "deployable"
#: Budgets (ms), the frontier's.
DECISIONS = (25, 50, 75, 100, 150, 200, 300)
#: Candidates the frontier did not cross-validate that stream within the cap: Hydra's
#: module on the prefix with the augmentation that MultiRocket's rows use.
NEW_CANDIDATES = ("Hydra prefix + augmented",)
COMPUTE_COLUMNS = ["candidate", "decides_at", "runs_on", "p99_ms", "p99_worst_ms",
                   "median_ms", "max_ms", "predictions", "fit_s"]


@dataclass
class Settings(protocol.Settings):
    contacts: int = 300
    repeats: int = 5


def slug(candidate: str, d: float) -> str:
    return re.sub(r"[^a-z0-9]+", "_", f"{candidate} {d:g}".lower()).strip("_")


def fitted(candidate: str, d: float, train):
    """``candidate`` deciding at ``d``, fitted on the training split (cached model file)."""
    path = CACHE / f"{slug(candidate, d)}.skc"
    if path.is_file():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            return skcontact.load(path), float("nan")
    result = protocol.fit(protocol.decide_at(d, candidate), train)
    skcontact.save(result.clf, path)
    return result.clf, result.fit_s


def compute_row(candidate: str, d: float, train, bench, settings) -> dict:
    """Per-decision compute of ``candidate`` at ``d`` in the streaming loop."""
    from skcontact.utils import torch_threads

    with torch_threads(1):
        model, fit_s = fitted(candidate, d, train)
    X = bench.X[: settings.contacts]
    runs = [streamed_compute(model, X, n_threads=1) for _ in range(settings.repeats)]
    p99s = [run.percentiles((99,))[0] for run in runs]
    times = np.concatenate([run.times_ms for run in runs])
    print(f"compute {d:5.0f} ms {candidate:34s} on {runs[0].backend}: p99 "
          f"{np.median(p99s):.3f} ms, worst replay {max(p99s):.3f} ms", flush=True)
    return {"candidate": candidate, "decides_at": d, "runs_on": runs[0].backend,
            "p99_ms": float(np.median(p99s)), "p99_worst_ms": float(max(p99s)),
            "median_ms": float(np.median(times)),
            "max_ms": float(times.max()), "predictions": len(runs[0].times_ms),
            "fit_s": fit_s}


def measured(candidate, d, train, bench, settings) -> pd.Series:
    """The cached compute row of ``candidate`` at ``d``, measured now if absent."""
    path = CACHE / "compute.csv"
    table = pd.read_csv(path) if path.is_file() else pd.DataFrame(columns=COMPUTE_COLUMNS)
    if "p99_worst_ms" not in table:  # measured before the worst replay counted
        table = pd.DataFrame(columns=COMPUTE_COLUMNS)
    hit = table[(table.candidate == candidate) & (table.decides_at == d)]
    if len(hit):
        return hit.iloc[0]
    row = compute_row(candidate, d, train, bench, settings)
    table = pd.concat([table, pd.DataFrame([row])], ignore_index=True)
    table.to_csv(path, index=False)
    return pd.Series(row)


def cv_table() -> pd.DataFrame:
    frontier = pd.read_csv(RESULTS / "frontier_cv.csv")
    new = pd.read_csv(CACHE / "cv_new.csv")
    return pd.concat([frontier, new], ignore_index=True)


def capped_choice(cv, d, train, bench, settings) -> tuple[pd.Series, list[str]]:
    """The best candidate at ``d`` within the cap, and the ones struck out on the way."""
    struck, allowed = [], cv[cv.decision_ms <= d]
    while True:
        best = choose_per_decision_time(allowed).iloc[-1]
        cost = measured(best.candidate, best.decides_at, train, bench, settings)
        if cost.p99_ms <= COMPUTE_CAP_MS:
            return best, struck
        struck.append(f"{best.candidate} at {best.decides_at:g} ms ({cost.p99_ms:.2f} ms)")
        allowed = allowed[~((allowed.candidate == best.candidate)
                            & (allowed.decision_ms == best.decides_at))]


def choose(settings) -> pd.DataFrame:
    train, bench = protocol.load_splits("train", "benchmark")
    cv = cv_table()
    rows = []
    for d in DECISIONS:
        free = choose_per_decision_time(cv[cv.decision_ms <= d]).iloc[-1]
        capped, struck = capped_choice(cv, d, train, bench, settings)
        for kind, pick in (("unconstrained", free), ("within the cap", capped)):
            model, _ = fitted(pick.candidate, pick.decides_at, train)
            cost = measured(pick.candidate, pick.decides_at, train, bench, settings)
            score = frontier_row(pick.candidate, "skcontact", d, bench.y,
                                 model.predict(bench.X), bench.groups)
            rows.append({"budget_ms": d, "choice": kind, "candidate": pick.candidate,
                         "decides_at_ms": pick.decides_at, "cv_accuracy": pick.cv_accuracy,
                         "p99_ms": cost.p99_ms, "p99_worst_ms": cost.p99_worst_ms,
                         "median_ms": cost.median_ms,
                         "runs_on": cost.runs_on, "accuracy": score["accuracy"],
                         "ci_low": score["ci_low"], "ci_high": score["ci_high"],
                         "recall_human": score["recall_human"],
                         "n_contacts": score["n_contacts"],
                         "struck_out": "; ".join(struck) if kind != "unconstrained" else ""})
    return pd.DataFrame(rows)


def page(table: pd.DataFrame, settings, pinned: str, load: tuple, elapsed: float) -> str:
    lines = [
        "# The deployable recommendation: within the compute cap", "",
        f"`python benchmarks/bench_deployable.py --step choose` — {protocol.environment(1)}. "
        f"1-minute load average {load[0]:.2f} before, {load[1]:.2f} after; {elapsed:.0f} s.",
        "",
        f"Per budget, the candidate grouped cross-validation on the 255 training contacts "
        f"chose (`choose_per_decision_time`, the frontier's 3 folds; the frontier's "
        f"candidates and {', '.join(NEW_CANDIDATES)}), without and with the cap of "
        f"{COMPUTE_CAP_MS:g} ms per decision (`skcontact.budgets.COMPUTE_CAP_MS`): p99 of "
        f"the compute of every prediction while {settings.contacts} benchmark contacts "
        f"stream through `StreamingClassifier(model)` (the default backend, one thread, "
        f"{pinned}; {settings.repeats} replays: the median of their p99, and the worst). "
        "A candidate whose median p99 is over the cap is struck out and the next best "
        "measured. Accuracy: fitted on the training split, scored once on the 900 "
        "benchmark contacts, 95 % recording-level bootstrap interval.", "",
        "| budget ms | choice | configuration | decides at | CV accuracy | p99 ms (worst) "
        "| runs on | benchmark accuracy [95 % CI] | human recall | struck out (p99) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table.itertuples():
        lines.append(
            f"| {r.budget_ms} | {r.choice} | {r.candidate} | {r.decides_at_ms:g} | "
            f"{r.cv_accuracy:.3f} | {r.p99_ms:.2f} ({r.p99_worst_ms:.2f}) | {r.runs_on} | "
            f"{protocol.interval(r.accuracy, r.ci_low, r.ci_high)} | {r.recall_human:.3f} | "
            f"{r.struck_out or '—'} |")
    lines += ["", protocol.RECALL_NOTE]
    return "\n".join(lines) + "\n"


def measure(settings, runs: int) -> pd.DataFrame:
    """The capped choices' compute, again: ``runs`` fresh measurements each under default
    scheduling and under SCHED_FIFO (the process pinned to one CPU for both), as a
    robot's real-time loop runs (docs/realtime.md)."""
    from skcontact.utils import torch_threads

    train, bench = protocol.load_splits("train", "benchmark")
    capped = pd.read_csv(RESULTS / "deployable.csv")
    capped = capped[capped.choice == "within the cap"]
    chosen = capped.drop_duplicates(["candidate", "decides_at_ms"])
    X = bench.X[: settings.contacts]
    rows = []
    for r in chosen.itertuples():
        with torch_threads(1):
            model, _ = fitted(r.candidate, r.decides_at_ms, train)
        for run in range(runs):
            for fifo in (False, True):
                with protocol.realtime_priority(fifo):
                    timed = streamed_compute(model, X, n_threads=1)
                median, p99, worst = timed.percentiles()
                rows.append({"candidate": r.candidate, "decides_at_ms": r.decides_at_ms,
                             "budgets": ", ".join(str(b) for b in capped.budget_ms[
                                 (capped.candidate == r.candidate)
                                 & (capped.decides_at_ms == r.decides_at_ms)]),
                             "run": run, "scheduling": "SCHED_FIFO" if fifo else "default",
                             "median_ms": median, "p99_ms": p99, "max_ms": worst,
                             "predictions": len(timed.times_ms)})
                print(f"{r.candidate} at {r.decides_at_ms:g} ms, run {run}, "
                      f"{rows[-1]['scheduling']}: p99 {p99:.3f} ms", flush=True)
    return pd.DataFrame(rows)


def measured_page(table, settings, pinned, load, elapsed) -> str:
    wide = table.pivot_table(index=["decides_at_ms", "budgets", "candidate"],
                             columns="scheduling", values="p99_ms",
                             aggfunc=["median", "max"]).round(3)
    wide.columns = [f"p99 {stat} over runs, {sched}" for stat, sched in wide.columns]
    medians = table.groupby("scheduling").median_ms.median()
    return "\n".join([
        "# The recommended rows' compute, measured again", "",
        f"`python benchmarks/bench_deployable.py --step measure --contacts "
        f"{settings.contacts} --runs {table.run.nunique()}` — {protocol.environment(1)}; "
        f"{pinned}. 1-minute load average {load[0]:.2f} before, {load[1]:.2f} after; "
        f"{elapsed:.0f} s.", "",
        f"Each `RECOMMENDED` configuration (the capped choices of `deployable.md`), fitted on "
        f"the training split, streams the first {settings.contacts} benchmark contacts "
        "through `StreamingClassifier(model)` (default backend, one thread) in "
        f"{table.run.nunique()} fresh runs under each scheduling: default, and SCHED_FIFO "
        "priority 10 — as docs/realtime.md runs a robot's loop, other processes on the core "
        "waiting instead of preempting a prediction. Per run, the 99th percentile of every "
        "prediction's compute; below, its median and maximum over the runs (ms). Median "
        f"compute per prediction over all runs: {medians.get('default', float('nan')):.3f} ms "
        f"default, {medians.get('SCHED_FIFO', float('nan')):.3f} ms SCHED_FIFO.", "",
        protocol.markdown_table(wide.reset_index()), "",
        f"Cap: `skcontact.budgets.COMPUTE_CAP_MS` = {COMPUTE_CAP_MS:g} ms.", ""])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--step", choices=("cv", "choose", "measure"), required=True)
    parser.add_argument("--contacts", type=protocol.positive_int, default=300,
                        help="benchmark contacts streamed per compute measurement")
    parser.add_argument("--repeats", type=protocol.positive_int, default=5,
                        help="replays per compute measurement (their median p99 counts)")
    parser.add_argument("--runs", type=protocol.positive_int, default=3,
                        help="measure step: fresh measurements per scheduling")
    parser.add_argument("--cpu", type=int, default=0,
                        help="choose and measure steps: the CPU to pin to (an index into "
                             "the allowed ones; out of range: the last)")
    parser.add_argument("--out", type=Path, default=RESULTS)
    protocol.add_run_options(parser)
    args = parser.parse_args(argv)
    settings = Settings(jobs=args.jobs, threads=args.threads, contacts=args.contacts,
                        repeats=args.repeats)
    CACHE.mkdir(parents=True, exist_ok=True)
    if args.step == "cv":
        train = protocol.load_splits("train")[0]
        protocol.cross_validated(train, DECISIONS, NEW_CANDIDATES, settings).to_csv(
            CACHE / "cv_new.csv", index=False)
        return 0
    before, start = os.getloadavg()[0], time.perf_counter()
    pinned = protocol.pin(args.cpu)
    if args.step == "measure":
        table = measure(settings, args.runs)
        args.out.mkdir(parents=True, exist_ok=True)
        table.to_csv(args.out / "deployable_measured.csv", index=False)
        (args.out / "deployable_measured.md").write_text(measured_page(
            table, settings, pinned, (before, os.getloadavg()[0]),
            time.perf_counter() - start))
        print((args.out / "deployable_measured.md").read_text())
        return 0
    table = choose(settings)
    args.out.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out / "deployable.csv", index=False)
    (args.out / "deployable.md").write_text(
        page(table, settings, pinned, (before, os.getloadavg()[0]),
             time.perf_counter() - start))
    print((args.out / "deployable.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
