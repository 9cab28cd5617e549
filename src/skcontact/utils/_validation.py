"""Input checks shared by the estimators: contact segments and windows as 3-D float arrays."""

from __future__ import annotations

import numbers

import numpy as np
from scipy.sparse import issparse
from sklearn.utils import check_array


def check_series(
    X, *, name: str = "X", dtype=(np.float32, np.float64)
) -> tuple[np.ndarray, int, bool]:
    """Validate time-series input and return it as 3-D ``(n, n_channels, n_timepoints)``.

    A 2-D array ``(n, n_timepoints)`` is read as univariate series (sktime's numpy2D
    convention) and becomes ``(n, 1, n_timepoints)``. NaN and inf are rejected; float32
    and float64 are kept, other numeric types (float16, integers, booleans, object arrays
    of numbers) are converted. Any memory layout is accepted (views, Fortran order,
    negative strides); the result may be a view of ``X``.

    Returns
    -------
    X3 : ndarray of shape (n, n_channels, n_timepoints)
    n_features : int
        Size of the input's axis 1 (``n_features_in_`` in scikit-learn's sense): channels
        of 3-D input, time points of 2-D input.
    univariate : bool
        Whether the input was 2-D.

    Raises
    ------
    TypeError
        If ``X`` is None, holds strings or bytes, or objects that are not numbers, or is
        a sparse matrix.
    ValueError
        If ``X`` is not rectangular, holds NaN, inf or complex numbers, is empty (no
        samples, channels or time points), or has fewer than 2 or more than 3 dimensions.

    Examples
    --------
    >>> X, n_features, univariate = check_series([[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]])
    >>> X.shape, n_features, univariate
    ((1, 2, 3), 2, False)
    """
    if X is None:
        raise TypeError(
            f"{name} must be an array of shape (n_samples, n_channels, n_timepoints), got None"
        )
    if not issparse(X):
        try:
            array = np.asarray(X)
        except (TypeError, ValueError) as error:
            raise ValueError(
                f"{name} cannot be read as an array of equal-length series: {error}"
            ) from None
        if array.dtype.kind in "USV":
            raise TypeError(
                f"{name} must hold numbers, got an array of dtype {array.dtype.str!r} "
                "(strings or bytes): convert it to floats first"
            )
        if array.dtype.kind == "O":
            try:
                array = array.astype(np.float64)
            except (TypeError, ValueError) as error:
                raise TypeError(f"{name} must hold numbers: {error}") from None
        if array.ndim == 0:
            raise TypeError(
                f"{name} must be an array of shape (n_samples, n_channels, n_timepoints), got "
                f"the scalar {array.item()!r}"
            )
        if array.shape[0] == 0:
            raise ValueError(
                f"{name} is empty: found array with 0 sample(s) (shape={array.shape}) while "
                "a minimum of 1 is required"
            )
        X = array
    X = check_array(
        X,
        allow_nd=True,
        ensure_2d=False,
        dtype=list(dtype),
        ensure_all_finite=True,
        ensure_min_samples=1,
        ensure_min_features=1,
        input_name=name,
    )
    if X.ndim == 2:
        return X[:, np.newaxis, :], X.shape[1], True
    if X.ndim != 3:
        raise ValueError(
            f"{name} must be a 3-D array (n_samples, n_channels, n_timepoints) or a 2-D "
            f"array of univariate series (n_samples, n_timepoints); got {X.ndim} dimension(s) "
            f"with shape {X.shape}. Reshape your data, e.g. X[np.newaxis] for a single series"
        )
    if X.shape[1] < 1:
        raise ValueError(
            f"{name} has no channels (shape {X.shape}): expected (n_samples, n_channels >= 1, "
            "n_timepoints)"
        )
    if X.shape[2] < 1:
        raise ValueError(f"{name} has no time points (shape {X.shape})")
    return X, X.shape[1], False


def check_int(value, name: str, *, minimum: int | None = None) -> int:
    """Return ``value`` as int if it is integral (and ``>= minimum``), else raise ValueError.

    Examples
    --------
    >>> check_int(3, "n_kernels", minimum=1)
    3
    >>> check_int(0, "n_kernels", minimum=1)
    Traceback (most recent call last):
    ...
    ValueError: n_kernels must be >= 1, got 0
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    return int(value)


def check_choice(value, name: str, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise ValueError.

    Examples
    --------
    >>> check_choice("hard", "kind", ("hard", "soft"))
    'hard'
    """
    if value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")
    return value


