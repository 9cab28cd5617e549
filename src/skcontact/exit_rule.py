"""The stopping rule of an exit cascade: which exit decides a contact, and what.

:class:`ExitRule` is the one arithmetic of :class:`~skcontact.cascade.ExitCascade`'s
decisions, offline (:meth:`ExitRule.decide`: every exit's probabilities at once) and
online (:meth:`ExitRule.resolve`: one exit's result at a time, as
:class:`~skcontact.deployment.StreamingClassifier` and the deployment bundle's runtimes
feed it). Both call :meth:`ExitRule.choice`, so they cannot disagree.

Exits k = 0 … K-1 decide at increasing times; exit k's result is a probability vector
``p_k`` (its vote's scores). An early exit (k < K-1) stops with ``a = argmax(p_k)`` (the
first maximum) when ``max(p_k) >= threshold`` and, with a guard, ``a`` is the target
class or ``p_k[target] < guard_threshold``; otherwise the contact goes on to exit k+1.
The last exit always decides: the target class when ``p[target] >= guard_threshold``
(with a guard), else ``argmax(p)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np

__all__ = ["ExitRule"]


@dataclass(frozen=True)
class ExitRule:
    """The rule that resolves a cascade's exits in order.

    Parameters
    ----------
    threshold : float, default=inf
        λ: an early exit stops when its top probability reaches it (``inf``: never stop
        early).
    guard_threshold : float or None, default=None
        τ in (0, 1): an early exit decides a class other than the target only while the
        target's probability is below τ; the last exit decides the target from τ on.
        None: no guard.
    target_index : int or None, default=None
        The target class's column; given exactly when ``guard_threshold`` is.

    Examples
    --------
    >>> import numpy as np
    >>> proba = np.array([[[0.95, 0.05], [0.6, 0.4]], [[0.2, 0.8], [0.3, 0.7]]])
    >>> [a.tolist() for a in ExitRule(0.9).decide(proba)]
    [[0, 1], [0, 1]]
    >>> [a.tolist() for a in ExitRule(0.9, 0.01, 1).decide(proba)]
    [[1, 1], [1, 1]]

    One exit at a time (a stream): -1 goes on to the next exit.

    >>> rule = ExitRule(0.9)
    >>> rule.resolve(np.array([0.6, 0.4]), 0, 2), rule.resolve(np.array([0.3, 0.7]), 1, 2)
    (-1, 1)
    """

    threshold: float = math.inf
    guard_threshold: float | None = None
    target_index: int | None = None

    def __post_init__(self):
        threshold = self.threshold
        if isinstance(threshold, bool) or not isinstance(threshold, Real) or \
                not threshold > 0:
            raise ValueError(f"threshold must be a number > 0 (inf: never stop early), got "
                             f"{threshold!r}")
        guard, target = self.guard_threshold, self.target_index
        if guard is not None and (isinstance(guard, bool) or not isinstance(guard, Real)
                                  or not 0 < guard < 1):
            raise ValueError(f"guard_threshold must be None or in (0, 1), got {guard!r}")
        if (guard is None) != (target is None) or (target is not None and (
                isinstance(target, bool) or not isinstance(target, Integral) or target < 0)):
            raise ValueError(f"target_index must be a class index >= 0 exactly when "
                             f"guard_threshold is set, got guard_threshold={guard!r} and "
                             f"target_index={target!r}")

    def choice(self, proba, last: bool) -> np.ndarray:
        """The class index an exit decides for each row of ``proba``, -1 where the
        contact goes on (never at the last exit).

        Parameters
        ----------
        proba : ndarray of shape (..., n_classes)
            The exit's probabilities.
        last : bool
            Whether the exit is the last one.

        Returns
        -------
        ndarray of int of shape proba.shape[:-1]
        """
        proba = np.asarray(proba, dtype=float)
        argmax = proba.argmax(axis=-1)  # the first maximum
        guard, target = self.guard_threshold, self.target_index
        if last:
            if guard is not None:
                argmax[proba[..., target] >= guard] = target
            return argmax
        stops = proba.max(axis=-1) >= self.threshold
        if guard is not None:
            stops &= (argmax == target) | (proba[..., target] < guard)
        return np.where(stops, argmax, -1)

    def decide(self, proba) -> tuple[np.ndarray, np.ndarray]:
        """The exit and the class (column) each contact is decided at (offline).

        Parameters
        ----------
        proba : array-like of shape (n_exits, n_contacts, n_classes)
            Each exit's probabilities.

        Returns
        -------
        exits, labels : ndarray of int of shape (n_contacts,)
        """
        proba = np.asarray(proba, dtype=float)
        n_exits = len(proba)
        choices = np.stack([self.choice(p, k == n_exits - 1) for k, p in enumerate(proba)])
        exits = np.argmax(choices >= 0, axis=0)
        return exits, choices[exits, np.arange(proba.shape[1])]

    def resolve(self, proba, k: int, n_exits: int) -> int:
        """The class index exit ``k`` of ``n_exits`` decides on its result ``proba``
        (n_classes,), -1 to go on to exit k+1 (online)."""
        return int(self.choice(np.asarray(proba)[np.newaxis], k == n_exits - 1)[0])
