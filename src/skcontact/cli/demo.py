"""Fit the package's recommendation for a decision-time budget and the paper's best
pipeline on the built-in training recordings, test both, save both as model files.

Loads the built-in simulated data set (85 training and 40 test recordings) and fits

* the recommendation for ``--budget`` ms (:func:`skcontact.presets.recommended_classifier`,
  e.g. Hydra on the whole prefix deciding at 100 ms), and
* the paper's best pipeline, ``ContactClassifier()`` — ConvTran (E = 8, 1 head), sliding
  windows Δoffset = 15 ms, Δstep = 1, hard voting over N_p = 15 predictions — with the
  early-stopping validation split by recording (``--no-paper`` skips it: 3-5 min),

on the training recordings, and (``--no-early`` skips it) the exit cascade within the
budget (:func:`skcontact.cascade.early_classifier`: each contact decided as early as its
calibrated risk allows; its mean decision time is printed beside the fixed-time
recommendation's). ``--simulated N`` fits the recommendation again with the first N
recordings of the simulated "training" plan added, and reports both. For each it
reports, on the test recordings: per-contact
accuracy with its 95 % recording-level bootstrap interval, per-class recall (``human``
first: measured, not guaranteed — :mod:`skcontact.safety` gives a guarantee), the
decision time, the fit time and the per-decision compute of
:class:`~skcontact.deployment.StreamingClassifier` (its default backend, one thread); the
paper's pipeline also gets the full per-class report and confusion matrix. Both are saved
with :func:`skcontact.save` to ``--out`` with the ``skcontact replay`` command that streams
them, next to two figures (the paper pipeline's confusion matrix, the test classes'
signals around onset).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .quick import QUICK_EPOCHS, QUICK_NOTE, quick_subset

#: The budget (ms) of ``skcontact demo`` without ``--budget``.
DEFAULT_BUDGET_MS = 100
#: Test contacts streamed to measure the per-decision compute.
STREAMED_CONTACTS = 40


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--budget", type=float, default=DEFAULT_BUDGET_MS, metavar="MS",
                        help="decision-time budget of the recommended configuration, ms "
                             f"after the onset (default {DEFAULT_BUDGET_MS}; at least 25)")
    parser.add_argument("--no-paper", action="store_true",
                        help="skip the paper's pipeline (its fit takes 3-5 min on 2 cores)")
    parser.add_argument("--no-early", action="store_true",
                        help="skip the exit cascade that decides as early as it is safe "
                             "within the budget (36 Hydra fits: 1-3 min on 2 cores)")
    parser.add_argument("--epochs", type=int, default=None,
                        help="most training epochs of the paper's network (default: its "
                             "cap; early stopping ends the fit before it)")
    parser.add_argument("--lr", type=float, default=None,
                        help="learning rate of the paper's network (default: "
                             "ConvTranClassifier's; the paper's is 1e-4)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--out", type=Path, default=Path("skcontact-demo"),
                        help="folder for the model files and figures (default "
                             "./skcontact-demo)")
    parser.add_argument("--threads", type=int, default=None,
                        help="torch threads for training (default: torch's choice, every core "
                             "of an idle machine; on a busy one, 1 can be faster)")
    parser.add_argument("--simulated", type=int, default=None, metavar="N",
                        help="also fit the recommendation on the training recordings plus the "
                             "first N of the simulated 'training' plan (placements in no "
                             "built-in split; skcontact.datasets.load_simulated_contacts "
                             "simulates what the user's cache lacks, about 1.4 CPU s a "
                             "recording) and report both scores")
    parser.add_argument("--quick", action="store_true",
                        help="3 recordings per class and 2 epochs: checks the installation")


def run(args) -> int:
    from ..datasets import load_panda_contacts
    from ..presets import builtin_recommendations, recommended_classifier
    from ..utils import check_threads, torch_threads

    if args.epochs is not None and args.epochs < 1:
        raise ValueError(f"--epochs must be >= 1, got {args.epochs}")
    if args.lr is not None and not args.lr > 0:
        raise ValueError(f"--lr must be > 0, got {args.lr}")
    builtin = builtin_recommendations()
    first = min(builtin.rows["deployable"])
    if not args.budget >= first:
        raise ValueError(
            f"--budget must be at least {first} ms (the first budget of "
            f"skcontact.presets.builtin_recommendations()), got {args.budget:g}"
        )
    recommended = recommended_classifier(args.budget, random_state=args.seed)
    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    simulated = None
    if args.simulated is not None:
        from ..datasets import load_simulated_contacts

        simulated = load_simulated_contacts("training", args.simulated)
    if args.quick:
        train, test = quick_subset(train, args.seed), quick_subset(test, args.seed)
        if simulated is not None:
            simulated = quick_subset(simulated, args.seed)
        print(QUICK_NOTE)
    print(f"training data: {train}")
    print(f"test data:     {test}")
    print("(dropped: contacts found in the recordings but not kept by the paper's rules — at "
          "most 3 per recording, each lasting 0.85-1.2 x the recording's first; "
          "ContactSet.dropped lists each with its reason)")
    args.out.mkdir(parents=True, exist_ok=True)
    row = builtin.row(args.budget)
    name = f"recommended-{row.decides_at_ms:g}ms"
    with torch_threads(check_threads(args.threads, "--threads")):
        print(f"\n== the recommendation for a {args.budget:g} ms budget: {row.describe()} ==")
        predicted = _fit_and_report(recommended, train, test, args.out / f"{name}.skc")
        if not args.no_early:
            _early_report(args, train, test, row.decides_at_ms)
        if simulated is not None:
            _with_simulated(args, train, simulated, test, predicted, args.out / name)
        if not args.no_paper:
            paper = _paper_pipeline(args)
            print(f"\n== the paper's best pipeline: {_describe_paper(paper)} ==")
            predicted = _fit_and_report(paper, train, test, args.out / "paper-convtran.skc")
            _paper_details(paper, test, predicted, args.out)
    if args.quick:
        print("(--quick: an installation check, not a score)")
    return 0


def _early_report(args, train, test, fixed_ms: float) -> None:
    """The exit cascade within the budget: its accuracy and mean decision time beside the
    fixed-time recommendation's decision time (or why it was refused)."""
    import numpy as np

    from ..cascade import DEFAULT_EXIT_MEMBERS, DEFAULT_EXIT_MS, early_classifier
    from ..evaluation.statistics import bootstrap_accuracy

    if args.budget < DEFAULT_EXIT_MS[1]:
        print(f"\n(decide early: needs a budget of at least {DEFAULT_EXIT_MS[1]} ms, two "
              "exits)")
        return
    cascade = early_classifier(args.budget, random_state=args.seed)
    times = ", ".join(f"{e.decision_latency_ms():g}" for e in cascade.exits)
    print(f"\n== decide early, within the {args.budget:g} ms budget: ExitCascade over "
          f"exits at {times} ms (graded Hydra prefix, {DEFAULT_EXIT_MEMBERS} seeds each), "
          f"excess error at most "
          f"{cascade.max_excess_error:g} with confidence {cascade.confidence:g} ==")
    try:
        cascade.fit(train.X, train.y, groups=train.groups)
    except ValueError as refusal:  # too few calibration recordings (e.g. --quick)
        print(f"refused: {refusal}")
        return
    labels, decided_ms = cascade.predict_with_latency(test.X)
    accuracy = bootstrap_accuracy(test.y, labels, test.groups, random_state=0)
    print(f"test accuracy {accuracy.estimate:.3f} [{accuracy.ci_low:.3f}, "
          f"{accuracy.ci_high:.3f}]; mean decision time {np.mean(decided_ms):.1f} ms "
          f"(p90 {np.quantile(decided_ms, 0.9):g} ms) against {fixed_ms:g} ms for the "
          f"fixed-time recommendation; stopping threshold {cascade.threshold_:.4g}")
    print("recall (measured on these contacts, not guaranteed): " + _recalls(test.y, labels))
    print("(it saves with skcontact.save, streams with StreamingClassifier and exports "
          "with skcontact export: one model per exit and the rule)")


