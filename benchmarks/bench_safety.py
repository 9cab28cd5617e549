"""The human-recall guarantee at every decision time (issue 21): chosen, calibrated,
measured, and checked by repeated calibration draws.

For each decision time of the accuracy rows of ``skcontact.presets.builtin_recommendations()``
(25-200 ms; the 300 ms budget decides at 200 ms; the rows its ``"human_recall"`` rows were
chosen among, whatever their compute):

1. **Candidates**, fitted on the training split (groups = recordings): the recommendation
   as shipped (one-hot probabilities: ``plain``), the same with graded probabilities
   (``recommended_classifier(b, "accuracy", graded=True)``: a temperature softmax of the
   ridge's decision values), Hydra on the prefix graded, and a five-seed ensemble of that.
2. **The choice** (``recommended_classifier(b, "human_recall")``), on the training split
   only: 5-fold grouped cross-validation, the graded candidate with the fewest false
   alarms (object contacts called human) at an out-of-fold human recall of 0.95.
3. **The guarantee**: ``RecallGuarantee(FrozenEstimator(clf), recall=r, confidence=0.9)``
   calibrated on the benchmark split (300 recordings, 100 with human contacts), scored on
   the test split (40 recordings, 39 human contacts; never used to fit, choose or
   calibrate), r = 0.90 / 0.95 / 0.98, beside the plain argmax and the priority rule.
4. **The check**: 200 random draws of calibration recordings — two thirds of each class's
   recordings of the pooled benchmark and test splits (340 recordings) — each calibrated
   and scored on the held-out third.

With the simulator's "training" plan (``skcontact.datasets.load_simulated_contacts``,
simulated on first use into the user's cache), ``--generated N`` calibrates the chosen
configurations on its first N recordings instead, and ``--train-generated N`` fits graded
candidates on the training split plus the first half of N, chooses by grouped CV
on that set alone (false alarms at a guaranteed recall over calibration draws of the
out-of-fold scores), calibrates on the second half and scores the benchmark and test
splits, with the check on the calibration, benchmark and test recordings pooled.

    python benchmarks/bench_safety.py              # writes benchmarks/results/safety.*
    python benchmarks/bench_safety.py --quick      # smoke test: 100 ms only, 10 draws
    python benchmarks/bench_safety.py --generated 680        # safety_generated.*
    python benchmarks/bench_safety.py --train-generated 680  # safety_trained.* (~35 min)
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import common
import joblib
import numpy as np
import pandas as pd

#: The guaranteed recalls 1 - alpha, and the confidence 1 - delta of every guarantee.
RECALLS = (0.90, 0.95, 0.98)
CONFIDENCE = 0.9
#: Out-of-fold human recall at which the candidates' false alarms are compared.
CHOICE_RECALL = 0.95
#: Calibration share of each class's recordings in a draw of the check.
CALIBRATION_SHARE = 2 / 3
#: One-sided normal quantile of the held-out recall's own sampling noise (95 %).
NOISE_Z = 1.645
CACHE = Path(__file__).parent / ".cache" / "safety"


@dataclass
class Settings(common.Settings):
    """The run: draws of the check, CV folds of the choice, ensemble members."""

    draws: int = 200
    folds: int = 5
    members: int = 5
    #: --quick: one decision time (100 ms, Hydra), the whole splits (the temperature's
    #: 5 folds need 5 windows per class), 10 draws
    QUICK: ClassVar[dict] = {"draws": 10, "folds": 2, "members": 2}


@dataclass
class Scores:
    """A fitted candidate's contact-level P(human) and own decisions on a split."""

    p_human: np.ndarray
    own: np.ndarray                       # the classifier's own label per contact
    proba: np.ndarray = field(repr=False)  # all columns, classes_ order
    classes: np.ndarray = field(repr=False)


def candidates(decision_ms, budget, settings):
    """name -> unfitted contact classifier, for one decision time."""
    from skcontact.presets import builtin_recommendations, recommended_classifier

    row = builtin_recommendations().row(budget, "accuracy")
    found = {
        "plain": recommended_classifier(budget, "accuracy", random_state=0),
        "graded": recommended_classifier(budget, "accuracy", random_state=0, graded=True),
    }
    found.update(hydra_candidates(decision_ms, row, settings))
    return found


def hydra_candidates(decision_ms, row, settings) -> dict:
    """Graded Hydra on the prefix and its seed ensemble at ``decision_ms``, each unless
    ``row`` (a Recommendation) is already that configuration."""
    from skcontact.presets import decide_at, fast_classifier, with_option

    found = {}
    hydra = decide_at(decision_ms, fast_classifier("Hydra", random_state=0, graded=True),
                      prefix=True, random_state=0)
    if not (row.window_classifier == "Hydra" and row.prefix and row.option is None):
        found["Hydra prefix, graded"] = hydra
    if not (row.window_classifier == "Hydra" and row.prefix and row.option == "seed ensemble"):
        found["Hydra prefix, graded, seed ensemble"] = with_option(
            hydra, "seed ensemble", random_state=0, n_members=settings.members)
    return found


