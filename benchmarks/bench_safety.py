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
import copy
import time
from pathlib import Path

import joblib
import numpy as np
import protocol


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


def evaluate(vote, model, calibration, test, truth):
    """Rows for the plain argmax and each guaranteed recall of one fitted ``model``."""
    from sklearn.frozen import FrozenEstimator

    from skcontact.safety import RecallGuarantee

    rows = [(f"{vote}: argmax", *rates(model.predict(test.X), truth), np.nan, np.nan)]
    for recall in (0.90, 0.95, 0.98):
        guard = RecallGuarantee(FrozenEstimator(model), recall=recall, confidence=0.9)
        try:
            guard.fit(calibration.X, calibration.y, groups=calibration.groups)
        except ValueError as refusal:
            print(f"{vote}, recall {recall}: refused: {refusal}")
            rows.append((f"{vote}: recall {recall} refused ({refusal})", *[np.nan] * 5))
            continue
        labels = guard.predict(test.X)
        rows.append((f"{vote}: guaranteed recall {recall}", *rates(labels, truth),
                     guard.threshold_, guard.recall_bound_))
        by_rec = {}
        for g in np.unique(test.groups):
            m = np.asarray(test.groups) == g
            by_rec[g] = np.column_stack([labels[m] == "human", truth[m] == "human"])
        low, high = bootstrap(by_rec, lambda a: a[a[:, 1] == 1, 0].mean()
                              if a[:, 1].any() else np.nan)
        print(f"{vote}, recall {recall}: threshold {guard.threshold_:.3g}, bound "
              f"{guard.recall_bound_:.3f}, test human recall {rows[-1][1]:.3f} "
              f"[{low:.3f}, {high:.3f}], false alarms {rows[-1][2]:.3f}, "
              f"calibration recordings {guard.n_calibration_recordings_}")
    return rows


def main(argv=None):
    from skcontact import ContactClassifier

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results"))
    parser.add_argument("--model", type=Path, default=None,
                        help="a joblib file: reuse the fitted classifier if it exists, else "
                             "write it there")
    args = parser.parse_args(argv)
    train, calibration, test = protocol.load_splits("train", "benchmark", "test")
    start = time.perf_counter()
    if args.model is not None and args.model.exists():
        clf = joblib.load(args.model)
        fitted = f"loaded from {args.model.name} (fitted by an earlier run of this script)"
    else:
        clf = ContactClassifier(random_state=0).fit(train.X, train.y, groups=train.groups)
        fitted = f"fitted in {time.perf_counter() - start:.0f} s"
        if args.model is not None:
            joblib.dump(clf, args.model)
    truth = np.asarray(test.y)
    soft = copy.deepcopy(clf)
    soft.vote_.set_params(kind="soft")  # the same windows' mean probabilities
    rows = []
    for vote, model in (("hard vote (default)", clf), ("soft vote", soft)):
        rows += evaluate(vote, model, calibration, test, truth)
    lines = ["# Human-recall guarantee: the paper's pipeline", "",
             f"`ContactClassifier(random_state=0)` on the training split, {fitted}; "
             "calibrated by `RecallGuarantee(FrozenEstimator(clf), recall=r, confidence=0.9)` "
             "on the benchmark split's 300 recordings (100 with human contacts); scored on the "
             "test split "
             f"({len(truth)} contacts, {int((truth == 'human').sum())} human). "
             "Command: `python benchmarks/bench_safety.py`.", "",
             "| decision | human recall | false alarms (objects called human) | accuracy "
             "| threshold | certified recall bound |", "|---|---|---|---|---|---|"]
    for name, rec, fa, acc, thr, bound in rows:
        lines.append(f"| {name} | {rec:.3f} | {fa:.3f} | {acc:.3f} | {thr:.3g} | {bound:.3f} |")
    human = calibration.y == "human"
    for vote, model in (("hard vote", clf), ("soft vote", soft)):
        scores = model.predict_proba(calibration.X[human])[:, list(clf.classes_).index("human")]
        lines += ["", f"{vote}: P(human) of the calibration split's human contacts, quantiles "
                  "5/10/25/50 %: " + ", ".join(f"{q:.2g}" for q in
                                              np.quantile(scores, [0.05, 0.1, 0.25, 0.5]))]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "safety.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
