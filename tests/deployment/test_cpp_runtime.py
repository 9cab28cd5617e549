"""The C++ runtime (``skcontact.deployment.cpp_dir()``) decides as the Python stream.

The CMake project is built once per session (or taken from ``SKCONTACT_CPP_BUILD``, where
CI builds it); bundles of a Hydra ContactClassifier, a recall-guarded Hydra, a seed
ensemble, a ChannelScaler pipeline, a two-class graded Hydra and a ConvTran (a TorchScript
node) are exported with
golden streams the package never saw (fresh simulations, one with bad samples), and
``skcontact-replay`` must reproduce the golden decisions exactly, probabilities within
1e-5. So must the package's own configurations, fitted for real on the training split:
every distinct deployable row of ``skcontact.presets.builtin_recommendations()``, the
100 ms human-recall configuration under a ``RecallGuarantee`` calibrated on the benchmark
split, and the paper's ConvTran (its architecture, windows and vote; one epoch on a few
recordings). Exit cascades (schema-2 bundles: a guarded one, one with a TorchScript exit)
decide every golden stream as the Python stream did, exit by exit; a schema-1 bundle
still reads. The allocation-counting test is a ctest test of the same build (run here
too).
"""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from sklearn.frozen import FrozenEstimator

from skcontact import ContactClassifier
from skcontact.cascade import ExitCascade
from skcontact.classifiers.convolution_based import (
    HydraClassifier,
    default_hydra_head,
    with_temperature,
)
from skcontact.classifiers.deep_learning import ConvTranClassifier
from skcontact.datasets import load_panda_contacts
from skcontact.deployment import (
    StreamingClassifier,
    cpp_dir,
    export_bundle,
    golden_recordings,
    read_decisions_csv,
    stream_arrays,
    with_bad_samples,
    write_decisions_csv,
    write_stream_csv,
)
from skcontact.presets import (
    builtin_recommendations,
    decide_at,
    recommended_classifier,
    with_option,
)
from skcontact.safety import RecallGuarantee

TOLERANCE = 1e-5
REPLAY = "skcontact-replay"


# -- the build ---------------------------------------------------------------------------
def _compiler():
    return next((c for c in ("c++", "g++", "clang++") if shutil.which(c)), None)


@pytest.fixture(scope="session")
def cpp_build(tmp_path_factory):
    """The build folder: SKCONTACT_CPP_BUILD's, or one configured and built here."""
    given = os.environ.get("SKCONTACT_CPP_BUILD")
    if given:
        folder = Path(given)
        assert (folder / REPLAY).is_file(), (
            f"SKCONTACT_CPP_BUILD={given} holds no {REPLAY}: build it with cmake -S "
            f"{cpp_dir()} -B {given} && cmake --build {given}")
        return folder
    if shutil.which("cmake") is None or _compiler() is None:
        pytest.skip("the C++ runtime needs cmake and a C++ compiler (c++, g++ or clang++) "
                    "to build; neither is installed here")
    folder = tmp_path_factory.mktemp("cpp-build")
    # libtorch from this interpreter's torch wheel, for the ConvTran bundle's TorchScript node
    configure = ["cmake", "-S", str(cpp_dir()), "-B", str(folder), "-DSKCONTACT_WITH_TORCH=ON",
                 f"-DPython3_EXECUTABLE={sys.executable}"]
    for command in (configure,
                    ["cmake", "--build", str(folder), "-j", "2"]):
        done = subprocess.run(command, capture_output=True, text=True)
        assert done.returncode == 0, f"{' '.join(command)} failed:\n{done.stdout}\n{done.stderr}"
    return folder


def replay(build, *args):
    return subprocess.run([str(build / REPLAY), *map(str, args)], capture_output=True,
                          text=True, timeout=300)


def has_torchscript(build) -> bool:
    return "SKCONTACT_HAS_TORCH:INTERNAL=ON" in (build / "CMakeCache.txt").read_text()


