"""Pretrain on simulated recordings, fine-tune on a few "real" ones with warm_start.

Real contacts are expensive to record; simulated ones are not. This script pretrains the
paper's GRU pipeline on the built-in simulated training split (85 recordings), then
continues training the same weights (skorch's ``warm_start=True``) on a small "real" set,
and compares it with the pretrained model alone and with the same network trained from
scratch on the small set only.

The "real" set stands in for your robot's recordings: freshly simulated runs with another
seed and the object placements of the test catalogue (which the pretraining never saw),
written in the published raw layout and read back the way real recordings are
(``write_recording`` -> ``read_dataset`` -> ``extract_contacts``). Without MuJoCo, a few
recordings of the built-in test split stand in instead. All three models are scored on
the built-in test recordings (those not used for fine-tuning).

    python examples/sim_to_real.py [--quick]
"""

import argparse
import copy
import tempfile
import time

import numpy as np
import torch

from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
from skcontact.datasets import extract_contacts, load_panda_contacts, read_dataset


def pipeline(epochs, seed=0):
    """The paper's GRU (3 x 40) on sliding windows (Δoffset 15 ms, Δstep 4), hard N_p 15."""
    return ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4),
        estimator=GRUClassifier(max_epochs=epochs, patience=10, verbose=0),
        vote=MajorityVote(kind="hard", n_predictions=15),
        random_state=seed,
    )


def fine_tune(pretrained, X, y, epochs, lr):
    """Continue training a fitted ContactClassifier's network on new contacts.

    ``ContactClassifier.fit`` starts from fresh weights (it clones its estimator), so the
    fine-tuning goes to the fitted network ``estimator_`` directly: the new contacts are
    cut into the same windows, labelled with the classifier's class indices, and the net
    trains on with ``warm_start=True`` (every epoch on all new windows: too few contacts
    to hold some out for early stopping).
    """
    model = copy.deepcopy(pretrained)
    windows, contact = model.windows_.transform_with_index(X)
    labels = np.searchsorted(model.classes_, np.asarray(y)[contact])
    net = model.estimator_
    net.set_params(warm_start=True, max_epochs=epochs, lr=lr, train_split=None, patience=None)
    net.initialize_callbacks()  # no validation data: drop the early-stopping callback
    net.fit(windows, labels)
    return model


def real_contacts(n_per_class, seed, fallback, n_passes=4):
    """A small "real" set: simulated, written in the raw layout and read back."""
    try:
        from skcontact.datasets import write_recording
        from skcontact.simulation import simulate_recordings
    except ImportError:  # no MuJoCo
        return fallback(), "recordings of the built-in test split (MuJoCo not installed)"
    recordings = simulate_recordings(n_per_class, split="test", random_state=seed,
                                     n_passes=n_passes, n_jobs=1, progress=False)
    with tempfile.TemporaryDirectory() as root:
        for k, recording in enumerate(recordings):
            write_recording(recording, f"{root}/rawData/run-{k:03d}")
        contacts = extract_contacts(read_dataset(root, "rawData"))
    return contacts, (f"{len(recordings)} freshly simulated recordings (seed {seed}, test "
                      "placements), through the raw layout")


def main(quick: bool = False):
    if quick:
        torch.set_num_threads(1)  # tiny nets on a busy machine: one thread is much faster
    pre_epochs, tune_epochs, n_per_class = (1, 1, 1) if quick else (40, 15, 3)
    sim, test = load_panda_contacts("train"), load_panda_contacts("test")
    if quick:
        sim = sim.sample_recordings(3, random_state=0)

    # the "real" fine-tuning set; fallback: the first n_per_class test recordings per class
    first = np.concatenate([np.unique(test.groups[test.y == c])[:n_per_class]
                            for c in np.unique(test.y)])
    start = time.perf_counter()
    real, source = real_contacts(n_per_class, seed=2025, n_passes=2 if quick else 4,
                                 fallback=lambda: test.subset(np.isin(test.groups, first)))
    if "built-in test" in source:
        test = test.subset(~np.isin(test.groups, first))
    if quick:
        test = test.sample_recordings(2, random_state=0)
    print(f"pretraining set: {len(sim)} simulated contacts of "
          f"{len(np.unique(sim.groups))} recordings")
    print(f"'real' set: {len(real)} contacts of {source} "
          f"({time.perf_counter() - start:.0f} s)")
    print(f"evaluation: {len(test)} contacts of {len(np.unique(test.groups))} built-in test "
          "recordings")

    start = time.perf_counter()
    pretrained = pipeline(pre_epochs).fit(sim.X, sim.y, groups=sim.groups)
    print(f"\npretrained on simulation: {len(pretrained.estimator_.history)} epochs, "
          f"{time.perf_counter() - start:.0f} s")
    start = time.perf_counter()
    tuned = fine_tune(pretrained, real.X, real.y, epochs=tune_epochs, lr=1e-3)
    print(f"fine-tuned with warm_start: {tune_epochs} more epochs on {len(real)} contacts, "
          f"{time.perf_counter() - start:.0f} s (history now "
          f"{len(tuned.estimator_.history)} epochs)")
    start = time.perf_counter()
    scratch = pipeline(pre_epochs + tune_epochs)
    scratch.set_params(validation_fraction=None)  # as few contacts as the fine-tuning
    scratch.fit(real.X, real.y, groups=real.groups)
    print(f"from scratch on the 'real' set only: {len(scratch.estimator_.history)} epochs, "
          f"{time.perf_counter() - start:.0f} s")

    print(f"\ntest accuracy over {len(test)} contacts:")
    for name, model in [("pretrained on simulation only", pretrained),
                        ("pretrained + fine-tuned", tuned),
                        ("trained from scratch on the small set", scratch)]:
        print(f"  {name:40s} {model.score(test.X, test.y):.3f}")
    return pretrained, tuned, scratch


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="a few recordings, 1 epoch each (smoke test)")
    main(parser.parse_args().quick)
