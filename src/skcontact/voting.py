"""Majority voting over the predictions of one contact's consecutive windows."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator

from ._validation import check_choice, check_int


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

    Parameters
    ----------
    kind : {"hard", "soft"}, default="hard"
        Voting rule.
    n_predictions : int, default=15
        N_p, the number of window predictions aggregated per contact.
    stride : int, default=3
        Samples between consecutive predictions (3 = 15 ms at 200 Hz).

    Examples
    --------
    >>> import numpy as np
    >>> proba = np.array([[[0.6, 0.4], [0.2, 0.8], [0.9, 0.1]]])  # 1 contact, 3 windows
    >>> MajorityVote(kind="hard", n_predictions=3).aggregate(proba).round(3).tolist()
    [[0.667, 0.333]]
    >>> MajorityVote(kind="soft", n_predictions=3).aggregate(proba).round(3).tolist()
    [[0.567, 0.433]]
    """

    def __init__(self, kind="hard", n_predictions=15, stride=3):
        self.kind = kind
        self.n_predictions = n_predictions
        self.stride = stride

    def check_params(self) -> tuple[str, int, int]:
        """Validate and return ``(kind, n_predictions, stride)``."""
        return (
            check_choice(self.kind, "kind", ("hard", "soft")),
            check_int(self.n_predictions, "n_predictions", minimum=1),
            check_int(self.stride, "stride", minimum=1),
        )

    def fit(self, X=None, y=None):
        """Check the parameters; voting learns nothing. Returns self."""
        self.check_params()
        return self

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
        """
        kind, _, _ = self.check_params()
        proba = np.asarray(proba, dtype=np.float64)
        if proba.ndim != 3 or proba.shape[1] < 1 or proba.shape[2] < 1:
            raise ValueError(
                "proba must have shape (n_contacts, n_votes >= 1, n_classes >= 1), got "
                f"{proba.shape}"
            )
        if not np.all(np.isfinite(proba)):
            raise ValueError("proba contains NaN or inf")
        if kind == "soft":
            return proba.mean(axis=1)
        n_classes = proba.shape[2]
        votes = proba.argmax(axis=2)  # first maximum wins a window's own tie
        counts = np.stack([(votes == k).sum(axis=1) for k in range(n_classes)], axis=1)
        return counts / proba.shape[1]

    def decide(self, proba) -> np.ndarray:
        """Index of the winning class per contact (ties: lowest index). See :meth:`aggregate`."""
        return self.aggregate(proba).argmax(axis=1)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.requires_fit = False
        return tags
