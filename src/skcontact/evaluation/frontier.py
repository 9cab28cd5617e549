"""Accuracy as a function of decision time: the accuracy–latency frontier.

A robot wants the right class as early as possible after the onset. Two kinds of method:

* **deciding at a given time** ``d`` ms after the onset: a classifier that reads only the
  samples up to ``onset + d``. :func:`truncated_predictions` gives any fitted
  :class:`~skcontact.ContactClassifier` that budget: its vote over the voting windows that
  are complete by ``d`` (the first ``n`` of ``decision_schedule_``), none if not even the
  first one is. A classifier fitted for one decision time (windows ending at ``d``) is
  scored by its plain ``predict``.
* **deciding when sure** — early-decision rules (:class:`~skcontact.MajorityVote`'s
  confidence, priority and exact early stop, sktime's early classifiers) choose their own
  decision time per contact; :func:`early_summary` scores them by accuracy, decision time
  and sktime's accuracy–earliness harmonic mean.

Decision times are data times (the last sample used); a real loop adds one model time.
:func:`frontier_row` turns one method's predictions at one decision time into a results
row with a recording-level bootstrap interval and the per-class recall, human first.
"""

from __future__ import annotations

import numpy as np
from sklearn.utils.validation import check_is_fitted, column_or_1d

from ..voting import MajorityVote
from .statistics import bootstrap_accuracy

#: Decision times of the frontier (ms after the onset).
DECISION_TIMES_MS = (25, 50, 75, 100, 150, 200, 300)
#: The span earliness is measured over (ms after the onset): the paper's 300 ms horizon.
HORIZON_MS = 300.0
#: Classes reported first in the per-class recall (the costly miss).
PRIORITY_CLASSES = ("human",)


def truncated_predictions(clf, X, decision_ms=DECISION_TIMES_MS) -> dict:
    """What a fitted contact classifier decides when it must decide by each time.

    The vote (``clf.vote_``'s kind, without its early-decision rules) over the voting
    windows whose data is complete ``d`` ms after the onset: the first
    ``n(d) = #{k : offset_ms + k · stride ≤ d}`` windows of ``clf.decision_schedule_``, at
    most N_p.

    Parameters
    ----------
    clf : fitted ContactClassifier
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
    decision_ms : sequence of float
        Decision times, ms after the onset.

    Returns
    -------
    dict
        ``{d: labels}``, ``labels`` an array of one label per contact, or None where not
        even the first voting window is complete by ``d``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> X = np.zeros((4, 3, 100), dtype="float32"); y = ["a", "b", "b", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> decided = truncated_predictions(clf, X, decision_ms=(10, 50))
    >>> decided[10] is None, decided[50].tolist()
    (True, ['b', 'b', 'b', 'b'])
    """
    check_is_fitted(clf, "decision_schedule_")
    proba = clf.predict_proba_windows(X)
    ends = clf.decision_schedule_.ends_ms()
    decided = {}
    for d in decision_ms:
        n = int(np.sum(ends <= float(d) + 1e-9))
        if n == 0:
            decided[d] = None
            continue
        vote = MajorityVote(kind=clf.vote_.kind, n_predictions=n)
        decided[d] = clf.classes_[vote.decide(proba[:, :n])]
    return decided


def per_class_recall(y_true, y_pred, labels=None) -> dict:
    """Recall of each class, :data:`PRIORITY_CLASSES` first, then the others sorted.

    Examples
    --------
    >>> per_class_recall(["pvc", "human", "human"], ["pvc", "human", "pvc"])
    {'human': 0.5, 'pvc': 1.0}
    """
    y_true, y_pred = column_or_1d(y_true), column_or_1d(y_pred)
    labels = np.unique(y_true) if labels is None else np.asarray(labels)
    ordered = [c for c in PRIORITY_CLASSES if c in labels]
    ordered += [c for c in labels.tolist() if c not in ordered]
    return {c: float(np.mean(y_pred[y_true == c] == c)) if np.any(y_true == c) else np.nan
            for c in ordered}


def frontier_row(method, family, decision_ms, y_true, y_pred, groups, *, random_state=0):
    """One results row: accuracy at a decision time with its 95 % recording-level
    bootstrap interval, the number of contacts and each class's recall.

    ``y_pred`` None (the method cannot decide that early) gives accuracy NaN.

    Examples
    --------
    >>> row = frontier_row("floor", "baseline", 50, ["a", "b", "b", "a"],
    ...                    ["a", "a", "b", "a"], [0, 0, 1, 1])
    >>> row["accuracy"], row["n_contacts"], row["recall_a"]
    (0.75, 4, 1.0)
    """
    y_true = column_or_1d(y_true)
    row = {"method": method, "family": family, "decision_ms": float(decision_ms),
           "accuracy": np.nan, "ci_low": np.nan, "ci_high": np.nan,
           "n_contacts": len(y_true)}
    if y_pred is None:
        return row
    ci = bootstrap_accuracy(y_true, y_pred, groups, random_state=random_state)
    row.update(accuracy=ci.estimate, ci_low=ci.ci_low, ci_high=ci.ci_high)
    row.update({f"recall_{c}": r for c, r in per_class_recall(y_true, y_pred).items()})
    return row


