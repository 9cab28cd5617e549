"""Baselines for the window-level estimator slot: sktime classifiers, a fast MiniRocket, a floor.

:class:`~skcontact.ContactClassifier` takes any scikit-learn classifier that accepts 3-D
windows ``(n_windows, n_channels, length)``. This module provides

* :class:`SktimeClassifier` — any sktime classifier as such an estimator, so that
  ``ContactClassifier(estimator=SktimeClassifier(Arsenal()))`` trains it on the same windows
  and votes over the same windows as the paper's networks;
* :class:`MiniRocketClassifier` — sktime's MiniRocket transform with a scikit-learn head,
  calling the fitted transform's numba kernel directly: ≈ 1000× cheaper per prediction than
  sktime's ``RocketClassifier.predict`` (whose input checks cost about a second per call),
  so it can also run in a real-time loop;
* :class:`SummaryFeatures` — per-channel summary statistics (sktime's ``SummaryClassifier``
  features, computed with numpy: ≈ 100× faster on many short windows);
* :func:`make_baseline` — the baselines the benchmarks compare against, by name, including
  a :class:`~sklearn.dummy.DummyClassifier` floor (class priors).

sktime (and numba) are an optional extra (``pip install '.[sktime]'`` in skcontact's source
folder); they are imported only when a baseline that needs them is built or fitted.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, TransformerMixin, clone
from sklearn.dummy import DummyClassifier
from sklearn.ensemble import RandomForestClassifier
from sklearn.linear_model import RidgeClassifierCV
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils import check_random_state
from sklearn.utils.metaestimators import available_if
from sklearn.utils.validation import check_is_fitted, column_or_1d

from ._heads import check_predict_input, encode_labels, fresh_head, head_has_proba
from ._random import seed_from, seeded
from ._validation import (
    WindowClassifierMixin,
    check_int,
    check_like_fit,
    check_series,
)
from .threads import torch_threads

SKTIME_HINT = "install the optional extra: pip install '.[sktime]' in skcontact's source folder"


def _require_sktime(what: str):
    try:
        import sktime
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError(f"{what} needs sktime; {SKTIME_HINT}") from error
    return sktime


def _sktime_has_proba(self) -> bool:
    if self.has_proba is not None:
        return bool(self.has_proba)
    get_tag = getattr(self.estimator, "get_tag", None)
    return bool(get_tag("capability:predict_proba", False)) if get_tag else False


class _WindowClassifier(WindowClassifierMixin, ClassifierMixin, BaseEstimator):
    """The base of the baselines' window classifiers (see WindowClassifierMixin)."""


class SktimeClassifier(_WindowClassifier):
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
        left at None, that classifier; the fit runs inside :func:`~skcontact._random.seeded`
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
    >>> from skcontact.baselines import SktimeClassifier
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
        _require_sktime("SktimeClassifier")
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


def default_minirocket_head():
    """The head of sktime's ``RocketClassifier``: scaling and a ridge with a CV'd penalty.

    Examples
    --------
    >>> from skcontact.baselines import default_minirocket_head
    >>> default_minirocket_head()[-1].__class__.__name__
    'RidgeClassifierCV'
    """
    return make_pipeline(
        StandardScaler(with_mean=False), RidgeClassifierCV(alphas=np.logspace(-3, 3, 10))
    )


#: Samples whose random-kernel features are computed at once when predicting.
FEATURE_CHUNK = 1024


def _torch_threads_kept():
    """A block after which torch's thread count is what it was before: the random-kernel
    transforms set numba's thread count, and numba's "omp" threading layer shares one
    OpenMP runtime with torch, so that would change torch's as well."""
    return torch_threads(None)


