"""The deployment bundle: its model graph computes the window model (checked by a numpy
evaluator written here, from docs/bundle-schema.md alone), its manifest describes the
spec, its golden decisions are the Python stream's, a guarded model keeps its guarantee,
the exporters warn where they lose it, and the command and the pure-Python reader work."""

import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import torch
from sklearn.frozen import FrozenEstimator

from skcontact.classifiers.convolution_based import HydraClassifier
from skcontact.datasets import SIGNALS, Recording
from skcontact.deployment import (
    STREAM_COLUMNS,
    GuaranteeLostWarning,
    StreamingClassifier,
    deployment_spec,
    export_bundle,
    export_onnx,
    export_torchscript,
    read_decisions_csv,
    read_stream_csv,
    with_bad_samples,
    write_stream_csv,
)
from skcontact.presets import decide_at, with_option
from skcontact.safety import RecallGuarantee
from synthetic_contacts import make_contacts

TOLERANCE = 1e-5
EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "bundle_reader.py"


# -- a numpy evaluator of the model graph, from the schema page --------------------------
def read_arrays(folder):
    manifest = json.loads((folder / "manifest.json").read_text())
    data = (folder / "weights.bin").read_bytes()
    arrays = {}
    for name, spec in manifest["model"]["arrays"].items():
        dtype = np.dtype(spec["dtype"]).newbyteorder("<")
        count = int(np.prod(spec["shape"], dtype=np.int64))
        assert spec["offset"] % 64 == 0
        arrays[name] = np.frombuffer(data, dtype, count, spec["offset"]).reshape(spec["shape"])
    arrays["folder"] = folder   # where a torchscript node's file lies
    return manifest, arrays


def evaluate(node, x, arrays):
    """One window ``x`` (float64) through a graph node."""
    def arr(ref):
        return arrays[ref["array"]].astype(np.float64)

    op = node["op"]
    if op == "chain":
        for step in node["steps"]:
            x = evaluate(step, x, arrays)
        return x
    if op == "mean":
        return np.mean([evaluate(m, x, arrays) for m in node["members"]], axis=0)
    if op == "channel_affine":
        return (x - arr(node["mean"])) / arr(node["scale"])
    if op == "hydra":
        return hydra(node, x, arrays)
    if op == "signed_sqrt":
        return np.sign(x) * np.sqrt(np.abs(x))
    if op == "affine":
        return x * arr(node["scale"]) + arr(node["shift"])
    if op == "linear":
        return arr(node["weight"]) @ x + arr(node["bias"])
    if op == "columns":
        return x @ arr(node["placement"])
    if op == "onehot":
        inner = evaluate(node["inner"], x, arrays)
        return np.eye(node["n_classes"])[np.argmax(inner)]
    if op == "decision":
        return decision(node, x)
    if op == "torchscript":
        module = torch.jit.load(str(arrays["folder"] / node["file"]))
        with torch.no_grad():
            out = module(torch.as_tensor(x, dtype=torch.float32)[None]).numpy()[0]
        assert list(out.shape) == node["output"]
        return out.astype(np.float64)
    raise AssertionError(f"unknown op {op}")


def decision(node, z):
    if node["kind"] == "onehot":
        if node["n_classes"] == 2 and z.size == 1:
            z = np.array([0.0, z[0]])
        return np.eye(node["n_classes"])[np.argmax(z)]
    if node["kind"] == "sigmoid":
        p = 1 / (1 + np.exp(-z[0]))
        return np.array([1 - p, p])
    e = np.exp(z - z.max())
    return e / e.sum()


def hydra(node, x, arrays):
    half, k, length = node["n_groups"], node["n_kernels"], node["kernel_length"]
    blocks = {d: [] for d in range(len(node["dilations"]))}
    for r, series in enumerate((x, np.diff(x, axis=1))):
        groups = arrays[node["groups"][r]["array"]]
        summed = series[groups].sum(axis=1)                       # (dilations x groups, t)
        for i, dilation in enumerate(node["dilations"]):
            weights = arrays[node["kernels"][i]["array"]][r, :, 0].astype(np.float64)
            part = summed[i * half:(i + 1) * half]
            pad = (length - 1) * dilation // 2
            padded = np.pad(part, ((0, 0), (pad, pad)))
            t = part.shape[1]
            taps = np.stack([padded[:, m * dilation: m * dilation + t] for m in range(length)],
                            axis=-1)                              # (groups, t, 9)
            response = np.einsum("gkm,gtm->gkt", weights.reshape(half, k, length), taps)
            winner, loser = response.argmax(1), response.argmin(1)  # (groups, t)
            wins, losses = np.zeros((half, k)), np.zeros((half, k))
            for g in range(half):
                np.add.at(wins[g], winner[g], response[g, winner[g], np.arange(t)])
                np.add.at(losses[g], loser[g], 1.0)
            blocks[i] += [wins.ravel(), losses.ravel()]
    return np.concatenate([np.concatenate(blocks[i]) for i in sorted(blocks)])


