"""The anchors of the accuracy–latency frontier: the methods skcontact must be compared with.

For every decision time ``d`` of :data:`skcontact.evaluation.DECISION_TIMES_MS` (ms after
the onset) each anchor is fitted on the built-in training split and predicts the built-in
``benchmark`` split, fed exactly the signal a robot has at ``d``: the whole prefix of each
contact segment, from its first sample (200 ms before the onset) to ``d`` after it —
``ContactWindows(mode="fixed", length=None, offset_ms=d)``, ``40 + d / 5`` samples, one
window per contact, one model per ``d``, decided by
``ContactClassifier(windows, estimator, vote=MajorityVote(n_predictions=1))``:

* the class-prior floor (scikit-learn ``DummyClassifier(strategy="prior")``);
* MiniRocket (:class:`skcontact.classifiers.convolution_based.MiniRocketClassifier`, the
  fast path) and
  MultiRocket (sktime's ``MultiRocketMultivariate`` + the same ridge head,
  :class:`skcontact.classifiers.convolution_based.MultiRocketClassifier`);
* sktime's Arsenal, 1-NN DTW (Sakoe-Chiba band 10 %) and a summary-statistics forest
  (``make_baseline("summary")``);
* Hydra and MultiRocket-Hydra from aeon (sktime 1.3.0 has neither).

Early classifiers choose their own decision time per contact over the 300 ms horizon,
through their own early-classification API (``predict``, then ``update_predict`` on ever
longer prefixes of the contacts still undecided, one classification point every 25 ms
after the onset): TEASER and the probability-threshold early classifier. sktime 1.3.0's
classes of those names are broken (checked on every run, reported in the page), so aeon's
are used. Each is summarised by ``skcontact.evaluation.early_summary``.

aeon is a benchmark-only dependency and downgrades numpy/pandas/numba: install it in a
separate virtual environment, never in the package's own::

    python3 -m venv .venv-bench && . .venv-bench/bin/activate
    pip install torch==2.13.0 && pip install -e ".[all,benchmark]"
    python benchmarks/frontier_anchors.py --jobs 2        # the full run (results/)
    python benchmarks/frontier_anchors.py --quick --out /tmp/anchors   # about a minute

Without aeon the aeon anchors are skipped with a note. Writes ``frontier_anchors.csv``,
``early_anchors.csv``, ``frontier_anchors.md`` and the per-contact predictions
``frontier_anchors_predictions.npz`` (``"method@d"`` -> labels in benchmark order, for
``bench_frontier.py``'s paired comparisons) into ``--out``. One seed
(``random_state=0``) for every stochastic anchor: anchors, not the subject of the study.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import common
import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.utils.validation import check_is_fitted

RESULTS = Path(__file__).resolve().parent / "results"
FAMILY = "baseline"
SEED = 0
ONSET_INDEX = 40  # samples before the onset in every built-in segment (200 ms at 200 Hz)
SAMPLING_RATE = 200
#: Where early classifiers may decide: every 25 ms after the onset, up to the horizon.
EARLY_POINTS_MS = tuple(range(25, 301, 25))
#: Arsenal's ensemble: sktime's default kernels (2,000 ROCKET kernels per member), 10
#: members instead of the default 25 — at 25 one decision time took ≈ 6 min (fit 76 s,
#: predicting the 887 benchmark contacts 266 s, 300 ms prefixes, loaded 2-core machine).
ARSENAL_ESTIMATORS = 10
#: The libraries whose versions the page names.
LIBRARIES = ("numpy", "pandas", "numba", "scikit-learn", "torch", "sktime", "aeon")


def prefix_length(decision_ms: float) -> int:
    """Samples a robot has at ``decision_ms`` after the onset: the segment start to then.

    >>> prefix_length(25), prefix_length(300)
    (45, 100)
    """
    return ONSET_INDEX + round(decision_ms * SAMPLING_RATE / 1000)


def decision_ms_of(n_timepoints_seen) -> np.ndarray:
    """Decision time (ms after the onset) of a decision taken after ``n`` time points.

    >>> decision_ms_of([45, 100]).tolist()
    [25.0, 300.0]
    """
    return (np.asarray(n_timepoints_seen, dtype=float) - ONSET_INDEX) * 1000 / SAMPLING_RATE


def _writeable_float64(X) -> np.ndarray:
    """A writeable, C-ordered float64 copy: window views are read-only, and sktime's and
    aeon's numba code has no signature for read-only arrays (MultiRocket crashes)."""
    return np.array(X, dtype=np.float64, order="C", copy=True)


