"""What to fit for a decision-time budget: the recommended classifier and its parts.

The paper's pipeline votes over windows for 225 ms. A controller that must know sooner
sets a budget ``d`` ms: :func:`decide_at` builds the :class:`~skcontact.ContactClassifier`
that reads nothing after ``onset + d`` and decides exactly then, either from one window
holding the whole prefix of the segment up to ``d`` (``prefix=True``) or by a vote over
every ``window_length``-sample window that ends in the last ``span_ms`` before ``d``;
:func:`fast_classifier` gives it a fast window classifier by name and :func:`with_option`
adds a training option.

A :class:`Recommendation` is one row — a window classifier, whole prefix or sliding
windows, a training option, the time it decides at — and :class:`Recommendations` the
table of rows per budget and per **aim**, what the row optimises (:data:`AIMS`):

* ``"deployable"`` — the best cross-validated row whose streamed per-decision compute
  stays within :data:`COMPUTE_CAP_MS` in the real-time loop;
* ``"accuracy"`` — the best cross-validated row, whatever its compute;
* ``"human_recall"`` — the row to freeze and calibrate for a human-recall guarantee
  (:class:`skcontact.safety.RecallGuarantee`), built with graded probabilities.

:func:`recommended_classifier` builds the row of ``recommendations.row(budget_ms, aim)``;
the package's own table is :func:`builtin_recommendations`
(``skcontact/presets/data/recommendations.json``). Choose a table on your own contacts
with :func:`skcontact.presets.choose_recommendations` (or ``skcontact recommend --data
FILE --out FILE``) and pass it as ``recommendations=``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.pipeline import make_pipeline

from .. import registry
from ..choices import FAST_CLASSIFIERS, TRAINING_OPTIONS
from ..contact import ContactClassifier
from ..training import AugmentedClassifier, ChannelScaler, SeedEnsemble
from ..voting import MajorityVote
from ..windows import ContactWindows

__all__ = [
    "AIMS", "AUGMENTATION", "COMPUTE_CAP_MS", "ENSEMBLE_MEMBERS", "OPTION_SEP", "PREFIX",
    "SPAN_MS", "WINDOW_LENGTH",
    "Recommendation", "Recommendations", "builtin_recommendations", "decide_at",
    "fast_classifier", "recommended_classifier", "with_option",
]

#: What a row of :class:`Recommendations` optimises: within the compute cap, accuracy
#: whatever its compute, or the fewest false alarms under a human-recall guarantee.
AIMS = ("deployable", "accuracy", "human_recall")
#: Per-decision compute a ``"deployable"`` row may take in the real-time loop (ms): the
#: 99th percentile of its predictions' compute streamed through
#: :class:`~skcontact.deployment.StreamingClassifier` with the default backend on one
#: thread (:func:`skcontact.presets.measure_compute`).
COMPUTE_CAP_MS = 1.0
#: Window ends of a sliding decide-at-d pipeline lie within this span before d (ms).
SPAN_MS = 40
#: Length of the sliding windows of a decide-at-d pipeline (samples; the paper's).
WINDOW_LENGTH = 40
#: The augmentation of ``with_option(..., "augmented")``.
AUGMENTATION = {"n_copies": 2, "noise": 0.05, "amplitude": 0.1, "shift": 2}
#: Members of ``with_option(..., "seed ensemble")``.
ENSEMBLE_MEMBERS = 5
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
#: Columns of :attr:`Recommendations.cv` and of :attr:`Recommendations.compute`.
CV_COLUMNS = ("decision_ms", "candidate", "correct", "n", "fit_s", "cv_accuracy")
COMPUTE_COLUMNS = ("candidate", "decides_at_ms", "p99_ms", "p99_worst_ms", "median_ms",
                   "runs_on", "predictions")


def decide_at(decision_ms, estimator, *, prefix=False, span_ms=SPAN_MS,
              window_length=WINDOW_LENGTH, random_state=None) -> ContactClassifier:
    """The contact classifier that decides exactly ``decision_ms`` after the onset.

    Parameters
    ----------
    decision_ms : float
        The budget: the last sample read is ``decision_ms`` after the onset.
    estimator : classifier
        The window classifier (a network,
        :class:`~skcontact.classifiers.convolution_based.MultiRocketClassifier`,
        :class:`~skcontact.classifiers.convolution_based.HydraClassifier`, …). With
        ``predict_proba`` the vote is soft, without it hard.
    prefix : bool, default=False
        One window from the segment's first sample to ``decision_ms`` (the pre-onset
        samples included) instead of sliding windows.
    span_ms : float, default=40
        Sliding windows: their ends lie in ``[decision_ms - span_ms, decision_ms]``, one
        per sample (Δstep 1), the first at least 5 ms after the onset.
    window_length : int, default=40
        Sliding windows' length in samples.
    random_state : int or None
        The classifier's ``random_state``.

    Returns
    -------
    ContactClassifier

    Examples
    --------
    >>> from skcontact.classifiers.feature_based import SummaryFeatures
    >>> from sklearn.pipeline import make_pipeline
    >>> from sklearn.ensemble import RandomForestClassifier
    >>> forest = make_pipeline(SummaryFeatures(), RandomForestClassifier(random_state=0))
    >>> clf = decide_at(50, forest)
    >>> clf.component("windows").window_ends_ms().tolist()[-1], clf.decision_latency_ms()
    (50.0, 50.0)
    >>> decide_at(50, forest, prefix=True).component("windows").length is None
    True
    """
    if prefix:
        windows = ContactWindows(mode="fixed", offset_ms=decision_ms, length=None)
    else:
        windows = ContactWindows(offset_ms=max(5, decision_ms - span_ms),
                                 horizon_ms=decision_ms, step=1, length=window_length)
    kind = "soft" if hasattr(estimator, "predict_proba") else "hard"
    vote = MajorityVote(kind=kind, n_predictions=windows.n_windows(), stride=1)
    return ContactClassifier(windows=windows, estimator=estimator, vote=vote,
                             random_state=random_state)


def fast_classifier(name: str, *, random_state=None, graded=False):
    """A fast window classifier by name, with its defaults: one of
    :data:`skcontact.choices.FAST_CLASSIFIERS` (the ``"fast"`` role of
    :mod:`skcontact.registry`: ``"MiniRocket"`` and ``"MultiRocket"`` need sktime,
    ``"Hydra"`` does not), any case.

    ``graded=True`` gives its head graded probabilities
    (:meth:`~skcontact.classifiers.convolution_based.FeatureHeadClassifier.graded`: a
    temperature softmax of the ridge's decision values, the same decisions).

    Examples
    --------
    >>> type(fast_classifier("Hydra", random_state=0)).__name__
    'HydraClassifier'
    >>> hasattr(fast_classifier("Hydra", graded=True), "predict_proba")
    True
    """
    try:
        found = registry.spec(name, role="fast")
    except ValueError:
        raise ValueError(f"name must be one of {FAST_CLASSIFIERS}, got {name!r}") from None
    estimator = found.make(random_state=random_state)
    return estimator.graded() if graded else estimator


def with_option(classifier, option: str, *, random_state=None, n_members=ENSEMBLE_MEMBERS):
    """``classifier`` with one training option of :data:`skcontact.choices.TRAINING_OPTIONS`.

    ``"channel scaling"``: ``make_pipeline(ChannelScaler(), classifier)`` (fit it with
    ``contactclassifier__groups=``); ``"augmented"``: an
    :class:`~skcontact.training.AugmentedClassifier` with :data:`AUGMENTATION`;
    ``"seed ensemble"``: a :class:`~skcontact.training.SeedEnsemble` of ``n_members``.

    Examples
    --------
    >>> from sklearn.dummy import DummyClassifier
    >>> type(with_option(decide_at(50, DummyClassifier()), "seed ensemble")).__name__
    'SeedEnsemble'
    """
    if option == "channel scaling":
        return make_pipeline(ChannelScaler(), classifier)
    if option == "augmented":
        return AugmentedClassifier(classifier, random_state=random_state, **AUGMENTATION)
    if option == "seed ensemble":
        return SeedEnsemble(classifier, n_members=n_members, random_state=random_state)
    raise ValueError(f"option must be one of {TRAINING_OPTIONS}, got {option!r}")


def _networks() -> tuple[str, ...]:
    """The paper's networks as tables spell them (``"ConvTran"``)."""
    return tuple(registry.spec(name).display for name in registry.names("paper"))


@dataclass(frozen=True)
class Recommendation:
    """One row: what to fit for a budget.

    ``window_classifier`` is a name of :data:`skcontact.choices.FAST_CLASSIFIERS` or a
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
        if not isinstance(candidate, str):
            raise ValueError(f"a candidate must be a name such as 'Hydra prefix', got "
                             f"{candidate!r}")
        base, _, option = candidate.partition(OPTION_SEP)
        name = base.removesuffix(PREFIX)
        known = (*FAST_CLASSIFIERS, *_networks())
        if name not in known:
            raise ValueError(f"candidate {candidate!r}: the classifier must be one of "
                             f"{known}, got {name!r}")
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
        how = "the whole prefix" if self.prefix else f"sliding {WINDOW_LENGTH}-sample windows"
        option = f", {self.option}" if self.option else ""
        return f"{self.window_classifier} on {how}{option}, deciding at {self.decides_at_ms:g} ms"

    def build(self, *, random_state=None, graded=False, n_members=None, network_params=None):
        """The unfitted classifier of the row: :func:`decide_at` with its window
        classifier (:func:`fast_classifier`, ``graded`` passed on; a network built by
        :func:`skcontact.registry.make` with the dict ``network_params`` set on it —
        ``max_epochs``, ``patience``…; the fast classifiers have no such parameters and
        leave it), wrapped in its option (:func:`with_option`, ``n_members`` for a seed
        ensemble: default :data:`ENSEMBLE_MEMBERS`).

        Examples
        --------
        >>> clf = Recommendation(100, "Hydra", True, None).build(random_state=0)
        >>> type(clf.component("estimator")).__name__, clf.decision_latency_ms()
        ('HydraClassifier', 100.0)
        >>> net = Recommendation(150, "GRU", False, None).build(network_params={"max_epochs": 2})
        >>> net.component("estimator").max_epochs
        2
        """
        if self.window_classifier in FAST_CLASSIFIERS:
            estimator = fast_classifier(self.window_classifier, random_state=random_state,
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


def check_aim(aim) -> str:
    """``aim`` if it is one of :data:`AIMS`, else ValueError.

    Examples
    --------
    >>> check_aim("accuracy")
    'accuracy'
    """
    if aim not in AIMS:
        raise ValueError(f"aim must be one of {AIMS}, got {aim!r}")
    return aim


@dataclass(eq=False)
class Recommendations:
    """The rows per budget and aim, and what they were chosen from
    (:func:`skcontact.presets.choose_recommendations`).

    Attributes
    ----------
    rows : dict
        Aim (:data:`AIMS`) -> {budget (ms) -> :class:`Recommendation`}. ``"deployable"``
        has no entry for a budget where every pick was over the compute cap.
    cv : pandas.DataFrame
        The cross-validation (:func:`skcontact.presets.cross_validate_candidates`).
    compute : pandas.DataFrame
        Every pick's compute (:func:`skcontact.presets.measure_compute`; one row per
        candidate and decision time, :data:`COMPUTE_COLUMNS`).
    struck_out : dict
        Budget (ms) -> tuple of ``(candidate, decides_at_ms, p99_ms)`` struck out of the
        deployable row for being over the cap.
    settings : dict
        How it was chosen: budgets, candidates, cap, folds, seed, the data's size, times,
        and (``"human_recall"``) how the human-recall rows were chosen.

    Examples
    --------
    >>> builtin = builtin_recommendations()
    >>> builtin.row(120).describe()
    'Hydra on the whole prefix, deciding at 100 ms'
    >>> builtin.row(50, aim="accuracy").candidate
    'MultiRocket prefix + augmented'
    >>> builtin.row(30, aim="human_recall").candidate
    'Hydra prefix + seed ensemble'
    >>> builtin.compute_ms("Hydra prefix", 100) <= COMPUTE_CAP_MS
    True
    """

    rows: dict
    cv: object
    compute: object
    struck_out: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.rows, dict) or set(self.rows) != set(AIMS):
            found = sorted(self.rows) if isinstance(self.rows, dict) else self.rows
            raise ValueError(f"rows must map each aim of {AIMS} to its rows per budget, "
                             f"got {found!r}")

    def row(self, budget_ms, aim: str = "deployable") -> Recommendation:
        """The row for ``aim`` of the largest budget not above ``budget_ms``; ValueError
        below the first budget.

        Examples
        --------
        >>> builtin_recommendations().row(250).decides_at_ms
        150
        >>> builtin_recommendations().row(250, aim="accuracy").decides_at_ms
        200
        """
        rows = self.rows[check_aim(aim)]
        eligible = [budget for budget in rows if budget <= budget_ms]
        if not eligible and aim == "deployable" and any(
                b <= budget_ms for b in self.rows["accuracy"]):
            raise ValueError(
                f"no row within the compute cap ({self.settings.get('compute_cap_ms')} ms) "
                f"decides within budget_ms={budget_ms!r}: every pick was struck out; "
                "aim='accuracy' gives the most accurate one whatever its compute")
        if not eligible:
            raise ValueError(
                f"budget_ms must be at least {min(rows)} ms (the frontier's first "
                f"decision time), got {budget_ms!r}: build a classifier for an earlier "
                "decision with decide_at"
            )
        return rows[max(eligible)]

    def compute_ms(self, candidate: str, decides_at_ms) -> float | None:
        """The recorded per-decision p99 (ms) of a pick, None if it was not measured."""
        rows = self.compute[(self.compute.candidate == candidate)
                            & (self.compute.decides_at_ms == float(decides_at_ms))]
        return float(rows.p99_ms.iloc[0]) if len(rows) else None

    def same_choice(self, other: Recommendations) -> bool:
        """Whether ``other`` has the same rows for every aim and budget."""
        return self.rows == other.rows

    def table(self):
        """One row per budget and aim: ``budget_ms, aim, candidate, decides_at_ms,
        cv_accuracy, p99_ms, struck_out`` (a pandas DataFrame)."""
        rows = []
        for budget in sorted(self.rows["accuracy"]):
            for aim in AIMS:
                row = self.rows[aim].get(budget)
                if row is None:
                    continue
                struck = self.struck_out.get(budget, ()) if aim == "deployable" else ()
                rows.append({
                    "budget_ms": budget, "aim": aim, "candidate": row.candidate,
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
        document = {
            "format": FORMAT, "version": FORMAT_VERSION, "settings": self.settings,
            "rows": {aim: [{"budget_ms": b, **vars(r)} for b, r in sorted(self.rows[aim].items())]
                     for aim in AIMS},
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
        >>> builtin = builtin_recommendations()
        >>> back = Recommendations.from_json(builtin.to_json())
        >>> back.same_choice(builtin), len(back.cv) == len(builtin.cv)
        (True, True)
        >>> Recommendations.from_json('{"format": "other"}')  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: the JSON text is not a skcontact recommendations file: its "format" is ...
        """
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
        key = "rows"
        try:
            rows = {aim: {r.pop("budget_ms"): Recommendation(**r) for r in document[key][aim]}
                    for aim in AIMS}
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
        return cls(rows, cv, compute, {b: tuple(p) for b, p in struck.items()}, settings)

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


