"""The human-recall guarantee with generated recordings to fit and to calibrate.

Graded candidates (``bench_safety.py``'s Hydra ones, the human-recall row of
``skcontact.presets.builtin_recommendations()``, cost-sensitive ridges weighting human
contacts, MultiRocket on the prefix at 100 ms) fitted on the built-in training split plus the first
half of N recordings of the simulator's generated ``training`` plan
(``skcontact.datasets.load_simulated_contacts``, simulated into the user's cache on first
use); the choice by grouped CV on that set alone (false alarms at a guaranteed recall over
calibration draws of the out-of-fold scores); calibrated on the second half; scored on
the benchmark and test splits (never used to fit, choose or calibrate), with the
repeated-calibration check on the calibration, benchmark and test recordings pooled.

Writes ``safety_trained.md``, ``safety_trained.csv``, ``safety_trained_draws.csv`` and
``safety_trained_choice.csv`` into ``--out`` (default ``benchmarks/results``)::

    python benchmarks/bench_safety_trained.py --recordings 680   # ~35 min

Fitted candidates and out-of-fold scores of full runs are cached in
``benchmarks/.cache/safety_trained/``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import common
import numpy as np
import pandas as pd

CACHE = Path(__file__).parent / ".cache" / "safety_trained"


#: ``--recordings N``: the generated recordings [0, N * TRAIN_SHARE) join the training
#: split (fit and the choice's CV), the others [N * TRAIN_SHARE, N) calibrate.
TRAIN_SHARE = 0.5
#: Weights of the human class in the cost-sensitive candidates' ridge (the classes are
#: balanced, so 1 is the unweighted ridge).
HUMAN_WEIGHTS = (2.0, 4.0)


def human_weighted(decision_ms, weight, classes):
    """Hydra on the prefix, graded, its ridge weighting human contacts ``weight`` times
    (a cost-sensitive head: missing a human costs more in the fit). The window classifier
    sees the class codes of a ContactClassifier (positions in the sorted ``classes``)."""
    from skcontact.classifiers.convolution_based import default_hydra_head
    from skcontact.presets import decide_at, fast_classifier

    code = int(np.flatnonzero(np.unique(classes) == "human")[0])
    head = default_hydra_head().set_params(ridgeclassifiercv__class_weight={code: weight})
    hydra = fast_classifier("Hydra", random_state=0).set_params(head=head).graded()
    return decide_at(decision_ms, hydra, prefix=True, random_state=0)


#: Decision times (ms) with MultiRocket candidates (the goal's;
#: each MultiRocket fit on the larger set takes minutes, an augmented one three times
#: that): elsewhere only the Hydra ones, so the 50 ms row (augmented MultiRocket) is not
#: among them.
MULTIROCKET_AT = (100,)


def binary_candidates(decision_ms, settings, classes) -> dict:
    """The candidates, all graded: ``graded``, the human-recall row
    (what ``recommended_classifier(d, "human_recall")`` builds; at
    :data:`MULTIROCKET_AT` or where it is a Hydra), Hydra on the prefix and a seed
    ensemble of it (where the row is not that already), and ones aimed at the
    human-vs-object question: cost-sensitive ridges (:data:`HUMAN_WEIGHTS`) and, at
    :data:`MULTIROCKET_AT`, MultiRocket on the prefix."""
    from skcontact.presets import (
        builtin_recommendations,
        decide_at,
        fast_classifier,
        recommended_classifier,
    )

    row = builtin_recommendations().row(decision_ms, "human_recall")
    found = {}
    if decision_ms in MULTIROCKET_AT or row.window_classifier == "Hydra":
        found["graded"] = recommended_classifier(decision_ms, "human_recall", random_state=0)
    found.update(common.hydra_candidates(decision_ms, row, settings))
    for weight in HUMAN_WEIGHTS:
        found[f"Hydra prefix, graded, human weight {weight:g}"] = human_weighted(
            decision_ms, weight, classes)
    if decision_ms in MULTIROCKET_AT:
        found["MultiRocket prefix, graded"] = decide_at(
            decision_ms, fast_classifier("MultiRocket", random_state=0, graded=True),
            prefix=True, random_state=0)
    return found


def choose_trained(decision_ms, found, fit_set, tag, settings) -> tuple[str, list[dict]]:
    """The candidate with the fewest false alarms at a *guaranteed* recall of
    :data:`common.CHOICE_RECALL`, measured on ``fit_set`` only: grouped CV gives out-of-fold
    scores, then :func:`draws_check`'s calibration draws of those (median false alarms
    on each draw's held-out third)."""
    y, groups = np.asarray(fit_set.y).astype(str), np.asarray(fit_set.groups)
    rows = []
    for name, clf in found.items():
        p_human, own = common.out_of_fold(tag, name, clf, fit_set, settings, CACHE)
        oof = common.HumanScores(p_human, own, np.empty((0, 0)), np.empty(0))
        check = next(c for c in common.draws_check(decision_ms, name, oof, y, groups, settings)
                     if c["recall"] == common.CHOICE_RECALL)
        rows.append({"decision_ms": decision_ms, "candidate": name,
                     "cv_accuracy": float(np.mean(own == y)),
                     "cv_false_alarms_at_recall": common.false_alarms_at_recall(
                         p_human, own, y, common.CHOICE_RECALL),
                     "cv_false_alarms_guaranteed": check["median_false_alarms"],
                     "cv_guaranteed_p05": check["false_alarms_p05"],
                     "cv_guaranteed_p95": check["false_alarms_p95"]})
        print(f"  CV {decision_ms:g} ms {name}: accuracy {rows[-1]['cv_accuracy']:.3f}, "
              f"false alarms at guaranteed {common.CHOICE_RECALL}: "
              f"{check['median_false_alarms']:.3f}", flush=True)
    best = min(rows, key=lambda r: r["cv_false_alarms_guaranteed"])["candidate"]
    for row in rows:
        row["chosen"] = row["candidate"] == best
    return best, rows


