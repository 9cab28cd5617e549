"""What an estimator can do, asked of the estimator rather than of its class hierarchy."""

from __future__ import annotations

import contextlib
import sys

import numpy as np


def uses_validation_split(estimator) -> bool:
    """Whether ``estimator`` trains by epochs with early stopping on a held-out part of its
    training data, and takes the full list of labels for it — as the package's networks do.

    :class:`~skcontact.ContactClassifier` then holds out whole contacts (or recordings)
    for it and hands them over with :func:`validation_split`; tuning prunes such an
    estimator by epoch. An estimator says so with a method ``uses_validation_split()``
    returning True (the networks' base
    :class:`~skcontact.classifiers.deep_learning.TimeSeriesNet` has one); any other skorch
    ``NeuralNet`` counts as one too.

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
    return _is_skorch_net(estimator)


def _is_skorch_net(estimator) -> bool:
    skorch = sys.modules.get("skorch")  # a skorch net means skorch is imported already
    return skorch is not None and isinstance(estimator, skorch.NeuralNet)


def validation_split(estimator, X_valid, y_valid, *, classes):
    """A context manager inside which fits of ``estimator`` (one that
    :func:`uses_validation_split`) take their labels from ``classes`` and stop early on the
    validation data ``(X_valid, y_valid)``; ``X_valid=None``: no validation data, so no
    early stopping.

    Asked of the estimator: its method ``validation_split(X_valid, y_valid, classes=)``
    (the networks' base :class:`~skcontact.classifiers.deep_learning.TimeSeriesNet` has
    one); any other skorch ``NeuralNet`` gets :func:`skorch_validation_split`.

    Raises
    ------
    TypeError
        If ``estimator`` has no ``validation_split`` method and is not a skorch net.

    Examples
    --------
    >>> import contextlib
    >>> from sklearn.dummy import DummyClassifier
    >>> class Validated(DummyClassifier):
    ...     def validation_split(self, X_valid, y_valid, *, classes):
    ...         return contextlib.nullcontext(list(classes))
    >>> with validation_split(Validated(), None, None, classes=range(3)) as classes:
    ...     print(classes)
    [0, 1, 2]
    """
    method = getattr(estimator, "validation_split", None)
    if callable(method):
        return method(X_valid, y_valid, classes=classes)
    if _is_skorch_net(estimator):
        return skorch_validation_split(estimator, X_valid, y_valid, classes=classes)
    raise TypeError(
        f"{type(estimator).__name__} has no validation_split(X_valid, y_valid, classes=) "
        "method: an estimator whose uses_validation_split() is True needs one (or is a "
        "skorch NeuralNet)"
    )


@contextlib.contextmanager
def skorch_validation_split(net, X_valid, y_valid, *, classes):
    """:func:`validation_split` for a skorch ``net``: ``classes`` set as its ``classes``;
    the validation data as its ``train_split`` (``predefined_split``) inside the block
    only, the net's own ``train_split`` restored after it (also when the fit is
    interrupted); without validation data (``X_valid=None``), ``train_split=None``.

    ``classes`` and ``train_split=None`` stay set after the block: they describe how the
    fitted net was trained; the validation data is the fit's data, not a parameter.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import GRUClassifier
    >>> X = np.random.default_rng(0).normal(size=(20, 2, 8)).astype("float32")
    >>> net = GRUClassifier(module__hidden_size=4, max_epochs=2, batch_size=4, verbose=0)
    >>> with skorch_validation_split(net, None, None, classes=[0, 1]):
    ...     net = net.fit(X, np.arange(20) % 2)
    >>> net.train_split, net.classes, "valid_loss" in net.history[-1]
    (None, [0, 1], False)
    """
    from skorch.dataset import Dataset
    from skorch.helper import predefined_split

    net.set_params(classes=list(classes))
    if X_valid is None:
        net.set_params(train_split=None)
        yield net
        return
    own_split = net.train_split
    validation = Dataset(np.asarray(X_valid).astype(np.float32, copy=False), y_valid)
    net.set_params(train_split=predefined_split(validation))
    try:
        yield net
    finally:
        net.set_params(train_split=own_split)