def choose_per_decision_time(cv):
    """Per decision time ``d`` of a cross-validation table, the candidate and the decision
    time ``decides_at`` <= ``d`` of the best cross-validated accuracy: a decision made by
    ``d'`` is still there at every later ``d``. Ties go to the earlier decision, then the
    name.

    Parameters
    ----------
    cv : pandas.DataFrame
        Columns ``decision_ms``, ``candidate``, ``cv_accuracy``: one row per candidate and
        decision time, scored on training recordings only.

    Returns
    -------
    pandas.DataFrame
        ``decision_ms, candidate, decides_at, cv_accuracy``, one row per decision time.

    Examples
    --------
    >>> import pandas as pd
    >>> cv = pd.DataFrame({"decision_ms": [50, 50, 100, 100], "candidate": ["A", "B"] * 2,
    ...                    "cv_accuracy": [0.6, 0.7, 0.65, 0.5]})
    >>> choose_per_decision_time(cv).values.tolist()
    [[50, 'B', 50, 0.7], [100, 'B', 50, 0.7]]
    """
    import pandas as pd

    missing = {"decision_ms", "candidate", "cv_accuracy"} - set(cv.columns)
    if missing:
        raise ValueError(f"cv needs the columns {sorted(missing)}; it has {list(cv.columns)}")
    rows = []
    for d in sorted(cv.decision_ms.unique()):
        ready = cv[cv.decision_ms <= d].sort_values(
            ["cv_accuracy", "decision_ms", "candidate"], ascending=[False, True, True])
        best = ready.iloc[0]
        rows.append({"decision_ms": d, "candidate": best.candidate,
                     "decides_at": best.decision_ms, "cv_accuracy": best.cv_accuracy})
    return pd.DataFrame(rows)


def harmonic_mean(accuracy: float, earliness: float) -> float:
    """sktime's accuracy–earliness harmonic mean ``2 a (1 - e) / (a + 1 - e)`` (0 if both
    terms are 0); earliness is the decision time as a fraction of the horizon.

    Examples
    --------
    >>> round(harmonic_mean(0.9, 0.25), 4)
    0.8182
    """
    timeliness = 1.0 - earliness
    total = accuracy + timeliness
    return 0.0 if total == 0 else float(2 * accuracy * timeliness / total)


def early_summary(method, family, y_true, y_pred, decision_ms, *, horizon_ms=HORIZON_MS):
    """One row for a method that chooses its own decision time per contact.

    Parameters
    ----------
    method, family : str
        Names for the row.
    y_true, y_pred : array-like of shape (n_contacts,)
    decision_ms : array-like of shape (n_contacts,)
        Each contact's decision time (ms after the onset); earliness is its mean over
        ``horizon_ms``, capped at 1.
    horizon_ms : float, default=300

    Returns
    -------
    dict
        ``method, family, accuracy, mean_decision_ms, median_decision_ms,
        harmonic_mean, n_contacts``.

    Examples
    --------
    >>> row = early_summary("rule", "skcontact", ["a", "b"], ["a", "a"], [60.0, 120.0])
    >>> row["accuracy"], row["mean_decision_ms"], round(row["harmonic_mean"], 3)
    (0.5, 90.0, 0.583)
    """
    y_true, y_pred = column_or_1d(y_true), column_or_1d(y_pred)
    decision_ms = np.asarray(decision_ms, dtype=float)
    if not len(y_true) == len(y_pred) == len(decision_ms):
        raise ValueError(
            f"y_true, y_pred and decision_ms must hold one entry per contact, got "
            f"{len(y_true)}, {len(y_pred)} and {len(decision_ms)}"
        )
    accuracy = float(np.mean(y_true == y_pred))
    earliness = min(1.0, float(np.mean(decision_ms)) / horizon_ms)
    return {"method": method, "family": family, "accuracy": accuracy,
            "mean_decision_ms": float(np.mean(decision_ms)),
            "median_decision_ms": float(np.median(decision_ms)),
            "harmonic_mean": harmonic_mean(accuracy, earliness),
            "n_contacts": len(y_true)}
