"""The human-recall guarantee at every decision time: chosen, calibrated, measured, and
checked by repeated calibration draws.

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

Writes ``safety.md``, ``safety.csv`` (every candidate's rows), ``safety_draws.csv``,
``safety_graded.csv``, ``safety_choice.csv`` and ``safety.png`` into ``--out`` (default
``benchmarks/results``; ``--quick``: the same names with ``_quick``)::

    python benchmarks/bench_safety.py              # about 45 min on 2 shared cores
    python benchmarks/bench_safety.py --quick      # smoke test: 100 ms only, 10 draws

Fitted candidates and out-of-fold scores of full runs are cached in
``benchmarks/.cache/safety/``. The same guarantee calibrated on generated recordings:
``bench_safety_generated.py``; candidates fitted on generated recordings too:
``bench_safety_trained.py``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import common
import numpy as np
import pandas as pd

CACHE = Path(__file__).parent / ".cache" / "safety"


def candidates(decision_ms, budget, settings):
    """name -> unfitted contact classifier, for one decision time."""
    from skcontact.presets import builtin_recommendations, recommended_classifier

    row = builtin_recommendations().row(budget, "accuracy")
    found = {
        "plain": recommended_classifier(budget, "accuracy", random_state=0),
        "graded": recommended_classifier(budget, "accuracy", random_state=0, graded=True),
    }
    found.update(common.hydra_candidates(decision_ms, row, settings))
    return found


def choose(decision_ms, budget, train, settings) -> tuple[str, dict]:
    """The graded candidate with the fewest out-of-fold false alarms at
    :data:`common.CHOICE_RECALL` (5-fold grouped CV on the training split)."""
    proxies = {}
    y = np.asarray(train.y)
    for name, clf in candidates(decision_ms, budget, settings).items():
        if name == "plain":
            continue
        p_human, own = common.out_of_fold(f"{decision_ms:g}ms", name, clf, train, settings,
                                       CACHE)
        proxies[name] = common.false_alarms_at_recall(p_human, own, y, common.CHOICE_RECALL)
        print(f"  CV {decision_ms:g} ms {name}: out-of-fold false alarms at recall "
              f"{common.CHOICE_RECALL}: {proxies[name]:.3f}", flush=True)
    return min(proxies, key=lambda name: (proxies[name], name != "graded")), proxies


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
                     **common.human_rates(labels == "human", y, groups),
                     "accuracy": accuracy.estimate, "accuracy_low": accuracy.ci_low,
                     "accuracy_high": accuracy.ci_high, **extra})

    row("argmax", np.asarray(clf.predict(test.X)))
    priority = copy.deepcopy(clf)
    inner = getattr(priority, "classifier_", None) or priority
    if hasattr(inner, "vote_") and inner.vote_.kind == "soft":
        inner.vote_.set_params(priority_class="human", priority_threshold=0.5)
        row("priority rule (P(human) >= 0.5)", np.asarray(priority.predict(test.X)))
    for recall in common.RECALLS:
        guard = RecallGuarantee(FrozenEstimator(clf), recall=recall, confidence=common.CONFIDENCE)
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


def curve(s: common.HumanScores, y):
    human = y == "human"
    thresholds = np.unique(np.concatenate([[0.0], s.p_human, [1.01]]))
    called = (s.p_human[None, :] >= thresholds[:, None]) | (s.own == "human")[None, :]
    return called[:, ~human].mean(axis=1), called[:, human].mean(axis=1)


def main(argv=None):
    from skcontact.presets import builtin_recommendations

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    parser.add_argument("--quick", action="store_true",
                        help="a smoke test: 100 ms only, 2 folds, 2 members, 10 draws")
    args = parser.parse_args(argv)
    settings = common.SafetySettings.from_args(args)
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
        models = {name: common.fitted_candidate(name, clf, train, decision_ms, settings,
                                                CACHE)
                  for name, clf in candidates(decision_ms, budget, settings).items()}
        plain_scores = common.human_scores(models["plain"], calibration)
        graded_scores = common.human_scores(models["graded"], calibration)
        quality.append(graded_quality(decision_ms, plain_scores, graded_scores, calibration))
        for name, clf in models.items():
            rows += guarantee_rows(decision_ms, name, clf, calibration, test)
        pool = common.concat_scores(common.human_scores(models[chosen], calibration),
                                    common.human_scores(models[chosen], test))
        checks += common.draws_check(decision_ms, chosen, pool, pool_y, pool_groups, settings)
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
        f"`RecallGuarantee(FrozenEstimator(clf), recall=r, confidence={common.CONFIDENCE})` "
        "calibrated on the benchmark split (300 recordings, 100 with human contacts) and "
        "scored on the test split (40 recordings; 39 human and 81 object contacts), never "
        "used to fit, choose or calibrate. Intervals: 95 % recording bootstrap. False "
        "alarms: object contacts called human.", "",
        "## Graded probabilities", "",
        "Contact-level probabilities on the benchmark split (900 contacts): the rows as "
        "shipped (plain: ridge heads, one-hot) against the same with "
        "`recommended_classifier(b, graded=True)` (temperature softmax of the ridge's "
        "decision values, `with_temperature`). ECE: top-label calibration error, 10 bins.",
        "", common.markdown_table(quality.round(3)), "",
        f"## The choice (the human-recall rows): out-of-fold false alarms at recall "
        f"{common.CHOICE_RECALL}", "", common.markdown_table(choices.round(3)), "",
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
        f"does by δ = {1 - common.CONFIDENCE:.1f}, and a held-out third of 38 recordings has "
        "sampling noise of its own: `below_target_minus_noise` counts the draws below "
        f"the level minus {common.NOISE_Z} standard errors of that noise (the one-sided 95 % "
        "margin, `noise_margin`), which should stay at most about δ.", "",
        common.markdown_table(checks.round(3)), "",
        f"![human recall vs false alarms](safety{suffix}.png)", "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