# -- models -----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def contacts():
    X, y, groups = make_contacts(n_recordings=24, per_recording=2, n_channels=21)
    return X * 3.0, y, groups


def hydra_classifier(graded=False, **params):
    clf = HydraClassifier(n_kernels=4, n_groups=8, random_state=0, **params)
    return clf.graded() if graded else clf


def scaler_first_head():
    """A head whose scaler comes before the signed square root: an ``affine`` node."""
    from sklearn.linear_model import RidgeClassifierCV
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    from skcontact.classifiers.convolution_based import SignedSquareRoot

    return make_pipeline(StandardScaler(), SignedSquareRoot(), RidgeClassifierCV())


MODELS = {
    "plain": lambda: decide_at(100, hydra_classifier(), prefix=True, random_state=0),
    "graded": lambda: decide_at(75, hydra_classifier(True), span_ms=15, random_state=0),
    "ensemble": lambda: with_option(decide_at(100, hydra_classifier(), prefix=True,
                                              random_state=0), "seed ensemble",
                                    random_state=0, n_members=2),
    "scaled": lambda: with_option(decide_at(100, hydra_classifier(True), prefix=True,
                                            random_state=0), "channel scaling"),
    "affine head": lambda: decide_at(100, hydra_classifier(head=scaler_first_head()),
                                     prefix=True, random_state=0),
    "augmented": lambda: with_option(decide_at(50, hydra_classifier(), prefix=True,
                                               random_state=0), "augmented", random_state=0),
}


@pytest.fixture(scope="module")
def fitted(contacts):
    X, y, groups = contacts
    models = {}
    for name, make in MODELS.items():
        model = make()
        key = "contactclassifier__groups" if hasattr(model, "steps") else "groups"
        models[name] = model.fit(X, y, **{key: groups})
    return models


