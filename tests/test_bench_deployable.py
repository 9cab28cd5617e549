"""benchmarks/bench_deployable.py: the choice within the compute cap strikes out, in the
cross-validation's order, every candidate measured over the cap."""

import importlib.util
import sys
from pathlib import Path

import pandas as pd
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(BENCHMARKS))  # the script imports protocol, as when run
    try:
        spec = importlib.util.spec_from_file_location("bench_deployable",
                                                      BENCHMARKS / "bench_deployable.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # its dataclass looks its module up
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(BENCHMARKS))
    return module


CV = pd.DataFrame({
    "decision_ms": [25, 25, 25, 50, 50],
    "candidate": ["slow best", "fast", "fast worse", "slow best", "fast"],
    "cv_accuracy": [0.80, 0.70, 0.60, 0.90, 0.65],
})
COST_MS = {"slow best": 5.0, "fast": 0.5, "fast worse": 0.4}


def test_capped_choice_strikes_out_the_slow_candidates_in_cv_order(bench, monkeypatch):
    asked = []

    def measured(candidate, d, train, bench_set, settings):
        asked.append((candidate, d))
        return pd.Series({"p99_ms": COST_MS[candidate]})

    monkeypatch.setattr(bench, "measured", measured)
    best, struck = bench.capped_choice(CV, 25, None, None, None)
    assert (best.candidate, best.decides_at) == ("fast", 25)
    assert struck == ["slow best at 25 ms (5.00 ms)"] and asked == [("slow best", 25),
                                                                      ("fast", 25)]
    # at 50 ms a decision ready at 25 ms counts too: "fast" at 25 beats "fast" at 50
    asked.clear()
    best, struck = bench.capped_choice(CV, 50, None, None, None)
    assert (best.candidate, best.decides_at) == ("fast", 25)
    assert struck == ["slow best at 50 ms (5.00 ms)", "slow best at 25 ms (5.00 ms)"]
    assert bench.COMPUTE_CAP_MS == 1.0