def builtin_recommendations() -> Recommendations:
    """The package's own recommendations, read from
    ``skcontact/presets/data/recommendations.json`` (a new object on every call).

    Its ``"deployable"`` and ``"accuracy"`` rows are
    :func:`~skcontact.presets.choose_recommendations` on the built-in training split (255
    contacts of 85 recordings) at its defaults, rebuilt by ``skcontact recommend
    --builtin --out FILE`` (then copied there in a source checkout). Its
    ``"human_recall"`` rows were chosen by ``benchmarks/bench_safety.py``
    (``benchmarks/results/safety.md``; ``settings["human_recall"]`` says how): at each
    budget's accuracy row's decision time, among that row, Hydra on the prefix and a
    five-seed ensemble of it, built with graded probabilities, the one with the fewest
    false alarms (object contacts called human) at an out-of-fold human recall of 0.95
    in 5-fold grouped cross-validation on the same split — the accuracy row itself but
    at 25 ms. ``skcontact recommend --builtin`` keeps them where the accuracy row is
    unchanged (``choose_recommendations(human_recall_from=...)``).

    Examples
    --------
    >>> builtin = builtin_recommendations()
    >>> builtin.settings["cv"], builtin.row(100).candidate
    (3, 'Hydra prefix')
    """
    return Recommendations.load(BUILTIN_PATH)


