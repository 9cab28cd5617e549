"""``benchmarks/frontier_anchors.py --quick`` end to end, in the package's own environment
(without aeon: its anchors are skipped with a note), and the script's time conversions."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from script_helpers import loaded_script

pytestmark = pytest.mark.checkout("benchmarks")

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "frontier_anchors.py"
COLUMNS = ["method", "family", "decision_ms", "accuracy", "ci_low", "ci_high", "n_contacts"]
EARLY_COLUMNS = ["method", "family", "accuracy", "mean_decision_ms", "median_decision_ms",
                 "harmonic_mean", "n_contacts"]

pytest.importorskip("sktime")


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("anchors")
    result = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--out", str(out)],
        capture_output=True, text=True, timeout=600, cwd=SCRIPT.parents[1],
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return out, result.stdout


@pytest.mark.slow
def test_quick_run_writes_the_frontier_table(quick_run):
    out, _ = quick_run
    frame = pd.read_csv(out / "frontier_anchors.csv")
    assert list(frame.columns[: len(COLUMNS)]) == COLUMNS
    recall = list(frame.columns[len(COLUMNS):])
    assert recall[0] == "recall_human" and all(c.startswith("recall_") for c in recall)
    assert set(frame["family"]) == {"baseline"}
    assert sorted(frame["decision_ms"].unique()) == [50.0, 150.0]
    assert {"class-prior floor", "MiniRocket", "summary forest"} <= set(frame["method"])
    accuracy = frame["accuracy"].to_numpy(dtype=float)
    assert np.all(np.isnan(accuracy) | ((accuracy >= 0) & (accuracy <= 1)))
    finite = frame.dropna(subset=["accuracy"])
    assert np.all((finite.ci_low <= finite.accuracy) & (finite.accuracy <= finite.ci_high))
    with np.load(out / "frontier_anchors_predictions.npz", allow_pickle=False) as saved:
        keys = sorted(saved.files)
        lengths = {len(saved[key]) for key in keys}
    expected = [f"{m}@{d:g}" for m, d in zip(frame.method, frame.decision_ms, strict=True)]
    assert keys == sorted(expected)
    assert lengths == set(frame["n_contacts"])


@pytest.mark.slow
def test_the_floor_is_the_share_of_the_training_majority(quick_run):
    from skcontact.datasets import load_panda_contacts

    out, _ = quick_run
    train = load_panda_contacts("train").sample_recordings(3, random_state=0)
    bench = load_panda_contacts("benchmark").sample_recordings(3, random_state=0)
    classes, counts = np.unique(train.y.astype(str), return_counts=True)
    majority = classes[np.argmax(counts)]  # DummyClassifier's prior: the first of the ties
    share = float(np.mean(bench.y.astype(str) == majority))
    frame = pd.read_csv(out / "frontier_anchors.csv")
    floor = frame[frame["method"] == "class-prior floor"]
    assert len(floor) == 2
    np.testing.assert_allclose(floor["accuracy"], share)
    assert (floor["n_contacts"] == len(bench)).all()


@pytest.mark.slow
def test_quick_run_writes_the_early_table_and_the_page(quick_run):
    out, stdout = quick_run
    early = pd.read_csv(out / "early_anchors.csv")
    assert list(early.columns) == EARLY_COLUMNS
    if importlib.util.find_spec("aeon") is None:
        assert len(early) == 0 and "aeon is not installed" in stdout
    else:
        assert ((early.accuracy >= 0) & (early.accuracy <= 1)).all()
        assert ((early.mean_decision_ms >= 25) & (early.mean_decision_ms <= 300)).all()
    page = (out / "frontier_anchors.md").read_text()
    assert page.startswith("# The anchors of the accuracy–latency frontier")
    assert "## Accuracy by decision time" in page and "sktime" in page


def test_decision_times_and_prefix_lengths_convert_both_ways():
    with loaded_script(SCRIPT, "frontier_anchors") as module:
        lengths = [module.prefix_length(d) for d in module.EARLY_POINTS_MS]
        assert lengths == list(range(45, 101, 5))
        np.testing.assert_array_equal(module.decision_ms_of(lengths), module.EARLY_POINTS_MS)
        with pytest.raises(SystemExit):
            module.parse_args(["--decision-ms", "12"])  # not on the 5 ms grid