class _RocketFeatureClassifier(_WindowClassifier):
    """A random-kernel transform fitted on the training series, a scikit-learn head on
    its features (MiniRocket, MultiRocket); subclasses say how to build the transform
    and compute the features."""

    def __init__(
        self, n_kernels=10_000, max_dilations_per_kernel=32, head=None, n_jobs=1,
        random_state=None,
    ):
        self.n_kernels = n_kernels
        self.max_dilations_per_kernel = max_dilations_per_kernel
        self.head = head
        self.n_jobs = n_jobs
        self.random_state = random_state

    def fit(self, X, y):
        """Fit the transform on ``X``, then the head on its features.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_channels, n_timepoints)
            2-D input is read as univariate series.
        y : array-like of shape (n_samples,)

        Returns
        -------
        self
        """
        _require_sktime(type(self).__name__)
        n_kernels = check_int(self.n_kernels, "n_kernels", minimum=1)
        dilations = check_int(
            self.max_dilations_per_kernel, "max_dilations_per_kernel", minimum=1
        )
        n_jobs = check_int(self.n_jobs, "n_jobs")
        if n_jobs == 0 or n_jobs < -1:
            raise ValueError(f"n_jobs must be a positive number of threads or -1, got {n_jobs}")
        X3, n_features, _ = check_series(X)
        encode_labels(self, X3, y)
        y = column_or_1d(y)
        seed = seed_from(self.random_state)
        kernel_seed = None if seed is None else int(seed % 2**31)
        head = fresh_head(self.head, default_minirocket_head, seed)
        with _torch_threads_kept():
            self.transformer_ = self._transformer(n_kernels, dilations, kernel_seed).fit(
                self._prepared(X3))
            features = self._features(X3)
        self.n_features_in_ = int(n_features)
        self.input_shape_ = tuple(X3.shape[1:])
        self.head_ = head.fit(features, y)
        return self

    @staticmethod
    def _prepared(X3, dtype=np.float32) -> np.ndarray:
        """Writeable, C-ordered copy-if-needed, zero-padded to >= 9 time points (the
        kernels' length)."""
        if X3.shape[2] < 9:
            padded = np.zeros((*X3.shape[:2], 9), dtype=dtype)
            padded[:, :, : X3.shape[2]] = X3
            return padded
        return np.require(X3, dtype=dtype, requirements=["C", "W"])

    def features(self, X) -> np.ndarray:
        """The transform's features of ``X``, shape (n_samples, n_features)."""
        X3 = check_predict_input(self, X)
        with _torch_threads_kept():
            return self._features(X3)

    def _in_chunks(self, method: str, X) -> np.ndarray:
        """The head's ``method`` on the features of ``X``, :data:`FEATURE_CHUNK` samples at a
        time (MultiRocket's features of 10,000 windows would take 4 GB at once)."""
        X3 = check_predict_input(self, X)
        head = getattr(self.head_, method)
        with _torch_threads_kept():
            return np.concatenate([head(self._features(X3[i : i + FEATURE_CHUNK]))
                                   for i in range(0, len(X3), FEATURE_CHUNK)])

    @available_if(head_has_proba)
    def predict_proba(self, X):
        """The head's class probabilities (only with a head that has ``predict_proba``)."""
        return self._in_chunks("predict_proba", X)

    def predict(self, X):
        """The head's label per sample."""
        return self._in_chunks("predict", X)


class MiniRocketClassifier(_RocketFeatureClassifier):
    """MiniRocket features (sktime's multivariate transform) and a scikit-learn head.

    Fitting uses sktime's ``MiniRocketMultivariate``; the features of new series come from
    its numba kernel called directly on the fitted parameters, without sktime's input
    checks and conversions — about 0.2 ms for one 21 × 40 window with one thread, where
    ``RocketClassifier(rocket_transform="minirocket").predict`` takes about a second per
    call whatever its size. Series shorter than MiniRocket's kernel (9 time points) are
    zero-padded at the end.

    Parameters
    ----------
    n_kernels : int, default=10_000
        Number of features, rounded down to a multiple of 84 (at least 84).
    max_dilations_per_kernel : int, default=32
        Dilations per kernel.
    head : classifier or None, default=None
        scikit-learn classifier fitted on the features; None means
        :func:`default_minirocket_head` (sktime's ridge, no ``predict_proba``, hence hard
        voting only). A head with ``predict_proba``, e.g.
        ``make_pipeline(StandardScaler(), LogisticRegression())``, makes soft voting
        possible.
    n_jobs : int, default=1
        numba threads for the transform (-1: all). On a loaded 2-core machine two threads
        made a one-window transform ≈ 100× slower than one thread.
    random_state : int, RandomState or None
        Seeds the kernels' biases and, when its own ``random_state`` is None, the head.

    Attributes
    ----------
    transformer_ : sktime MiniRocketMultivariate
        The fitted transform.
    head_ : classifier
        The fitted head.
    classes_, n_features_in_, input_shape_
        As for :class:`SktimeClassifier`.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.baselines import MiniRocketClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(40, 3, 30)).astype("float32")
    >>> y = np.where(X[:, 0, 10:].mean(axis=1) > 0, "a", "b")
    >>> clf = MiniRocketClassifier(n_kernels=336, random_state=0).fit(X, y)
    >>> clf.predict(X[:4]).tolist() == y[:4].tolist(), clf.features(X[:2]).shape
    (True, (2, 336))
    """

    def _transformer(self, n_kernels, dilations, seed):
        from sktime.transformations.rocket import MiniRocketMultivariate

        return MiniRocketMultivariate(num_kernels=n_kernels,
                                      max_dilations_per_kernel=dilations, n_jobs=1,
                                      random_state=seed)

    def _features(self, X3) -> np.ndarray:
        from numba import config, get_num_threads, set_num_threads
        from sktime.transformations.rocket._minirocket_multi_numba import _transform_multi

        threads = config.NUMBA_NUM_THREADS if self.n_jobs == -1 else self.n_jobs
        # the numba kernel has no signature for read-only arrays (e.g. after unpickling
        # from a memory map): hand it writeable ones
        parameters = tuple(
            np.require(p, requirements=["W"]) for p in self.transformer_.parameters
        )
        previous = get_num_threads()
        set_num_threads(threads)
        try:
            return _transform_multi(self._prepared(X3), parameters)
        finally:
            set_num_threads(previous)


