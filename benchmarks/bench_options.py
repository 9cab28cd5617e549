"""What the training options buy: per-channel scaling, augmentation and seed ensembles.

Measured by repeated grouped cross-validation on the built-in *training* split only
(recordings held out whole, ``RepeatedRecordingCV``): the benchmark split is not looked at
here — the frontier run (``bench_frontier.py``) scores the chosen configurations on it,
once. Every option is applied to two base pipelines of the frontier, each deciding exactly
at ``d`` ms after the onset (``common.candidate_pipeline``, as the frontier's):

* ``MultiRocket prefix`` — one window from the segment's start to ``d``, MultiRocket;
* ``Hydra prefix`` — the same window, ``skcontact.classifiers.convolution_based.HydraClassifier``;
* ``GRU`` — 40-sample windows ending in the last 40 ms before ``d``, soft vote, trained to
  convergence under the benchmark protocol (grouped validation recordings).

Options (package estimators, searchable like any parameter):

* ``channel scaling`` — ``make_pipeline(ChannelScaler(), pipeline)``, statistics from each
  fold's training contacts (the paper found normalisation hurt);
* ``augmented`` — ``AugmentedClassifier(pipeline, n_copies=2, noise=0.05, amplitude=0.1,
  shift=2)``: two perturbed copies of every training contact;
* ``seed ensemble`` — ``SeedEnsemble(pipeline, n_members=5)``, probabilities averaged
  (not for the GRU by default: five GRU fits per fold cost 5-10 min here).

Every option is compared with its base on the same out-of-fold contacts (paired bootstrap
over recordings, the repeats pooled: a recording's contacts are resampled together).
Writes ``options.csv`` (one row per configuration, decision time and repeat) and
``options.md``::

    python benchmarks/bench_options.py --jobs 2
    python benchmarks/bench_options.py --quick --out /tmp/options   # smoke test
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import common
import numpy as np
import pandas as pd

from skcontact.choices import TRAINING_OPTIONS
from skcontact.presets import OPTION_SEP

RESULTS = Path(__file__).resolve().parent / "results"
BASES = ("MultiRocket prefix", "Hydra prefix", "GRU")
OPTIONS = ("none", *TRAINING_OPTIONS)
#: Options measured per base by default: a GRU fit to convergence takes 1-2 min here, so
#: its 5-member seed ensemble (5 fits per fold) is left out unless asked for.
DEFAULT_OPTIONS = {"MultiRocket prefix": OPTIONS, "Hydra prefix": OPTIONS,
                   "GRU": ("none", "channel scaling", "augmented")}


@dataclass
class Settings(common.Settings):
    decision_ms: tuple = (50, 100, 200)
    bases: tuple = BASES
    options: tuple | None = None  # None: DEFAULT_OPTIONS of each base
    folds: int = 3
    repeats: int = 2
    QUICK: ClassVar[dict] = {"decision_ms": (50,), "folds": 2, "repeats": 1}


def _fold(d, base, option, repeat, fit_idx, held_idx, data, settings) -> dict:
    from skcontact.utils import torch_threads

    candidate = base if option == "none" else f"{base}{OPTION_SEP}{option}"
    with torch_threads(settings.threads):
        clf = common.candidate_pipeline(d, candidate, quick=settings.quick)
        fitted = common.fit(clf, data.subset(fit_idx))
        predicted = fitted.clf.predict(data.X[held_idx])
    return {"decision_ms": d, "base": base, "option": option, "repeat": repeat,
            "index": held_idx, "predicted": predicted, "fit_s": fitted.fit_s}


def cross_validated(train, settings: Settings) -> list[dict]:
    """Out-of-fold predictions of every configuration, fold by fold."""
    from joblib import Parallel, delayed

    from skcontact.evaluation import RepeatedRecordingCV

    cv = RepeatedRecordingCV(settings.folds, settings.repeats, random_state=0)
    folds = [(i // settings.folds, f, h) for i, (f, h) in
             enumerate(cv.split(train.X, train.y, train.groups))]
    jobs = [(d, b, o, r, f, h) for d in settings.decision_ms for b in settings.bases
            for o in settings.options or DEFAULT_OPTIONS[b] for r, f, h in folds]
    print(f"{len(jobs)} fits", flush=True)
    return Parallel(n_jobs=settings.jobs, verbose=5)(
        delayed(_fold)(*job, train, settings) for job in jobs)


def tables(folds: list[dict], train) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per-repeat accuracies and fit times; paired differences option − base."""
    from skcontact.evaluation.statistics import bootstrap_accuracy, paired_bootstrap

    frame = pd.DataFrame(folds)
    keys = ["decision_ms", "base", "option"]
    pooled, rows = {}, []
    for key, part in frame.groupby([*keys, "repeat"], sort=False):
        predicted = np.empty(len(train.y), dtype=object)
        for row in part.itertuples():
            predicted[row.index] = row.predicted
        pooled.setdefault(key[:3], []).append(predicted)
        rows.append(dict(zip([*keys, "repeat"], key, strict=True),
                         accuracy=float(np.mean(predicted == train.y)),
                         fit_s=float(part.fit_s.median()), n_contacts=len(train.y)))
    repeats = len(next(iter(pooled.values())))
    y_true, groups = np.tile(train.y, repeats), np.tile(train.groups, repeats)
    pairs = []
    for (d, base, option), predicted in pooled.items():
        ours = np.concatenate(predicted)
        acc = bootstrap_accuracy(y_true, ours, groups, random_state=0)
        diff = {"estimate": np.nan, "ci_low": np.nan, "ci_high": np.nan}
        if option != "none" and (d, base, "none") in pooled:
            result = paired_bootstrap(y_true, ours, np.concatenate(pooled[d, base, "none"]),
                                      groups, random_state=0)
            diff = {"estimate": result.difference, "ci_low": result.ci_low,
                    "ci_high": result.ci_high}
        pairs.append({"decision_ms": d, "base": base, "option": option,
                      "accuracy": acc.estimate, "ci_low": acc.ci_low, "ci_high": acc.ci_high,
                      "difference": diff["estimate"], "diff_low": diff["ci_low"],
                      "diff_high": diff["ci_high"]})
    return pd.DataFrame(rows), pd.DataFrame(pairs)


