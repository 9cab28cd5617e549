"""Majority voting over the predictions of one contact's consecutive windows.

Besides the paper's full vote over ``n_predictions`` windows, :class:`MajorityVote` has
three optional *early-decision* rules; :meth:`MajorityVote.decide_sequential` applies them
to predictions in time order and says how many predictions each decision used, the same way
offline (:meth:`~skcontact.ContactClassifier.predict`) and online
(:class:`~skcontact.deployment.StreamingClassifier`).
"""

from __future__ import annotations

import numbers
from numbers import Integral, Real
from typing import ClassVar, NamedTuple

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.utils._param_validation import Interval, StrOptions

from .utils import check_series

# The exact early stop of a soft vote stops only when the leader's lead over every other
# class exceeds the remaining predictions by this much, so that rounding in the running
# sums can never change the outcome.
_SOFT_SLACK = 1e-9

#: The numbers of predictions N_p the paper's voting table compares (its Table of hard /
#: soft voting): the default of :func:`skcontact.evaluation.voting_table`.
PAPER_N_PREDICTIONS = (8, 10, 12, 15)


class Rules(NamedTuple):
    """Validated early-decision rules of a vote (:meth:`MajorityVote.check_rules`)."""

    early_stop: bool
    confidence: float | None
    priority: int | None  # class index
    priority_threshold: float
    min_predictions: int

    @property
    def active(self) -> bool:
        """Whether any rule can decide before the full vote."""
        return self.early_stop or self.confidence is not None or self.priority is not None


