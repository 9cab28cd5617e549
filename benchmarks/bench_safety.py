"""The human-recall guarantee on the built-in data, one measured configuration (issue 21).

The paper's pipeline (``ContactClassifier(random_state=0)``, soft probabilities) is fitted
on the training split, calibrated by :class:`skcontact.safety.RecallGuarantee` on the
benchmark split's recordings (never used to fit) and scored on the test split (never used
to fit or calibrate): realised human recall with a recording-bootstrap interval, the
object contacts called human (false alarms) and accuracy, against the plain argmax.

    python benchmarks/bench_safety.py --out benchmarks/results
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np


def bootstrap(values_by_recording, statistic, n=2000, seed=0):
    """95 % interval of ``statistic`` over recordings drawn with replacement."""
    rng = np.random.default_rng(seed)
    keys = list(values_by_recording)
    stats = []
    for _ in range(n):
        drawn = rng.choice(len(keys), len(keys))
        stats.append(statistic(np.concatenate([values_by_recording[keys[i]] for i in drawn])))
    return np.percentile(stats, [2.5, 97.5])


def rates(labels, truth):
    human = truth == "human"
    return (np.mean(labels[human] == "human"), np.mean(labels[~human] == "human"),
            np.mean(labels == truth))


def main(argv=None):
    from sklearn.frozen import FrozenEstimator

    from skcontact import ContactClassifier
    from skcontact.datasets import load_panda_contacts
    from skcontact.safety import RecallGuarantee

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    args = parser.parse_args(argv)
    train, calibration, test = (load_panda_contacts(s) for s in ("train", "benchmark", "test"))
    start = time.perf_counter()
    clf = ContactClassifier(random_state=0).fit(train.X, train.y, groups=train.groups)
    fit_s = time.perf_counter() - start
    truth = np.asarray(test.y)
    rows = [("argmax", *rates(clf.predict(test.X), truth), float("nan"), float("nan"))]
    for recall in (0.90, 0.95, 0.98):
        guard = RecallGuarantee(FrozenEstimator(clf), recall=recall, confidence=0.9)
        guard.fit(calibration.X, calibration.y, groups=calibration.groups)
        labels = guard.predict(test.X)
        rows.append((f"guaranteed recall {recall}", *rates(labels, truth), guard.threshold_,
                     guard.recall_bound_))
        by_rec = {}
        for g in np.unique(test.groups):
            m = np.asarray(test.groups) == g
            by_rec[g] = np.column_stack([labels[m] == "human", truth[m] == "human"])
        low, high = bootstrap(by_rec, lambda a: a[a[:, 1] == 1, 0].mean()
                              if a[:, 1].any() else np.nan)
        print(f"recall {recall}: threshold {guard.threshold_:.3f}, bound "
              f"{guard.recall_bound_:.3f}, test human recall {rows[-1][1]:.3f} "
              f"[{low:.3f}, {high:.3f}], false alarms {rows[-1][2]:.3f}, "
              f"calibration recordings {guard.n_calibration_recordings_}")
    lines = ["# Human-recall guarantee: one configuration", "",
             f"`ContactClassifier(random_state=0)` fitted on the training split in {fit_s:.0f} s; "
             "calibrated on the benchmark split's recordings; scored on the test split "
             f"({len(truth)} contacts, {int((truth == 'human').sum())} human). "
             "Command: `python benchmarks/bench_safety.py`.", "",
             "| decision | human recall | false alarms (objects called human) | accuracy "
             "| threshold | certified recall bound |", "|---|---|---|---|---|---|"]
    for name, rec, fa, acc, thr, bound in rows:
        lines.append(f"| {name} | {rec:.3f} | {fa:.3f} | {acc:.3f} | {thr:.3f} | {bound:.3f} |")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "safety.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
