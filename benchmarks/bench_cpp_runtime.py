"""The C++ runtime against the Python stream, same contacts, same run, same machine.

For every distinct ``"deployable"`` and ``"accuracy"`` row of
:func:`skcontact.presets.builtin_recommendations` (``recommended_classifier(b, aim,
random_state=0)`` fitted on the built-in training split with its recordings as groups),
the benchmark contacts (the built-in test split) are laid end to end into one stream —
each segment's ``tau_J`` as ``tau_J``, its tracking errors as ``q_d`` (``q`` = 0) and
``dq_d`` (``dq`` = 0), so that the channels are the segment's exactly; the flag set from
the segment's onset on, time stamps on the 200 Hz grid — and replayed

* through the C++ runtime: the model's deployment bundle and ``skcontact-replay --repeat
  R`` (the wall time of every ``update`` call: those that brought a decision and those
  that did not);
* through :class:`~skcontact.deployment.StreamingClassifier` (default backend, one
  thread), every ``update`` call timed the same way.

Both processes are pinned to the same CPU, one after the other, and the whole comparison
runs ``--runs`` times in turn; the tables give medians over the runs of each run's p50 /
p99 / max, and the median of the per-run ratios Python / C++. The C++ decisions are
checked against the Python stream's on the same stream (``--golden``).
-> ``results/cpp_runtime.md``

The C++ project is built (Release, with libtorch for the MultiRocket rows) into
``benchmarks/.cache/cpp-build`` unless ``SKCONTACT_CPP_BUILD`` names a build.

Run::

    python benchmarks/bench_cpp_runtime.py                    # every row, 3 runs
    python benchmarks/bench_cpp_runtime.py --budgets 100 --runs 1 --no-save
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from common import environment, fit, pin, realtime_priority

from skcontact.datasets import SIGNALS, load_panda_contacts
from skcontact.deployment import (
    StreamingClassifier,
    cpp_dir,
    export_bundle,
    write_decisions_csv,
    write_stream_csv,
)
from skcontact.presets import COMPUTE_CAP_MS, builtin_recommendations, recommended_classifier

RESULTS = Path(__file__).parent / "results"
CACHE = Path(__file__).parent / ".cache"
STATS = ("p50", "p99", "max")


def cpp_build() -> Path:
    """The C++ build: SKCONTACT_CPP_BUILD's, or one made (once) under .cache."""
    given = os.environ.get("SKCONTACT_CPP_BUILD")
    folder = Path(given) if given else CACHE / "cpp-build"
    if not (folder / "skcontact-replay").is_file():
        subprocess.run(["cmake", "-S", str(cpp_dir()), "-B", str(folder),
                        "-DCMAKE_BUILD_TYPE=Release", "-DSKCONTACT_BUILD_TESTS=OFF"],
                       check=True, capture_output=True)
        subprocess.run(["cmake", "--build", str(folder), "-j", "2"], check=True,
                       capture_output=True)
    return folder


def contact_stream(data) -> dict:
    """The contacts of a ContactSet end to end as a robot-state stream (see the module)."""
    X = np.asarray(data.X, dtype=np.float64)  # (n, 21, T): tau_J, e, de
    n, _, length = X.shape
    rows = n * length
    series = X.transpose(0, 2, 1).reshape(rows, 21)
    zeros = np.zeros((rows, 7))
    stream = {name: zeros for name in SIGNALS}
    stream.update(tau_J=series[:, :7], q_d=series[:, 7:14], dq_d=series[:, 14:21])
    stream["contact"] = np.tile(np.arange(length) >= data.onset_index, n)
    stream["time"] = np.arange(rows) * (1.0 / data.sampling_rate)
    return stream


def channels_of(stream) -> np.ndarray:
    return np.concatenate([stream["tau_J"], stream["q_d"] - stream["q"],
                           stream["dq_d"] - stream["dq"]], axis=1)


