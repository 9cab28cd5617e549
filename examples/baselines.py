"""Baselines beside a network, on the same contacts, windows, voting and recordings.

1. sktime classifiers in the estimator slot: MiniRocket (the fast path and sktime's own
   RocketClassifier), a summary-statistics forest and the class-prior floor, each in a
   ContactClassifier with the same windows and voting as a GRU, trained on the built-in
   training recordings and scored on the test recordings (per-contact accuracy, per-class
   table, decision latency);
2. why the fast path: one-window prediction time of MiniRocketClassifier vs sktime's
   RocketClassifier (which checks and converts its input on every call);
3. the other direction: the GRU pipeline as an sktime classifier in sktime's ``evaluate``,
   folds by recording.

    python examples/baselines.py [--quick]
"""

import argparse
import time

import numpy as np
import torch
from sklearn.model_selection import PredefinedSplit
from sktime.classification.kernel_based import RocketClassifier
from sktime.classification.model_evaluation import evaluate

from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
from skcontact.classifiers.convolution_based import MiniRocketClassifier
from skcontact.datasets import load_panda_contacts
from skcontact.evaluation import evaluate_contacts, model_time_ms, recording_folds
from skcontact.interop import AsSktimeClassifier, SktimeClassifier
from skcontact.registry import make_baseline


def subset(contacts, n_recordings):
    """The contacts of the first ``n_recordings`` recordings of each class."""
    keep = []
    for label in np.unique(contacts.y):
        recordings = np.unique(contacts.groups[contacts.y == label])[:n_recordings]
        keep += recordings.tolist()
    return contacts.subset(np.isin(contacts.groups, keep))


def main(quick: bool = False):
    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    if quick:
        train, test = subset(train, 4), subset(test, 2)
        torch.set_num_threads(1)  # tiny nets on a busy machine: one thread is faster
    kernels = 840 if quick else 10_000
    windows = ContactWindows(offset_ms=15, step=4)
    vote = MajorityVote(kind="hard", n_predictions=15)
    estimators = {
        "GRU": GRUClassifier(max_epochs=2 if quick else 30, lr=0.01, verbose=0),
        "MiniRocket (fast path)": MiniRocketClassifier(n_kernels=kernels),
        "MiniRocket (sktime)": SktimeClassifier(
            RocketClassifier(rocket_transform="minirocket", num_kernels=kernels)),
        "summary statistics + forest": make_baseline("summary"),
        "class prior (floor)": make_baseline("dummy"),
    }
    print(f"training: {len(train)} contacts of {len(set(train.groups))} recordings; "
          f"test: {len(test)} contacts of {len(set(test.groups))} other recordings")
    print("windows: sliding, Δoffset 15 ms, Δstep 4; voting: hard, N_p = 15\n")
    fitted = {}
    for name, estimator in estimators.items():
        clf = ContactClassifier(windows=windows, estimator=estimator, vote=vote,
                                random_state=0)
        start = time.perf_counter()
        clf.fit(train.X, train.y, groups=train.groups)
        fit_s = time.perf_counter() - start
        result = evaluate_contacts(clf, test.X, test.y, n_repeats=5 if quick else 30)
        fitted[name] = clf
        recall = result.per_class.loc["recall"].round(2).to_dict()
        print(f"{name:28s} accuracy {result.accuracy:.3f}  fit {fit_s:6.1f} s  "
              f"one window {result.latency['model_ms']:7.2f} ms  recall {recall}")
    print(f"decision latency: {fitted['GRU'].decision_latency_ms():.0f} ms after the onset "
          "+ one window's model time")

    fast = model_time_ms(fitted["MiniRocket (fast path)"], test.X, n_repeats=10)
    slow = model_time_ms(fitted["MiniRocket (sktime)"], test.X, n_repeats=3, warmup=1)
    print(f"\none-window prediction: fast path {fast:.2f} ms, sktime RocketClassifier "
          f"{slow:.1f} ms ({slow / fast:.0f}x) — measured here, in this run")

    # sktime's evaluate splits without groups: fix each recording's fold beforehand
    folds = PredefinedSplit(recording_folds(train.y, train.groups, n_splits=3, random_state=0))
    gru = ContactClassifier(windows=windows, vote=vote, random_state=0,
                            estimator=GRUClassifier(max_epochs=1 if quick else 10, lr=0.01,
                                                    verbose=0))
    scores = evaluate(AsSktimeClassifier(gru), cv=folds, X=train.X, y=train.y)
    print("\nsktime evaluate, 3 folds by recording: accuracy per fold "
          f"{scores['test_accuracy_score'].round(3).tolist()}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="a few recordings, 840 kernels, 1-2 epochs (smoke test)")
    main(parser.parse_args().quick)