# -- window-level estimators that skcontact.registry does not have (aeon's) ----------------
class AeonClassifier(ClassifierMixin, BaseEstimator):
    """An aeon classifier in the window-level estimator slot: fitted on a writeable
    float64 copy of the windows (they are read-only views), labels as given."""

    def __init__(self, estimator=None):
        self.estimator = estimator

    def fit(self, X, y):
        self.estimator_ = clone(self.estimator).fit(_writeable_float64(X), np.asarray(y))
        self.classes_ = np.asarray(self.estimator_.classes_)
        return self

    def predict(self, X):
        check_is_fitted(self, "estimator_")
        return np.asarray(self.estimator_.predict(_writeable_float64(X)))


# -- the anchors --------------------------------------------------------------------------
@dataclass(frozen=True)
class Anchor:
    """One anchor: its name in the results, what it is, and how to build it."""

    key: str
    method: str
    needs: str  # "sklearn", "sktime" or "aeon"
    description: str


ANCHORS = (
    Anchor("floor", "class-prior floor", "sklearn",
           "scikit-learn `DummyClassifier(strategy='prior')`: always the training majority"),
    Anchor("minirocket", "MiniRocket", "sktime",
           "`skcontact.classifiers.convolution_based.MiniRocketClassifier(n_kernels=10_000, "
           "max_dilations_per_kernel=32)`: sktime's `MiniRocketMultivariate`, its numba kernel "
           "called directly, `StandardScaler(with_mean=False)` + `RidgeClassifierCV(alphas="
           "logspace(-3, 3, 10))`"),
    Anchor("multirocket", "MultiRocket", "sktime",
           "sktime `MultiRocketMultivariate(num_kernels=6_250, max_dilations_per_kernel=32)` "
           "(49,728 features: 4 poolings of the series and of its first difference) + the same "
           "scaler and ridge head, on writeable float64 copies"),
    Anchor("arsenal", "Arsenal", "sktime",
           f"sktime `Arsenal(num_kernels=2000, n_estimators={ARSENAL_ESTIMATORS}, "
           "rocket_transform='rocket')` through `SktimeClassifier`: an ensemble of ROCKET + "
           "ridge members weighted by their CV accuracy (25 members by default: reduced, "
           "see the notes)"),
    Anchor("knn-dtw", "1-NN DTW", "sktime",
           "sktime `KNeighborsTimeSeriesClassifier(n_neighbors=1, distance='dtw', "
           "distance_params={'window': 0.1})` through `SktimeClassifier` "
           "(`make_baseline('knn-dtw')`): multivariate DTW on the raw channels, "
           "Sakoe-Chiba band 10 % of the length"),
    Anchor("summary", "summary forest", "sklearn",
           "`make_baseline('summary')`: `SummaryFeatures` (mean, std, min, max, quartiles of "
           "each channel) + `RandomForestClassifier(n_estimators=200)`"),
    Anchor("hydra", "Hydra", "aeon",
           "aeon `HydraClassifier(n_kernels=8, n_groups=64)` (torch): competing-kernel counts "
           "of the series and its first difference, sparse scaling, `RidgeClassifierCV`"),
    Anchor("mr-hydra", "MultiRocket-Hydra", "aeon",
           "aeon `MultiRocketHydraClassifier(n_kernels=8, n_groups=64)`: Hydra's and "
           "MultiRocket's (6,250 kernels) features concatenated, `RidgeClassifierCV`"),
)
ANCHORS_BY_KEY = {a.key: a for a in ANCHORS}
#: The cheapest anchors: what ``--quick`` runs.
QUICK_ANCHORS = ("floor", "summary", "minirocket", "knn-dtw", "hydra")

