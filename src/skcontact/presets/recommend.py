"""Contact classifiers that decide at a given time after the onset (a decision-time budget).

The paper's pipeline votes over windows for 225 ms. A controller that must know sooner
sets a budget ``d`` ms: :func:`decide_at` builds the :class:`~skcontact.ContactClassifier`
that reads nothing after ``onset + d`` and decides exactly then, either from one window
holding the whole prefix of the segment up to ``d`` (``prefix=True``) or by a vote over
every ``window_length``-sample window that ends in the last ``span_ms`` before ``d``.
:func:`with_option` adds a training option; :func:`recommended_classifier` returns what
the accuracy–latency frontier recommends for a budget: :data:`RECOMMENDED`, within
:data:`COMPUTE_CAP_MS` of compute per decision in the real-time loop, or
:data:`UNCAPPED`, the most accurate whatever its compute — both chosen by
:func:`choose_recommendations` on the built-in training split
(:data:`RECOMMENDATIONS`). Call it on your own contacts (or run
``skcontact recommend --data FILE --out FILE``) and pass the result to
:func:`recommended_classifier` as ``recommendations=``
(:mod:`skcontact.presets` holds the choice and its file format).
"""

from __future__ import annotations

from .. import registry
from ..choices import TRAINING_OPTIONS, WINDOW_CLASSIFIERS
from ..contact import ContactClassifier
from ..voting import MajorityVote
from ..windows import ContactWindows
from .choose import (
    COMPUTE_CAP_MS,
    Recommendation,
    Recommendations,
    builtin_recommendations,
    choose_recommendations,
    default_candidates,
)

__all__ = [
    "AUGMENTATION", "COMPUTE_CAP_MS", "ENSEMBLE_MEMBERS", "FOR_HUMAN_RECALL", "RECOMMENDATIONS",
    "RECOMMENDED", "SPAN_MS", "UNCAPPED", "WINDOW_LENGTH", "Recommendation", "Recommendations",
    "choose_recommendations", "decide_at", "default_candidates", "guarantee_row",
    "recommendation", "recommended_classifier", "window_classifier", "with_option",
]

#: Window ends of a sliding decide-at-d pipeline lie within this span before d (ms).
SPAN_MS = 40
#: Length of the sliding windows of a decide-at-d pipeline (samples; the paper's).
WINDOW_LENGTH = 40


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


#: The augmentation of ``with_option(..., "augmented")``.
AUGMENTATION = {"n_copies": 2, "noise": 0.05, "amplitude": 0.1, "shift": 2}
#: Members of ``with_option(..., "seed ensemble")``.
ENSEMBLE_MEMBERS = 5


def window_classifier(name: str, *, random_state=None, graded=False):
    """A window classifier by name, with its defaults: ``"MiniRocket"``,
    ``"MultiRocket"`` (:mod:`skcontact.classifiers.convolution_based`, need sktime) or
    ``"Hydra"`` (:class:`~skcontact.classifiers.convolution_based.HydraClassifier`); any
    case, through the ``"budget"`` role of :mod:`skcontact.registry`.

    ``graded=True`` gives its head graded probabilities
    (:meth:`~skcontact.classifiers.convolution_based.FeatureHeadClassifier.graded`: a
    temperature softmax of the ridge's decision values, the same decisions).

    Examples
    --------
    >>> type(window_classifier("Hydra", random_state=0)).__name__
    'HydraClassifier'
    >>> hasattr(window_classifier("Hydra", graded=True), "predict_proba")
    True
    """
    try:
        found = registry.spec(name, role="budget")
    except ValueError:
        raise ValueError(f"name must be one of {WINDOW_CLASSIFIERS}, got {name!r}") from None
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
        from sklearn.pipeline import make_pipeline

        from ..training import ChannelScaler

        return make_pipeline(ChannelScaler(), classifier)
    if option == "augmented":
        from ..training import AugmentedClassifier

        return AugmentedClassifier(classifier, random_state=random_state, **AUGMENTATION)
    if option == "seed ensemble":
        from ..training import SeedEnsemble

        return SeedEnsemble(classifier, n_members=n_members, random_state=random_state)
    raise ValueError(f"option must be one of {TRAINING_OPTIONS}, got {option!r}")


#: The package's own recommendations: :func:`choose_recommendations` on the built-in
#: training split (255 contacts of 85 recordings) at its defaults, stored in
#: ``skcontact/presets/data/recommendations.json`` with the cross-validation table and every
#: measured compute (:func:`~skcontact.presets.builtin_recommendations`).
RECOMMENDATIONS = builtin_recommendations()
#: The configuration per decision-time budget (ms) when compute does not count: the best
#: cross-validated pick of :data:`RECOMMENDATIONS` (``RECOMMENDATIONS.uncapped``).
UNCAPPED = RECOMMENDATIONS.uncapped
#: The configuration per decision-time budget (ms): the best cross-validated pick whose
#: streamed per-decision compute stays within :data:`COMPUTE_CAP_MS`
#: (``RECOMMENDATIONS.capped``; what was struck out is in
#: ``RECOMMENDATIONS.struck_out``).
RECOMMENDED = RECOMMENDATIONS.capped


