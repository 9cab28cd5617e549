"""Passing each contact's recording (``groups``) on to an estimator whose ``fit`` takes it."""

from __future__ import annotations

import inspect


def takes_groups(estimator) -> bool:
    """Whether ``estimator.fit`` has a ``groups`` parameter."""
    return "groups" in inspect.signature(estimator.fit).parameters


def fit_with_groups(estimator, X, y, groups=None):
    """``estimator.fit(X, y, groups=groups)`` when it takes groups, else ``fit(X, y)``.

    Groups reach a :class:`~skcontact.ContactClassifier` (its grouped validation split)
    whatever scikit-learn's metadata-routing setting; None passes nothing.
    """
    if groups is not None and takes_groups(estimator):
        return estimator.fit(X, y, groups=groups)
    return estimator.fit(X, y)
