"""Does variety of motion close the unseen-motion gap? Training on new motions.

The generated sets of new motions (none of the paper's five; the ``new-motions`` plan's
340 recordings of 34 motions, then with the ``more-motions`` plan's 680 recordings of 68
further ones, 102 in all; ``skcontact.datasets.load_simulated_contacts``, simulated into
the user's cache on first use), for the methods of ``bench_generalisation.py``
(``common.window_pipeline``) at 50 / 100 / 200 ms:

* alone, scored on every benchmark contact (all on motions the fit never saw);
* added to the built-in training split, scored on the benchmark split with every motion
  seen (in-distribution) and under leave-one-motion-out on the paper's five motions;
* the unseen-motion loss (in-distribution minus leave-one-motion-out accuracy on the same
  900 benchmark contacts) with a paired recording-bootstrap interval
  (``skcontact.evaluation.statistics.paired_bootstrap``).

More recordings of the same five motions instead: ``bench_motion_volume.py``.

Writes ``motion_variety.csv`` and ``motion_variety.md`` into ``--out`` (default
``benchmarks/results``), e.g.::

    python benchmarks/bench_motion_variety.py --methods Hydra

Each method's rows and fitted models are cached in ``benchmarks/.cache/motion_variety/``
and not computed again (delete the folder to rerun).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import common
import pandas as pd

CACHE = common.ExperimentCache("motion_variety")


def window_rows(method, key, protocol_name, train, bench) -> list[dict]:
    """Rows of a window method fitted on ``train`` (cached as ``key_<d>``) at every
    decision time, scored on ``bench``."""
    out = []
    for d in common.DECISIONS:
        name, family, _ = common.window_pipeline(method, d)
        clf = CACHE.model(f"{key}_{d}", lambda d=d: common.window_pipeline(method, d)[2],
                          train)
        out.append(common.result_row(protocol_name, name, family, d, len(train), bench,
                                     common.predicted_at(clf, bench.X, d, False)))
    return out


def variety_rows(methods, n_jobs: int = 1) -> None:
    """Training on the generated sets of new motions (none of the paper's): alone, scored
    on every benchmark contact (all on unseen motions); and added to the built-in training
    split under leave-one-motion-out on the paper's five motions. Twice: the "motions"
    plan's 34 new motions, then with the "more-motions" plan's 68 further ones (102)."""
    from skcontact.datasets import ContactSet, load_panda_contacts, load_simulated_contacts
    from skcontact.simulation.generated import (
        MORE_MOTIONS_RECORDINGS,
        N_MORE_MOTIONS,
        N_NEW_MOTIONS,
    )
    from skcontact.simulation.generated import NEW_MOTIONS_RECORDINGS as MOTIONS_RECORDINGS

    bench, train = load_panda_contacts("benchmark"), load_panda_contacts("train")
    new = load_simulated_contacts("new-motions", MOTIONS_RECORDINGS)
    sets = [("", f"{MOTIONS_RECORDINGS} recordings of {N_NEW_MOTIONS} new motions", new)]
    more = load_simulated_contacts("more-motions", MORE_MOTIONS_RECORDINGS)
    sets.append(("102", f"{MOTIONS_RECORDINGS + MORE_MOTIONS_RECORDINGS} recordings of "
                        f"{N_NEW_MOTIONS + N_MORE_MOTIONS} new motions",
                 ContactSet.concat([new, more])))
    for suffix, tag, variety in sets:
        both = ContactSet.concat([train, variety])
        for method in methods:
            for key, label, data in (
                    (f"variety{suffix}", f"unseen motions, trained on {tag} only", variety),
                    (f"variety{suffix}-seen", f"in-distribution, built-in train + {tag}", both)):
                CACHE.rows(f"{key}_{method}", lambda m=method, k=key, p=label, data=data:
                           window_rows(m, f"{k}_{m}", p, data, bench))
            per_motion, unseen = [], {}
            CACHE.rows(f"lomo-variety{suffix}_{method}",
                       lambda m=method, pm=per_motion, data=both, t=tag, u=unseen:
                       common.leave_one_motion_out(
                           data, bench, [m], pm, f"leave-one-motion-out, built-in train + {t}",
                           n_jobs=n_jobs, predictions=u))
            if per_motion:
                pd.concat(per_motion).to_csv(
                    CACHE.rows_folder / f"lomo-per-motion-variety{suffix}_{method}.csv",
                    index=False)
            if unseen:
                paired_loss(method, f"variety{suffix}-seen_{method}", unseen, both,
                            bench).to_csv(
                    CACHE.rows_folder / f"lomo-paired-variety{suffix}_{method}.csv",
                    index=False)


def paired_loss(method, seen_key, unseen: dict, train, bench) -> pd.DataFrame:
    """The unseen-motion loss with a paired interval: ``method`` fitted on ``train`` with
    every motion seen (cached as ``seen_key``) against the leave-one-motion-out
    predictions ``unseen`` (per decision time) on the same benchmark contacts, recordings
    resampled jointly."""
    from skcontact.evaluation.statistics import paired_bootstrap

    rows = []
    for d, pred in sorted(unseen.items()):
        seen = CACHE.model(f"{seen_key}_{d}", lambda d=d: common.window_pipeline(method, d)[2],
                           train).predict(bench.X)
        paired = paired_bootstrap(bench.y, seen, pred, bench.groups, random_state=0)
        rows.append({"method": method, "decision_ms": d, "in_distribution": paired.accuracy_a,
                     "leave_one_motion_out": paired.accuracy_b, "loss": paired.difference,
                     "ci_low": paired.ci_low, "ci_high": paired.ci_high,
                     "n_contacts": paired.n_contacts})
    return pd.DataFrame(rows)


# -- report -------------------------------------------------------------------------------
def report(out: Path) -> None:
    """``motion_variety.csv`` and ``motion_variety.md`` from the cached rows."""
    table = pd.concat([CACHE.collect(prefix) for prefix in (
        "variety_", "variety-seen_", "lomo-variety_", "variety102_", "variety102-seen_",
        "lomo-variety102_")], ignore_index=True)
    table = table.drop_duplicates(["protocol", "method", "decision_ms"], keep="last")
    table = table.sort_values(["protocol", "decision_ms", "family", "method"])
    out.mkdir(parents=True, exist_ok=True)
    table[common.ROW_COLUMNS].to_csv(out / "motion_variety.csv", index=False)
    lines = ["# Does variety of motion close the unseen-motion gap?", "",
             *common.generalisation_header("bench_motion_variety.py"),
             "Training on the generated recordings of new motions (none of the paper's five): "
             "alone, scored on every benchmark contact (all on motions the fit never saw); "
             "added to the built-in training split, scored with every motion seen and under "
             "leave-one-motion-out on the paper's five motions (benchmark split, 900 "
             "contacts). The built-in training split alone: `generalisation.md`.", "",
             common.markdown_table(common.with_intervals(table)), "", paired_losses()]
    (out / "motion_variety.md").write_text("\n".join(lines))


def paired_losses() -> str:
    """The page's section on the unseen-motion loss with paired intervals."""
    paths = sorted(CACHE.rows_folder.glob("lomo-paired-variety*.csv"))
    if not paths:
        return ""
    frames = []
    for path in paths:
        suffix = path.stem.removeprefix("lomo-paired-variety").split("_")[0]
        frames.append(pd.read_csv(path).assign(new_motions=int(suffix or 34)))
    frame = pd.concat(frames, ignore_index=True)
    return "\n".join([
        "## The unseen-motion loss, paired", "",
        "The built-in training split plus the generated new motions: fitted with every "
        "motion seen, against leave-one-motion-out on the same data (each benchmark contact "
        "predicted by the model without its motion), on the same 900 benchmark contacts; "
        "loss = in-distribution minus leave-one-motion-out accuracy, 95 % paired bootstrap "
        "interval over recordings (`skcontact.evaluation.statistics.paired_bootstrap`).", "",
        common.markdown_table(frame[["method", "new_motions", "decision_ms",
                                     "in_distribution", "leave_one_motion_out", "loss",
                                     "ci_low", "ci_high", "n_contacts"]].round(3)), ""])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--jobs", type=common.positive_int, default=2,
                        help="motions fitted in parallel under leave-one-motion-out "
                             "(default 2)")
    parser.add_argument("--methods", nargs="+", default=[*common.WINDOW_METHODS],
                        help="window methods (common.window_pipeline names; default: "
                             "%(default)s)")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    variety_rows(args.methods, n_jobs=args.jobs)
    report(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
