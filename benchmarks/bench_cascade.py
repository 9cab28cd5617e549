"""Decide as early as it is safe: the exit cascade against the fixed-time frontier, and
repeated calibration draws checking its risk statement.

1. **Exits**: graded Hydra on the whole prefix (``skcontact.cascade.default_exits`` with
   ``n_members=1``) at every decision time of the exit sets below, one model per seed,
   fitted on the built-in training split (255 contacts of 85 recordings; groups =
   recordings) — out-of-fold probabilities of the training contacts from 5 grouped folds
   (what ``ExitCascade(cv=5)`` calibrates on) and the refitted exits' probabilities of
   the benchmark split (900 contacts of 300 recordings, other placements). The package's
   default exits (``DEFAULT_EXIT_MS``, each a seed ensemble of ``DEFAULT_EXIT_MEMBERS``
   seeds) are the mean of their members' probabilities, as ``SeedEnsemble`` computes
   them. That default (exits, ε, guard grid) was chosen on the training split alone
   before this script scored it (``docs/howto/decide-early.md``).
2. **Cascades**: ``skcontact.cascade.calibrate_exits`` on the out-of-fold probabilities at
   each ε (``max_excess_error``, confidence 0.9), scored once on the benchmark split:
   accuracy and human recall with 95 % recording-bootstrap intervals, mean and p90
   decision time. The headline cascade is also fitted through ``ExitCascade`` itself and
   must give the same decisions (checked, the script fails otherwise).
3. **The check**: ``--draws`` random halves of the benchmark recordings calibrate the
   cascade on the benchmark probabilities (exits fitted on the training split); the other
   half measures the excess error (the recording-averaged fraction of contacts the
   cascade gets wrong and the last exit right) and, with the guard, the human recall.
   A draw fails when the held-out excess exceeds ε (or the recall falls below its
   target); the statement allows 1 - confidence = 10 % of draws plus the held-out half's
   own noise.

The aeon anchors (TEASER, probability threshold) are read from
``benchmarks/results/early.csv`` (``benchmarks/frontier_anchors.py``, the same 900
contacts, fitted on the same training split), not refitted here.

    OMP_NUM_THREADS=1 python benchmarks/bench_cascade.py --cache DIR   # cascade.*
    python benchmarks/bench_cascade.py --quick    # smoke test: few recordings, 10 draws
    python benchmarks/bench_cascade.py --simulated 100   # cascade_simulated.*: the fit
        # set is the training split plus the first 100 recordings of the simulator's
        # "training" plan (skcontact.datasets.load_simulated_contacts); the 25-200 ms
        # single-Hydra exits and the default exits, no draws

One torch thread per process (``OMP_NUM_THREADS=1``) is several times faster than
torch's default on two shared cores; ``--cache DIR`` keeps each exit's probabilities
(keyed by the contacts' fingerprint, time and seed) so a rerun refits nothing but the
shipped ``ExitCascade``.
"""

from __future__ import annotations

import argparse
import hashlib
import time
from pathlib import Path

import common
import numpy as np
import pandas as pd
import torch
from sklearn.base import clone

from skcontact.cascade import (
    DEFAULT_EXIT_MEMBERS,
    DEFAULT_EXIT_MS,
    DEFAULT_GUARD_THRESHOLDS,
    DEFAULT_MAX_EXCESS_ERROR,
    ExitCascade,
    calibrate_exits,
    default_exits,
)
from skcontact.deployment import deployment_spec
from skcontact.evaluation import cv_splits
from skcontact.evaluation.statistics import bootstrap_accuracy, bootstrap_recall
from skcontact.exit_rule import ExitRule
from skcontact.safety import recording_risks
from skcontact.utils import fit_with_groups

RESULTS = Path(__file__).parent / "results"
#: The exit sets of one graded Hydra each: the package's earlier default and one reaching
#: down to 10 ms (still scored), and the package's default (its members' mean).
EXIT_SETS = {"25-200 ms": (25, 50, 75, 100, 150, 200),
             "10-200 ms": (10, 15, 20, 25, 50, 100, 200)}
DEFAULT_SET = (f"default {DEFAULT_EXIT_MS[0]}-{DEFAULT_EXIT_MS[-1]} ms, "
               f"{DEFAULT_EXIT_MEMBERS} seeds")
