"""Generalisation under shift: accuracy on motions, placements and a robot no fit saw.

Protocols (``skcontact.evaluation.shift``), every fit on recordings never scored:

* ``in-distribution`` — fitted on the built-in training split (85 recordings, 255
  contacts), scored on the benchmark split (300 recordings, 900 contacts; the same five
  motions and robot, other placements);
* ``leave-one-motion-out`` — per motion, fitted on the training split without it and
  scored on the benchmark contacts of that motion (``motion_holdout``); the five models'
  unseen-motion predictions pooled over the 900 contacts;
* ``robot-b`` — the in-distribution models scored on 300 recordings of robot B
  (``skcontact.simulation.ROBOT_B``, new placements: the generated ``robot-b`` plan,
  ``skcontact.datasets.load_simulated_contacts``, simulated into the user's cache on
  first use).

Methods at 50 / 100 / 200 ms (``common.window_pipeline``): the package's recommended
practice (``skcontact.presets.recommended_classifier``, family ``skcontact``), Hydra and
MultiRocket on the whole prefix (``baseline``), the paper's ConvTran pipeline fitted once
and decided by its truncated vote (``paper``), networks trained to convergence under
``common.py``; a method followed by an option aimed at shift (``"Hydra centred"``,
``"Hydra shift-augmented"``, ``"Hydra tau_J only"``) is scored too, for the record
(``bench_shift_options.py`` decides whether to keep one). Intervals: 95 %
recording-bootstrap (``frontier_row``). Also measured: how far each shift moves the
signals, per channel (``skcontact.evaluation.channel_shift``).

Writes ``generalisation.csv``, ``generalisation.md`` and ``signal_shift.csv`` into
``--out`` (default ``benchmarks/results``), e.g.::

    python benchmarks/bench_generalisation.py --jobs 2   # paper ConvTran LOMO: 450 s
    python benchmarks/bench_generalisation.py --methods "Hydra centred" "ConvTran prefix"

Each method's rows are cached in ``benchmarks/.cache/generalisation/`` and not computed
again (delete the folder to rerun).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import common
import numpy as np
import pandas as pd

CACHE = common.ExperimentCache("generalisation")


def in_distribution_and_robot_b(train, bench, robot_b, methods):
    """Rows of in-distribution and (with ``robot_b``) robot-B, same fitted models."""
    rows = []
    for method in methods:
        network = method in common.PAPER_NETWORKS
        for d in common.DECISIONS:
            if network:
                name, family = common.paper_network_name(method)
                clf = CACHE.model(f"in-dist_{method}", lambda m=method: common.paper_network(
                    m.lower()), train)
            else:
                name, family, _ = common.window_pipeline(method, d)
                clf = CACHE.model(f"in-dist_{method}_{d}",
                                  lambda m=method, d=d: common.window_pipeline(m, d)[2], train)
            rows.append(common.result_row("in-distribution", name, family, d, len(train),
                                          bench, common.predicted_at(clf, bench.X, d, network)))
            if robot_b is not None:
                rows.append(common.result_row(
                    "robot-b", name, family, d, len(train), robot_b,
                    common.predicted_at(clf, robot_b.X, d, network)))
    return rows


def shift_rows(methods, lomo: bool = True, n_jobs: int = 1) -> None:
    """Every method's rows under the three protocols (cached per method)."""
    from skcontact.datasets import load_panda_contacts

    train, bench = load_panda_contacts("train"), load_panda_contacts("benchmark")
    try:
        robot_b = common.robot_b()
    except FileNotFoundError:
        robot_b = None
        print("robot-b not generated yet: in-distribution only", flush=True)
    for method in methods:
        tag = "" if robot_b is not None else "_no-robot-b"
        CACHE.rows(f"in-dist{tag}_{method}",
                   lambda m=method: in_distribution_and_robot_b(train, bench, robot_b, [m]))
        if not lomo:
            continue
        per_motion = []
        CACHE.rows(f"lomo_{method}", lambda m=method, pm=per_motion: common.leave_one_motion_out(
            train, bench, [m], pm, n_jobs=n_jobs))
        if per_motion:
            pd.concat(per_motion).to_csv(CACHE.rows_folder / f"lomo-per-motion_{method}.csv",
                                         index=False)


