"""The paper's experiments on the built-in data set, beside sktime baselines.

Runs ``skcontact benchmark --part paper`` (see :mod:`skcontact.commands.benchmark` for
the protocol) and writes its CSV, PNG and markdown files into ``benchmarks/results/``:

    python benchmarks/bench_paper.py            # full run (about an hour on 2 cores)
    python benchmarks/bench_paper.py --quick    # smoke test into a temporary folder

Other options (``--seeds``, ``--budget``) are passed on.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from skcontact.cli import main

RESULTS = Path(__file__).parent / "results"


def run(part: str, argv: list[str]) -> int:
    """``skcontact benchmark --part <part>`` into benchmarks/results (quick: a temp dir)."""
    if "--quick" in argv:
        with tempfile.TemporaryDirectory() as out:
            return main(["benchmark", "--part", part, "--out", out, *argv])
    RESULTS.mkdir(exist_ok=True)
    return main(["benchmark", "--part", part, "--out", str(RESULTS), *argv])


if __name__ == "__main__":
    sys.exit(run("paper", sys.argv[1:]))