#: ε that the training-split exploration chose for a mean decision within 60 ms (the
#: default ε stays the stronger 0.05; docs/howto/decide-early.md).
CRITERION_EPSILON = 0.12
#: ε of the cascades scored, and of the draws (on the default exits).
EPSILONS = tuple(sorted({0.02, 0.05, 0.10, 0.15, 0.20, CRITERION_EPSILON,
                         DEFAULT_MAX_EXCESS_ERROR}))
DRAW_EPSILONS = tuple(sorted({0.05, 0.10, CRITERION_EPSILON, DEFAULT_MAX_EXCESS_ERROR}))
#: ε of the headline cascade (``ExitCascade``'s default); ``--quick``'s few recordings
#: certify nothing stricter than 0.5.
HEADLINE, QUICK_EPSILON = DEFAULT_MAX_EXCESS_ERROR, 0.5
CONFIDENCE = 0.9
GUARD_RECALL = 0.9
FOLDS = 5


def exit_probabilities(train, bench, decision_ms, seed, cache=None):
    """Out-of-fold probabilities of the training contacts, and the benchmark's from the
    exit (one graded Hydra seeded ``seed``) refitted on all of them (the order of
    ``ExitCascade``'s fits). With ``cache`` (a folder), each part is read from there
    when an earlier run stored it for the same contacts, time and seed, else computed
    and stored."""
    (exit_,) = default_exits([decision_ms], random_state=seed, n_members=1)
    classes = np.unique(train.y)
    key = f"{decision_ms:g}ms_seed{seed}_{digest(train)}"

    def out_of_fold():
        oof = np.zeros((len(train.y), len(classes)))
        for fit_idx, held in cv_splits(train.X, train.y, train.groups, FOLDS):
            fitted = fit_with_groups(clone(exit_), train.X[fit_idx], train.y[fit_idx],
                                     train.groups[fit_idx])
            oof[np.ix_(held, np.searchsorted(classes, fitted.classes_))] = \
                fitted.predict_proba(train.X[held])
        return oof

    def benchmark():
        fitted = fit_with_groups(clone(exit_), train.X, train.y, train.groups)
        return fitted.predict_proba(bench.X)

    return (cached(cache, f"oof_{key}", out_of_fold),
            cached(cache, f"bench_{key}_{digest(bench)}", benchmark), classes)


def digest(data) -> str:
    """A short fingerprint of a ContactSet's signals, labels and recordings (the labels as
    fixed-width text: an object array's bytes are its pointers)."""
    sha = hashlib.sha256()
    for array in (data.X, np.asarray(data.y).astype(str), data.groups):
        sha.update(np.ascontiguousarray(array).tobytes())
    return sha.hexdigest()[:12]


def cached(folder, name, compute):
    """``compute()``, through ``folder/name.npy`` when ``folder`` is given."""
    if folder is None:
        return compute()
    path = Path(folder) / f"{name}.npy"
    if path.is_file():
        return np.load(path)
    value = compute()
    path.parent.mkdir(parents=True, exist_ok=True)
    np.save(path, value)
    return value


def scored(name, labels, decided_ms, data, classes, extra=None) -> dict:
    predicted = classes[labels] if labels.dtype.kind in "iu" else labels
    acc = bootstrap_accuracy(data.y, predicted, data.groups, random_state=0)
    rec = bootstrap_recall(data.y, predicted, data.groups, label="human", random_state=0)
    return {"method": name, "accuracy": acc.estimate, "accuracy_low": acc.ci_low,
            "accuracy_high": acc.ci_high, "human_recall": rec.estimate,
            "recall_low": rec.ci_low, "recall_high": rec.ci_high,
            "mean_decision_ms": float(np.mean(decided_ms)),
            "p90_decision_ms": float(np.quantile(decided_ms, 0.9)), **(extra or {})}


def cascades(train, bench, exit_ms, oof, proba, classes, set_name, epsilons) -> list[dict]:
    rows = []
    for recall in (None, GUARD_RECALL):
        for epsilon in epsilons:
            name = f"cascade {set_name}, ε {epsilon:g}" + (
                f", human recall {recall:g}" if recall else "")
            try:
                found = calibrate_exits(oof, train.y, train.groups, exit_ms, classes,
                                        max_excess_error=epsilon, confidence=CONFIDENCE,
                                        recall=recall)
            except ValueError as refusal:
                rows.append({"method": name, "refused": str(refusal)})
                continue
            target = None if recall is None else int(np.flatnonzero(classes == "human")[0])
            exits, labels = ExitRule(found.threshold, found.guard_threshold,
                                     target).decide(proba)
            rows.append(scored(name, labels, np.asarray(exit_ms)[exits], bench, classes, {
                "threshold": found.threshold, "guard": found.guard_threshold,
                "calibration_mean_ms": found.mean_decision_ms,
                "excess_bound": found.excess_error_bound, "refused": ""}))
    return rows