EARLY = {
    "teaser": ("TEASER (aeon)",
               "aeon `TEASER`: one base classifier per classification point and a one-class "
               "SVM (gamma grid-searched) on its training probabilities that accepts a "
               "prediction; the number of consecutive accepted, agreeing predictions "
               "needed (2-5) is tuned on the training split for the harmonic mean"),
    "teaser-prefix-cv": ("TEASER (aeon, prefix CV)",
                         "aeon `TEASER` as above, with one change (`prefix_teaser` in the "
                         "script): the cross-validated training probabilities that train each "
                         "point's one-class SVM and tune the consecutive count come from the "
                         "prefixes that point sees; aeon 1.6.0 computes them on the full "
                         "300 ms series at every point"),
    "probability-threshold": ("probability threshold (aeon)",
                              "aeon `ProbabilityThresholdEarlyClassifier(probability_threshold="
                              "0.85, consecutive_predictions=1)`: one base classifier per "
                              "classification point; decides once the top class probability "
                              "is >= 0.85"),
}


@dataclass
class Settings(common.Settings):
    """What one run does: the full run, or ``--quick``."""

    decision_ms: tuple = ()
    anchors: tuple = ()
    early: tuple = ()
    notes: list = field(default_factory=list)
    QUICK: ClassVar[dict] = {"decision_ms": (50, 150), "anchors": QUICK_ANCHORS,
                             "early": ("probability-threshold",)}


def build_estimator(key: str, settings: Settings):
    """The window-level estimator of one anchor (random_state=0 where stochastic)."""
    from skcontact.registry import make, make_baseline

    jobs, threads = settings.jobs, settings.threads
    if key == "floor":
        return make_baseline("dummy", random_state=SEED)
    if key in ("minirocket", "multirocket"):
        return make(key, random_state=SEED, n_jobs=threads)
    if key == "arsenal":
        from sktime.classification.kernel_based import Arsenal

        from skcontact.interop import SktimeClassifier

        return SktimeClassifier(
            Arsenal(num_kernels=2000, n_estimators=ARSENAL_ESTIMATORS, rocket_transform="rocket",
                    n_jobs=jobs, random_state=SEED),
            random_state=SEED,
        )
    if key == "knn-dtw":
        return make_baseline("knn-dtw", random_state=SEED, estimator__n_jobs=jobs)
    if key == "summary":
        return make_baseline("summary", random_state=SEED, randomforestclassifier__n_jobs=jobs)
    if key == "hydra":
        from aeon.classification.convolution_based import HydraClassifier

        return AeonClassifier(HydraClassifier(n_jobs=threads, random_state=SEED))
    if key == "mr-hydra":
        from aeon.classification.convolution_based import MultiRocketHydraClassifier

        return AeonClassifier(MultiRocketHydraClassifier(n_jobs=threads, random_state=SEED))
    raise ValueError(f"unknown anchor {key!r}")


def early_base_estimator(settings: Settings):
    """The base classifier every early classifier builds at each classification point."""
    from aeon.classification.interval_based import TimeSeriesForestClassifier

    return TimeSeriesForestClassifier(n_estimators=5 if settings.quick else 50,
                                      n_jobs=settings.jobs, random_state=SEED)


EARLY_BASE = (
    "aeon `TimeSeriesForestClassifier(n_estimators=50)` (mean, std and slope of random "
    "intervals of every channel, a forest of 50 trees; probabilities = tree votes), the same "
    "base for all, so that they differ only in their decision rule. Why not aeon's "
    "defaults (measured while developing this script, on the 300 ms prefixes, while the "
    "data set was being regenerated — earlier versions — on a machine loaded 5-8 times over "
    "its 2 cores): one fit + one "
    "prediction of the benchmark took 129 + 174 s with DrCIF of 200 trees (the "
    "probability-threshold default; accuracy 0.892) and 320 + 141 s with MUSE (TEASER's "
    "multivariate default; 0.902), and an early classifier fits one base per classification "
    "point (12 here; TEASER 6 per point: 5 more for its cross-validated training "
    "probabilities). Even DrCIF with 25 trees made the probability-threshold classifier "
    "alone take 403 s to fit and 501 s to predict; the 50-tree forest took 3.8 + 2.0 s per "
    "fit + prediction (accuracy 0.781 at 300 ms), so these early anchors are limited by a "
    "weaker base than the window anchors'"
)


