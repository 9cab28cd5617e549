"""benchmarks/bench_recommended.py --quick: the recommended configurations timed."""

import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("sktime")

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_recommended.py"


@pytest.mark.slow
def test_quick_run_times_two_budgets_and_shows_no_score_for_other_predictions(tmp_path):
    result = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--out", str(tmp_path)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    rows = pd.read_csv(tmp_path / "recommended.csv")
    assert rows.budget_ms.tolist() == [100, 150]
    assert (rows.fit_s > 0).all() and (rows.decision_ms_compute > 0).all()
    # fitted on a few recordings: not the frontier's model, so not the frontier's score
    assert not rows.same_predictions_as_frontier.any() and rows.accuracy.isna().all()
    assert re.search(r"\|\s+100 \| Hydra, whole prefix", (tmp_path / "recommended.md").read_text())
