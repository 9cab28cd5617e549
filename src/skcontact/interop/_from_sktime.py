"""Any sktime classifier as a window classifier of the package (sktime into skcontact).

sktime (an optional extra, ``pip install '.[sktime]'`` in skcontact's source folder) is
imported when the classifier is fitted, not when this module is imported.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.utils import check_random_state
from sklearn.utils.metaestimators import available_if

from ..utils import (
    WindowClassifierMixin,
    check_predict_input,
    check_series,
    encode_labels,
    require_sktime,
    seed_from,
    seeded,
)


def _sktime_has_proba(self) -> bool:
    if self.has_proba is not None:
        return bool(self.has_proba)
    get_tag = getattr(self.estimator, "get_tag", None)
    return bool(get_tag("capability:predict_proba", False)) if get_tag else False


class SktimeClassifier(WindowClassifierMixin, ClassifierMixin, BaseEstimator):
    """Any sktime classifier as a scikit-learn classifier on 3-D windows.

    The wrapped classifier is cloned and fitted on ``(n, n_channels, n_timepoints)`` numpy
    arrays (sktime's ``numpy3D``), copied to a writeable, C-ordered float64 array first:
    window views are read-only, and some of sktime's numba code fails on read-only input.
    Labels of any type are encoded to ``0 … n_classes - 1`` for sktime and decoded back.

    Parameters
    ----------
    estimator : sktime classifier
        An unfitted sktime ``BaseClassifier`` (e.g. ``Arsenal()``,
        ``KNeighborsTimeSeriesClassifier(distance="dtw")``, ``ConvTranClassifierTorch()``).
    has_proba : bool or None, default=None
        Whether the wrapped classifier's ``predict_proba`` returns genuine probabilities,
        which soft voting needs. None trusts sktime's ``capability:predict_proba`` tag
        (False for ``RocketClassifier``, whose probabilities are one-hot, and — wrongly in
        sktime 1.2 — for the torch networks, which return softmax outputs: pass True for
        those). When False, ``predict_proba`` is not available and a
        :class:`~skcontact.ContactClassifier` can only vote hard.
    shuffle : bool, default=True
        Present the training samples in a random order. Windows arrive contact-major, and
        sktime's torch classifiers train on the data in the order given (their data loader
        does not shuffle), so without shuffling every batch would hold a few contacts.
    random_state : int, RandomState or None
        Seeds the shuffle and, when the wrapped classifier has a ``random_state`` parameter
        left at None, that classifier; the fit runs inside :func:`~skcontact.utils.seeded`
        so classifiers drawing from the global numpy/torch generators are reproducible too.

    Attributes
    ----------
    estimator_ : sktime classifier
        The fitted clone, trained on class indices.
    classes_ : ndarray of shape (n_classes,)
    n_features_in_ : int
        Channels (axis 1) of the training input.
    input_shape_ : tuple of int
        ``(n_channels, n_timepoints)`` seen at fit.

    Examples
    --------
    >>> import numpy as np
    >>> from sktime.classification.feature_based import SummaryClassifier
    >>> from skcontact.interop import SktimeClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(30, 2, 20))
    >>> y = np.where(X[:, 0].mean(axis=1) > 0, "up", "down")
    >>> clf = SktimeClassifier(SummaryClassifier(), random_state=0).fit(X, y)
    >>> bool((clf.predict(X) == y).mean() > 0.9), clf.predict_proba(X[:3]).shape
    (True, (3, 2))
    """

    def __init__(self, estimator, has_proba=None, shuffle=True, random_state=None):
        self.estimator = estimator
        self.has_proba = has_proba
        self.shuffle = shuffle
        self.random_state = random_state

    def _check_estimator(self):
        require_sktime("SktimeClassifier")
        from sktime.classification.base import BaseClassifier

        if not isinstance(self.estimator, BaseClassifier):
            raise ValueError(
                "estimator must be an sktime classifier (an instance of "
                f"sktime.classification.base.BaseClassifier), got {self.estimator!r}; wrap "
                "scikit-learn classifiers directly, they need no adapter"
            )
        return clone(self.estimator)

    def fit(self, X, y):
        """Fit a clone of ``estimator`` on series ``X`` with labels ``y``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_channels, n_timepoints)
            2-D input is read as univariate series ``(n_samples, n_timepoints)``.
        y : array-like of shape (n_samples,)
            Class labels of any type.

        Returns
        -------
        self
        """
        X3, n_features, _ = check_series(X)
        codes = encode_labels(self, X3, y)
        order = (
            check_random_state(self.random_state).permutation(len(X3))
            if self.shuffle
            else np.arange(len(X3))
        )
        # sktime's torch classifiers seed torch's global generator when constructed (as
        # clone and set_params do) and when fitted: keep all of that inside the block
        with seeded(seed_from(self.random_state)):
            estimator = self._check_estimator()
            params = estimator.get_params(deep=False)
            if "random_state" in params and params["random_state"] is None:
                estimator.set_params(random_state=seed_from(self.random_state))
            estimator.fit(np.ascontiguousarray(X3[order], dtype=np.float64), codes[order])
        self.estimator_ = estimator
        self.n_features_in_ = int(n_features)
        self.input_shape_ = tuple(X3.shape[1:])
        return self

    def _sktime_input(self, X) -> np.ndarray:
        X3 = check_predict_input(self, X)
        return np.require(X3, dtype=np.float64, requirements=["C", "W"])

    @available_if(_sktime_has_proba)
    def predict_proba(self, X):
        """Class probabilities, shape (n_samples, n_classes), columns in ``classes_`` order."""
        X = self._sktime_input(X)
        proba = np.asarray(self.estimator_.predict_proba(X), dtype=float)
        columns = np.asarray(self.estimator_.classes_, dtype=int)
        aligned = np.zeros((len(proba), len(self.classes_)))
        aligned[:, columns] = proba
        return aligned

    def predict(self, X):
        """The wrapped classifier's predicted label per sample."""
        X = self._sktime_input(X)
        codes = np.asarray(self.estimator_.predict(X), dtype=int)
        return self.classes_[codes]


