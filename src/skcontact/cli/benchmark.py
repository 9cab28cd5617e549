"""Run the benchmark scripts of skcontact's source folder (benchmarks/bench_*.py).

The protocols live in the repository's benchmarks/ folder, beside their committed results
(benchmarks/results/): bench_paper.py (the paper's experiments on the built-in data set,
trained to convergence, beside sktime baselines), bench_uea.py (the networks on sktime's
UEA data sets), bench_frontier.py (accuracy at every decision time on the benchmark split,
against the anchors saved in benchmarks/results) and bench_options.py (what per-channel
scaling, augmentation and seed ensembles buy, by cross-validation on the training split).
This command finds that folder — --benchmarks, else ./benchmarks, else the
one beside an editable install — and runs the chosen parts one after the other, each in
its own Python process, with the options below. It needs a source checkout: an installed
wheel holds no benchmark scripts.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

#: Part name -> (script in benchmarks/, accepts --jobs, accepts --seeds)
PARTS = {
    "paper": ("bench_paper.py", True, True),
    "uea": ("bench_uea.py", False, True),
    "frontier": ("bench_frontier.py", True, False),
    "options": ("bench_options.py", True, False),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--part", choices=(*PARTS, "all"), default="all",
                        help="which benchmark (default: all, one after the other)")
    parser.add_argument("--quick", action="store_true",
                        help="tiny runs of each part: a smoke test (about a minute each)")
    parser.add_argument("--out", type=Path, default=Path("skcontact-benchmark"),
                        help="folder for the CSV, PNG and markdown files (default "
                             "./skcontact-benchmark; the committed ones are in "
                             "benchmarks/results)")
    parser.add_argument("--seeds", type=int, default=None,
                        help="seeds of the final fits (paper and uea parts; default: each "
                             "script's, 3)")
    parser.add_argument("--jobs", type=int, default=1,
                        help="fits run at once, in separate processes (paper, frontier and "
                             "options parts; default 1)")
    parser.add_argument("--threads", type=int, default=1,
                        help="torch threads per fit (default 1: comparable timings on a "
                             "shared machine)")
    parser.add_argument("--benchmarks", type=Path, default=None,
                        help="the benchmarks/ folder of a source checkout (default: found)")


def find_benchmarks(given: Path | None) -> Path:
    """The benchmarks/ folder holding the scripts, or ValueError saying where to look."""
    import skcontact

    source = Path(skcontact.__file__).resolve().parents[2] / "benchmarks"
    candidates = [given] if given is not None else [Path.cwd() / "benchmarks", source]
    for folder in candidates:
        if all((folder / script).is_file() for script, _, _ in PARTS.values()):
            return folder
    where = f"--benchmarks {given}" if given is not None else "./benchmarks"
    raise ValueError(
        f"skcontact benchmark needs a source checkout of skcontact (no benchmark scripts in "
        f"{where}): it runs the scripts of the source folder's benchmarks/ (bench_*.py), "
        "which an installed package does not hold; run it in the source folder or pass "
        "--benchmarks DIR"
    )


def run(args) -> int:
    for name in ("seeds", "jobs", "threads"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise ValueError(f"--{name} must be >= 1, got {value}")
    parts = list(PARTS) if args.part == "all" else [args.part]
    if args.seeds is not None and not any(PARTS[part][2] for part in parts):
        raise ValueError(f"--seeds applies to the paper and uea parts, not to {args.part}")
    folder = find_benchmarks(args.benchmarks)
    for part in parts:
        script, takes_jobs, takes_seeds = PARTS[part]
        command = [sys.executable, str(folder / script), "--out", str(args.out),
                   "--threads", str(args.threads)]
        command += ["--quick"] * args.quick
        command += ["--seeds", str(args.seeds)] if takes_seeds and args.seeds else []
        command += ["--jobs", str(args.jobs)] if takes_jobs else []
        print(f"skcontact benchmark: {part}: {' '.join(command[1:])}", flush=True)
        status = subprocess.run(command, check=False).returncode
        if status != 0:
            print(f"skcontact benchmark: part {part} failed (exit status {status})",
                  file=sys.stderr)
            return status
    return 0
