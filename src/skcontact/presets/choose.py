"""Which configuration to fit for a decision-time budget, chosen on your own contacts.

A row (:class:`Recommendation`) names a frontier candidate — a window classifier on
sliding 40-sample windows or on the whole prefix (``"Hydra prefix"``), with an optional
training option (``"Hydra prefix + augmented"``) — and the time it decides at.
:func:`choose_recommendations` chooses one per budget as the accuracy–latency frontier
does:

1. grouped cross-validation on the training recordings
   (:func:`cross_validate_candidates`: every candidate of :func:`default_candidates` at
   every decision time, the same folds for all; out-of-fold accuracy pooled over the
   folds);
2. per budget ``b``, the candidate and decision time ``d <= b`` of the best
   cross-validated accuracy (:func:`skcontact.evaluation.choose_per_decision_time`): the
   **uncapped** row;
3. the **capped** row: the same order, with every pick whose per-decision compute streamed
   through :class:`~skcontact.deployment.StreamingClassifier` is over the cap struck out
   (:func:`capped_choice`, compute by :func:`measure_compute`).

The result, a :class:`Recommendations`, holds both rows per budget, the whole
cross-validation table and every compute measurement; it saves to JSON.
:func:`skcontact.presets.recommended_classifier` builds from it
(``recommendations=``); the package's own rows (:data:`skcontact.presets.RECOMMENDED`)
are :func:`builtin_recommendations`, this function's output on the built-in training
split, stored in ``skcontact/presets/data/recommendations.json`` and rebuilt by
``skcontact recommend --builtin``.

Compute is timing, hence noisy: the same model's p99 varies by up to 2x between runs on
a shared machine. A choice is made reproducible by ``compute_from=``: the figures an
earlier :class:`Recommendations` recorded are used for the picks it measured, so that the
cross-validation alone (deterministic at a seed) decides; a pick it did not measure is
measured.
"""

from __future__ import annotations

import json
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = [
    "BUDGETS_MS", "COMPUTE_CAP_MS", "Recommendation", "Recommendations", "builtin_recommendations",
    "capped_choice", "choose_recommendations", "cross_validate_candidates", "default_candidates",
    "measure_compute",
]

#: Per-decision compute a capped row may take in the real-time loop (ms): the 99th
#: percentile of its predictions' compute streamed through
#: :class:`~skcontact.deployment.StreamingClassifier` with the default backend on one
#: thread (:func:`measure_compute`).
COMPUTE_CAP_MS = 1.0
#: Budgets (ms) :func:`choose_recommendations` chooses for by default: the frontier's.
BUDGETS_MS = (25, 50, 75, 100, 150, 200, 300)
#: Joins a candidate's base and its training option: ``"Hydra prefix + augmented"``.
OPTION_SEP = " + "
#: Ends a candidate's base that classifies one window, the whole prefix.
PREFIX = " prefix"
#: What :meth:`Recommendations.to_json` writes as ``"format"``.
FORMAT = "skcontact-recommendations"
#: The file format's version.
FORMAT_VERSION = 1
#: The package's own recommendations (:func:`builtin_recommendations`).
BUILTIN_PATH = Path(__file__).resolve().parent / "data" / "recommendations.json"


