"""Tuning studies in real storages: SIGKILL and resume, shared studies, PostgreSQL."""

import os
import signal
import subprocess
import sys
import time
import uuid
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

optuna = pytest.importorskip("optuna")

from optuna.distributions import FloatDistribution  # noqa: E402

from skcontact.tuning import Run, Scoring, StudyStorage, tune  # noqa: E402
from synthetic_contacts import make_contacts  # noqa: E402
from tiny_models import fixed_pipeline  # noqa: E402

optuna.logging.set_verbosity(optuna.logging.WARNING)

TESTS = Path(__file__).resolve().parents[1]
POSTGRES_URL = os.environ.get("SKCONTACT_TEST_POSTGRES_URL")
SPACE = {"estimator__lr": FloatDistribution(1e-3, 1e-1, log=True)}
#: No pruning here: a per-epoch report costs a storage write (~15 ms on SQLite), more than
#: an epoch of these tiny nets.
NOP = optuna.pruners.NopPruner()

#: A worker process: tune(storage, n_trials) on tiny synthetic contacts (trials of ~1–2 s).
WORKER = """
import sys
import torch
from optuna.distributions import FloatDistribution
from optuna.pruners import NopPruner
from skcontact.tuning import Run, Scoring, StudyStorage, tune
from synthetic_contacts import make_contacts
from tiny_models import fixed_pipeline

if __name__ == "__main__":
    torch.set_num_threads(1)
    storage, n_trials, epochs = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    X, y, groups = make_contacts(n_recordings=12, per_recording=3, n_channels=3)
    space = {"estimator__lr": FloatDistribution(1e-3, 1e-1, log=True)}
    tune(fixed_pipeline(max_epochs=epochs), X, y, groups, space=space, scoring=Scoring(cv=2),
         storage=StudyStorage(storage, study_name="killed", heartbeat_interval=1,
                              grace_period=2),
         run=Run(n_trials=n_trials, random_state=0, pruner=NopPruner(), progress=False),
         refit=False)
"""


def states(study):
    return [trial.state.name for trial in study.get_trials()]


def start_worker(script, storage, n_trials, epochs):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(TESTS), os.environ.get(
        "PYTHONPATH", "")])}
    return subprocess.Popen([sys.executable, str(script), storage, str(n_trials), str(epochs)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_sigkill_mid_trial_loses_no_completed_trial_and_the_study_resumes(tmp_path):
    script = tmp_path / "worker.py"
    script.write_text(WORKER)
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    worker = start_worker(script, storage, 3, 40)
    deadline = time.monotonic() + 120
    study = None
    while time.monotonic() < deadline and worker.poll() is None:
        time.sleep(0.2)
        try:
            study = optuna.load_study(study_name="killed", storage=storage)
        except KeyError:  # not created yet
            continue
        now = states(study)
        if now.count("COMPLETE") >= 1 and now[-1] == "RUNNING":
            worker.send_signal(signal.SIGKILL)
            break
    worker.wait(timeout=30)
    assert worker.returncode == -signal.SIGKILL, worker.stderr.read()[-2000:]
    before = study.get_trials()
    killed = before[-1].number
    assert before[-1].state.name == "RUNNING"  # nobody cleaned up after SIGKILL
    done = {t.number: t.value for t in before if t.state.name == "COMPLETE"}

    restart = start_worker(script, storage, 3, 40)
    _, err = restart.communicate(timeout=180)
    assert restart.returncode == 0, err[-3000:]
    after = optuna.load_study(study_name="killed", storage=storage).get_trials()
    assert {t.number: t.value for t in after if t.number in done} == done  # kept as they were
    assert after[killed].state.name == "FAIL"  # the interrupted trial, marked failed
    finished = [t for t in after if t.state.name in ("COMPLETE", "PRUNED")]
    assert len(finished) == 3 and len(after) == 4


def test_three_worker_processes_share_one_study(tmp_path):
    """Each worker stops once the study holds the trials asked for (Optuna's
    MaxTrialsCallback): the study ends with them, plus at most one per other worker."""
    X, y, groups = make_contacts(n_recordings=12, per_recording=3, n_channels=3)
    storage = f"sqlite:///{tmp_path / 'shared.db'}"
    result = tune(fixed_pipeline(max_epochs=10), X, y, groups, space=SPACE,
                  scoring=Scoring(cv=2), storage=StudyStorage(storage, study_name="shared"),
                  run=Run(n_trials=6, n_workers=3, random_state=0, pruner=NOP,
                          progress=False), refit=False)
    trials = result.study.get_trials()
    workers = {t.user_attrs["worker"] for t in trials}
    assert 6 <= len(trials) <= 6 + 2, states(result.study)
    assert all(t.state.name in ("COMPLETE", "PRUNED") for t in trials)
    assert len({t.params["estimator__lr"] for t in trials}) == len(trials)  # distinct samplers
    assert len(workers) >= 2, workers


@pytest.mark.skipif(POSTGRES_URL is None, reason="SKCONTACT_TEST_POSTGRES_URL is not set "
                    "(.ci/run starts a PostgreSQL server and sets it)")
def test_postgresql_study_shared_by_two_workers_then_resumed():
    pytest.importorskip("psycopg2", reason="the postgres extra (psycopg2-binary) is missing")
    X, y, groups = make_contacts(n_recordings=12, per_recording=3, n_channels=3)
    name = f"skcontact-test-{uuid.uuid4().hex[:12]}"
    settings = dict(space=SPACE, scoring=Scoring(cv=2), refit=False,
                    storage=StudyStorage(POSTGRES_URL, study_name=name))
    run = Run(random_state=0, pruner=NOP, progress=False)
    try:
        shared = tune(fixed_pipeline(max_epochs=10), X, y, groups,
                      run=replace(run, n_trials=4, n_workers=2), **settings)
        shared_trials = len(shared.study.get_trials())
        assert 4 <= shared_trials <= 4 + 1
        resumed = tune(fixed_pipeline(max_epochs=10), X, y, groups,
                       run=replace(run, n_trials=shared_trials + 1), **settings)
        trials = resumed.study.get_trials()
        assert len(trials) == shared_trials + 1  # one worker: exactly the missing trial
        assert all(t.state.name in ("COMPLETE", "PRUNED") for t in trials)
        assert np.isfinite(resumed.study.best_value)
    finally:
        optuna.delete_study(study_name=name, storage=POSTGRES_URL)
