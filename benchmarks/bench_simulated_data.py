"""The simulated data sets at work: load them (into an empty cache, then from it), train the
100 ms recommendation with them, calibrate its human-recall guarantee on them.

1. ``load_simulated_contacts("training", N)`` and ``("calibration", 340)``, timed (into
   ``--cache``, default the user's cache; an empty one times the simulation), then the
   training set read again from the cache;
2. ``recommended_classifier(100, random_state=0)`` fitted on the built-in training split
   alone and with the N simulated training recordings: accuracy (95 % recording-level
   interval) on the test and benchmark splits;
3. ``recommended_classifier(100, "human_recall", random_state=0)`` fitted on the
   training split plus the N recordings, frozen, ``RecallGuarantee(recall=0.95)``
   calibrated on the 340 calibration recordings: human recall, false alarms and
   accuracy on the benchmark split.

Prints one ``RESULT name: value`` line per figure.

    python benchmarks/bench_simulated_data.py --training 340 --cache /tmp/empty-cache
    python benchmarks/bench_simulated_data.py --training 1360 --cache /tmp/empty-cache
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np


def result(name, value) -> None:
    print(f"RESULT {name}: {value}", flush=True)


def timed_load(plan, n, cache):
    from skcontact.datasets import load_simulated_contacts

    start = time.perf_counter()
    data = load_simulated_contacts(plan, n, cache=cache)
    result(f"{plan}_{n}_s", round(time.perf_counter() - start, 1))
    result(f"{plan}_{n}", repr(data))
    return data


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, allow_abbrev=False)
    parser.add_argument("--training", type=int, default=340,
                        help="simulated training recordings (default 340)")
    parser.add_argument("--cache", type=Path, default=None,
                        help="cache folder (default: the user's)")
    args = parser.parse_args(argv)
    from sklearn.frozen import FrozenEstimator

    from skcontact.datasets import ContactSet, load_panda_contacts
    from skcontact.evaluation.statistics import bootstrap_accuracy
    from skcontact.presets import recommended_classifier
    from skcontact.safety import RecallGuarantee
    from skcontact.utils import fit_with_groups

    n = args.training
    training = timed_load("training", n, args.cache)
    calibration = timed_load("calibration", 340, args.cache)
    timed_load("training", n, args.cache)  # again: read from the cache

    train = load_panda_contacts("train")
    fit_set = ContactSet.concat([train, training])
    test, bench = load_panda_contacts("test"), load_panda_contacts("benchmark")
    for name, fit_on in (("builtin_only", train), (f"builtin_plus_{n}", fit_set)):
        model = recommended_classifier(100, random_state=0)
        start = time.perf_counter()
        fit_with_groups(model, fit_on.X, fit_on.y, fit_on.groups)
        result(f"fit_{name}_s", round(time.perf_counter() - start, 1))
        for split, data in (("test", test), ("benchmark", bench)):
            a = bootstrap_accuracy(data.y, model.predict(data.X), data.groups, random_state=0)
            result(f"accuracy_{name}_{split}", f"{a.estimate:.3f} [{a.ci_low:.3f}, "
                                                f"{a.ci_high:.3f}]")

    model = recommended_classifier(100, "human_recall", random_state=0)
    start = time.perf_counter()
    fit_with_groups(model, fit_set.X, fit_set.y, fit_set.groups)
    result("fit_guarantee_model_s", round(time.perf_counter() - start, 1))
    guard = RecallGuarantee(FrozenEstimator(model), recall=0.95)
    guard.fit(calibration.X, calibration.y, groups=calibration.groups)
    result("guarantee_threshold", float(guard.threshold_))
    result("guarantee_calibration_recordings", int(guard.n_calibration_recordings_))
    y, predicted = np.asarray(bench.y), np.asarray(guard.predict(bench.X))
    human = y == "human"
    result("guarantee_benchmark_human_recall", round(float(np.mean(predicted[human] ==
                                                                  "human")), 3))
    result("guarantee_benchmark_false_alarms", round(float(np.mean(predicted[~human] ==
                                                                  "human")), 3))
    result("guarantee_benchmark_accuracy", round(float(np.mean(predicted == y)), 3))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
