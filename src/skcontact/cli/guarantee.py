"""Calibrate a human-recall guarantee and report what it costs, on held-out recordings.

Wraps a fitted contact classifier in skcontact.safety.RecallGuarantee and calibrates it on
the recordings of --calibration (a built-in split never used to fit it), then scores it on
--test: realised human recall with its 95 % recording-level interval, the object contacts
called human (false alarms) and accuracy, beside the classifier's own argmax. The
statement certified: on a new recording from the same robot and setups, the expected
fraction of its human contacts that are missed is at most 1 - --recall, with probability
at least --confidence over the draw of the calibration recordings (recordings are the
unit; another robot, motion or sensor needs its own calibration).

The classifier is --model (a .skc file of skcontact.save with graded probabilities), or
else skcontact.presets.recommended_classifier(--budget, aim="human_recall") fitted on
the built-in training split. --simulated fits it on the training split plus the simulated
"training" plan's first N recordings and calibrates on the "calibration" plan's first N
(placements in no built-in split; simulated on first use into the user's cache). --out
saves the guarantee as a model file (no pickle) that
skcontact replay --model streams with the guarded decisions.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .quick import QUICK_NOTE, quick_subset

#: Budget (ms) of the fitted classifier without --model.
DEFAULT_BUDGET_MS = 100


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", type=Path, default=None,
                        help="fitted contact classifier (.skc of skcontact.save); default: "
                             "fit the recommendation for --budget on the built-in training "
                             "split")
    parser.add_argument("--budget", type=float, default=DEFAULT_BUDGET_MS, metavar="MS",
                        help=f"decision-time budget of that fit (default {DEFAULT_BUDGET_MS})")
    parser.add_argument("--recall", type=float, default=0.95,
                        help="guaranteed recall 1 - alpha (default 0.95)")
    parser.add_argument("--confidence", type=float, default=0.9,
                        help="probability 1 - delta over the calibration draw (default 0.9)")
    parser.add_argument("--target-class", default="human",
                        help="the class whose recall is guaranteed (default human)")
    parser.add_argument("--calibration", default="benchmark",
                        help="built-in split to calibrate on (default benchmark: 300 "
                             "recordings, 100 of them human)")
    parser.add_argument("--test", default="test",
                        help="built-in split to score on (default test)")
    parser.add_argument("--simulated", type=int, nargs="?", const=True, default=None,
                        metavar="N",
                        help="fit on the training split plus the first N recordings of the "
                             "simulated 'training' plan and calibrate on the first N of the "
                             "'calibration' plan, instead of --calibration (N defaults to "
                             "skcontact.datasets.simulated_fit_and_calibration's, 340; what "
                             "the cache lacks is simulated, about 1.4 CPU s a recording)")
    parser.add_argument("--out", type=Path, default=None,
                        help="save the guarantee to this .skc file")
    parser.add_argument("--seed", type=int, default=0, help="random seed of the fit")
    parser.add_argument("--quick", action="store_true",
                        help="fit on the training split's --quick subset and score on the "
                             "test split's (the calibration split stays whole)")


def run(args) -> int:
    import warnings

    import numpy as np
    from sklearn.frozen import FrozenEstimator

    from ..datasets import load_panda_contacts
    from ..safety import RecallGuarantee

    if not 0 < args.recall < 1:
        raise ValueError(f"--recall must be strictly between 0 and 1, got {args.recall:g}")
    simulated = args.simulated is not None
    splits = {args.test} if simulated else {args.calibration, args.test}
    if not simulated and args.calibration == args.test:
        raise ValueError(f"--calibration and --test must be different splits, both are "
                         f"{args.test!r}")
    if args.model is None and "train" in splits:
        raise ValueError("--calibration and --test must not be the training split the "
                         "classifier is fitted on (or pass --model)")
    train, calibration = _fit_and_calibration(args)
    test = load_panda_contacts(args.test)
    if args.quick:
        print(QUICK_NOTE)
        test = quick_subset(test, args.seed)
    model = _model(args, train)
    guard = RecallGuarantee(FrozenEstimator(model), target_class=args.target_class,
                            recall=args.recall, confidence=args.confidence)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        guard.fit(calibration.X, calibration.y, groups=calibration.groups)
    for warning in caught:
        print(f"warning: {warning.message}")
    where = "the simulated 'calibration' recordings" if simulated else repr(args.calibration)
    print(f"calibrated on {where}: {guard.n_calibration_recordings_} recordings "
          f"with {guard.n_calibration_contacts_} {args.target_class!r} contacts; threshold "
          f"P({args.target_class}) >= {guard.threshold_:.4g}; calibration recall "
          f"{guard.calibration_recall_:.3f}, certified lower bound {guard.recall_bound_:.3f}")
    print(f"guarantee: on a new recording from the same robot and setups, the expected "
          f"fraction of its {args.target_class} contacts missed is at most "
          f"{1 - args.recall:.3g}, with probability at least {args.confidence:g} over the "
          "calibration recordings")
    y = np.asarray(test.y)
    for name, labels in (("argmax (no guarantee)", model.predict(test.X)),
                         (f"guaranteed recall {args.recall:g}", guard.predict(test.X))):
        print(f"{name} on {args.test!r}: " + _scores(y, np.asarray(labels), test.groups,
                                                      args.target_class))
    if args.out is not None:
        from ..deployment import save

        save(guard, args.out)
        print(f"saved to {args.out}; stream it: skcontact replay {args.test} --model "
              f"{args.out}")
    return 0


def _fit_and_calibration(args):
    """The contacts to fit on (without --model) and to calibrate on."""
    from ..datasets import load_panda_contacts

    if args.simulated is not None:
        from ..datasets import simulated_fit_and_calibration

        n = args.simulated
        sizes = {} if n is True else {"n_training": n, "n_calibration": n}
        return simulated_fit_and_calibration(**sizes)
    return load_panda_contacts("train"), load_panda_contacts(args.calibration)


def _model(args, train):
    """The classifier to guarantee: --model, or the recommendation fitted here on
    ``train``."""
    if args.model is not None:
        from ..deployment import load

        if not args.model.is_file():
            raise ValueError(f"--model {args.model}: no such file")
        return load(args.model)
    from ..presets import builtin_recommendations, recommended_classifier
    from ..utils import fit_with_groups

    if args.quick:
        train = quick_subset(train, args.seed)
    model = recommended_classifier(args.budget, "human_recall", random_state=args.seed)
    started = time.perf_counter()
    fit_with_groups(model, train.X, train.y, train.groups)
    source = "training contacts (built-in and simulated)" if args.simulated is not None \
        else "built-in training contacts"
    row = builtin_recommendations().row(args.budget, "human_recall")
    print(f"model: for a {args.budget:g} ms budget, {row.describe()} with graded probabilities"
          f", fitted on {len(train)} {source} in "
          f"{time.perf_counter() - started:.1f} s")
    return model


def _scores(y, labels, groups, target) -> str:
    """Target recall and false alarms with recording intervals, and accuracy."""
    import numpy as np

    from ..evaluation.statistics import bootstrap_accuracy, bootstrap_recall

    recall = bootstrap_recall(y, labels, groups, label=target, random_state=0)
    others = y != target
    alarms = bootstrap_recall(np.full(others.sum(), "alarm"),
                              np.where(labels[others] == target, "alarm", "none"),
                              np.asarray(groups)[others], label="alarm", random_state=0)
    accuracy = bootstrap_accuracy(y, labels, groups, random_state=0)
    return (f"{target} recall {recall.estimate:.3f} [{recall.ci_low:.3f}, {recall.ci_high:.3f}]"
            f" ({recall.n_contacts} contacts), false alarms {alarms.estimate:.3f} "
            f"[{alarms.ci_low:.3f}, {alarms.ci_high:.3f}] ({alarms.n_contacts} other "
            f"contacts), accuracy {accuracy.estimate:.3f}")