@pytest.fixture(scope="module")
def guarded(contacts):
    X, y, groups = contacts
    model = decide_at(100, hydra_classifier(True), prefix=True, random_state=0).fit(
        X, y, groups=groups)
    Xc, yc, gc = make_contacts(n_recordings=30, per_recording=2, n_channels=21, seed=1)
    guard = RecallGuarantee(FrozenEstimator(model), recall=0.8, confidence=0.8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # few distinct probabilities
        return guard.fit(Xc * 3.0, yc, groups=gc)


def simulated_like(n=400, onsets=(120, 300), seed=0):
    """A stream of noise with a contact flag from each onset for 40 samples."""
    rng = np.random.default_rng(seed)
    contact = np.zeros(n, dtype=bool)
    for onset in onsets:
        contact[onset:onset + 40] = True
    signals = {s: rng.normal(size=(n, 7)) for s in SIGNALS}
    signals["tau_J"][contact] += 3.0
    return {"time": 1.0 + np.arange(n) * 0.005, "contact": contact, **signals}


# -- the graph --------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(MODELS))
def test_the_graph_computes_the_window_model(name, fitted, tmp_path):
    spec = deployment_spec(fitted[name])
    folder = export_bundle(fitted[name], tmp_path / "bundle", golden=[])
    manifest, arrays = read_arrays(folder)
    windows = np.random.default_rng(1).normal(scale=3.0, size=(6, *spec.input_shape))
    windows = windows.astype(np.float32)
    with torch.no_grad():
        expected = spec.module()(torch.from_numpy(windows)).numpy()
    got = np.stack([evaluate(manifest["model"]["graph"], w.astype(np.float64), arrays)
                    for w in windows])
    np.testing.assert_allclose(got, expected, atol=TOLERANCE)
    assert manifest["model"]["realtime_safe"] and not list(folder.glob("*.pt"))
    assert (manifest["model"]["n_channels"], manifest["model"]["length"]) == spec.input_shape
    ops = json.dumps(manifest["model"]["graph"])
    assert ('"op": "mean"' in ops) == (name == "ensemble")
    assert ('"op": "channel_affine"' in ops) == (name == "scaled")
    assert ('"op": "affine"' in ops) == (name == "affine head")


def test_the_onnx_model_is_the_window_model_and_names_its_classes(fitted, tmp_path):
    ort = pytest.importorskip("onnxruntime")
    import onnx

    model = fitted["graded"]
    folder = export_bundle(model, tmp_path / "bundle", golden=[])
    spec = deployment_spec(model)
    windows = np.random.default_rng(2).normal(scale=3.0, size=(4, *spec.input_shape))
    windows = windows.astype(np.float32)
    session = ort.InferenceSession(str(folder / "model.onnx"),
                                   providers=["CPUExecutionProvider"])
    np.testing.assert_allclose(session.run(None, {"x": windows})[0],
                               spec.window_proba(windows), atol=TOLERANCE)
    props = {p.key: p.value for p in onnx.load(folder / "model.onnx").metadata_props}
    assert json.loads(props["classes"]) == ["aluminium", "human", "pvc"]
    assert "priority_threshold" not in props


def test_the_manifest_describes_the_plan(fitted, tmp_path):
    model = fitted["graded"]
    spec = deployment_spec(model)
    folder = export_bundle(model, tmp_path / "bundle", golden=[], on_bad_sample="abstain",
                           max_contact_ms=None)
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["schema"] == "skcontact-bundle" and manifest["schema_version"] == 2
    assert manifest["decision"] == "vote" and "cascade" not in manifest
    schedule = spec.schedule
    assert manifest["schedule"] == {"length": schedule.length, "offset": schedule.offset,
                                    "step": schedule.step, "n_windows": schedule.n_windows,
                                    "onset_index": schedule.onset_index}
    assert manifest["sampling"] == {"rate_hz": 200.0, "period_ms": 5.0,
                                    "robot_rate_hz": 1000.0, "decimation": 5}
    assert manifest["vote"] == {"kind": "soft", "n_predictions": schedule.n_windows,
                                "early_stop": False, "confidence": None,
                                "min_predictions": 1, "priority_class": None,
                                "priority_threshold": None}
    definition = manifest["channels"]["definition"]
    assert len(definition) == 21 and definition[7] == {"name": "e_1", "plus": "q_d",
                                                       "minus": "q", "joint": 1}
    assert definition[0]["minus"] is None and definition[20]["name"] == "de_7"
    assert manifest["bad_samples"] == {"policy": "abstain", "time_tolerance": 0.5,
                                       "max_contact_ms": None}
    assert manifest["guarantee"] is None and manifest["golden"] == []


# -- golden vectors ---------------------------------------------------------------------
def test_default_golden_streams_are_new_simulations_with_the_streams_decisions(
        fitted, tmp_path):
    pytest.importorskip("mujoco")
    model = fitted["plain"]
    folder = export_bundle(model, tmp_path / "bundle")
    manifest = json.loads((folder / "manifest.json").read_text())
    entries = manifest["golden"]
    assert [e["policy"] for e in entries] == ["hold"] * 3 + ["skip", "hold", "abstain"]
    clean, bad = read_stream_csv(folder / entries[0]["stream"]), read_stream_csv(
        folder / entries[3]["stream"])
    assert len(bad["time"]) == len(clean["time"]) - 3 and np.isnan(bad["q"]).sum() == 1
    assert (np.diff(bad["time"]) == 0).sum() == 1
    n_contacts = 0
    for entry in entries:
        stream = StreamingClassifier(model, on_bad_sample=entry["policy"])
        expected = stream.replay(read_stream_csv(folder / entry["stream"]))
        rows = read_decisions_csv(folder / entry["decisions"])
        assert [(r["onset"], r["decided"], r["label"], r["n_predictions"], r["reason"])
                for r in rows] == [(d.onset_sample, d.decided_sample, d.label,
                                    d.n_predictions, d.reason) for d in expected]
        for row, d in zip(rows, expected, strict=True):
            if d.proba is not None:
                np.testing.assert_allclose(row["proba"], d.proba, atol=1e-8)
        n_contacts += len(rows)
    assert n_contacts >= 6
    abstained = read_decisions_csv(folder / entries[5]["decisions"])
    assert any(r["reason"] == "bad sample in window" for r in abstained)


def test_given_golden_streams_and_recordings(fitted, tmp_path):
    model = fitted["plain"]
    stream = simulated_like()
    recording = Recording(time=stream["time"], sensor_time=stream["time"][stream["contact"]],
                          label="human", **{s: stream[s] for s in SIGNALS})
    folder = export_bundle(model, tmp_path / "bundle", golden=[stream, recording],
                           on_bad_sample="skip")
    entries = json.loads((folder / "manifest.json").read_text())["golden"]
    assert [(e["stream"], e["policy"]) for e in entries] == [
        ("golden/stream_000.csv", "skip"), ("golden/stream_001.csv", "skip")]
    back = read_stream_csv(folder / "golden/stream_000.csv")
    for name in ("time", "contact", *SIGNALS):
        np.testing.assert_array_equal(back[name], stream[name])   # exact round trip
    decisions = read_decisions_csv(folder / "golden/decisions_000.csv")
    assert [d["onset"] for d in decisions] == [120, 300]


def test_with_bad_samples_needs_a_contact():
    stream = simulated_like(onsets=())
    with pytest.raises(ValueError, match="needs a stream with a contact"):
        with_bad_samples(stream)


def test_stream_csv_errors_name_the_file_and_line(tmp_path):
    path = write_stream_csv(tmp_path / "s.csv", simulated_like(n=5, onsets=(2,)))
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(STREAM_COLUMNS) and len(STREAM_COLUMNS) == 51
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join([lines[0], lines[1].replace(",0,", ",2,", 1)]) + "\n")
    with pytest.raises(ValueError, match="line 2: contact must be 0 or 1"):
        read_stream_csv(bad)
    bad.write_text("time,contact\n0,0\n")
    with pytest.raises(ValueError, match="the header must be"):
        read_stream_csv(bad)
    with pytest.raises(ValueError, match="lacks"):
        write_stream_csv(tmp_path / "x.csv", {"time": np.zeros(2)})


