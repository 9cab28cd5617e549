"""The convolution family's torch inference modules against the estimators, full size.

For each recommended decide-at row of a convolution classifier (the accuracy rows of
:func:`skcontact.presets.builtin_recommendations`: MultiRocket prefix at 25 / 50 ms, Hydra
prefix at 75 / 100 / 200 ms, Hydra on sliding 40-sample windows at 150 ms; the window
classifier alone, with its default parameters, without the row's training option), the
classifier is fitted on the built-in training split's windows and compared on the benchmark split's:

* features: the largest difference between the module's and the estimator's (absolute,
  and relative above 1), the fraction differing by more than 1e-4 (relative above 1);
* decisions: the fraction of windows where the module's decision (argmax of its one-hot
  rows) equals ``predict``, eager and through onnxruntime;
* compute time of one window per call (one thread, ``torch.inference_mode()``, 500 calls
  after 20 warm-up ones, the backends interleaved call by call): the eager module, the
  traced one, onnxruntime (1 intra-op thread) and the estimator's own ``predict`` (numba
  for MultiRocket); median, p99, and the CPU time's median (less sensitive to a loaded
  machine).

Run::

    python benchmarks/bench_torch_features.py            # -> results/torch_features.md
    python benchmarks/bench_torch_features.py --quick --no-save
"""

from __future__ import annotations

import argparse
import io
import time
import warnings
from pathlib import Path

import numpy as np
import torch
from common import environment, load_splits, positive_int

RESULTS = Path(__file__).parent / "results" / "torch_features.md"
#: (row name, window classifier, decision time in ms, prefix?)
ROWS = [
    ("MultiRocket prefix 25 ms", "MultiRocket", 25, True),
    ("MultiRocket prefix 50 ms", "MultiRocket", 50, True),
    ("Hydra prefix 75 ms", "Hydra", 75, True),
    ("Hydra prefix 100 ms", "Hydra", 100, True),
    ("Hydra sliding 150 ms", "Hydra", 150, False),
    ("Hydra prefix 200 ms", "Hydra", 200, True),
]
TOLERANCE = 1e-4


def windows(split, decision_ms, prefix):
    """The split's windows of the decide-at pipeline, and each window's label."""
    from skcontact.classifiers.feature_based import SummaryFeatures
    from skcontact.presets import decide_at

    cutter = decide_at(decision_ms, SummaryFeatures(), prefix=prefix).component("windows")
    cutter.set_params(onset_index=split.onset_index)
    W, contact = cutter.fit(split.X).transform_with_index(split.X)
    return np.ascontiguousarray(W, dtype=np.float32), split.y[contact]


def onnx_session(module, example):
    import onnxruntime as ort

    buffer = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(module, (example,), buffer, dynamo=False, opset_version=17,
                          input_names=["x"], output_names=["p"],
                          dynamic_axes={"x": {0: "batch"}, "p": {0: "batch"}})
    options = ort.SessionOptions()
    options.intra_op_num_threads = options.inter_op_num_threads = 1
    return ort.InferenceSession(buffer.getvalue(), options,
                                providers=["CPUExecutionProvider"])


def agreement(estimator, module, session, W):
    """Feature differences and decision agreement on all of ``W`` (in chunks)."""
    worst = worst_relative = 0.0
    off = total = 0
    same = same_onnx = 0
    predicted = estimator.predict(W)
    for i in range(0, len(W), 64):
        chunk = W[i : i + 64]
        with torch.inference_mode():
            x = torch.from_numpy(chunk)
            features = module.features(x).numpy().astype(np.float64)
            decided = estimator.classes_[module(x).numpy().argmax(1)]
        expected = estimator.features(chunk)
        difference = np.abs(features - expected)
        relative = difference / np.maximum(1, np.abs(expected))
        worst = max(worst, float(difference.max()))
        worst_relative = max(worst_relative, float(relative.max()))
        off += int((relative > TOLERANCE).sum())
        total += relative.size
        same += int((decided == predicted[i : i + 64]).sum())
        onnx = session.run(None, {"x": chunk})[0]
        same_onnx += int((estimator.classes_[onnx.argmax(1)] == predicted[i : i + 64]).sum())
    return {"max |diff|": worst, "max rel diff": worst_relative,
            "features off": off / total, "decisions equal": same / len(W),
            "ONNX decisions equal": same_onnx / len(W)}


