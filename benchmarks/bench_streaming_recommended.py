"""Per-decision compute of every recommended configuration in the real-time loop.

For every deployable row of :func:`skcontact.presets.builtin_recommendations`
(``recommended_classifier(b, random_state=0)`` fitted on the built-in training split with
its recordings as groups) and the paper's ConvTran pipeline, benchmark contacts are
replayed sample by sample through :class:`~skcontact.deployment.StreamingClassifier` with
each backend — the default (``"auto"``: onnxruntime when installed), eager torch,
onnxruntime and the estimator's own ``predict_proba`` / ``predict`` — on one thread. Per
backend: the compute time of each prediction inside ``update`` (window copy, model, vote)
from the stream's compute log (median, p99, max), the median of the backend's calls alone
on one window, and whether the streamed decisions are ``predict``'s.
-> ``results/streaming_recommended.{md,csv}``

Fitted models are cached as model files (``skcontact.save``, no pickle) under
``benchmarks/.cache/`` (gitignored); ``--refit`` fits again. The ConvTran is trained for
``--epochs`` epochs only: its compute does not depend on its weights (its accuracy column
is then not the paper's).

Run::

    python benchmarks/bench_streaming_recommended.py                 # 100 contacts
    python benchmarks/bench_streaming_recommended.py --quick --no-save
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import time
import warnings
from pathlib import Path

import numpy as np
from common import environment, fit

import skcontact
from skcontact.datasets import load_panda_contacts
from skcontact.evaluation import median_call_ms, streamed_compute
from skcontact.presets import builtin_recommendations, paper_pipeline, recommended_classifier

RESULTS = Path(__file__).parent / "results"
CACHE = Path(__file__).parent / ".cache"
#: Backends measured per model; "auto" is StreamingClassifier's default.
BACKENDS = ("auto", "torch", "onnxruntime", "estimator")
COLUMNS = ("budget_ms", "configuration", "decides_at_ms", "file_round_trip", "backend",
           "runs_on",
           "call_median_ms", "median_ms", "p99_ms", "max_ms", "predictions", "contacts",
           "same_as_predict", "accuracy")
#: Timed calls of the backend alone on one window (the *call* column).
CALLS = 200


def fitted_model(name: str, build, train, args, X):
    """The fitted model ``name`` (from the cache, or fitted now and cached) and how; a
    model fitted now is read back from its file, and its predictions on ``X`` compared."""
    path = CACHE / f"{name}.skc"
    if path.is_file() and not args.refit:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # another skcontact version
            return skcontact.load(path), "cached", "not checked (cached)"
    result = fit(build(), train)
    CACHE.mkdir(exist_ok=True)
    skcontact.save(result.clf, path)
    loaded = skcontact.load(path)
    same = int((loaded.predict(X) == result.clf.predict(X)).sum())
    return loaded, f"fitted in {result.fit_s:.1f} s", f"{same}/{len(X)}"


def models(args):
    """(budget, configuration, decision ms, build) of every row, then the ConvTran."""
    rows = []
    for budget, row in builtin_recommendations().rows["deployable"].items():
        rows.append((budget, row.describe(), row.decides_at_ms,
                     lambda b=budget: recommended_classifier(b, random_state=0)))
    epochs = 1 if args.quick else args.epochs
    rows.append(("paper", f"the paper's ConvTran pipeline ({epochs} epochs)", 225.0,
                 lambda: paper_pipeline("convtran", max_epochs=epochs, verbose=0,
                                        random_state=0)))
    return rows


def measure(model, backend, X, y, expected):
    """One CSV row's measured part: stream ``X`` through ``backend``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the estimator-backend fallback note
        run = streamed_compute(model, X, backend=backend, n_threads=1)
    stream = run.stream
    median, p99, worst = run.percentiles()
    window = np.ascontiguousarray(stream.spec.schedule.cut(X[:1])[0], dtype=np.float32)
    call = median_call_ms(stream.backend, [window[:1]], n_repeats=CALLS, threads=1)
    return {
        "runs_on": run.backend, "call_median_ms": round(call, 4),
        "median_ms": round(median, 4), "p99_ms": round(p99, 4), "max_ms": round(worst, 4),
        "predictions": len(run.times_ms), "contacts": len(X),
        "same_as_predict": f"{int((run.labels == expected).sum())}/{len(X)}",
        "accuracy": round(float((run.labels == y).mean()), 3),
    }


