"""What the recommended configuration of each decision-time budget costs, and scores.

For every deployable row of ``skcontact.presets.builtin_recommendations()`` (within the cap,
chosen by ``bench_deployable.py``): ``recommended_classifier(budget, random_state=0)``
fitted on the built-in training split (timed), one contact's decision timed (median of
repeated single-contact ``predict`` calls, one torch thread: the estimator itself; the
streamed compute is ``bench_streaming_recommended.py``'s), and scored once on the 900
benchmark contacts (95 % recording-level interval). Writes ``recommended.csv`` and
``recommended.md``::

    python benchmarks/bench_recommended.py
    python benchmarks/bench_recommended.py --quick --out /tmp/r   # smoke test
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import common
import numpy as np
import pandas as pd

RESULTS = Path(__file__).resolve().parent / "results"


def describe(budget) -> str:
    """The configuration of a budget in words (window classifier, windows, option)."""
    from skcontact.presets import builtin_recommendations

    row = builtin_recommendations().row(budget)
    windows = "whole prefix" if row.prefix else "sliding 40-sample windows, last 40 ms"
    option = f" + {row.option}" if row.option else ""
    return f"{row.window_classifier}, {windows}{option}"


def measure(budget, train, bench, n_repeats) -> dict:
    from skcontact.evaluation import median_call_ms
    from skcontact.presets import builtin_recommendations, recommended_classifier
    from skcontact.utils import torch_threads

    with torch_threads(1):
        fitted = common.fit(recommended_classifier(budget, random_state=0), train)
        clf = fitted.clf
        # one contact a call, cycling through the benchmark's; one warm-up call first
        compute_ms = median_call_ms(clf.predict, bench.X[:, None], n_repeats=n_repeats,
                                    warmup=1)
        predicted = clf.predict(bench.X)
    return {"budget_ms": budget, "configuration": describe(budget),
            "decides_at_ms": builtin_recommendations().row(budget).decides_at_ms,
            "fit_s": fitted.fit_s,
            "decision_ms_compute": compute_ms, "predicted": predicted}


def table(rows, bench) -> pd.DataFrame:
    """The measured rows with their benchmark scores."""
    from skcontact.evaluation import frontier_row

    out = []
    for row in rows:
        predicted = row.pop("predicted")
        scored = frontier_row(row["configuration"], "skcontact", row["decides_at_ms"],
                              bench.y, predicted, bench.groups)
        out.append({**row, **{k: scored[k] for k in ("accuracy", "ci_low", "ci_high",
                                                     "recall_human", "n_contacts")}})
    return pd.DataFrame(out)


def page(frame, total_s, quick) -> str:
    shown = frame.copy()
    shown["benchmark accuracy [95 % CI]"] = [
        common.interval(r.accuracy, r.ci_low, r.ci_high) for r in shown.itertuples()]
    shown["human recall"] = ["—" if np.isnan(r) else f"{r:.3f}" for r in shown.recall_human]
    shown["fit (s)"] = [f"{r:.1f}" for r in shown.fit_s]
    shown["one decision (ms)"] = [f"{r:.2f}" for r in shown.decision_ms_compute]
    columns = ["budget_ms", "configuration", "decides_at_ms", "benchmark accuracy [95 % CI]",
               "human recall", "fit (s)", "one decision (ms)"]
    return "\n".join([
        "# The recommended configuration per decision-time budget", "",
        f"Command: `python benchmarks/bench_recommended.py{' --quick' if quick else ''}`. "
        f"{common.environment(1)}. Total {total_s / 60:.1f} min.", "",
        "`skcontact.presets.recommended_classifier(budget, random_state=0)`: the candidate "
        "that grouped cross-validation on the training split chose at that budget among "
        "those within `COMPUTE_CAP_MS` of streamed compute per decision (`deployable.md`). "
        "Fitted here on the 255 training contacts (fit time), one contact decided at a "
        "time by the estimator's `predict` (median, one torch thread; the streaming "
        "backends are faster, `streaming_recommended.md`), scored once on the 900 "
        "benchmark contacts (95 % recording-level bootstrap interval).", "",
        common.markdown_table(shown[columns]), "", common.RECALL_NOTE, ""])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true", help="two budgets, few contacts")
    parser.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    args = parser.parse_args(argv)
    from skcontact.presets import builtin_recommendations

    start = time.perf_counter()
    (train,) = common.load_splits("train", quick=args.quick)
    (bench,) = common.load_splits("benchmark", quick=args.quick)
    budgets = [100, 150] if args.quick else list(builtin_recommendations().rows["deployable"])
    rows = []
    for budget in budgets:
        rows.append(measure(budget, train, bench, n_repeats=5 if args.quick else 50))
        print(f"{budget} ms: {rows[-1]['configuration']}: fit {rows[-1]['fit_s']:.1f} s, "
              f"one decision {rows[-1]['decision_ms_compute']:.2f} ms", flush=True)
    frame = table(rows, bench)
    args.out.mkdir(parents=True, exist_ok=True)
    frame.to_csv(args.out / "recommended.csv", index=False)
    (args.out / "recommended.md").write_text(
        page(frame, time.perf_counter() - start, args.quick))
    print(f"recommended: wrote {args.out / 'recommended.csv'}, {args.out / 'recommended.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
