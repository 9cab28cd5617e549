"""skcontact estimators where sktime expects a classifier.

:class:`AsSktimeClassifier` wraps a :class:`~skcontact.ContactClassifier`, one of the
networks, or any scikit-learn classifier that takes 3-D series ``(n, n_channels,
n_timepoints)``, as an sktime ``BaseClassifier`` on ``numpy3D`` data, so that sktime's
evaluation and benchmarking tools (``sktime.classification.model_evaluation.evaluate``,
``sktime.benchmarking``, its pipelines and tuners) accept it.

This module imports sktime (an optional extra, ``pip install '.[sktime]'`` in skcontact's
source folder); ``import skcontact`` (and ``import skcontact.interop``) does not import
this module.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from sklearn.base import clone

try:
    from sktime.classification.base import BaseClassifier
except ImportError as error:  # pragma: no cover - depends on the environment
    raise ImportError(
        "skcontact.interop.AsSktimeClassifier needs sktime; install the "
        "optional extra: "
        "pip install '.[sktime]' in skcontact's source folder"
    ) from error

from .. import registry
from ..contact import ContactClassifier
from ..voting import MajorityVote
from ..windows import ContactWindows
from ._from_sktime import SktimeClassifier

__all__ = ["AsSktimeClassifier"]


class AsSktimeClassifier(BaseClassifier):
    """An skcontact (or any scikit-learn) classifier of 3-D series as an sktime classifier.

    sktime converts its input to ``numpy3D`` ``(n_instances, n_channels, n_timepoints)``
    and checks it; ``fit`` then fits a clone of ``estimator`` on it, and ``predict`` /
    ``predict_proba`` delegate to that clone.

    A :class:`~skcontact.ContactClassifier` reads each instance as one contact segment with
    the onset at ``windows.onset_index``. sktime's ``fit(X, y)`` has no ``groups``, so the
    early-stopping validation split of a wrapped network holds out contacts (stratified),
    not recordings; split by recording in the evaluation itself (e.g. a ``GroupKFold``
    over recording ids as sktime's ``cv``) to avoid leakage across folds.

    Parameters
    ----------
    estimator : classifier or None, default=None
        A scikit-learn classifier taking 3-D arrays, e.g. ``ContactClassifier(...)``,
        ``GRUClassifier(...)``, or ``SktimeClassifier(...)``; None means
        ``ContactClassifier()`` (the paper's ConvTran pipeline). Nested parameters
        (``estimator__vote__n_predictions``) are reachable through ``get_params`` /
        ``set_params``.

    Attributes
    ----------
    estimator_ : classifier
        The fitted clone.
    classes_ : ndarray
        Class labels, as sktime sets them.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import GRUClassifier
    >>> from skcontact.interop import AsSktimeClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(30, 2, 12))
    >>> y = np.where(X[:, 0].mean(axis=1) > 0, "up", "down")
    >>> net = GRUClassifier(module__hidden_size=8, max_epochs=5, lr=0.05, train_split=None,
    ...                     verbose=0, random_state=0)
    >>> clf = AsSktimeClassifier(net).fit(X, y)
    >>> clf.predict(X[:3]).shape, clf.predict_proba(X[:3]).shape
    ((3,), (3, 2))
    """

    _tags: ClassVar[dict] = {
        "authors": ["skcontact developers"],
        "maintainers": ["skcontact developers"],
        "python_dependencies": ["torch", "skorch"],
        "X_inner_mtype": "numpy3D",
        "y_inner_mtype": "numpy1D",
        "capability:multivariate": True,
        "capability:unequal_length": False,
        "capability:missing_values": False,
        "capability:predict_proba": True,
        "property:randomness": "stochastic",
        "capability:random_state": False,
    }

    def __init__(self, estimator=None):
        self.estimator = estimator
        super().__init__()
        self.set_tags(**{"capability:predict_proba": hasattr(self._estimator(), "predict_proba")})

    def _estimator(self):
        if self.estimator is None:
            return ContactClassifier()
        return self.estimator

    def _fit(self, X, y):
        """Fit a clone of ``estimator`` on numpy3D ``X`` and labels ``y``."""
        estimator = self._estimator()
        if not (hasattr(estimator, "fit") and hasattr(estimator, "predict")):
            raise ValueError(
                f"estimator must be a classifier with fit and predict, got {estimator!r}"
            )
        self.estimator_ = clone(estimator).fit(X, y)
        return self

    def _predict(self, X) -> np.ndarray:
        """Labels predicted by the fitted ``estimator_``."""
        return np.asarray(self.estimator_.predict(X))

    def _predict_proba(self, X) -> np.ndarray:
        """``estimator_.predict_proba`` with columns in ``classes_`` order (one-hot of
        ``predict`` for an estimator without probabilities)."""
        if not hasattr(self.estimator_, "predict_proba"):
            return super()._predict_proba(X)
        proba = np.asarray(self.estimator_.predict_proba(X), dtype=float)
        columns = np.searchsorted(self.classes_, self.estimator_.classes_)
        aligned = np.zeros((len(proba), len(self.classes_)))
        aligned[:, columns] = proba
        return aligned

    @classmethod
    def get_test_params(cls, parameter_set="default"):
        """Small, seeded configurations for sktime's ``check_estimator``.

        Windows and voting are sized for sktime's test series (17-20 time points):
        a :class:`~skcontact.ContactClassifier` with a one-layer GRU and soft voting, one
        with :class:`~skcontact.interop.SktimeClassifier` (sktime's 1-NN) and hard
        voting, a bare :class:`~skcontact.LSTMClassifier` and a bare
        :class:`~skcontact.classifiers.convolution_based.MiniRocketClassifier`.
        """
        from sktime.classification.distance_based import KNeighborsTimeSeriesClassifier

        small = {"module__hidden_size": 4, "module__num_layers": 1, "max_epochs": 2,
                 "lr": 0.05, "verbose": 0, "random_state": 0}
        windows = ContactWindows(length=8, offset_ms=0, step=2, horizon_ms=8,
                                 sampling_rate=1000, onset_index=8)
        return [
            {"estimator": ContactClassifier(
                windows=windows, estimator=registry.make("gru", **small),
                vote=MajorityVote(kind="soft", n_predictions=3, stride=2),
                validation_fraction=None, random_state=0,
            )},
            {"estimator": ContactClassifier(
                windows=windows,
                estimator=SktimeClassifier(
                    KNeighborsTimeSeriesClassifier(distance="euclidean"), random_state=0
                ),
                vote=MajorityVote(kind="hard", n_predictions=3, stride=2),
                random_state=0,
            )},
            {"estimator": registry.make("lstm", train_split=None, **small)},
            {"estimator": registry.make("minirocket", n_kernels=84, random_state=0)},
        ]
