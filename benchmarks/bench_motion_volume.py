"""Does volume close the unseen-motion gap? Leave-one-motion-out on many recordings.

Leave-one-motion-out (``skcontact.evaluation.motion_holdout``: per motion of the paper's
five, fitted without it, scored on the benchmark contacts of that motion) with the first
``--recordings`` recordings of the generated ``training`` plan (the paper's five motions,
placements in no built-in split; ``skcontact.datasets.load_simulated_contacts``,
simulated into the user's cache on first use) as training set instead of the built-in
training split's 85, at 50 / 100 / 200 ms, for the methods of ``bench_generalisation.py``
(``common.window_pipeline``; a paper network, ``ConvTran`` or ``GRU``). Compare with the
built-in training split's leave-one-motion-out rows in ``generalisation.md``; new motions
instead of more recordings: ``bench_motion_variety.py``.

Writes ``motion_volume.csv`` and ``motion_volume.md`` into ``--out`` (default
``benchmarks/results``), e.g.::

    python benchmarks/bench_motion_volume.py --methods Hydra --recordings 680

Each method's rows are cached in ``benchmarks/.cache/motion_volume/`` and not computed
again (delete the folder to rerun).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import common
import pandas as pd

CACHE = common.ExperimentCache("motion_volume")


def volume_rows(methods, n: int) -> None:
    """Leave-one-motion-out with the first ``n`` generated recordings as training set."""
    from skcontact.datasets import load_panda_contacts, load_simulated_contacts

    bench, train = load_panda_contacts("benchmark"), load_simulated_contacts("training", n)
    name = f"leave-one-motion-out, {n} generated recordings"
    for method in methods:
        per_motion = []
        CACHE.rows(f"volume{n:04d}_{method}", lambda m=method, pm=per_motion:
                   common.leave_one_motion_out(train, bench, [m], pm, name))
        if per_motion:
            pd.concat(per_motion).to_csv(
                CACHE.rows_folder / f"per-motion{n:04d}_{method}.csv", index=False)


def report(out: Path) -> None:
    """``motion_volume.csv`` and ``motion_volume.md`` from the cached rows."""
    table = CACHE.collect("volume").sort_values(["protocol", "decision_ms", "family", "method"])
    out.mkdir(parents=True, exist_ok=True)
    table[common.ROW_COLUMNS].to_csv(out / "motion_volume.csv", index=False)
    lines = ["# Does volume close the unseen-motion gap?", "",
             *common.generalisation_header("bench_motion_volume.py"),
             "Leave-one-motion-out on the first n recordings of the generated scaling plan "
             "(the paper's five motions, placements in no built-in split), scored on the "
             "benchmark split (900 contacts); the built-in training split's rows are in "
             "`generalisation.md`.", "",
             common.markdown_table(common.with_intervals(table)), ""]
    (out / "motion_volume.md").write_text("\n".join(lines))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--methods", nargs="+",
                        default=[*common.WINDOW_METHODS, "ConvTran"],
                        help="methods (common.window_pipeline names, or a paper network: "
                             "ConvTran, GRU; default: %(default)s)")
    parser.add_argument("--recordings", type=common.positive_int, default=1360,
                        help="the generated 'training' plan's first recordings to fit on "
                             "(default 1360)")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    volume_rows(args.methods, args.recordings)
    report(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