# -- models and streams ----------------------------------------------------------------
@pytest.fixture(scope="module")
def contacts():
    data = load_panda_contacts("train")
    rng = np.random.default_rng(0)
    chosen = np.sort(rng.choice(len(data.y), 160, replace=False))
    return data.X[chosen], np.asarray(data.y)[chosen], np.asarray(data.groups)[chosen]


def hydra(graded=False):
    head = with_temperature(default_hydra_head()) if graded else None
    return HydraClassifier(n_kernels=4, n_groups=8, head=head, random_state=0)


MODELS = {
    "hydra": lambda: decide_at(150, hydra(), random_state=0),  # 9 sliding windows, hard
    "ensemble": lambda: with_option(decide_at(100, hydra(), prefix=True, random_state=0),
                                    "seed ensemble", random_state=0, n_members=2),
    "scaled": lambda: with_option(decide_at(75, hydra(True), random_state=0),
                                  "channel scaling"),
    "convtran": lambda: decide_at(100, ConvTranClassifier(
        module__emb_size=4, module__dim_ff=16, max_epochs=2, batch_size=16, lr=1e-2,
        verbose=0, random_state=0), prefix=True, random_state=0),
}


def fit(model, X, y, groups):
    key = "contactclassifier__groups" if hasattr(model, "steps") else "groups"
    return model.fit(X, y, **{key: groups})


