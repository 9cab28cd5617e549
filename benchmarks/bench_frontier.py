"""The accuracy–latency frontier: skcontact, the paper's pipelines and the anchors.

Every method is fitted on the built-in training split and scored once on the built-in
``benchmark`` split (300 recordings, ~900 contacts, object placements of neither training
nor test), at the decision times of ``skcontact.evaluation.DECISION_TIMES_MS`` (ms after
the onset; data time, one model time comes on top):

* ``paper`` — the paper's three pipelines (``skcontact.presets.paper_pipeline``), each fitted
  once; at ``d`` it decides by the vote over its voting windows complete by ``d``
  (``truncated_predictions``), at its own latency and later by its full vote;
* ``skcontact`` — at each ``d``, the best pipeline that has decided by ``d``: candidates
  decide exactly at some ``d' <= d`` of the grid, either by sliding windows of 40 samples
  whose ends lie in the last 40 ms before ``d'`` (Δstep 1) and a soft vote over all
  of them (hard for the ridge heads of the ROCKET models and Hydra), with ConvTran, GRU,
  MiniRocket, MultiRocket or Hydra (``skcontact.classifiers.convolution_based``) as the
  window classifier, or by
  one window holding the whole prefix up to ``d'`` (``ContactWindows(length=None)``) with
  MultiRocket or Hydra; a candidate "<base> + <option>" adds a training option (channel
  scaling, augmentation, a seed ensemble: ``skcontact.presets.with_option``); the
  candidate and ``d'`` are chosen by grouped cross-validation on the training recordings
  only (3 folds; the benchmark split is looked at once, for the chosen one). A decision
  available at ``d'`` is available at every later ``d``, so the curve cannot fall because
  windows of a fixed length slide past the impact;
* ``baseline`` — the anchors of ``frontier_anchors.py`` (run it first, in the benchmark
  virtualenv with aeon): the class-prior floor, MiniRocket, MultiRocket, Arsenal, 1-NN DTW,
  a summary-statistics forest, Hydra and MultiRocket-Hydra on the whole prefix up to ``d``.

Early deciders (each contact its own decision time): the default ``ContactClassifier``
under ``MajorityVote``'s confidence and exact early-stop rules, and under the confidence
exit calibrated on the training recordings (``calibrate_confidence``), beside the
anchors' TEASER and probability-threshold classifiers. Paired comparisons (recording-level paired
bootstrap on the same benchmark contacts) of the best skcontact pipeline against every
anchor at every decision time use the anchors' saved predictions.

Writes ``frontier.csv``, ``early.csv``, ``frontier.png`` and ``frontier.md`` (and the
per-contact predictions ``frontier_predictions.npz``) into ``--out``::

    python benchmarks/frontier_anchors.py --jobs 2     # the anchors (benchmark venv)
    python benchmarks/bench_frontier.py --jobs 2       # then this (either venv)
    python benchmarks/bench_frontier.py --quick --out /tmp/f   # smoke test
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import common
import numpy as np
import pandas as pd

from skcontact.choices import TRAINING_OPTIONS
from skcontact.evaluation import choose_per_decision_time
from skcontact.presets import OPTION_SEP, default_candidates

RESULTS = Path(__file__).resolve().parent / "results"
#: Candidates the cross-validation chooses among, at every decision time: a window
#: classifier on sliding 40-sample windows, or "<classifier> prefix" on the whole prefix.
BASES = ("ConvTran", "GRU", "MiniRocket", "MultiRocket", "MultiRocket prefix", "Hydra",
         "Hydra prefix")
#: The candidates: the package's (``skcontact.presets.default_candidates()``, what
#: ``choose_recommendations`` chooses among) and ConvTran on sliding windows; not the GRU
#: (never chosen, at most 0.60 cross-validated where the ROCKET models reached 0.63-0.88,
#: and the costliest fit after ConvTran). The committed run (2026-12-21) predates
#: "Hydra prefix + augmented" in the package's list: it had the others.
CANDIDATES = ("ConvTran", *default_candidates())
#: Every name --candidates accepts.
CHOICES = (*BASES, *(f"{b}{OPTION_SEP}{o}" for b in BASES for o in TRAINING_OPTIONS))
#: Early-decision rules of the default classifier (MajorityVote parameters).
EARLY_RULES = {
    "exact early stop": {"early_stop": True},
    "confidence 0.9": {"confidence": 0.9, "min_predictions": 2},
    "confidence 0.8": {"confidence": 0.8, "min_predictions": 2},
    "confidence 0.7": {"confidence": 0.7, "min_predictions": 2},
}


@dataclass
class Settings(common.Settings):
    decision_ms: tuple = (25, 50, 75, 100, 150, 200, 300)
    candidates: tuple = CANDIDATES
    folds: int = 3
    anchors: Path | None = None
    # the anchors' saved predictions cover the whole benchmark split, not --quick's few
    # recordings: a smoke test leaves them out
    QUICK: ClassVar[dict] = {"decision_ms": (50, 150), "folds": 2, "anchors": None,
                             "candidates": ("GRU", "MiniRocket", "MultiRocket prefix")}


def _fit_predict(clf, train, bench, settings):
    from skcontact.utils import torch_threads

    with torch_threads(settings.threads):
        fitted = common.fit(clf, train)
    return fitted.clf, fitted.clf.predict(bench.X), fitted.fit_s


# -- the three families ------------------------------------------------------------------------
def paper_family(train, bench, settings):
    """The paper's pipelines, fitted once, decided by each budget's truncated vote."""
    from joblib import Parallel, delayed

    from skcontact.evaluation import frontier_row, truncated_predictions
    from skcontact.presets import MODELS, paper_pipeline

    names = {"gru": "GRU", "lstm": "LSTM", "convtran": "ConvTran"}
    pipelines = [paper_pipeline(m, **common.fit_params(settings.quick)).set_params(random_state=0)
                 for m in MODELS]
    fitted = Parallel(n_jobs=settings.jobs)(
        delayed(_fit_predict)(p, train, bench, settings) for p in pipelines)
    rows, predictions, models = [], {}, {}
    for model, (clf, _, fit_s) in zip(MODELS, fitted, strict=True):
        method = f"paper {names[model]} (λ {clf.decision_latency_ms():.0f} ms)"
        models[model] = clf
        for d, y_pred in truncated_predictions(clf, bench.X, settings.decision_ms).items():
            rows.append(frontier_row(method, "paper", d, bench.y, y_pred, bench.groups))
            predictions[method, d] = y_pred
        print(f"paper {model}: fitted in {fit_s:.0f} s", flush=True)
    return rows, predictions, models


def skcontact_family(train, bench, cv, settings):
    """At each decision time the CV-chosen decide-at-d pipeline, fitted on all training
    recordings and scored once on the benchmark split."""
    from joblib import Parallel, delayed

    from skcontact.evaluation import frontier_row

    best = choose_per_decision_time(cv)
    pipelines = sorted({(r.decides_at, r.candidate) for r in best.itertuples()})
    fitted = Parallel(n_jobs=settings.jobs)(
        delayed(_fit_predict)(common.candidate_pipeline(at, candidate, quick=settings.quick), train,
                              bench, settings)
        for at, candidate in pipelines)
    fitted = dict(zip(pipelines, fitted, strict=True))
    rows, predictions = [], {}
    for row in best.itertuples():
        _, y_pred, fit_s = fitted[row.decides_at, row.candidate]
        result = frontier_row("skcontact (CV-chosen)", "skcontact", row.decision_ms, bench.y,
                              y_pred, bench.groups)
        result.update(chosen=row.candidate, decides_at_ms=row.decides_at,
                      cv_accuracy=row.cv_accuracy, fit_s=fit_s)
        rows.append(result)
        predictions["skcontact (CV-chosen)", row.decision_ms] = y_pred
        print(f"skcontact {row.decision_ms:5.0f} ms: {row.candidate} deciding at "
              f"{row.decides_at:.0f} ms, benchmark "
              f"{common.interval(result['accuracy'], result['ci_low'], result['ci_high'])}",
              flush=True)
    return rows, predictions


#: Accuracy the calibrated exit may lose against the full vote (out of fold, training).
EXIT_MAX_DROP = 0.02


def calibrated_rule(train, settings) -> tuple[str, dict]:
    """The confidence exit of the paper's ConvTran pipeline chosen by grouped CV on the
    training recordings (``calibrate_confidence``: earliest mean decision within
    EXIT_MAX_DROP of the full vote's accuracy)."""
    from skcontact.evaluation import calibrate_confidence
    from skcontact.presets import paper_pipeline

    pipeline = paper_pipeline("convtran", **common.fit_params(settings.quick)).set_params(
        random_state=0)
    found = calibrate_confidence(pipeline, train.X, train.y, train.groups,
                                 max_drop=EXIT_MAX_DROP, cv=settings.folds,
                                 n_jobs=settings.jobs)
    print("calibrated exit (training CV):\n" + found.table.round(3).to_string(), flush=True)
    if found.confidence is None:
        return "calibrated exit: none kept the accuracy", {}
    rule = {key.removeprefix("vote__"): value for key, value in found.vote_params().items()}
    return f"calibrated exit {found.confidence:g}", rule


def early_family(model, bench, calibrated=None) -> list[dict]:
    """The default classifier's early-decision rules: each contact's decision time."""
    from skcontact.evaluation import early_summary, revoted

    rows = []
    rules = dict(EARLY_RULES)
    if calibrated is not None:
        rules[calibrated[0]] = calibrated[1]
    for name, rule in rules.items():
        clf = revoted(model)
        clf.vote_ = clf.vote_.set_params(**rule)
        y_pred, _, latency = clf.predict_with_latency(bench.X)
        rows.append(early_summary(f"ConvTran, {name}", "skcontact", bench.y, y_pred, latency))
    return rows


# -- anchors, comparisons, report -------------------------------------------------------------
def comparisons(bench, ours: dict, anchors: dict) -> pd.DataFrame:
    """skcontact's CV-chosen pipeline against each anchor and paper pipeline, paired on the
    same benchmark contacts at every decision time."""
    from skcontact.evaluation.statistics import paired_bootstrap

    table = []
    for (method, d), theirs in sorted(anchors.items(), key=lambda item: (item[0][1],
                                                                          item[0][0])):
        mine = ours.get(("skcontact (CV-chosen)", d))
        if mine is None or theirs is None:
            continue
        paired = paired_bootstrap(bench.y, mine, theirs, bench.groups, random_state=0)
        table.append({"decision_ms": d, "against": method, "skcontact": paired.accuracy_a,
                      "it": paired.accuracy_b, "difference": paired.difference,
                      "ci_low": paired.ci_low, "ci_high": paired.ci_high,
                      "p_value": paired.p_value})
    return pd.DataFrame(table)


def plot(frontier: pd.DataFrame, path: Path) -> Path:
    import matplotlib.pyplot as plt

    figure, ax = plt.subplots(figsize=(7.5, 4.6), layout="constrained")
    styles = {"skcontact": ("-", 2.4), "paper": ("--", 1.4), "baseline": (":", 1.2)}
    for (family, method), rows in frontier.groupby(["family", "method"], sort=True):
        rows = rows.dropna(subset=["accuracy"]).sort_values("decision_ms")
        line, width = styles.get(family, ("-", 1.0))
        ax.plot(rows.decision_ms, rows.accuracy, line, lw=width, marker="o", ms=3,
                label=method)
        if family == "skcontact":
            ax.fill_between(rows.decision_ms, rows.ci_low, rows.ci_high, alpha=0.2)
    ax.set_xlabel("decision time after the onset (ms, data time)")
    ax.set_ylabel("accuracy on the benchmark split")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="lower right")
    return common.save_figure(figure, path)