def argmax_row(decision_ms, name, s: common.HumanScores, data, split) -> dict:
    """The candidate's own decisions on a held-out split."""
    from skcontact.evaluation.statistics import bootstrap_accuracy

    y, groups = np.asarray(data.y), np.asarray(data.groups)
    accuracy = bootstrap_accuracy(y, s.own, groups, random_state=0)
    return {"decision_ms": decision_ms, "method": name, "recall": np.nan, "scored_on": split,
            **common.human_rates(s.own == "human", y, groups), "accuracy": accuracy.estimate,
            "accuracy_low": accuracy.ci_low, "accuracy_high": accuracy.ci_high}


def trained_on_generated(n_recordings, out: Path, decisions, settings) -> None:
    """Every candidate fitted on the training split and the first
    half of ``n_recordings`` generated recordings, chosen by CV on that set
    (:func:`choose_trained`), calibrated on the second half, scored on the benchmark and
    test splits (never used to fit, choose or calibrate); the repeated-calibration check
    for the chosen one on the calibration, benchmark and test recordings pooled."""
    import torch

    from skcontact.datasets import ContactSet, load_panda_contacts, load_simulated_contacts

    torch.set_num_threads(1)  # the machine is shared: one thread per fit
    # the first TRAIN_SHARE of the "training" plan's recordings join the training split,
    # the rest calibrate (the protocol of the committed results)
    simulated = load_simulated_contacts("training", n_recordings)
    first = round(n_recordings * TRAIN_SHARE)
    fit_set = ContactSet.concat([load_panda_contacts("train"),
                                 simulated.subset(np.flatnonzero(simulated.groups < first))])
    calibration = simulated.subset(np.flatnonzero(simulated.groups >= first))
    held_out = dict(zip(("benchmark", "test"), common.load_splits("benchmark", "test"),
                        strict=True))
    human = np.asarray(calibration.y) == "human"
    pool_y, pool_groups = common.pooled_labels(calibration, *held_out.values())
    tag = f"trained{n_recordings}-"
    rows, checks, choices = [], [], []
    for decision_ms in decisions:
        found = binary_candidates(decision_ms, settings, fit_set.y)
        chosen, cv_rows = choose_trained(decision_ms, found, fit_set,
                                         f"{tag}{decision_ms:g}ms", settings)
        choices += cv_rows
        for name, clf in found.items():
            model = common.fitted_candidate(name, clf, fit_set, decision_ms, settings, CACHE,
                                            tag=tag)
            own = common.human_scores(model, calibration)
            cal = common.HumanScores(own.p_human[human], own.own[human], own.proba[human],
                                     own.classes)
            held = {split: common.human_scores(model, data)
                    for split, data in held_out.items()}
            rows += [argmax_row(decision_ms, name, held[split], data, split)
                     for split, data in held_out.items()]
            rows += common.calibrated_rows(decision_ms, name, cal, calibration.groups[human], held,
                                    held_out)
            if name in (chosen, "graded"):  # the CV's choice and the human-recall row
                pool = common.concat_scores(
                    own, common.concat_scores(held["benchmark"], held["test"]))
                checks += common.draws_check(decision_ms, name, pool, pool_y, pool_groups,
                                             settings)
    tables = {"": pd.DataFrame(rows), "_draws": pd.DataFrame(checks),
              "_choice": pd.DataFrame(choices)}
    for suffix, table in tables.items():
        table.to_csv(out / f"safety_trained{suffix}.csv", index=False)
    (out / "safety_trained.md").write_text(
        trained_report(n_recordings, settings, fit_set, calibration, *tables.values()))


