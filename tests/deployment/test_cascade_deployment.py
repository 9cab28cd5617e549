"""The exit cascade deployed: its spec, the stream (offline = online on every backend),
saved = streamed, the bundle (schema version 2) and the pure-Python reader, the guard on
every path, and the refusals naming the exit."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from sklearn.dummy import DummyClassifier

import skcontact
from skcontact.cascade import ExitCascade
from skcontact.classifiers.convolution_based import HydraClassifier
from skcontact.cli import main
from skcontact.deployment import (
    CascadeSpec,
    StreamingClassifier,
    UndeployableError,
    deployment_spec,
    export_bundle,
    export_onnx,
    export_torchscript,
    make_backend,
    read_decisions_csv,
)
from skcontact.exit_rule import ExitRule
from skcontact.presets import decide_at

CLASSES = np.array(["aluminium", "human", "pvc"])
EXIT_MS = (10, 50, 100)
ONSET = 40
BACKENDS = ("estimator", "torch", "torchscript", "onnxruntime", "auto")
#: Streamed probabilities of the float32 backends vs the estimator's (offline) ones.
PROBABILITY_TOLERANCE = 1e-4
#: No exit probability of the test contacts lies closer than this to λ or τ, so that
#: no backend's float32 rounding can flip a stop.
MARGIN = 1e-3
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "bundle_reader.py"


def contacts(n_per_class=80, seed=0):
    """21-channel contacts: human clear from the onset on (the 10 ms exit), pvc apart from
    aluminium from 25 ms on (the 50 ms exit), a few faint ones for the last exit."""
    rng = np.random.default_rng(seed)
    y = np.repeat(CLASSES, n_per_class)
    X = rng.normal(size=(len(y), 21, 100)).astype("float32")
    strength = np.where(rng.random(len(y)) < 0.15, 0.6, 3.0)[:, None, None]
    X[y == "human", :, ONSET:] += strength[y == "human"]
    X[y == "pvc", :, ONSET + 5:] += strength[y == "pvc"]
    return X, y, np.arange(len(y))


def fit_cascade(**params):
    X, y, groups = contacts()
    exits = [decide_at(d, HydraClassifier(n_groups=8, random_state=0).graded(), prefix=True)
             for d in EXIT_MS]
    return ExitCascade(exits, cv=0.5, max_excess_error=0.1, random_state=0,
                       thresholds=[0.99, 0.95, 0.9, 0.8, 0.7, 0.6], **params).fit(
        X, y, groups=groups), X, y


def away_from_the_rule(cascade, X, y, per_class=12):
    """The test contacts: up to ``per_class`` of each class whose every exit probability
    lies more than :data:`MARGIN` from λ and τ (data kept away from the thresholds)."""
    proba = cascade.exit_proba(X)
    rule = cascade.exit_rule()
    margin = np.abs(proba.max(axis=2) - rule.threshold).min(axis=0)
    if rule.guard_threshold is not None:
        guard = np.abs(proba[..., rule.target_index] - rule.guard_threshold).min(axis=0)
        margin = np.minimum(margin, guard)
    chosen = np.concatenate([np.flatnonzero((y == c) & (margin > MARGIN))[:per_class]
                             for c in CLASSES])
    assert len(chosen) >= 2 * len(CLASSES) * per_class // 3
    return X[chosen]


@pytest.fixture(scope="module")
def fitted():
    cascade, X, y = fit_cascade()
    return cascade, away_from_the_rule(cascade, X, y)


@pytest.fixture(scope="module")
def guarded():
    cascade, X, y = fit_cascade(recall=0.9, guard_thresholds=[0.05, 0.2])
    return cascade, away_from_the_rule(cascade, X, y)


def assert_streams_as_offline(cascade, X, decisions):
    labels, decided_ms = cascade.predict_with_latency(X)
    assert [d.label for d in decisions] == labels.tolist()
    assert [d.exit for d in decisions] == cascade.decision_exits(X).tolist()
    streamed_ms = np.array([d.latency_ms - d.compute_ms for d in decisions])
    assert np.allclose(streamed_ms, decided_ms, rtol=0, atol=1e-9)
    assert [d.onset_sample for d in decisions] == [ONSET] * len(X)
    proba = np.array([d.proba for d in decisions])
    assert np.abs(proba - cascade.predict_proba(X)).max() <= PROBABILITY_TOLERANCE
    assert [d.n_predictions for d in decisions] == [1] * len(X)


def test_the_spec_holds_the_exits_the_rule_and_the_statement(fitted):
    cascade, _ = fitted
    spec = deployment_spec(cascade)
    assert isinstance(spec, CascadeSpec) and spec.decision == "cascade"
    assert spec.exit_ms == (10.0, 50.0, 100.0) and len(spec.exits) == 3
    assert [e.schedule.length for e in spec.exits] == [42, 50, 60]
    assert spec.rule == ExitRule(cascade.threshold_)
    assert spec.guarantee["n_calibration_recordings"] == cascade.calibration_.n_recordings
    assert spec.guarantee["recall"] is None and spec.capacity == 60
    assert spec.n_features_in == 21 and spec.period_ms == 5.0


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_stream_decides_as_offline_on_every_backend(fitted, backend):
    cascade, X = fitted
    stream = StreamingClassifier(cascade, backend=backend)
    assert isinstance(stream.backend, tuple) and len(stream.backend) == 3
    decisions = stream.replay_contacts(X)
    assert_streams_as_offline(cascade, X, decisions)
    assert len({d.exit for d in decisions}) >= 2  # the test data use several exits


def test_one_backend_per_exit(fitted):
    cascade, X = fitted
    stream = StreamingClassifier(cascade, backend=["estimator", "torch", "onnxruntime"])
    assert [b.name for b in stream.backend] == ["estimator", "torch", "onnxruntime"]
    assert_streams_as_offline(cascade, X, stream.replay_contacts(X))
    with pytest.raises(ValueError, match="2 backends for a cascade of 3 exits"):
        StreamingClassifier(cascade, backend=["torch", "torch"])


def test_per_sample_updates_do_not_allocate_and_contacts_keep_memory_flat(fitted):
    import tracemalloc

    cascade, X = fitted
    stream = StreamingClassifier(cascade, backend="torch")
    samples = [np.ascontiguousarray(X[0][:, t], dtype=np.float64) for t in range(100)]
    for t, sample in enumerate(samples):
        stream.update(sample, t >= ONSET)
    tracemalloc.start()
    try:
        start = tracemalloc.get_traced_memory()[0]
        peaks = []
        for i in range(1000):
            before = tracemalloc.get_traced_memory()[0]
            tracemalloc.reset_peak()
            stream.update(samples[i % 100], False, i * 0.005)
            peaks.append(tracemalloc.get_traced_memory()[1] - before)
        for _ in range(20):
            for t, sample in enumerate(samples):
                stream.update(sample, ONSET <= t < 90)
        grown = tracemalloc.get_traced_memory()[0] - start
    finally:
        tracemalloc.stop()
    # as for one classifier (tests/deployment/test_streaming.py): Python scalars only
    assert sum(peak >= 400 for peak in peaks) <= 5, sorted(peaks)[-10:]
    assert grown < 50_000


def test_too_little_history_abstains_when_the_first_exit_is_evaluated(fitted):
    cascade, X = fitted
    stream = StreamingClassifier(cascade, backend="estimator")
    segment = X[0][:, 30:].astype(np.float64)  # the onset 10 samples after the start
    decisions = [(t, d) for t in range(segment.shape[1])
                 if (d := stream.update(segment[:, t], t >= 10)) is not None]
    [(t, decision)] = decisions
    assert decision.reason == "history" and decision.exit is None
    assert t == decision.decided_sample == 10 + 1  # the 10 ms exit's completion
    assert decision.n_predictions == 0


def test_a_saved_cascade_streams_the_same(fitted, tmp_path):
    cascade, X = fitted
    loaded = skcontact.load(skcontact.save(cascade, tmp_path / "cascade.skc"))
    before = StreamingClassifier(cascade, backend="torch").replay_contacts(X)
    after = StreamingClassifier(loaded, backend="torch").replay_contacts(X)
    assert [(d.label, d.exit, d.decided_sample) for d in after] == [
        (d.label, d.exit, d.decided_sample) for d in before]
    assert np.array_equal([d.proba for d in after], [d.proba for d in before])


def test_the_guard_survives_stream_save_and_bundle(guarded, tmp_path):
    cascade, X = guarded
    tau = cascade.guard_threshold_
    assert tau is not None
    loaded = skcontact.load(skcontact.save(cascade, tmp_path / "guarded.skc"))
    rule = deployment_spec(loaded).rule
    assert (rule.guard_threshold, rule.target_index) == (tau, 1)
    for model in (cascade, loaded):
        decisions = StreamingClassifier(model, backend="onnxruntime").replay_contacts(X)
        assert_streams_as_offline(cascade, X, decisions)
    folder = export_bundle(loaded, tmp_path / "bundle", golden=[])
    section = json.loads((folder / "manifest.json").read_text())["cascade"]
    assert (section["guard_threshold"], section["target_index"]) == (tau, 1)
    assert (section["target_class"], section["recall"]) == ("human", 0.9)


def test_the_guard_delays_another_class_in_the_stream(guarded):
    """A contact whose early exits say pvc with a visible P(human) waits: the stream and
    the rule agree on it (the rule's arithmetic is the offline one)."""
    cascade, X = guarded
    rule = cascade.exit_rule()
    proba = cascade.exit_proba(X)
    decisions = StreamingClassifier(cascade, backend="estimator").replay_contacts(X)
    for i, d in enumerate(decisions):
        if d.exit < 2 and d.label != "human":
            assert proba[d.exit, i, 1] < rule.guard_threshold


def bundle_streams(X, gap=150):
    """One stream of the contacts, noise between them (the golden stream of a bundle)."""
    from skcontact.datasets import SIGNALS

    pieces, flags = [], []
    rng = np.random.default_rng(1)
    for segment in X:
        pieces += [rng.normal(scale=0.1, size=(gap, 21)), segment.T.astype(np.float64)]
        flags += [np.zeros(gap, bool), np.arange(segment.shape[1]) >= ONSET]
    channels, contact = np.concatenate(pieces), np.concatenate(flags)
    n = len(channels)
    zero = np.zeros((n, 7))
    stream = {"time": np.arange(n) * 0.005, "contact": contact,
              **{s: zero.copy() for s in SIGNALS}}
    stream["tau_J"] = channels[:, :7].copy()
    stream["q_d"], stream["dq_d"] = channels[:, 7:14].copy(), channels[:, 14:].copy()
    bad = {name: np.array(value, copy=True) for name, value in stream.items()}
    for start in (gap, 2 * gap + X.shape[-1]):  # the first two contacts
        bad["q"][start + ONSET + 6, 0] = np.nan  # in the 50 and 100 ms exits' windows
    return [stream, bad]


def test_the_bundle_is_schema_2_with_each_exit_and_the_streams_decisions(fitted, tmp_path):
    cascade, X = fitted
    exits = cascade.decision_exits(X)
    late, early = np.flatnonzero(exits > 0)[:3], np.flatnonzero(exits == 0)[:3]
    X = X[[late[0], early[0], *late[1:], *early[1:]]]  # one late, one early, then more
    streams = bundle_streams(X)
    folder = export_bundle(cascade, tmp_path / "bundle", golden=streams,
                           on_bad_sample="abstain")
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["schema_version"] == 2 and manifest["decision"] == "cascade"
    assert all(manifest[k] is None for k in ("schedule", "vote", "guarantee", "model"))
    section = manifest["cascade"]
    assert section["exit_ms"] == [10.0, 50.0, 100.0]
    assert section["threshold"] == cascade.threshold_ and section["guard_threshold"] is None
    assert section["n_calibration_recordings"] == cascade.calibration_.n_recordings
    names = set()
    for k, entry in enumerate(section["exits"]):
        assert entry["decision_ms"] == EXIT_MS[k] and entry["model"]["onnx"] == f"exit_{k}.onnx"
        assert (folder / f"exit_{k}.onnx").is_file()
        assert entry["schedule"]["length"] == [42, 50, 60][k]
        assert entry["vote"]["early_stop"] is False and entry["vote"]["kind"] == "soft"
        arrays = entry["model"]["arrays"]
        assert arrays and all(name.startswith(f"exit{k}/") for name in arrays)
        names |= set(arrays)
        offsets = [a["offset"] for a in arrays.values()]
        assert all(o % 64 == 0 for o in offsets)
    assert len(names) == sum(len(e["model"]["arrays"]) for e in section["exits"])
    assert not (folder / "model.onnx").exists()
    header = (folder / "golden" / "decisions_000.csv").read_text().splitlines()[0]
    assert header.split(",")[-1] == "exit"
    for entry, stream in zip(manifest["golden"], streams, strict=True):
        golden = read_decisions_csv(folder / entry["decisions"])
        streamed = StreamingClassifier(cascade, backend="estimator",
                                       on_bad_sample="abstain").replay(stream)
        assert [(g["exit"], g["label"], g["decided"], g["reason"]) for g in golden] == [
            (d.exit, d.label, d.decided_sample, d.reason) for d in streamed]
    clean, bad = ([(g["label"], g["exit"], g["decided"] - g["onset"], g["reason"])
                   for g in read_decisions_csv(folder / e["decisions"])]
                  for e in manifest["golden"])
    assert [c[1] for c in clean] == exits_of(cascade, X) and len(clean) == len(X)
    # the NaN 30 ms after the onset lies in the later exits' windows only: the contact
    # decided at 10 ms keeps its decision, the one that waits is abstained on at 50 ms
    assert bad[0] == (None, None, 9, "bad sample in window") and clean[0][1] > 0
    assert bad[1:] == clean[1:] and clean[1][1] == 0
    result = subprocess.run([sys.executable, str(EXAMPLE), str(folder)], capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "all golden decisions reproduced: 2/2 entries" in result.stdout


def exits_of(cascade, X) -> list:
    return cascade.decision_exits(X).tolist()


def test_the_cli_exports_and_replays_a_saved_cascade(fitted, tmp_path, capsys):
    cascade, _ = fitted
    path = skcontact.save(cascade, tmp_path / "cascade.skc")
    assert main(["export", "--model", str(path), "--out", str(tmp_path / "b"),
                 "--no-golden"]) == 0
    out = capsys.readouterr().out
    assert "exit_0.onnx, exit_1.onnx, exit_2.onnx" in out and "exits at 10, 50, 100 ms" in out
    assert main(["replay", "test", "--model", str(path), "--quick", "--quiet",
                 "--backend", "torch"]) == 0
    out = capsys.readouterr().out
    assert "exits at 10, 50, 100 ms" in out and "accuracy" in out
    assert main(["replay", "test", "--model", str(path), "--quick", "--early-stop"]) == 2
    assert "decides by its exits" in capsys.readouterr().err


def test_exits_a_stream_cannot_run_are_refused_naming_the_exit(fitted):
    cascade, _ = fitted
    early = copy.deepcopy(cascade)
    early.exits_[1].vote_.set_params(early_stop=True)
    with pytest.raises(UndeployableError, match=r"exit 1 \(ContactClassifier.*early-decision"):
        StreamingClassifier(early)
    X, y = np.zeros((6, 21, 100), "float32"), np.tile(CLASSES, 2)
    dummies = [decide_at(d, DummyClassifier(), prefix=True).fit(X, y).deployment_spec()
               for d in (10, 50)]
    fewer = decide_at(50, DummyClassifier(), prefix=True).fit(X[:, :7], y).deployment_spec()
    with pytest.raises(UndeployableError, match="exit 1 .* other channels"):
        CascadeSpec("two", dummies[0].classes, (dummies[0], fewer), (10.0, 50.0),
                    ExitRule(0.9), {})
    with pytest.raises(UndeployableError, match="exit 0 .* not at its decision time 25 ms"):
        CascadeSpec("two", dummies[0].classes, tuple(dummies), (25.0, 50.0), ExitRule(0.9),
                    {})
    spec = CascadeSpec("two", dummies[0].classes, tuple(dummies), (10.0, 50.0),
                       ExitRule(0.9), {})
    with pytest.raises(TypeError, match="exit 0 of the cascade: backend 'torch'"):
        StreamingClassifier(spec, backend="torch")
    with pytest.warns(UserWarning, match="estimator backend"):
        StreamingClassifier(spec)  # "auto": the estimator backend, naming why


def test_one_window_model_exports_refuse_the_cascade_saying_what_to_export(fitted,
                                                                          tmp_path):
    cascade, _ = fitted
    for call in (lambda: export_onnx(cascade, tmp_path / "c.onnx"),
                 lambda: export_torchscript(cascade, tmp_path / "c.pt"),
                 lambda: make_backend("torch", cascade)):
        with pytest.raises(TypeError, match=r"one per exit \(3\).*exits_\[k\].*export_bundle"):
            call()
    assert not (tmp_path / "c.onnx").exists() and not (tmp_path / "c.pt").exists()


def test_a_recall_guarantee_over_a_cascade_refuses_to_deploy_but_saves(fitted, tmp_path):
    """Its threshold has no place in a cascade's stream or bundle: refused, naming the
    cascade's own guard, instead of an AttributeError in the stream and in save."""
    from sklearn.frozen import FrozenEstimator

    from skcontact.safety import RecallGuarantee

    cascade, _ = fitted
    X, y, groups = contacts(seed=1)
    guarantee = RecallGuarantee(FrozenEstimator(cascade), recall=0.8).fit(
        X, y, groups=groups)
    for call in (guarantee.deployment_spec, lambda: StreamingClassifier(guarantee),
                 lambda: export_bundle(guarantee, tmp_path / "bundle")):
        with pytest.raises(UndeployableError, match=r"3 exits.*ExitCascade\(recall=\.\.\.\)"):
            call()
    loaded = skcontact.load(skcontact.save(guarantee, tmp_path / "guarantee.skc"))
    np.testing.assert_array_equal(loaded.predict(X), guarantee.predict(X))


def test_streamed_compute_names_the_cascades_backends(fitted):
    from skcontact.evaluation import streamed_compute

    cascade, X = fitted
    run = streamed_compute(cascade, X[:3], backend="torch")
    assert run.backend == "torch" and len(run.decisions) == 3
    assert [d.exit for d in run.decisions] == cascade.decision_exits(X[:3]).tolist()
