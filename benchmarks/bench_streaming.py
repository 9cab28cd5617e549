"""Real-time figures of the streaming classifier: compute time, decision latency, memory.

Three parts, each written to its own results file so that each can be rerun when the
machine is quiet:

* ``compute``: per-prediction compute time (p50, p99, max) of the paper's LSTM (2x48),
  GRU (3x40) and ConvTran (E=8, 1 head) at batch 1 on one thread, for every backend
  (skorch ``predict_proba``, eager torch, TorchScript, onnxruntime with either exporter),
  measured in one run with the configurations interleaved round by round. Two figures per
  configuration: the model call alone, and a whole prediction inside
  :class:`~skcontact.deployment.StreamingClassifier` (window copy, model, vote) while it
  is fed a stream with contacts. -> ``results/streaming_compute.{md,csv}``, with
  ``--fifo`` ``results/streaming_compute_fifo.{md,csv}``
* ``latency``: the paper's ConvTran pipeline fitted on the built-in training split, then
  decision latency (p50, p95) and accuracy on the built-in test split for the full vote,
  the exact early stop, the confidence early exit (a threshold sweep) and "human first",
  at N_p = 15 (hard vote); offline decisions checked against an online replay.
  -> ``results/streaming_latency.{md,csv}`` and the trade-off plot
  ``results/streaming_tradeoff.png``
* ``memory``: a 1,000,000-sample stream (a contact every 2 s) through the fastest
  backend, with the resident memory (VmRSS, and the peak VmHWM) read from
  ``/proc/self/status`` at the start, every 100,000 samples and at the end.
  -> ``results/streaming_memory.md``

Run::

    python benchmarks/bench_streaming.py --part compute
    python benchmarks/bench_streaming.py --part latency --data builtin
    python benchmarks/bench_streaming.py --part memory --samples 1000000
    python benchmarks/bench_streaming.py --quick --no-save      # a quick look at all three

The process is pinned to one CPU (``--cpu``, default the last one; ``--cpu none`` lets the
scheduler choose), every backend uses one thread, and ``gc.freeze()`` follows the set-up as
in a real-time loop. The 1-minute load average before and after each part is recorded: the
machine is shared, and other work on the pinned core shows up in p99 and max.
"""

from __future__ import annotations

import argparse
import csv
import gc
import os
import time
from pathlib import Path

import numpy as np
import torch
from common import load_splits, machine, pin, realtime_priority, rss_kb, versions

from skcontact import (
    ContactClassifier,
    ContactWindows,
    ConvTranClassifier,
    GRUClassifier,
    LSTMClassifier,
    MajorityVote,
)
from skcontact.deployment import OnnxRuntimeBackend, StreamingClassifier, make_backend
from skcontact.evaluation import median_call_ms

RESULTS = Path(__file__).parent / "results"
PAPER_MEAN_MS, PAPER_MAX_MS = 9.91, 28.34  # the paper's published online log
MODELS = {
    "LSTM 2x48": LSTMClassifier,
    "GRU 3x40": GRUClassifier,
    "ConvTran E=8, 1 head": ConvTranClassifier,
}
CONFIDENCES = (0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95)
PRIORITY_THRESHOLDS = (0.3, 0.4, 0.5, 0.6)
NO_RULES = {"early_stop": False, "confidence": None, "priority_class": None,
            "min_predictions": 1}


# -- helpers ------------------------------------------------------------------------------
def load() -> float:
    return os.getloadavg()[0]


def scheduling(args) -> str:
    if args.fifo:
        return "SCHED_FIFO priority 10 while timing, 0.2 ms pauses (see realtime_priority)"
    return "default scheduling"