def fitted(name, clf, train, decision_ms, settings, tag=""):
    """``clf`` fitted on ``train`` (cached in :data:`CACHE` for full runs; ``tag`` names
    a training set other than the training split)."""
    path = CACHE / (f"{tag}{decision_ms:g}ms-"
                    f"{name.replace(', ', '-').replace(' ', '_')}.joblib")
    if not settings.quick and path.exists():
        return joblib.load(path)
    start = time.perf_counter()
    common.fit(clf, train)
    print(f"  fitted {name} at {decision_ms:g} ms in {time.perf_counter() - start:.0f} s",
          flush=True)
    if not settings.quick:
        CACHE.mkdir(parents=True, exist_ok=True)
        joblib.dump(clf, path)
    return clf


def scores(clf, data) -> Scores:
    proba = np.asarray(clf.predict_proba(data.X), dtype=float)
    classes = np.asarray(clf.classes_)
    return Scores(proba[:, list(classes).index("human")], np.asarray(clf.predict(data.X)),
                  proba, classes)


def false_alarms_at_recall(p_human, own, y, recall) -> float:
    """Object contacts called human at the lowest threshold reaching ``recall``
    (contact level; a contact is called human when its P(human) reaches the threshold
    or its own decision is human)."""
    human = y == "human"
    candidates_ = np.unique(np.concatenate([[0.0], p_human]))[::-1]
    for threshold in candidates_:
        called = (p_human >= threshold) | (own == "human")
        if called[human].mean() >= recall:
            return float(called[~human].mean())
    return 1.0


def out_of_fold(tag, name, clf, data, settings) -> tuple[np.ndarray, np.ndarray]:
    """Out-of-fold P(human) and own decisions of ``clf`` on ``data`` (grouped
    ``settings.folds``-fold CV; cached in :data:`CACHE` as ``oof-<tag>-<name>`` for full
    runs)."""
    from sklearn.base import clone

    from skcontact.evaluation import recording_cv

    path = CACHE / f"oof-{tag}-{name.replace(', ', '-').replace(' ', '_')}.npz"
    if not settings.quick and path.exists():
        saved = np.load(path, allow_pickle=False)
        return saved["p_human"], saved["own"]
    y = np.asarray(data.y)
    p_human, own = np.zeros(len(y)), np.empty(len(y), dtype=object)
    cv = recording_cv(n_splits=settings.folds, random_state=0)
    for fit_rows, held in cv.split(data.X, y, data.groups):
        fold = clone(clf)
        common.fit(fold, data.subset(fit_rows))
        held_scores = scores(fold, data.subset(held))
        p_human[held], own[held] = held_scores.p_human, held_scores.own
    own = own.astype(str)
    if not settings.quick:
        CACHE.mkdir(parents=True, exist_ok=True)
        np.savez(path, p_human=p_human, own=own)
    return p_human, own


def choose(decision_ms, budget, train, settings) -> tuple[str, dict]:
    """The graded candidate with the fewest out-of-fold false alarms at
    :data:`CHOICE_RECALL` (5-fold grouped CV on the training split)."""
    proxies = {}
    y = np.asarray(train.y)
    for name, clf in candidates(decision_ms, budget, settings).items():
        if name == "plain":
            continue
        p_human, own = out_of_fold(f"{decision_ms:g}ms", name, clf, train, settings)
        proxies[name] = false_alarms_at_recall(p_human, own, y, CHOICE_RECALL)
        print(f"  CV {decision_ms:g} ms {name}: out-of-fold false alarms at recall "
              f"{CHOICE_RECALL}: {proxies[name]:.3f}", flush=True)
    return min(proxies, key=lambda name: (proxies[name], name != "graded")), proxies


def rates(called_human, y, groups, *, seed=0) -> dict:
    """Human recall, false alarms and accuracy-free counts with recording intervals."""
    from skcontact.evaluation.statistics import bootstrap_recall

    human = y == "human"
    recall = bootstrap_recall(y, np.where(called_human, "human", "other"), groups,
                              label="human", random_state=seed)
    alarm_truth = np.where(human, "h", "alarm")
    alarm_pred = np.where(called_human, "alarm", "none")
    alarms = bootstrap_recall(alarm_truth[~human], alarm_pred[~human], groups[~human],
                              label="alarm", random_state=seed)
    return {"human_recall": recall.estimate, "recall_low": recall.ci_low,
            "recall_high": recall.ci_high, "false_alarms": alarms.estimate,
            "alarms_low": alarms.ci_low, "alarms_high": alarms.ci_high,
            "n_human": int(human.sum()), "n_objects": int((~human).sum())}