@dataclass(frozen=True)
class Recommendation:
    """One row: what to fit for a budget.

    ``window_classifier`` is a name of :data:`skcontact.choices.WINDOW_CLASSIFIERS` or a
    network of :mod:`skcontact.registry`'s ``"paper"`` role (``"ConvTran"``).

    Examples
    --------
    >>> row = Recommendation.from_candidate("Hydra prefix + augmented", 25)
    >>> row
    Recommendation(decides_at_ms=25, window_classifier='Hydra', prefix=True, option='augmented')
    >>> row.candidate
    'Hydra prefix + augmented'
    """

    decides_at_ms: float
    window_classifier: str
    prefix: bool
    option: str | None

    @classmethod
    def from_candidate(cls, candidate: str, decides_at_ms) -> Recommendation:
        """The row of a candidate name (``"<classifier>[ prefix][ + <option>]"``)
        deciding at ``decides_at_ms``; ValueError for an unknown classifier or option.

        Examples
        --------
        >>> Recommendation.from_candidate("MultiRocket", 50).prefix
        False
        >>> Recommendation.from_candidate("Hydra + dropout", 50)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: candidate 'Hydra + dropout': the option must be one of (...), got 'dropout'
        """
        from .. import registry
        from ..choices import TRAINING_OPTIONS, WINDOW_CLASSIFIERS

        if not isinstance(candidate, str):
            raise ValueError(f"a candidate must be a name such as 'Hydra prefix', got "
                             f"{candidate!r}")
        base, _, option = candidate.partition(OPTION_SEP)
        name = base.removesuffix(PREFIX)
        networks = [registry.spec(n).display for n in registry.names("paper")]
        if name not in (*WINDOW_CLASSIFIERS, *networks):
            raise ValueError(f"candidate {candidate!r}: the classifier must be one of "
                             f"{(*WINDOW_CLASSIFIERS, *networks)}, got {name!r}")
        if option and option not in TRAINING_OPTIONS:
            raise ValueError(f"candidate {candidate!r}: the option must be one of "
                             f"{TRAINING_OPTIONS}, got {option!r}")
        return cls(_number(decides_at_ms), name, base.endswith(PREFIX), option or None)

    @property
    def candidate(self) -> str:
        """The candidate name of the row (without its decision time)."""
        option = f"{OPTION_SEP}{self.option}" if self.option else ""
        return f"{self.window_classifier}{PREFIX if self.prefix else ''}{option}"

    def describe(self) -> str:
        """One line saying what the row fits.

        Examples
        --------
        >>> Recommendation(75, "Hydra", True, "seed ensemble").describe()
        'Hydra on the whole prefix, seed ensemble, deciding at 75 ms'
        """
        from .recommend import WINDOW_LENGTH

        how = "the whole prefix" if self.prefix else f"sliding {WINDOW_LENGTH}-sample windows"
        option = f", {self.option}" if self.option else ""
        return f"{self.window_classifier} on {how}{option}, deciding at {self.decides_at_ms:g} ms"

    def build(self, *, random_state=None, graded=False, n_members=None, network_params=None):
        """The unfitted classifier of the row: :func:`~skcontact.presets.decide_at` with
        its window classifier (:func:`~skcontact.presets.window_classifier`, ``graded``
        passed on; a network built by :func:`skcontact.registry.make` with the dict
        ``network_params`` set on it — ``max_epochs``, ``patience``…; the window
        classifiers have no such parameters and leave it), wrapped in its option
        (:func:`~skcontact.presets.with_option`, ``n_members`` for a seed ensemble:
        default :data:`~skcontact.presets.ENSEMBLE_MEMBERS`).

        Examples
        --------
        >>> clf = Recommendation(100, "Hydra", True, None).build(random_state=0)
        >>> type(clf.component("estimator")).__name__, clf.decision_latency_ms()
        ('HydraClassifier', 100.0)
        >>> net = Recommendation(150, "GRU", False, None).build(network_params={"max_epochs": 2})
        >>> net.component("estimator").max_epochs
        2
        """
        from .. import registry
        from ..choices import WINDOW_CLASSIFIERS
        from .recommend import ENSEMBLE_MEMBERS, decide_at, window_classifier, with_option

        if self.window_classifier in WINDOW_CLASSIFIERS:
            estimator = window_classifier(self.window_classifier, random_state=random_state,
                                          graded=graded)
        else:
            estimator = registry.make(self.window_classifier, role="paper",
                                      random_state=random_state, **(network_params or {}))
        classifier = decide_at(self.decides_at_ms, estimator, prefix=self.prefix,
                               random_state=random_state)
        if self.option is None:
            return classifier
        return with_option(classifier, self.option, random_state=random_state,
                           n_members=ENSEMBLE_MEMBERS if n_members is None else n_members)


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
    from ..evaluation import check_contact_arrays

    X, y, groups = check_contact_arrays(X, y, groups)
    if groups is None:
        raise ValueError("groups must give each contact's recording (the folds hold out "
                         "whole recordings), got None")
    return X, y, groups


def _fold_score(candidate, d, X, y, groups, fit_rows, held, random_state, n_members,
                network_params, n_threads) -> dict:
    from ..utils import fit_with_groups, torch_threads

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
    import pandas as pd
    from joblib import Parallel, delayed

    from ..evaluation import recording_cv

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
    from ..evaluation import streamed_compute
    from ..utils import check_int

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