class MultiRocketClassifier(_RocketFeatureClassifier):
    """MultiRocket features (sktime's multivariate transform) and a scikit-learn head.

    MultiRocket (Tan et al. 2022) adds to MiniRocket's kernels the first difference of
    each series and four pooling operators per kernel (proportion of positive values, mean
    of positive values, mean and longest stretch of positive values): about 8 features
    per kernel, ~50,000 for the default 6,250 kernels. The transform is sktime's
    ``MultiRocketMultivariate`` (fitted and applied on writeable float64 copies: sktime's
    ``RocketClassifier(rocket_transform="multirocket")`` fails on the read-only window
    views skcontact hands its estimators); the head is :func:`default_minirocket_head`.

    Parameters
    ----------
    n_kernels : int, default=6_250
        Kernels of the transform (sktime rounds to a multiple of 84).
    max_dilations_per_kernel : int, default=32
    head : classifier or None, default=None
        As for :class:`MiniRocketClassifier`.
    n_jobs : int, default=1
        Threads of the transform (-1: all).
    random_state : int, RandomState or None

    Attributes
    ----------
    transformer_ : sktime MultiRocketMultivariate
    head_ : classifier
    classes_, n_features_in_, input_shape_
        As for :class:`SktimeClassifier`.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.baselines import MultiRocketClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(40, 3, 30)).astype("float32")
    >>> y = np.where(X[:, 0, 10:].mean(axis=1) > 0, "a", "b")
    >>> clf = MultiRocketClassifier(n_kernels=84, random_state=0).fit(X, y)
    >>> bool((clf.predict(X) == y).mean() > 0.9), clf.features(X[:2]).shape[0]
    (True, 2)
    """

    def __init__(
        self, n_kernels=6_250, max_dilations_per_kernel=32, head=None, n_jobs=1,
        random_state=None,
    ):
        super().__init__(n_kernels, max_dilations_per_kernel, head, n_jobs, random_state)

    def _transformer(self, n_kernels, dilations, seed):
        from sktime.transformations.rocket import MultiRocketMultivariate

        return MultiRocketMultivariate(num_kernels=n_kernels,
                                       max_dilations_per_kernel=dilations,
                                       n_jobs=self.n_jobs, random_state=seed)

    def _prepared(self, X3):
        return super()._prepared(X3, dtype=np.float64)

    def _features(self, X3) -> np.ndarray:
        # the numba kernels have no signature for read-only parameters (e.g. after
        # unpickling from a memory map): make them writeable copies first
        transformer = self.transformer_
        for name in ("parameter", "parameter1"):
            fitted = getattr(transformer, name, None)
            if isinstance(fitted, tuple):
                setattr(transformer, name,
                        tuple(np.require(p, requirements=["W"]) for p in fitted))
        return np.asarray(transformer.transform(self._prepared(X3)), dtype=np.float64)


