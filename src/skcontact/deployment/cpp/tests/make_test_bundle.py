"""Write ``data/hydra_bundle``: the small bundle the ctest tests replay.

A graded Hydra (soft vote over the 9 sliding windows that end 35-75 ms after the onset),
fitted on 100 contacts of the built-in training split, exported with two short streams
written here (200 samples, two contacts, values to 4 decimals so that the files stay
small): a clean one and a copy with bad samples
(:func:`skcontact.deployment.with_bad_samples`). The bundle's goldens replay the bad
stream with the bundle's policy ("hold"); the decisions of "skip" and "abstain" are added
to the manifest's ``golden`` list, made by :class:`StreamingClassifier` as the exporter's.

Run from the repository: ``python src/skcontact/deployment/cpp/tests/make_test_bundle.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

N_SAMPLES = 200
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


def main(folder: Path) -> None:
    from skcontact.classifiers.convolution_based import (
        HydraClassifier,
        default_hydra_head,
        with_temperature,
    )
    from skcontact.datasets import load_panda_contacts
    from skcontact.deployment import (
        StreamingClassifier,
        export_bundle,
        with_bad_samples,
        write_decisions_csv,
    )
    from skcontact.presets import decide_at

    data = load_panda_contacts("train")
    chosen = np.sort(np.random.default_rng(0).choice(len(data.y), 100, replace=False))
    hydra = HydraClassifier(n_kernels=4, n_groups=8, random_state=0,
                            head=with_temperature(default_hydra_head()))
    model = decide_at(75, hydra, random_state=0).fit(
        data.X[chosen], np.asarray(data.y)[chosen], groups=np.asarray(data.groups)[chosen])
    clean = short_stream()
    bad = with_bad_samples(clean)
    export_bundle(model, folder, golden=[clean, bad])
    manifest = json.loads((folder / "manifest.json").read_text())
    for policy in ("skip", "abstain"):
        name = f"golden/decisions_{len(manifest['golden']):03d}.csv"
        decisions = StreamingClassifier(model, on_bad_sample=policy).replay(bad)
        write_decisions_csv(folder / name, decisions, len(manifest["classes"]))
        manifest["golden"].append({"stream": "golden/stream_001.csv", "decisions": name,
                                   "policy": policy, "note": "the bad stream, another policy"})
    (folder / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")


if __name__ == "__main__":
    main(Path(__file__).resolve().parent / "data" / "hydra_bundle")