def random_classifier(estimator_class, seed=0) -> ContactClassifier:
    """A ContactClassifier around one of the paper's networks, trained for one epoch on
    random segments: timings do not depend on the weights."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(30, 21, 100)).astype(np.float32)
    y = np.repeat(["aluminium", "human", "pvc"], 10)
    estimator = estimator_class(max_epochs=1, train_split=None, verbose=0, random_state=0)
    return ContactClassifier(windows=ContactWindows(mode="fixed"), estimator=estimator,
                             validation_fraction=None, random_state=0).fit(X, y)


def contact_stream(n_samples, seed=0, cycle=400, contact=(100, 180)):
    """Samples (n, 21) float64 and flags: a contact of 80 samples every ``cycle``."""
    rng = np.random.default_rng(seed)
    samples = rng.normal(size=(n_samples, 21))
    phase = np.arange(n_samples) % cycle
    return samples, (phase >= contact[0]) & (phase < contact[1])


def percentiles(values, qs=(50, 99, 100)):
    return [float(v) for v in np.percentile(values, qs)]


def write(name: str, text: str, args) -> None:
    if args.no_save:
        return
    path = RESULTS / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    print(f"wrote {path}")


# -- compute ------------------------------------------------------------------------------
def backends_for(clf):
    return {
        "skorch predict_proba": lambda: make_backend("estimator", clf),
        "torch eager": lambda: make_backend("torch", clf, 1),
        "TorchScript": lambda: make_backend("torchscript", clf, 1),
        "onnxruntime (legacy export)": lambda: OnnxRuntimeBackend(clf, 1, dynamo=False),
        "onnxruntime (dynamo export)": lambda: OnnxRuntimeBackend(clf, 1, dynamo=True),
    }


def run_compute(args) -> None:
    rounds, calls, stream_samples = (3, 50, 1200) if args.quick else (10, 300, 6000)
    load_before = load()
    configs = []
    for model_name, estimator_class in MODELS.items():
        clf = random_classifier(estimator_class)
        for backend_name, build in backends_for(clf).items():
            backend = build()
            stream = StreamingClassifier(clf, backend=backend, n_threads=1)
            configs.append({"model": model_name, "backend": backend_name, "fn": backend,
                            "stream": stream, "call": [], "loop": []})
            print(f"built {model_name} / {backend_name}")
    torch.set_num_threads(1)
    gc.collect()
    gc.freeze()  # the real-time setup: long-lived objects out of the collector's way
    x = np.random.default_rng(1).normal(size=(1, 21, 40)).astype(np.float32)
    samples, flags = contact_stream(stream_samples)
    started = time.perf_counter()
    with realtime_priority(args.fifo) as priority:
        timed_rounds(configs, rounds, calls, samples, flags, x, priority)
    elapsed = time.perf_counter() - started
    load_after = load()
    report_compute(configs, rounds, calls, stream_samples, elapsed, load_before, load_after,
                   args)


def timed_rounds(configs, rounds, calls, samples, flags, x, priority) -> None:
    for r in range(rounds):
        for config in configs:
            fn, times = config["fn"], config["call"]
            for _ in range(10):
                fn(x)
            for _ in range(calls):
                t0 = time.perf_counter_ns()
                fn(x)
                times.append(time.perf_counter_ns() - t0)
                priority.pause()
            stream = config["stream"]
            stream.compute_times_ms()  # drop earlier entries
            for i in range(len(samples)):
                stream.update(samples[i], flags[i])
                if i % 10 == 9:
                    priority.pause()
            config["loop"].extend(stream.compute_times_ms().tolist())
        print(f"round {r + 1}/{rounds} done, load {load():.2f}")


def report_compute(configs, rounds, calls, stream_samples, elapsed, load_before, load_after,
                   args) -> None:
    rows = []
    for config in configs:
        call = np.array(config["call"]) / 1e6
        loop = np.array(config["loop"])
        rows.append([config["model"], config["backend"], *percentiles(call),
                     *percentiles(loop), len(loop)])
    header = ["model", "backend", "call p50 ms", "call p99 ms", "call max ms",
              "prediction p50 ms", "prediction p99 ms", "prediction max ms", "predictions"]
    table = ["| " + " | ".join(header) + " | paper mean / our p50 |",
             "|" + "---|" * (len(header) + 1)]
    for row in rows:
        cells = [row[0], row[1], *(f"{v:.3f}" for v in row[2:8]), str(row[8])]
        table.append("| " + " | ".join(cells) + f" | {PAPER_MEAN_MS / row[5]:.0f}x |")
    print("\n".join(table))
    name = "streaming_compute_fifo" if args.fifo else "streaming_compute"
    if not args.no_save:
        with open(RESULTS / f"{name}.csv", "w", newline="") as file:
            csv.writer(file).writerows([header, *rows])
    text = "\n".join([
        "# Streaming classifier: compute time per prediction",
        "",
        f"`python benchmarks/bench_streaming.py --part compute{' --fifo' * args.fifo}"
        f"{' --quick' * args.quick}` on {machine()}, {versions('torch')}; {args.pinned}, "
        f"{scheduling(args)}, "
        "one thread (torch.set_num_threads(1), onnxruntime "
        "intra_op_num_threads=1), batch 1, a 21 x 40 window, `gc.freeze()` after the set-up. "
        f"{len(configs)} configurations interleaved over {rounds} rounds; per round and "
        f"configuration {calls} timed model calls and a {stream_samples}-sample stream with a "
        "contact every 400 samples (15 predictions each). Wall time "
        f"{elapsed:.0f} s; 1-minute load average {load_before:.2f} before, "
        f"{load_after:.2f} after.",
        "",
        "*call*: the backend alone on a fixed window. *prediction*: what a prediction costs "
        "inside `StreamingClassifier.update` (window copy out of the ring buffer, model, "
        "vote), from its compute log. The paper's online log: "
        f"{PAPER_MEAN_MS} ms mean, {PAPER_MAX_MS} ms worst per prediction.",
        "",
        *table,
        "",
    ])
    write(f"{name}.md", text, args)


# -- latency ------------------------------------------------------------------------------
def fit_pipeline(train, args):
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=args.step),
        estimator=ConvTranClassifier(lr=args.lr, max_epochs=args.epochs,
                                     batch_size=args.batch_size, verbose=0, random_state=0),
        vote=MajorityVote(kind="hard", n_predictions=15),
        random_state=0,
    )
    started = time.perf_counter()
    clf.fit(train.X, train.y, groups=train.groups)
    return clf, time.perf_counter() - started


def rule_rows(clf, test, model_ms):
    """(rule, parameters, accuracy, human recall, p50, p95, mean predictions) per rule."""
    rules = [("full vote", {}), ("exact early stop", {"early_stop": True})]
    rules += [(f"confidence {c}", {"confidence": c}) for c in CONFIDENCES]
    rules += [(f"confidence {c}, min 3", {"confidence": c, "min_predictions": 3})
              for c in CONFIDENCES]
    rules += [(f"human first {t} + early stop",
               {"priority_class": "human", "priority_threshold": t, "early_stop": True})
              for t in PRIORITY_THRESHOLDS]
    rules += [(f"human first {t}, min 3 + early stop",
               {"priority_class": "human", "priority_threshold": t, "early_stop": True,
                "min_predictions": 3})
              for t in PRIORITY_THRESHOLDS]
    human = test.y == "human"
    proba = clf.predict_proba_windows(test.X)  # the windows once; rules only re-vote
    rows, full = [], None
    for name, params in rules:
        vote = clf.vote_.set_params(**{**NO_RULES, **params})
        decisions, n_used = vote.decide_sequential(proba, classes=clf.classes_)
        labels = clf.classes_[decisions]
        latency = clf.windows_.offset_ms + (n_used - 1) * 15.0 + model_ms
        if full is None:
            full = labels
        rows.append({
            "rule": name, "params": params, "accuracy": float(np.mean(labels == test.y)),
            "human recall": float(np.mean(labels[human] == "human")),
            "p50 ms": float(np.percentile(latency, 50)),
            "p95 ms": float(np.percentile(latency, 95)),
            "mean ms": float(latency.mean()),
            "distribution": [float(v) for v in np.percentile(latency, [0, 5, 25, 50, 75,
                                                                        95, 100])],
            "histogram": np.bincount(n_used, minlength=16)[1:].tolist(),
            "mean predictions": float(n_used.mean()),
            "same as full vote": float(np.mean(labels == full)),
        })
    clf.vote_.set_params(**NO_RULES)
    return rows


def online_check(clf, test, params, backend):
    """Decisions of a replay of the test contacts vs predict_with_latency (mismatches)."""
    clf.vote_.set_params(**{**NO_RULES, **params})
    labels, n_used, _ = clf.predict_with_latency(test.X)
    decisions = StreamingClassifier(clf, backend=backend).replay_contacts(test.X)
    online = np.array([d.label for d in decisions], dtype=object)
    used = np.array([d.n_predictions for d in decisions])
    clf.vote_.set_params(**NO_RULES)
    return int(np.sum(online != labels)), int(np.sum(used != n_used))


def plot_tradeoff(rows, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    curves = [("confidence", False, "o-", "confidence exit"),
              ("confidence", True, "^-", "confidence exit, min 3 predictions"),
              ("human first", False, "s--", "human first + early stop"),
              ("human first", True, "v--", "human first, min 3 + early stop")]
    for prefix, min3, style, label in curves:
        sel = [r for r in rows
               if r["rule"].startswith(prefix) and ("min 3" in r["rule"]) == min3]
        ax.plot([r["mean ms"] for r in sel], [r["accuracy"] for r in sel], style, label=label,
                markersize=4)
        for r in sel:
            threshold = r["params"].get("confidence", r["params"].get("priority_threshold"))
            ax.annotate(f"{threshold:g}", (r["mean ms"], r["accuracy"]), fontsize=6,
                        xytext=(2, 2), textcoords="offset points")
    for name, marker in [("full vote", "k*"), ("exact early stop", "rD")]:
        r = next(r for r in rows if r["rule"] == name)
        ax.plot(r["mean ms"], r["accuracy"], marker, markersize=10, label=name)
    ax.set_xlabel("mean decision latency (ms)")
    ax.set_ylabel("accuracy on the built-in test contacts")
    ax.set_title("Early decisions at N_p = 15 (hard vote, ConvTran)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def run_latency(args) -> None:
    load_before = load()
    train, test = load_splits("train", "test")
    if args.quick:
        keep = np.isin(train.groups, np.unique(train.groups)[::6])
        train, test = train.subset(keep), test.subset(slice(0, 30))
    if args.model_file and Path(args.model_file).is_file():
        import joblib

        clf, fit_s = joblib.load(args.model_file)
        print(f"loaded the fitted pipeline from {args.model_file}")
    else:
        clf, fit_s = fit_pipeline(train, args)
        if args.model_file:
            import joblib

            joblib.dump((clf, fit_s), args.model_file)
    backend = OnnxRuntimeBackend(clf, 1, dynamo=True)
    model_ms = median_call_ms(backend, [np.zeros((1, 21, 40), np.float32)], n_repeats=500,
                              warmup=20)
    rows = rule_rows(clf, test, model_ms)
    mismatches = {
        name: online_check(clf, test, params, backend)
        for name, params in [("exact early stop", {"early_stop": True}),
                             ("confidence 0.9", {"confidence": 0.9}),
                             ("human first 0.5, min 3 + early stop",
                              {"priority_class": "human", "priority_threshold": 0.5,
                               "early_stop": True, "min_predictions": 3})]
    }
    load_after = load()
    full = next(r for r in rows if r["rule"] == "full vote")
    stop = next(r for r in rows if r["rule"] == "exact early stop")
    header = ["rule", "accuracy", "human recall", "latency p50 ms", "latency p95 ms",
              "latency mean ms", "mean predictions", "same as full vote"]
    table = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        table.append(f"| {r['rule']} | {r['accuracy']:.3f} | {r['human recall']:.3f} | "
                     f"{r['p50 ms']:.1f} | {r['p95 ms']:.1f} | {r['mean ms']:.1f} | "
                     f"{r['mean predictions']:.1f} | "
                     f"{r['same as full vote']:.3f} |")
    print("\n".join(table))
    if not args.no_save:
        with open(RESULTS / "streaming_latency.csv", "w", newline="") as file:
            writer = csv.writer(file)
            writer.writerow(header)
            for r in rows:
                writer.writerow([r["rule"], r["accuracy"], r["human recall"], r["p50 ms"],
                                 r["p95 ms"], r["mean ms"], r["mean predictions"],
                                 r["same as full vote"]])
        plot_tradeoff(rows, RESULTS / "streaming_tradeoff.png")
    key = ["full vote", "exact early stop", "confidence 0.7", "confidence 0.7, min 3",
           "human first 0.5 + early stop", "human first 0.5, min 3 + early stop"]
    spread = ["| rule | min | p5 | p25 | p50 | p75 | p95 | max | contacts deciding after "
              "1, 2, ..., 15 predictions |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["rule"] in key:
            cells = " | ".join(f"{v:.0f}" for v in r["distribution"])
            spread.append(f"| {r['rule']} | {cells} | {' '.join(map(str, r['histogram']))} |")
    print("\n".join(spread))
    checks = [f"- {name}: {a} label and {b} prediction-count mismatches over {len(test)} "
              "contacts" for name, (a, b) in mismatches.items()]
    text = "\n".join([
        "# Streaming classifier: decision latency of the voting rules",
        "",
        f"`python benchmarks/bench_streaming.py --part latency --data builtin --epochs "
        f"{args.epochs} --step {args.step} --lr {args.lr} --batch-size {args.batch_size}"
        f"{' --quick' * args.quick}` on "
        f"{machine()}, {versions('torch')}; {args.pinned}.",
        f"ConvTran (E=8, 1 head, FFN 256, the paper's architecture) in the paper's pipeline "
        f"(Δoffset 15 ms, sliding windows Δstep {args.step}, lr {args.lr}, batch "
        f"{args.batch_size}, {args.epochs} epochs keeping the weights of the best validation "
        f"loss on a 10 % split of the training recordings), fitted on "
        f"the built-in training split ({len(train)} contacts) in {fit_s:.0f} s; evaluated "
        f"on the built-in test split ({len(test)} contacts). Hard vote, N_p = 15, stride "
        "15 ms. Latency = Δoffset + (predictions used - 1) x 15 ms + the model time "
        f"({model_ms:.3f} ms, median onnxruntime call). 1-minute load average "
        f"{load_before:.2f} before, {load_after:.2f} after.",
        "",
        f"The exact early stop decides exactly as the full vote "
        f"(agreement {stop['same as full vote']:.3f}) and saves "
        f"{full['p50 ms'] - stop['p50 ms']:.1f} ms of median latency "
        f"({full['p50 ms']:.1f} -> {stop['p50 ms']:.1f} ms; p95 {full['p95 ms']:.1f} -> "
        f"{stop['p95 ms']:.1f} ms).",
        "",
        *table,
        "",
        "Latency distributions (ms) of the main rules:",
        "",
        *spread,
        "",
        "Offline (`ContactClassifier.predict_with_latency`) against online "
        "(`StreamingClassifier.replay_contacts`, onnxruntime backend):",
        *checks,
        "",
        "![accuracy against mean latency](streaming_tradeoff.png)",
        "",
    ])
    write("streaming_latency.md", text, args)


# -- memory -------------------------------------------------------------------------------
def run_memory(args) -> None:
    n_samples = 50_000 if args.quick else args.samples
    chunk, cycle = 10_000, 400
    load_before = load()
    clf = random_classifier(ConvTranClassifier)
    stream = StreamingClassifier(clf, backend=OnnxRuntimeBackend(clf, 1, dynamo=False))
    samples, flags = contact_stream(chunk, cycle=cycle)  # one chunk, replayed over and over
    times = np.zeros(n_samples // 3 + COMPUTE_LOG_SLACK)
    for i in range(chunk):  # warm-up
        stream.update(samples[i], flags[i], i * 0.005)
    gc.collect()
    gc.freeze()
    stream.compute_times_ms()
    marks = [(0, *rss_kb())]
    started = time.perf_counter()
    with realtime_priority(args.fifo) as priority:
        n_times, decisions = stream_chunks(stream, samples, flags, n_samples, times, marks,
                                           priority)
    elapsed = time.perf_counter() - started
    load_after = load()
    report_memory(args, n_samples, cycle, decisions, n_times, times, marks, elapsed,
                  load_before, load_after)


def stream_chunks(stream, samples, flags, n_samples, times, marks, priority):
    """Feed ``n_samples`` samples after the warm-up chunk; memory marks every 100,000."""
    chunk = len(samples)
    t = chunk  # time stamps go on from the warm-up
    n_times = decisions = 0
    for done in range(0, n_samples, chunk):
        for i in range(chunk):
            if stream.update(samples[i], flags[i], t * 0.005) is not None:
                decisions += 1
            t += 1
            if i % 10 == 9:
                priority.pause()
        logged = stream.compute_times_ms()
        times[n_times : n_times + logged.size] = logged
        n_times += logged.size
        if (done + chunk) % 100_000 == 0 or done + chunk >= n_samples:
            marks.append((done + chunk, *rss_kb()))
    return n_times, decisions


def report_memory(args, n_samples, cycle, decisions, n_times, times, marks, elapsed,
                  load_before, load_after) -> None:
    compute = times[:n_times]
    table = ["| samples fed | VmRSS MB | VmHWM (peak) MB |", "|---|---|---|"]
    table += [f"| {n:,} | {rss / 1024:.1f} | {hwm / 1024:.1f} |" for n, rss, hwm in marks]
    print("\n".join(table))
    p50, p99, worst = percentiles(compute)
    text = "\n".join([
        "# Streaming classifier: a 1,000,000-sample replay in flat memory",
        "",
        f"`python benchmarks/bench_streaming.py --part memory --samples {n_samples}"
        f"{' --fifo' * args.fifo}` on {machine()}, {versions('torch')}; {args.pinned}, "
        f"{scheduling(args)}. "
        "ConvTran (E=8, 1 head) with the onnxruntime backend "
        f"(one thread), a contact of 80 samples every {cycle} samples ({decisions:,} "
        f"decisions, {n_times:,} predictions), hard vote N_p = 15, time stamps checked. "
        f"{n_samples:,} samples ({n_samples * 0.005 / 3600:.2f} h at 200 Hz) in "
        f"{elapsed:.1f} s = {elapsed / n_samples * 1e6:.1f} µs per sample on average, "
        f"{n_samples * 0.005 / elapsed:.0f}x real time. Compute per prediction: p50 "
        f"{p50:.3f} ms, p99 {p99:.3f} ms, max {worst:.3f} ms. 1-minute load average "
        f"{load_before:.2f} before, {load_after:.2f} after.",
        "",
        "Resident memory (from /proc/self/status) after the warm-up (first row) and every "
        "100,000 samples:",
        "",
        *table,
        "",
        f"Start -> end: VmRSS {marks[0][1] / 1024:.1f} -> {marks[-1][1] / 1024:.1f} MB, "
        f"peak VmHWM {marks[0][2] / 1024:.1f} -> {marks[-1][2] / 1024:.1f} MB.",
        "",
    ])
    write("streaming_memory.md", text, args)


COMPUTE_LOG_SLACK = 10_000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--part", choices=["compute", "latency", "memory", "all"],
                        default="all")
    parser.add_argument("--data", choices=["builtin"], default="builtin",
                        help="data of the latency part: the built-in simulated contact set")
    parser.add_argument("--epochs", type=int, default=20, help="latency part: epochs")
    parser.add_argument("--step", type=int, default=4, help="latency part: window Δstep")
    parser.add_argument("--lr", type=float, default=1e-3, help="latency part: learning rate")
    parser.add_argument("--batch-size", type=int, default=128, help="latency part: batch")
    parser.add_argument("--model-file", default=None,
                        help="latency part: load the fitted pipeline from this joblib file, "
                             "or fit and save it there (reruns without refitting)")
    parser.add_argument("--samples", type=int, default=1_000_000, help="memory part")
    parser.add_argument("--cpu", type=lambda v: None if v == "none" else int(v), default=-1,
                        help="CPU to pin to (index into the allowed CPUs; 'none': no pinning)")
    parser.add_argument("--fifo", action="store_true",
                        help="compute and memory parts: time under SCHED_FIFO (needs the "
                             "privilege), as a real-time loop runs")
    parser.add_argument("--quick", action="store_true", help="small sizes, a quick look")
    parser.add_argument("--no-save", action="store_true", help="do not write results")
    args = parser.parse_args()
    if args.quick:
        args.epochs = min(args.epochs, 3)
    args.pinned = pin(args.cpu)
    torch.set_num_threads(1)
    parts = ["compute", "latency", "memory"] if args.part == "all" else [args.part]
    for part in parts:
        print(f"== {part} ({args.pinned}, load {load():.2f})")
        {"compute": run_compute, "latency": run_latency, "memory": run_memory}[part](args)


if __name__ == "__main__":
    main()
