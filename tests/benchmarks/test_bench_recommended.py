"""benchmarks/bench_recommended.py --quick: the recommended configurations timed and scored."""

import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

pytestmark = pytest.mark.checkout("benchmarks")

pytest.importorskip("sktime")

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_recommended.py"


@pytest.mark.slow
def test_quick_run_times_scores_and_describes_two_budgets(tmp_path):
    result = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--out", str(tmp_path)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    rows = pd.read_csv(tmp_path / "recommended.csv")
    assert rows.budget_ms.tolist() == [100, 150]
    assert (rows.fit_s > 0).all() and (rows.decision_ms_compute > 0).all()
    # scored by the run itself, on the --quick subset of the benchmark split
    assert rows.accuracy.between(0, 1).all() and (rows.ci_low <= rows.accuracy).all()
    assert (rows.accuracy <= rows.ci_high).all() and (rows.n_contacts < 900).all()
    assert "same_predictions_as_frontier" not in rows.columns
    assert re.search(r"\|\s+100 \| Hydra, whole prefix", (tmp_path / "recommended.md").read_text())