def prefix_teaser():
    """aeon's TEASER with its one-class SVMs trained on the prefixes' probabilities.

    aeon 1.6.0's ``TEASER._fit_estimator`` fits the base classifier of classification point
    ``i`` on ``X[:, :, :point]`` but gets its cross-validated training probabilities — the
    one-class SVM's training data, and what the number of consecutive decisions is tuned
    on — from ``cross_val_predict(estimator, X, ...)`` on the FULL series. This subclass
    hands ``_fit_estimator`` the prefix, so both come from the series the point sees; the
    rest is aeon's code.
    """
    from aeon.classification.early_classification import TEASER

    class PrefixTEASER(TEASER):
        def _fit_estimator(self, X, y, i, rng):
            point = self._classification_points[i]
            return super()._fit_estimator(X[:, :, :point], y, i, rng)

    return PrefixTEASER


def build_early(key: str, settings: Settings, points: list[int]):
    from aeon.classification.early_classification import (
        TEASER,
        ProbabilityThresholdEarlyClassifier,
    )

    base = early_base_estimator(settings)
    if key in ("teaser", "teaser-prefix-cv"):
        cls = TEASER if key == "teaser" else prefix_teaser()
        return cls(estimator=base, classification_points=points, n_jobs=settings.jobs,
                   random_state=SEED)
    return ProbabilityThresholdEarlyClassifier(
        estimator=base, probability_threshold=0.85, consecutive_predictions=1,
        classification_points=points, n_jobs=settings.jobs, random_state=SEED,
    )


# -- running ------------------------------------------------------------------------------
def run_anchor(anchor: Anchor, d: float, train, bench, settings: Settings):
    """Fit one anchor on the training prefixes ending at ``d``, predict the benchmark's."""
    from skcontact import ContactClassifier, ContactWindows, MajorityVote
    from skcontact.utils import torch_threads

    windows = ContactWindows(mode="fixed", length=None, offset_ms=d)
    clf = ContactClassifier(windows=windows, estimator=build_estimator(anchor.key, settings),
                            vote=MajorityVote(kind="hard", n_predictions=1), random_state=SEED)
    with torch_threads(settings.threads), warnings.catch_warnings():
        warnings.simplefilter("ignore", category=FutureWarning)
        warnings.simplefilter("ignore", category=DeprecationWarning)
        start = time.perf_counter()
        clf.fit(train.X, train.y, groups=train.groups)
        fit_s = time.perf_counter() - start
        schedule = clf.decision_schedule_
        assert schedule.length == prefix_length(d) and schedule.n_windows == 1, schedule
        start = time.perf_counter()
        y_pred = clf.predict(bench.X)
        predict_s = time.perf_counter() - start
    return y_pred, fit_s, predict_s


def stream_decisions(clf, X, points) -> tuple[np.ndarray, np.ndarray]:
    """Each contact's label and the number of time points it was decided after.

    The early-classification API as a robot would use it: ``predict`` on the first
    classification point's prefix, then ``update_predict`` on the next, longer prefix of
    only the contacts still undecided (order kept), until every contact is decided (the
    classifier must decide at the last point).
    """
    n = len(X)
    labels = np.empty(n, dtype=object)
    seen = np.zeros(n, dtype=np.int64)
    active = np.arange(n)
    clf.reset_state_info()
    for k, point in enumerate(points):
        prefix = _writeable_float64(X[active, :, :point])
        predicted, decided = clf.predict(prefix) if k == 0 else clf.update_predict(prefix)
        decided = np.asarray(decided, dtype=bool)
        labels[active[decided]] = np.asarray(predicted, dtype=object)[decided]
        seen[active[decided]] = point
        active = active[~decided]
        if not active.size:
            break
    if active.size:
        raise RuntimeError(f"{type(clf).__name__} left {active.size} contacts undecided at "
                           f"the last classification point ({points[-1]} time points)")
    return labels, seen


