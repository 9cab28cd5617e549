"""``skcontact benchmark``: the thin launcher of the benchmark scripts, end to end on tiny
data (``--quick``), every file written, bad options and a missing checkout refused."""

import csv

import pytest

pytest.importorskip("sktime")
pytest.importorskip("matplotlib")

from skcontact.cli import main


@pytest.mark.slow
def test_quick_benchmark_writes_every_table_and_figure(tmp_path):
    assert main(["benchmark", "--quick", "--out", str(tmp_path)]) == 0
    for name in ("paper.md", "paper_grid.csv", "paper_best_models.csv", "paper_baselines.csv",
                 "paper_per_class.csv", "paper_voting.csv", "paper_comparisons.csv",
                 "paper_preprocessing.png", "paper_voting.png", "paper_confusion.png",
                 "uea.md", "uea.csv"):
        assert (tmp_path / name).stat().st_size > 0, name
    report = (tmp_path / "paper.md").read_text()
    for section in ("## Ranking on the test recordings", "against every other method",
                    "## Best configuration per model", "## Baselines"):
        assert section in report, section
    with open(tmp_path / "paper_best_models.csv") as f:
        rows = list(csv.DictReader(f))
    assert {row["model"] for row in rows} == {"LSTM", "GRU", "ConvTran"}
    assert all(0.0 <= float(row["accuracy"]) <= 1.0 for row in rows)
    assert {row["capped"] for row in rows} <= {"True", "False"}
    with open(tmp_path / "uea.csv") as f:
        assert {row["dataset"] for row in csv.DictReader(f)} == {"BasicMotions"}


def test_benchmark_rejects_bad_options(capsys):
    assert main(["benchmark", "--quick", "--seeds", "0"]) == 2
    assert "--seeds must be >= 1" in capsys.readouterr().err


def test_benchmark_without_a_source_checkout_says_where_to_run_it(tmp_path, capsys):
    assert main(["benchmark", "--quick", "--benchmarks", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "source folder" in err and "--benchmarks" in err
