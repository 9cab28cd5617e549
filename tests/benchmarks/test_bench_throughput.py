"""``benchmarks/bench_throughput.py --quick`` end to end: its table, its ratios and its page."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from script_helpers import loaded_script

pytestmark = pytest.mark.checkout("benchmarks")
pytest.importorskip("sktime")

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_throughput.py"


@pytest.fixture(scope="module")
def bench():
    with loaded_script(SCRIPT, "bench_throughput") as module:
        yield module


def test_quick_run_writes_the_table_and_the_page(bench, tmp_path):
    methods = ["Hydra", "ConvTran"]
    assert bench.main(["--quick", "--methods", *methods, "--out", str(tmp_path)]) == 0
    with open(tmp_path / "throughput.csv") as file:
        reader = csv.DictReader(file)
        rows = list(reader)
    assert reader.fieldnames == bench.COLUMNS
    expected = [("Hydra", "skcontact"), ("ConvTran", "skcontact"), ("ConvTran", "sktime")]
    if bench.common.has_aeon():
        expected.insert(1, ("Hydra", "aeon"))
    assert [(row["method"], row["library"]) for row in rows] == expected
    for row in rows:
        assert row["threads"] == "1"
        assert all(float(row[c]) > 0 for c in ("fit_s", "predict_s", "one_ms", "fit_cpu_s",
                                               "predict_cpu_s")), row
        assert float(row["load_start"]) >= 0 and float(row["load_end"]) >= 0
        assert 0 <= float(row["accuracy"]) <= 1
        assert int(row["n_predict"]) > 0 and int(row["n_train"]) > 0
    page = (tmp_path / "throughput.md").read_text()
    assert "## 1 thread" in page and "Peer's time over ours" in page
    assert ("aeon is not installed" in page) != bench.common.has_aeon()


def test_ratios_are_the_peers_time_over_ours_and_missing_without_a_pair(bench):
    frame = _frame()
    table = bench.ratios(frame).set_index("method")
    assert table.loc["Hydra", "fit: peer / ours"] == 3.0
    assert table.loc["Hydra", "predict 4: peer / ours"] == 0.5
    assert table.loc["Hydra", "one contact: peer / ours"] == 2.0
    assert table.loc["Hydra", "fit CPU: peer / ours"] == 4.0
    assert table.loc["Hydra", "predict 4 CPU: peer / ours"] == 0.25
    assert table.loc["Hydra", "accuracy ours / peer"] == "0.900 / 0.800"
    assert np.isnan(table.loc["MultiRocket-Hydra", "fit: peer / ours"])
    assert table.loc["MultiRocket-Hydra", "peer"] == "aeon"


def _frame(load=0.5):
    common = {"threads": 1, "n_train": 3, "n_predict": 4, "load_start": load,
              "load_end": load}
    return pd.DataFrame([
        {"method": "Hydra", "library": "skcontact", "fit_s": 1.0, "predict_s": 2.0,
         "one_ms": 0.5, "fit_cpu_s": 0.5, "predict_cpu_s": 2.0, "accuracy": 0.9, **common},
        {"method": "Hydra", "library": "aeon", "fit_s": 3.0, "predict_s": 1.0, "one_ms": 1.0,
         "fit_cpu_s": 2.0, "predict_cpu_s": 0.5, "accuracy": 0.8, **common},
        {"method": "MultiRocket-Hydra", "library": "aeon", "fit_s": 3.0, "predict_s": 1.0,
         "one_ms": 1.0, "fit_cpu_s": 3.0, "predict_cpu_s": 1.0, "accuracy": 0.8, **common},
    ])


def test_the_page_warns_of_a_load_above_half_the_cpus(bench, monkeypatch):
    monkeypatch.setattr(bench.os, "cpu_count", lambda: 2)
    assert bench.load_note(_frame(load=0.9)) == ""
    assert "1-minute load average 3.0 to 3.0 on 2 CPUs" in bench.load_note(_frame(load=3.0))


def test_unknown_methods_are_named(bench):
    with pytest.raises(SystemExit, match="unknown \\['Rocket'\\]"):
        bench.settings_from(bench.parse_args(["--methods", "Hydra", "Rocket"]))


def test_bounds_alone_write_each_parts_work_rate_and_time(bench, tmp_path):
    assert bench.main(["--quick", "--bounds", "--methods", "Hydra", "--out",
                       str(tmp_path)]) == 0
    assert not (tmp_path / "throughput.csv").exists()
    frame = pd.read_csv(tmp_path / "throughput_bounds.csv")
    assert list(frame.columns) == bench.BOUND_COLUMNS
    assert set(frame.method) == {"Hydra"} and len(frame) == 4
    timed = frame.dropna(subset=["gop"])
    assert (timed.gop > 0).all() and (timed.rate_gop_s > 0).all() and (frame.ours_s > 0).all()
    np.testing.assert_allclose(timed.minimum_s, timed.gop / timed.rate_gop_s, rtol=1e-4)
    page = (tmp_path / "throughput_bounds.md").read_text()
    assert "float32 matmul 512³ (torch)" in page and "ours / minimum" in page
    assert "G op/s = " in page and "s at least; we take" in page


def test_the_work_counts_follow_their_formulas(bench):
    # Gram 2 n² p, eigendecomposition 9 n³, per penalty 2 n² (targets + 1), 2 p n targets
    assert bench.ridge_gop(2, 3, 2, 1) * 1e9 == pytest.approx(24 + 72 + 2 * 16 + 12)
    # one dilation, 84 kernels of one channel, one bias each, T = 10, 1 statistic
    parameters = (np.ones(84, int), None, np.array([1]), np.array([1]), None)
    assert bench.rocket_gop(parameters, 2, 10, 1) * 1e9 == pytest.approx(
        9 * 2 * 10 + 84 * (4 * 10 + 10))
    assert bench.settings_from(bench.parse_args(["--bounds"])).bounds == "only"
    assert bench.settings_from(bench.parse_args([])).bounds == "with"
