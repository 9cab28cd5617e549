"""The human-recall guarantee calibrated on generated recordings, scored on the built-in ones.

The configuration ``recommended_classifier(b, "human_recall")`` builds at each decision
time of the package's human-recall rows (``skcontact.presets.builtin_recommendations()``:
the choice ``bench_safety.py`` made by cross-validation on the training split), fitted
on the built-in training split, its threshold calibrated
(``skcontact.safety.calibrate_threshold``, what ``RecallGuarantee.fit`` runs; r = 0.90 /
0.95 / 0.98, confidence 0.9) on the first N
recordings of the simulator's generated ``training`` plan — more human recordings than
the benchmark split's 100 (``skcontact.datasets.load_simulated_contacts``, simulated into
the user's cache on first use) — and scored on the benchmark and test splits (neither used
to fit, choose or calibrate). The check: 200 calibration draws of the pooled generated,
benchmark and test recordings.

Writes ``safety_generated.md``, ``safety_generated.csv`` and
``safety_generated_draws.csv`` into ``--out`` (default ``benchmarks/results``)::

    python benchmarks/bench_safety_generated.py --recordings 680

The fitted configurations are cached in ``benchmarks/.cache/safety_generated/``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import common
import numpy as np
import pandas as pd

CACHE = Path(__file__).parent / ".cache" / "safety_generated"


def candidate_name(row, uncapped) -> str:
    """The name ``bench_safety.py`` gives the candidate ``row`` (a Recommendation):
    ``"graded"`` where it is the uncapped row itself, else its graded Hydra variant's."""
    if row == uncapped:
        return "graded"
    geometry = "prefix" if row.prefix else "windows"
    option = f", {row.option}" if row.option else ""
    return f"{row.window_classifier} {geometry}, graded{option}"


def generated_calibration(n_recordings, out: Path) -> None:
    """The guarantee calibrated on ``n_recordings`` generated recordings (more human
    recordings than the benchmark split's 100), scored on the benchmark and test splits:
    each model's scores computed once, then :func:`skcontact.safety.calibrate_threshold`
    (what ``RecallGuarantee.fit`` runs) per recall."""
    from skcontact.datasets import load_simulated_contacts
    from skcontact.presets import builtin_recommendations, recommended_classifier

    calibration = load_simulated_contacts("training", n_recordings)
    (train,) = common.load_splits("train")  # only if a fitted model is not cached
    held_out = dict(zip(("benchmark", "test"), common.load_splits("benchmark", "test"),
                        strict=True))
    settings = common.SafetySettings()
    human = np.asarray(calibration.y) == "human"
    # the repeated-calibration check on the pooled generated, benchmark and test recordings
    pool_y, pool_groups = common.pooled_labels(calibration, *held_out.values())
    rows, checks = [], []
    builtin = builtin_recommendations()
    budgets = {}
    for budget, row in builtin.rows["accuracy"].items():
        budgets.setdefault(row.decides_at_ms, budget)
    for decision_ms, budget in sorted(budgets.items()):
        chosen = candidate_name(builtin.row(budget, "human_recall"),
                                builtin.row(budget, "accuracy"))
        clf = common.fitted_candidate(
            chosen, recommended_classifier(budget, "human_recall", random_state=0),
            train, decision_ms, settings, CACHE)
        generated = common.human_scores(clf, calibration)
        cal = common.HumanScores(generated.p_human[human], generated.own[human],
                                 generated.proba[human], generated.classes)
        held = {split: common.human_scores(clf, data) for split, data in held_out.items()}
        pool = common.concat_scores(generated,
                                    common.concat_scores(held["benchmark"], held["test"]))
        checks += common.draws_check(decision_ms, chosen, pool, pool_y, pool_groups, settings)
        rows += common.calibrated_rows(decision_ms, chosen, cal, calibration.groups[human],
                                       held, held_out)
    table = pd.DataFrame(rows)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "safety_generated.csv", index=False)
    checks_table = pd.DataFrame(checks)
    checks_table.to_csv(out / "safety_generated_draws.csv", index=False)
    lines = [
        f"# The guarantee calibrated on {n_recordings} generated recordings", "",
        f"`python benchmarks/bench_safety_generated.py --recordings {n_recordings}` "
        f"({common.environment(None)}). The chosen configurations of `safety.md` "
        '(`recommended_classifier(b, "human_recall")`, fitted on the training split), '
        "calibrated by `RecallGuarantee(..., "
        f"confidence={common.CONFIDENCE})` on the first {n_recordings} recordings of the "
        "simulator's generated `scaling` plan (`skcontact.simulation.generated`: placements "
        "in no built-in split; "
        f"{calibration.y.tolist().count('human')} human contacts of "
        f"{len(np.unique(calibration.groups[np.asarray(calibration.y) == 'human']))} "
        "recordings), scored on the benchmark and test splits (neither used to fit, choose "
        "or calibrate). Intervals: 95 % recording bootstrap.", "",
        "| decides at | guaranteed | scored on | human recall | false alarms | accuracy | "
        "threshold |", "|---|---|---|---|---|---|---|"]
    for _, r in table.iterrows():
        lines.append(
            f"| {r['decision_ms']:g} ms | {r['recall']} | {r['scored_on']} | "
            f"{common.interval(r['human_recall'], r['recall_low'], r['recall_high'])} | "
            f"{common.interval(r['false_alarms'], r['alarms_low'], r['alarms_high'])} | "
            f"{r['accuracy']:.3f} | {r['threshold']:.3g} |")
    lines += [
        "", f"## The check: {settings.draws} calibration draws of the pooled recordings", "",
        f"The generated, benchmark and test recordings pooled ({len(np.unique(pool_groups))} "
        "recordings); each draw calibrates on two thirds of each class's recordings and "
        "scores the other third; columns as in `safety.md`'s check.", "",
        common.markdown_table(checks_table.round(3))]
    (out / "safety_generated.md").write_text("\n".join(lines) + "\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--recordings", type=common.positive_int, default=680, metavar="N",
                        help="calibrate on the first N recordings of the generated "
                             "'training' plan (placements in no built-in split; default 680)")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    generated_calibration(args.recordings, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
