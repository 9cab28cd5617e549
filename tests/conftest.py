"""Test-session settings: torch threads per test process, numba kernels compiled once,
and the ``checkout`` mark of tests that read the source repository beyond the package.

``pytest -n 2`` runs two worker processes on a 2-core machine; each torch op spreading
over both cores as well would oversubscribe them and make small training runs many times
slower. ``SKCONTACT_TEST_TORCH_THREADS`` (default 1) runs the suite with another torch
thread count, to check that no test depends on it.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

#: The repository root (an unpacked sdist's root when run from one).
ROOT = Path(__file__).resolve().parents[1]
#: What the sdist holds besides tests/ (pyproject's sdist include).
IN_THE_SDIST = "src/, tests/, README.md and pyproject.toml"

TORCH_THREADS = int(os.environ.get("SKCONTACT_TEST_TORCH_THREADS", "1"))
torch.set_num_threads(TORCH_THREADS)

#: Fits each of sktime's numba-compiled ROCKET transforms once, so that numba writes its
#: on-disk cache (about 35 s per transform on a fresh install) before any test needs it.
_COMPILE = (
    "import numpy as np; from skcontact.classifiers.convolution_based import {name} as C; "
    "X = np.random.default_rng(0).normal(size=(12, 3, 40)).astype(np.float32); "
    "C(n_kernels=84, random_state=0).fit(X, np.arange(12) % 2).predict(X)"
)


def pytest_configure(config):
    """Register the ``checkout`` mark; then, before xdist starts its workers: compile
    MiniRocket's and MultiRocket's kernels in two processes side by side. Otherwise every
    worker and every subprocess that runs one first (examples, benchmark scripts) compiled
    them again (measured: 9 min 21 s for the suite on a fresh install, a 66 s test and a
    123 s one among them)."""
    config.addinivalue_line(
        "markers", "checkout(*paths): reads these paths of the source repository (relative "
                   "to its root); skipped, saying so, where one is missing (an sdist)")
    if hasattr(config, "workerinput") or config.option.collectonly:
        return
    try:
        import numba  # noqa: F401
        import sktime  # noqa: F401
    except ImportError:
        return
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    jobs = [subprocess.Popen([sys.executable, "-c", _COMPILE.format(name=name)], env=env)
            for name in ("MiniRocketClassifier", "MultiRocketClassifier")]
    if any(job.wait() for job in jobs):
        raise pytest.UsageError("compiling the ROCKET transforms' numba kernels failed")


@pytest.fixture(autouse=True)
def _torch_threads_unchanged(request):
    """A test that leaves torch's thread count changed fails (and the count is reset), so
    no test's timing or threading assertion depends on which test ran before it."""
    yield
    leaked = torch.get_num_threads()
    if leaked != TORCH_THREADS:
        torch.set_num_threads(TORCH_THREADS)
        pytest.fail(f"{request.node.nodeid} left torch with {leaked} threads "
                    f"(expected {TORCH_THREADS})")


def missing_from_checkout(paths) -> list[str]:
    """Which of ``paths`` (relative to the repository root) are not here."""
    return [path for path in paths if not (ROOT / path).exists()]


def pytest_runtest_setup(item):
    """Skip a test marked ``checkout(*paths)`` where a path is missing, with the reason."""
    for mark in item.iter_markers(name="checkout"):
        missing = missing_from_checkout(mark.args)
        if missing:
            verb = "is" if len(missing) == 1 else "are"
            pytest.skip(f"needs a source checkout of skcontact: {', '.join(missing)} {verb} "
                        f"not here (an sdist holds {IN_THE_SDIST} only)")