def _with_simulated(args, train, simulated, test, predicted, stem: Path) -> None:
    """The recommendation fitted again with the simulated recordings; both scores."""
    import numpy as np

    from ..datasets import ContactSet
    from ..presets import recommended_classifier

    n = len(set(simulated.groups.tolist()))
    print(f"\n== the same, fitted on the built-in training recordings plus {n} simulated "
          f"'training' recordings ({len(simulated)} contacts) ==")
    joined = ContactSet.concat([train, simulated])
    again = _fit_and_report(recommended_classifier(args.budget, random_state=args.seed),
                            joined, test, stem.with_name(f"{stem.name}-simulated{n}.skc"))
    y = np.asarray(test.y)
    without, with_them = np.mean(np.asarray(predicted) == y), np.mean(np.asarray(again) == y)
    print(f"test accuracy without the simulated recordings {without:.3f}, with them "
          f"{with_them:.3f}")


def _paper_pipeline(args):
    from ..contact import ContactClassifier

    clf = ContactClassifier(random_state=args.seed)  # the default pipeline, seeded
    overrides = {"max_epochs": args.epochs, "lr": args.lr}
    if args.quick:
        overrides["max_epochs"] = min(args.epochs or QUICK_EPOCHS, QUICK_EPOCHS)
    clf.set_params(**{f"estimator__{k}": v for k, v in overrides.items() if v is not None})
    return clf


