"""benchmarks/bench_frontier.py --quick: every file of the frontier written, in its format."""

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytestmark = pytest.mark.checkout("benchmarks")

pytest.importorskip("sktime")
pytest.importorskip("matplotlib")

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_frontier.py"


@pytest.mark.slow
def test_quick_frontier_writes_the_tables_the_figure_and_the_page(tmp_path):
    result = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--out", str(tmp_path),
                             "--anchors", str(tmp_path / "none")],
                            capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    with open(tmp_path / "frontier.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0])[:7] == ["method", "family", "decision_ms", "accuracy", "ci_low",
                                 "ci_high", "n_contacts"]
    assert {row["family"] for row in rows} == {"skcontact", "paper"}
    for row in rows:
        if row["accuracy"]:
            assert float(row["ci_low"]) <= float(row["accuracy"]) <= float(row["ci_high"])
    with open(tmp_path / "early.csv") as f:
        early = list(csv.DictReader(f))
    assert list(early[0]) == ["method", "family", "accuracy", "mean_decision_ms",
                              "median_decision_ms", "harmonic_mean", "n_contacts"]
    with np.load(tmp_path / "frontier_predictions.npz") as data:
        assert "y_true" in data.files and any("@" in key for key in data.files)
    assert (tmp_path / "frontier.png").stat().st_size > 10_000
    assert "## Accuracy at each decision time" in (tmp_path / "frontier.md").read_text()


def test_a_decision_made_by_d_prime_counts_at_every_later_decision_time():
    from skcontact.evaluation import choose_per_decision_time

    cv = pd.DataFrame({
        "decision_ms": [50, 50, 100, 100, 200, 200],
        "candidate": ["A", "B", "A", "B", "A", "B"],
        "cv_accuracy": [0.6, 0.5, 0.8, 0.7, 0.8, 0.4],  # windows slide past the impact at 200
    })
    chosen = choose_per_decision_time(cv)
    assert chosen.decision_ms.tolist() == [50, 100, 200]
    assert chosen.candidate.tolist() == ["A", "A", "A"]
    assert chosen.decides_at.tolist() == [50, 100, 100]  # the tie goes to the earlier one
    assert chosen.cv_accuracy.tolist() == [0.6, 0.8, 0.8]
