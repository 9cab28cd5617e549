"""The deployable recommendation: per budget, the best cross-validated candidate whose
streamed per-decision compute stays within the cap, scored on the benchmark split.

The choice is the package's: ``skcontact.presets.choose_recommendations`` on the
built-in training split (grouped cross-validation of ``default_candidates()`` at every
budget, 3 folds, seed 0; per budget the best pick, and the best whose compute is within
``skcontact.presets.COMPUTE_CAP_MS``, each pick fitted on the training split and its
compute streamed through ``StreamingClassifier``). Here:

1. ``--step choose``: that choice — the cross-validation on ``--jobs`` cores, then this
   process pinned to one CPU (``--cpu``) for the compute — compared with the package's
   stored ``skcontact.presets.builtin_recommendations()`` (the full check of the stored
   file; the test suite checks a reduced path), the deployable and accuracy rows per
   budget then scored once on the 900
   benchmark contacts. ``--recorded-compute`` takes the compute of every pick the stored
   file recorded instead of measuring it again: the cross-validation alone decides.
2. ``--step measure``: the deployable rows streamed again, in fresh runs under default
   scheduling and under SCHED_FIFO (needs the privilege to set it), pinned to one CPU ->
   ``results/deployable_measured.{md,csv}``.

On this shared 2-core VM the same model's compute varies between back-to-back replays by
up to 2x in the median (0.34-0.72 ms for Hydra on the 100 ms prefix, 2026-12-22), and
CPU 1 takes most of the VM's interrupts (ten times CPU 0's softirq time): the default
``--cpu 0`` pins to CPU 0; a candidate whose median p99 is near the cap can fall either
side of it in another run. Measure on idle cores: the page records the load average.

-> ``results/deployable.{md,csv}`` and ``results/deployable_recommendations.json`` (the
choice, to copy to ``src/skcontact/presets/data/recommendations.json`` when it should
replace the package's). Fitted models are cached under ``benchmarks/.cache/deployable/``.

Run::

    python benchmarks/bench_deployable.py --step choose --jobs 2 [--recorded-compute]
    python benchmarks/bench_deployable.py --step measure --runs 3
"""

from __future__ import annotations

import argparse
import os
import re
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import common
import pandas as pd

import skcontact
from skcontact.evaluation import frontier_row, streamed_compute
from skcontact.presets import (
    COMPUTE_CAP_MS,
    Recommendation,
    builtin_recommendations,
    choose_recommendations,
    cross_validate_candidates,
)

RESULTS = Path(__file__).resolve().parent / "results"
CACHE = Path(__file__).resolve().parent / ".cache" / "deployable"


@dataclass
class Settings(common.Settings):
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
            return skcontact.load(path)
    model = common.fit(common.candidate_pipeline(d, candidate), train).clf
    skcontact.save(model, path)
    return model


def choose(settings, cpu, recorded: bool):
    """The package's choice on the training split, and each row scored on the benchmark
    split: ``(recommendations, table, pinned)``."""
    train, bench = common.load_splits("train", "benchmark")
    builtin = builtin_recommendations()
    cv = cross_validate_candidates(train.X, train.y, train.groups, n_jobs=settings.jobs,
                                   n_threads=1, verbose=True)
    pinned = common.pin(cpu)
    chosen = choose_recommendations(
        train.X, train.y, train.groups, cv_results=cv, n_contacts=settings.contacts,
        repeats=settings.repeats, compute_from=builtin if recorded else None,
        human_recall_from=builtin, verbose=True)
    rows = []
    for r in chosen.table().query("aim != 'human_recall'").itertuples():
        row = Recommendation.from_candidate(r.candidate, r.decides_at_ms)
        score = frontier_row(r.candidate, "skcontact", r.budget_ms, bench.y,
                             fitted(row.candidate, row.decides_at_ms, train).predict(bench.X),
                             bench.groups)
        rows.append({**r._asdict(), "accuracy": score["accuracy"], "ci_low": score["ci_low"],
                     "ci_high": score["ci_high"], "recall_human": score["recall_human"],
                     "n_contacts": score["n_contacts"]})
    compute = chosen.compute[["candidate", "decides_at_ms", "p99_worst_ms", "runs_on"]]
    table = pd.DataFrame(rows).drop(columns="Index").merge(
        compute, on=["candidate", "decides_at_ms"], how="left")
    return chosen, table, pinned


