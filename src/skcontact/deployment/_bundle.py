"""The deployment bundle: everything a runtime outside Python needs to decide as the stream.

:func:`export_bundle` writes a folder (``docs/bundle-schema.md``, schema version
:data:`BUNDLE_SCHEMA_VERSION`): ``manifest.json`` (channels, sampling, onset rule, decision
schedule, vote with a recall guarantee's threshold, bad-sample policy, the model graph),
``weights.bin`` (the graph's arrays), ``model.onnx`` (the whole window model),
``model.pt`` (TorchScript of the graph nodes a native runtime cannot compute, if any) and
``golden/`` (input streams and the decisions :class:`StreamingClassifier` made on them).
An exit cascade's bundle (``"decision": "cascade"``) holds each exit's schedule, vote and
model graph (its arrays in the one ``weights.bin``, its ONNX in ``exit_K.onnx``) and the
cascade's rule.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from ..choices import ON_BAD_SAMPLE
from ..datasets.channels import DEFAULT_FEATURES, ERRORS, N_JOINTS, check_features
from ._contract import deployment_spec
from ._export import GuaranteeLostWarning, export_onnx
from ._graph import RuntimeGraph, iter_nodes, model_graph
from ._stream_csv import stream_arrays, write_decisions_csv, write_stream_csv
from ._streaming import StreamingClassifier

BUNDLE_SCHEMA = "skcontact-bundle"
#: Version of the manifest's layout (``docs/bundle-schema.md``).
BUNDLE_SCHEMA_VERSION = 2
#: Seed of the default golden recordings: no spec of the built-in data sets uses it.
GOLDEN_SEED = 20261225
#: (motion, object class) of each default golden recording, at a setup of no catalogue.
GOLDEN_RECORDINGS = (("a2", "human"), ("b11", "pvc"), ("c4", "aluminium"))
#: Contacts (passes) per default golden recording: the second checks the re-arming.
GOLDEN_PASSES = 2
#: The robot's own state rate (libfranka's control loop) a bundle assumes by default.
ROBOT_RATE_HZ = 1000.0
_FILES = ("manifest.json", "weights.bin", "model.onnx")


def golden_recordings(random_state=GOLDEN_SEED) -> list:
    """Freshly simulated recordings no built-in data set holds: one per
    :data:`GOLDEN_RECORDINGS` entry, each at a setup of no catalogue
    (:func:`~skcontact.simulation.disjoint_setups`), :data:`GOLDEN_PASSES` contacts each.

    Needs MuJoCo (``pip install ".[sim]"``); about a second per recording.

    Examples
    --------
    >>> recs = golden_recordings()  # doctest: +SKIP
    >>> [r.label for r in recs]  # doctest: +SKIP
    ['human', 'pvc', 'aluminium']
    """
    from ..simulation import disjoint_setups, simulate_recording

    recordings = []
    for i, (motion, label) in enumerate(GOLDEN_RECORDINGS):
        setup = disjoint_setups(motion, 1, random_state=[random_state, i])[0]
        recordings.append(simulate_recording(
            motion, setup, label, random_state=np.random.SeedSequence([random_state, i]),
            n_passes=GOLDEN_PASSES))
    return recordings


def with_bad_samples(stream: dict) -> dict:
    """A copy of a stream with three bad samples: a NaN (``q`` of joint 1 at the sample
    after the first onset), a repeated time stamp (two samples before the last onset) and
    a gap of 3 samples (those from two after the last onset on are removed).

    Raises
    ------
    ValueError
        If the stream has no contact with room for them.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.datasets import SIGNALS
    >>> n = 30
    >>> stream = {"time": np.arange(n) * 0.005, "contact": np.arange(n) >= 10,
    ...           **{s: np.zeros((n, 7)) for s in SIGNALS}}
    >>> bad = with_bad_samples(stream)
    >>> len(bad["time"]), bool(np.isnan(bad["q"][11, 0])), bool(bad["time"][8] == bad["time"][7])
    (27, True, True)
    """
    contact = np.asarray(stream["contact"], dtype=bool)
    onsets = np.flatnonzero(contact & ~np.concatenate([[False], contact[:-1]]))
    if onsets.size == 0 or onsets[0] < 1 or onsets[-1] < 3 or onsets[-1] + 5 > contact.size:
        raise ValueError("with_bad_samples needs a stream with a contact at least 3 samples "
                         "after its start and 5 before its end")
    first, last = int(onsets[0]), int(onsets[-1])
    out = {name: np.array(value, copy=True) for name, value in stream.items()}
    out["q"][first + 1, 0] = np.nan
    out["time"][last - 2] = out["time"][last - 3]
    keep = np.ones(contact.size, dtype=bool)
    keep[last + 2 : last + 5] = False
    return {name: value[keep] for name, value in out.items()}


def _channel_definition(features, n_channels: int) -> list[dict]:
    features = check_features(features)
    if N_JOINTS * len(features) != n_channels:
        raise ValueError(
            f"features={features} make {N_JOINTS * len(features)} channels, but the model "
            f"takes {n_channels}: pass the features it was trained on")
    definition = []
    for name in features:
        plus, minus = ERRORS.get(name, (name, None))
        definition += [{"name": f"{name}_{j}", "plus": plus, "minus": minus, "joint": j}
                       for j in range(1, N_JOINTS + 1)]
    return definition


def _sampling(schedule, robot_rate_hz) -> dict:
    rate = float(schedule.sampling_rate)
    decimation = float(robot_rate_hz) / rate
    if not (decimation >= 1 and abs(decimation - round(decimation)) < 1e-9):
        raise ValueError(f"robot_rate_hz={robot_rate_hz!r} must be a whole multiple of the "
                         f"model's rate, {rate:g} Hz")
    return {"rate_hz": rate, "period_ms": schedule.period_ms,
            "robot_rate_hz": float(robot_rate_hz), "decimation": round(decimation)}


def _vote(spec) -> dict:
    vote = spec.vote
    rules = vote.check_rules(len(spec.classes), spec.classes)
    priority = rules.priority
    return {"kind": vote.kind, "n_predictions": int(spec.schedule.n_windows),
            "early_stop": rules.early_stop, "confidence": rules.confidence,
            "min_predictions": rules.min_predictions, "priority_class": priority,
            "priority_threshold": None if priority is None else rules.priority_threshold}


def _guarantee(spec) -> dict | None:
    if spec.guarantee is None:
        return None
    guarantee = dict(spec.guarantee)
    target = guarantee["target_class"]
    guarantee["target_index"] = int(np.flatnonzero(spec.classes == target)[0])
    guarantee["target_class"] = str(target)
    return guarantee


def _model(spec, built: RuntimeGraph, directory: Path, onnx: str) -> dict:
    """Add the spec's window model to ``built`` and write its ONNX file as ``onnx``; the
    manifest's model object (its ``arrays`` filled in by :func:`_write_weights`)."""
    before = set(built.arrays)
    graph, _ = model_graph(spec.module(), spec.input_shape, built)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GuaranteeLostWarning)  # the manifest carries it
        export_onnx(spec, directory / onnx, dynamo=False)
    n_channels, length = spec.input_shape
    return {"n_channels": n_channels, "length": length, "n_classes": len(spec.classes),
            "realtime_safe": all(n["op"] != "torchscript" for n in iter_nodes(graph)),
            "graph": graph, "arrays": [name for name in built.arrays if name not in before],
            "onnx": onnx}


