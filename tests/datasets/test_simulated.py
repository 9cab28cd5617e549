"""Simulated contact sets: the shipped plans are the seeded draws, the cache resumes and
is read back, a diverging recording is named and left out, dask spreads the work."""

import numpy as np
import pytest

from skcontact.cli import main
from skcontact.datasets import CACHE_ENV, load_simulated_contacts, simulated_cache_dir
from skcontact.datasets import simulated as sim_data
from skcontact.simulation import ROBOT_B, Setup, plan_generated
from skcontact.simulation.generated import PLANS, generated_plan


@pytest.fixture(autouse=True)
def private_cache(monkeypatch, tmp_path):
    """No test writes to the user's cache: a call without ``cache=`` uses the test's."""
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "default-cache"))


@pytest.fixture
def one_pass(monkeypatch):
    """Recordings of one pass (one contact): the same code path, a quarter of the time."""
    monkeypatch.setattr(sim_data, "N_PASSES", 1)


def _setups(plan):
    return [Setup(**p["setup"]) for p in plan]


def test_the_shipped_plans_are_the_seeded_draws_of_plan_generated():
    training = generated_plan("training", 15)
    assert training == plan_generated(15, PLANS["training"].seed)
    every_training = _setups(generated_plan("training"))
    robot_b = generated_plan("robot-b", 15)
    assert robot_b == plan_generated(15, PLANS["robot-b"].seed, robot=ROBOT_B,
                                     exclude=every_training)
    assert all(p["robot"] == ROBOT_B.to_dict() for p in robot_b)
    calibration = generated_plan("calibration", 15)
    assert calibration == plan_generated(
        15, PLANS["calibration"].seed,
        exclude=every_training + _setups(generated_plan("robot-b")))
    assert not set(_setups(generated_plan("calibration"))) & set(every_training)
    assert len(generated_plan("training")) == 1360 and generated_plan("training", 7) == \
        generated_plan("training")[:7]


def test_the_new_motions_plan_holds_the_seeded_random_motions():
    from skcontact.simulation import random_motions

    plan = generated_plan("new-motions", 3)
    [first] = random_motions(1, PLANS["new-motions"].seed, prefix="m")
    assert [p["motion"] for p in plan] == [first] * 3
    assert len({p["motion"].name for p in generated_plan("new-motions")}) == 34


@pytest.mark.parametrize(("plan", "n", "message"), [
    ("scaling", 3, "plan must be one of"),
    ("training", 0, "from 1 to 1360"),
    ("calibration", 681, "from 1 to 680"),
    ("training", 2.0, "must be an int"),
])
def test_bad_plans_and_sizes_are_named(plan, n, message, tmp_path):
    with pytest.raises(ValueError, match=message):
        load_simulated_contacts(plan, n, cache=tmp_path)


def test_the_cache_folder_is_the_argument_else_the_variable_else_the_users(monkeypatch,
                                                                           tmp_path):
    import platformdirs

    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "env"))
    assert simulated_cache_dir() == tmp_path / "env"
    assert simulated_cache_dir(tmp_path / "arg") == tmp_path / "arg"
    monkeypatch.delenv(CACHE_ENV)
    assert str(simulated_cache_dir()) == platformdirs.user_cache_dir("skcontact")


def test_load_simulates_what_the_cache_lacks_and_reads_the_rest(one_pass, monkeypatch,
                                                                tmp_path):
    first = load_simulated_contacts("calibration", 2, cache=tmp_path, n_jobs=1,
                                    progress=False)
    plan = generated_plan("calibration", 3)
    assert sorted(set(first.groups.tolist())) == [0, 1]
    labels = first.meta.groupby("recording")["label"].first()
    assert [labels[0], labels[1]] == [plan[0]["label"], plan[1]["label"]]
    folder = tmp_path / "simulated-v3" / "calibration"
    assert sorted(p.name for p in folder.iterdir()) == ["00000.npz", "00001.npz"]

    simulated = []
    real = sim_data.simulate_contacts
    monkeypatch.setattr(sim_data, "simulate_contacts",
                        lambda spec, position: simulated.append(position) or
                        real(spec, position))
    again = load_simulated_contacts("calibration", 3, cache=tmp_path, n_jobs=1,
                                    progress=False)
    assert simulated == [2]  # only the recording the cache lacked
    head = again.subset(np.flatnonzero(again.groups < 2))
    np.testing.assert_array_equal(head.X, first.X)
    assert head.meta.equals(first.meta)
    assert sorted(set(again.groups.tolist())) == [0, 1, 2]


def test_a_diverging_recording_is_named_left_out_and_remembered(monkeypatch, tmp_path,
                                                                one_pass):
    real = sim_data.simulate_contacts
    monkeypatch.setattr(sim_data, "simulate_contacts",
                        lambda spec, position: None if position == 1 else
                        real(spec, position))
    label = generated_plan("training", 2)[1]["label"]
    with pytest.warns(UserWarning, match=rf"'training' recording 1 \(a2, {label}\) diverged"):
        data = load_simulated_contacts("training", 3, cache=tmp_path, n_jobs=1,
                                       progress=False)
    assert sorted(set(data.groups.tolist())) == [0, 2]
    monkeypatch.setattr(sim_data, "simulate_contacts", None)  # nothing is simulated again
    with pytest.warns(UserWarning, match="recording 1 .* diverged"):
        again = load_simulated_contacts("training", 3, cache=tmp_path, progress=False)
    np.testing.assert_array_equal(again.X, data.X)


