"""StreamingClassifier: offline = online, early rules online, bad samples, flat memory."""

import copy
import tracemalloc

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

import skcontact
from datasets_helpers import DT, press
from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
from skcontact.datasets import Recording, extract_contacts
from skcontact.deployment import Decision, StreamingClassifier, make_backend
from synthetic_contacts import make_contacts

RULES = [
    {},
    {"early_stop": True},
    {"kind": "soft", "early_stop": True},
    {"confidence": 0.6, "min_predictions": 2},
    {"kind": "soft", "priority_class": "human", "priority_threshold": 0.4},
]


@pytest.fixture(scope="module")
def data():
    X, y, groups = make_contacts(n_recordings=9, n_channels=21)
    return X, y, groups


@pytest.fixture(scope="module")
def fitted(data):
    X, y, groups = data
    return ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4),
        estimator=GRUClassifier(module__hidden_size=8, module__num_layers=1, max_epochs=8,
                                verbose=0),
        random_state=0,
    ).fit(X, y, groups=groups)


def with_vote(clf, **params):
    clf = copy.deepcopy(clf)
    clf.vote_.set_params(**params)
    return clf


class Recorder:
    """A backend that remembers the windows it saw and the probabilities it gave."""

    def __init__(self, backend):
        self.backend, self.windows, self.proba = backend, [], []

    def __call__(self, x):
        proba = self.backend(x)
        self.windows.append(x.copy())
        self.proba.append(proba.copy())
        return proba


def contact_recording(X, *, seed=0, gap=250, label="human"):
    """A recording made of the segments of X (flag on from index 40 for 35 samples),
    separated by ``gap`` samples of noise; returns the recording and its onsets."""
    rng = np.random.default_rng(seed)
    pieces, rows, onsets, t = [], [], [], 0
    for segment in X:
        pieces.append(rng.normal(scale=0.3, size=(gap, 21)))
        t += gap
        pieces.append(segment.T.astype(np.float64))
        onsets.append(t + 40)
        rows.append(press((t + 40) * DT - 0.004, 0.17))
        t += segment.shape[1]
    pieces.append(rng.normal(scale=0.3, size=(gap, 21)))
    signals = np.concatenate(pieces)
    n = len(signals)
    zero = np.zeros((n, 7))
    rec = Recording(
        time=np.arange(n) * DT, tau_J=signals[:, :7], tau_J_d=zero, q=-signals[:, 7:14],
        q_d=zero, dq=zero, dq_d=signals[:, 14:], tau_ext=zero,
        sensor_time=np.concatenate(rows), label=label,
    )  # fmt: skip
    return rec, np.array(onsets)


# -- offline = online ---------------------------------------------------------------------
@pytest.mark.parametrize("rules", RULES, ids=lambda r: "-".join(f"{k}={v}" for k, v in r.items())
                         or "full")
def test_replaying_contacts_gives_the_offline_decisions(fitted, data, rules):
    X = data[0]
    clf = with_vote(fitted, **rules)
    labels, n_used, latency = clf.predict_with_latency(X)
    recorder = Recorder(make_backend("torch", clf))
    stream = StreamingClassifier(clf, backend=recorder)
    recorder.windows.clear()
    recorder.proba.clear()
    decisions = stream.replay_contacts(X)
    assert [d.label for d in decisions] == labels.tolist()
    assert [d.n_predictions for d in decisions] == n_used.tolist()
    online = np.array([d.latency_ms - d.compute_ms for d in decisions])
    assert np.allclose(online, latency, atol=1e-9)
    # the very windows offline voting reads, bit for bit, and the same probabilities
    offline_windows = clf.decision_windows(X)
    offline_proba = clf.predict_proba_windows(X)
    seen = iter(zip(recorder.windows, recorder.proba, strict=True))
    for contact, decision in enumerate(decisions):
        for k in range(decision.n_predictions):
            window, proba = next(seen)
            assert np.array_equal(window[0], offline_windows[contact, k])
            assert np.abs(proba[0] - offline_proba[contact, k]).max() <= 1e-5
    if rules.get("early_stop") and len(rules) == 1:
        assert np.mean(n_used) < 15  # it does stop early on these contacts


def test_replaying_a_recording_gives_the_decisions_on_extracted_contacts(fitted, data):
    X = data[0][:9]
    rec, onsets = contact_recording(X)
    contacts = extract_contacts([rec], max_contacts=None)
    assert contacts.meta.onset_index.tolist() == onsets.tolist()
    assert np.array_equal(contacts.X, X)  # same segments as the arrays it was built from
    clf = with_vote(fitted, early_stop=True)
    labels, n_used, _ = clf.predict_with_latency(contacts.X)
    decisions = StreamingClassifier(clf).replay(rec)
    assert [d.onset_sample for d in decisions] == onsets.tolist()
    assert [d.label for d in decisions] == labels.tolist()
    assert [d.n_predictions for d in decisions] == n_used.tolist()
    assert all(d.flags == () for d in decisions)