# -- a guarded model --------------------------------------------------------------------
def test_a_guarded_bundle_carries_the_threshold(guarded, tmp_path):
    import onnx

    folder = export_bundle(guarded, tmp_path / "bundle", golden=[simulated_like()])
    manifest = json.loads((folder / "manifest.json").read_text())
    human = manifest["classes"].index("human")
    assert manifest["vote"]["priority_class"] == human
    assert manifest["vote"]["priority_threshold"] == guarded.threshold_ > 0
    assert manifest["vote"]["min_predictions"] == manifest["schedule"]["n_windows"]
    assert manifest["guarantee"] == {
        "target_class": "human", "target_index": human, "recall": 0.8, "confidence": 0.8,
        "threshold": guarded.threshold_,
        "n_calibration_recordings": guarded.n_calibration_recordings_}
    assert manifest["owner"].startswith("RecallGuarantee(")
    props = {p.key: p.value for p in onnx.load(folder / "model.onnx").metadata_props}
    assert float(props["priority_threshold"]) == guarded.threshold_
    assert props["priority_class"] == "human"
    assert json.loads(props["guarantee"])["recall"] == 0.8


def test_exporting_the_window_model_of_a_guarded_model_warns(guarded, fitted, tmp_path):
    pattern = (rf"RecallGuarantee\(.*'human'.*{guarded.threshold_!r}.*recall 0.8.*"
               r"export_bundle")
    with pytest.warns(GuaranteeLostWarning, match=pattern):
        export_onnx(guarded, dynamo=False)
    with pytest.warns(GuaranteeLostWarning, match=pattern):
        export_torchscript(guarded, tmp_path / "g.pt")
    files = {"skcontact.json": ""}
    torch.jit.load(str(tmp_path / "g.pt"), _extra_files=files)
    assert json.loads(files["skcontact.json"])["priority_class"] == "human"
    with warnings.catch_warnings():
        warnings.simplefilter("error", GuaranteeLostWarning)
        export_onnx(fitted["graded"], dynamo=False)            # no rule: no warning
        StreamingClassifier(guarded)                           # the stream keeps the rule


# -- what is not native, and errors -----------------------------------------------------
def test_multirocket_features_become_a_torchscript_node_before_a_native_head(contacts,
                                                                             tmp_path):
    from skcontact.classifiers.convolution_based import MultiRocketClassifier

    X, y, groups = contacts
    model = decide_at(50, MultiRocketClassifier(n_kernels=84, random_state=0), prefix=True,
                      random_state=0).fit(X, y, groups=groups)
    spec = deployment_spec(model)
    folder = export_bundle(model, tmp_path / "bundle", golden=[])
    manifest, arrays = read_arrays(folder)
    graph = manifest["model"]["graph"]
    assert [step["op"] for step in graph["steps"]] == ["torchscript", "linear", "decision"]
    assert graph["steps"][0]["file"] == "model.pt" and not manifest["model"]["realtime_safe"]
    windows = np.random.default_rng(3).normal(scale=3.0, size=(3, *spec.input_shape))
    windows = windows.astype(np.float32)
    got = np.stack([evaluate(graph, w.astype(np.float64), arrays) for w in windows])
    np.testing.assert_allclose(got, spec.window_proba(windows), atol=TOLERANCE)