def capped_choice(cv, budget_ms, compute_ms, cap_ms=COMPUTE_CAP_MS):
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
        ``candidate, decides_at, cv_accuracy`` of the capped pick; None when every pick
        is over the cap.
    struck : list of tuple
        ``(candidate, decides_at_ms, p99_ms)`` of each pick struck out, in order.

    Examples
    --------
    >>> import pandas as pd
    >>> cv = pd.DataFrame({"decision_ms": [25, 25, 50], "candidate": ["slow", "fast", "slow"],
    ...                    "cv_accuracy": [0.8, 0.7, 0.9]})
    >>> cost = {"slow": 5.0, "fast": 0.5}
    >>> pick, struck = capped_choice(cv, 50, lambda c, d: cost[c])
    >>> (pick.candidate, int(pick.decides_at)), struck
    (('fast', 25), [('slow', 50, 5.0), ('slow', 25, 5.0)])
    """
    from ..evaluation import choose_per_decision_time

    allowed, struck = cv[cv.decision_ms <= budget_ms], []
    while len(allowed):
        pick = choose_per_decision_time(allowed).iloc[-1]
        cost = float(compute_ms(pick.candidate, pick.decides_at))
        if cost <= cap_ms:
            return pick, struck
        struck.append((pick.candidate, _number(pick.decides_at), cost))
        allowed = allowed[~((allowed.candidate == pick.candidate)
                            & (allowed.decision_ms == pick.decides_at))]
    return None, struck


#: Columns of :attr:`Recommendations.cv` and of :attr:`Recommendations.compute`.
CV_COLUMNS = ("decision_ms", "candidate", "correct", "n", "fit_s", "cv_accuracy")
COMPUTE_COLUMNS = ("candidate", "decides_at_ms", "p99_ms", "p99_worst_ms", "median_ms",
                   "runs_on", "predictions")


@dataclass(eq=False)
class Recommendations:
    """What :func:`choose_recommendations` chose, per budget, and what it chose from.

    Attributes
    ----------
    capped : dict
        Budget (ms) -> :class:`Recommendation`: the best cross-validated pick within the
        compute cap (no entry where every pick was over it).
    uncapped : dict
        Budget (ms) -> :class:`Recommendation`: the best cross-validated pick.
    cv : pandas.DataFrame
        The cross-validation (:func:`cross_validate_candidates`).
    compute : pandas.DataFrame
        Every pick's compute (:func:`measure_compute`; one row per candidate and
        decision time, :data:`COMPUTE_COLUMNS`).
    struck_out : dict
        Budget (ms) -> tuple of ``(candidate, decides_at_ms, p99_ms)`` struck out.
    settings : dict
        How it was chosen: budgets, candidates, cap, folds, seed, the data's size, times.

    Examples
    --------
    >>> from skcontact.presets import RECOMMENDATIONS
    >>> RECOMMENDATIONS.recommendation(120).describe()
    'Hydra on the whole prefix, deciding at 100 ms'
    >>> RECOMMENDATIONS.recommendation(50, capped=False).candidate
    'MultiRocket prefix + augmented'
    >>> RECOMMENDATIONS.compute_ms("Hydra prefix", 100) <= COMPUTE_CAP_MS
    True
    """

    capped: dict
    uncapped: dict
    cv: object
    compute: object
    struck_out: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    def recommendation(self, budget_ms, *, capped: bool = True) -> Recommendation:
        """The row (of :attr:`capped`, or :attr:`uncapped`) of the largest budget not
        above ``budget_ms``; ValueError below the first budget."""
        table = self.capped if capped else self.uncapped
        eligible = [budget for budget in table if budget <= budget_ms]
        if not eligible and capped and any(b <= budget_ms for b in self.uncapped):
            raise ValueError(
                f"no row within the compute cap ({self.settings.get('compute_cap_ms')} ms) "
                f"decides within budget_ms={budget_ms!r}: every pick was struck out; "
                "capped=False gives the most accurate one whatever its compute")
        if not eligible:
            raise ValueError(
                f"budget_ms must be at least {min(table)} ms (the frontier's first "
                f"decision time), got {budget_ms!r}: build a classifier for an earlier "
                "decision with decide_at"
            )
        return table[max(eligible)]

    def compute_ms(self, candidate: str, decides_at_ms) -> float | None:
        """The recorded per-decision p99 (ms) of a pick, None if it was not measured."""
        rows = self.compute[(self.compute.candidate == candidate)
                            & (self.compute.decides_at_ms == float(decides_at_ms))]
        return float(rows.p99_ms.iloc[0]) if len(rows) else None

    def same_choice(self, other: Recommendations) -> bool:
        """Whether ``other`` has the same capped and uncapped rows."""
        return (self.capped, self.uncapped) == (other.capped, other.uncapped)

    def table(self):
        """One row per budget and choice: ``budget_ms, choice, candidate, decides_at_ms,
        cv_accuracy, p99_ms, struck_out`` (a pandas DataFrame)."""
        import pandas as pd

        rows = []
        for budget in sorted(self.uncapped):
            for choice, row in (("uncapped", self.uncapped[budget]),
                                ("capped", self.capped.get(budget))):
                if row is None:
                    continue
                struck = self.struck_out.get(budget, ()) if choice == "capped" else ()
                rows.append({
                    "budget_ms": budget, "choice": choice, "candidate": row.candidate,
                    "decides_at_ms": row.decides_at_ms,
                    "cv_accuracy": self.cv_accuracy(row.candidate, row.decides_at_ms),
                    "p99_ms": self.compute_ms(row.candidate, row.decides_at_ms),
                    "struck_out": "; ".join(f"{c} at {d:g} ms ({p:.2f} ms)"
                                            for c, d, p in struck)})
        return pd.DataFrame(rows)

    def cv_accuracy(self, candidate: str, decision_ms) -> float:
        """The out-of-fold accuracy of a candidate at a decision time."""
        rows = self.cv[(self.cv.candidate == candidate)
                       & (self.cv.decision_ms == float(decision_ms))]
        return float(rows.cv_accuracy.iloc[0]) if len(rows) else float("nan")

    def to_json(self) -> str:
        """The recommendations as JSON text (:meth:`from_json` reads it back)."""
        def rows(table):
            return [{"budget_ms": b, **vars(r)} for b, r in sorted(table.items())]

        document = {
            "format": FORMAT, "version": FORMAT_VERSION, "settings": self.settings,
            "capped": rows(self.capped), "uncapped": rows(self.uncapped),
            "struck_out": [{"budget_ms": b, "candidate": c, "decides_at_ms": d, "p99_ms": p}
                           for b, picks in sorted(self.struck_out.items())
                           for c, d, p in picks],
            "cv": self.cv.to_dict(orient="records"),
            "compute": self.compute.to_dict(orient="records"),
        }
        return json.dumps(document, indent=1, default=_plain) + "\n"

    @classmethod
    def from_json(cls, text: str, *, source: str = "the JSON text") -> Recommendations:
        """Read :meth:`to_json`'s text; ValueError naming ``source`` and the field at
        fault otherwise.

        Examples
        --------
        >>> from skcontact.presets import RECOMMENDATIONS
        >>> back = Recommendations.from_json(RECOMMENDATIONS.to_json())
        >>> back.same_choice(RECOMMENDATIONS), len(back.cv) == len(RECOMMENDATIONS.cv)
        (True, True)
        >>> Recommendations.from_json('{"format": "other"}')  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: the JSON text is not a skcontact recommendations file: its "format" is ...
        """
        import pandas as pd

        try:
            document = json.loads(text)
        except json.JSONDecodeError as error:
            raise ValueError(f"{source} is not JSON: {error}") from None
        found = document.get("format") if isinstance(document, dict) else None
        if found != FORMAT:
            raise ValueError(f'{source} is not a skcontact recommendations file: its '
                             f'"format" is {found!r}, expected {FORMAT!r}')
        if document.get("version") != FORMAT_VERSION:
            raise ValueError(f'{source}: "version" {document.get("version")!r} is not '
                             f"{FORMAT_VERSION}, the version this skcontact reads")
        key = "capped"
        try:
            tables = {}
            for key in ("capped", "uncapped"):
                tables[key] = {r.pop("budget_ms"): Recommendation(**r) for r in document[key]}
            key = "struck_out"
            struck = {}
            for r in document[key]:
                struck.setdefault(r["budget_ms"], []).append(
                    (r["candidate"], r["decides_at_ms"], r["p99_ms"]))
            key = "cv"
            cv = pd.DataFrame(document[key], columns=list(CV_COLUMNS))
            key = "compute"
            compute = pd.DataFrame(document[key], columns=list(COMPUTE_COLUMNS))
            key = "settings"
            settings = dict(document[key])
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f'{source}: the field "{key}" is missing or malformed '
                             f"({type(error).__name__}: {error})") from None
        return cls(tables["capped"], tables["uncapped"], cv, compute,
                   {b: tuple(p) for b, p in struck.items()}, settings)

    def save(self, path) -> Path:
        """Write :meth:`to_json` to ``path`` (atomically); returns the path."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(self.to_json())
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path) -> Recommendations:
        """Read a file :meth:`save` wrote."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"no recommendations file {path}")
        return cls.from_json(path.read_text(), source=str(path))


def _number(value):
    """A numpy number as the Python number it holds (others unchanged)."""
    return value.item() if isinstance(value, np.generic) else value


def _plain(value):
    """numpy scalars as Python numbers, for ``json.dumps``."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not JSON-serialisable")