def verdicts(pairs: pd.DataFrame) -> list[str]:
    """One line per decision time: where skcontact wins, ties or loses, and by how much."""
    lines = []
    for d, rows in pairs.groupby("decision_ms", sort=True):
        losses = rows[rows.ci_high < 0]
        wins = rows[rows.ci_low > 0]
        ties = rows[(rows.ci_low <= 0) & (rows.ci_high >= 0)]
        text = f"- {d:.0f} ms: above {len(wins)}, not separable from {len(ties)}"
        if len(ties):
            text += " (" + ", ".join(ties.against) + ")"
        text += f", below {len(losses)}"
        if len(losses):
            text += " (" + ", ".join(
                f"{r.against} by {common.interval(-r.difference, -r.ci_high, -r.ci_low)}"
                for r in losses.itertuples()) + ")"
        lines.append(text + ".")
    return lines


def _candidates_option(settings) -> str:
    if settings.quick or settings.candidates == CANDIDATES:
        return ""
    return " --candidates " + shlex.join(settings.candidates)


def page(settings, frontier, cv, pairs, early, train, bench, total_s) -> str:
    table = frontier.assign(cell=[common.interval(r.accuracy, r.ci_low, r.ci_high)
                                  for r in frontier.itertuples()]).pivot_table(
        index="method", columns="decision_ms", values="cell", aggfunc="first", sort=False)
    table.columns = [f"{c:.0f} ms" for c in table.columns]
    chosen = choose_per_decision_time(cv)
    human = frontier[frontier.family == "skcontact"][["decision_ms", "recall_human"]]
    return "\n".join([
        "# The accuracy–latency frontier on the benchmark split",
        "",
        f"Command: `python benchmarks/bench_frontier.py{' --quick' if settings.quick else ''}"
        f"{' --jobs ' + str(settings.jobs) if settings.jobs > 1 else ''}"
        f"{_candidates_option(settings)}`."
        f" {common.environment(settings.threads)}. Total {total_s / 60:.0f} min.",
        "",
        f"Fitted on the training split ({len(train)} contacts of {len(set(train.groups))} "
        f"recordings), scored once on the benchmark split ({len(bench)} contacts of "
        f"{len(set(bench.groups))} recordings, other object placements). Accuracy with its "
        "95 % interval (bootstrap over recordings). Decision time = the last sample used, "
        "ms after the onset; a real loop adds one model time (0.1–1 ms here).",
        "",
        "## Accuracy at each decision time",
        "",
        common.markdown_table(table.reset_index()),
        "",
        "![frontier](frontier.png)",
        "",
        "## skcontact against every other method, paired on the same contacts",
        "",
        "Difference skcontact − it with its 95 % paired-bootstrap interval (recordings "
        "resampled jointly). 'Not separable': the interval contains 0.",
        "",
        *verdicts(pairs),
        "",
        "## What the cross-validation chose (training recordings only)",
        "",
        common.markdown_table(chosen.round(3)),
        "",
        "Recall of `human` of the chosen pipeline (benchmark): "
        + ", ".join(f"{r.decision_ms:.0f} ms {r.recall_human:.3f}" for r in human.itertuples())
        + ". " + common.RECALL_NOTE,
        "",
        "## Early deciders (each contact its own decision time, over the 300 ms horizon)",
        "",
        "The paper's ConvTran pipeline (fitted once) under MajorityVote's early rules; the "
        "calibrated exit is the confidence threshold that `calibrate_confidence` chose by "
        f"{settings.folds}-fold grouped CV on the training recordings (earliest mean decision "
        f"within {EXIT_MAX_DROP} of the full vote's out-of-fold accuracy).",
        "",
        common.markdown_table(early.round(3)),
        "",
    ])