def page(settings, per_repeat, pairs, train, total_s) -> str:
    from skcontact.presets import AUGMENTATION, ENSEMBLE_MEMBERS

    shown = pairs.copy()
    shown["accuracy [95 % CI]"] = [common.interval(r.accuracy, r.ci_low, r.ci_high)
                                   for r in shown.itertuples()]
    shown["option − none [95 % CI]"] = [
        common.interval(r.difference, r.diff_low, r.diff_high, signed=True)
        for r in shown.itertuples()]
    fit = per_repeat.groupby(["decision_ms", "base", "option"], sort=False).fit_s.median()
    shown["median fit (s)"] = [f"{fit[r.decision_ms, r.base, r.option]:.1f}"
                               for r in shown.itertuples()]
    columns = ["decision_ms", "base", "option", "accuracy [95 % CI]", "option − none [95 % CI]",
               "median fit (s)"]
    command = "python benchmarks/bench_options.py " + " ".join(sys.argv[1:])
    return "\n".join([
        "# Training options: channel scaling, augmentation, seed ensembles", "",
        f"Command: `{command.strip()}`. {common.environment(settings.threads)}. "
        f"Total {total_s / 60:.0f} min.", "",
        f"Training split only ({len(train.y)} contacts of {len(np.unique(train.groups))} "
        f"recordings): {settings.repeats} × {settings.folds}-fold grouped cross-validation "
        "(`RepeatedRecordingCV`), every contact predicted once per repeat by a model that "
        f"never saw its recording; n = {settings.repeats} × {len(train.y)} out-of-fold "
        "predictions per row. Accuracy with its 95 % bootstrap interval over recordings; "
        "the difference to the same base without the option, paired on the same "
        "contacts. Augmentation: "
        + ", ".join(f"{k}={v}" for k, v in AUGMENTATION.items())
        + f"; seed ensemble: {ENSEMBLE_MEMBERS} members (2 in --quick).", "",
        common.markdown_table(shown[columns]), ""])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true", help="a smoke test: tiny data, 1 d")
    parser.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    common.add_run_options(parser)
    parser.add_argument("--bases", nargs="+", choices=BASES, default=None,
                        help="base pipelines (default: all)")
    parser.add_argument("--options", nargs="+", choices=OPTIONS, default=None,
                        help="options ('none' is the base itself; default: all for "
                             "MultiRocket prefix, all but the seed ensemble for GRU)")
    args = parser.parse_args(argv)
    chosen = Settings.from_args(args, bases=tuple(args.bases or BASES),
                                options=tuple(args.options) if args.options else None)
    start = time.perf_counter()
    (train,) = common.load_splits("train", quick=chosen.quick)
    per_repeat, pairs = tables(cross_validated(train, chosen), train)
    args.out.mkdir(parents=True, exist_ok=True)
    per_repeat.to_csv(args.out / "options.csv", index=False)
    (args.out / "options.md").write_text(
        page(chosen, per_repeat, pairs, train, time.perf_counter() - start))
    print(f"options: wrote {args.out / 'options.csv'}, {args.out / 'options.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