def run_early(key: str, train, bench, settings: Settings):
    from skcontact.utils import torch_threads

    points = [prefix_length(d) for d in EARLY_POINTS_MS]
    horizon = prefix_length(EARLY_POINTS_MS[-1])
    clf = build_early(key, settings, points)
    with torch_threads(settings.threads), warnings.catch_warnings():
        warnings.simplefilter("ignore", category=FutureWarning)
        start = time.perf_counter()
        clf.fit(_writeable_float64(train.X[:, :, :horizon]), np.asarray(train.y, dtype=str))
        fit_s = time.perf_counter() - start
        start = time.perf_counter()
        labels, seen = stream_decisions(clf, bench.X[:, :, :horizon], points)
        predict_s = time.perf_counter() - start
    return labels, decision_ms_of(seen), fit_s, predict_s


def check_sktime_early() -> list[str]:
    """What sktime's TEASER and ProbabilityThresholdEarlyClassifier do, on tiny data."""
    try:
        import sktime
        from sktime.classification.early_classification import (
            TEASER,
            ProbabilityThresholdEarlyClassifier,
        )
        from sktime.classification.interval_based import TimeSeriesForestClassifier
    except ImportError as error:
        return [f"sktime's early classifiers could not be imported: {error}"]
    rng = np.random.default_rng(0)
    X = rng.normal(size=(24, 1, 30))  # univariate: sktime's forest takes no other
    y = np.repeat(["a", "b", "c"], 8)
    X[y == "b"] += 1.0
    found = []
    for cls in (TEASER, ProbabilityThresholdEarlyClassifier):
        name = f"sktime {sktime.__version__} `{cls.__name__}`"
        clf = cls(estimator=TimeSeriesForestClassifier(n_estimators=5, random_state=0),
                  classification_points=[10, 20, 30], random_state=0)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                clf.fit(X, y)
        except Exception as error:  # what is broken is the finding
            found.append(f"{name}: `fit` raises `{type(error).__name__}: {error}`")
            continue
        try:
            out = clf.predict(X)
        except Exception as error:
            found.append(f"{name}: `predict` raises `{type(error).__name__}: {error}`")
            continue
        if isinstance(out, tuple) and len(out) == 2:
            found.append(f"{name}: `predict` returns a (prediction, decision) pair: works")
        else:
            found.append(
                f"{name}: `predict` on {len(X)} series returns {type(out).__name__} of "
                f"shape {np.shape(out)} (labels only), not the (prediction, decision) pair of "
                f"sktime's early-classification API (`BaseEarlyClassifier.predict`): it "
                f"derives from `{cls.__mro__[1].__name__}` and has "
                f"{'an' if hasattr(clf, 'update_predict') else 'no'} `update_predict`"
            )
    return found


