"""``skcontact benchmark --quick``: both parts end to end on tiny data, every file written."""

import csv

import pytest

pytest.importorskip("sktime")
pytest.importorskip("matplotlib")

from skcontact.cli import main


def test_quick_benchmark_writes_every_table_and_figure(tmp_path):
    assert main(["benchmark", "--quick", "--out", str(tmp_path)]) == 0
    for name in ("paper.md", "paper_grid.csv", "paper_best_models.csv", "paper_baselines.csv",
                 "paper_per_class.csv", "paper_voting.csv", "paper_preprocessing.png",
                 "paper_voting.png", "paper_confusion.png", "uea.md", "uea.csv"):
        assert (tmp_path / name).stat().st_size > 0, name
    report = (tmp_path / "paper.md").read_text()
    assert "## Best configuration per model" in report and "## Baselines" in report
    with open(tmp_path / "paper_best_models.csv") as f:
        rows = list(csv.DictReader(f))
    assert {row["model"] for row in rows} == {"LSTM", "GRU", "ConvTran"}
    assert all(0.0 <= float(row["accuracy"]) <= 1.0 for row in rows)
    with open(tmp_path / "uea.csv") as f:
        assert {row["dataset"] for row in csv.DictReader(f)} == {"BasicMotions"}


def test_benchmark_rejects_bad_options(capsys):
    assert main(["benchmark", "--quick", "--seeds", "0"]) == 2
    assert "--seeds must be >= 1" in capsys.readouterr().err