def recommended_classifier(budget_ms, aim: str = "deployable", *, random_state=None,
                           graded=None, recommendations=None):
    """The recommended classifier for a decision-time budget and aim, unfitted.

    The row ``recommendations.row(budget_ms, aim)`` (of :func:`builtin_recommendations`
    unless ``recommendations`` is given), built by :meth:`Recommendation.build`
    (:func:`decide_at`, :func:`fast_classifier` and :func:`with_option`). A plain
    :class:`~skcontact.ContactClassifier` where the row has no option; an
    :class:`~skcontact.training.AugmentedClassifier` or a
    :class:`~skcontact.training.SeedEnsemble` (five fits) otherwise; each saves, exports
    and streams (:mod:`skcontact.deployment`). Fit it with ``groups=`` (each contact's
    recording).

    Parameters
    ----------
    budget_ms : float
        How long after the onset the decision may come, at least 25 ms.
    aim : {"deployable", "accuracy", "human_recall"}, default="deployable"
        What the row optimises (:data:`AIMS`): the best cross-validated row within
        :data:`COMPUTE_CAP_MS` of compute per decision; the best whatever its compute;
        or the row to fit, freeze and calibrate for a
        :class:`~skcontact.safety.RecallGuarantee` (the fewest false alarms at a
        guaranteed human recall), always graded.
    random_state : int or None
    graded : bool or None, default=None
        Graded probabilities (:func:`fast_classifier`): the vote is then soft (the
        mean of the window probabilities; for a prefix row, its one window's), and a
        threshold on them can move — what :class:`skcontact.safety.RecallGuarantee`
        calibrates. The plain rows' probabilities are one-hot. None: graded for
        ``aim="human_recall"`` only.
    recommendations : Recommendations or None, default=None
        Your own choice (:func:`~skcontact.presets.choose_recommendations`, or
        ``Recommendations.load(path)`` of a file ``skcontact recommend`` wrote); None:
        the package's, :func:`builtin_recommendations`.

    Examples
    --------
    >>> clf = recommended_classifier(120, random_state=0)   # the 100 ms row
    >>> type(clf.component("estimator")).__name__, clf.decision_latency_ms()
    ('HydraClassifier', 100.0)
    >>> type(recommended_classifier(25)).__name__, type(recommended_classifier(75)).__name__
    ('AugmentedClassifier', 'AugmentedClassifier')
    >>> type(recommended_classifier(75, "accuracy")).__name__     # 5 fits, ~3 ms/decision
    'SeedEnsemble'
    >>> recommended_classifier(100, graded=True).component("vote").kind
    'soft'
    >>> recommended_classifier(100, "human_recall").component("vote").kind
    'soft'
    """
    check_aim(aim)
    if graded is None:
        graded = aim == "human_recall"
    elif not isinstance(graded, bool):
        raise ValueError(f"graded must be True, False or None, got {graded!r}")
    elif aim == "human_recall" and not graded:
        raise ValueError("aim='human_recall' builds graded probabilities (a recall guarantee "
                         "calibrates a threshold on them): graded=False does not apply")
    table = builtin_recommendations() if recommendations is None else recommendations
    return table.row(budget_ms, aim).build(random_state=random_state, graded=graded)
