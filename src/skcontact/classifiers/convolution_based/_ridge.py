"""The default heads' ridge: scikit-learn's ``RidgeClassifierCV`` fitted in the space of
the samples when there are more features than samples (10,000 to 50,000 convolution
features of a few hundred contacts)."""

from __future__ import annotations

import numpy as np
from sklearn.linear_model import RidgeClassifierCV
from sklearn.utils import check_array

#: Fewest features per sample for which :class:`GramRidgeClassifierCV` takes its shortcut:
#: it saves a pass over ``X`` per penalty and pays a fixed ~20 ms (scikit-learn's fit on
#: the n × n matrix). Measured on one thread of a loaded 2-core machine, 255 contacts:
#: 9,996 MiniRocket features (39 per sample) 72 ms against scikit-learn's 128 ms; 3,072
#: Hydra features (12 per sample) 45 ms against 35 ms.
MIN_FEATURES_PER_SAMPLE = 16


class GramRidgeClassifierCV(RidgeClassifierCV):
    """``RidgeClassifierCV`` (efficient leave-one-out choice of the penalty), the same
    choice and coefficients computed through the samples' Gram matrix when ``X`` has many
    more columns than rows (:data:`MIN_FEATURES_PER_SAMPLE` per row or more).

    scikit-learn's Gram path eigendecomposes the centred ``X Xᵀ``, then computes the
    coefficients ``Xᵀ c`` for every penalty of ``alphas``: one pass over ``X`` each, most
    of a fit of 255 × 50,000 features. Here ``X Xᵀ = U S Uᵀ`` is decomposed once and
    ``RidgeClassifierCV`` itself is fitted on the ``n × r`` matrix ``U S^½`` (``r``: the
    eigenvalues above ``n · eps`` of the largest), which has the same Gram matrix, centred
    or not — and so the same leave-one-out errors for every penalty and the same choice —
    and the coefficients come back through ``V = Xᵀ U S^-½`` (``X = U S^½ Vᵀ``) in one
    pass. The fitted attributes are ``RidgeClassifierCV``'s (float32 coefficients for
    float32 ``X``, as there); they agree with its own fit to rounding (the decision values of
    the benchmark's 900 contacts within 1e-6 of their largest for float32 features, 1e-10
    for float64), the decisions with its decisions.

    Any other case — fewer features per sample, a sparse or non-array ``X``, ``cv`` set,
    fit parameters — is ``RidgeClassifierCV``'s own fit.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.linear_model import RidgeClassifierCV
    >>> rng = np.random.default_rng(0)
    >>> X, y = rng.normal(size=(40, 1000)), np.repeat(["a", "b"], 20)
    >>> X[y == "b", :5] += 1.0
    >>> ours = GramRidgeClassifierCV(alphas=np.logspace(-3, 3, 10)).fit(X, y)
    >>> theirs = RidgeClassifierCV(alphas=np.logspace(-3, 3, 10)).fit(X, y)
    >>> bool(ours.alpha_ == theirs.alpha_), bool(np.allclose(ours.coef_, theirs.coef_))
    (True, True)
    """

    def fit(self, X, y, sample_weight=None, **params):
        """Fit as ``RidgeClassifierCV.fit``; through the Gram matrix for a dense ``X`` of
        many more columns than rows (see the class docstring)."""
        if (params or self.cv is not None or not isinstance(X, np.ndarray) or X.ndim != 2
                or X.shape[1] < MIN_FEATURES_PER_SAMPLE * X.shape[0]):
            return super().fit(X, y, sample_weight=sample_weight, **params)
        original = X.dtype if X.dtype in (np.float32, np.float64) else np.float64
        X = check_array(X, dtype=np.float64, order="C", input_name="X")
        n_samples, n_features = X.shape
        eigenvalues, vectors = np.linalg.eigh(X @ X.T)
        kept = eigenvalues > eigenvalues[-1] * n_samples * np.finfo(np.float64).eps
        root = np.sqrt(eigenvalues[kept])
        vectors = vectors[:, kept]
        super().fit(vectors * root, y, sample_weight=sample_weight)
        # coefficients of U S^½ times Vᵀ = S^-½ Uᵀ X
        coef = ((vectors / root) @ np.atleast_2d(self.coef_).T).T @ X
        self.coef_ = coef.reshape((*self.coef_.shape[:-1], n_features)).astype(
            original, copy=False)
        self.intercept_ = np.asarray(self.intercept_).astype(original, copy=False)
        self.n_features_in_ = n_features
        return self