def _write_weights(built: RuntimeGraph, models, directory: Path) -> None:
    """Write weights.bin and the TorchScript files; each model's ``arrays`` becomes its
    part of the table (dtype, shape, offset)."""
    table, weights = built.layout()
    (directory / "weights.bin").write_bytes(weights)
    for file, data in built.scripted.items():
        (directory / file).write_bytes(data)
    for model in models:
        model["arrays"] = {name: table[name] for name in model["arrays"]}


def _json_threshold(value: float) -> float | None:
    """λ as JSON: null for "never stop early" (inf)."""
    return None if np.isinf(value) else float(value)


def _cascade_section(spec) -> dict:
    """The manifest's ``cascade`` (the exits' models added by :func:`_write_models`)."""
    rule, statement = spec.rule, spec.guarantee
    target = statement.get("target_class")
    return {
        "exit_ms": [float(ms) for ms in spec.exit_ms],
        "threshold": _json_threshold(rule.threshold),
        "guard_threshold": rule.guard_threshold, "target_index": rule.target_index,
        "target_class": None if rule.target_index is None else str(target),
        "recall": statement.get("recall") if rule.target_index is not None else None,
        "confidence": statement.get("confidence"),
        "max_excess_error": statement.get("max_excess_error"),
        "n_calibration_recordings": statement.get("n_calibration_recordings"),
        "exits": [{"decision_ms": float(ms), "schedule": _schedule(exit_spec.schedule),
                   "vote": _vote(exit_spec)}
                  for ms, exit_spec in zip(spec.exit_ms, spec.exits, strict=True)],
    }


