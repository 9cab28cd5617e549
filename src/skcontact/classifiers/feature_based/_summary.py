"""Feature-based window classification: summary statistics of each channel."""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from ...utils import check_like_fit, check_series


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
    >>> from skcontact.classifiers.feature_based import SummaryFeatures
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


def build_summary(spec, random_state=None):
    """SummaryFeatures and a random forest of 200 trees: the registry's ``"summary"``
    baseline (``spec`` is its :class:`~skcontact.registry.EstimatorSpec`).

    Examples
    --------
    >>> from skcontact.registry import ESTIMATORS
    >>> build_summary(ESTIMATORS["summary"], 0).steps[0][0]
    'summaryfeatures'
    """
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.pipeline import make_pipeline

    return make_pipeline(SummaryFeatures(),
                         RandomForestClassifier(n_estimators=200, random_state=random_state))
