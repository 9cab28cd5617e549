"""What each Python snippet of the README costs: run them as a user would, timed.

The README's ```` ```python ```` blocks run in order in one fresh interpreter (a later block
uses the names of an earlier one, as in a user's session), each timed on the wall clock;
their output is kept. Then the search snippet runs again with ``n_jobs=1`` instead of the
README's ``n_jobs=2``: the ratio of the two wall times shows whether two parallel fits
oversubscribe the cores (each joblib worker gets ``cores // n_jobs`` torch threads, see
``skcontact.utils``), and the workers report their torch thread count.

Writes ``results/readme_snippets.md``::

    python benchmarks/readme_snippets.py            # all snippets, then the n_jobs=1 rerun
    python benchmarks/readme_snippets.py --no-jobs-comparison
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import sys
import time
from pathlib import Path

import common

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).resolve().parent / "results"


def snippets(readme: Path = ROOT / "README.md") -> list[str]:
    """The README's Python code blocks, in order."""
    return re.findall(r"```python\n(.*?)```", readme.read_text(), re.S)


def run_timed(code: str, namespace: dict) -> tuple[float, str]:
    """Run ``code`` in ``namespace``; its wall time (s) and what it printed."""
    out = io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "<README snippet>", "exec"), namespace)
    return time.perf_counter() - start, out.getvalue()


def worker_threads(n_jobs: int) -> list[int]:
    """torch's thread count inside each of ``n_jobs`` joblib workers (loky, as searches)."""
    from joblib import Parallel, delayed

    def threads(_):
        import torch

        return torch.get_num_threads()

    return Parallel(n_jobs=n_jobs)(delayed(threads)(i) for i in range(n_jobs))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--no-jobs-comparison", action="store_true",
                        help="skip the search's rerun with n_jobs=1")
    args = parser.parse_args(argv)
    blocks = snippets()
    namespace: dict = {"__name__": "__readme__"}
    lines = ["# What the README's snippets cost", "",
             f"Command: `python benchmarks/readme_snippets.py`. {common.environment(None)}.",
             "", "Each block ran in one fresh interpreter, in the README's order; wall time "
             "on the clock; torch's default thread count (every core) unless a snippet says "
             "otherwise.", ""]
    search_block = None
    for number, code in enumerate(blocks, 1):
        wall_s, printed = run_timed(code, namespace)
        print(f"snippet {number}: {wall_s:.0f} s", flush=True)
        if "n_jobs=2" in code:
            search_block = (number, code, wall_s)
        tail = "\n".join(printed.strip().splitlines()[-6:])
        lines += [f"## Snippet {number}: {wall_s:.0f} s ({wall_s / 60:.1f} min)", "",
                  "```python", code.rstrip(), "```", "", "Printed (last lines):", "",
                  "```text", tail or "(nothing)", "```", ""]
    if search_block is not None and not args.no_jobs_comparison:
        import torch

        number, code, parallel_s = search_block
        serial_s, _ = run_timed(code.replace("n_jobs=2", "n_jobs=1"), namespace)
        print(f"snippet {number} with n_jobs=1: {serial_s:.0f} s", flush=True)
        lines += ["## Two parallel fits against one at a time", "",
                  f"Snippet {number} with `n_jobs=1`: {serial_s:.0f} s; with `n_jobs=2`: "
                  f"{parallel_s:.0f} s — {serial_s / parallel_s:.2f}x faster on "
                  f"{os.cpu_count()} cores. torch threads inside two joblib workers: "
                  f"{worker_threads(2)} (in this process: {torch.get_num_threads()}).", ""]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "readme_snippets.md").write_text("\n".join(lines))
    print(f"wrote {args.out / 'readme_snippets.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
