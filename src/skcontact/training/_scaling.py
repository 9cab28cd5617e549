"""Per-channel standardisation of time series, fitted on training data."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from sklearn.base import BaseEstimator, OneToOneFeatureMixin, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from ..utils import check_like_fit, check_series


class ChannelScaler(OneToOneFeatureMixin, TransformerMixin, BaseEstimator):
    """Standardise every channel of time series by its mean and spread on the training data.

    ``fit`` takes each channel's mean and standard deviation over all series and time
    points of ``X``; ``transform`` returns ``(X - mean_) / scale_``, channel by channel, so
    that joint torques (N m) and tracking errors (rad) enter a model on one scale. The
    statistics come from the training data only — inside a cross-validation or a search,
    from each fold's training part.

    Use it before a :class:`~skcontact.ContactClassifier` on whole contact segments::

        make_pipeline(ChannelScaler(), ContactClassifier(...))

    and pass ``contactclassifier__groups=groups`` to the pipeline's ``fit``. The paper found
    such normalisation hurt on its recordings; ``benchmarks/results/options.md`` measures
    it on the simulated data. A fitted pipeline saves, exports and streams as it is
    (:func:`skcontact.save`, :class:`~skcontact.deployment.StreamingClassifier`): its
    :meth:`inference_module` is folded before the window model, so the stream takes the
    raw samples.

    Parameters
    ----------
    with_mean : bool, default=True
        Subtract each channel's mean.
    with_std : bool, default=True
        Divide by each channel's standard deviation (a constant channel is divided by 1).

    Attributes
    ----------
    mean_ : ndarray of shape (n_channels,)
        Each channel's mean (zeros when ``with_mean=False``).
    scale_ : ndarray of shape (n_channels,)
        Each channel's divisor (ones when ``with_std=False``).
    n_features_in_ : int
        Channels seen at fit (time points for 2-D univariate input).

    Examples
    --------
    >>> import numpy as np
    >>> X = np.stack([np.full((2, 5), 10.0), np.full((2, 5), 30.0)])   # 2 series, 2 channels
    >>> X[:, 1] *= 0.01
    >>> scaler = ChannelScaler().fit(X)
    >>> scaler.mean_.round(6).tolist(), scaler.scale_.round(6).tolist()
    ([20.0, 0.2], [10.0, 0.1])
    >>> scaler.transform(X)[:, :, 0].round(6).tolist()
    [[-1.0, -1.0], [1.0, 1.0]]
    """

    def __init__(self, with_mean=True, with_std=True):
        self.with_mean = with_mean
        self.with_std = with_std

    _parameter_constraints: ClassVar[dict] = {"with_mean": ["boolean"], "with_std": ["boolean"]}

    def fit(self, X, y=None):
        """Learn each channel's mean and standard deviation.

        Parameters
        ----------
        X : array-like of shape (n_series, n_channels, n_timepoints)
            Training series; 2-D input is read as univariate ``(n_series, n_timepoints)``.
        y : ignored

        Returns
        -------
        self
        """
        self._validate_params()
        X3, self.n_features_in_, _ = check_series(X)
        values = X3.astype(np.float64, copy=False)
        n_channels = X3.shape[1]
        self.mean_ = values.mean(axis=(0, 2)) if self.with_mean else np.zeros(n_channels)
        spread = values.std(axis=(0, 2)) if self.with_std else np.ones(n_channels)
        self.scale_ = np.where(spread > 0, spread, 1.0)
        return self

    def transform(self, X):
        """Standardise ``X`` with the training statistics.

        Parameters
        ----------
        X : array-like of shape (n_series, n_channels, n_timepoints)
            Series with the channels seen at fit (any length).

        Returns
        -------
        ndarray of the shape of ``X`` (float32 input stays float32)
        """
        check_is_fitted(self, "scale_")
        X3, _, univariate = check_like_fit(self, X)
        scaled = (X3 - self.mean_[:, None].astype(X3.dtype)) / self.scale_[:, None].astype(
            X3.dtype
        )
        return scaled[:, 0, :] if univariate else scaled

    def inverse_transform(self, X):
        """Undo :meth:`transform`: ``X * scale_ + mean_`` per channel."""
        check_is_fitted(self, "scale_")
        X3, _, univariate = check_like_fit(self, X)
        restored = X3 * self.scale_[:, None].astype(X3.dtype) + self.mean_[:, None].astype(
            X3.dtype
        )
        return restored[:, 0, :] if univariate else restored

    # -- the deployment contract (docs/architecture.md) -------------------------------
    def inference_module(self):
        """The fitted scaling as a torch module (float32, eval, CPU): ``(x - mean_) /
        scale_`` per channel of ``(batch, n_channels, n_timepoints)``, as :meth:`transform`
        computes it on float32 input. Deployment folds it before the window model of a
        pipeline (:func:`skcontact.deployment.deployment_spec`).

        Examples
        --------
        >>> import numpy as np, torch
        >>> X = np.random.default_rng(0).normal(size=(4, 2, 5)).astype("float32")
        >>> scaler = ChannelScaler().fit(X)
        >>> with torch.no_grad():
        ...     out = scaler.inference_module()(torch.from_numpy(X)).numpy()
        >>> bool(np.array_equal(out, scaler.transform(X)))
        True
        """
        check_is_fitted(self, "scale_")
        return _channel_affine(self.mean_, self.scale_).eval()

    def fitted_state(self) -> tuple[dict, dict]:
        """``({"n_features_in_": ...}, {"mean_": ..., "scale_": ...})``: no pickle."""
        check_is_fitted(self, "scale_")
        return {"n_features_in_": int(self.n_features_in_)}, {
            "mean_": np.asarray(self.mean_), "scale_": np.asarray(self.scale_)}

    def restore_fitted_state(self, meta: dict, arrays: dict):
        """Make this scaler the one :meth:`fitted_state` described; returns self."""
        self.n_features_in_ = int(meta["n_features_in_"])
        self.mean_ = np.asarray(arrays["mean_"], dtype=np.float64)
        self.scale_ = np.asarray(arrays["scale_"], dtype=np.float64)
        return self

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.transformer_tags.preserves_dtype = ["float64", "float32"]
        return tags


def _channel_affine(mean, scale):
    """A torch module ``(x - mean) / scale`` per channel, float32 (built on first use:
    importing this module does not load torch)."""
    import torch

    class ChannelAffine(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32)[:, None])
            self.register_buffer("scale", torch.as_tensor(scale, dtype=torch.float32)[:, None])

        def forward(self, x):
            return (x - self.mean) / self.scale

        def runtime_node(self, graph, x) -> dict:
            """The deployment bundle's ``channel_affine`` node."""
            return {"op": "channel_affine", "mean": graph.array("channel.mean", self.mean),
                    "scale": graph.array("channel.scale", self.scale)}

    return ChannelAffine()