def test_replaying_a_simulated_recording(fitted):
    simulation = pytest.importorskip("skcontact.simulation")
    rec = simulation.simulate_recording("a4", "s1", "aluminium", random_state=0, n_passes=2)
    contacts = extract_contacts([rec])
    assert len(contacts) == 2
    for rules in ({}, {"early_stop": True}, {"confidence": 0.7}):
        clf = with_vote(fitted, **rules)
        labels, n_used, _ = clf.predict_with_latency(contacts.X)
        decisions = StreamingClassifier(clf).replay(rec)
        by_onset = {d.onset_sample: d for d in decisions}
        for onset, label, used in zip(contacts.meta.onset_index, labels, n_used, strict=True):
            assert by_onset[onset].label == label
            assert by_onset[onset].n_predictions == used


def builtin_split(split):
    try:
        from skcontact.datasets import load_panda_contacts

        return load_panda_contacts(split)
    except (ImportError, FileNotFoundError) as error:
        pytest.skip(f"no built-in data set: {error}")


@pytest.fixture(scope="module")
def builtin_fitted():
    """A small GRU pipeline fitted on 10 built-in training recordings."""
    train = builtin_split("train")
    train = train.subset(np.isin(train.groups, np.unique(train.groups)[::8]))
    return ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4),
        estimator=GRUClassifier(module__hidden_size=8, module__num_layers=1, max_epochs=8,
                                verbose=0),
        random_state=0,
    ).fit(train.X, train.y, groups=train.groups)


# every rule on its own is checked on the synthetic contacts above; here the full vote and
# all rules at once (each of them decides some contacts)
@pytest.mark.parametrize("rules", [{}, {"early_stop": True, "confidence": 0.8,
                                        "min_predictions": 2, "priority_class": "human",
                                        "priority_threshold": 0.5}],
                         ids=["full", "all_rules"])
def test_offline_equals_online_on_the_builtin_test_split(builtin_fitted, rules):
    test = builtin_split("test")
    clf = with_vote(builtin_fitted, **rules)
    labels, n_used, latency = clf.predict_with_latency(test.X)
    decisions = StreamingClassifier(clf).replay_contacts(test.X)
    assert len(decisions) == len(test) == 120  # every contact of the built-in test split
    assert [d.label for d in decisions] == labels.tolist()
    assert [d.n_predictions for d in decisions] == n_used.tolist()
    assert np.allclose([d.latency_ms - d.compute_ms for d in decisions], latency)


def test_raw_signals_give_the_same_channels_and_decisions(fitted, data):
    rec, _ = contact_recording(data[0][:3])
    stream = StreamingClassifier(fitted)
    expected = stream.replay(rec)
    stream.reset()
    decisions = []
    for i in range(rec.n_samples):
        raw = {name: getattr(rec, name)[i] for name in ("tau_J", "q", "q_d", "dq", "dq_d")}
        decision = stream.update(raw, rec.contact[i], rec.time[i])
        if decision is not None:
            decisions.append(decision)
    assert [(d.label, d.onset_sample, d.n_predictions) for d in decisions] == [
        (d.label, d.onset_sample, d.n_predictions) for d in expected]
    assert all(np.array_equal(a.proba, b.proba) for a, b in zip(decisions, expected,
                                                                 strict=True))


def test_other_backends_give_the_same_decisions(fitted, data):
    X = data[0][:9]
    expected = [d.label for d in StreamingClassifier(fitted).replay_contacts(X)]
    backends = ["torchscript", "estimator"]
    try:
        from skcontact.deployment import OnnxRuntimeBackend

        backends.append(OnnxRuntimeBackend(fitted, dynamo=False))
    except ImportError:
        pass
    for backend in backends:
        stream = StreamingClassifier(fitted, backend=backend)
        assert [d.label for d in stream.replay_contacts(X)] == expected


# -- the loop -----------------------------------------------------------------------------
def feed(stream, segment, onset=40, *, times=None, until=None, contact_until=None):
    """Feed a (C, T) segment; return the decisions and the samples at which they came."""
    out = []
    for t in range(segment.shape[1] if until is None else until):
        flag = t >= onset and (contact_until is None or t < contact_until)
        decision = stream.update(segment[:, t], flag, None if times is None else times[t])
        if decision is not None:
            out.append((t, decision))
    return out