def python_times(model, stream, fifo) -> tuple[list, np.ndarray, np.ndarray]:
    """The Python stream's decisions and the wall time (us) of its update calls that
    brought a decision and of those that did not."""
    clf = StreamingClassifier(model, n_threads=1)
    channels, contact, stamps = channels_of(stream), stream["contact"], stream["time"]
    decisions, decided, idle = [], [], []
    clock = time.perf_counter_ns
    with realtime_priority(fifo) as priority:
        for i in range(len(stamps)):
            start = clock()
            decision = clf.update(channels[i], contact[i], stamps[i])
            elapsed = (clock() - start) / 1000.0
            priority.pause()
            if decision is None:
                idle.append(elapsed)
            else:
                decided.append(elapsed)
                decisions.append(decision)
    return decisions, np.asarray(decided), np.asarray(idle)


def summary(values: np.ndarray) -> dict:
    return {"p50": float(np.percentile(values, 50)), "p99": float(np.percentile(values, 99)),
            "max": float(values.max())}


def cpp_times(build, bundle, stream_file, golden, args, cpu) -> tuple[dict, dict, bool]:
    command = ["taskset", "-c", str(cpu), str(build / "skcontact-replay"), "--quiet",
               "--repeat", str(args.repeat), "--golden", str(golden), str(bundle),
               str(stream_file)]
    if args.fifo:
        command = ["chrt", "-f", "10", *command]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode not in (0, 1):
        raise RuntimeError(f"skcontact-replay failed: {done.stderr}")
    line = done.stdout.strip().splitlines()[-1].split()[1:]
    fields = dict(zip(line[::2], line[1::2], strict=True))
    decision = {s: float(fields[f"decision_{s}_us"]) for s in STATS}
    update = {s: float(fields[f"update_{s}_us"]) for s in STATS}
    return decision, update, done.returncode == 0


#: The aims whose rows are measured: within the cap, and the most accurate.
AIMS_MEASURED = ("deployable", "accuracy")


def rows_to_measure(budgets) -> list[tuple[str, int, object]]:
    """(aim, budget, recommendation) of each distinct configuration, first occurrence."""
    seen, rows, table = set(), [], builtin_recommendations().rows
    for aim in AIMS_MEASURED:
        for budget in budgets or sorted(table[aim]):
            row = table[aim][budget]
            if row not in seen:
                seen.add(row)
                rows.append((aim, budget, row))
    return rows


def measure(args) -> list[dict]:
    build = cpp_build()
    cpu = sorted(os.sched_getaffinity(0))[-1]
    pinned = pin(-1)
    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    stream = contact_stream(test)
    work = Path(tempfile.mkdtemp(prefix="bench-cpp-"))
    stream_file = write_stream_csv(work / "stream.csv", stream)
    results = []
    for aim, budget, row in rows_to_measure(args.budgets):
        model = recommended_classifier(budget, aim, random_state=0)
        fitted = fit(model, train).clf
        bundle = export_bundle(fitted, work / f"bundle_{len(results)}", golden=[])
        runs = []
        for _ in range(args.runs):
            decisions, py_decision, py_update = python_times(fitted, stream, args.fifo)
            golden = write_decisions_csv(work / "python.csv", decisions,
                                         len(fitted.classes_))
            cpp_decision, cpp_update, equal = cpp_times(build, bundle, stream_file, golden,
                                                        args, cpu)
            runs.append({"py_decision": summary(py_decision), "py_update": summary(py_update),
                         "cpp_decision": cpp_decision, "cpp_update": cpp_update,
                         "equal": equal, "decisions": len(decisions)})
        results.append({"aim": aim, "budget": budget, "row": row, "runs": runs})
        print(aim, budget, row.describe(), format_row(results[-1]), flush=True)
    results.append({"pinned": pinned})
    return results


def median(runs, key, stat) -> float:
    return float(np.median([r[key][stat] for r in runs]))


