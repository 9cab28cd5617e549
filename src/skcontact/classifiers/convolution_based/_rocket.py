"""MiniRocket and MultiRocket: random convolutional kernels and a scikit-learn head.

:class:`MiniRocketClassifier` fits sktime's MiniRocket transform and calls the fitted
transform's numba kernel directly: ≈ 1000× cheaper per prediction than sktime's
``RocketClassifier.predict`` (whose input checks cost about a second per call), so it can
also run in a real-time loop. :class:`MultiRocketClassifier` adds the first difference
and three more pooling operators. sktime (and numba) are an optional extra
(``pip install '.[sktime]'`` in skcontact's source folder), imported when one is fitted.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.linear_model import RidgeClassifierCV
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils.metaestimators import available_if
from sklearn.utils.validation import column_or_1d

from ...utils import (
    WindowClassifierMixin,
    check_int,
    check_predict_input,
    check_series,
    encode_labels,
    fresh_head,
    head_has_proba,
    require_sktime,
    seed_from,
    torch_threads,
)


def default_minirocket_head():
    """The head of sktime's ``RocketClassifier``: scaling and a ridge with a CV'd penalty.

    Examples
    --------
    >>> from skcontact.classifiers.convolution_based import default_minirocket_head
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


class _RocketFeatureClassifier(WindowClassifierMixin, ClassifierMixin, BaseEstimator):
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
        require_sktime(type(self).__name__)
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
        As for :class:`~skcontact.classifiers.adapters.SktimeClassifier`.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.classifiers.convolution_based import MiniRocketClassifier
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
        As for :class:`~skcontact.classifiers.adapters.SktimeClassifier`.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.classifiers.convolution_based import MultiRocketClassifier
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
