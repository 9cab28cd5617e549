"""Choosing the recommendations on any contacts: the rows of a :class:`Recommendations`.

A row (:class:`~skcontact.presets.Recommendation`) names a frontier candidate — a window
classifier on sliding 40-sample windows or on the whole prefix (``"Hydra prefix"``), with
an optional training option (``"Hydra prefix + augmented"``) — and the time it decides at.
:func:`choose_recommendations` chooses one per budget and aim as the accuracy–latency
frontier does:

1. grouped cross-validation on the training recordings
   (:func:`cross_validate_candidates`: every candidate of :func:`default_candidates` at
   every decision time, the same folds for all; out-of-fold accuracy pooled over the
   folds);
2. per budget ``b``, the candidate and decision time ``d <= b`` of the best
   cross-validated accuracy (:func:`skcontact.evaluation.choose_per_decision_time`): the
   ``"accuracy"`` row;
3. the ``"deployable"`` row: the same order, with every pick whose per-decision compute
   streamed through :class:`~skcontact.deployment.StreamingClassifier` is over the cap
   struck out (:func:`choose_within_cap`, compute by :func:`measure_compute`);
4. the ``"human_recall"`` row: the accuracy row (no false-alarm choice is made here),
   or an earlier choice's where its accuracy row is the same (``human_recall_from=``).

The result, a :class:`~skcontact.presets.Recommendations`, holds the rows, the whole
cross-validation table and every compute measurement; it saves to JSON.
:func:`~skcontact.presets.recommended_classifier` builds from it (``recommendations=``);
the package's own (:func:`~skcontact.presets.builtin_recommendations`) is this function's
output on the built-in training split, stored in
``skcontact/presets/data/recommendations.json`` and rebuilt by ``skcontact recommend
--builtin``.

Compute is timing, hence noisy: the same model's p99 varies by up to 2x between runs on
a shared machine. A choice is made reproducible by ``compute_from=``: the figures an
earlier :class:`~skcontact.presets.Recommendations` recorded are used for the picks it
measured, so that the cross-validation alone (deterministic at a seed) decides; a pick it
did not measure is measured.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import pandas as pd
from joblib import Parallel, delayed

from ..evaluation import (
    check_contact_arrays,
    choose_per_decision_time,
    recording_cv,
    streamed_compute,
)
from ..utils import check_int, fit_with_groups, torch_threads
from .recommend import (
    AIMS,
    COMPUTE_CAP_MS,
    COMPUTE_COLUMNS,
    CV_COLUMNS,
    Recommendation,
    Recommendations,
)

__all__ = [
    "BUDGETS_MS", "choose_recommendations", "choose_within_cap", "cross_validate_candidates",
    "default_candidates", "measure_compute",
]

#: Budgets (ms) :func:`choose_recommendations` chooses for by default: the frontier's.
BUDGETS_MS = (25, 50, 75, 100, 150, 200, 300)
#: ``settings["human_recall"]`` of a choice whose human-recall rows are its accuracy rows.
HUMAN_RECALL_AS_ACCURACY = "the accuracy rows (no false-alarm choice was made)"


def default_candidates() -> tuple[str, ...]:
    """The candidates :func:`choose_recommendations` chooses among by default.

    The frontier's (``benchmarks/bench_frontier.py``) but its networks — ConvTran on
    sliding windows was never chosen (at most 0.77 cross-validated on the built-in
    training split, where Hydra reached 0.90) and takes half the cross-validation's time
    — and the deployable recommendation's ``"Hydra prefix + augmented"``. MiniRocket and
    MultiRocket need the ``sktime`` extra.

    Examples
    --------
    >>> default_candidates()[:3]
    ('MiniRocket', 'MultiRocket', 'MultiRocket prefix')
    >>> "Hydra prefix + augmented" in default_candidates()
    True
    """
    return ("MiniRocket", "MultiRocket", "MultiRocket prefix", "Hydra", "Hydra prefix",
            "MultiRocket prefix + augmented", "MultiRocket prefix + seed ensemble",
            "Hydra prefix + seed ensemble", "Hydra prefix + augmented")


def _checked(X, y, groups):
    """``X``, ``y``, ``groups`` as arrays of one length, groups required."""
    X, y, groups = check_contact_arrays(X, y, groups)
    if groups is None:
        raise ValueError("groups must give each contact's recording (the folds hold out "
                         "whole recordings), got None")
    return X, y, groups


def _fold_score(candidate, d, X, y, groups, fit_rows, held, random_state, n_members,
                network_params, n_threads) -> dict:
    with torch_threads(n_threads):
        clf = Recommendation.from_candidate(candidate, d).build(
            random_state=random_state, n_members=n_members, network_params=network_params)
        start = time.perf_counter()
        fit_with_groups(clf, X[fit_rows], y[fit_rows], groups[fit_rows])
        fit_s = time.perf_counter() - start
        correct = int(np.sum(clf.predict(X[held]) == y[held]))
    return {"decision_ms": d, "candidate": candidate, "correct": correct, "n": len(held),
            "fit_s": fit_s}


def cross_validate_candidates(X, y, groups, *, decision_ms=BUDGETS_MS, candidates=None,
                              cv=3, random_state=0, n_jobs=None, n_threads=None,
                              n_members=None, network_params=None, verbose=False):
    """Out-of-fold accuracy of every candidate at every decision time.

    The folds are :func:`~skcontact.evaluation.recording_cv` ``(cv, random_state)``, the
    same for every candidate; each fold fits :meth:`Recommendation.build` (seeded by
    ``random_state``) on the other recordings, with their ids as ``groups``. One joblib
    task per candidate, decision time and fold (``n_jobs``; a
    ``joblib.parallel_config`` backend spreads them).

    Parameters
    ----------
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
    y : array-like of shape (n_contacts,)
    groups : array-like of shape (n_contacts,)
        Each contact's recording.
    decision_ms : sequence of float
        Decision times (ms after the onset).
    candidates : sequence of str or None
        Candidate names (:meth:`Recommendation.from_candidate`); None:
        :func:`default_candidates`.
    cv : int, default=3
    random_state : int, default=0
    n_jobs : int or None
    n_threads : int or None
        torch threads per fit (None leaves them).
    n_members : int or None
        Members of a seed-ensemble candidate (None: the default 5).
    network_params : dict or None
        Set on a network candidate (``max_epochs``, ``patience``…).
    verbose : bool, default=False
        Print one line per candidate and decision time.

    Returns
    -------
    pandas.DataFrame
        ``decision_ms, candidate, correct, n, fit_s, cv_accuracy`` (``correct`` and ``n``
        summed over the folds).

    Examples
    --------
    >>> from skcontact.datasets import load_panda_contacts
    >>> small = load_panda_contacts("train").sample_recordings(3, random_state=0)
    >>> table = cross_validate_candidates(small.X, small.y, small.groups, decision_ms=(50,),
    ...                                   candidates=("Hydra prefix",), cv=2)
    >>> table[["decision_ms", "candidate", "n"]].values.tolist()
    [[50, 'Hydra prefix', 27]]
    """
    X, y, groups = _checked(X, y, groups)
    candidates = tuple(default_candidates() if candidates is None else candidates)
    for candidate in candidates:
        Recommendation.from_candidate(candidate, 0)  # every name checked before any fit
    splits = list(recording_cv(cv, random_state=random_state).split(X, y, groups))
    jobs = [(c, d, f, h) for d in decision_ms for c in candidates for f, h in splits]
    rows = Parallel(n_jobs=n_jobs)(
        delayed(_fold_score)(c, d, X, y, groups, f, h, random_state, n_members,
                             network_params, n_threads) for c, d, f, h in jobs)
    table = pd.DataFrame(rows).groupby(["decision_ms", "candidate"], as_index=False).sum()
    table["cv_accuracy"] = table.correct / table.n
    if verbose:
        for row in table.itertuples():
            print(f"cv {row.decision_ms:5g} ms {row.candidate:36s} {row.cv_accuracy:.3f}",
                  flush=True)
    return table


def measure_compute(model, X, *, n_contacts=300, repeats=5, backend="auto") -> dict:
    """Per-decision compute of a fitted classifier streamed in the real-time loop.

    ``repeats`` replays of the first ``n_contacts`` contacts of ``X`` through
    :func:`skcontact.evaluation.streamed_compute` (one thread): the median of the
    replays' 99th percentiles is the figure the cap is held against; the worst replay's is
    kept beside it.

    Returns
    -------
    dict
        ``p99_ms`` (median over replays), ``p99_worst_ms``, ``median_ms`` (of every
        prediction), ``runs_on`` (the backend) and ``predictions`` (per replay).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> X = np.zeros((4, 3, 100), dtype="float32")
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, ["a", "b"] * 2)
    >>> cost = measure_compute(clf, X, repeats=2, backend="estimator")
    >>> cost["runs_on"], cost["predictions"] == 4 * clf.vote_.n_predictions
    ('estimator', True)
    """
    n_contacts = check_int(n_contacts, "n_contacts", minimum=1)
    repeats = check_int(repeats, "repeats", minimum=1)
    contacts = np.asarray(X)[:n_contacts]
    runs = [streamed_compute(model, contacts, backend=backend, n_threads=1)
            for _ in range(repeats)]
    p99s = [run.percentiles((99,))[0] for run in runs]
    times = np.concatenate([run.times_ms for run in runs])
    return {"p99_ms": float(np.median(p99s)), "p99_worst_ms": float(max(p99s)),
            "median_ms": float(np.median(times)), "runs_on": runs[0].backend,
            "predictions": len(runs[0].times_ms)}


def choose_within_cap(cv, budget_ms, compute_ms, cap_ms=COMPUTE_CAP_MS):
    """The best cross-validated pick for a budget whose compute stays within the cap.

    Picks come in :func:`~skcontact.evaluation.choose_per_decision_time`'s order (the
    best accuracy at any decision time up to ``budget_ms``, ties to the earlier decision,
    then the name); each pick over ``cap_ms`` is struck out and the next one asked for.

    Parameters
    ----------
    cv : pandas.DataFrame
        ``decision_ms, candidate, cv_accuracy`` (:func:`cross_validate_candidates`).
    budget_ms : float
    compute_ms : callable
        ``compute_ms(candidate, decides_at_ms)`` -> per-decision p99 (ms).
    cap_ms : float, default=COMPUTE_CAP_MS

    Returns
    -------
    pick : pandas.Series or None
        ``candidate, decides_at, cv_accuracy`` of the pick within the cap; None when every pick
        is over the cap.
    struck : list of tuple
        ``(candidate, decides_at_ms, p99_ms)`` of each pick struck out, in order.

    Examples
    --------
    >>> import pandas as pd
    >>> cv = pd.DataFrame({"decision_ms": [25, 25, 50], "candidate": ["slow", "fast", "slow"],
    ...                    "cv_accuracy": [0.8, 0.7, 0.9]})
    >>> cost = {"slow": 5.0, "fast": 0.5}
    >>> pick, struck = choose_within_cap(cv, 50, lambda c, d: cost[c])
    >>> (pick.candidate, int(pick.decides_at)), struck
    (('fast', 25), [('slow', 50, 5.0), ('slow', 25, 5.0)])
    """
    allowed, struck = cv[cv.decision_ms <= budget_ms], []
    while len(allowed):
        pick = choose_per_decision_time(allowed).iloc[-1]
        cost = float(compute_ms(pick.candidate, pick.decides_at))
        if cost <= cap_ms:
            return pick, struck
        struck.append((pick.candidate, np.asarray(pick.decides_at).item(), cost))
        allowed = allowed[~((allowed.candidate == pick.candidate)
                            & (allowed.decision_ms == pick.decides_at))]
    return None, struck


def choose_recommendations(X, y, groups, *, budgets_ms=BUDGETS_MS, candidates=None,
                           compute_cap_ms=COMPUTE_CAP_MS, cv=3, random_state=0, n_jobs=None,
                           compute_from=None, human_recall_from=None, cv_results=None,
                           n_contacts=300, repeats=5, verbose=False) -> Recommendations:
    """Choose, per budget and aim, what to fit on your contacts: the accuracy–latency
    frontier's grouped cross-validation, with and without the compute cap.

    1. :func:`cross_validate_candidates` of ``candidates`` at every budget (``cv`` folds
       of whole recordings, seeded by ``random_state``; fits on one torch thread);
    2. per budget, the best pick at any decision time up to it (the ``"accuracy"`` row)
       and the best whose streamed compute is within ``compute_cap_ms`` (the
       ``"deployable"`` row, :func:`choose_within_cap`); the ``"human_recall"`` row is
       the accuracy row, or ``human_recall_from``'s;
    3. each pick asked for is fitted on all the contacts and its compute measured
       (:func:`measure_compute` on the first ``n_contacts`` of ``X``, ``repeats``
       replays), unless ``compute_from`` recorded it.

    Parameters
    ----------
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
        Contact segments (:attr:`skcontact.datasets.ContactSet.X`).
    y : array-like of shape (n_contacts,)
    groups : array-like of shape (n_contacts,)
        Each contact's recording.
    budgets_ms : sequence of float, default=BUDGETS_MS
        The budgets, also the decision times cross-validated.
    candidates : sequence of str or None
        Candidate names (None: :func:`default_candidates`).
    compute_cap_ms : float, default=COMPUTE_CAP_MS
    cv : int, default=3
    random_state : int, default=0
        Seeds the folds and every classifier.
    n_jobs : int or None
        Cross-validation fits at once (joblib).
    compute_from : Recommendations or None
        Use its recorded compute for the picks it measured (a reproducible choice);
        measure the others.
    human_recall_from : Recommendations or None
        Keep its human-recall row of a budget where its accuracy row of that budget is
        the one chosen here (its false-alarm choice was made against that row, as the
        package's own by ``benchmarks/bench_safety.py``); elsewhere, and when None, the
        human-recall row is the accuracy row.
    cv_results : pandas.DataFrame or None
        A table of :func:`cross_validate_candidates` on these contacts (same folds and
        seed): skips the cross-validation.
    n_contacts, repeats : int
        Contacts per compute replay, and replays.
    verbose : bool, default=False
        Print the cross-validation and each measurement.

    Returns
    -------
    Recommendations

    Examples
    --------
    >>> from skcontact.datasets import load_panda_contacts
    >>> small = load_panda_contacts("train").sample_recordings(3, random_state=0)
    >>> chosen = choose_recommendations(small.X, small.y, small.groups, budgets_ms=(50, 100),
    ...                                 candidates=("Hydra prefix",), cv=2, n_contacts=5,
    ...                                 repeats=1, compute_cap_ms=100)   # a doctest's cap
    >>> sorted(chosen.rows["deployable"]), chosen.row(100).window_classifier
    ([50, 100], 'Hydra')
    >>> chosen.row(100, aim="human_recall") == chosen.row(100, aim="accuracy")
    True
    """
    start = time.perf_counter()
    X, y, groups = _checked(X, y, groups)
    candidates = tuple(default_candidates() if candidates is None else candidates)
    budgets_ms = tuple(sorted(budgets_ms))
    if not budgets_ms:
        raise ValueError("budgets_ms must hold at least one budget (ms), got none")
    table = cv_results if cv_results is not None else cross_validate_candidates(
        X, y, groups, decision_ms=budgets_ms, candidates=candidates, cv=cv,
        random_state=random_state, n_jobs=n_jobs, n_threads=1, verbose=verbose)
    cv_s = time.perf_counter() - start
    measure = _ComputeLog(X, y, groups, random_state, compute_from, n_contacts, repeats,
                          verbose)
    rows, struck_out = {aim: {} for aim in AIMS}, {}
    for budget in budgets_ms:
        if not (table.decision_ms <= budget).any():
            raise ValueError(f"the cross-validation has no decision time within the budget "
                             f"{budget:g} ms (its earliest: {table.decision_ms.min():g} ms)")
        free = choose_per_decision_time(table[table.decision_ms <= budget]).iloc[-1]
        measure(free.candidate, free.decides_at)
        pick, struck = choose_within_cap(table, budget, measure, compute_cap_ms)
        rows["accuracy"][budget] = Recommendation.from_candidate(free.candidate,
                                                                 free.decides_at)
        if pick is None:
            warnings.warn(f"no candidate decides within {budget:g} ms with a per-decision "
                          f"compute within compute_cap_ms={compute_cap_ms:g} ms: no "
                          "deployable row for that budget", UserWarning, stacklevel=2)
        else:
            rows["deployable"][budget] = Recommendation.from_candidate(pick.candidate,
                                                                       pick.decides_at)
        if struck:
            struck_out[budget] = tuple(struck)
    rows["human_recall"], human_recall = _human_recall_rows(rows["accuracy"],
                                                            human_recall_from)
    settings = {"budgets_ms": list(budgets_ms), "candidates": list(candidates),
                "compute_cap_ms": compute_cap_ms, "cv": cv, "random_state": random_state,
                "n_contacts": len(y), "n_recordings": len(np.unique(groups)),
                "compute_contacts": min(n_contacts, len(y)), "repeats": repeats,
                "cv_s": round(cv_s, 1), "total_s": round(time.perf_counter() - start, 1),
                "human_recall": human_recall}
    compute = pd.DataFrame(measure.rows, columns=[*COMPUTE_COLUMNS, "source"])
    return Recommendations(rows, table.reindex(columns=list(CV_COLUMNS)),
                           compute.drop(columns="source"), struck_out,
                           {**settings, "compute_recorded": int((compute.source ==
                                                                 "recorded").sum())})


def _human_recall_rows(accuracy: dict, earlier) -> tuple[dict, str]:
    """The human-recall rows per budget: ``earlier``'s where its accuracy row is the same
    as in ``accuracy``, else the accuracy row; and the ``settings["human_recall"]`` note."""
    if earlier is None:
        return dict(accuracy), HUMAN_RECALL_AS_ACCURACY
    kept = {budget: earlier.rows["human_recall"][budget] for budget, row in accuracy.items()
            if earlier.rows["accuracy"].get(budget) == row
            and budget in earlier.rows["human_recall"]}
    earlier_note = earlier.settings.get("human_recall", "an earlier choice")
    if not kept:
        note = HUMAN_RECALL_AS_ACCURACY
    elif len(kept) == len(accuracy):
        note = earlier_note
    else:
        note = (f"{earlier_note}, kept at {', '.join(f'{b:g}' for b in kept)} ms; "
                f"elsewhere {HUMAN_RECALL_AS_ACCURACY}")
    return {**accuracy, **kept}, note


class _ComputeLog:
    """``log(candidate, decides_at)`` -> p99 (ms): recorded by ``compute_from``, else
    measured once (fitted on all the contacts); every answer kept in ``rows``."""

    def __init__(self, X, y, groups, random_state, compute_from, n_contacts, repeats,
                 verbose):
        self.data, self.random_state = (X, y, groups), random_state
        self.compute_from, self.n_contacts, self.repeats = compute_from, n_contacts, repeats
        self.verbose, self.rows = verbose, []

    def __call__(self, candidate, decides_at) -> float:
        for row in self.rows:
            if (row["candidate"], row["decides_at_ms"]) == (candidate, decides_at):
                return row["p99_ms"]
        recorded = None if self.compute_from is None else self.compute_from.compute_ms(
            candidate, decides_at)
        if recorded is not None:
            saved = self.compute_from.compute
            row = {**saved[(saved.candidate == candidate)
                           & (saved.decides_at_ms == float(decides_at))].iloc[0].to_dict(),
                   "source": "recorded"}
        else:
            X, y, groups = self.data
            with torch_threads(1):
                model = Recommendation.from_candidate(candidate, decides_at).build(
                    random_state=self.random_state)
                fit_with_groups(model, X, y, groups)
            row = {"candidate": candidate, "decides_at_ms": np.asarray(decides_at).item(),
                   "source": "measured",
                   **measure_compute(model, X, n_contacts=self.n_contacts,
                                     repeats=self.repeats)}
        self.rows.append(row)
        if self.verbose:
            print(f"compute {decides_at:5g} ms {candidate:36s} p99 {row['p99_ms']:.3f} ms "
                  f"({row['source']})", flush=True)
        return row["p99_ms"]
