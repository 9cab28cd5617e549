"""Decide as early as it is safe: the exit cascade against the fixed-time frontier, and
repeated calibration draws checking its risk statement.

1. **Exits**: graded Hydra on the whole prefix (``skcontact.cascade.default_exits``) at
   every decision time of the two exit sets below, fitted on the built-in training split
   (255 contacts of 85 recordings; groups = recordings) — out-of-fold probabilities of the
   training contacts from 5 grouped folds (what ``ExitCascade(cv=5)`` calibrates on) and
   the refitted exits' probabilities of the benchmark split (900 contacts of 300
   recordings, other placements).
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

    python benchmarks/bench_cascade.py            # writes benchmarks/results/cascade.*
    python benchmarks/bench_cascade.py --quick    # smoke test: few recordings, 10 draws
    python benchmarks/bench_cascade.py --simulated 100   # cascade_simulated.*: the fit
        # set is the training split plus the first 100 recordings of the simulator's
        # "training" plan (skcontact.datasets.load_simulated_contacts); exits 25-200 ms
        # only, no draws
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import common
import numpy as np
import pandas as pd
from sklearn.base import clone

from skcontact.cascade import ExitCascade, calibrate_exits, default_exits
from skcontact.evaluation import cv_splits
from skcontact.evaluation.statistics import bootstrap_accuracy, bootstrap_recall
from skcontact.exit_rule import ExitRule
from skcontact.safety import recording_risks
from skcontact.utils import fit_with_groups

RESULTS = Path(__file__).parent / "results"
#: The exit sets: the package's default and one reaching down to 10 ms.
EXIT_SETS = {"25-200 ms": (25, 50, 75, 100, 150, 200),
             "10-200 ms": (10, 15, 20, 25, 50, 100, 200)}
#: ε of the cascades scored, and of the draws.
EPSILONS = (0.02, 0.05, 0.10, 0.15, 0.20)
DRAW_EPSILONS = (0.05, 0.10)
#: ε of the headline cascade (``ExitCascade``'s default); ``--quick``'s few recordings
#: certify nothing stricter than 0.5.
HEADLINE, QUICK_EPSILON = 0.05, 0.5
CONFIDENCE = 0.9
GUARD_RECALL = 0.9
FOLDS = 5


def exit_probabilities(train, bench, decision_ms, seed):
    """Out-of-fold probabilities of the training contacts, and the benchmark's from the
    exit refitted on all of them (the order of ``ExitCascade``'s fits)."""
    (exit_,) = default_exits([decision_ms], random_state=seed)
    classes = np.unique(train.y)
    oof = np.zeros((len(train.y), len(classes)))
    for fit_idx, held in cv_splits(train.X, train.y, train.groups, FOLDS):
        fitted = fit_with_groups(clone(exit_), train.X[fit_idx], train.y[fit_idx],
                                 train.groups[fit_idx])
        oof[np.ix_(held, np.searchsorted(classes, fitted.classes_))] = \
            fitted.predict_proba(train.X[held])
    fitted = fit_with_groups(clone(exit_), train.X, train.y, train.groups)
    return oof, fitted.predict_proba(bench.X), classes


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


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true", help="few recordings, 10 draws")
    parser.add_argument("--draws", type=common.positive_int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--simulated", type=common.positive_int, default=None,
                        metavar="N", help="fit on the training split plus N simulated "
                        "'training' recordings (writes cascade_simulated.*)")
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
    fitted = {}
    for d in times:
        fitted[d] = exit_probabilities(train, bench, d, args.seed)
        print(f"exit {d} ms fitted ({time.time() - start:.0f} s)", flush=True)
    classes = fitted[times[0]][2]
    rows = [scored(f"fixed time {d} ms (graded Hydra prefix)",
                   fitted[d][1].argmax(axis=1), np.full(len(bench.y), float(d)), bench,
                   classes) for d in times]
    for set_name, exit_ms in EXIT_SETS.items():
        oof = np.stack([fitted[d][0] for d in exit_ms])
        proba = np.stack([fitted[d][1] for d in exit_ms])
        rows += cascades(train, bench, exit_ms, oof, proba, classes, set_name, epsilons)
    shipped = ExitCascade(max_excess_error=headline, cv=FOLDS, confidence=CONFIDENCE,
                          random_state=args.seed).fit(train.X, train.y, groups=train.groups)
    labels, decided = shipped.predict_with_latency(bench.X)
    rows.append(scored(f"ExitCascade() fitted as shipped (ε {headline:g})", labels, decided,
                       bench, classes, {"threshold": shipped.threshold_, "refused": ""}))
    same = next(r for r in rows if r["method"] == f"cascade 25-200 ms, ε {headline:g}")
    if abs(same.get("accuracy", -1) - rows[-1]["accuracy"]) > 1e-12 or \
            abs(same["mean_decision_ms"] - rows[-1]["mean_decision_ms"]) > 1e-9:
        raise SystemExit("ExitCascade's decisions differ from the script's composition")
    proba = np.stack([fitted[d][1] for d in EXIT_SETS["25-200 ms"]])
    checks = pd.DataFrame(draws(bench, EXIT_SETS["25-200 ms"], proba, classes, n_draws,
                                args.seed, (QUICK_EPSILON,) if args.quick else DRAW_EPSILONS))
    table = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    suffix = "_quick" if args.quick else ""
    table.to_csv(args.out / f"cascade{suffix}.csv", index=False)
    checks.to_csv(args.out / f"cascade_draws{suffix}.csv", index=False)
    (args.out / f"cascade{suffix}.md").write_text(
        report(table, checks, time.time() - start, args), encoding="utf-8")
    print(report(table, checks, time.time() - start, args))


def simulated_run(args, train, bench, start) -> None:
    """The 25-200 ms cascades fitted on the training split plus simulated recordings."""
    from skcontact.datasets import ContactSet, load_simulated_contacts

    simulated = load_simulated_contacts("training", args.simulated, n_jobs=2,
                                        progress=False)
    fit_set = ContactSet.concat([train, simulated])
    exit_ms = EXIT_SETS["25-200 ms"]
    fitted = {}
    for d in exit_ms:
        fitted[d] = exit_probabilities(fit_set, bench, d, args.seed)
        print(f"exit {d} ms fitted ({time.time() - start:.0f} s)", flush=True)
    classes = fitted[exit_ms[0]][2]
    rows = [scored(f"fixed time {d} ms (graded Hydra prefix)", fitted[d][1].argmax(axis=1),
                   np.full(len(bench.y), float(d)), bench, classes) for d in exit_ms]
    oof = np.stack([fitted[d][0] for d in exit_ms])
    proba = np.stack([fitted[d][1] for d in exit_ms])
    rows += cascades(fit_set, bench, exit_ms, oof, proba, classes, "25-200 ms", EPSILONS)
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
        f" --simulated {args.simulated}" if args.simulated else "")
    lines = [
        "# The exit cascade against the fixed-time frontier", "",
        f"Command: `{command}`. {common.environment(None)}. Total {seconds / 60:.0f} min.",
        "",
        "Exits fitted on the training split (out-of-fold probabilities from 5 grouped "
        "folds calibrate the rule, confidence 0.9); scored once on the benchmark split "
        "(95 % intervals: bootstrap over recordings). Decision time = the exit's, ms after "
        "the onset.", "",
        common.markdown_table(done.round(4)), "",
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