def run(settings: Settings, out: Path) -> list[Path]:
    import pandas as pd

    from skcontact.datasets import panda_contacts_info
    from skcontact.evaluation import early_summary, frontier_row

    run_start = time.perf_counter()
    train, bench = common.load_splits("train", "benchmark", quick=settings.quick)
    print(f"train {train!r}\nbenchmark {bench!r}", flush=True)
    rows, timings, early_rows, predictions = [], [], [], {}
    for d in settings.decision_ms:
        for key in settings.anchors:
            anchor = ANCHORS_BY_KEY[key]
            y_pred, fit_s, predict_s = run_anchor(anchor, d, train, bench, settings)
            row = frontier_row(anchor.method, FAMILY, d, bench.y, y_pred, bench.groups)
            rows.append(row)
            predictions[f"{anchor.method}@{d:g}"] = np.asarray(y_pred).astype(str)
            timings.append({"method": anchor.method, "decision_ms": float(d), "fit_s": fit_s,
                            "predict_s": predict_s})
            print(f"{d:5.0f} ms  {anchor.method:20s} accuracy "
                  f"{common.interval(row['accuracy'], row['ci_low'], row['ci_high'])}  fit "
                  f"{fit_s:7.1f} s  "
                  f"predict {predict_s:7.1f} s", flush=True)
    early_timings = []
    for key in settings.early:
        labels, decided_ms, fit_s, predict_s = run_early(key, train, bench, settings)
        method = EARLY[key][0]
        row = early_summary(method, FAMILY, bench.y, labels, decided_ms)
        early_rows.append(row)
        early_timings.append({"method": method, "fit_s": fit_s, "predict_s": predict_s})
        print(f"early {method:26s} accuracy {row['accuracy']:.3f}  mean decision "
              f"{row['mean_decision_ms']:.0f} ms  harmonic mean {row['harmonic_mean']:.3f}  "
              f"fit {fit_s:7.1f} s  predict {predict_s:7.1f} s", flush=True)

    frame = pd.DataFrame(rows)
    recall = sorted(c for c in frame.columns if c.startswith("recall_"))
    recall = [c for c in ("recall_human",) if c in recall] + [
        c for c in recall if c != "recall_human"]
    frame = frame.reindex(columns=common.FRONTIER_COLUMNS + recall)
    early = pd.DataFrame(early_rows, columns=common.EARLY_COLUMNS)
    out.mkdir(parents=True, exist_ok=True)
    paths = common.save_anchors(out, frame, early, predictions)
    paths.insert(2, out / "frontier_anchors.md")
    info = {s: panda_contacts_info(s)["version"] for s in ("train", "benchmark")}
    paths[2].write_text(page(settings, frame, pd.DataFrame(timings), early,
                             pd.DataFrame(early_timings), train, bench, info,
                             time.perf_counter() - run_start))
    return paths