class MajorityVote(BaseEstimator):
    """Aggregate ``n_predictions`` window predictions of a contact into one decision.

    The paper predicts every ``stride``-th sample (3 samples = 15 ms at 200 Hz) after the
    first window and votes over the first ``n_predictions`` (N_p) predictions:

    * ``kind="hard"``: each window votes for its most probable class; the result is the
      fraction of votes per class, and the decision the class with most votes (the mode).
    * ``kind="soft"``: the mean of the windows' class probabilities; the decision is its
      argmax.

    **Ties** (two classes with the same number of votes, or exactly the same mean
    probability) go to the class that comes first in ``classes_`` order (the lowest class
    index, as in the paper); with the default sorted labels this is alphabetical order.
    The same rule picks a window's vote when its own probabilities tie. Decisions are
    therefore always ``argmax`` of :meth:`aggregate`, first maximum winning.

    **Early decisions.** A decision can come before all N_p predictions are in. After each
    prediction n = 1, 2, …, N_p, in this order (the first rule that fires decides):

    1. *priority* (``priority_class``): once ``n >= min_predictions``, decide
       ``priority_class`` as soon as its running posterior — the mean probability over the
       n predictions so far — reaches ``priority_threshold``. Meant for the costly miss
       ("human first"): a threshold below ``confidence`` decides ``human`` earlier and
       more often.
    2. *confidence* (``confidence``): once ``n >= min_predictions``, decide the class with
       the highest running posterior as soon as that posterior reaches ``confidence``.
       Approximate: it may disagree with the full vote; the threshold trades accuracy
       against latency.
    3. *exact early stop* (``early_stop=True``): stop as soon as the full vote's winner is
       settled — the leader keeps the lead (under the tie rule) even if all remaining
       ``N_p - n`` predictions go to any single rival. Hard votes count votes; soft votes
       bound each remaining window's shift of a rival's lead by 1 (and stop only with
       1e-9 to spare, so rounding cannot matter). Used alone it gives *exactly* the full
       vote's decisions, earlier; combined with rules 1–2 it stops once the full vote is
       settled (rules 1–2 had their chance on every earlier prediction).
    4. otherwise the full vote after N_p predictions.

    With all rules off (the default) decisions are the full vote's.
    :meth:`aggregate` (and ``ContactClassifier.predict_proba``) always reports the full
    vote's scores.

    Parameters
    ----------
    kind : {"hard", "soft"}, default="hard"
        Voting rule.
    n_predictions : int, default=15
        N_p, the number of window predictions aggregated per contact.
    stride : int, default=3
        Samples between consecutive predictions (3 = 15 ms at 200 Hz).
    early_stop : bool, default=False
        Exact early stop (rule 3).
    confidence : float in (0, 1] or None, default=None
        Posterior threshold of the confidence early exit (rule 2); None turns it off.
    priority_class : label or None, default=None
        Class decided early by rule 1, e.g. ``"human"``: a label of the classifier's
        ``classes_`` (a class index when no labels are known); None turns the rule off.
    priority_threshold : float in (0, 1], default=0.5
        Posterior the priority class must reach (rule 1).
    min_predictions : int, default=1
        Predictions needed before rules 1 and 2 may fire (guards against a confident
        first window that still holds mostly pre-contact samples); at most
        ``n_predictions``.

    Examples
    --------
    >>> import numpy as np
    >>> proba = np.array([[[0.6, 0.4], [0.2, 0.8], [0.9, 0.1]]])  # 1 contact, 3 windows
    >>> MajorityVote(kind="hard", n_predictions=3).aggregate(proba).round(3).tolist()
    [[0.667, 0.333]]
    >>> MajorityVote(kind="soft", n_predictions=3).aggregate(proba).round(3).tolist()
    [[0.567, 0.433]]

    Early decisions: three votes out of five already settle a hard vote.

    >>> proba = np.array([[[0.9, 0.1]] * 5])
    >>> decisions, n_used = MajorityVote(n_predictions=5, early_stop=True).decide_sequential(
    ...     proba)
    >>> decisions.tolist(), n_used.tolist()
    ([0], [3])
    >>> vote = MajorityVote(n_predictions=5, confidence=0.85)
    >>> vote.decide_sequential(proba)[1].tolist()
    [1]
    """

    _parameter_constraints: ClassVar[dict] = {
        "kind": [StrOptions({"hard", "soft"})],
        "n_predictions": [Interval(Integral, 1, None, closed="left")],
        "stride": [Interval(Integral, 1, None, closed="left")],
        "early_stop": ["boolean"],
        "confidence": [Interval(Real, 0, 1, closed="right"), None],
        "priority_class": "no_validation",  # a label: checked against the classes in fit
        "priority_threshold": [Interval(Real, 0, 1, closed="right")],
        "min_predictions": [Interval(Integral, 1, None, closed="left")],
    }

    def __init__(
        self,
        kind="hard",
        n_predictions=15,
        stride=3,
        early_stop=False,
        confidence=None,
        priority_class=None,
        priority_threshold=0.5,
        min_predictions=1,
    ):
        self.kind = kind
        self.n_predictions = n_predictions
        self.stride = stride
        self.early_stop = early_stop
        self.confidence = confidence
        self.priority_class = priority_class
        self.priority_threshold = priority_threshold
        self.min_predictions = min_predictions

    def check_params(self) -> tuple[str, int, int]:
        """Validate every parameter and return ``(kind, n_predictions, stride)``."""
        self._validate_params()
        if self.min_predictions > self.n_predictions:
            raise ValueError(
                f"min_predictions={self.min_predictions} must be <= "
                f"n_predictions={self.n_predictions}"
            )
        return self.kind, int(self.n_predictions), int(self.stride)

    def check_rules(self, n_classes: int, classes=None) -> Rules:
        """Validate the parameters; ``priority_class`` becomes a class index.

        Parameters
        ----------
        n_classes : int
            Number of classes of the probabilities to vote on.
        classes : array-like of shape (n_classes,) or None
            Class labels in column order; ``priority_class`` must be one of them. Without
            labels it must be a class index in ``[0, n_classes)``.

        Returns
        -------
        Rules
            ``(early_stop, confidence, priority, priority_threshold, min_predictions)``.
        """
        self.check_params()
        return Rules(
            bool(self.early_stop),
            None if self.confidence is None else float(self.confidence),
            self._priority_index(n_classes, classes),
            float(self.priority_threshold),
            int(self.min_predictions),
        )

    def sequential(self, n_contacts: int, n_votes: int, n_classes: int, classes=None):
        """A :class:`SequentialVote` of this rule, fed one prediction at a time.

        What :meth:`decide_sequential` runs offline and what
        :class:`~skcontact.deployment.StreamingClassifier` runs online, so that both apply
        the same arithmetic.

        Examples
        --------
        >>> import numpy as np
        >>> state = MajorityVote(n_predictions=3, early_stop=True).sequential(1, 3, 2)
        >>> state.add(np.array([[0.9, 0.1]])); state.done
        False
        >>> state.add(np.array([[0.8, 0.2]])); state.done, state.decision.tolist()
        (True, [0])
        """
        rules = self.check_rules(n_classes, classes)
        return SequentialVote(self, rules, n_contacts, n_votes, n_classes)

    def _priority_index(self, n_classes: int, classes) -> int | None:
        label = self.priority_class
        if label is None:
            return None
        if classes is not None:
            matches = np.flatnonzero(np.asarray(classes, dtype=object) == label)
            if matches.size != 1:
                raise ValueError(
                    f"priority_class={label!r} is not one of the classes "
                    f"{np.asarray(classes).tolist()}"
                )
            return int(matches[0])
        if (
            isinstance(label, bool)
            or not isinstance(label, numbers.Integral)
            or not 0 <= label < n_classes
        ):
            raise ValueError(
                f"priority_class={label!r} must be a class index in [0, {n_classes}) when "
                "no class labels are given"
            )
        return int(label)

    def fit(self, X=None, y=None):
        """Check the parameters (and ``X``, if given); voting learns nothing.

        Parameters
        ----------
        X : array-like of shape (n_contacts, n_votes, n_classes), optional
            Window probabilities as :meth:`aggregate` takes them (2-D input
            ``(n_contacts, n_classes)``: one vote per contact); only checked.
        y : ignored

        Returns
        -------
        self

        Raises
        ------
        ValueError
            If a parameter is invalid, or ``X`` is given and is not a finite, non-empty
            2-D or 3-D array of numbers.
        TypeError
            If ``X`` holds non-numbers or is sparse.
        """
        self.check_params()
        if X is not None:
            proba, n_features, univariate = check_series(X, name="X")
            # the number of classes: the last axis (axis 1 of 2-D input)
            self.n_features_in_ = int(n_features if univariate else proba.shape[2])
        return self

    def _check_proba(self, proba) -> np.ndarray:
        shape = () if proba is None or isinstance(proba, (str, bytes)) else np.shape(proba)
        if len(shape) != 3 or shape[1] < 1 or shape[2] < 1:
            raise ValueError(
                "proba must have shape (n_contacts, n_votes >= 1, n_classes >= 1), got "
                f"{shape}"
            )
        # numbers only, finite, at least one contact (TypeError / ValueError naming proba)
        return check_series(proba, name="proba", dtype=(np.float64,))[0]

    def aggregate(self, proba) -> np.ndarray:
        """Voted class scores per contact.

        Parameters
        ----------
        proba : array-like of shape (n_contacts, n_votes, n_classes)
            Window class probabilities in time order (any ``n_votes >= 1``; a
            :class:`ContactClassifier` passes exactly ``n_predictions``).

        Returns
        -------
        ndarray of shape (n_contacts, n_classes)
            Vote fractions (hard) or mean probabilities (soft); rows sum to 1 when the
            window probabilities do.

        Raises
        ------
        ValueError
            If a parameter is invalid, or ``proba`` is not a 3-D array with at least one
            contact, vote and class, or holds NaN or inf.
        TypeError
            If ``proba`` holds non-numbers.
        """
        kind, _, _ = self.check_params()
        return _aggregate(kind, self._check_proba(proba))

    def decide(self, proba) -> np.ndarray:
        """Index of the winning class per contact (ties: lowest index). See :meth:`aggregate`."""
        return self.aggregate(proba).argmax(axis=1)

    def decide_sequential(self, proba, classes=None) -> tuple[np.ndarray, np.ndarray]:
        """Decisions with the early-decision rules, and the predictions each one used.

        The predictions are read in time order; each contact's decision is the first rule
        that fires (see the class docstring). With all rules off this is :meth:`decide`
        with every prediction used.

        Parameters
        ----------
        proba : array-like of shape (n_contacts, n_votes, n_classes)
            Window class probabilities in time order; ``n_votes`` predictions make a full
            vote (a :class:`ContactClassifier` passes ``n_predictions``).
        classes : array-like of shape (n_classes,) or None
            Class labels in column order, to find ``priority_class``.

        Returns
        -------
        decisions : ndarray of int of shape (n_contacts,)
            Index of the decided class.
        n_used : ndarray of int of shape (n_contacts,)
            Predictions read before deciding (``n_votes`` for the full vote).

        Examples
        --------
        >>> import numpy as np
        >>> proba = np.array([[[0.3, 0.7], [0.8, 0.2], [0.8, 0.2], [0.8, 0.2]]])
        >>> vote = MajorityVote(n_predictions=4, priority_class=1, priority_threshold=0.6)
        >>> vote.decide_sequential(proba)           # class 1 at once: 0.7 >= 0.6
        (array([1]), array([1]))
        >>> MajorityVote(n_predictions=4).decide_sequential(proba)   # the full vote
        (array([0]), array([4]))
        """
        proba = self._check_proba(proba)
        n_contacts, n_votes, n_classes = proba.shape
        state = self.sequential(n_contacts, n_votes, n_classes, classes)
        if not state.rules.active:
            return self.decide(proba), np.full(n_contacts, n_votes)
        for k in range(n_votes):
            state.add(proba[:, k])
            if state.done:
                break
        return state.decision.copy(), state.n_used.copy()

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.requires_fit = False
        return tags