def guarantee_rows(decision_ms, name, clf, calibration, test) -> list[dict]:
    """Argmax, priority rule and each guaranteed recall, calibrated on ``calibration``."""
    import copy
    import warnings

    from sklearn.frozen import FrozenEstimator

    from skcontact.evaluation.statistics import bootstrap_accuracy
    from skcontact.safety import RecallGuarantee

    y, groups = np.asarray(test.y), np.asarray(test.groups)
    rows = []

    def row(decision, labels, **extra):
        accuracy = bootstrap_accuracy(y, labels, groups, random_state=0)
        rows.append({"decision_ms": decision_ms, "method": name, "decision": decision,
                     **rates(labels == "human", y, groups),
                     "accuracy": accuracy.estimate, "accuracy_low": accuracy.ci_low,
                     "accuracy_high": accuracy.ci_high, **extra})

    row("argmax", np.asarray(clf.predict(test.X)))
    priority = copy.deepcopy(clf)
    inner = getattr(priority, "classifier_", None) or priority
    if hasattr(inner, "vote_") and inner.vote_.kind == "soft":
        inner.vote_.set_params(priority_class="human", priority_threshold=0.5)
        row("priority rule (P(human) >= 0.5)", np.asarray(priority.predict(test.X)))
    for recall in RECALLS:
        guard = RecallGuarantee(FrozenEstimator(clf), recall=recall, confidence=CONFIDENCE)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # one-hot: reported below
                guard.fit(calibration.X, calibration.y, groups=calibration.groups)
        except ValueError as refusal:
            rows.append({"decision_ms": decision_ms, "method": name,
                         "decision": f"recall {recall}: refused ({refusal})"})
            continue
        row(f"guaranteed recall {recall}", np.asarray(guard.predict(test.X)),
            threshold=guard.threshold_, recall_bound=guard.recall_bound_,
            calibration_recordings=guard.n_calibration_recordings_)
    return rows


def draws_check(decision_ms, name, pool_scores, y, groups, settings) -> list[dict]:
    """Repeated calibration: how often the held-out recall falls below the guarantee."""
    from skcontact.safety import calibrate_threshold

    rng = np.random.default_rng(0)
    recordings = pd.Series(y).groupby(groups).first()
    human = y == "human"
    out = []
    for recall in RECALLS:
        realised, alarms, refused = [], [], 0
        for _ in range(settings.draws):
            chosen = np.concatenate([
                rng.choice(ids.index.to_numpy(), round(CALIBRATION_SHARE * len(ids)),
                           replace=False)
                for _, ids in recordings.groupby(recordings)])
            cal = np.isin(groups, chosen)
            try:
                result = calibrate_threshold(
                    pool_scores.p_human[cal & human], pool_scores.own[cal & human] == "human",
                    groups[cal & human], recall=recall, confidence=CONFIDENCE)
            except ValueError:
                refused += 1
                continue
            called = (pool_scores.p_human >= result.threshold) | (pool_scores.own == "human")
            held_human = ~cal & human
            realised.append(called[held_human].mean())
            alarms.append(called[~cal & ~human].mean())
        held_recordings = len(np.unique(groups[~np.isin(groups, chosen) & human]))
        margin = NOISE_Z * np.sqrt(recall * (1 - recall) / max(held_recordings, 1))
        realised, alarms = np.asarray(realised), np.asarray(alarms)
        out.append({
            "decision_ms": decision_ms, "method": name, "recall": recall,
            "confidence": CONFIDENCE, "draws": settings.draws, "refused": refused,
            "held_out_human_recordings": held_recordings,
            "below_target": float(np.mean(realised < recall)) if len(realised) else np.nan,
            "below_target_minus_noise": (float(np.mean(realised < recall - margin))
                                         if len(realised) else np.nan),
            "noise_margin": margin,
            "median_recall": float(np.median(realised)) if len(realised) else np.nan,
            "median_false_alarms": float(np.median(alarms)) if len(alarms) else np.nan,
            "false_alarms_p05": float(np.quantile(alarms, 0.05)) if len(alarms) else np.nan,
            "false_alarms_p95": float(np.quantile(alarms, 0.95)) if len(alarms) else np.nan,
        })
    return out


def graded_quality(decision_ms, plain, graded, data) -> dict:
    """What graded probabilities change: accuracy, log loss and the top-label
    calibration error (10 bins) of the contact-level probabilities."""
    from sklearn.metrics import log_loss

    y = np.asarray(data.y)
    out = {"decision_ms": decision_ms}
    for name, s in (("plain", plain), ("graded", graded)):
        proba = np.clip(s.proba, 1e-15, 1.0)
        proba = proba / proba.sum(axis=1, keepdims=True)
        top = proba.max(axis=1)
        correct = s.classes[proba.argmax(axis=1)] == y
        bins = np.minimum((top * 10).astype(int), 9)
        ece = sum(abs(correct[bins == b].mean() - top[bins == b].mean()) * (bins == b).mean()
                  for b in np.unique(bins))
        out |= {f"{name}_accuracy": float(np.mean(s.own == y)),
                f"{name}_log_loss": float(log_loss(y, proba, labels=s.classes)),
                f"{name}_ece": float(ece),
                f"{name}_distinct_p_human": len(np.unique(s.p_human.round(6)))}
    return out