def trained_report(n_recordings, settings, fit_set, calibration, table, checks,
                   choices) -> str:
    """The markdown page."""
    first = round(n_recordings * TRAIN_SHARE)
    human = np.asarray(calibration.y) == "human"
    chosen = dict(zip(choices.loc[choices["chosen"], "decision_ms"],
                      choices.loc[choices["chosen"], "candidate"], strict=True))
    lines = [
        f"# The guarantee with {n_recordings} generated recordings: half to fit, half to "
        "calibrate", "",
        f"`python benchmarks/bench_safety_trained.py --recordings {n_recordings}` "
        f"({common.environment(1)}). Fitted on the training split and the generated "
        f"`scaling` recordings [0, {first}) ({len(fit_set)} contacts of "
        f"{len(np.unique(fit_set.groups))} recordings); calibrated by "
        f"`calibrate_threshold(..., confidence={common.CONFIDENCE})` (what `RecallGuarantee.fit` "
        f"runs) on the generated recordings [{first}, {n_recordings}) "
        f"({int(human.sum())} human contacts of "
        f"{len(np.unique(calibration.groups[human]))} recordings); scored on the benchmark "
        "(900 contacts, 300 recordings) and test (120, 40) splits, never used to fit, "
        "choose or calibrate. Intervals: 95 % recording bootstrap. False alarms: object "
        "contacts called human.", "",
        f"## The choice: {settings.folds}-fold grouped CV on the fit set only", "",
        f"Out-of-fold accuracy; false alarms at an out-of-fold recall of {common.CHOICE_RECALL}; "
        f"and at a *guaranteed* {common.CHOICE_RECALL}: the median (5th-95th percentile) over "
        "calibration draws of the out-of-fold scores (two thirds of each class's "
        "recordings calibrate, the others count the false alarms). The chosen one has the "
        "fewest of the last.", "",
        common.markdown_table(choices.round(3)), "",
        "## Guaranteed recall, scored on the held-out splits", "",
        "| decides at | classifier | decision | scored on | human recall | false alarms | "
        "accuracy | threshold |", "|---|---|---|---|---|---|---|---|"]
    order = table.assign(first=[m != chosen[d] for d, m in
                                zip(table["decision_ms"], table["method"], strict=True)])
    for _, r in order.sort_values(["decision_ms", "first"], kind="stable").iterrows():
        decision = ("argmax" if pd.isna(r["recall"]) else f"guaranteed {r['recall']}")
        name = r["method"] + (" (chosen)" if r["method"] == chosen[r["decision_ms"]] else "")
        lines.append(
            f"| {r['decision_ms']:g} ms | {name} | {decision} | {r['scored_on']} | "
            f"{common.interval(r['human_recall'], r['recall_low'], r['recall_high'])} | "
            f"{common.interval(r['false_alarms'], r['alarms_low'], r['alarms_high'])} | "
            f"{common.interval(r['accuracy'], r['accuracy_low'], r['accuracy_high'])} | "
            f"{r.get('threshold', np.nan):.3g} |")
    lines += [
        "", "## The check: calibration draws of the pooled recordings", "",
        "For the CV's choice and for `graded` (the human-recall row, what "
        '`recommended_classifier(b, aim="human_recall")` builds).',
        "", "The calibration, benchmark and test recordings pooled; each draw calibrates on "
        "two thirds of each class's recordings and scores the other third; columns as in "
        "`safety.md`'s check.", "", common.markdown_table(checks.round(3)), ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--recordings", type=common.positive_int, default=680, metavar="N",
                        help="the generated 'training' plan's first N recordings: half to "
                             "fit on (with the training split), half to calibrate on "
                             "(default 680)")
    parser.add_argument("--decisions", type=float, nargs="+", default=[50.0, 100.0, 200.0],
                        help="decision times (ms; default: %(default)s)")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke test: 2 folds, 2 members, 10 draws")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    settings = common.SafetySettings.from_args(args)
    trained_on_generated(args.recordings, args.out, args.decisions, settings)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