def test_two_loaders_filling_one_cache_at_once_agree(one_pass, tmp_path):
    """Two threads stand in for two processes: each writes its own temporary files and
    renames them, so no file is half written and both read the same contacts."""
    from concurrent.futures import ThreadPoolExecutor

    def fill(_):
        return load_simulated_contacts("calibration", 2, cache=tmp_path, n_jobs=1,
                                       progress=False)

    with ThreadPoolExecutor(2) as pool:
        first, second = pool.map(fill, range(2))
    np.testing.assert_array_equal(first.X, second.X)
    folder = tmp_path / "simulated-v3" / "calibration"
    assert sorted(p.name for p in folder.iterdir()) == ["00000.npz", "00001.npz"]


def test_the_simulate_command_fills_the_cache(one_pass, tmp_path, capsys):
    argv = ["simulate", "--plan", "robot-b", "--recordings", "1", "--cache", str(tmp_path),
            "--jobs", "1"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert "'robot-b': 1 contacts of 1 of its first 1 recordings" in captured.out
    assert "simulating 1 'robot-b' recordings: 100%" in captured.err  # the progress bar
    assert (tmp_path / "simulated-v3" / "robot-b" / "00000.npz").is_file()
    assert main(["simulate", "--plan", "robot-b", "--recordings", "0", "--cache",
                 str(tmp_path)]) == 2
    assert "n_recordings must be an int from 1 to 300" in capsys.readouterr().err


def test_dask_workers_simulate_the_same_recordings_as_a_local_run(one_pass, tmp_path):
    distributed = pytest.importorskip("distributed")
    from joblib import parallel_config

    local = load_simulated_contacts("calibration", 4, cache=tmp_path / "local", n_jobs=1,
                                    progress=False)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client, \
            distributed.get_task_stream(client) as tasks, parallel_config(backend="dask"):
        spread = load_simulated_contacts("calibration", 4, cache=tmp_path / "dask",
                                         progress=False)
    assert len({task["worker"] for task in tasks.data}) >= 2
    np.testing.assert_array_equal(spread.X, local.X)
    assert spread.meta.equals(local.meta)


def _stand_ins(monkeypatch):
    """load_simulated_contacts answering with recordings of the built-in test split, and
    the calls it got."""
    from skcontact.datasets import load_panda_contacts

    test, calls = load_panda_contacts("test"), []

    def fake(plan, n, **options):
        calls.append((plan, n))
        return test.subset(np.flatnonzero(test.groups < n))

    monkeypatch.setattr(sim_data, "load_simulated_contacts", fake)
    monkeypatch.setattr("skcontact.datasets.load_simulated_contacts", fake)
    return test, calls


def test_the_fit_set_joins_simulated_training_to_the_split_and_calibration_is_apart(
        monkeypatch):
    from skcontact.datasets import load_panda_contacts, simulated_fit_and_calibration

    test, calls = _stand_ins(monkeypatch)
    fit_set, calibration = simulated_fit_and_calibration(3, 5, progress=False)
    assert calls == [("training", 3), ("calibration", 5)]
    train = load_panda_contacts("train")
    n_train = len(np.unique(train.groups))
    assert len(np.unique(fit_set.groups)) == n_train + 3
    np.testing.assert_array_equal(fit_set.X[:len(train)], train.X)
    np.testing.assert_array_equal(fit_set.X[len(train):], test.X[test.groups < 3])
    assert sorted(np.unique(calibration.groups).tolist()) == [0, 1, 2, 3, 4]


def test_guarantee_simulated_fits_and_calibrates_on_the_two_plans(monkeypatch, capsys):
    _, calls = _stand_ins(monkeypatch)
    assert main(["guarantee", "--simulated", "40", "--quick", "--recall", "0.8",
                 "--confidence", "0.8"]) == 0
    out = capsys.readouterr().out
    assert calls == [("training", 40), ("calibration", 40)]
    assert "calibrated on the simulated 'calibration' recordings: 13 recordings" in out
    assert "fitted on" in out and "training contacts (built-in and simulated)" in out


def test_demo_simulated_reports_the_scores_with_and_without(monkeypatch, capsys, tmp_path):
    _, calls = _stand_ins(monkeypatch)
    assert main(["demo", "--quick", "--no-paper", "--simulated", "12", "--out",
                 str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert calls == [("training", 12)]
    assert "plus 9 simulated 'training' recordings" in out  # --quick: 3 of each class
    assert "test accuracy without the simulated recordings" in out and ", with them " in out
    assert (tmp_path / "recommended-100ms-simulated9.skc").is_file()