def _describe_paper(clf) -> str:
    net = clf.component("estimator")
    return (f"ConvTran (E=8, 1 head), sliding windows Δoffset 15 ms, Δstep 1, hard vote "
            f"N_p=15; lr {net.lr:g}, batch {net.batch_size}, at most {net.max_epochs} epochs, "
            f"early stopping after {net.patience} without a better validation loss")


def _fit_and_report(model, train, test, path: Path):
    """Fit, score, stream, save; print each; return the test predictions."""
    import numpy as np

    from ..deployment import save
    from ..evaluation import streamed_compute
    from ..evaluation.statistics import bootstrap_accuracy
    from ..utils import fit_with_groups

    start = time.perf_counter()
    fit_with_groups(model, train.X, train.y, train.groups)
    fit_s = time.perf_counter() - start
    predicted = model.predict(test.X)
    accuracy = bootstrap_accuracy(test.y, predicted, test.groups, random_state=0)
    print(f"fit {fit_s:.1f} s on {len(train)} contacts")
    print(f"test accuracy {accuracy.estimate:.3f} [{accuracy.ci_low:.3f}, "
          f"{accuracy.ci_high:.3f}] (95 % recording-level interval) over {len(test)} "
          f"contacts of {accuracy.n_groups} recordings")
    print("recall (measured on these contacts, not guaranteed): " + _recalls(test.y, predicted))
    run = streamed_compute(model, test.X[:STREAMED_CONTACTS])
    agree = np.mean(run.labels == np.asarray(predicted)[:len(run.decisions)])
    decided = np.median([d.latency_ms - d.compute_ms for d in run.decisions])
    median, p99 = run.percentiles((50, 99))
    print(f"decides {decided:.0f} ms after the onset; per-decision compute "
          f"({run.backend}, 1 thread, {len(run.decisions)} streamed contacts): median "
          f"{median:.2f} ms, p99 {p99:.2f} ms; streamed = offline for {agree:.0%} of them")
    save(model, path)
    print(f"saved to {path}; stream it: skcontact replay test --model {path}")
    return predicted


def _recalls(y_true, y_pred) -> str:
    """Each class's recall with its counts, ``human`` first (``per_class_recall``'s order)."""
    import numpy as np

    from ..evaluation import per_class_recall

    y_true = np.asarray(y_true)
    parts = []
    for label, recall in per_class_recall(y_true, y_pred).items():
        n = int(np.sum(y_true == label))
        parts.append(f"{label} {recall:.3f} ({round(recall * n)} of {n})")
    return ", ".join(parts)


def _paper_details(clf, test, predicted, out: Path) -> None:
    from sklearn.metrics import classification_report, confusion_matrix

    labels = clf.classes_.tolist()
    print(f"({len(clf.estimator_.history)} epochs on {clf.n_training_windows_} windows)")
    print(classification_report(test.y, predicted, labels=labels, digits=3, zero_division=0))
    matrix = confusion_matrix(test.y, predicted, labels=labels)
    print("confusion matrix (rows: true, columns: predicted):")
    width = max(len(label) for label in labels)
    print(" " * (width + 2) + "  ".join(f"{label:>{width}}" for label in labels))
    for label, row in zip(labels, matrix, strict=True):
        print(f"{label:>{width}}  " + "  ".join(f"{n:>{width}d}" for n in row))
    for figure in _save_figures(test, predicted, labels, out):
        print(f"figure saved to {figure}")


def _save_figures(test, predicted, labels, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    from sklearn.metrics import ConfusionMatrixDisplay

    from ..evaluation.plotting import plot_contacts

    signals = out / "signals.png"
    plot_contacts(test).savefig(signals, dpi=80)
    display = ConfusionMatrixDisplay.from_predictions(test.y, predicted, labels=labels)
    display.ax_.set_title("ContactClassifier on the built-in test recordings")
    matrix = out / "confusion_matrix.png"
    display.figure_.savefig(matrix, dpi=100)
    return [matrix, signals]
