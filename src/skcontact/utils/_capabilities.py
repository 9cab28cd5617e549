"""What an estimator can do, asked of the estimator rather than of its class hierarchy."""

from __future__ import annotations

import sys


def uses_validation_split(estimator) -> bool:
    """Whether ``estimator`` trains by epochs with early stopping on a held-out part of its
    training data, set through its ``train_split`` parameter, and takes the full list of
    labels through a ``classes`` parameter — as the package's networks do.

    :class:`~skcontact.ContactClassifier` then holds out whole contacts (or recordings)
    for it and passes it every class; tuning prunes such an estimator by epoch. An
    estimator says so with a method ``uses_validation_split()`` returning True (the
    networks' base :class:`~skcontact.classifiers.deep_learning.TimeSeriesNet` has one);
    any other skorch ``NeuralNet`` counts as one too.

    Examples
    --------
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import GRUClassifier
    >>> uses_validation_split(GRUClassifier()), uses_validation_split(DummyClassifier())
    (True, False)
    """
    method = getattr(estimator, "uses_validation_split", None)
    if callable(method):
        return bool(method())
    skorch = sys.modules.get("skorch")  # a skorch net means skorch is imported already
    return skorch is not None and isinstance(estimator, skorch.NeuralNet)
