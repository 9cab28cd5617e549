"""Confidence intervals and paired tests on contact-level predictions.

The contacts of one recording share the object, the placement, the sensor and the noise
draws, so they are not independent samples: an interval that treats them as independent
is too narrow. The bootstrap functions here resample whole recordings (``groups``) with
replacement and pool their contacts (a cluster bootstrap):

* :func:`bootstrap_accuracy` — accuracy with a percentile interval;
* :func:`bootstrap_recall` — the recall of one class with a percentile interval;
* :func:`paired_bootstrap` — the accuracy difference of two classifiers on the same
  contacts, with its interval and a two-sided bootstrap p-value (both resampled jointly);
* :func:`mcnemar` — the exact McNemar test on the contacts one classifier gets right and
  the other wrong (contacts taken as independent: a second, simpler paired test).

The resampling is vectorised: all resamples are drawn as one array of recording indices,
and each recording enters as its sums (contacts, correct contacts), so that 2,000
resamples of ~900 contacts take milliseconds, not a loop over resamples.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np
from scipy.stats import binom

__all__ = [
    "BootstrapInterval",
    "McNemarResult",
    "PairedComparison",
    "bootstrap_accuracy",
    "bootstrap_recall",
    "mcnemar",
    "paired_bootstrap",
]

# most count-matrix cells (resamples x recordings) held at once
_CHUNK_CELLS = 2_000_000


@dataclass(frozen=True)
class BootstrapInterval:
    """A statistic of contact-level predictions with its percentile bootstrap interval.

    Attributes
    ----------
    metric : str
        What was estimated: ``"accuracy"`` or ``"recall[<label>]"``.
    estimate : float
        The statistic on the data as given.
    ci_low, ci_high : float
        The interval's bounds: the ``(1 - confidence) / 2`` and ``(1 + confidence) / 2``
        quantiles of the statistic over the resamples.
    n_contacts, n_groups : int
        Contacts and recordings the statistic is computed on (for a recall: those of the
        class).
    confidence : float
        Nominal coverage of the interval.
    n_resamples : int
        Bootstrap resamples.

    Examples
    --------
    >>> result = bootstrap_accuracy([1, 1, 0, 0], [1, 1, 0, 1], [0, 0, 1, 1], random_state=0)
    >>> result.metric, result.estimate, result.n_contacts, result.n_groups
    ('accuracy', 0.75, 4, 2)
    >>> result.ci_low <= result.estimate <= result.ci_high
    True
    """

    metric: str
    estimate: float
    ci_low: float
    ci_high: float
    n_contacts: int
    n_groups: int
    confidence: float
    n_resamples: int

    def __str__(self) -> str:
        return (
            f"{self.metric} {self.estimate:.3f} [{self.ci_low:.3f}, {self.ci_high:.3f}] "
            f"({self.confidence:.0%} interval; {self.n_contacts} contacts, "
            f"{self.n_groups} recordings)"
        )


@dataclass(frozen=True)
class PairedComparison:
    """Accuracy of classifier a minus that of b on the same contacts, bootstrapped jointly.

    Attributes
    ----------
    accuracy_a, accuracy_b : float
        The two accuracies on the data as given.
    difference : float
        ``accuracy_a - accuracy_b``.
    ci_low, ci_high : float
        Percentile interval of the difference over the resamples.
    p_value : float
        Two-sided bootstrap p-value of "no difference": twice the smaller share of
        resamples with a difference <= 0 or >= 0, each share counted as
        ``(1 + count) / (1 + n_resamples)`` (never 0), at most 1.
    share_b_at_least_a : float
        Share of resamples in which b is at least as accurate as a.
    n_contacts, n_groups : int
        Contacts and recordings compared.
    confidence : float
        Nominal coverage of the interval.
    n_resamples : int
        Bootstrap resamples.

    Examples
    --------
    >>> result = paired_bootstrap([0, 1, 1, 0], [0, 1, 1, 0], [0, 1, 0, 0], [0, 0, 1, 1],
    ...                           random_state=0)
    >>> result.accuracy_a, result.accuracy_b, result.difference
    (1.0, 0.75, 0.25)
    """

    accuracy_a: float
    accuracy_b: float
    difference: float
    ci_low: float
    ci_high: float
    p_value: float
    share_b_at_least_a: float
    n_contacts: int
    n_groups: int
    confidence: float
    n_resamples: int


@dataclass(frozen=True)
class McNemarResult:
    """The exact McNemar test of two classifiers on the same contacts.

    Attributes
    ----------
    a_only : int
        Contacts classifier a gets right and b wrong.
    b_only : int
        Contacts b gets right and a wrong.
    p_value : float
        Two-sided exact p-value: ``min(1, 2 P(X <= min(a_only, b_only)))`` with
        ``X ~ Binomial(a_only + b_only, 1/2)``; 1 when no contact is discordant.
    n_contacts : int
        Contacts compared.

    Examples
    --------
    >>> mcnemar(["a", "b", "b"], ["a", "b", "a"], ["a", "a", "a"])
    McNemarResult(a_only=1, b_only=0, p_value=1.0, n_contacts=3)
    """

    a_only: int
    b_only: int
    p_value: float
    n_contacts: int


# ------------------------------------------------------------------------------ checks


def _vector(values, name: str, n: int | None = None) -> np.ndarray:
    array = np.asarray(values)
    if array.ndim != 1:
        raise ValueError(f"{name} must be 1-D (one value per contact), got shape {array.shape}")
    if array.size == 0:
        raise ValueError(f"{name} must hold at least one contact, got none")
    if n is not None and array.size != n:
        raise ValueError(
            f"{name} must hold one value per contact ({n}, as y_true), got {array.size}"
        )
    return array


def _check_options(n_resamples, confidence) -> tuple[int, float]:
    if (
        isinstance(n_resamples, (bool, np.bool_))
        or not isinstance(n_resamples, numbers.Integral)
        or n_resamples < 1
    ):
        raise ValueError(f"n_resamples must be an integer >= 1, got {n_resamples!r}")
    if (
        isinstance(confidence, (bool, np.bool_))
        or not isinstance(confidence, numbers.Real)
        or not 0 < confidence < 1
    ):
        raise ValueError(f"confidence must be a number in (0, 1), e.g. 0.95, got {confidence!r}")
    return int(n_resamples), float(confidence)


def _group_index(groups, n: int) -> tuple[np.ndarray, int]:
    """Recording of each contact as 0..n_groups-1 (sorted ids), and n_groups."""
    groups = _vector(groups, "groups", n)
    _, index = np.unique(groups, return_inverse=True)
    n_groups = int(index.max()) + 1
    if n_groups < 2:
        raise ValueError(
            "groups must name at least 2 recordings to resample, got 1: the bootstrap "
            "draws whole recordings"
        )
    return index.ravel(), n_groups


def _rng(random_state) -> np.random.Generator:
    if isinstance(random_state, (bool, np.bool_)):
        raise ValueError(f"random_state must be an int, a Generator or None, got {random_state!r}")
    try:
        return np.random.default_rng(random_state)
    except (TypeError, ValueError) as error:
        raise ValueError(
            f"random_state must be an int, a numpy Generator or None, got {random_state!r} "
            f"({error})"
        ) from None


# --------------------------------------------------------------------------- resampling


def _resampled_ratios(numerators, denominator, n_resamples, rng) -> np.ndarray:
    """``sum(num[drawn]) / sum(den[drawn])`` for ``n_resamples`` bootstrap draws.

    ``numerators`` is (n_groups, n_stats), ``denominator`` (n_groups,): per-recording sums.
    Each resample draws n_groups recordings with replacement (``drawn``, their indices)
    and pools their contacts. Returns (n_resamples, n_stats).
    """
    n_groups = denominator.size
    per_chunk = max(1, _CHUNK_CELLS // n_groups)
    out = np.empty((n_resamples, numerators.shape[1]))
    for start in range(0, n_resamples, per_chunk):
        rows = min(per_chunk, n_resamples - start)
        drawn = rng.integers(0, n_groups, size=(rows, n_groups))
        pooled = denominator[drawn].sum(axis=1)
        for j in range(numerators.shape[1]):
            out[start : start + rows, j] = numerators[drawn, j].sum(axis=1) / pooled
    return out


def _interval(values, confidence) -> tuple[float, float]:
    tail = (1 - confidence) / 2
    low, high = np.quantile(values, [tail, 1 - tail])
    return float(low), float(high)


def _bootstrap_ratio(metric, correct, index, n_groups, n_resamples, confidence, rng):
    """Cluster bootstrap of the share of ``correct`` contacts, recordings resampled."""
    numerator = np.bincount(index, weights=correct, minlength=n_groups)
    denominator = np.bincount(index, minlength=n_groups).astype(float)
    stats = _resampled_ratios(numerator[:, None], denominator, n_resamples, rng)[:, 0]
    low, high = _interval(stats, confidence)
    return BootstrapInterval(
        metric=metric,
        estimate=float(correct.mean()),
        ci_low=low,
        ci_high=high,
        n_contacts=int(correct.size),
        n_groups=n_groups,
        confidence=confidence,
        n_resamples=n_resamples,
    )


# ---------------------------------------------------------------------------- the tests


def bootstrap_accuracy(
    y_true,
    y_pred,
    groups,
    *,
    n_resamples: int = 2000,
    confidence: float = 0.95,
    random_state=None,
) -> BootstrapInterval:
    """Contact accuracy with a percentile bootstrap interval over recordings.

    Each resample draws as many recordings as there are, with replacement, and pools their
    contacts; the interval is the percentile interval of the resampled accuracies.

    Parameters
    ----------
    y_true, y_pred : array-like of shape (n_contacts,)
        True and predicted label of each contact.
    groups : array-like of shape (n_contacts,)
        Recording of each contact (for instance :attr:`ContactSet.groups
        <skcontact.datasets.ContactSet.groups>`); at least 2 recordings.
    n_resamples : int, default=2000
        Bootstrap resamples (>= 1).
    confidence : float, default=0.95
        Nominal coverage, in (0, 1).
    random_state : int, numpy.random.Generator or None
        Seed of the resampling: the same seed gives the same interval.

    Returns
    -------
    BootstrapInterval
        ``metric="accuracy"``, the accuracy, the interval and the counts.

    Examples
    --------
    >>> import numpy as np
    >>> groups = np.repeat(np.arange(40), 3)                  # 40 recordings of 3 contacts
    >>> y_true = np.zeros(120)
    >>> y_pred = np.where(np.repeat(np.arange(40) % 4 == 0, 3), 1, 0)  # 10 recordings wrong
    >>> result = bootstrap_accuracy(y_true, y_pred, groups, random_state=0)
    >>> result.estimate, result.n_contacts, result.n_groups
    (0.75, 120, 40)
    >>> bool(0.55 < result.ci_low < 0.75 < result.ci_high < 0.95)
    True
    """
    y_true = _vector(y_true, "y_true")
    y_pred = _vector(y_pred, "y_pred", y_true.size)
    index, n_groups = _group_index(groups, y_true.size)
    n_resamples, confidence = _check_options(n_resamples, confidence)
    correct = (y_true == y_pred).astype(float)
    return _bootstrap_ratio(
        "accuracy", correct, index, n_groups, n_resamples, confidence, _rng(random_state)
    )


def bootstrap_recall(
    y_true,
    y_pred,
    groups,
    *,
    label,
    n_resamples: int = 2000,
    confidence: float = 0.95,
    random_state=None,
) -> BootstrapInterval:
    """Recall of one class with a percentile bootstrap interval over its recordings.

    The recall is the share of the contacts of class ``label`` predicted as ``label``.
    Only the recordings holding contacts of that class are resampled (the others do not
    enter the recall), so that every resample has contacts of the class.

    Parameters
    ----------
    y_true, y_pred : array-like of shape (n_contacts,)
        True and predicted label of each contact.
    groups : array-like of shape (n_contacts,)
        Recording of each contact; at least 2 recordings with contacts of ``label``.
    label : object
        The class, one of the values of ``y_true``.
    n_resamples : int, default=2000
        Bootstrap resamples (>= 1).
    confidence : float, default=0.95
        Nominal coverage, in (0, 1).
    random_state : int, numpy.random.Generator or None
        Seed of the resampling.

    Returns
    -------
    BootstrapInterval
        ``metric="recall[<label>]"``; ``n_contacts`` and ``n_groups`` count the contacts
        and recordings of the class.

    Examples
    --------
    >>> y_true = ["pvc", "pvc", "pvc", "pvc", "human", "human"]
    >>> y_pred = ["pvc", "pvc", "human", "human", "human", "human"]
    >>> result = bootstrap_recall(y_true, y_pred, [0, 0, 1, 1, 2, 2], label="pvc",
    ...                           random_state=0)
    >>> result.metric, result.estimate, result.n_contacts, result.n_groups
    ('recall[pvc]', 0.5, 4, 2)
    >>> result.ci_low, result.ci_high
    (0.0, 1.0)
    """
    y_true = _vector(y_true, "y_true")
    y_pred = _vector(y_pred, "y_pred", y_true.size)
    groups = _vector(groups, "groups", y_true.size)
    n_resamples, confidence = _check_options(n_resamples, confidence)
    of_class = y_true == label
    if not of_class.any():
        present = sorted({str(v) for v in np.unique(y_true)})
        raise ValueError(f"label must be one of the classes of y_true {present}, got {label!r}")
    try:
        index, n_groups = _group_index(groups[of_class], int(of_class.sum()))
    except ValueError:
        raise ValueError(
            f"groups must name at least 2 recordings with contacts of label {label!r}, got 1"
        ) from None
    correct = (y_pred[of_class] == label).astype(float)
    return _bootstrap_ratio(
        f"recall[{label}]",
        correct,
        index,
        n_groups,
        n_resamples,
        confidence,
        _rng(random_state),
    )


def paired_bootstrap(
    y_true,
    y_pred_a,
    y_pred_b,
    groups,
    *,
    n_resamples: int = 2000,
    confidence: float = 0.95,
    random_state=None,
) -> PairedComparison:
    """Compare two classifiers' accuracy on the same contacts, recordings resampled jointly.

    Both classifiers are scored on the same resample of recordings, so the interval of
    the difference reflects only how the two disagree, not how hard the drawn recordings
    are.

    Parameters
    ----------
    y_true : array-like of shape (n_contacts,)
        True label of each contact.
    y_pred_a, y_pred_b : array-like of shape (n_contacts,)
        Predictions of classifiers a and b for the same contacts.
    groups : array-like of shape (n_contacts,)
        Recording of each contact; at least 2 recordings.
    n_resamples : int, default=2000
        Bootstrap resamples (>= 1).
    confidence : float, default=0.95
        Nominal coverage, in (0, 1).
    random_state : int, numpy.random.Generator or None
        Seed of the resampling.

    Returns
    -------
    PairedComparison
        The accuracies, their difference ``a - b`` with its percentile interval, the
        two-sided bootstrap p-value and the share of resamples where b >= a.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> groups = np.repeat(np.arange(100), 3)
    >>> y_true = rng.integers(0, 3, 300)
    >>> y_a = np.where(rng.random(300) < 0.9, y_true, (y_true + 1) % 3)   # about 90 %
    >>> y_b = np.where(rng.random(300) < 0.7, y_true, (y_true + 1) % 3)   # about 70 %
    >>> result = paired_bootstrap(y_true, y_a, y_b, groups, random_state=0)
    >>> bool(result.ci_low > 0), bool(result.p_value < 0.01)
    (True, True)
    """
    y_true = _vector(y_true, "y_true")
    y_pred_a = _vector(y_pred_a, "y_pred_a", y_true.size)
    y_pred_b = _vector(y_pred_b, "y_pred_b", y_true.size)
    index, n_groups = _group_index(groups, y_true.size)
    n_resamples, confidence = _check_options(n_resamples, confidence)
    correct = np.column_stack([y_pred_a == y_true, y_pred_b == y_true]).astype(float)
    numerators = np.stack(
        [np.bincount(index, weights=column, minlength=n_groups) for column in correct.T], 1
    )
    denominator = np.bincount(index, minlength=n_groups).astype(float)
    stats = _resampled_ratios(numerators, denominator, n_resamples, _rng(random_state))
    differences = stats[:, 0] - stats[:, 1]
    low, high = _interval(differences, confidence)
    # differences of exact ratios: treat float noise around 0 as a tie
    tie = 1e-12
    at_most = int(np.count_nonzero(differences <= tie))
    at_least = int(np.count_nonzero(differences >= -tie))
    p_value = min(1.0, 2 * (1 + min(at_most, at_least)) / (1 + n_resamples))
    accuracy_a, accuracy_b = (float(v) for v in correct.mean(axis=0))
    return PairedComparison(
        accuracy_a=accuracy_a,
        accuracy_b=accuracy_b,
        difference=accuracy_a - accuracy_b,
        ci_low=low,
        ci_high=high,
        p_value=p_value,
        share_b_at_least_a=at_most / n_resamples,
        n_contacts=int(y_true.size),
        n_groups=n_groups,
        confidence=confidence,
        n_resamples=n_resamples,
    )


def mcnemar(y_true, y_pred_a, y_pred_b) -> McNemarResult:
    """Exact McNemar test: do two classifiers err on the same contacts equally often?

    Counts the discordant contacts (a right and b wrong, a wrong and b right); under the
    null hypothesis each discordant contact is equally likely to favour either, so the
    smaller count is binomial with ``p = 1/2``. The test takes contacts as independent,
    which contacts of one recording are not: prefer :func:`paired_bootstrap` when groups
    are known, and read this one as a check.

    Parameters
    ----------
    y_true : array-like of shape (n_contacts,)
        True label of each contact.
    y_pred_a, y_pred_b : array-like of shape (n_contacts,)
        Predictions of classifiers a and b for the same contacts.

    Returns
    -------
    McNemarResult
        ``a_only``, ``b_only``, the two-sided exact p-value and the number of contacts.

    Examples
    --------
    >>> y_true = [0] * 12
    >>> y_a = [0] * 10 + [1, 1]                               # a wrong on 2 contacts
    >>> y_b = [1] * 10 + [0, 0]                               # b wrong on 10 others
    >>> result = mcnemar(y_true, y_a, y_b)
    >>> result.a_only, result.b_only, round(result.p_value, 4)   # 2 * 79 / 4096
    (10, 2, 0.0386)
    """
    y_true = _vector(y_true, "y_true")
    y_pred_a = _vector(y_pred_a, "y_pred_a", y_true.size)
    y_pred_b = _vector(y_pred_b, "y_pred_b", y_true.size)
    right_a, right_b = y_pred_a == y_true, y_pred_b == y_true
    a_only = int(np.count_nonzero(right_a & ~right_b))
    b_only = int(np.count_nonzero(right_b & ~right_a))
    n = a_only + b_only
    p_value = 1.0 if n == 0 else min(1.0, 2 * float(binom.cdf(min(a_only, b_only), n, 0.5)))
    return McNemarResult(a_only=a_only, b_only=b_only, p_value=p_value, n_contacts=y_true.size)