def figure(curves, checks, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for decision_ms, (alarm_curve, recall_curve) in sorted(curves.items()):
        line, = ax.plot(alarm_curve, recall_curve, label=f"{decision_ms:g} ms")
        for check in checks:
            if check["decision_ms"] == decision_ms and np.isfinite(check["median_recall"]):
                ax.plot(check["median_false_alarms"], check["median_recall"], "o",
                        color=line.get_color(), markersize=4 + 40 * (check["recall"] - 0.9))
    ax.set_xlabel("false alarms (object contacts called human)")
    ax.set_ylabel("human recall")
    ax.set_ylim(0.6, 1.01)
    ax.set_title("Human recall vs false alarms, chosen classifier per decision time\n"
                 "(lines: threshold swept on the pooled held-out splits; dots: guaranteed "
                 "0.90 / 0.95, median of the draws)", fontsize=8)
    ax.legend(title="decides at", fontsize=8)
    return common.save_figure(fig, path)


def curve(s: Scores, y):
    human = y == "human"
    thresholds = np.unique(np.concatenate([[0.0], s.p_human, [1.01]]))
    called = (s.p_human[None, :] >= thresholds[:, None]) | (s.own == "human")[None, :]
    return called[:, ~human].mean(axis=1), called[:, human].mean(axis=1)


def concat(a: Scores, b: Scores) -> Scores:
    return Scores(np.concatenate([a.p_human, b.p_human]), np.concatenate([a.own, b.own]),
                  np.concatenate([a.proba, b.proba]), a.classes)


def calibrated_rows(decision_ms, name, cal: Scores, cal_groups, held: dict, held_out: dict,
                    recalls=RECALLS) -> list[dict]:
    """Per guaranteed recall: :func:`skcontact.safety.calibrate_threshold` (what
    ``RecallGuarantee.fit`` runs) on the calibration human contacts' scores ``cal``, then
    the guarded decisions scored on each held-out split (``held``: its scores)."""
    from skcontact.evaluation.statistics import bootstrap_accuracy
    from skcontact.safety import calibrate_threshold

    rows = []
    for recall in recalls:
        result = calibrate_threshold(cal.p_human, cal.own == "human", cal_groups,
                                     recall=recall, confidence=CONFIDENCE)
        for split, data in held_out.items():
            y, groups = np.asarray(data.y), np.asarray(data.groups)
            s = held[split]
            labels = np.where(s.p_human >= result.threshold, "human", s.own)
            accuracy = bootstrap_accuracy(y, labels, groups, random_state=0)
            rows.append({"decision_ms": decision_ms, "method": name, "recall": recall,
                         "scored_on": split, "threshold": result.threshold,
                         "recall_bound": result.recall_bound,
                         "calibration_recordings": result.n_recordings,
                         **rates(labels == "human", y, groups),
                         "accuracy": accuracy.estimate, "accuracy_low": accuracy.ci_low,
                         "accuracy_high": accuracy.ci_high})
        print(f"  {decision_ms:g} ms {name}, recall {recall}: threshold "
              f"{result.threshold:.3g}", flush=True)
    return rows


def generated_calibration(n_recordings, out: Path) -> None:
    """The guarantee calibrated on ``n_recordings`` generated recordings (more human
    recordings than the benchmark split's 100), scored on the benchmark and test splits:
    each model's scores computed once, then :func:`skcontact.safety.calibrate_threshold`
    (what ``RecallGuarantee.fit`` runs) per recall."""
    from skcontact.datasets import load_simulated_contacts
    from skcontact.presets import builtin_recommendations

    accuracy = builtin_recommendations().rows["accuracy"]
    calibration = load_simulated_contacts("training", n_recordings)
    (train,) = common.load_splits("train")  # only if a fitted model is not cached
    held_out = dict(zip(("benchmark", "test"), common.load_splits("benchmark", "test"),
                        strict=True))
    choices = pd.read_csv(out / "safety_choice.csv")
    human = np.asarray(calibration.y) == "human"
    # the repeated-calibration check on the pooled generated, benchmark and test recordings
    pool_y, pool_groups = pooled(calibration, *held_out.values())
    rows, checks = [], []
    for decision_ms, chosen in zip(choices["decision_ms"], choices["chosen"], strict=True):
        budget = next(b for b, r in accuracy.items() if r.decides_at_ms == decision_ms)
        clf = fitted(chosen, candidates(decision_ms, budget, Settings())[chosen], train,
                     decision_ms, Settings())
        generated = scores(clf, calibration)
        cal = Scores(generated.p_human[human], generated.own[human], generated.proba[human],
                     generated.classes)
        held = {split: scores(clf, data) for split, data in held_out.items()}
        pool = concat(generated, concat(held["benchmark"], held["test"]))
        checks += draws_check(decision_ms, chosen, pool, pool_y, pool_groups, Settings())
        rows += calibrated_rows(decision_ms, chosen, cal, calibration.groups[human], held,
                                held_out)
    table = pd.DataFrame(rows)
    table.to_csv(out / "safety_generated.csv", index=False)
    checks_table = pd.DataFrame(checks)
    checks_table.to_csv(out / "safety_generated_draws.csv", index=False)
    lines = [
        f"# The guarantee calibrated on {n_recordings} generated recordings", "",
        f"`python benchmarks/bench_safety.py --generated {n_recordings}` "
        f"({common.environment(None)}). The chosen configurations of `safety.md` "
        "(fitted on the training split), calibrated by `RecallGuarantee(..., "
        f"confidence={CONFIDENCE})` on the first {n_recordings} recordings of the "
        "simulator's generated `scaling` plan (`skcontact.simulation.generated`: placements "
        "in no built-in split; "
        f"{calibration.y.tolist().count('human')} human contacts of "
        f"{len(np.unique(calibration.groups[np.asarray(calibration.y) == 'human']))} "
        "recordings), scored on the benchmark and test splits (neither used to fit, choose "
        "or calibrate). Intervals: 95 % recording bootstrap.", "",
        "| decides at | guaranteed | scored on | human recall | false alarms | accuracy | "
        "threshold |", "|---|---|---|---|---|---|---|"]
    for _, r in table.iterrows():
        lines.append(
            f"| {r['decision_ms']:g} ms | {r['recall']} | {r['scored_on']} | "
            f"{common.interval(r['human_recall'], r['recall_low'], r['recall_high'])} | "
            f"{common.interval(r['false_alarms'], r['alarms_low'], r['alarms_high'])} | "
            f"{r['accuracy']:.3f} | {r['threshold']:.3g} |")
    lines += [
        "", f"## The check: {Settings().draws} calibration draws of the pooled recordings", "",
        f"The generated, benchmark and test recordings pooled ({len(np.unique(pool_groups))} "
        "recordings); each draw calibrates on two thirds of each class's recordings and "
        "scores the other third; columns as in `safety.md`'s check.", "",
        common.markdown_table(checks_table.round(3))]
    (out / "safety_generated.md").write_text("\n".join(lines) + "\n")


def pooled(*sets) -> tuple[np.ndarray, np.ndarray]:
    """Labels and recording ids of ``sets`` joined (ids prefixed by the set's position)."""
    y = np.concatenate([d.y for d in sets]).astype(str)
    groups = np.concatenate([np.char.add(f"s{i}-", np.asarray(d.groups, str))
                             for i, d in enumerate(sets)])
    return y, groups


#: ``--train-generated N``: the generated recordings [0, N * TRAIN_SHARE) join the training
#: split (fit and the choice's CV), the others [N * TRAIN_SHARE, N) calibrate.
TRAIN_SHARE = 0.5
#: Weights of the human class in the cost-sensitive candidates' ridge (the classes are
#: balanced, so 1 is the unweighted ridge).
HUMAN_WEIGHTS = (2.0, 4.0)


def human_weighted(decision_ms, weight, classes):
    """Hydra on the prefix, graded, its ridge weighting human contacts ``weight`` times
    (a cost-sensitive head: missing a human costs more in the fit). The window classifier
    sees the class codes of a ContactClassifier (positions in the sorted ``classes``)."""
    from skcontact.classifiers.convolution_based import default_hydra_head
    from skcontact.presets import decide_at, fast_classifier

    code = int(np.flatnonzero(np.unique(classes) == "human")[0])
    head = default_hydra_head().set_params(ridgeclassifiercv__class_weight={code: weight})
    hydra = fast_classifier("Hydra", random_state=0).set_params(head=head).graded()
    return decide_at(decision_ms, hydra, prefix=True, random_state=0)


#: Decision times (ms) of ``--train-generated`` with MultiRocket candidates (the goal's;
#: each MultiRocket fit on the larger set takes minutes, an augmented one three times
#: that): elsewhere only the Hydra ones, so the 50 ms row (augmented MultiRocket) is not
#: among them.
MULTIROCKET_AT = (100,)


def binary_candidates(decision_ms, settings, classes) -> dict:
    """``--train-generated``'s candidates, all graded: ``graded``, the human-recall row
    (what ``recommended_classifier(d, "human_recall")`` builds; at
    :data:`MULTIROCKET_AT` or where it is a Hydra), Hydra on the prefix and a seed
    ensemble of it (where the row is not that already), and ones aimed at the
    human-vs-object question: cost-sensitive ridges (:data:`HUMAN_WEIGHTS`) and, at
    :data:`MULTIROCKET_AT`, MultiRocket on the prefix."""
    from skcontact.presets import (
        builtin_recommendations,
        decide_at,
        fast_classifier,
        recommended_classifier,
    )

    row = builtin_recommendations().row(decision_ms, "human_recall")
    found = {}
    if decision_ms in MULTIROCKET_AT or row.window_classifier == "Hydra":
        found["graded"] = recommended_classifier(decision_ms, "human_recall", random_state=0)
    found.update(hydra_candidates(decision_ms, row, settings))
    for weight in HUMAN_WEIGHTS:
        found[f"Hydra prefix, graded, human weight {weight:g}"] = human_weighted(
            decision_ms, weight, classes)
    if decision_ms in MULTIROCKET_AT:
        found["MultiRocket prefix, graded"] = decide_at(
            decision_ms, fast_classifier("MultiRocket", random_state=0, graded=True),
            prefix=True, random_state=0)
    return found


def choose_trained(decision_ms, found, fit_set, tag, settings) -> tuple[str, list[dict]]:
    """The candidate with the fewest false alarms at a *guaranteed* recall of
    :data:`CHOICE_RECALL`, measured on ``fit_set`` only: grouped CV gives out-of-fold
    scores, then :func:`draws_check`'s calibration draws of those (median false alarms
    on each draw's held-out third)."""
    y, groups = np.asarray(fit_set.y).astype(str), np.asarray(fit_set.groups)
    rows = []
    for name, clf in found.items():
        p_human, own = out_of_fold(tag, name, clf, fit_set, settings)
        oof = Scores(p_human, own, np.empty((0, 0)), np.empty(0))
        check = next(c for c in draws_check(decision_ms, name, oof, y, groups, settings)
                     if c["recall"] == CHOICE_RECALL)
        rows.append({"decision_ms": decision_ms, "candidate": name,
                     "cv_accuracy": float(np.mean(own == y)),
                     "cv_false_alarms_at_recall": false_alarms_at_recall(
                         p_human, own, y, CHOICE_RECALL),
                     "cv_false_alarms_guaranteed": check["median_false_alarms"],
                     "cv_guaranteed_p05": check["false_alarms_p05"],
                     "cv_guaranteed_p95": check["false_alarms_p95"]})
        print(f"  CV {decision_ms:g} ms {name}: accuracy {rows[-1]['cv_accuracy']:.3f}, "
              f"false alarms at guaranteed {CHOICE_RECALL}: "
              f"{check['median_false_alarms']:.3f}", flush=True)
    best = min(rows, key=lambda r: r["cv_false_alarms_guaranteed"])["candidate"]
    for row in rows:
        row["chosen"] = row["candidate"] == best
    return best, rows


def argmax_row(decision_ms, name, s: Scores, data, split) -> dict:
    """The candidate's own decisions on a held-out split."""
    from skcontact.evaluation.statistics import bootstrap_accuracy

    y, groups = np.asarray(data.y), np.asarray(data.groups)
    accuracy = bootstrap_accuracy(y, s.own, groups, random_state=0)
    return {"decision_ms": decision_ms, "method": name, "recall": np.nan, "scored_on": split,
            **rates(s.own == "human", y, groups), "accuracy": accuracy.estimate,
            "accuracy_low": accuracy.ci_low, "accuracy_high": accuracy.ci_high}


def trained_on_generated(n_recordings, out: Path, decisions, settings) -> None:
    """``--train-generated``: every candidate fitted on the training split and the first
    half of ``n_recordings`` generated recordings, chosen by CV on that set
    (:func:`choose_trained`), calibrated on the second half, scored on the benchmark and
    test splits (never used to fit, choose or calibrate); the repeated-calibration check
    for the chosen one on the calibration, benchmark and test recordings pooled."""
    import torch

    from skcontact.datasets import ContactSet, load_panda_contacts, load_simulated_contacts

    torch.set_num_threads(1)  # the machine is shared: one thread per fit
    # the first TRAIN_SHARE of the "training" plan's recordings join the training split,
    # the rest calibrate (the protocol of the committed results)
    simulated = load_simulated_contacts("training", n_recordings)
    first = round(n_recordings * TRAIN_SHARE)
    fit_set = ContactSet.concat([load_panda_contacts("train"),
                                 simulated.subset(np.flatnonzero(simulated.groups < first))])
    calibration = simulated.subset(np.flatnonzero(simulated.groups >= first))
    held_out = dict(zip(("benchmark", "test"), common.load_splits("benchmark", "test"),
                        strict=True))
    human = np.asarray(calibration.y) == "human"
    pool_y, pool_groups = pooled(calibration, *held_out.values())
    tag = f"trained{n_recordings}-"
    rows, checks, choices = [], [], []
    for decision_ms in decisions:
        found = binary_candidates(decision_ms, settings, fit_set.y)
        chosen, cv_rows = choose_trained(decision_ms, found, fit_set,
                                         f"{tag}{decision_ms:g}ms", settings)
        choices += cv_rows
        for name, clf in found.items():
            model = fitted(name, clf, fit_set, decision_ms, settings, tag=tag)
            own = scores(model, calibration)
            cal = Scores(own.p_human[human], own.own[human], own.proba[human], own.classes)
            held = {split: scores(model, data) for split, data in held_out.items()}
            rows += [argmax_row(decision_ms, name, held[split], data, split)
                     for split, data in held_out.items()]
            rows += calibrated_rows(decision_ms, name, cal, calibration.groups[human], held,
                                    held_out)
            if name in (chosen, "graded"):  # the CV's choice and the human-recall row
                pool = concat(own, concat(held["benchmark"], held["test"]))
                checks += draws_check(decision_ms, name, pool, pool_y, pool_groups, settings)
    tables = {"": pd.DataFrame(rows), "_draws": pd.DataFrame(checks),
              "_choice": pd.DataFrame(choices)}
    for suffix, table in tables.items():
        table.to_csv(out / f"safety_trained{suffix}.csv", index=False)
    (out / "safety_trained.md").write_text(
        trained_report(n_recordings, settings, fit_set, calibration, *tables.values()))


def trained_report(n_recordings, settings, fit_set, calibration, table, checks,
                   choices) -> str:
    """The markdown page of ``--train-generated``."""
    first = round(n_recordings * TRAIN_SHARE)
    human = np.asarray(calibration.y) == "human"
    chosen = dict(zip(choices.loc[choices["chosen"], "decision_ms"],
                      choices.loc[choices["chosen"], "candidate"], strict=True))
    lines = [
        f"# The guarantee with {n_recordings} generated recordings: half to fit, half to "
        "calibrate", "",
        f"`python benchmarks/bench_safety.py --train-generated {n_recordings}` "
        f"({common.environment(1)}). Fitted on the training split and the generated "
        f"`scaling` recordings [0, {first}) ({len(fit_set)} contacts of "
        f"{len(np.unique(fit_set.groups))} recordings); calibrated by "
        f"`calibrate_threshold(..., confidence={CONFIDENCE})` (what `RecallGuarantee.fit` "
        f"runs) on the generated recordings [{first}, {n_recordings}) "
        f"({int(human.sum())} human contacts of "
        f"{len(np.unique(calibration.groups[human]))} recordings); scored on the benchmark "
        "(900 contacts, 300 recordings) and test (120, 40) splits, never used to fit, "
        "choose or calibrate. Intervals: 95 % recording bootstrap. False alarms: object "
        "contacts called human.", "",
        f"## The choice: {settings.folds}-fold grouped CV on the fit set only", "",
        f"Out-of-fold accuracy; false alarms at an out-of-fold recall of {CHOICE_RECALL}; "
        f"and at a *guaranteed* {CHOICE_RECALL}: the median (5th-95th percentile) over "
        "calibration draws of the out-of-fold scores (two thirds of each class's "
        "recordings calibrate, the others count the false alarms). The chosen one has the "
        "fewest of the last.", "",
        common.markdown_table(choices.round(3)), "",
        "## Guaranteed recall, scored on the held-out splits", "",
        "| decides at | classifier | decision | scored on | human recall | false alarms | "
        "accuracy | threshold |", "|---|---|---|---|---|---|---|---|"]
    order = table.assign(first=[m != chosen[d] for d, m in
                                zip(table["decision_ms"], table["method"], strict=True)])
    for _, r in order.sort_values(["decision_ms", "first"], kind="stable").iterrows():
        decision = ("argmax" if pd.isna(r["recall"]) else f"guaranteed {r['recall']}")
        name = r["method"] + (" (chosen)" if r["method"] == chosen[r["decision_ms"]] else "")
        lines.append(
            f"| {r['decision_ms']:g} ms | {name} | {decision} | {r['scored_on']} | "
            f"{common.interval(r['human_recall'], r['recall_low'], r['recall_high'])} | "
            f"{common.interval(r['false_alarms'], r['alarms_low'], r['alarms_high'])} | "
            f"{common.interval(r['accuracy'], r['accuracy_low'], r['accuracy_high'])} | "
            f"{r.get('threshold', np.nan):.3g} |")
    lines += [
        "", "## The check: calibration draws of the pooled recordings", "",
        "For the CV's choice and for `graded` (the human-recall row, what "
        '`recommended_classifier(b, aim="human_recall")` builds).',
        "", "The calibration, benchmark and test recordings pooled; each draw calibrates on "
        "two thirds of each class's recordings and scores the other third; columns as in "
        "`safety.md`'s check.", "", common.markdown_table(checks.round(3)), ""]
    return "\n".join(lines)


def main(argv=None):
    from skcontact.presets import builtin_recommendations

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke test: 100 ms only, 2 folds, 2 members, 10 draws")
    parser.add_argument("--generated", type=common.positive_int, default=None, metavar="N",
                        help="only calibrate the chosen configurations (fitted by a full "
                             "run) on the first N recordings of the simulator's generated "
                             "'scaling' plan (skcontact.simulation.generated, placements "
                             "in no built-in split) and score them on the benchmark and test "
                             "splits: safety_generated.md / .csv")
    parser.add_argument("--train-generated", type=common.positive_int, default=None,
                        metavar="N",
                        help="fit the candidates on the training split and the first half "
                             "of N generated 'scaling' recordings, choose by CV on that, "
                             "calibrate on the second half, score on the benchmark and test "
                             "splits: safety_trained.md / .csv")
    parser.add_argument("--decisions", type=float, nargs="+", default=[50.0, 100.0, 200.0],
                        help="decision times (ms) of --train-generated")
    args = parser.parse_args(argv)
    if args.generated:
        return generated_calibration(args.generated, args.out)
    settings = Settings.from_args(args)
    if args.train_generated:
        return trained_on_generated(args.train_generated, args.out, args.decisions, settings)
    train, calibration, test = common.load_splits("train", "benchmark", "test")
    pool_y = np.concatenate([calibration.y, test.y]).astype(str)
    pool_groups = np.concatenate([np.char.add("bm", np.asarray(calibration.groups, str)),
                                  np.char.add("t", np.asarray(test.groups, str))])
    budgets = {}
    for budget, row in builtin_recommendations().rows["accuracy"].items():
        if row.decides_at_ms == 100 or not settings.quick:
            budgets.setdefault(row.decides_at_ms, budget)
    rows, checks, quality, choices, curves = [], [], [], [], {}
    for decision_ms, budget in budgets.items():
        print(f"decision at {decision_ms:g} ms", flush=True)
        chosen, proxies = choose(decision_ms, budget, train, settings)
        choices.append({"decision_ms": decision_ms, "chosen": chosen,
                        **{f"cv_false_alarms[{k}]": v for k, v in proxies.items()}})
        models = {name: fitted(name, clf, train, decision_ms, settings)
                  for name, clf in candidates(decision_ms, budget, settings).items()}
        plain_scores = scores(models["plain"], calibration)
        graded_scores = scores(models["graded"], calibration)
        quality.append(graded_quality(decision_ms, plain_scores, graded_scores, calibration))
        for name, clf in models.items():
            rows += guarantee_rows(decision_ms, name, clf, calibration, test)
        pool = concat(scores(models[chosen], calibration), scores(models[chosen], test))
        checks += draws_check(decision_ms, chosen, pool, pool_y, pool_groups, settings)
        curves[decision_ms] = curve(pool, pool_y)
    write(args.out, settings, rows, checks, quality, choices, curves)


def write(out: Path, settings, rows, checks, quality, choices, curves):
    out.mkdir(parents=True, exist_ok=True)
    suffix = "_quick" if settings.quick else ""
    table, checks_table = pd.DataFrame(rows), pd.DataFrame(checks)
    quality_table, choice_table = pd.DataFrame(quality), pd.DataFrame(choices)
    table.to_csv(out / f"safety{suffix}.csv", index=False)
    checks_table.to_csv(out / f"safety_draws{suffix}.csv", index=False)
    quality_table.to_csv(out / f"safety_graded{suffix}.csv", index=False)
    choice_table.to_csv(out / f"safety_choice{suffix}.csv", index=False)
    figure(curves, checks, out / f"safety{suffix}.png")
    (out / f"safety{suffix}.md").write_text(report(settings, table, checks_table,
                                                   quality_table, choice_table, suffix))


def report(settings, table, checks, quality, choices, suffix) -> str:
    """The markdown page: the choice, the guarantee per decision time, the check."""
    chosen = dict(zip(choices["decision_ms"], choices["chosen"], strict=True))
    lines = [
        "# Human-recall guarantee at every decision time", "",
        f"`python benchmarks/bench_safety.py{' --quick' if settings.quick else ''}` "
        f"({common.environment(None)}). Candidates fitted on the training split; the "
        "choice by 5-fold grouped CV on the training split only; guarantees "
        f"`RecallGuarantee(FrozenEstimator(clf), recall=r, confidence={CONFIDENCE})` "
        "calibrated on the benchmark split (300 recordings, 100 with human contacts) and "
        "scored on the test split (40 recordings; 39 human and 81 object contacts), never "
        "used to fit, choose or calibrate. Intervals: 95 % recording bootstrap. False "
        "alarms: object contacts called human.", "",
        "## Graded probabilities (issue 21 item 0)", "",
        "Contact-level probabilities on the benchmark split (900 contacts): the rows as "
        "shipped (plain: ridge heads, one-hot) against the same with "
        "`recommended_classifier(b, graded=True)` (temperature softmax of the ridge's "
        "decision values, `with_temperature`). ECE: top-label calibration error, 10 bins.",
        "", common.markdown_table(quality.round(3)), "",
        f"## The choice (the human-recall rows): out-of-fold false alarms at recall "
        f"{CHOICE_RECALL}", "", common.markdown_table(choices.round(3)), "",
        "## The guarantee on the test split, chosen configuration", "",
        "| decides at | decision | human recall | false alarms | accuracy | threshold | "
        "certified bound |", "|---|---|---|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        if r["method"] not in (chosen[r["decision_ms"]], "plain"):
            continue
        name = f"{r['method']}: {r['decision']}"
        if pd.isna(r.get("human_recall")):
            lines.append(f"| {r['decision_ms']:g} ms | {name} | | | | | |")
            continue
        lines.append(
            f"| {r['decision_ms']:g} ms | {name} | "
            f"{common.interval(r['human_recall'], r['recall_low'], r['recall_high'])} | "
            f"{common.interval(r['false_alarms'], r['alarms_low'], r['alarms_high'])} | "
            f"{common.interval(r['accuracy'], r['accuracy_low'], r['accuracy_high'])} | "
            f"{r.get('threshold', np.nan):.3g} | {r.get('recall_bound', np.nan):.3f} |")
    lines += [
        "", f"Every candidate's rows: `safety{suffix}.csv`.", "",
        f"## The check: {settings.draws} calibration draws", "",
        "Each draw calibrates on two thirds of each class's recordings of the pooled "
        "benchmark and test splits (340 recordings; 75 with human contacts) and scores the "
        "other third (38). `below_target`: share of draws whose held-out recall falls "
        "below the guaranteed level; the guarantee bounds the share whose *true* recall "
        f"does by δ = {1 - CONFIDENCE:.1f}, and a held-out third of 38 recordings has "
        "sampling noise of its own: `below_target_minus_noise` counts the draws below "
        f"the level minus {NOISE_Z} standard errors of that noise (the one-sided 95 % "
        "margin, `noise_margin`), which should stay at most about δ.", "",
        common.markdown_table(checks.round(3)), "",
        f"![human recall vs false alarms](safety{suffix}.png)", "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
