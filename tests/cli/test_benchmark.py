"""``skcontact benchmark``: the thin launcher of the benchmark scripts, end to end on tiny
data (``--quick``), every file written, bad options and a missing checkout refused."""

import csv

import pytest

pytest.importorskip("sktime")
pytest.importorskip("matplotlib")

from skcontact.cli import main


@pytest.mark.slow
@pytest.mark.checkout("benchmarks")
def test_quick_benchmark_writes_every_table_and_figure(tmp_path):
    # the frontier and options parts run end to end in test_bench_frontier / _options
    for part in ("paper", "uea"):
        assert main(["benchmark", "--quick", "--part", part, "--out", str(tmp_path)]) == 0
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
    assert len(err.splitlines()) == 1 and "needs a source checkout" in err
    assert "--benchmarks DIR" in err


@pytest.mark.checkout("benchmarks")
@pytest.mark.parametrize(("part", "script"), [("frontier", "bench_frontier.py"),
                                              ("options", "bench_options.py")])
def test_frontier_and_options_parts_run_their_script_with_the_options(part, script, tmp_path,
                                                                      monkeypatch):
    import subprocess

    commands = []

    class Done:
        returncode = 0

    monkeypatch.setattr(subprocess, "run", lambda command, check: commands.append(command)
                        or Done())
    assert main(["benchmark", "--part", part, "--jobs", "2", "--out", str(tmp_path)]) == 0
    (command,) = commands
    assert command[1].endswith(f"benchmarks/{script}")
    assert command[2:] == ["--out", str(tmp_path), "--threads", "1", "--jobs", "2"]
    commands.clear()
    assert main(["benchmark", "--quick", "--seeds", "2", "--out", str(tmp_path)]) == 0
    assert [c[1].rsplit("/", 1)[-1] for c in commands] == [
        "bench_paper.py", "bench_uea.py", "bench_frontier.py", "bench_options.py"]
    assert [("--seeds" in c, "--jobs" in c, "--quick" in c) for c in commands] == [
        (True, True, True), (True, False, True), (False, True, True), (False, True, True)]


def test_seeds_are_refused_for_parts_that_take_none(capsys):
    assert main(["benchmark", "--part", "frontier", "--seeds", "3"]) == 2
    assert "--seeds applies to the paper and uea parts, not to frontier" in (
        capsys.readouterr().err)