def ratio(runs, stat, kind) -> float:
    return float(np.median([r[f"py_{kind}"][stat] / r[f"cpp_{kind}"][stat] for r in runs]))


def format_row(result) -> str:
    runs = result["runs"]
    cells = [f"{result['aim']} {result['budget']} ms", result["row"].describe(),
             str(runs[0]["decisions"]), "yes" if all(r["equal"] for r in runs) else "NO"]
    for kind in ("decision", "update"):
        digits = 1 if kind == "decision" else 2
        for who in ("cpp", "py"):
            cells.append(" / ".join(f"{median(runs, f'{who}_{kind}', s):.{digits}f}"
                                    for s in STATS))
        cells.append(f"{ratio(runs, 'p99', kind):.1f}x")
    return "| " + " | ".join(cells) + " |"


def write_markdown(results, args, path) -> None:
    *rows, info = results
    header = ("| row | configuration | decisions | C++ = Python | C++ decision p50 / p99 / max "
              "(us) | Python decision p50 / p99 / max (us) | p99 Python / C++ | C++ update "
              "p50 / p99 / max (us) | Python update p50 / p99 / max (us) | p99 Python / C++ |")
    lines = [
        "# The C++ runtime against the Python stream",
        "",
        "`benchmarks/bench_cpp_runtime.py`: each distinct deployable and accuracy row"
        " fitted on the built-in training split, the 120 test-split contacts end to end as one"
        " 200 Hz robot-state stream, replayed through `skcontact-replay` (the C++ runtime, "
        f"`--repeat {args.repeat}`) and through `StreamingClassifier` (default backend, one "
        f"thread), both {info['pinned']}"
        f"{' under SCHED_FIFO' if args.fifo else ''}, {args.runs} run(s) in turn. "
        "*Decision*: the wall time of the `update` calls that brought a decision; "
        "*update*: of the calls that did not (most hold no prediction; in a sliding vote the "
        "calls before the last window also predict). Figures are medians over the runs; the "
        "ratios are medians of the per-run ratios. *C++ = Python*: the C++ decisions equal "
        "the Python stream's (labels, onsets, probabilities within 1e-5).",
        "",
        f"Machine: {environment(1)}.",
        "",
        header,
        "|" + " --- |" * 10,
        *(format_row(r) for r in rows),
        "",
    ]
    table = builtin_recommendations().rows
    same = [str(b) for b in sorted(table["accuracy"])
            if table["accuracy"][b] in table["deployable"].values()]
    lines += [f"Accuracy rows that are a deployable row (measured once, above): "
              f"{', '.join(same)} ms.", ""]
    cap_us = COMPUTE_CAP_MS * 1000
    within = [f"{r['budget']} ms ({r['row'].describe()})" for r in rows
              if r["aim"] == "accuracy" and median(r["runs"], "cpp_decision", "p99") <= cap_us]
    lines += [
        f"Compute cap ({COMPUTE_CAP_MS:g} ms per decision): accuracy rows whose C++ decision p99"
        " stays within it (they are struck out of the deployable rows on the Python stream's"
        " compute):"
        f" {', '.join(within) or 'none'}.",
        "",
    ]
    path.write_text("\n".join(lines))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--budgets", type=int, nargs="*", default=None,
                        help="budgets (ms) to measure; default: every row of both tables")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--repeat", type=int, default=5,
                        help="passes of skcontact-replay over the stream per run")
    parser.add_argument("--fifo", action="store_true",
                        help="time both under SCHED_FIFO (root), as a robot's real-time loop "
                             "runs: other processes on the CPU then wait")
    parser.add_argument("--no-save", action="store_true")
    args = parser.parse_args(argv)
    results = measure(args)
    if not args.no_save:
        RESULTS.mkdir(exist_ok=True)
        write_markdown(results, args, RESULTS / "cpp_runtime.md")
        print("wrote", RESULTS / "cpp_runtime.md")


if __name__ == "__main__":
    main()