def draws(bench, exit_ms, proba, classes, n_draws, seed, epsilons) -> list[dict]:
    """Calibrate on a random half of the benchmark recordings, check on the other."""
    rng = np.random.default_rng(seed)
    units = np.unique(bench.groups)
    y = np.searchsorted(classes, bench.y)
    human = int(np.flatnonzero(classes == "human")[0])
    rows = []
    for draw in range(n_draws):
        cal_units = rng.choice(units, size=len(units) // 2, replace=False)
        cal = np.isin(bench.groups, cal_units)
        for epsilon in epsilons:
            for recall in (None, GUARD_RECALL):
                try:
                    found = calibrate_exits(proba[:, cal], bench.y[cal], bench.groups[cal],
                                            exit_ms, classes, max_excess_error=epsilon,
                                            confidence=CONFIDENCE, recall=recall)
                except ValueError:  # too few recordings (--quick)
                    continue
                target = None if recall is None else human
                held = ~cal
                _, labels = ExitRule(found.threshold, found.guard_threshold,
                                     target).decide(proba[:, held])
                _, last = ExitRule(np.inf, found.guard_threshold, target).decide(
                    proba[:, held])
                excess = (labels != y[held]) & (last == y[held])
                (risk,), _, _ = recording_risks(excess[None], bench.groups[held])
                is_h = y[held] == human
                (miss,), _, _ = recording_risks((labels[is_h] != human)[None],
                                                bench.groups[held][is_h])
                rows.append({"draw": draw, "epsilon": epsilon, "recall": recall or np.nan,
                             "threshold": found.threshold, "held_out_excess": risk,
                             "held_out_recall": 1 - miss,
                             "fails": bool(risk > epsilon or (
                                 recall is not None and 1 - miss < recall))})
    return rows


def fit_exits(fit_set, bench, start, times, *, seed, cache=None):
    """Every exit the run scores, one graded Hydra per (time, seed): seed ``seed`` at
    ``times`` and at the default times, and the default exits' other members' seeds at
    the default times. Returns ``{(d, seed): (oof, bench_proba)}`` and the classes."""
    pairs = [(d, seed) for d in sorted(set(times) | set(DEFAULT_EXIT_MS))]
    pairs += [(d, seed + i) for i in range(1, DEFAULT_EXIT_MEMBERS) for d in DEFAULT_EXIT_MS]
    fitted = {}
    for d, s in pairs:
        oof, proba, classes = exit_probabilities(fit_set, bench, d, s, cache)
        fitted[d, s] = (oof, proba)
        print(f"exit {d} ms, seed {s} fitted ({time.time() - start:.0f} s)", flush=True)
    return fitted, classes


def stacked(fitted, exit_ms, seed, n_members=1):
    """The (oof, bench) probabilities of the exits at ``exit_ms``, each the mean of
    ``n_members`` seeds from ``seed`` on (a ``SeedEnsemble``'s mean)."""
    return tuple(np.stack([np.mean([fitted[d, seed + i][part] for i in range(n_members)],
                                   axis=0) for d in exit_ms]) for part in (0, 1))


def fixed_rows(fitted, times, bench, classes, seed) -> list[dict]:
    """The fixed-time rows: one graded Hydra at every time, and each default exit."""
    rows = [scored(f"fixed time {d} ms (graded Hydra prefix)",
                   fitted[d, seed][1].argmax(axis=1), np.full(len(bench.y), float(d)), bench,
                   classes) for d in times]
    _, proba = stacked(fitted, DEFAULT_EXIT_MS, seed, DEFAULT_EXIT_MEMBERS)
    return rows + [scored(f"fixed time {d} ms (default exit, {DEFAULT_EXIT_MEMBERS} seeds)",
                          p.argmax(axis=1), np.full(len(bench.y), float(d)), bench, classes)
                   for d, p in zip(DEFAULT_EXIT_MS, proba, strict=True)]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true", help="few recordings, 10 draws")
    parser.add_argument("--draws", type=common.positive_int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--simulated", type=common.positive_int, default=None,
                        metavar="N", help="fit on the training split plus N simulated "
                        "'training' recordings (writes cascade_simulated.*)")
    parser.add_argument("--cache", type=Path, default=None, metavar="DIR",
                        help="keep each exit's probabilities there and reuse them")
    args = parser.parse_args(argv)
    start = time.time()
    train, bench = common.load_splits("train", "benchmark", quick=args.quick)
    if args.simulated:
        simulated_run(args, train, bench, start)
        return
    n_draws = 10 if args.quick else args.draws
    headline = QUICK_EPSILON if args.quick else HEADLINE
    epsilons = (QUICK_EPSILON,) if args.quick else EPSILONS
    times = sorted({d for ms in EXIT_SETS.values() for d in ms})
    fitted, classes = fit_exits(train, bench, start, times, seed=args.seed, cache=args.cache)
    rows = fixed_rows(fitted, sorted(set(times) | set(DEFAULT_EXIT_MS)), bench, classes,
                      args.seed)
    for set_name, exit_ms in EXIT_SETS.items():
        oof, proba = stacked(fitted, exit_ms, args.seed)
        rows += cascades(train, bench, exit_ms, oof, proba, classes, set_name, epsilons)
    oof, proba = stacked(fitted, DEFAULT_EXIT_MS, args.seed, DEFAULT_EXIT_MEMBERS)
    rows += cascades(train, bench, DEFAULT_EXIT_MS, oof, proba, classes, DEFAULT_SET,
                     epsilons)
    checks = pd.DataFrame(draws(bench, DEFAULT_EXIT_MS, proba, classes, n_draws, args.seed,
                                (QUICK_EPSILON,) if args.quick else DRAW_EPSILONS))
    write(rows, checks, start, args)  # the shipped fit below takes as long again
    fit_start = time.time()
    shipped = ExitCascade(max_excess_error=headline, cv=FOLDS, confidence=CONFIDENCE,
                          random_state=args.seed).fit(train.X, train.y, groups=train.groups)
    fit_s = time.time() - fit_start
    undeployable = [reason for reason in (deployment_spec(e).unavailable_reason()
                                          for e in shipped.exits_) if reason]
    if undeployable:
        raise SystemExit(f"a default exit has no window module: {undeployable[0]}")
    labels, decided = shipped.predict_with_latency(bench.X)
    rows.append(scored(f"ExitCascade() fitted as shipped (ε {headline:g})", labels, decided,
                       bench, classes, {"threshold": shipped.threshold_, "refused": "",
                                        "fit_s": fit_s}))
    same = next(r for r in rows if r["method"] == f"cascade {DEFAULT_SET}, ε {headline:g}")
    if abs(same.get("accuracy", -1) - rows[-1]["accuracy"]) > 1e-12 or \
            abs(same["mean_decision_ms"] - rows[-1]["mean_decision_ms"]) > 1e-9:
        raise SystemExit("ExitCascade's decisions differ from the script's composition")
    print(write(rows, checks, start, args))


def write(rows, checks, start, args) -> str:
    """Write cascade[_quick].csv, cascade_draws[_quick].csv and the page; returns it."""
    table = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    suffix = "_quick" if args.quick else ""
    table.to_csv(args.out / f"cascade{suffix}.csv", index=False)
    checks.to_csv(args.out / f"cascade_draws{suffix}.csv", index=False)
    text = report(table, checks, time.time() - start, args)
    (args.out / f"cascade{suffix}.md").write_text(text, encoding="utf-8")
    return text


def simulated_run(args, train, bench, start) -> None:
    """The earlier default's exits (25-200 ms, one Hydra) and the default exits, fitted
    on the training split plus simulated recordings."""
    from skcontact.datasets import ContactSet, load_simulated_contacts

    simulated = load_simulated_contacts("training", args.simulated, n_jobs=2,
                                        progress=False)
    fit_set = ContactSet.concat([train, simulated])
    exit_ms = EXIT_SETS["25-200 ms"]
    fitted, classes = fit_exits(fit_set, bench, start, exit_ms, seed=args.seed,
                                cache=args.cache)
    rows = fixed_rows(fitted, exit_ms, bench, classes, args.seed)
    oof, proba = stacked(fitted, exit_ms, args.seed)
    rows += cascades(fit_set, bench, exit_ms, oof, proba, classes, "25-200 ms", EPSILONS)
    oof, proba = stacked(fitted, DEFAULT_EXIT_MS, args.seed, DEFAULT_EXIT_MEMBERS)
    rows += cascades(fit_set, bench, DEFAULT_EXIT_MS, oof, proba, classes, DEFAULT_SET,
                     EPSILONS)
    table = pd.DataFrame(rows)
    table.to_csv(args.out / "cascade_simulated.csv", index=False)
    n = len(np.unique(simulated.groups))
    text = report(table, None, time.time() - start, args).replace(
        "Exits fitted on the training split", f"Exits fitted on the training split plus "
        f"{n} simulated 'training' recordings ({len(fit_set)} contacts)")
    (args.out / "cascade_simulated.md").write_text(text, encoding="utf-8")
    print(text)


def report(table, checks, seconds, args) -> str:
    shown = table.copy()
    shown["accuracy"] = [common.interval(r.accuracy, r.accuracy_low, r.accuracy_high)
                         for r in shown.itertuples()]
    shown["human recall"] = [common.interval(r.human_recall, r.recall_low, r.recall_high)
                             for r in shown.itertuples()]
    shown = shown.rename(columns={"mean_decision_ms": "mean ms", "p90_decision_ms": "p90 ms",
                                  "threshold": "λ", "guard": "τ"})
    columns = ["method", "accuracy", "mean ms", "p90 ms", "human recall", "λ", "τ"]
    done = shown[shown.refused.fillna("") == ""][columns]
    refused = table[table.refused.fillna("") != ""][["method", "refused"]]
    anchors = pd.read_csv(RESULTS / "early.csv")
    command = "python benchmarks/bench_cascade.py" + (" --quick" if args.quick else "") + (
        f" --simulated {args.simulated}" if args.simulated else "") + (
        " --cache DIR" if args.cache else "")
    lines = [
        "# The exit cascade against the fixed-time frontier", "",
        f"Command: `{command}`. {common.environment(torch.get_num_threads())}. Total "
        f"{seconds / 60:.0f} min.",
        "",
        "Exits fitted on the training split (out-of-fold probabilities from 5 grouped "
        "folds calibrate the rule, confidence 0.9); scored once on the benchmark split "
        "(95 % intervals: bootstrap over recordings). Decision time = the exit's, ms after "
        "the onset.", "",
        f"The default exits ({DEFAULT_SET}) and guard grid "
        f"{list(DEFAULT_GUARD_THRESHOLDS)} were chosen on the training split alone, before "
        f"this run, with ε {CRITERION_EPSILON:g} for a mean decision within 60 ms "
        f"(`docs/howto/decide-early.md`); the default ε stays {DEFAULT_MAX_EXCESS_ERROR:g}, "
        "the stronger statement.", "",
        common.markdown_table(done.round(4)), "",
        *([f"`ExitCascade()` fit on the training split (the default exits, cv=5, "
           f"{len(DEFAULT_EXIT_MS) * DEFAULT_EXIT_MEMBERS * (FOLDS + 1)} Hydra fits): "
           f"{table.fit_s.max():.0f} s wall-clock.", ""] if "fit_s" in table else []),
        "Refused (too few calibration recordings in the training split, or nothing "
        "certified):", "",
        common.markdown_table(refused) if len(refused) else "none", "",
        "aeon's early classifiers on the same contacts (`benchmarks/results/early.csv`):",
        "", common.markdown_table(anchors[anchors.family == "baseline"][
            ["method", "accuracy", "mean_decision_ms"]].round(3)), ""]
    if checks is None:
        return "\n".join(lines)
    summary = checks.groupby(["epsilon", "recall"], dropna=False).agg(
        draws=("fails", "size"), failures=("fails", "sum"),
        mean_excess=("held_out_excess", "mean"), mean_recall=("held_out_recall", "mean"))
    summary = summary.reset_index()
    return "\n".join([
        *lines,
        f"## The risk statement in {int(summary.draws.max())} calibration draws", "",
        "Each draw: half of the benchmark recordings calibrate (exits fitted on the "
        "training split), the other half measure. Fails: held-out excess error > ε (or "
        "held-out human recall < its target). Allowed: 10 % of draws plus noise.", "",
        common.markdown_table(summary.round(4)), ""])


if __name__ == "__main__":
    main()
