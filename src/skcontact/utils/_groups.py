"""Passing each contact's recording (``groups``) on to an estimator whose ``fit`` takes it."""

from __future__ import annotations

import inspect


def takes_groups(estimator) -> bool:
    """Whether ``estimator.fit`` has a ``groups`` parameter.

    Examples
    --------
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> takes_groups(ContactClassifier()), takes_groups(DummyClassifier())
    (True, False)
    """
    return "groups" in inspect.signature(estimator.fit).parameters


def fit_with_groups(estimator, X, y, groups=None):
    """``estimator.fit(X, y, groups=groups)`` when it takes groups, else ``fit(X, y)``.

    Groups reach a :class:`~skcontact.ContactClassifier` (its grouped validation split)
    whatever scikit-learn's metadata-routing setting, also as the last step of a
    scikit-learn ``Pipeline`` (e.g. after a ``ChannelScaler``); None passes nothing.

    Examples
    --------
    >>> from sklearn.dummy import DummyClassifier
    >>> fit_with_groups(DummyClassifier(), [[0], [1]], [0, 1], groups=["a", "b"]).classes_
    array([0, 1])
    """
    if groups is not None and takes_groups(estimator):
        return estimator.fit(X, y, groups=groups)
    last = _last_step(estimator)
    if groups is not None and last is not None and takes_groups(last[1]):
        return estimator.fit(X, y, **{f"{last[0]}__groups": groups})
    return estimator.fit(X, y)


def _last_step(estimator):
    """``(name, step)`` of a scikit-learn Pipeline's final step, else None."""
    from sklearn.pipeline import Pipeline

    if isinstance(estimator, Pipeline) and estimator.steps[-1][1] not in (None, "passthrough"):
        return estimator.steps[-1]
    return None