# -- signal shift -------------------------------------------------------------------------
def signal_shift_table() -> pd.DataFrame:
    """Per channel: robot B against the benchmark split (whole segments and pre-onset
    samples), and each motion against the other four (benchmark split)."""
    from skcontact.datasets import load_panda_contacts
    from skcontact.evaluation import channel_shift

    bench, train = load_panda_contacts("benchmark"), load_panda_contacts("train")
    names = bench.channel_names
    before = bench.onset_index
    # no shift: the training split (other placements, same robot) against the benchmark's
    same = channel_shift(bench.X, train.X, names)
    same_pre = channel_shift(bench.X[:, :, :before], train.X[:, :, :before], names)
    out = pd.DataFrame({"channel": names, "no_shift_mean_shift": same.mean_shift,
                        "no_shift_std_ratio": same.std_ratio,
                        "no_shift_pre_onset_mean_shift": same_pre.mean_shift,
                        "no_shift_pre_onset_std_ratio": same_pre.std_ratio})
    try:
        robot_b = common.robot_b()
        table = channel_shift(bench.X, robot_b.X, names)
        pre = channel_shift(bench.X[:, :, :before], robot_b.X[:, :, :before], names)
        out = out.assign(mean_ref=table.mean_ref, std_ref=table.std_ref,
                         mean_robot_b=table.mean_other, std_robot_b=table.std_other,
                         robot_b_mean_shift=table.mean_shift,
                         robot_b_std_ratio=table.std_ratio,
                         robot_b_pre_onset_mean_shift=pre.mean_shift,
                         robot_b_pre_onset_std_ratio=pre.std_ratio)
    except FileNotFoundError:
        pass
    motions = bench.meta["motion"].to_numpy()
    shifts, ratios, pre_shifts = [], [], []
    for motion in np.unique(motions):
        rest, held = bench.X[motions != motion], bench.X[motions == motion]
        t = channel_shift(rest, held, names)
        shifts.append(t.mean_shift.abs().to_numpy())
        ratios.append(t.std_ratio.to_numpy())
        pre = channel_shift(rest[:, :, :before], held[:, :, :before], names)
        pre_shifts.append(pre.mean_shift.abs().to_numpy())
    return out.assign(unseen_motion_abs_mean_shift=np.mean(shifts, axis=0),
                      unseen_motion_std_ratio=np.mean(ratios, axis=0),
                      unseen_motion_pre_onset_abs_mean_shift=np.mean(pre_shifts, axis=0))


# -- report -------------------------------------------------------------------------------
def report(out: Path) -> None:
    """``generalisation.csv``, ``signal_shift.csv`` and ``generalisation.md`` from the
    cached rows."""
    table = pd.concat([CACHE.collect("in-dist_"), CACHE.collect("lomo_")], ignore_index=True)
    table = table.drop_duplicates(["protocol", "method", "decision_ms"], keep="last")
    order = {"in-distribution": 0, "leave-one-motion-out": 1, "robot-b": 2}
    table = table.assign(_o=table.protocol.map(order).fillna(3)).sort_values(
        ["_o", "protocol", "decision_ms", "family", "method"]).drop(columns="_o")
    out.mkdir(parents=True, exist_ok=True)
    table[common.ROW_COLUMNS].to_csv(out / "generalisation.csv", index=False)
    signals = signal_shift_table()
    signals.to_csv(out / "signal_shift.csv", index=False)
    per_motion = CACHE.collect("lomo-per-motion_")
    (out / "generalisation.md").write_text(page(table, signals, per_motion))


def page(table, signals, per_motion) -> str:
    lines = ["# Generalisation under shift", "",
             *common.generalisation_header("bench_generalisation.py", "robot B's recordings"),
             "How accuracy grows with the amount of training data: `scaling.md`; whether "
             "more recordings or new motions close the unseen-motion gap: "
             "`motion_volume.md`, `motion_variety.md`; which option aimed at shift to keep: "
             "`shift_options.md`; a few contacts of robot B itself: `own_robot.md`.", "",
             "## Generalisation table", "",
             common.markdown_table(common.with_intervals(table)), ""]
    if len(per_motion):
        lines += ["## Leave-one-motion-out, per motion (benchmark contacts)", "",
                  "Unseen: the held-out motion's contacts; seen: the other four motions' "
                  "contacts, by the same model.", "",
                  common.markdown_table(per_motion[["method", "decision_ms", "motion",
                                                    "unseen_accuracy", "seen_accuracy",
                                                    "n_unseen", "train_contacts"]].round(3)),
                  ""]
    lines += ["## How far each shift moves the signals", "",
              "Per channel (`skcontact.evaluation.channel_shift`, over contacts and the 100 "
              "samples of each segment): robot B against the benchmark split (nominal robot), "
              "the change of the mean in the benchmark's standard deviations and the ratio of "
              "spreads, over whole segments and over the 40 pre-onset (free-motion) samples; "
              "as a no-shift reference, the built-in training split (same robot and motions, "
              "other placements) against the benchmark split; "
              "and each motion against the other four (benchmark split), |mean shift| and "
              "spread ratio averaged over the five motions.", "",
              common.markdown_table(signals.round(3)), ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--jobs", type=common.positive_int, default=2,
                        help="motions fitted in parallel under leave-one-motion-out "
                             "(default 2)")
    parser.add_argument("--methods", nargs="+",
                        default=[*common.WINDOW_METHODS, "ConvTran"],
                        help="methods (common.window_pipeline names, or a paper network: "
                             "ConvTran, GRU; default: %(default)s)")
    parser.add_argument("--no-lomo", action="store_true",
                        help="in-distribution and robot-b only")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    shift_rows(args.methods, lomo=not args.no_lomo, n_jobs=args.jobs)
    report(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
