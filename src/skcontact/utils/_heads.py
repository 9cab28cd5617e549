"""What the feature-based window classifiers (ROCKET models, Hydra) share: labels, input
checks at prediction, and the scikit-learn head fitted on their features."""

from __future__ import annotations

import numpy as np
from sklearn.base import clone
from sklearn.utils.validation import check_is_fitted

from ._validation import check_labels, check_like_fit, check_two_classes


def encode_labels(estimator, X3, y) -> np.ndarray:
    """Validate ``y`` against ``X3``, set ``classes_`` and return the class index per sample.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> clf = DummyClassifier()
    >>> encode_labels(clf, np.zeros((3, 1, 4)), ["b", "a", "b"]).tolist(), clf.classes_.tolist()
    ([1, 0, 1], ['a', 'b'])
    """
    estimator.classes_, codes = np.unique(check_labels(y, len(X3)), return_inverse=True)
    check_two_classes(estimator.classes_)
    return codes


def check_predict_input(estimator, X) -> np.ndarray:
    """Validate prediction input against the series shape seen at fit.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.classifiers.convolution_based import HydraClassifier
    >>> X = np.random.default_rng(0).normal(size=(8, 2, 12)).astype("float32")
    >>> clf = HydraClassifier(n_kernels=2, n_groups=2, random_state=0).fit(X, np.arange(8) % 2)
    >>> check_predict_input(clf, X[:2]).shape
    (2, 2, 12)
    """
    check_is_fitted(estimator, "input_shape_")
    return check_like_fit(estimator, X, shape=True)[0]


def head_has_proba(estimator) -> bool:
    """Whether ``estimator.head`` (None: a ridge default) has ``predict_proba``.

    Examples
    --------
    >>> from sklearn.linear_model import LogisticRegression
    >>> from skcontact.classifiers.convolution_based import MiniRocketClassifier
    >>> head_has_proba(MiniRocketClassifier()), head_has_proba(
    ...     MiniRocketClassifier(head=LogisticRegression()))
    (False, True)
    """
    return estimator.head is not None and hasattr(estimator.head, "predict_proba")


def fresh_head(head, default, seed):
    """A clone of ``head`` (``default()`` when None), seeded ``seed`` if it takes a seed
    and has none of its own.

    Examples
    --------
    >>> from sklearn.linear_model import LogisticRegression
    >>> fresh_head(None, LogisticRegression, seed=3).random_state
    3
    """
    head = clone(default() if head is None else head)
    if "random_state" in head.get_params(deep=False) and head.random_state is None:
        head.set_params(random_state=seed)
    return head