def _aggregate(kind: str, proba: np.ndarray) -> np.ndarray:
    """:meth:`MajorityVote.aggregate`'s arithmetic on checked probabilities (the
    sequential vote validated them once, at construction, and calls this per prediction)."""
    if kind == "soft":
        return proba.mean(axis=1)
    n_classes = proba.shape[2]
    votes = proba.argmax(axis=2)  # first maximum wins a window's own tie
    counts = np.stack([(votes == k).sum(axis=1) for k in range(n_classes)], axis=1)
    return counts / proba.shape[1]


class SequentialVote:
    """Running state of a vote over ``n_contacts`` contacts, fed one prediction at a time.

    Built by :meth:`MajorityVote.sequential`. One implementation serves the offline vote
    (all contacts at once, :meth:`MajorityVote.decide_sequential`) and the streaming
    classifier (one contact, one prediction at a time), so both apply the same arithmetic.
    Buffers are allocated once; :meth:`reset` starts over.

    Attributes
    ----------
    decision : ndarray of int, shape (n_contacts,)
        Decided class index per contact, -1 while undecided.
    n_used : ndarray of int, shape (n_contacts,)
        Predictions read when each contact was decided.
    n : int
        Predictions fed so far.
    rules : Rules
        The validated early-decision rules.
    """

    def __init__(self, vote: MajorityVote, rules: Rules, n_contacts, n_votes, n_classes):
        self.vote = vote
        self.kind = vote.check_params()[0]
        self.rules = rules
        self.n_votes = n_votes
        self.proba = np.zeros((n_contacts, n_votes, n_classes))
        self.counts = np.zeros((n_contacts, n_classes), dtype=np.int64)
        self.sums = np.zeros((n_contacts, n_classes))
        self.decision = np.full(n_contacts, -1, dtype=np.int64)
        self.n_used = np.zeros(n_contacts, dtype=np.int64)
        self._rows = np.arange(n_contacts)
        self._class_index = np.arange(n_classes)[np.newaxis, :]
        self.n = 0

    def reset(self) -> None:
        """Forget every prediction: a new contact (or batch of contacts) starts."""
        self.counts.fill(0)
        self.sums.fill(0.0)
        self.decision.fill(-1)
        self.n_used.fill(0)
        self.n = 0

    @property
    def done(self) -> bool:
        """Whether every contact is decided."""
        return bool(self.decision.min() >= 0)

    def add(self, proba) -> None:
        """Take the next prediction ``proba`` (n_contacts, n_classes) of every contact."""
        k = self.n
        self.proba[:, k] = proba
        self.counts[self._rows, self.proba[:, k].argmax(axis=1)] += 1
        self.sums += self.proba[:, k]
        self.n = n = k + 1
        undecided = self.decision < 0
        choice = self._early_choice(n)
        if n == self.n_votes:
            full = _aggregate(self.kind, self.proba).argmax(axis=1)
            choice = np.where(choice >= 0, choice, full)
        new = undecided & (choice >= 0)
        self.decision[new] = choice[new]
        self.n_used[new] = n

    def scores(self, contact: int = 0) -> np.ndarray:
        """Vote scores (:meth:`MajorityVote.aggregate`) over the predictions used."""
        used = int(self.n_used[contact]) if self.decision[contact] >= 0 else self.n
        return _aggregate(self.kind, self.proba[contact : contact + 1, :used])[0]

    def _early_choice(self, n: int) -> np.ndarray:
        """Class chosen by rules 1-3 after ``n`` predictions, -1 where none fires."""
        rules = self.rules
        choice = np.full(len(self._rows), -1, dtype=np.int64)
        if n >= rules.min_predictions and (
            rules.priority is not None or rules.confidence is not None
        ):
            posterior = self.sums / n
            if rules.priority is not None:
                hit = posterior[:, rules.priority] >= rules.priority_threshold
                choice[hit] = rules.priority
            if rules.confidence is not None:
                hit = (choice < 0) & (posterior.max(axis=1) >= rules.confidence)
                choice[hit] = posterior.argmax(axis=1)[hit]
        remaining = self.n_votes - n
        if rules.early_stop and remaining > 0:
            settled, leader = self._settled(remaining)
            hit = (choice < 0) & settled
            choice[hit] = leader[hit]
        return choice

    def _settled(self, remaining: int) -> tuple[np.ndarray, np.ndarray]:
        """Whether the full vote's winner is already certain, and the current leader."""
        if self.kind == "hard":
            leader = self.counts.argmax(axis=1)  # first maximum: the tie rule
            lead = self.counts[self._rows, leader][:, np.newaxis] - self.counts
            # a rival j taking every remaining vote still loses: by a vote if it comes
            # before the leader (ties go to the lower index), by a tie if it comes after
            need = remaining + (self._class_index < leader[:, np.newaxis])
            ahead = lead >= need
        else:
            leader = self.sums.argmax(axis=1)
            lead = self.sums[self._rows, leader][:, np.newaxis] - self.sums
            ahead = lead > remaining + _SOFT_SLACK
        is_leader = self._class_index == leader[:, np.newaxis]
        return (ahead | is_leader).all(axis=1), leader