def page(settings, frame, timings, early, early_timings, train, bench, info, total_s) -> str:
    import pandas as pd

    from skcontact.cli.quick import QUICK_RECORDINGS_PER_CLASS as quick_recordings

    command = "python benchmarks/frontier_anchors.py" + (" --quick" if settings.quick else "")
    if settings.jobs != 1:
        command += f" --jobs {settings.jobs}"
    if settings.threads != 1:
        command += f" --threads {settings.threads}"
    methods = list(dict.fromkeys(frame["method"]))
    times = [f"{d:g} ms" for d in settings.decision_ms]
    if len(frame):
        cells = [common.interval(r.accuracy, r.ci_low, r.ci_high) for r in frame.itertuples()]
        table = frame.assign(cell=cells, d=frame.decision_ms.map(lambda d: f"{d:g} ms"))
        accuracy = table.pivot(index="method", columns="d", values="cell").reindex(
            index=methods, columns=times).reset_index()
        human = table.assign(r=table.get("recall_human", np.nan)).pivot(
            index="method", columns="d", values="r").reindex(index=methods, columns=times)
        human = human.map(lambda v: "n/a" if pd.isna(v) else f"{v:.3f}").reset_index()
        cost = timings.assign(cell=timings.apply(
            lambda r: f"{r.fit_s:.1f} / {r.predict_s:.1f}", axis=1), d=timings.decision_ms.map(
            lambda d: f"{d:g} ms"))
        cost = cost.pivot(index="method", columns="d", values="cell").reindex(
            index=methods, columns=times).reset_index()
    used = [ANCHORS_BY_KEY[k] for k in settings.anchors]
    lines = [
        "# The anchors of the accuracy–latency frontier",
        "",
        f"Command: `{command}`. {common.environment(settings.threads)}. Total "
        f"{total_s / 60:.1f} min.",
        "",
        f"Libraries: {common.versions(*LIBRARIES)}.",
        "",
        f"Data: fitted on the built-in `train` split only ({len(train)} contacts of "
        f"{len(np.unique(train.groups))} recordings), scored on the built-in `benchmark` split "
        f"({len(bench)} contacts of {len(np.unique(bench.groups))} recordings, other object "
        f"placements); dataset versions train {info['train']}, benchmark "
        f"{info['benchmark']}."
        + (f" `--quick`: {quick_recordings} recordings per class of each split "
           "(`skcontact.cli.quick.quick_subset`)." if settings.quick else ""),
        "",
        "Input: at decision time d (ms after the onset) every anchor sees exactly what a robot "
        "has then — the whole prefix of each segment, 200 ms before the onset to d after it "
        "(`ContactWindows(mode='fixed', length=None, offset_ms=d)`, 40 + d/5 samples of the 21 "
        "channels tau_J, e, de), one model fitted per d, decided by `ContactClassifier(windows, "
        "estimator, vote=MajorityVote(kind='hard', n_predictions=1))`. One seed "
        "(random_state=0) for every stochastic anchor: they are anchors, not the subject of "
        "the study, so no spread over seeds is reported.",
        "",
        "Accuracy [95 % interval] on the benchmark contacts: a bootstrap over recordings "
        "(`skcontact.evaluation.frontier_row`).",
        "",
        "## The anchors",
        "",
        common.markdown_table(pd.DataFrame(
            {"method": [a.method for a in used], "what exactly": [a.description for a in used]}))
        if used else "(none run)",
        "",
    ]
    if len(frame):
        lines += [
            "## Accuracy by decision time",
            "",
            common.markdown_table(accuracy),
            "",
            "## Recall of human contacts by decision time",
            "",
            common.markdown_table(human),
            "",
            "(Every class's recall is in `frontier_anchors.csv`.)",
            "",
            "## Fit / predict seconds (wall clock, shared machine)",
            "",
            f"Fit on the {len(train)} training prefixes / predict the {len(bench)} benchmark "
            f"prefixes; torch/numba threads {settings.threads}, jobs {settings.jobs}. The "
            "first numba anchor of a run also pays its compilation.",
            "",
            common.markdown_table(cost),
            "",
        ]
    lines += [
        "## Early classifiers: each decides when it is sure",
        "",
        "Fed the segments from 200 ms before the onset (index 0) to 300 ms after it (index "
        "100); classification points every 25 ms after the onset (45, 50, ..., 100 time "
        "points); each benchmark contact streamed through the early-classification API "
        "(`predict` on the 25 ms prefix, then `update_predict` on the next prefix of the "
        "contacts still undecided; everything left is decided at 300 ms). Decision time = "
        "(time points seen - 40) x 5 ms; harmonic mean of accuracy and 1 - mean decision / "
        "300 ms (`skcontact.evaluation.early_summary`).",
        "",
    ]
    if not settings.early:
        lines += ["(none run)", ""]
    else:
        lines += [
            common.markdown_table(pd.DataFrame(
                {"method": [EARLY[k][0] for k in settings.early],
                 "what exactly": [EARLY[k][1] for k in settings.early]})),
            "",
            f"Base classifier of every early classifier: {EARLY_BASE}"
            + (" (`--quick`: 5 trees)." if settings.quick else "."),
            "",
            common.markdown_table(early.merge(early_timings, on="method").round(3)),
            "",
        ]
    lines += [
        "## sktime's early classifiers (checked on this run) and what aeon is used for",
        "",
        *[f"* {finding}" for finding in check_sktime_early()],
        "",
        "Hence the early classifiers are aeon's classes of the same names; aeon also "
        "provides Hydra and MultiRocket-Hydra, which sktime 1.3.0 does not have. aeon is a "
        "benchmark-only dependency (the `benchmark` extra), installed in a separate virtual "
        "environment (`.venv-bench`): it downgrades numpy, pandas and numba.",
        "",
    ]
    if settings.notes:
        lines += ["## Notes", "", *[f"* {note}" for note in settings.notes], ""]
    return "\n".join(lines)