def test_a_network_becomes_a_torchscript_node(tmp_path):
    from tiny_models import sliding_pipeline

    X, y, groups = make_contacts(n_recordings=6, per_recording=2, n_channels=21)
    model = sliding_pipeline().fit(X, y, groups=groups)
    folder = export_bundle(model, tmp_path / "bundle", golden=[])
    manifest = json.loads((folder / "manifest.json").read_text())
    node = manifest["model"]["graph"]
    assert node["op"] == "torchscript" and not manifest["model"]["realtime_safe"]
    spec = deployment_spec(model)
    assert node["input"] == list(spec.input_shape) and node["output"] == [3]
    scripted = torch.jit.load(str(folder / node["file"]))
    window = torch.from_numpy(X[:1, :, :spec.input_shape[1]])
    with torch.no_grad():
        np.testing.assert_allclose(scripted(window).numpy(), spec.window_proba(window.numpy()),
                                   atol=TOLERANCE)


def test_export_bundle_refuses_what_it_cannot_write(fitted, tmp_path):
    from sklearn.dummy import DummyClassifier

    from skcontact import ContactClassifier

    model = fitted["plain"]
    with pytest.raises(ValueError, match=r"features=\('tau_J',\) make 7 channels"):
        export_bundle(model, tmp_path / "a", golden=[], features=("tau_J",))
    with pytest.raises(ValueError, match="robot_rate_hz=300"):
        export_bundle(model, tmp_path / "a", golden=[], robot_rate_hz=300)
    with pytest.raises(ValueError, match="on_bad_sample"):
        export_bundle(model, tmp_path / "a", golden=[], on_bad_sample="drop")
    fast = simulated_like()
    fast["time"] = fast["time"] / 5
    with pytest.raises(ValueError, match="golden stream 0 has a median sampling period of 1 ms"):
        export_bundle(model, tmp_path / "a", golden=[fast])
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="neither empty nor a bundle"):
        export_bundle(model, tmp_path / "full", golden=[])
    X, y, _ = make_contacts(n_recordings=3, per_recording=2, n_channels=21)
    dummy = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    with pytest.raises(TypeError, match="export_bundle cannot export .*DummyClassifier"):
        export_bundle(dummy, tmp_path / "a", golden=[])
    assert not (tmp_path / "a").exists()


def test_a_second_export_replaces_the_bundle(fitted, tmp_path):
    folder = export_bundle(fitted["plain"], tmp_path / "bundle",
                           golden=[simulated_like(), simulated_like(seed=1)])
    export_bundle(fitted["plain"], folder, golden=[simulated_like()])
    assert sorted(p.name for p in (folder / "golden").iterdir()) == [
        "decisions_000.csv", "stream_000.csv"]


# -- the command and the pure-Python reader ---------------------------------------------
def test_the_export_command_writes_a_bundle(fitted, tmp_path, capsys):
    import skcontact
    from skcontact.cli import main

    path = skcontact.save(fitted["plain"], tmp_path / "model.skc")
    assert main(["export", "--model", str(path), "--out", str(tmp_path / "b"),
                 "--no-golden"]) == 0
    manifest = json.loads((tmp_path / "b" / "manifest.json").read_text())
    assert manifest["golden"] == [] and manifest["owner"] == "ContactClassifier(HydraClassifier)"
    assert "manifest.json" in capsys.readouterr().out
    assert main(["export", "--model", str(tmp_path / "none.skc"), "--out",
                 str(tmp_path / "c")]) == 2


@pytest.mark.checkout("examples")
@pytest.mark.parametrize("name", ["graded", "guarded"])
def test_the_pure_python_reader_reproduces_the_golden_decisions(name, fitted, guarded,
                                                                tmp_path):
    pytest.importorskip("mujoco")
    model = guarded if name == "guarded" else fitted[name]
    folder = export_bundle(model, tmp_path / "bundle")
    result = subprocess.run([sys.executable, str(EXAMPLE), str(folder)], capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    assert "all golden decisions reproduced: 6/6 entries" in result.stdout
