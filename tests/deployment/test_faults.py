"""Faults: interrupted training and saving, a streaming classifier under injected faults.

* A KeyboardInterrupt during training propagates (skorch alone would swallow it and return
  as if training had finished), after skorch's end-of-training callbacks: the net is left
  usable with the weights reached so far. skorch's EarlyStopping, which stops training by
  raising KeyboardInterrupt itself, still ends training normally.
* In a tuning study an interrupt marks the running trial FAIL and stops the study;
  completed trials are kept and the study resumes.
* Files are written to a temporary file and renamed: an interrupt leaves the old file.
* The streaming classifier reports every injected fault (a short version of
  ``benchmarks/soak_streaming.py``), resynchronises after a repeated or backward time
  stamp, and reports a stuck contact flag.
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
from skorch.callbacks import Callback
from skorch.dataset import ValidSplit

from skcontact import (
    ContactClassifier,
    ContactWindows,
    ConvTranClassifier,
    GRUClassifier,
    LSTMClassifier,
    MajorityVote,
)
from synthetic_contacts import make_contacts

ROOT = Path(__file__).resolve().parents[2]


class InterruptAtEpoch(Callback):
    """Raises KeyboardInterrupt at the end of epoch ``epoch`` (like Ctrl-C there)."""

    def __init__(self, epoch=2):
        self.epoch = epoch

    def on_epoch_end(self, net, **kwargs):
        if len(net.history) == self.epoch:
            raise KeyboardInterrupt


def toy(n=36, channels=3, length=12, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, channels, length)).astype(np.float32)
    y = np.where(X[:, 0].mean(axis=1) > 0, "up", "down")
    return X, y


NETS = {
    "gru": lambda **kw: GRUClassifier(module__hidden_size=4, module__num_layers=1, **kw),
    "lstm": lambda **kw: LSTMClassifier(module__hidden_size=4, module__num_layers=1, **kw),
    "convtran": lambda **kw: ConvTranClassifier(module__emb_size=4, module__dim_ff=8, **kw),
}


@pytest.mark.parametrize("name", sorted(NETS))
def test_interrupted_training_raises_and_leaves_a_usable_net(name):
    X, y = toy()
    net = NETS[name](max_epochs=6, verbose=0, random_state=0,
                     callbacks=[("interrupt", InterruptAtEpoch(2))])
    with pytest.raises(KeyboardInterrupt, match="interrupted after 2 epoch"):
        net.fit(X, y)
    assert net.interrupted_ and len(net.history) == 2
    assert net.predict(X[:4]).shape == (4,)
    np.testing.assert_allclose(net.predict_proba(X).sum(axis=1), 1.0, rtol=1e-5)
    # the next uninterrupted fit clears the mark
    net.set_params(callbacks__interrupt=None, max_epochs=1).fit(X, y)
    assert not net.interrupted_


def test_interrupted_partial_fit_raises_too():
    X, y = toy()
    net = NETS["gru"](max_epochs=3, verbose=0, random_state=0, train_split=None,
                      callbacks=[("interrupt", InterruptAtEpoch(5))]).fit(X, y)
    assert not net.interrupted_
    with pytest.raises(KeyboardInterrupt):
        net.partial_fit(X, y)
    assert net.interrupted_ and len(net.history) == 5


def test_early_stopping_still_ends_training_normally():
    X, y = toy()
    net = NETS["gru"](max_epochs=50, lr=0.0, patience=2, verbose=0, random_state=0)
    net.fit(X, y)  # the validation loss never improves: stops after 3 epochs, no raise
    assert not net.interrupted_ and len(net.history) == 3


def test_interrupted_contact_classifier_is_usable_and_keeps_its_split():
    X, y, groups = make_contacts(n_recordings=6, per_recording=2)
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=8),
        estimator=GRUClassifier(module__hidden_size=4, module__num_layers=1, max_epochs=5,
                                verbose=0, callbacks=[("interrupt", InterruptAtEpoch(2))]),
        vote=MajorityVote(n_predictions=4), validation_fraction=0.3, random_state=0,
    )
    with pytest.raises(KeyboardInterrupt):
        clf.fit(X, y, groups=groups)
    assert clf.estimator_.interrupted_
    assert clf.predict(X).shape == (len(X),)
    # the validation split by recording was a temporary setting of the fitted net
    assert isinstance(clf.estimator_.train_split, ValidSplit)


class InterruptOnFit(Callback):
    """Raises KeyboardInterrupt in the ``at``-th fit of the process (counted on the class:
    the tuning driver clones the networks)."""

    fits = 0

    def __init__(self, at=3):
        self.at = at

    def on_train_begin(self, net, **kwargs):
        type(self).fits += 1

    def on_epoch_end(self, net, **kwargs):
        if type(self).fits == self.at:
            raise KeyboardInterrupt


def test_an_interrupted_trial_fails_the_completed_ones_stay_and_the_study_resumes(tmp_path):
    optuna = pytest.importorskip("optuna")
    from skcontact.tuning import VOTE_SPACE, Run, Scoring, StudyStorage, tune

    X, y, groups = make_contacts(n_recordings=6, per_recording=2)
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=8),
        estimator=GRUClassifier(module__hidden_size=4, module__num_layers=1, max_epochs=2,
                                verbose=0, callbacks=[InterruptOnFit(at=3)]),
        validation_fraction=None,
    )
    run = Run(n_trials=3, random_state=0, progress=False, pruner=optuna.pruners.NopPruner())
    InterruptOnFit.fits = 0
    with pytest.raises(KeyboardInterrupt):  # in the second trial (2 folds per trial)
        tune(clf, X, y, groups, space=VOTE_SPACE, scoring=Scoring(cv=2),
             storage=StudyStorage(storage, study_name="s"), run=run)
    study = optuna.load_study(study_name="s", storage=storage)
    assert [t.state.name for t in study.trials] == ["COMPLETE", "FAIL"]
    completed = study.trials[0].value
    InterruptOnFit.fits = -1000  # no more interrupts: resume
    result = tune(clf, X, y, groups, space=VOTE_SPACE, scoring=Scoring(cv=2),
                  storage=StudyStorage(storage, study_name="s"), run=run, refit=False)
    states = [t.state.name for t in result.study.trials]
    assert states.count("COMPLETE") == 3 and states[:2] == ["COMPLETE", "FAIL"]
    assert result.study.trials[0].value == completed


def test_an_interrupted_contact_set_write_leaves_no_file(tmp_path, monkeypatch):
    from skcontact.datasets import load_panda_contacts, write_contact_set

    contacts = load_panda_contacts("test").subset(slice(0, 3))
    target = write_contact_set(contacts, tmp_path / "c.npz")
    before = target.read_bytes()

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez_compressed", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_contact_set(contacts, target)
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.npz"]


def test_an_interrupted_export_leaves_the_previous_files(tmp_path, monkeypatch):
    pytest.importorskip("optuna")
    import joblib
    from sklearn.dummy import DummyClassifier

    from skcontact.tuning import VOTE_SPACE, Run, Scoring, export_best, tune

    X, y, groups = make_contacts(n_recordings=6, per_recording=2)
    clf = ContactClassifier(windows=ContactWindows(offset_ms=15, step=8),
                            estimator=DummyClassifier(), vote=MajorityVote(n_predictions=4))
    result = tune(clf, X, y, groups, space=VOTE_SPACE, scoring=Scoring(cv=2),
                  run=Run(n_trials=1, random_state=0, progress=False))
    paths = export_best(result, tmp_path)
    before = {name: path.read_bytes() for name, path in paths.items()}

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(joblib, "dump", interrupted)
    with pytest.raises(KeyboardInterrupt):
        export_best(result, tmp_path)
    assert {name: path.read_bytes() for name, path in paths.items()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in paths.values())


# -- streaming ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def stream_classifier():
    X, y, _ = make_contacts(n_recordings=6, per_recording=2)
    return ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=8),
        estimator=GRUClassifier(module__hidden_size=4, module__num_layers=1, max_epochs=2,
                                verbose=0),
        vote=MajorityVote(n_predictions=4), validation_fraction=None, random_state=0,
    ).fit(X, y), X


@pytest.mark.parametrize("policy", ["hold", "skip", "abstain"])
@pytest.mark.parametrize("jump_s", [0.0, -0.01, -10.0])
def test_a_repeated_or_backward_stamp_flags_one_sample_only(stream_classifier, policy, jump_s):
    from skcontact.deployment import StreamingClassifier

    clf, X = stream_classifier
    stream = StreamingClassifier(clf, on_bad_sample=policy)
    t = 0.0
    for i in range(60):
        stream.update(X[0, :, i], False, t)
        t += 0.005
    t += jump_s - 0.005  # a re-sent sample (0), or a clock 10 ms / 10 s back
    for i in range(60, 100):
        stream.update(X[0, :, i], i >= 70, t)
        t += 0.005
    # (formerly, under hold and abstain, every later sample was flagged and held)
    assert stream.status["bad_samples"] == {"shape": 0, "nan": 0, "time": 1, "gap": 0}


def test_a_stuck_contact_flag_is_reported(stream_classifier):
    from skcontact.deployment import StreamingClassifier

    clf, X = stream_classifier
    stream = StreamingClassifier(clf, max_contact_ms=500)
    for t in range(100):
        stream.update(X[0, :, t], t >= 40)
    assert stream.status["stuck_contacts"] == 0 and not stream.status["contact_stuck"]
    for t in range(100):  # 60 + 100 samples = 800 ms with the flag on
        stream.update(X[1, :, t], True)
    assert stream.status["contact_stuck"] and stream.status["stuck_contacts"] == 1
    stream.update(X[1, :, 0], False)
    assert not stream.status["contact_stuck"] and stream.status["stuck_contacts"] == 1
    with pytest.raises(ValueError, match="max_contact_ms must be > 0 or None"):
        StreamingClassifier(clf, max_contact_ms=0)
    assert StreamingClassifier(clf, max_contact_ms=None).status["contact_stuck"] is False


def load_soak_module():
    spec = importlib.util.spec_from_file_location(
        "skcontact_soak", ROOT / "benchmarks" / "soak_streaming.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    sys.path.insert(0, str(ROOT / "benchmarks"))  # the script imports benchmarks/common.py
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return module


@pytest.mark.checkout("benchmarks/soak_streaming.py")
def test_a_short_soak_reports_every_injected_fault_with_flat_memory(stream_classifier):
    soak = load_soak_module()
    clf, _ = stream_classifier
    from skcontact.datasets import load_panda_contacts

    X = load_panda_contacts("test").X[:, :4]  # the classifier's 4 channels
    result = soak.run_soak(clf, X, 30_000, seed=1, report_every=10_000, stuck_every=40)
    assert result.injected["nan"] and result.injected["drop"] and result.injected["duplicate"]
    assert result.injected["stuck"] >= 2
    assert result.reported == soak.expected_counts(result)
    assert result.mismatches == []
    assert result.decisions["checked"] > 50 and result.decisions["no decision"] == 0
    rss = [m[1] for m in result.memory]
    assert rss[-1] - rss[0] < 5_000  # kB
    assert result.memory[-1][3] < 2_000  # Python memory blocks alive vs the start
