"""Quick start: train the paper's pipeline on the built-in data set, test it, save it.

Loads the built-in simulated Panda contacts (85 training and 40 test recordings), fits a
ContactClassifier — ConvTran windows classifier, sliding windows Δoffset 15 ms, hard vote
over N_p = 15 predictions — on the training recordings (early stopping on held-out
recordings, one progress row per epoch), scores it per contact on the test recordings,
and saves it with ``skcontact.save`` and loads it back.

    python examples/quickstart.py [--quick]
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

import skcontact
from skcontact import ContactClassifier, ContactWindows, ConvTranClassifier
from skcontact.datasets import load_panda_contacts
from skcontact.evaluation import per_class_table


def main(quick: bool = False):
    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    epochs = 200  # ConvTranClassifier's cap: early stopping ends the fit well before it
    if quick:  # 2 recordings per class, 1 epoch: checks that everything runs
        torch.set_num_threads(1)
        train = train.sample_recordings(2, random_state=0)
        test = test.sample_recordings(2, random_state=0)
        epochs = 1
    print(f"train: {train}")
    print(f"test:  {test}")

    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4),  # the paper's best: step 1 (4x slower)
        # the package's training defaults (lr 3e-3, batch 256) converge 2.4x faster than
        # the paper's lr 1e-4, batch 512 (benchmarks/results/defaults.md)
        estimator=ConvTranClassifier(max_epochs=epochs, verbose=1),
        random_state=0,
    )
    start = time.perf_counter()
    clf.fit(train.X, train.y, groups=train.groups)
    print(f"fitted on {clf.n_training_windows_} windows of {len(train)} contacts in "
          f"{time.perf_counter() - start:.0f} s ({len(clf.estimator_.history)} epochs)")

    predicted = clf.predict(test.X)
    print(f"test accuracy: {np.mean(predicted == test.y):.3f} over {len(test)} contacts")
    print(per_class_table(test.y, predicted).round(3).to_string())
    print(f"decision latency: {clf.decision_latency_ms():.0f} ms after the onset + model time")

    path = skcontact.save(clf, Path(tempfile.mkdtemp()) / "contact-model.skc")
    again = skcontact.load(path)
    same = np.array_equal(again.predict_proba(test.X), clf.predict_proba(test.X))
    print(f"saved to {path} ({path.stat().st_size / 1024:.0f} KiB) and loaded back: "
          f"{'identical' if same else 'DIFFERENT'} predictions")
    return clf


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="6 training recordings, 1 epoch (smoke test)")
    main(parser.parse_args().quick)