def test_decision_timing_and_rearming(fitted, data):
    X = data[0]
    stream = StreamingClassifier(fitted)
    # windows end at onset + 3 + 3k (exclusive): the 15th is complete at sample 40 + 45 - 1
    [(t, decision)] = feed(stream, X[0])
    assert t == 84 and decision.n_predictions == 15 and decision.onset_sample == 40
    assert decision.decided_sample == 84 and isinstance(decision, Decision)
    assert decision.latency_ms == pytest.approx(225 + decision.compute_ms)
    assert np.isclose(decision.proba.sum(), 1.0) and stream.status["state"] == "decided"
    # the flag stays on: no second decision; it drops and comes back: a new contact
    assert feed(stream, X[1], onset=0, until=30) == []
    stream.update(X[1][:, 0], False)
    assert stream.status["state"] == "waiting"
    [(t, _)] = feed(stream, X[1], onset=0)
    assert t == 44


def test_a_contact_is_finished_when_the_flag_drops_early(fitted, data):
    X = data[0]
    stream = StreamingClassifier(fitted)
    [(t, decision)] = feed(stream, X[0], contact_until=45)
    assert t == 84 and decision.label == fitted.predict(X[:1])[0]


def test_not_enough_history_abstains(fitted, data):
    stream = StreamingClassifier(fitted)
    [(t, decision)] = feed(stream, data[0][0], onset=10)
    assert decision.abstained and decision.reason == "history" and t == 12
    assert decision.label is None and decision.proba is None


def test_negative_and_zero_offsets_predict_on_the_history(data):
    X, y, _ = data
    for offset_ms in (0, -20):
        clf = ContactClassifier(
            windows=ContactWindows(length=30, offset_ms=offset_ms, step=4),
            estimator=GRUClassifier(module__hidden_size=4, module__num_layers=1,
                                    max_epochs=1, verbose=0),
            vote=MajorityVote(n_predictions=6), validation_fraction=None, random_state=0,
        ).fit(X, y)
        decisions = StreamingClassifier(clf).replay_contacts(X[:6])
        labels, _, latency = clf.predict_with_latency(X[:6])
        assert [d.label for d in decisions] == labels.tolist()
        # the onset sample must arrive before a window ending at or before it is used
        expected = np.maximum(latency, 5.0)
        assert np.allclose([d.latency_ms - d.compute_ms for d in decisions], expected)


@pytest.mark.parametrize(
    ("policy", "abstains", "sample_of_decision"),
    [("skip", False, 85), ("hold", False, 84), ("abstain", True, 51)],
)
def test_bad_samples_follow_the_policy(fitted, data, policy, abstains, sample_of_decision):
    segment = data[0][0].copy()
    segment[:, 50] = np.nan
    stream = StreamingClassifier(fitted, on_bad_sample=policy)
    [(t, decision)] = feed(stream, segment)
    assert t == sample_of_decision
    assert decision.abstained is abstains
    assert "nan" in decision.flags and stream.status["bad_samples"]["nan"] == 1


def test_wrong_shapes_and_times_never_raise(fitted, data):
    segment = data[0][0]
    stream = StreamingClassifier(fitted, on_bad_sample="hold")
    times = np.arange(segment.shape[1]) * DT
    out = []
    for t in range(segment.shape[1]):
        sample, stamp = segment[:, t], times[t]
        if t == 45:
            sample = sample[:20]
        if t == 46:
            sample = "garbage"
        if t == 47:
            stamp = times[t - 2]  # goes back in time
        if t == 48:
            sample = {"tau_J": [0.0] * 7}  # raw sample missing signals
        if t == 49:
            stamp = float("nan")
        decision = stream.update(sample, t >= 40, stamp)
        if decision is not None:
            out.append(decision)
    [decision] = out
    assert set(decision.flags) == {"shape", "time"}
    # bad stamps take their slot on the grid: no gap is seen after them
    assert stream.status["bad_samples"] == {"shape": 3, "nan": 0, "time": 2, "gap": 0}


@pytest.mark.parametrize(("policy", "sample_of_decision"),
                         [("skip", 84), ("hold", 74), ("abstain", 44)])
def test_gaps_are_filled_or_ignored(fitted, data, policy, sample_of_decision):
    segment = data[0][0]
    times = np.arange(segment.shape[1]) * DT
    times[44:] += 10 * DT  # ten samples missing before sample 44
    stream = StreamingClassifier(fitted, on_bad_sample=policy)
    [(t, decision)] = feed(stream, segment, times=times)
    assert t == sample_of_decision and "gap" in decision.flags
    assert decision.abstained is (policy == "abstain")
    assert stream.status["bad_samples"]["gap"] == 1


