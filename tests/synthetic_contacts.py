"""Tiny synthetic contact segments for the estimator tests (no simulator needed)."""

import numpy as np

CLASSES = np.array(["aluminium", "human", "pvc"])


def make_contacts(n_recordings=12, per_recording=3, n_channels=4, n_timepoints=100,
                  onset=40, seed=0):
    """Segments with a class-specific response after the onset, noise before it.

    Returns X (n, n_channels, n_timepoints) float32, y (labels), groups (recording ids);
    each recording holds contacts of one class, as in the paper's set-up.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(n_timepoints) - onset
    X, y, groups = [], [], []
    for recording in range(n_recordings):
        label = recording % len(CLASSES)
        for _ in range(per_recording):
            segment = rng.normal(scale=0.3, size=(n_channels, n_timepoints))
            after = t >= 0
            rate = (3.0, 0.3, 1.0)[label]
            segment[0, after] += 2.0 * (1 - np.exp(-rate * t[after] / 5.0))
            segment[1, after] += 0.5 * label
            X.append(segment)
            y.append(CLASSES[label])
            groups.append(recording)
    return np.asarray(X, dtype=np.float32), np.asarray(y), np.asarray(groups)
