"""Bring your own data: contact segments as numpy arrays in, one label per contact out.

Any robot works as long as each contact becomes a segment of shape
(n_channels, n_timepoints) with the onset at a known index. Here we fabricate 60 contacts
of a 7-joint arm (21 channels: tau_J, e, de) whose torque response differs by class (a
slow rise for a human, ringing for a PVC tube, a spike and bounce for aluminium), fit the
paper's pipeline with a small GRU, and score it on held-out recordings.

    python examples/own_arrays.py [--quick]
"""

import argparse

import numpy as np
from sklearn.model_selection import GroupShuffleSplit

from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote


def fabricate_contacts(n_recordings=20, per_recording=3, seed=0):
    """(n, 21, 100) segments with the onset at index 40, labels and recording ids."""
    rng = np.random.default_rng(seed)
    classes = np.array(["aluminium", "human", "pvc"])
    t = np.arange(100) - 40
    X, y, groups = [], [], []
    for recording in range(n_recordings):
        label = recording % 3
        for _ in range(per_recording):
            segment = rng.normal(scale=0.05, size=(21, 100))
            after = np.clip(t, 0, None) * 5.0  # ms since onset
            if classes[label] == "human":  # soft tissue: slow, smooth rise
                force = 1 - np.exp(-after / 40.0)
            elif classes[label] == "pvc":  # stiff tube on a compliant stand: ringing
                force = 1 - np.exp(-after / 5.0) * np.cos(after / 8.0)
            else:  # aluminium: impact spike, bounce, re-contact
                force = 1 - np.exp(-after / 3.0) + 1.5 * np.exp(-after / 4.0) * (after > 0)
            force = np.where(t >= 0, force, 0.0) * rng.uniform(0.7, 1.3)
            segment[:7] += np.outer(rng.uniform(0.5, 2.0, 7), force)  # tau_J
            # a softer object lets the arm sink in further: larger position error
            compliance = {"human": 0.3, "pvc": 0.1, "aluminium": 0.03}[classes[label]]
            segment[7:14] += compliance * np.outer(rng.uniform(0.5, 1.5, 7), force)  # e
            X.append(segment)
            y.append(classes[label])
            groups.append(recording)
    return np.asarray(X, dtype=np.float32), np.asarray(y), np.asarray(groups)


def main(quick: bool = False):
    X, y, groups = fabricate_contacts()
    train, test = next(GroupShuffleSplit(test_size=0.3, random_state=0).split(X, y, groups))
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4),
        estimator=GRUClassifier(module__hidden_size=16, max_epochs=3 if quick else 30,
                                verbose=0),
        vote=MajorityVote(kind="hard", n_predictions=8),
        random_state=0,
    )
    clf.fit(X[train], y[train], groups=groups[train])
    print(f"trained on {clf.n_training_windows_} windows of {len(train)} contacts")
    print(f"test accuracy over {len(test)} contacts: {clf.score(X[test], y[test]):.2f}")
    print(f"decision latency: {clf.decision_latency_ms():.0f} ms after onset + model time")
    print("first test contact's window votes:", clf.predict_windows(X[test[:1]])[0].tolist())


if __name__ == "__main__":
    parser = argparse.ArgumentParser(allow_abbrev=False)
    parser.add_argument("--quick", action="store_true", help="3 epochs (smoke test)")
    main(parser.parse_args().quick)