def build_sktime(spec, random_state=None):
    """One of sktime's classifiers as a window classifier (sktime needed): the registry's
    sktime baselines (``spec`` is their :class:`~skcontact.registry.EstimatorSpec`).

    Examples
    --------
    >>> from skcontact.registry import ESTIMATORS
    >>> build_sktime(ESTIMATORS["knn-dtw"], 0).estimator.distance
    'dtw'
    """
    return SktimeClassifier(_sktime_estimator(spec.name), random_state=random_state,
                            has_proba=True if spec.name == "convtran-sktime" else None)


def _sktime_estimator(name: str):
    if name == "minirocket-sktime":
        from sktime.classification.kernel_based import RocketClassifier

        return RocketClassifier(rocket_transform="minirocket")
    if name == "arsenal":
        from sktime.classification.kernel_based import Arsenal

        return Arsenal(num_kernels=1000, n_estimators=10, rocket_transform="minirocket")
    if name == "knn-dtw":
        from sktime.classification.distance_based import KNeighborsTimeSeriesClassifier

        return KNeighborsTimeSeriesClassifier(
            n_neighbors=1, distance="dtw", distance_params={"window": 0.1}
        )
    if name == "summary-sktime":
        from sklearn.ensemble import RandomForestClassifier
        from sktime.classification.feature_based import SummaryClassifier

        return SummaryClassifier(estimator=RandomForestClassifier(n_estimators=200))
    from sktime.classification.deep_learning.convtran import ConvTranClassifierTorch

    # the paper's ConvTran set-up, as far as sktime's class can express it (no gradient
    # clipping, no early stopping: a fixed number of epochs, no learning-rate schedule)
    return ConvTranClassifierTorch(
        emb_size=8, num_heads=1, dim_ff=256, dropout=0.2, num_epochs=100, batch_size=512,
        optimizer="RAdam", optimizer_kwargs={"weight_decay": 0.2,
                                             "decoupled_weight_decay": True},
        callbacks=None, lr=1e-4, random_state=None,
    )