def _write_models(spec, manifest: dict, directory: Path) -> None:
    """Write the window model(s): weights.bin, the ONNX file(s), any TorchScript files;
    fill the manifest's ``model`` (one classifier) or each exit's ``model``."""
    built = RuntimeGraph()
    if manifest["decision"] == "vote":
        models = [_model(spec, built, directory, "model.onnx")]
        manifest["model"] = models[0]
    else:
        models = []
        for k, (exit_spec, entry) in enumerate(zip(spec.exits, manifest["cascade"]["exits"],
                                                   strict=True)):
            built.prefix = f"exit{k}/"
            models.append(_model(exit_spec, built, directory, f"exit_{k}.onnx"))
            entry["model"] = models[-1]
    _write_weights(built, models, directory)


def _schedule(schedule) -> dict:
    return {name: int(getattr(schedule, name))
            for name in ("length", "offset", "step", "n_windows", "onset_index")}


def _unavailable_reason(spec) -> str | None:
    """Why a window model of the spec (any exit's) cannot be exported, None if all can."""
    if spec.decision != "cascade":
        return spec.unavailable_reason()
    for k, exit_spec in enumerate(spec.exits):
        reason = exit_spec.unavailable_reason()
        if reason is not None:
            return f"exit {k} ({exit_spec.owner}): {reason}"
    return None


def _given_streams(golden, period_ms: float) -> list[tuple[dict, tuple[str, ...], str]]:
    streams = []
    for i, given in enumerate(golden):
        stream = given if isinstance(given, dict) else stream_arrays(given)
        steps = np.diff(np.asarray(stream["time"], dtype=np.float64)) * 1000.0
        median = float(np.nanmedian(steps)) if steps.size else period_ms
        if not abs(median - period_ms) <= 0.01 * period_ms:
            raise ValueError(f"golden stream {i} has a median sampling period of {median:g} "
                             f"ms; the model's is {period_ms:g} ms: give streams at the "
                             "model's rate")
        streams.append((stream, (), "given stream"))
    return streams


def _golden_streams(golden, random_state, period_ms) -> list[tuple[dict, tuple[str, ...], str]]:
    """(stream arrays, policies to replay it with, note) of each golden stream."""
    if golden is not None:
        return _given_streams(golden, period_ms)
    try:
        recordings = golden_recordings(random_state)
    except ImportError as error:
        raise ImportError(f"the default golden streams are simulated ({error}); pass "
                          "golden=[recordings] or golden=[] (none)") from None
    streams = [(stream_arrays(r), (), f"simulated {r.label} recording ({r.motion}, a setup "
                f"of no catalogue), clean") for r in recordings]
    bad = with_bad_samples(streams[0][0])
    return [*streams, (bad, ON_BAD_SAMPLE, "the first stream with a NaN sample, a repeated "
                       "time stamp and a 3-sample gap")]


def _write_golden(directory: Path, spec, streams, settings: dict) -> list[dict]:
    cascade = spec.decision == "cascade"
    folder = directory / "golden"
    folder.mkdir()
    first = StreamingClassifier(spec, **settings)
    entries = []
    for s, (stream, policies, note) in enumerate(streams):
        name = f"golden/stream_{s:03d}.csv"
        write_stream_csv(directory / name, stream)
        for policy in policies or (settings["on_bad_sample"],):
            replayer = StreamingClassifier(spec, **{**settings, "on_bad_sample": policy},
                                           backend=first.backend)
            decisions = f"golden/decisions_{len(entries):03d}.csv"
            write_decisions_csv(directory / decisions, replayer.replay(stream),
                                len(spec.classes), exits=cascade)
            entries.append({"stream": name, "decisions": decisions, "policy": policy,
                            "note": note})
    return entries


def _prepare(directory) -> Path:
    """The bundle's folder: new, empty, or a previous bundle's (whose files go)."""
    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise ValueError(f"{directory} is a file; export_bundle writes a folder")
    if directory.is_dir() and any(directory.iterdir()):
        if not (directory / "manifest.json").is_file():
            raise ValueError(f"{directory} is neither empty nor a bundle (no manifest.json): "
                             "export_bundle writes into a new or empty folder")
        for path in [*(directory / f for f in _FILES), *directory.glob("model*.pt"),
                     *directory.glob("exit_*.onnx"),
                     *(directory / "golden").glob("*.csv")]:
            path.unlink(missing_ok=True)
        if (directory / "golden").is_dir():
            (directory / "golden").rmdir()
    directory.mkdir(parents=True, exist_ok=True)
    return directory