@pytest.fixture(scope="module")
def models(contacts):
    X, y, groups = contacts
    fitted = {name: fit(make(), X[:100], y[:100], groups[:100]) for name, make in MODELS.items()}
    base = fit(decide_at(100, hydra(True), prefix=True, random_state=0), X[:100], y[:100],
               groups[:100])
    # two classes: a graded head's one decision column through a sigmoid
    two = np.isin(y, ["human", "pvc"])
    fitted["binary"] = fit(decide_at(100, hydra(True), prefix=True, random_state=0),
                           X[two], y[two], groups[two])
    guard = RecallGuarantee(FrozenEstimator(base), recall=0.8, confidence=0.8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # few calibration recordings
        fitted["guarded"] = guard.fit(X[100:], y[100:], groups=groups[100:])
    return fitted


@pytest.fixture(scope="module")
def streams():
    """Fresh simulated recordings (no data set holds them) and the first with bad samples."""
    clean = [stream_arrays(r) for r in golden_recordings()]
    return [*clean, with_bad_samples(clean[0])]


@pytest.fixture(scope="module")
def bundles(models, streams, tmp_path_factory):
    root = tmp_path_factory.mktemp("bundles")
    return {name: export_bundle(model, root / name, golden=streams)
            for name, model in models.items()}


def check_torch(name, build):
    assert name != "convtran" or has_torchscript(build), (
        f"the C++ build {build} has no libtorch (Torch not found), which the ConvTran "
        "bundle's torchscript node needs: configure it with -DSKCONTACT_WITH_TORCH=ON")


# -- the tests ---------------------------------------------------------------------------
def parse_lines(stdout, n_classes, cascade=False):
    """skcontact-replay's decision lines as (onset, decided, label, reason, proba, exit)
    (a cascade's lines carry the exit after the label; exit None otherwise)."""
    lines = stdout.strip().splitlines()
    assert lines[-1].startswith("# ")
    rows = []
    for line in lines[:-1]:
        fields = line.split()
        onset, decided, label = int(fields[0]), int(fields[1]), fields[2]
        if label == "-":
            rows.append((onset, decided, None, fields[3].replace("_", " "), None, None))
        else:
            first = 4 if cascade else 3
            assert len(fields) == first + n_classes
            rows.append((onset, decided, label, None, np.array(fields[first:], dtype=float),
                         int(fields[3]) if cascade else None))
    return rows, dict(zip(lines[-1].split()[1::2], lines[-1].split()[2::2], strict=True))


def assert_same(rows, golden):
    """The replay's rows are the golden decisions (a cascade's exits too)."""
    assert len(rows) == len(golden)
    for (onset, decided, label, reason, proba, exit_), want in zip(rows, golden, strict=True):
        assert (onset, decided, label, reason, exit_) == (
            want["onset"], want["decided"], want["label"], want["reason"], want.get("exit"))
        if proba is not None:
            np.testing.assert_allclose(proba, want["proba"], atol=TOLERANCE, rtol=0)


def assert_replays_the_golden_decisions(folder, build):
    """``--check`` and the printed decision lines of every golden stream: the golden
    decisions exactly (a cascade's exits too), probabilities within :data:`TOLERANCE`."""
    done = replay(build, "--check", folder)
    assert done.returncode == 0, done.stderr
    manifest_goldens = sorted((folder / "golden").glob("decisions_*.csv"))
    assert done.stderr.count("equal") == len(manifest_goldens) >= 4
    # the printed decisions, read back here, are the golden ones too
    manifest = json.loads((folder / "manifest.json").read_text())
    n_classes, cascade = len(manifest["classes"]), manifest.get("decision") == "cascade"
    total = 0
    for i, stream in enumerate(sorted((folder / "golden").glob("stream_*.csv"))):
        done = replay(build, folder, stream)
        assert done.returncode == 0, done.stderr
        rows, summary = parse_lines(done.stdout, n_classes, cascade)
        golden = read_decisions_csv(folder / "golden" / f"decisions_{i:03d}.csv")
        assert all(("exit" in row) == cascade for row in golden)
        assert_same(rows, golden)
        assert float(summary["decision_p99_us"]) > 0 and int(summary["decisions"]) == len(rows)
        total += len(rows)
    assert total >= 6  # two contacts per stream, re-armed after each


@pytest.mark.parametrize("name", ["hydra", "guarded", "ensemble", "scaled", "binary",
                                  "convtran"])
def test_the_cpp_runtime_reproduces_the_golden_decisions(name, bundles, cpp_build):
    check_torch(name, cpp_build)
    if name == "binary":  # the graph is the one this test means to cover
        assert json.loads((bundles[name] / "manifest.json").read_text())["model"]["graph"][
            "steps"][-1] == {"op": "decision", "kind": "sigmoid", "n_classes": 2}
    assert_replays_the_golden_decisions(bundles[name], cpp_build)


# -- the package's own configurations, fitted for real ------------------------------------
#: Each distinct deployable row of the package's recommendations, named by its smallest
#: budget (several budgets share the 150 ms row).
DEPLOYABLE_ROWS = {row: budget for budget, row in sorted(
    builtin_recommendations().rows["deployable"].items(), reverse=True)}
#: The paper's ConvTran (architecture, windows and vote of ContactClassifier's defaults)
#: fitted for one epoch on every RECORDING_STEP-th training recording: training it to
#: convergence takes minutes, and the pretrained ConvTran the package ships
#: (pretrained_path()) classifies the whole prefix, not the paper's sliding windows.
PAPER_CONVTRAN_EPOCHS, RECORDING_STEP = 1, 8


def recommended_model(name, train):
    """A fitted model of the package's own configurations: ``"<budget> ms"`` a
    deployable row; ``"guarded"`` the 100 ms human-recall configuration guaranteeing 0.95,
    calibrated on the benchmark split (never fitted on); ``"paper convtran"``."""
    X, y, groups = train.X, np.asarray(train.y), np.asarray(train.groups)
    if name == "paper convtran":
        keep = np.isin(groups, np.unique(groups)[::RECORDING_STEP])
        model = ContactClassifier(random_state=0).set_params(
            estimator__max_epochs=PAPER_CONVTRAN_EPOCHS, estimator__verbose=0)
        return model.fit(X[keep], y[keep], groups=groups[keep])
    if name == "guarded":
        base = recommended_classifier(100, "human_recall", random_state=0)
        calibration = load_panda_contacts("benchmark")
        return RecallGuarantee(FrozenEstimator(base.fit(X, y, groups=groups)),
                               recall=0.95).fit(calibration.X, calibration.y,
                                                groups=calibration.groups)
    return recommended_classifier(float(name.split()[0]), random_state=0).fit(
        X, y, groups=groups)


@pytest.mark.parametrize("name", [*(f"{b} ms" for b in sorted(DEPLOYABLE_ROWS.values())),
                                  "guarded", "paper convtran"])
def test_the_packages_configurations_replay_equal(name, streams, cpp_build, tmp_path):
    """Every distinct deployable row fitted on the whole training split, a recall-guarded
    model and the paper's ConvTran: their golden decisions on the fresh simulated streams
    (one with bad samples, also under the two other bad-sample policies, as the exporter's
    default golden entries are) replay equal in C++."""
    if name == "paper convtran":
        check_torch("convtran", cpp_build)
    model = recommended_model(name, load_panda_contacts("train"))
    folder = export_bundle(model, tmp_path / "bundle", golden=streams)
    manifest = json.loads((folder / "manifest.json").read_text())
    if name == "guarded":  # the guarantee's threshold is the bundle's priority rule
        assert manifest["guarantee"]["target_class"] == "human"
        vote = manifest["vote"]
        assert manifest["classes"][vote["priority_class"]] == "human"
        assert vote["priority_threshold"] == pytest.approx(model.threshold_)
    if name == "paper convtran":  # the paper's vote: 15 windows of 40 samples
        assert (manifest["schedule"]["n_windows"], manifest["schedule"]["length"]) == (15, 40)
    assert_replays_the_golden_decisions(folder, cpp_build)
    assert_the_other_policies_replay_equal(model, folder, streams[-1], cpp_build, tmp_path)


def assert_the_other_policies_replay_equal(model, folder, bad, build, tmp_path):
    """The bad stream (the bundle's last golden one) under "skip" and "abstain" (the
    bundle's own policy is "hold"): the Python stream's decisions (a cascade's exits
    too)."""
    bad_file = folder / json.loads((folder / "manifest.json").read_text())["golden"][-1]["stream"]
    for policy in ("skip", "abstain"):
        want = StreamingClassifier(model, on_bad_sample=policy).replay(bad)
        golden = write_decisions_csv(tmp_path / f"{policy}.csv", want, len(model.classes_),
                                     exits=isinstance(model, ExitCascade))
        done = replay(build, "--policy", policy, "--golden", golden, folder, bad_file)
        assert done.returncode == 0 and "equal" in done.stderr, done.stderr


@pytest.mark.parametrize("policy", ["skip", "hold", "abstain"])
def test_every_bad_sample_policy_decides_as_the_stream(policy, models, streams, bundles,
                                                       cpp_build, tmp_path):
    bad = streams[-1]
    stream_file = write_stream_csv(tmp_path / "bad.csv", bad)
    want = StreamingClassifier(models["hydra"], on_bad_sample=policy).replay(bad)
    golden = write_decisions_csv(tmp_path / "decisions.csv", want, 3)
    done = replay(cpp_build, "--policy", policy, "--golden", golden, bundles["hydra"],
                  stream_file)
    assert done.returncode == 0, done.stderr
    rows, _ = parse_lines(done.stdout, 3)
    assert [row[0] for row in rows] == [d.onset_sample for d in want]
    assert [row[2] for row in rows] == [d.label for d in want]


def test_a_robot_rate_stream_decides_as_its_decimated_stream(bundles, cpp_build):
    """Each row fed as the kept tick of five 1 kHz robot states (the other four NaN with the
    opposite flag) through the decimation helper: the golden decisions, bad samples
    included."""
    folder = bundles["guarded"]
    golden = json.loads((folder / "manifest.json").read_text())["golden"][-1]
    done = replay(cpp_build, "--robot-rate", "--golden", folder / golden["decisions"], folder,
                  folder / golden["stream"])
    assert done.returncode == 0, done.stderr
    summary = done.stdout.split()
    assert summary[summary.index("bad_nan") + 1] == "1"  # only the stream's own NaN sample


def add_array(folder, manifest, name, value):
    """Append a float32 array to the bundle's weights.bin (64-byte aligned); its reference."""
    weights = bytearray((folder / "weights.bin").read_bytes())
    weights += b"\0" * (-len(weights) % 64)
    value = np.ascontiguousarray(value, dtype="<f4")
    manifest["model"]["arrays"][name] = {"dtype": "float32", "shape": list(value.shape),
                                         "offset": len(weights)}
    (folder / "weights.bin").write_bytes(bytes(weights + value.tobytes()))
    return {"array": name}


def test_affine_and_columns_nodes(bundles, cpp_build, tmp_path):
    """The ``scaled`` bundle's graph with an ``affine`` node (x 2) before its linear layer
    (weights halved: the same products, exactly) and a ``columns`` node (the identity
    placement) after its decision: the golden decisions still."""
    folder = tmp_path / "edited"
    shutil.copytree(bundles["scaled"], folder)
    manifest = json.loads((folder / "manifest.json").read_text())
    graph = manifest["model"]["graph"]
    chain = graph["steps"][1]["steps"]  # channel_affine, then the Hydra model's chain
    linear = next(i for i, node in enumerate(chain) if node["op"] == "linear")
    info = manifest["model"]["arrays"][chain[linear]["weight"]["array"]]
    weight = np.frombuffer((folder / "weights.bin").read_bytes(), dtype="<f4",
                           count=int(np.prod(info["shape"])), offset=info["offset"])
    n_features = info["shape"][1]
    chain[linear]["weight"] = add_array(folder, manifest, "halved",
                                        weight.reshape(info["shape"]) * 0.5)
    chain.insert(linear, {"op": "affine",
                          "scale": add_array(folder, manifest, "two", np.full(n_features, 2.0)),
                          "shift": add_array(folder, manifest, "zero", np.zeros(n_features))})
    chain.append({"op": "columns", "placement": add_array(folder, manifest, "eye", np.eye(3))})
    (folder / "manifest.json").write_text(json.dumps(manifest))
    done = replay(cpp_build, "--check", folder)
    assert done.returncode == 0, done.stderr
    assert done.stderr.count(", equal") == len(manifest["golden"])


def test_a_changed_golden_file_fails_the_comparison(bundles, cpp_build, tmp_path):
    folder = bundles["scaled"]
    lines = (folder / "golden" / "decisions_000.csv").read_text().splitlines()
    header, first, *rest = lines
    fields = first.split(",")
    fields[-1] = repr(float(fields[-1]) + 1e-4)  # a probability off by more than 1e-5
    changed = tmp_path / "changed.csv"
    changed.write_text("\n".join([header, ",".join(fields), *rest]) + "\n")
    done = replay(cpp_build, "--golden", changed, folder, folder / "golden" / "stream_000.csv")
    assert done.returncode == 1 and "MISMATCH" in done.stderr


def test_load_errors_name_the_problem(bundles, cpp_build, tmp_path):
    done = replay(cpp_build, tmp_path / "nowhere", bundles["hydra"] / "golden" / "stream_000.csv")
    assert done.returncode == 2 and "manifest.json" in done.stderr
    done = replay(cpp_build, "--policy", "drop", bundles["hydra"],
                  bundles["hydra"] / "golden" / "stream_000.csv")
    assert done.returncode == 2 and "'skip', 'hold' or 'abstain'" in done.stderr
    broken = tmp_path / "broken"
    shutil.copytree(bundles["hydra"], broken)
    manifest = json.loads((broken / "manifest.json").read_text())
    del manifest["vote"]["kind"]
    manifest["model"]["graph"]["steps"][0]["n_kernels"] = "four"
    (broken / "manifest.json").write_text(json.dumps(manifest))
    done = replay(cpp_build, broken, broken / "golden" / "stream_000.csv")
    assert done.returncode == 2 and 'manifest.vote: the field "kind" is missing' in done.stderr
    manifest["vote"]["kind"] = "soft"
    (broken / "manifest.json").write_text(json.dumps(manifest))
    done = replay(cpp_build, broken, broken / "golden" / "stream_000.csv")
    assert done.returncode == 2 and (
        "manifest.model.graph.steps[0].n_kernels: expected an integer, got a string"
        in done.stderr)


def test_updates_allocate_nothing(cpp_build, bundles):
    """The counting-allocator and lock test (a ctest executable) on an exported bundle."""
    test = cpp_build / "skcontact-test-no-allocation"
    if not test.is_file():
        pytest.skip("the build has no tests (SKCONTACT_BUILD_TESTS=OFF)")
    done = subprocess.run([str(test), str(bundles["guarded"])], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.count("0 new/delete, 0 malloc/free, 0 mutex locks") == 6


# -- exit cascades (schema 2) --------------------------------------------------------------
def bundle_maker():
    """The script that writes the ctest bundles (its cascade and margin check are shared)."""
    path = cpp_dir() / "tests" / "make_test_bundle.py"
    spec = importlib.util.spec_from_file_location("make_test_bundle", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def cascades(contacts, streams, tmp_path_factory):
    """name: (fitted ExitCascade, its bundle): the ctest bundle's cascade, without and
    with its recall guard, on the 160 contacts, exported with the fresh streams."""
    X, y, groups = contacts
    maker = bundle_maker()
    root = tmp_path_factory.mktemp("cascades")
    out = {}
    for name, recall in (("cascade", None), ("guarded cascade", 0.8)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # few calibration recordings
            model = maker.exit_cascade(recall).fit(X, y, groups=groups)
        # no float32 rounding can flip a stop on these streams
        assert maker.rule_margin(model, streams) > maker.RULE_MARGIN
        out[name] = model, export_bundle(model, root / name.replace(" ", "_"), golden=streams)
    return out


@pytest.mark.parametrize("name", ["cascade", "guarded cascade"])
def test_the_cpp_runtime_decides_cascades_as_the_python_stream(name, cascades, streams,
                                                               cpp_build, tmp_path):
    """Every golden stream (clean and with bad samples) decided as the Python stream did:
    the same exits, classes, samples and probabilities, under every bad-sample policy."""
    model, folder = cascades[name]
    manifest = json.loads((folder / "manifest.json").read_text())
    assert (manifest["schema_version"], manifest["decision"]) == (2, "cascade")
    spec = manifest["cascade"]
    assert spec["threshold"] == model.threshold_ < 1  # early stops are possible
    assert (spec["guard_threshold"] is None) == (name == "cascade")
    assert_replays_the_golden_decisions(folder, cpp_build)
    goldens = sorted((folder / "golden").glob("decisions_*.csv"))
    exits = {row["exit"] for g in goldens for row in read_decisions_csv(g)} - {None}
    assert len(exits) >= 2, f"the golden decisions come from exits {exits} only"
    assert_the_other_policies_replay_equal(model, folder, streams[-1], cpp_build, tmp_path)


def test_a_schema_1_bundle_still_reads(bundles, cpp_build, tmp_path):
    """A one-classifier bundle written as schema 1 (no "decision") decides as before."""
    folder = tmp_path / "v1"
    shutil.copytree(bundles["guarded"], folder)
    manifest = json.loads((folder / "manifest.json").read_text())
    assert (manifest["schema_version"], manifest["decision"]) == (2, "vote")
    del manifest["decision"]
    manifest["schema_version"] = 1
    (folder / "manifest.json").write_text(json.dumps(manifest))
    assert_replays_the_golden_decisions(folder, cpp_build)


def edited(folder, tmp_path, edit):
    """A copy of the bundle with its manifest edited in place by ``edit(manifest)``."""
    copy = tmp_path / "edited"
    shutil.rmtree(copy, ignore_errors=True)
    shutil.copytree(folder, copy)
    manifest = json.loads((copy / "manifest.json").read_text())
    edit(manifest)
    (copy / "manifest.json").write_text(json.dumps(manifest))
    return copy


@pytest.mark.parametrize("edit, message", [
    (lambda m: m.update(schema_version=3), "reads schema versions 1 to 2, the bundle has 3"),
    (lambda m: m.update(decision="tree"), "manifest.decision: 'vote' or 'cascade' expected"),
    (lambda m: m["cascade"]["exits"][1]["vote"].update(early_stop=True),
     "manifest.cascade.exits[1].vote: a cascade exit's vote has no early rules"),
    (lambda m: m["cascade"]["exit_ms"].__setitem__(1, 55.0),
     "manifest.cascade.exits[1].decision_ms: equal to exit_ms[1] expected"),
    (lambda m: m["cascade"]["exits"][2]["schedule"].update(onset_index=30),
     "manifest.cascade.exits[2].schedule.onset_index: every exit's onset_index equal"),
    (lambda m: m["cascade"].update(threshold=0.0),
     "manifest.cascade.threshold: a number > 0 or null (never stop early) expected"),
    (lambda m: m["cascade"].update(guard_threshold=0.1),
     "manifest.cascade: guard_threshold, target_index and target_class are all null"),
    (lambda m: m.update(vote={"kind": "soft"}), "manifest.vote: null expected in a cascade"),
])
def test_a_broken_cascade_bundle_is_refused_naming_the_field(edit, message, cascades,
                                                             cpp_build, tmp_path):
    folder = edited(cascades["cascade"][1], tmp_path, edit)
    done = replay(cpp_build, folder, folder / "golden" / "stream_000.csv")
    assert done.returncode == 2 and message in done.stderr, done.stderr


def test_cascade_updates_allocate_nothing(cpp_build, cascades):
    """The counting-allocator test on a cascade bundle: nothing allocated per sample, and
    decisions at more than one exit, each no earlier than its exit's time."""
    test = cpp_build / "skcontact-test-no-allocation"
    if not test.is_file():
        pytest.skip("the build has no tests (SKCONTACT_BUILD_TESTS=OFF)")
    done = subprocess.run([str(test), str(cascades["guarded cascade"][1])],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.count("0 new/delete, 0 malloc/free, 0 mutex locks") == 6


def test_a_cascade_with_a_torchscript_exit_replays_equal(contacts, streams, cpp_build,
                                                         tmp_path):
    """A Hydra exit at 25 ms and a ConvTran exit at 50 ms (a TorchScript node, through
    libtorch): the golden decisions, and the runtime says it is not real-time safe."""
    check_torch("convtran", cpp_build)
    X, y, groups = contacts
    maker = bundle_maker()
    convtran = ConvTranClassifier(module__emb_size=4, module__dim_ff=16, max_epochs=2,
                                  batch_size=16, lr=1e-2, verbose=0, random_state=0)
    model = ExitCascade([decide_at(25, hydra(True), prefix=True, random_state=0),
                         decide_at(50, convtran, prefix=True, random_state=0)],
                        cv=0.5, max_excess_error=0.2, confidence=0.8,
                        thresholds=maker.CASCADE_THRESHOLDS, random_state=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # few calibration recordings
        model.fit(X, y, groups=groups)
    assert maker.rule_margin(model, streams) > maker.RULE_MARGIN
    folder = export_bundle(model, tmp_path / "bundle", golden=streams)
    exits = json.loads((folder / "manifest.json").read_text())["cascade"]["exits"]
    assert [e["model"]["realtime_safe"] for e in exits] == [True, False]
    decided_at = {row["exit"] for g in sorted((folder / "golden").glob("decisions_*.csv"))
                  for row in read_decisions_csv(g)}
    assert 1 in decided_at  # the TorchScript exit decides some contacts
    assert_replays_the_golden_decisions(folder, cpp_build)
    done = replay(cpp_build, folder, folder / "golden" / "stream_000.csv")
    assert done.stdout.split()[-1] == "0"  # realtime_safe 0: libtorch allocates