def run(settings: Settings, out: Path) -> list[Path]:
    start = time.perf_counter()
    train, bench = common.load_splits("train", "benchmark", quick=settings.quick)
    print(f"train {train!r}\nbenchmark {bench!r}", flush=True)
    paper_rows, predictions, models = paper_family(train, bench, settings)
    cv = common.cross_validated(train, settings.decision_ms, settings.candidates,
                                  settings, folds=settings.folds)
    ours, ours_predictions = skcontact_family(train, bench, cv, settings)
    predictions.update(ours_predictions)
    anchor_rows, anchor_predictions, anchor_early = common.load_anchors(settings.anchors,
                                                                 settings.decision_ms)
    others = {k: v for k, v in predictions.items() if k[0] != "skcontact (CV-chosen)"}
    pairs = comparisons(bench, ours_predictions, {**others, **anchor_predictions})
    frontier = pd.concat([pd.DataFrame(ours), pd.DataFrame(paper_rows), anchor_rows],
                         ignore_index=True)
    recall = [c for c in frontier.columns if c.startswith("recall_")]
    frontier = frontier.reindex(columns=common.FRONTIER_COLUMNS
                                + sorted(recall, key=lambda c: c != "recall_human"))
    numeric = [c for c in frontier.columns if c not in ("method", "family")]
    frontier[numeric] = frontier[numeric].apply(pd.to_numeric)
    calibrated = calibrated_rule(train, settings)
    early = pd.concat([pd.DataFrame(early_family(models["convtran"], bench, calibrated)),
                       anchor_early],
                      ignore_index=True)[common.EARLY_COLUMNS]
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "frontier.csv", out / "early.csv", out / "frontier_cv.csv",
             out / "frontier_comparisons.csv"]
    for path, frame in zip(paths, (frontier, early, cv, pairs), strict=True):
        frame.to_csv(path, index=False)
    np.savez_compressed(out / "frontier_predictions.npz", y_true=bench.y.astype(str),
                        groups=bench.groups, **{f"{m}@{d:g}": np.asarray(p).astype(str)
                                                for (m, d), p in predictions.items()
                                                if p is not None})
    paths += [out / "frontier_predictions.npz", plot(frontier, out / "frontier.png")]
    md = out / "frontier.md"
    md.write_text(page(settings, frontier, cv, pairs, early, train, bench,
                       time.perf_counter() - start))
    return [*paths, md]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="two decision times, a few recordings, tiny fits: a smoke test")
    parser.add_argument("--out", type=Path, default=RESULTS,
                        help="folder for the results (default benchmarks/results)")
    parser.add_argument("--anchors", type=Path, default=RESULTS,
                        help="folder of frontier_anchors.py's results (default "
                             "benchmarks/results)")
    common.add_run_options(parser)
    parser.add_argument("--candidates", nargs="+", choices=CHOICES, default=None,
                        help="the candidates the CV chooses among (default: all)")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    chosen = Settings.from_args(args, anchors=args.anchors,
                                candidates=tuple(args.candidates or CANDIDATES))
    written = run(chosen, args.out)
    print("frontier: wrote " + ", ".join(map(str, written)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