def choose_recommendations(X, y, groups, *, budgets_ms=BUDGETS_MS, candidates=None,
                           compute_cap_ms=COMPUTE_CAP_MS, cv=3, random_state=0, n_jobs=None,
                           compute_from=None, cv_results=None, n_contacts=300, repeats=5,
                           verbose=False) -> Recommendations:
    """Choose, per budget, what to fit on your contacts: the accuracy–latency frontier's
    grouped cross-validation, with and without the compute cap.

    1. :func:`cross_validate_candidates` of ``candidates`` at every budget (``cv`` folds
       of whole recordings, seeded by ``random_state``; fits on one torch thread);
    2. per budget, the best pick at any decision time up to it (uncapped) and the best
       whose streamed compute is within ``compute_cap_ms`` (capped, :func:`capped_choice`);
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
    >>> sorted(chosen.capped), chosen.capped[100].window_classifier
    ([50, 100], 'Hydra')
    """
    import pandas as pd

    from ..evaluation import choose_per_decision_time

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
    capped, uncapped, struck_out = {}, {}, {}
    for budget in budgets_ms:
        if not (table.decision_ms <= budget).any():
            raise ValueError(f"the cross-validation has no decision time within the budget "
                             f"{budget:g} ms (its earliest: {table.decision_ms.min():g} ms)")
        free = choose_per_decision_time(table[table.decision_ms <= budget]).iloc[-1]
        measure(free.candidate, free.decides_at)
        pick, struck = capped_choice(table, budget, measure, compute_cap_ms)
        uncapped[budget] = Recommendation.from_candidate(free.candidate, free.decides_at)
        if pick is None:
            warnings.warn(f"no candidate decides within {budget:g} ms with a per-decision "
                          f"compute within compute_cap_ms={compute_cap_ms:g} ms: no capped "
                          "row for that budget", UserWarning, stacklevel=2)
        else:
            capped[budget] = Recommendation.from_candidate(pick.candidate, pick.decides_at)
        if struck:
            struck_out[budget] = tuple(struck)
    settings = {"budgets_ms": list(budgets_ms), "candidates": list(candidates),
                "compute_cap_ms": compute_cap_ms, "cv": cv, "random_state": random_state,
                "n_contacts": len(y), "n_recordings": len(np.unique(groups)),
                "compute_contacts": min(n_contacts, len(y)), "repeats": repeats,
                "cv_s": round(cv_s, 1), "total_s": round(time.perf_counter() - start, 1)}
    compute = pd.DataFrame(measure.rows, columns=[*COMPUTE_COLUMNS, "source"])
    return Recommendations(capped, uncapped, table.reindex(columns=list(CV_COLUMNS)),
                           compute.drop(columns="source"), struck_out,
                           {**settings, "compute_recorded": int((compute.source ==
                                                                 "recorded").sum())})