def recommendation(budget_ms, *, capped: bool = True, recommendations=None) -> Recommendation:
    """The row of :data:`RECOMMENDED` (``capped=False``: :data:`UNCAPPED`) for a budget:
    that of the largest budget not above ``budget_ms``; of ``recommendations`` (a
    :class:`~skcontact.presets.Recommendations`) when given.

    Examples
    --------
    >>> recommendation(120).describe()
    'Hydra on the whole prefix, deciding at 100 ms'
    >>> recommendation(50).describe()
    'Hydra on the whole prefix, deciding at 50 ms'
    >>> recommendation(50, capped=False).describe()
    'MultiRocket on the whole prefix, augmented, deciding at 50 ms'
    """
    chosen = RECOMMENDATIONS if recommendations is None else recommendations
    return chosen.recommendation(budget_ms, capped=capped)


#: What to guarantee human recall on, per decision time (ms) of :data:`UNCAPPED`, built
#: with graded probabilities: among the row itself, Hydra on the prefix and a five-seed
#: ensemble of it, the one with the fewest false alarms (object contacts called human)
#: at an out-of-fold human recall of 0.95 in 5-fold grouped cross-validation on the
#: built-in training split — a choice of its own, by ``benchmarks/bench_safety.py``
#: (``benchmarks/results/safety.md``), not by :func:`choose_recommendations`. It is the
#: row itself except at 25 ms. Chosen for false alarms, not compute.
FOR_HUMAN_RECALL = {
    **{d: UNCAPPED[d] for d in (50, 75, 100, 150, 200)},
    25: Recommendation(25, "Hydra", True, "seed ensemble"),
}


def guarantee_row(budget_ms, *, recommendations=None) -> Recommendation:
    """The row ``recommended_classifier(budget_ms, human_recall=...)`` builds: of
    :data:`FOR_HUMAN_RECALL` at :data:`UNCAPPED`'s decision time for the budget; with
    ``recommendations`` given, their uncapped row (no false-alarm choice was made on
    them).

    Examples
    --------
    >>> guarantee_row(30).describe()
    'Hydra on the whole prefix, seed ensemble, deciding at 25 ms'
    >>> guarantee_row(30, recommendations=RECOMMENDATIONS).describe()
    'MultiRocket on the whole prefix, augmented, deciding at 25 ms'
    """
    if recommendations is not None:
        return recommendations.recommendation(budget_ms, capped=False)
    return FOR_HUMAN_RECALL[recommendation(budget_ms, capped=False).decides_at_ms]


def recommended_classifier(budget_ms, *, random_state=None, graded=False,
                           human_recall=None, capped=True, recommendations=None):
    """The recommended classifier for a decision-time budget, unfitted.

    The row :func:`recommendation` gives (of :data:`RECOMMENDED`, within the compute cap;
    ``capped=False``: of :data:`UNCAPPED`; of ``recommendations`` when given), built by
    :meth:`~skcontact.presets.Recommendation.build` (:func:`decide_at`,
    :func:`window_classifier` and :func:`with_option`). A plain
    :class:`~skcontact.ContactClassifier` where the row has no option; an
    :class:`~skcontact.training.AugmentedClassifier` or a
    :class:`~skcontact.training.SeedEnsemble` (five fits) otherwise; each saves, exports
    and streams (:mod:`skcontact.deployment`). Fit it with ``groups=`` (each contact's
    recording).

    Parameters
    ----------
    budget_ms : float
        How long after the onset the decision may come, at least 25 ms.
    random_state : int or None
    graded : bool, default=False
        Graded probabilities (:func:`window_classifier`): the vote is then soft (the
        mean of the window probabilities; for a prefix row, its one window's), and a
        threshold on them can move — what :class:`skcontact.safety.RecallGuarantee`
        calibrates. The plain rows' probabilities are one-hot.
    human_recall : float or None, default=None
        The human recall a :class:`~skcontact.safety.RecallGuarantee` will guarantee:
        the classifier to fit, freeze and calibrate for it, the row of
        :func:`guarantee_row`, graded (``capped`` does not apply).
    capped : bool, default=True
        The row within :data:`COMPUTE_CAP_MS` per decision (:data:`RECOMMENDED`), or the
        most accurate one whatever its compute (:data:`UNCAPPED`).
    recommendations : Recommendations or None, default=None
        Your own choice (:func:`choose_recommendations`, or
        ``Recommendations.load(path)`` of a file ``skcontact recommend`` wrote); None:
        the package's, :data:`RECOMMENDATIONS`.

    Examples
    --------
    >>> clf = recommended_classifier(120, random_state=0)   # the 100 ms row
    >>> type(clf.component("estimator")).__name__, clf.decision_latency_ms()
    ('HydraClassifier', 100.0)
    >>> type(recommended_classifier(25)).__name__, type(recommended_classifier(75)).__name__
    ('AugmentedClassifier', 'AugmentedClassifier')
    >>> type(recommended_classifier(75, capped=False)).__name__     # 5 fits, ~3 ms/decision
    'SeedEnsemble'
    >>> recommended_classifier(100, graded=True).component("vote").kind
    'soft'
    >>> hasattr(recommended_classifier(100, human_recall=0.95).predict_proba, "__call__")
    True
    """
    if human_recall is None:
        row = recommendation(budget_ms, capped=capped, recommendations=recommendations)
    else:
        if isinstance(human_recall, bool) or not isinstance(human_recall, (int, float)) or \
                not 0 < human_recall < 1:
            raise ValueError(f"human_recall must be a number strictly between 0 and 1 "
                             f"(or None), got {human_recall!r}")
        row, graded = guarantee_row(budget_ms, recommendations=recommendations), True
    return row.build(random_state=random_state, graded=graded)