def timings(backends: dict, W, n_calls: int) -> dict:
    """Per-call wall and CPU time of each backend on one window, interleaved."""
    wall = {name: [] for name in backends}
    cpu = {name: [] for name in backends}
    for call in range(n_calls + 20):
        window = W[call % len(W)][None]
        for name, run in backends.items():
            start, start_cpu = time.perf_counter(), time.thread_time()
            run(window)
            if call >= 20:
                wall[name].append(time.perf_counter() - start)
                cpu[name].append(time.thread_time() - start_cpu)
    return {name: (1e3 * np.median(wall[name]), 1e3 * np.percentile(wall[name], 99),
                   1e3 * np.median(cpu[name])) for name in backends}


def measure(row, train, benchmark, n_calls: int, seed: int):
    from skcontact.presets import fast_classifier

    name, classifier, decision_ms, prefix = row
    W_train, y_train = windows(train, decision_ms, prefix)
    W_bench, _ = windows(benchmark, decision_ms, prefix)
    estimator = fast_classifier(classifier, random_state=seed).fit(W_train, y_train)
    module = estimator.inference_module()
    example = torch.from_numpy(W_bench[:1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        traced = torch.jit.trace(module, example)
    session = onnx_session(module, example)
    result = {"row": name, "window": "x".join(map(str, W_bench.shape[1:])),
              "windows": len(W_bench)}
    result.update(agreement(estimator, module, session, W_bench))

    def eager(window):
        with torch.inference_mode():
            module(torch.from_numpy(window))

    def trace(window):
        with torch.inference_mode():
            traced(torch.from_numpy(window))

    backends = {"eager": eager, "traced": trace,
                "onnxruntime": lambda window: session.run(None, {"x": window}),
                "estimator predict": estimator.predict}
    for backend, (median, p99, cpu) in timings(backends, W_bench, n_calls).items():
        result[f"{backend} ms (median / p99 / CPU median)"] = (
            f"{median:.3f} / {p99:.3f} / {cpu:.3f}")
    return result


def report(results, header: str) -> str:
    accuracy = ["row", "window", "windows", "max |diff|", "max rel diff", "features off",
                "decisions equal", "ONNX decisions equal"]
    lines = [header, "", "| " + " | ".join(accuracy) + " |",
             "|" + "---|" * len(accuracy)]
    for r in results:
        cells = [f"{r[k]:.2e}" if k in ("max |diff|", "max rel diff", "features off")
                 else f"{r[k]:.4f}" if isinstance(r[k], float) else str(r[k])
                 for k in accuracy]
        lines.append("| " + " | ".join(cells) + " |")
    timing = [k for k in results[0] if k.endswith("(median / p99 / CPU median)")]
    lines += ["", "Compute time of one window per call, one thread, ms "
              "(median / p99 / median CPU time):", "",
              "| row | " + " | ".join(k.split(" ms")[0] for k in timing) + " |",
              "|---|" + "---|" * len(timing)]
    lines += ["| " + " | ".join([r["row"], *(r[k] for k in timing)]) + " |" for r in results]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="the splits' --quick subsets and 100 timed calls")
    parser.add_argument("--calls", type=positive_int, default=500,
                        help="timed calls per backend (default 500)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rows", nargs="+", choices=[r[0].split()[0] for r in ROWS],
                        help="only these window classifiers' rows (the file is rewritten "
                             "with them only)")
    parser.add_argument("--no-save", action="store_true", help="print, do not write")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    train, benchmark = load_splits("train", "benchmark", quick=args.quick)
    n_calls = 100 if args.quick else args.calls
    results = []
    for row in ROWS:
        if args.rows and row[1] not in args.rows:
            continue
        results.append(measure(row, train, benchmark, n_calls, args.seed))
        print(results[-1], flush=True)
    header = (
        "# Torch inference modules of the convolution family against the estimators\n\n"
        "`python benchmarks/bench_torch_features.py`"
        f"{' --quick' if args.quick else ''}: fitted on the built-in training split's "
        "windows (default parameters, seed "
        f"{args.seed}), compared on the benchmark split's. Features 'off': differing by "
        f"more than {TOLERANCE:g} (relative above 1) — comparisons with a bias that flip "
        "(a PPV by one step 1/L). Decisions: the module's (eager / onnxruntime) argmax "
        "equal to `predict`. Times: one window per call on one thread; on a loaded "
        "machine (see the load average) compare the backends within a row — the CPU "
        "time's median is the least disturbed figure.\n\n" + environment(1) + "."
    )
    text = report(results, header)
    print(text)
    if not args.no_save:
        RESULTS.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
