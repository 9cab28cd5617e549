"""benchmarks/common.py, the one module the benchmark scripts share, and the scripts that
split one experiment each out of the generalisation and safety benchmarks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from script_helpers import loaded_script

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
#: One script per experiment (each used to be a --step or an option of another script).
SPLIT_SCRIPTS = ("bench_generalisation", "bench_scaling", "bench_motion_volume",
                 "bench_motion_variety", "bench_shift_options", "bench_own_robot",
                 "bench_safety", "bench_safety_generated", "bench_safety_trained")

pytestmark = pytest.mark.checkout("benchmarks")


@pytest.fixture(scope="module")
def common():
    with loaded_script(BENCHMARKS / "common.py", "common") as module:
        yield module


@pytest.mark.parametrize("name", SPLIT_SCRIPTS)
def test_each_experiment_script_answers_help_and_names_its_results(name, capsys):
    with loaded_script(BENCHMARKS / f"{name}.py", name) as script, \
            pytest.raises(SystemExit) as exit_info:
        script.main(["--help"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.startswith("usage:")
    assert "Writes ``" in script.__doc__ and f"python benchmarks/{name}.py" in script.__doc__


def test_the_cache_computes_rows_once_and_collects_them_by_prefix(common, tmp_path):
    cache = common.ExperimentCache("probe")
    cache.rows_folder = tmp_path / "rows"
    row = dict(zip(common.ROW_COLUMNS, ["p", "m", "f", 50, 10, 0.5, 0.4, 0.6, 20],
                   strict=True))
    calls = []

    def compute():
        calls.append(1)
        return [row]

    first = cache.rows("lomo_Hydra", compute)
    again = cache.rows("lomo_Hydra", compute)
    cache.rows("lomo_MultiRocket", lambda: [{**row, "method": "n"}])
    assert calls == [1] and again.equals(first)
    assert sorted(cache.collect("lomo_").method) == ["m", "n"]
    assert len(cache.collect("scaling")) == 0
    assert list(cache.collect("scaling").columns) == common.ROW_COLUMNS


def test_window_methods_name_their_options_and_decide_at_the_asked_time(common):
    name, family, clf = common.window_pipeline("Hydra", 100)
    assert (name, family) == ("Hydra, whole prefix", "baseline")
    assert clf.decision_latency_ms() == 100
    name, family, centred = common.window_pipeline("Hydra centred", 50)
    assert name == "Hydra, whole prefix, pre-onset mean removed" and family == "baseline"
    assert centred.steps[-1][1].decision_latency_ms() == 50
    assert common.window_pipeline("Hydra tau_J only", 50)[0].endswith("joint torques only")
    assert common.window_pipeline("recommended", 100)[1] == "skcontact"


def test_pre_onset_centring_reads_only_the_samples_before_the_onset(common):
    X = np.random.default_rng(0).normal(size=(4, 3, 100)) + 5
    centred = common.pre_onset_centred(X)
    assert np.allclose(centred[:, :, :common.BEFORE].mean(axis=2), 0, atol=1e-5)
    changed = X.copy()
    changed[:, :, common.BEFORE:] += 100  # after the onset: the offset removed stays
    assert np.allclose(common.pre_onset_centred(changed) - centred,
                       np.where(np.arange(100) >= common.BEFORE, 100, 0), atol=1e-3)


def test_the_repeated_calibration_check_finds_no_miss_with_a_perfect_score(common):
    """300 one-class recordings of 3 contacts, P(human) 1 on the human ones only: no draw
    misses its target or raises a false alarm; 0.98 needs more recordings than a draw's
    67 human ones, so every draw refuses it and says so."""
    y = np.repeat(np.array(["human", "hard", "soft"] * 100), 3)
    groups = np.repeat(np.arange(300), 3)
    perfect = common.HumanScores((y == "human").astype(float), y, np.zeros((900, 3)),
                                 np.array(["hard", "human", "soft"]))
    rows = common.draws_check(100, "perfect", perfect, y, groups, common.SafetySettings(draws=5))
    assert [r["recall"] for r in rows] == list(common.RECALLS)
    assert all(r["held_out_human_recordings"] == 33 for r in rows)
    for r in rows[:2]:
        assert (r["refused"], r["below_target"], r["median_recall"],
                r["median_false_alarms"]) == (0, 0, 1, 0)
    assert rows[2]["refused"] == 5 and np.isnan(rows[2]["below_target"])


def test_the_generated_calibration_names_the_choice_as_the_safety_benchmark_did():
    from skcontact.presets import builtin_recommendations

    rows = builtin_recommendations()
    with loaded_script(BENCHMARKS / "bench_safety_generated.py", "bench_safety_generated") as s:
        names = {d: s.candidate_name(rows.row(d, "human_recall"), rows.row(d, "accuracy"))
                 for d in (25, 100)}
    assert names == {25: "Hydra prefix, graded, seed ensemble", 100: "graded"}