def settings_from(args) -> Settings:
    from skcontact.evaluation import DECISION_TIMES_MS

    chosen = Settings.from_args(args, decision_ms=DECISION_TIMES_MS,
                                anchors=tuple(ANCHORS_BY_KEY), early=tuple(EARLY))
    if args.decision_ms:
        chosen.decision_ms = tuple(args.decision_ms)
    if args.anchors is not None:
        chosen.anchors = tuple(a for a in args.anchors if a in ANCHORS_BY_KEY)
        chosen.early = tuple(a for a in args.anchors if a in EARLY)
    if not common.has_aeon():
        skipped = [a for a in chosen.anchors if ANCHORS_BY_KEY[a].needs == "aeon"]
        skipped += list(chosen.early)
        if skipped:
            note = (f"aeon is not installed: skipped {', '.join(skipped)} (install the "
                    "`benchmark` extra in a separate virtual environment, see the docstring)")
            print(note, flush=True)
            chosen.notes.append(note)
        chosen.anchors = tuple(a for a in chosen.anchors if ANCHORS_BY_KEY[a].needs != "aeon")
        chosen.early = ()
    if "arsenal" in chosen.anchors:
        chosen.notes.append(
            f"Arsenal runs {ARSENAL_ESTIMATORS} ensemble members instead of sktime's default "
            "25: with 25, one decision time (300 ms prefixes) took ≈ 6 min while this script "
            "was developed (fit 76 s, predict 266 s; earlier dataset version, loaded machine)."
        )
    if "knn-dtw" in chosen.anchors:
        chosen.notes.append(
            "1-NN DTW compares the raw channels, as `make_baseline('knn-dtw')` does: no "
            "per-channel scaling, so the joint torques dominate the distance (on the training "
            "split their standard deviations are 1.2-18, those of e 0.004-0.03 and of de "
            "0.02-0.17)."
        )
    if any(key.startswith("teaser") for key in chosen.early):
        chosen.notes.append(
            "aeon 1.6.0's `TEASER._fit_estimator` fits point i's base classifier on the prefix "
            "`X[:, :, :point]` but computes the cross-validated training probabilities (the "
            "one-class SVM's training data, and what the consecutive count is tuned on) with "
            "`cross_val_predict(estimator, X, ...)` on the FULL series; `TEASER (aeon)` is aeon's "
            "class as it is, `TEASER (aeon, prefix CV)` hands `_fit_estimator` the prefix. Its "
            "internal 5-fold CV splits contacts, not recordings."
        )
    if chosen.early:
        chosen.notes.append(
            "aeon breaks ties between equally probable classes at random (seeded per call), "
            "so a batch `predict` on the full series can differ from the stream used here on "
            "tied contacts; with ties broken deterministically both gave the same decisions "
            "and times (checked on the --quick subset)."
        )
    return chosen


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="3 recordings per class of each split, decision times 50 and 150 "
                             "ms, the cheapest anchors: a smoke test of about a minute")
    parser.add_argument("--out", type=Path, default=RESULTS,
                        help="folder for frontier_anchors.{csv,md} and early_anchors.csv "
                             "(default benchmarks/results)")
    common.add_run_options(
        parser, threads="torch and numba threads inside one model",
        jobs="parallel jobs of ensembles, neighbours and early classifiers' per-point fits")
    parser.add_argument("--decision-ms", type=float, nargs="+", default=None,
                        help="decision times to run (default: DECISION_TIMES_MS, --quick 50 150)")
    parser.add_argument("--anchors", nargs="+", default=None,
                        choices=[*ANCHORS_BY_KEY, *EARLY],
                        help="only these anchors / early classifiers")
    args = parser.parse_args(argv)
    for d in args.decision_ms or ():
        if d <= 0 or d > 300 or (d * SAMPLING_RATE / 1000) % 1:
            parser.error(f"--decision-ms must be multiples of 5 ms in (0, 300], got {d:g}")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    written = run(settings_from(args), args.out)
    print("wrote " + ", ".join(map(str, written)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
