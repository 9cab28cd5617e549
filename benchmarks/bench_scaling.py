"""Data scaling: benchmark accuracy against the number of generated training recordings.

The methods of ``bench_generalisation.py`` (``common.window_pipeline``; a paper network,
``ConvTran`` or ``GRU``, fitted once and decided by its truncated vote) at 50 / 100 / 200
ms, each fitted on the first 85 / 170 / 340 / 680 / 1,360 recordings of the generated
``training`` plan (nominal robot, placements in no built-in split;
``skcontact.datasets.load_simulated_contacts``, simulated into the user's cache on first
use) and scored on the built-in benchmark split (900 contacts), with 95 %
recording-bootstrap intervals.

Writes ``scaling.csv``, ``scaling.png`` and ``scaling.md`` into ``--out`` (default
``benchmarks/results``), e.g.::

    python benchmarks/bench_scaling.py --methods Hydra recommended MultiRocket
    python benchmarks/bench_scaling.py --methods "ConvTran prefix" --sizes 85 170 340 680

Each method's rows per size are cached in ``benchmarks/.cache/scaling/`` and not computed
again (delete the folder to rerun).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import common
import pandas as pd

CACHE = common.ExperimentCache("scaling")


def scaling_rows(methods, sizes) -> None:
    """Every method's rows at every training-set size (cached per size and method)."""
    from skcontact.datasets import load_panda_contacts, load_simulated_contacts

    bench = load_panda_contacts("benchmark")
    for n in sizes:
        try:
            train = load_simulated_contacts("training", n)
        except FileNotFoundError as missing:
            print(f"scaling {n}: {missing}", flush=True)
            break
        for method in methods:
            network = method in common.PAPER_NETWORKS

            def compute(m=method, n=n, train=train, network=network):
                out = []
                for d in common.DECISIONS:
                    if network:
                        name, family = common.paper_network_name(m)
                        clf = CACHE.model(f"scaling{n}_{m}", lambda: common.paper_network(
                            m.lower()), train)
                    else:
                        name, family, _ = common.window_pipeline(m, d)
                        clf = CACHE.model(f"scaling{n}_{m}_{d}",
                                          lambda d=d: common.window_pipeline(m, d)[2], train)
                    out.append(common.result_row(
                        f"in-distribution, {n} generated recordings", name, family, d,
                        len(train), bench, common.predicted_at(clf, bench.X, d, network)))
                return out

            CACHE.rows(f"scaling{n:04d}_{method}", compute)


def scaling_figure(scaling: pd.DataFrame, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(common.DECISIONS), figsize=(12, 3.8), sharey=True)
    for ax, d in zip(axes, common.DECISIONS, strict=True):
        part = scaling[scaling.decision_ms == d]
        for method, rows in part.groupby("method"):
            rows = rows.sort_values("train_contacts")
            recommended = method.startswith("recommended")
            ax.errorbar(rows.train_contacts, rows.accuracy,
                        yerr=[rows.accuracy - rows.ci_low, rows.ci_high - rows.accuracy],
                        marker="s" if recommended else "o", capsize=3, label=method,
                        ls="--" if recommended else "-", alpha=0.8)
        ax.axhline(0.95, color="grey", ls=":", lw=1)
        ax.set_xscale("log")
        ticks = sorted(part.train_contacts.unique())
        ax.set_xticks(ticks, [str(t) for t in ticks])
        ax.minorticks_off()
        ax.legend(fontsize=6, loc="lower right")
        ax.set_title(f"decision at {d} ms")
        ax.set_xlabel("training contacts (generated)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("benchmark accuracy (900 contacts, 95 % CI)")
    fig.tight_layout()
    return common.save_figure(fig, path)


def report(out: Path) -> None:
    """``scaling.csv``, ``scaling.png`` and ``scaling.md`` from the cached rows."""
    scaling = CACHE.collect("scaling")
    if not len(scaling):
        print("no scaling rows: nothing to write", flush=True)
        return
    out.mkdir(parents=True, exist_ok=True)
    scaling.sort_values(["method", "decision_ms", "train_contacts"]).to_csv(
        out / "scaling.csv", index=False)
    scaling_figure(scaling, out / "scaling.png")
    lines = ["# Data scaling (benchmark split, 900 contacts)", "",
             *common.generalisation_header("bench_scaling.py"),
             "Training sets: the first n recordings of the generated scaling plan "
             "(nominal robot, placements in no built-in split), balanced over motions "
             "and classes. Figure: `scaling.png`.", "",
             common.markdown_table(common.with_intervals(scaling.sort_values(
                 ["decision_ms", "method", "train_contacts"]))), ""]
    (out / "scaling.md").write_text("\n".join(lines))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--methods", nargs="+",
                        default=[*common.WINDOW_METHODS, "ConvTran"],
                        help="methods (common.window_pipeline names, or a paper network: "
                             "ConvTran, GRU; default: %(default)s)")
    parser.add_argument("--sizes", nargs="+", type=common.positive_int,
                        default=[85, 170, 340, 680, 1360],
                        help="training sets (recordings: the generated 'training' plan's "
                             "first ones; default: %(default)s)")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    scaling_rows(args.methods, args.sizes)
    report(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
