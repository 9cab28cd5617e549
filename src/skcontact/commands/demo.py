"""Train the paper's best pipeline on the built-in training recordings and test it.

Loads the built-in simulated data set (85 training and 40 test recordings), fits
``ContactClassifier()`` — ConvTran (E = 8, 1 head), sliding windows Δoffset = 15 ms,
Δstep = 1, hard voting over N_p = 15 predictions — on the training recordings with the
early-stopping validation split by recording, and reports per-contact accuracy, per-class
precision / recall / F1 and the confusion matrix on the test recordings. Two figures (the
confusion matrix, and the test classes' signals around onset) are saved to ``--out``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from . import QUICK_EPOCHS, QUICK_NOTE, quick_subset


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--epochs", type=int, default=None,
                        help="most training epochs (default: the network's cap; early "
                             "stopping ends the fit before it)")
    parser.add_argument("--lr", type=float, default=None,
                        help="learning rate (default: ConvTranClassifier's; the paper's is "
                             "1e-4)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--out", type=Path, default=Path("skcontact-demo"),
                        help="folder for the two figures, confusion_matrix.png and signals.png "
                             "(default ./skcontact-demo)")
    parser.add_argument("--threads", type=int, default=None,
                        help="torch threads for training (default: torch's choice, every core "
                             "of an idle machine; on a busy one, 1 can be faster)")
    parser.add_argument("--quick", action="store_true",
                        help="3 recordings per class and 2 epochs: checks the installation")


def run(args) -> int:
    import numpy as np
    from sklearn.metrics import classification_report, confusion_matrix

    from ..classifier import ContactClassifier
    from ..datasets import load_panda_contacts
    from ..utils import check_threads, torch_threads

    if args.epochs is not None and args.epochs < 1:
        raise ValueError(f"--epochs must be >= 1, got {args.epochs}")
    if args.lr is not None and not args.lr > 0:
        raise ValueError(f"--lr must be > 0, got {args.lr}")
    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    overrides = {"max_epochs": args.epochs, "lr": args.lr}
    if args.quick:
        train, test = quick_subset(train, args.seed), quick_subset(test, args.seed)
        overrides["max_epochs"] = min(args.epochs or QUICK_EPOCHS, QUICK_EPOCHS)
    if args.quick:
        print(QUICK_NOTE)
    print(f"training data: {train}")
    print(f"test data:     {test}")
    print("(dropped: contacts found in the recordings but not kept by the paper's rules — at "
          "most 3 per recording, each lasting 0.85-1.2 x the recording's first; "
          "ContactSet.dropped lists each with its reason)")
    clf = ContactClassifier(random_state=args.seed)  # the default pipeline, seeded
    clf.set_params(**{f"estimator__{k}": v for k, v in overrides.items() if v is not None})
    net = clf.component("estimator")
    print(
        "pipeline: ContactClassifier() — ConvTran (E=8, 1 head), sliding windows Δoffset "
        f"15 ms, Δstep 1, hard vote N_p=15; lr {net.lr:g}, batch {net.batch_size}, at most "
        f"{net.max_epochs} epochs, early stopping after {net.patience} without a better "
        f"validation loss; seed {args.seed}"
    )
    with torch_threads(check_threads(args.threads, "--threads")):
        start = time.perf_counter()
        clf.fit(train.X, train.y, groups=train.groups)
        fit_s = time.perf_counter() - start
        start = time.perf_counter()
        predicted = clf.predict(test.X)
        predict_s = time.perf_counter() - start
    accuracy = float(np.mean(predicted == test.y))
    labels = clf.classes_.tolist()
    print(f"\ntrained on {clf.n_training_windows_} windows in {fit_s:.0f} s "
          f"({len(clf.estimator_.history)} epochs)")
    print(f"test accuracy: {accuracy:.3f} over {len(test)} contacts of "
          f"{len(np.unique(test.groups))} recordings"
          + (" (--quick: an installation check, not a score)" if args.quick else ""))
    print(classification_report(test.y, predicted, labels=labels, digits=3, zero_division=0))
    matrix = confusion_matrix(test.y, predicted, labels=labels)
    print("confusion matrix (rows: true, columns: predicted):")
    width = max(len(label) for label in labels)
    print(" " * (width + 2) + "  ".join(f"{label:>{width}}" for label in labels))
    for label, row in zip(labels, matrix, strict=True):
        print(f"{label:>{width}}  " + "  ".join(f"{n:>{width}d}" for n in row))
    print(f"decision latency: {clf.decision_latency_ms():.0f} ms after onset + model time "
          f"(predicting {len(test)} contacts took {predict_s:.2f} s)")
    for figure in _save_figures(test, predicted, labels, args.out):
        print(f"figure saved to {figure}")
    return 0


def _save_figures(test, predicted, labels, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    from sklearn.metrics import ConfusionMatrixDisplay

    from ..evaluation.plotting import plot_contacts

    out.mkdir(parents=True, exist_ok=True)
    signals = out / "signals.png"
    plot_contacts(test).savefig(signals, dpi=80)
    display = ConfusionMatrixDisplay.from_predictions(test.y, predicted, labels=labels)
    display.ax_.set_title("ContactClassifier on the built-in test recordings")
    matrix = out / "confusion_matrix.png"
    display.figure_.savefig(matrix, dpi=100)
    return [matrix, signals]