def run(args) -> list[dict]:
    train = load_panda_contacts("train")
    bench = load_panda_contacts("benchmark")
    n = min(args.contacts, len(bench.X))
    X, y = bench.X[:n], bench.y[:n]
    built = {}
    rows = []
    for budget, configuration, decides_at, build in models(args):
        key = configuration if budget == "paper" else str(builtin_recommendations().row(budget))
        if key not in built:
            name = (f"convtran_{1 if args.quick else args.epochs}_epochs" if budget == "paper"
                    else "recommended_" + re.sub(r"[^a-z0-9]+", "_", key.lower()))
            built[key] = fitted_model(name, build, train, args, X)
        model, how, round_trip = built[key]
        expected = model.predict(X)
        print(f"{budget}: {configuration} ({how}; file round trip {round_trip})", flush=True)
        for backend in BACKENDS:
            measured = measure(model, backend, X, y, expected)
            rows.append({"budget_ms": budget, "configuration": configuration,
                         "decides_at_ms": decides_at, "backend": backend,
                         "file_round_trip": round_trip, **measured})
            print(f"  {backend:<12} on {measured['runs_on']:<12} median "
                  f"{measured['median_ms']:.3f} ms  p99 {measured['p99_ms']:.3f} ms  "
                  f"same as predict {measured['same_as_predict']}", flush=True)
    return rows


def report(rows, args, elapsed, load_before) -> str:
    lines = [
        "# Streaming the recommended configurations: compute per decision",
        "",
        f"`python benchmarks/bench_streaming_recommended.py --contacts {args.contacts}"
        f"{' --quick' * args.quick}` — {environment(1)}. 1-minute load average "
        f"{load_before:.2f} before, {os.getloadavg()[0]:.2f} after; wall time {elapsed:.0f} s.",
        "",
        "Every deployable row of `skcontact.presets.builtin_recommendations()`, fitted with "
        "`recommended_classifier(b, random_state=0)` on the built-in training split "
        "(recordings as groups), and the paper's ConvTran pipeline; the first "
        f"{args.contacts} contacts of the benchmark split replayed sample by sample through "
        "`StreamingClassifier(model, backend=...)` on one thread. Times: each prediction "
        "inside `update` (window copy, model, vote), from the stream's compute log. "
        "*runs on*: the backend the name resolved to (`auto` is the default). *call*: the "
        f"median of {CALLS} calls of the backend alone on the first contact's first voting "
        "window. "
        "*same as predict*: streamed decisions equal to `model.predict`. *file round "
        "trip*: the model read back from its `.skc` file (no pickle) predicts as the "
        "fitted one on the replayed contacts; every backend streams the model read back.",
        "",
        *(["**Measured under load** (the 1-minute load average exceeded the cores): "
           "compare backends within this table only; re-measure on idle cores for "
           "absolute figures.", ""] if load_before > (os.cpu_count() or 1) else []),
        "| budget ms | configuration | file round trip | backend | runs on | call median ms "
        "| median ms | p99 ms | max ms | predictions | same as predict | accuracy |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['budget_ms']} | {r['configuration']} | {r['file_round_trip']} | "
            f"{r['backend']} | {r['runs_on']} | "
            f"{r['call_median_ms']:.3f} | {r['median_ms']:.3f} | {r['p99_ms']:.3f} | "
            f"{r['max_ms']:.3f} | "
            f"{r['predictions']} | {r['same_as_predict']} | {r['accuracy']:.3f} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--contacts", type=int, default=100,
                        help="benchmark contacts replayed (default 100)")
    parser.add_argument("--epochs", type=int, default=10,
                        help="epochs of the paper's ConvTran (its compute does not depend "
                             "on them; default 10)")
    parser.add_argument("--refit", action="store_true", help="fit again, ignoring the cache")
    parser.add_argument("--quick", action="store_true", help="10 contacts, a quick look")
    parser.add_argument("--no-save", action="store_true", help="do not write results")
    args = parser.parse_args()
    if args.quick:
        args.contacts = min(args.contacts, 10)
    load_before = os.getloadavg()[0]
    started = time.perf_counter()
    rows = run(args)
    text = report(rows, args, time.perf_counter() - started, load_before)
    print(text)
    if not args.no_save:
        (RESULTS / "streaming_recommended.md").write_text(text)
        with open(RESULTS / "streaming_recommended.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
