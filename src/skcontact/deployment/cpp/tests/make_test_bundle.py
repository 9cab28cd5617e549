"""Write ``data/hydra_bundle`` and ``data/cascade_bundle``: the small bundles the ctest
tests replay.

``hydra_bundle``: a graded Hydra (soft vote over the 9 sliding windows that end 35-75 ms
after the onset), fitted on 100 contacts of the built-in training split, exported with two
short streams written here (200 samples, two contacts, values to 4 decimals so that the
files stay small): a clean one and a copy with bad samples
(:func:`skcontact.deployment.with_bad_samples`). The bundle's goldens replay the bad
stream with the bundle's policy ("hold"); the decisions of "skip" and "abstain" are added
to the manifest's ``golden`` list, made by :class:`StreamingClassifier` as the exporter's.

``cascade_bundle``: an :class:`~skcontact.cascade.ExitCascade` of graded Hydras at 25 and
50 ms (the whole prefix) and 75 ms (the 9 sliding windows), fitted on half of the
recordings of 160 training contacts and calibrated on the other half with a recall guard
on ``human``; the same streams and policies.
The exits' vote scores on the streams keep at least :data:`RULE_MARGIN` from the rule's
thresholds (checked here), so that no float32 rounding can flip a stop.

Run from the repository: ``python src/skcontact/deployment/cpp/tests/make_test_bundle.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

N_SAMPLES = 200
#: The stopping thresholds the test cascade may pick, and the distance its exits' scores
#: keep from the chosen one and from the guard threshold.
CASCADE_THRESHOLDS = (0.95, 0.9, 0.8, 0.7, 0.6)
RULE_MARGIN = 1e-4
ONSETS = (50, 130)
CONTACT_SAMPLES = 40


def short_stream(seed: int = 0) -> dict:
    """Smooth joint signals with two contacts that push the torques and tracking errors."""
    from skcontact.datasets import SIGNALS

    rng = np.random.default_rng(seed)
    t = np.arange(N_SAMPLES) * 0.005
    contact = np.zeros(N_SAMPLES, dtype=bool)
    push = np.zeros(N_SAMPLES)
    for onset in ONSETS:
        contact[onset:onset + CONTACT_SAMPLES] = True
        push[onset:onset + CONTACT_SAMPLES] = np.sin(
            np.linspace(0, np.pi, CONTACT_SAMPLES)) * (1.0 + onset / 100)
    stream = {"time": np.round(1.0 + t, 4), "contact": contact}
    for i, name in enumerate(SIGNALS):
        phase = rng.uniform(0, 2 * np.pi, size=7)
        base = np.sin(2 * np.pi * 0.5 * t[:, None] + phase) * (5.0 if "tau" in name else 0.2)
        bump = push[:, None] * (8.0 if "tau" in name else 0.01) * (i % 3 + 1)
        stream[name] = np.round(base + bump + rng.normal(scale=0.01, size=(N_SAMPLES, 7)), 4)
    return stream


def training_contacts(n: int):
    """n contacts of the built-in training split (X, y, groups)."""
    from skcontact.datasets import load_panda_contacts

    data = load_panda_contacts("train")
    chosen = np.sort(np.random.default_rng(0).choice(len(data.y), n, replace=False))
    return data.X[chosen], np.asarray(data.y)[chosen], np.asarray(data.groups)[chosen]


def graded_hydra():
    from skcontact.classifiers.convolution_based import (
        HydraClassifier,
        default_hydra_head,
        with_temperature,
    )

    return HydraClassifier(n_kernels=4, n_groups=8, random_state=0,
                           head=with_temperature(default_hydra_head()))


def write_bundle(model, folder: Path) -> None:
    """Export with the two short streams; add the bad stream's skip and abstain goldens."""
    from skcontact.deployment import (
        StreamingClassifier,
        export_bundle,
        with_bad_samples,
        write_decisions_csv,
    )

    clean = short_stream()
    bad = with_bad_samples(clean)
    export_bundle(model, folder, golden=[clean, bad])
    manifest = json.loads((folder / "manifest.json").read_text())
    for policy in ("skip", "abstain"):
        name = f"golden/decisions_{len(manifest['golden']):03d}.csv"
        decisions = StreamingClassifier(model, on_bad_sample=policy).replay(bad)
        write_decisions_csv(folder / name, decisions, len(manifest["classes"]),
                            exits=manifest["decision"] == "cascade")
        manifest["golden"].append({"stream": "golden/stream_001.csv", "decisions": name,
                                   "policy": policy, "note": "the bad stream, another policy"})
    (folder / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")


def rule_margin(cascade, streams) -> float:
    """The smallest distance of an exit's vote scores on the streams (each exit streamed
    alone) from the cascade's threshold and guard threshold."""
    from skcontact.deployment import StreamingClassifier

    target = list(cascade.classes_).index(cascade.target_class)
    margins = []
    for exit_ in cascade.exits_:
        for stream in streams:
            for d in StreamingClassifier(exit_).replay(stream):
                margins.append(abs(d.proba.max() - cascade.threshold_))
                if cascade.guard_threshold_ is not None:
                    margins.append(abs(d.proba[target] - cascade.guard_threshold_))
    return min(margins)


def main(folder: Path) -> None:
    from skcontact.presets import decide_at

    X, y, groups = training_contacts(100)
    write_bundle(decide_at(75, graded_hydra(), random_state=0).fit(X, y, groups=groups),
                 folder)


def exit_cascade(recall=None):
    """Graded Hydras at 25 and 50 ms (the whole prefix) and at 75 ms (9 sliding windows,
    soft vote), calibrated on half of the recordings (unfitted)."""
    from skcontact.cascade import ExitCascade
    from skcontact.presets import decide_at

    exits = [decide_at(25, graded_hydra(), prefix=True, random_state=0),
             decide_at(50, graded_hydra(), prefix=True, random_state=0),
             decide_at(75, graded_hydra(), random_state=0)]
    return ExitCascade(exits, cv=0.5, max_excess_error=0.2, confidence=0.8,
                       thresholds=CASCADE_THRESHOLDS, recall=recall, random_state=0)


def main_cascade(folder: Path) -> None:
    import warnings

    from skcontact.deployment import with_bad_samples

    X, y, groups = training_contacts(160)  # enough human recordings for the guard
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # few calibration recordings
        cascade = exit_cascade(recall=0.8).fit(X, y, groups=groups)
    clean = short_stream()
    margin = rule_margin(cascade, [clean, with_bad_samples(clean)])
    assert margin > RULE_MARGIN, f"an exit's score lies {margin:.2g} from the rule's thresholds"
    write_bundle(cascade, folder)


if __name__ == "__main__":
    data = Path(__file__).resolve().parent / "data"
    main(data / "hydra_bundle")
    main_cascade(data / "cascade_bundle")