def page(chosen, table: pd.DataFrame, settings, pinned: str, load: tuple,
         elapsed: float, recorded: bool) -> str:
    same = chosen.same_choice(builtin_recommendations())
    compute = ("the compute the package's stored file recorded (`--recorded-compute`), "
               "measured only for picks it lacks" if recorded else
               f"p99 of the compute of every prediction while {settings.contacts} training "
               "contacts stream through `StreamingClassifier(model)` (the default backend, "
               f"one thread, {pinned}; {settings.repeats} replays: the median of their p99, "
               "and the worst)")
    lines = [
        "# The deployable recommendation: within the compute cap", "",
        f"`python benchmarks/bench_deployable.py --step choose --jobs {settings.jobs}"
        f"{' --recorded-compute' if recorded else ''}` — {common.environment(1)}. "
        f"1-minute load average {load[0]:.2f} before, {load[1]:.2f} after; {elapsed:.0f} s.",
        "",
        "Per budget, what `skcontact.presets.choose_recommendations` chose on the "
        f"{chosen.settings['n_contacts']} training contacts (grouped cross-validation of "
        f"`default_candidates()`, {chosen.settings['cv']} folds), without and with the cap "
        f"of {COMPUTE_CAP_MS:g} ms per decision (`skcontact.presets.COMPUTE_CAP_MS`): "
        f"{compute}. A pick over the cap is struck out and the next best measured. "
        f"The same rows as the package's `builtin_recommendations()`: "
        f"**{'yes' if same else 'no'}**. "
        "Accuracy: fitted on the training split, scored once on the 900 benchmark contacts, "
        "95 % recording-level bootstrap interval.", "",
        "| budget ms | aim | configuration | decides at | CV accuracy | p99 ms (worst) "
        "| runs on | benchmark accuracy [95 % CI] | human recall | struck out (p99) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table.itertuples():
        lines.append(
            f"| {r.budget_ms} | {r.aim} | {r.candidate} | {r.decides_at_ms:g} | "
            f"{r.cv_accuracy:.3f} | {r.p99_ms:.2f} ({r.p99_worst_ms:.2f}) | {r.runs_on} | "
            f"{common.interval(r.accuracy, r.ci_low, r.ci_high)} | {r.recall_human:.3f} | "
            f"{r.struck_out or '—'} |")
    lines += ["", common.RECALL_NOTE]
    return "\n".join(lines) + "\n"


def measure(settings, runs: int) -> pd.DataFrame:
    """The deployable rows' compute, again: ``runs`` fresh measurements each under default
    scheduling and under SCHED_FIFO (the process pinned to one CPU for both), as a
    robot's real-time loop runs (docs/realtime.md)."""
    from skcontact.utils import torch_threads

    train, bench = common.load_splits("train", "benchmark")
    deployable = builtin_recommendations().table().query("aim == 'deployable'")
    chosen = deployable.drop_duplicates(["candidate", "decides_at_ms"])
    X = bench.X[: settings.contacts]
    rows = []
    for r in chosen.itertuples():
        with torch_threads(1):
            model = fitted(r.candidate, r.decides_at_ms, train)
        for run in range(runs):
            for fifo in (False, True):
                with common.realtime_priority(fifo):
                    timed = streamed_compute(model, X, n_threads=1)
                median, p99, worst = timed.percentiles()
                rows.append({"candidate": r.candidate, "decides_at_ms": r.decides_at_ms,
                             "budgets": ", ".join(str(b) for b in deployable.budget_ms[
                                 (deployable.candidate == r.candidate)
                                 & (deployable.decides_at_ms == r.decides_at_ms)]),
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
        f"{settings.contacts} --runs {table.run.nunique()}` — {common.environment(1)}; "
        f"{pinned}. 1-minute load average {load[0]:.2f} before, {load[1]:.2f} after; "
        f"{elapsed:.0f} s.", "",
        f"Each deployable row (the choices within the cap of `deployable.md`), fitted on "
        f"the training split, streams the first {settings.contacts} benchmark contacts "
        "through `StreamingClassifier(model)` (default backend, one thread) in "
        f"{table.run.nunique()} fresh runs under each scheduling: default, and SCHED_FIFO "
        "priority 10 — as docs/realtime.md runs a robot's loop, other processes on the core "
        "waiting instead of preempting a prediction. Per run, the 99th percentile of every "
        "prediction's compute; below, its median and maximum over the runs (ms). Median "
        f"compute per prediction over all runs: {medians.get('default', float('nan')):.3f} ms "
        f"default, {medians.get('SCHED_FIFO', float('nan')):.3f} ms SCHED_FIFO.", "",
        common.markdown_table(wide.reset_index()), "",
        f"Cap: `skcontact.presets.COMPUTE_CAP_MS` = {COMPUTE_CAP_MS:g} ms.", ""])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--step", choices=("choose", "measure"), required=True)
    parser.add_argument("--contacts", type=common.positive_int, default=300,
                        help="contacts streamed per compute measurement (choose: training "
                             "contacts, at most 255; measure: benchmark contacts)")
    parser.add_argument("--repeats", type=common.positive_int, default=5,
                        help="replays per compute measurement (their median p99 counts)")
    parser.add_argument("--runs", type=common.positive_int, default=3,
                        help="measure step: fresh measurements per scheduling")
    parser.add_argument("--cpu", type=int, default=0,
                        help="the CPU the compute is measured on (an index into the "
                             "allowed ones; out of range: the last)")
    parser.add_argument("--recorded-compute", action="store_true",
                        help="choose step: the compute the package's stored file recorded")
    parser.add_argument("--out", type=Path, default=RESULTS)
    common.add_run_options(parser)
    args = parser.parse_args(argv)
    settings = Settings(jobs=args.jobs, threads=args.threads, contacts=args.contacts,
                        repeats=args.repeats)
    CACHE.mkdir(parents=True, exist_ok=True)
    args.out.mkdir(parents=True, exist_ok=True)
    before, start = os.getloadavg()[0], time.perf_counter()
    if args.step == "measure":
        pinned = common.pin(args.cpu)
        table = measure(settings, args.runs)
        table.to_csv(args.out / "deployable_measured.csv", index=False)
        (args.out / "deployable_measured.md").write_text(measured_page(
            table, settings, pinned, (before, os.getloadavg()[0]),
            time.perf_counter() - start))
        print((args.out / "deployable_measured.md").read_text())
        return 0
    chosen, table, pinned = choose(settings, args.cpu, args.recorded_compute)
    chosen.save(args.out / "deployable_recommendations.json")
    table.to_csv(args.out / "deployable.csv", index=False)
    (args.out / "deployable.md").write_text(
        page(chosen, table, settings, pinned, (before, os.getloadavg()[0]),
             time.perf_counter() - start, args.recorded_compute))
    print((args.out / "deployable.md").read_text())
    return 0 if chosen.same_choice(builtin_recommendations()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