def export_bundle(model, directory, *, golden=None, features=DEFAULT_FEATURES,
                  on_bad_sample="hold", time_tolerance=0.5, max_contact_ms=10_000.0,
                  robot_rate_hz=ROBOT_RATE_HZ, random_state=GOLDEN_SEED) -> Path:
    """Write a deployment bundle: the whole decision of a fitted contact classifier, for a
    runtime outside Python (``docs/bundle-schema.md``).

    Parameters
    ----------
    model : fitted contact classifier, DeploymentSpec or CascadeSpec
        Anything :func:`deployment_spec` takes whose spec has a window module: a
        ContactClassifier (on a network, Hydra, MiniRocket, MultiRocket), an
        AugmentedClassifier, a SeedEnsemble, a ChannelScaler pipeline, a RecallGuarantee
        (its threshold in the vote's priority rule and the manifest's ``guarantee``), an
        :class:`~skcontact.cascade.ExitCascade` whose every exit has one (the manifest's
        ``cascade``: the exits, the rule with its guard, the calibration's statement).
    directory : str or Path
        The bundle's folder: new, empty, or a previous bundle's (replaced).
    golden : sequence of Recording or stream mappings, or None
        Streams to write with the decisions the Python stream makes on them (at the
        model's rate). None: :func:`golden_recordings` (simulated, needs MuJoCo) and a
        copy of the first with bad samples (:func:`with_bad_samples`), replayed with
        every bad-sample policy. ``[]``: none.
    features : sequence of str, default=("tau_J", "e", "de")
        The feature blocks of the model's channels (:class:`StreamingClassifier`).
    on_bad_sample, time_tolerance, max_contact_ms
        The stream's bad-sample settings (:class:`StreamingClassifier`), written to the
        manifest and used for the golden decisions.
    robot_rate_hz : float, default=1000
        Rate of the robot's state stream; a whole multiple of the model's rate.
    random_state : int, default=GOLDEN_SEED
        Seed of the default golden recordings.

    Returns
    -------
    Path
        The folder.

    Raises
    ------
    TypeError
        If the model (or an exit of a cascade) has no window module (naming it and why).
    ValueError
        For features that do not make the model's channels, a robot rate that is no
        multiple of the model's, golden streams at another rate than the model's, a
        folder that is neither empty nor a bundle, or an invalid stream setting.

    Examples
    --------
    >>> import json, tempfile
    >>> import numpy as np
    >>> from skcontact import ContactClassifier, ContactWindows
    >>> from skcontact.classifiers.convolution_based import HydraClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(12, 21, 100)).astype("float32")
    >>> y = np.tile(["human", "pvc"], 6)
    >>> clf = ContactClassifier(windows=ContactWindows(mode="fixed"),
    ...                         estimator=HydraClassifier(n_kernels=2, n_groups=4,
    ...                                                   random_state=0)).fit(X, y)
    >>> folder = export_bundle(clf, tempfile.mkdtemp() + "/bundle", golden=[])
    >>> manifest = json.loads((folder / "manifest.json").read_text())
    >>> manifest["classes"], manifest["model"]["realtime_safe"], manifest["vote"]["kind"]
    (['human', 'pvc'], True, 'hard')
    >>> manifest["schema_version"], manifest["decision"]
    (2, 'vote')
    """
    from .. import __version__

    spec = deployment_spec(model)
    cascade = spec.decision == "cascade"
    reason = _unavailable_reason(spec)
    if reason is not None:
        raise TypeError(f"export_bundle cannot export {spec.owner}: {reason}")
    settings = {"features": check_features(features), "on_bad_sample": on_bad_sample,
                "time_tolerance": time_tolerance, "max_contact_ms": max_contact_ms}
    StreamingClassifier(spec, backend=lambda x: x, **settings)  # checks the settings
    manifest = {
        "schema": BUNDLE_SCHEMA, "schema_version": BUNDLE_SCHEMA_VERSION,
        "skcontact_version": __version__, "owner": spec.owner,
        "classes": [str(c) for c in spec.classes],
        "channels": {"features": list(settings["features"]),
                     "n_channels": int(spec.n_features_in),
                     "definition": _channel_definition(features, int(spec.n_features_in))},
        "sampling": _sampling((spec.exits[0] if cascade else spec).schedule, robot_rate_hz),
        "onset": {"rule": "flag", "rearm": "flag_off"},
        "decision": "cascade" if cascade else "vote",
        "schedule": None if cascade else _schedule(spec.schedule),
        "vote": None if cascade else _vote(spec),
        "guarantee": None if cascade else _guarantee(spec),
        "bad_samples": {"policy": on_bad_sample, "time_tolerance": float(time_tolerance),
                        "max_contact_ms": None if max_contact_ms is None
                        else float(max_contact_ms)},
    }
    if cascade:
        manifest["model"], manifest["cascade"] = None, _cascade_section(spec)
    streams = _golden_streams(golden, random_state, spec.period_ms)  # checked first
    directory = _prepare(directory)
    _write_models(spec, manifest, directory)
    manifest["golden"] = _write_golden(directory, spec, streams, settings)
    (directory / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    return directory
