"""MiniRocket and MultiRocket: random convolutional kernels and a scikit-learn head.

:class:`MiniRocketClassifier` fits sktime's MiniRocket transform and calls the fitted
transform's numba kernel directly: ≈ 1000× cheaper per prediction than sktime's
``RocketClassifier.predict`` (whose input checks cost about a second per call), so it can
also run in a real-time loop. :class:`MultiRocketClassifier` adds the first difference
and three more pooling operators. sktime (and numba) are an optional extra
(``pip install '.[sktime]'`` in skcontact's source folder), imported when one is fitted.
"""

from __future__ import annotations

from contextlib import contextmanager
from numbers import Integral
from typing import ClassVar

import numpy as np
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils._param_validation import Interval, Options

from ...utils import require_sktime
from ._base import FeatureHeadClassifier
from ._ridge import GramRidgeClassifierCV
from ._rocket_torch import MiniRocketFeatures, MultiRocketFeatures


def default_minirocket_head():
    """The head of sktime's ``RocketClassifier``: scaling and a ridge with a CV'd penalty
    (scikit-learn's ``RidgeClassifierCV``, fitted through the samples' Gram matrix:
    :class:`GramRidgeClassifierCV`).

    Examples
    --------
    >>> from skcontact.classifiers.convolution_based import default_minirocket_head
    >>> default_minirocket_head()[-1].__class__.__name__
    'GramRidgeClassifierCV'
    """
    return make_pipeline(
        StandardScaler(with_mean=False), GramRidgeClassifierCV(alphas=np.logspace(-3, 3, 10))
    )


class _RocketFeatureClassifier(FeatureHeadClassifier):
    """A random-kernel transform fitted on the training series, a scikit-learn head on
    its features (MiniRocket, MultiRocket); subclasses say how to build the transform
    and compute the features."""

    _parameter_constraints: ClassVar[dict] = {
        **FeatureHeadClassifier._parameter_constraints,
        "n_kernels": [Interval(Integral, 1, None, closed="left")],
        "max_dilations_per_kernel": [Interval(Integral, 1, None, closed="left")],
        "n_jobs": [Interval(Integral, 1, None, closed="left"), Options(Integral, {-1})],
    }
    _default_head = staticmethod(default_minirocket_head)

    def __init__(
        self, n_kernels=10_000, max_dilations_per_kernel=32, head=None, n_jobs=1,
        random_state=None,
    ):
        self.n_kernels = n_kernels
        self.max_dilations_per_kernel = max_dilations_per_kernel
        self.head = head
        self.n_jobs = n_jobs
        self.random_state = random_state

    def _check_parameters(self) -> None:
        require_sktime(type(self).__name__)

    def _fit_transform(self, X3, seed) -> None:
        kernel_seed = None if seed is None else int(seed % 2**31)
        self.transformer_ = self._transformer(
            self.n_kernels, self.max_dilations_per_kernel, kernel_seed
        ).fit(self._prepared(X3))

    def _transform_state(self):
        transformer = self.transformer_
        arrays = {f"{name}/{i}": np.asarray(a)
                  for name in self._fitted_parameters
                  for i, a in enumerate(getattr(transformer, name))}
        meta = {"random_state": transformer.random_state,
                "num_kernels_": int(transformer.num_kernels_)}
        return meta, arrays

    def _restore_transform(self, meta, arrays) -> None:
        """sktime's fitted transformer, rebuilt: its fitted parameter tuples set on a new
        one with the saved seed, marked fitted."""
        require_sktime(type(self).__name__)
        transformer = self._transformer(self.n_kernels, self.max_dilations_per_kernel,
                                        meta["random_state"])
        for name in self._fitted_parameters:
            setattr(transformer, name, tuple(
                np.array(arrays[f"{name}/{i}"]) for i in range(5)))
        transformer.num_kernels_ = meta["num_kernels_"]
        transformer._is_fitted = True  # sktime's flag: fit's parameters are all set
        self.transformer_ = transformer

    @contextmanager
    def _numba_threads(self):
        """``n_jobs`` numba threads inside the block (-1: numba's maximum), then the
        previous setting."""
        from numba import config, get_num_threads, set_num_threads

        previous = get_num_threads()
        set_num_threads(config.NUMBA_NUM_THREADS if self.n_jobs == -1 else self.n_jobs)
        try:
            yield
        finally:
            set_num_threads(previous)

    @staticmethod
    def _writeable(parameters) -> tuple:
        """A fitted parameter tuple as writeable arrays: the numba kernels have no
        signature for read-only ones (e.g. after unpickling from a memory map)."""
        return tuple(np.require(p, requirements=["W"]) for p in parameters)

    @staticmethod
    def _prepared(X3, dtype=np.float32) -> np.ndarray:
        """Writeable, C-ordered copy-if-needed, zero-padded to >= 9 time points (the
        kernels' length)."""
        if X3.shape[2] < 9:
            padded = np.zeros((*X3.shape[:2], 9), dtype=dtype)
            padded[:, :, : X3.shape[2]] = X3
            return padded
        return np.require(X3, dtype=dtype, requirements=["C", "W"])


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
        As for :class:`~skcontact.interop.SktimeClassifier`.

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

    _fitted_parameters = ("parameters",)

    def _feature_module(self) -> MiniRocketFeatures:
        return MiniRocketFeatures(self.transformer_.parameters, *self.input_shape_)

    def _transformer(self, n_kernels, dilations, seed):
        from sktime.transformations.rocket import MiniRocketMultivariate

        return MiniRocketMultivariate(num_kernels=n_kernels,
                                      max_dilations_per_kernel=dilations, n_jobs=1,
                                      random_state=seed)

    def _features(self, X3) -> np.ndarray:
        from ._rocket_numba import TAPS, minirocket_transform

        parameters = self._writeable(self.transformer_.parameters)
        with self._numba_threads():
            return minirocket_transform(self._prepared(X3), parameters, TAPS)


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
        As for :class:`~skcontact.interop.SktimeClassifier`.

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

    _fitted_parameters = ("parameter", "parameter1")

    def _feature_module(self) -> MultiRocketFeatures:
        transformer = self.transformer_
        return MultiRocketFeatures(transformer.parameter, transformer.parameter1,
                                   *self.input_shape_)

    def _transformer(self, n_kernels, dilations, seed):
        from sktime.transformations.rocket import MultiRocketMultivariate

        return MultiRocketMultivariate(num_kernels=n_kernels,
                                       max_dilations_per_kernel=dilations,
                                       n_jobs=self.n_jobs, random_state=seed)

    def _prepared(self, X3):
        return super()._prepared(X3, dtype=np.float64)

    def _features(self, X3) -> np.ndarray:
        # skcontact's numba kernel on the fitted parameters, without sktime's input
        # checks and data frame: sktime's ``transform`` (no normalisation, float64 series
        # and first difference, NaN and infinities to numbers), several times faster
        from ._rocket_numba import TAPS, multirocket_transform

        transformer = self.transformer_
        X = self._prepared(X3)
        with self._numba_threads():
            features = multirocket_transform(X, np.diff(X, 1),
                                             self._writeable(transformer.parameter),
                                             self._writeable(transformer.parameter1), TAPS)
        if not np.isfinite(features).all():
            np.nan_to_num(features, copy=False)
        return features.astype(np.float64)