def test_per_sample_updates_do_not_allocate(fitted, data):
    stream = StreamingClassifier(fitted, backend="torch")
    segment = data[0][0].astype(np.float64)
    samples = [np.ascontiguousarray(segment[:, t]) for t in range(segment.shape[1])]
    for sample in samples:
        stream.update(sample, False)
    tracemalloc.start()
    try:
        peaks = []
        start = tracemalloc.get_traced_memory()[0]
        for i in range(2000):
            before = tracemalloc.get_traced_memory()[0]
            tracemalloc.reset_peak()
            stream.update(samples[i % len(samples)], False, i * DT)
            peaks.append(tracemalloc.get_traced_memory()[1] - before)
        for _ in range(20):  # contacts too: memory stays flat
            for t, sample in enumerate(samples):
                stream.update(sample, 40 <= t < 90)
        grown = tracemalloc.get_traced_memory()[0] - start
    finally:
        tracemalloc.stop()
    # Python scalars only (about 230 bytes); one more 21-channel array would add >= 280 to
    # every update. tracemalloc also sees the process's other threads (pytest-xdist's
    # channel), which allocate now and then: a single update of 2,028 bytes was seen under
    # load. So: no more than 5 of the 2,000 updates above the bound.
    assert sum(peak >= 400 for peak in peaks) <= 5, sorted(peaks)[-10:]
    assert np.median(peaks) < 400
    assert grown < 50_000


def test_parameters_are_checked(fitted):
    with pytest.raises(NotFittedError):
        StreamingClassifier(ContactClassifier())
    with pytest.raises(ValueError, match="on_bad_sample must be one of"):
        StreamingClassifier(fitted, on_bad_sample="ignore")
    with pytest.raises(ValueError, match="backend must be one of"):
        StreamingClassifier(fitted, backend="jax")
    with pytest.raises(ValueError, match="features must be a non-empty sequence"):
        StreamingClassifier(fitted, features=("force",))
    with pytest.raises(ValueError, match="time_tolerance must be in"):
        StreamingClassifier(fitted, time_tolerance=1.5)
    with pytest.raises(ValueError, match="n_threads must be >= 1"):
        StreamingClassifier(fitted, n_threads=0)
    stream = StreamingClassifier(fitted, features=("tau_J",))
    with pytest.raises(ValueError, match="features=.*make 7 channels"):
        stream.update({"tau_J": np.zeros(7)}, False)


def test_segments_too_short_for_the_vote_are_refused(fitted, data):
    with pytest.raises(ValueError, match="segments are too short after the onset"):
        StreamingClassifier(fitted).replay_contacts(data[0][:2, :, :70])


# -- the replay command -------------------------------------------------------------------
def test_replay_command_on_a_recording_folder(fitted, data, tmp_path, capsys):
    import joblib

    from skcontact.cli import main
    from skcontact.datasets import read_recording, write_recording

    rec, onsets = contact_recording(data[0][:3], label="pvc")
    folder = write_recording(rec, tmp_path / "rec1")
    model = tmp_path / "model.joblib"
    joblib.dump(fitted, model)
    code = main(["replay", str(folder), "--model", str(model), "--backend", "torch",
                 "--early-stop"])
    out = capsys.readouterr().out
    assert code == 0, out
    expected = StreamingClassifier(with_vote(fitted, early_stop=True)).replay(
        read_recording(folder))
    decided = [line for line in out.splitlines() if line.startswith("recording")]
    assert len(decided) == len(expected) == len(onsets)
    for line, decision in zip(decided, expected, strict=True):
        assert f"decided {decision.label}" in line and "latency" in line
    assert "accuracy" in out and "compute per prediction ms: p50" in out
    assert "early_stop=True" in out
    skc = skcontact.save(fitted, tmp_path / "model.skc")  # the pickle-free format too
    assert main(["replay", str(folder), "--model", str(skc), "--backend", "torch",
                 "--early-stop"]) == 0
    again = [line for line in capsys.readouterr().out.splitlines()
             if line.startswith("recording")]
    assert [line.split("latency")[0] for line in again] == [
        line.split("latency")[0] for line in decided]


def test_replay_command_errors_are_one_line(tmp_path, capsys):
    from skcontact.cli import main

    assert main(["replay", str(tmp_path / "missing"), "--model", "x.joblib"]) == 2
    assert "neither a folder nor a built-in split" in capsys.readouterr().err