class _ComputeLog:
    """``log(candidate, decides_at)`` -> p99 (ms): recorded by ``compute_from``, else
    measured once (fitted on all the contacts); every answer kept in ``rows``."""

    def __init__(self, X, y, groups, random_state, compute_from, n_contacts, repeats,
                 verbose):
        self.data, self.random_state = (X, y, groups), random_state
        self.compute_from, self.n_contacts, self.repeats = compute_from, n_contacts, repeats
        self.verbose, self.rows = verbose, []

    def __call__(self, candidate, decides_at) -> float:
        from ..utils import fit_with_groups, torch_threads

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
            row = {"candidate": candidate, "decides_at_ms": _number(decides_at),
                   "source": "measured",
                   **measure_compute(model, X, n_contacts=self.n_contacts,
                                     repeats=self.repeats)}
        self.rows.append(row)
        if self.verbose:
            print(f"compute {decides_at:5g} ms {candidate:36s} p99 {row['p99_ms']:.3f} ms "
                  f"({row['source']})", flush=True)
        return row["p99_ms"]


def builtin_recommendations() -> Recommendations:
    """The package's own recommendations: :func:`choose_recommendations` on the built-in
    training split at its defaults (``skcontact/presets/data/recommendations.json``; rebuilt by
    ``skcontact recommend --builtin --out FILE``, then copied there in a source
    checkout).

    Examples
    --------
    >>> builtin = builtin_recommendations()
    >>> builtin.settings["cv"], builtin.recommendation(100).candidate
    (3, 'Hydra prefix')
    """
    return Recommendations.load(BUILTIN_PATH)