class SummaryFeatures(TransformerMixin, BaseEstimator):
    """Summary statistics of each channel: mean, std, min, max and quantiles.

    The features of sktime's ``SummaryClassifier`` (its default summary functions and
    quantiles), computed with vectorised numpy instead of one pandas call per series: on
    3,825 windows of 21 × 40 sktime's transform took minutes, this takes milliseconds.
    The standard deviation is the population one (``ddof=0``; pandas uses ``ddof=1``, a
    constant factor for equal-length series that tree ensembles ignore).

    Parameters
    ----------
    quantiles : tuple of float, default=(0.25, 0.5, 0.75)
        Quantiles in [0, 1] (linear interpolation).

    Attributes
    ----------
    n_features_in_ : int
        Channels (axis 1) seen at fit.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.baselines import SummaryFeatures
    >>> X = np.arange(8.0).reshape(1, 2, 4)       # one series, 2 channels of 4 points
    >>> SummaryFeatures(quantiles=(0.5,)).fit_transform(X).round(2).tolist()
    [[1.5, 1.12, 0.0, 3.0, 1.5, 5.5, 1.12, 4.0, 7.0, 5.5]]
    """

    def __init__(self, quantiles=(0.25, 0.5, 0.75)):
        self.quantiles = quantiles

    def _quantiles(self) -> np.ndarray:
        quantiles = np.asarray(self.quantiles, dtype=float).ravel()
        if not np.all((quantiles >= 0) & (quantiles <= 1)):
            raise ValueError(f"quantiles must lie in [0, 1], got {self.quantiles!r}")
        return quantiles

    def fit(self, X, y=None):
        """Check the parameters and record the number of channels of ``X``. Returns self."""
        self._quantiles()
        _, self.n_features_in_, _ = check_series(X)
        return self

    def transform(self, X):
        """Features of shape (n_samples, n_channels * (4 + len(quantiles))), channel-major.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_channels, n_timepoints)
            2-D input is read as univariate series.
        """
        check_is_fitted(self, "n_features_in_")
        X3 = check_like_fit(self, X)[0]
        stats = [X3.mean(axis=2), X3.std(axis=2), X3.min(axis=2), X3.max(axis=2)]
        quantiles = self._quantiles()
        if quantiles.size:
            stats += list(np.quantile(X3, quantiles, axis=2))
        return np.stack(stats, axis=2).reshape(len(X3), -1)


#: Baselines by name: a one-line description of each (see :func:`make_baseline`).
BASELINES = {
    "dummy": "scikit-learn DummyClassifier(strategy='prior'): the class-prior floor",
    "minirocket": "MiniRocketClassifier: sktime's MiniRocket transform + ridge, fast path",
    "multirocket": "MultiRocketClassifier: sktime's MultiRocket transform + ridge",
    "minirocket-sktime": "sktime RocketClassifier(rocket_transform='minirocket') as is",
    "arsenal": "sktime Arsenal: an ensemble of ROCKET ridge classifiers (probabilities)",
    "knn-dtw": "sktime 1-NN with DTW (Sakoe-Chiba band of 10 %)",
    "summary": "SummaryFeatures + random forest (200 trees): sktime's SummaryClassifier, fast",
    "summary-sktime": "sktime SummaryClassifier as is (slow on many windows)",
    "convtran-sktime": "sktime ConvTranClassifierTorch, set up like ConvTranClassifier",
}


def make_baseline(name: str, *, random_state=None, **params):
    """Build one of the benchmark baselines for the window-level estimator slot.

    Parameters
    ----------
    name : str
        A key of :data:`BASELINES`.
    random_state : int, RandomState or None
        Seed of the baseline (every one of them takes it).
    **params
        Parameters set on the built estimator (``set_params``), e.g.
        ``estimator__num_epochs=50`` for ``"convtran-sktime"``.

    Returns
    -------
    estimator
        A scikit-learn classifier taking ``(n, n_channels, length)`` windows.

    Examples
    --------
    >>> from skcontact.baselines import make_baseline
    >>> make_baseline("dummy")
    DummyClassifier()
    >>> make_baseline("dummy", random_state=0)
    DummyClassifier(random_state=0)
    >>> make_baseline("minirocket", random_state=0, n_kernels=840)
    MiniRocketClassifier(n_kernels=840, random_state=0)
    """
    if name not in BASELINES:
        raise ValueError(f"name must be one of {sorted(BASELINES)}, got {name!r}")
    if name == "dummy":
        estimator = DummyClassifier(strategy="prior", random_state=random_state)
    elif name == "minirocket":
        estimator = MiniRocketClassifier(random_state=random_state)
    elif name == "multirocket":
        estimator = MultiRocketClassifier(random_state=random_state)
    elif name == "summary":
        estimator = make_pipeline(
            SummaryFeatures(), RandomForestClassifier(n_estimators=200, random_state=random_state)
        )
    else:
        estimator = SktimeClassifier(_sktime_baseline(name), random_state=random_state,
                                     has_proba=True if name == "convtran-sktime" else None)
    return estimator.set_params(**params)


def _sktime_baseline(name: str):
    _require_sktime(f"the {name!r} baseline")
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
