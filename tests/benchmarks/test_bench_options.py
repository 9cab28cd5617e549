"""benchmarks/bench_options.py --quick: every configuration scored, paired with its base."""

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

pytestmark = pytest.mark.checkout("benchmarks")

pytest.importorskip("sktime")

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_options.py"


@pytest.mark.slow
def test_quick_options_write_a_row_per_configuration_and_the_paired_page(tmp_path):
    result = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--out", str(tmp_path)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    rows = pd.read_csv(tmp_path / "options.csv")
    assert list(rows.columns) == ["decision_ms", "base", "option", "repeat", "accuracy",
                                  "fit_s", "n_contacts"]
    configurations = set(zip(rows.base, rows.option, strict=True))
    assert configurations == {
        ("MultiRocket prefix", "none"), ("MultiRocket prefix", "channel scaling"),
        ("MultiRocket prefix", "augmented"), ("MultiRocket prefix", "seed ensemble"),
        ("Hydra prefix", "none"), ("Hydra prefix", "channel scaling"),
        ("Hydra prefix", "augmented"), ("Hydra prefix", "seed ensemble"),
        ("GRU", "none"), ("GRU", "channel scaling"), ("GRU", "augmented")}
    assert rows.accuracy.between(0, 1).all() and (rows.n_contacts == 27).all()
    page = (tmp_path / "options.md").read_text()
    assert page.count("| —") == 3  # the three bases: no difference to themselves
    assert "option − none [95 % CI]" in page


def test_options_reject_an_unknown_option():
    result = subprocess.run([sys.executable, str(SCRIPT), "--options", "dropout"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "invalid choice: 'dropout'" in result.stderr
