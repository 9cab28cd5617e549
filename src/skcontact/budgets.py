"""Contact classifiers that decide at a given time after the onset (a decision-time budget).

The paper's pipeline votes over windows for 225 ms. A controller that must know sooner
sets a budget ``d`` ms: :func:`decide_at` builds the :class:`~skcontact.ContactClassifier`
that reads nothing after ``onset + d`` and decides exactly then, either from one window
holding the whole prefix of the segment up to ``d`` (``prefix=True``) or by a vote over
every ``window_length``-sample window that ends in the last ``span_ms`` before ``d``.
"""

from __future__ import annotations

from .classifier import ContactClassifier
from .voting import MajorityVote
from .windows import ContactWindows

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
        The window classifier (a network, :class:`~skcontact.baselines.MultiRocketClassifier`,
        :class:`~skcontact.hydra.HydraClassifier`, …). With ``predict_proba`` the vote is
        soft, without it hard.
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
    >>> from skcontact.baselines import SummaryFeatures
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