def check_like_fit(estimator, X, *, shape: bool = False) -> tuple[np.ndarray, int, bool]:
    """:func:`check_series`, then the channel count (and with ``shape`` the whole series
    shape) compared with what ``estimator`` saw at fit (``n_features_in_``,
    ``input_shape_``); an estimator without ``n_features_in_`` accepts any.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> clf = DummyClassifier()
    >>> clf.n_features_in_ = 2
    >>> check_like_fit(clf, np.zeros((4, 2, 10)))[1]
    2
    """
    X3, n_features, univariate = check_series(X)
    name = type(estimator).__name__
    fitted = getattr(estimator, "n_features_in_", n_features)
    if n_features != fitted:
        raise ValueError(
            f"X has {n_features} features, but {name} is expecting {fitted} features as "
            "input (axis 1: channels of 3-D (n, n_channels, n_timepoints) input, time "
            "points of 2-D univariate input)"
        )
    if shape and X3.shape[1:] != estimator.input_shape_:
        raise ValueError(
            f"X has series of shape (n_channels, n_timepoints) = {X3.shape[1:]}, but {name} "
            f"was fitted on {estimator.input_shape_}"
        )
    return X3, n_features, univariate


def check_labels(y, n_samples: int, unit: str = "samples") -> np.ndarray:
    """``y`` as a 1-D array of classification targets, one per sample of ``X``.

    Examples
    --------
    >>> check_labels(["a", "b"], 2).tolist()
    ['a', 'b']
    """
    from sklearn.utils.multiclass import check_classification_targets
    from sklearn.utils.validation import column_or_1d

    y = column_or_1d(y, warn=True)
    if len(y) != n_samples:
        raise ValueError(f"X holds {n_samples} {unit} but y holds {len(y)} labels")
    check_classification_targets(y)
    return y


def check_two_classes(classes) -> None:
    """ValueError unless ``classes`` holds at least two classes.

    Examples
    --------
    >>> check_two_classes(["a"])
    Traceback (most recent call last):
    ...
    ValueError: y holds only 1 class ['a']: classification needs at least 2 classes
    """
    if len(classes) < 2:
        raise ValueError(
            f"y holds only 1 class {np.asarray(classes).tolist()}: classification needs at "
            "least 2 classes"
        )


def known_label_accuracy(estimator, X, y, sample_weight=None, unit: str = "samples") -> float:
    """Accuracy of ``estimator.predict(X)`` on ``y`` (the estimators' ``score``).

    Labels never seen at fit count as wrong predictions, as in scikit-learn's ``score``
    (so that ``cross_validate`` and searches get a number, not NaN), with a UserWarning
    naming them. The caller checks that ``estimator`` is fitted.

    Examples
    --------
    >>> from sklearn.dummy import DummyClassifier
    >>> clf = DummyClassifier(strategy="most_frequent").fit([[0], [0], [0]], [1, 1, 0])
    >>> known_label_accuracy(clf, [[0], [0]], [1, 0])
    0.5
    """
    import warnings

    from sklearn.metrics import accuracy_score
    from sklearn.utils.validation import column_or_1d

    y = column_or_1d(y, warn=True)
    unseen = np.setdiff1d(np.unique(y), estimator.classes_)
    if unseen.size:
        warnings.warn(
            f"y contains labels {unseen.tolist()} that were not seen at fit "
            f"({type(estimator).__name__}.classes_ = {np.asarray(estimator.classes_).tolist()})"
            f": their {int(np.isin(y, unseen).sum())} {unit} count as wrong predictions",
            UserWarning,
            stacklevel=3,
        )
    y_pred = estimator.predict(X)
    if len(y) != len(y_pred):
        raise ValueError(f"X holds {len(y_pred)} {unit} but y holds {len(y)} labels")
    return float(accuracy_score(y, y_pred, sample_weight=sample_weight))


class WindowClassifierMixin:
    """What every window classifier shares (the sktime / random-kernel baselines and the
    skorch networks): ``score`` that counts labels unseen at fit as wrong, and tags
    (non-deterministic without ``random_state``, no NaN). Fitted classifiers hold
    ``input_shape_``; put the mixin before the scikit-learn or skorch base.

    Examples
    --------
    >>> from sklearn.base import BaseEstimator, ClassifierMixin
    >>> class Constant(WindowClassifierMixin, ClassifierMixin, BaseEstimator):
    ...     def __init__(self, random_state=None):
    ...         self.random_state = random_state
    >>> Constant().__sklearn_tags__().non_deterministic
    True
    """

    def score(self, X, y, sample_weight=None) -> float:
        """Accuracy on ``X``, ``y``; labels never seen at fit count as wrong
        (with a UserWarning), as in scikit-learn."""
        from sklearn.utils.validation import check_is_fitted

        check_is_fitted(self, "input_shape_")
        return known_label_accuracy(self, X, y, sample_weight)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.non_deterministic = self.random_state is None
        tags.input_tags.allow_nan = False
        return tags
