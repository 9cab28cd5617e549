"""The Learn-then-Test arithmetic of the package's risk-controlled rules.

Learn-then-Test (Angelopoulos et al. 2021) certifies rules of a grid fixed before the
calibration data are seen: each rule's empirical risk (a loss in [0, 1], averaged with
recordings as the unit: :func:`recording_risks`) gives a Hoeffding-Bentkus p-value of
"its expected loss exceeds alpha" (:func:`risk_p_values`, MAPIE's), and fixed-sequence
testing from the safest rule on (:func:`fixed_sequence`) keeps the family-wise error rate
at most delta: with probability at least 1 - delta, every rule it accepts has an expected
loss of at most alpha. :func:`risk_upper_bound` is the matching upper confidence bound.

:class:`~skcontact.safety.RecallGuarantee` (the loss: a recording's fraction of
target-class contacts missed) and :class:`skcontact.cascade.ExitCascade` (a recording's
fraction of contacts the early exits get wrong and the last exit right) share them.
"""

from __future__ import annotations

import numpy as np
from mapie.risk_control import control_fwer
from mapie.risk_control.methods import compute_hoeffding_bentkus_p_value

__all__ = ["fixed_sequence", "recording_risks", "risk_p_values", "risk_upper_bound"]


def risk_p_values(risks, n_units: int, alpha: float, *, binary: bool) -> np.ndarray:
    """Hoeffding-Bentkus p-values (MAPIE's) of "the expected loss exceeds ``alpha``", one
    per empirical risk (the mean over ``n_units`` recordings of a loss in [0, 1]).
    ``binary`` when every unit's loss is 0 or 1 (one contact each).

    Examples
    --------
    >>> round(float(risk_p_values([0.0], 45, 0.05, binary=True)[0]), 4)  # 0.95 ** 45
    0.0994
    """
    # MAPIE's Bentkus term takes ceil(n * rate): 7 misses in 100 give 7.000000000000001
    # and so the tail of 8. The counts are integers: round n * rate to 1e-9 first.
    n = int(n_units)
    rates = np.maximum(np.round(np.asarray(risks, dtype=float) * n, 9) / n - 1e-12, 0.0)
    return compute_hoeffding_bentkus_p_value(rates, n, alpha, binary=binary)[:, 0]


def recording_risks(losses, recordings) -> tuple[np.ndarray, int, bool]:
    """The empirical risk of each row of ``losses`` with recordings as the unit.

    Parameters
    ----------
    losses : array-like of shape (n_rules, n_contacts)
        The loss in [0, 1] of each contact under each rule (threshold) tested.
    recordings : array-like of shape (n_contacts,)
        Recording of each contact.

    Returns
    -------
    risks : ndarray of shape (n_rules,)
        The mean over recordings of each recording's mean loss.
    n_units : int
        The recordings.
    binary : bool
        Whether every recording holds one contact (its loss is then 0 or 1 when the
        contact losses are).

    Examples
    --------
    >>> risks, n, binary = recording_risks([[0, 1, 1, 0], [0, 0, 0, 0]], [0, 0, 1, 2])
    >>> risks.tolist(), n, binary
    ([0.5, 0.0], 3, False)
    """
    losses = np.asarray(losses, dtype=float)
    units, unit_of = np.unique(np.asarray(recordings), return_inverse=True)
    sizes = np.bincount(unit_of)
    per_unit = np.stack([np.bincount(unit_of, weights=row, minlength=len(units))
                         for row in losses]) / sizes
    return per_unit.mean(axis=1), len(units), bool(np.all(sizes == 1))


def fixed_sequence(p_values, delta: float) -> int:
    """The last index that fixed-sequence testing rejects at level ``delta``: the tests run
    in the order given (fixed before the data are seen, the safest first) and stop at the
    first p-value above ``delta``; -1 when the first is. The family-wise error rate is then
    at most ``delta``.

    Examples
    --------
    >>> fixed_sequence([0.01, 0.02, 0.5, 0.01], 0.1), fixed_sequence([0.2, 0.01], 0.1)
    (1, -1)
    """
    valid = control_fwer(np.asarray(p_values, dtype=float), delta,
                         fwer_method="fixed_sequence")
    return int(np.max(valid)) if len(valid) else -1


def risk_upper_bound(risk: float, n_units: int, confidence: float, binary: bool) -> float:
    """The smallest level a whose Hoeffding-Bentkus p-value at the empirical ``risk`` is
    at most 1 - ``confidence``: an upper confidence bound on the expected loss
    (bisection; p-values decrease as a grows).

    Examples
    --------
    >>> round(risk_upper_bound(0.0, 22, 0.9, binary=True), 4)   # 1 - 0.1 ** (1 / 22)
    0.0994
    """
    low, high = float(risk), 1.0
    for _ in range(60):
        middle = (low + high) / 2
        p = risk_p_values([risk], n_units, middle, binary=binary)
        low, high = (low, middle) if p[0] <= 1.0 - confidence else (middle, high)
    return high

