"""Seeding helpers: every random process takes ``random_state``; same seed, same result."""

from __future__ import annotations

import contextlib

import numpy as np
import torch
from sklearn.utils import check_random_state


def seed_from(random_state, offset: int = 0) -> int | None:
    """An int seed from ``random_state`` (None stays None; a RandomState is drawn from).

    Examples
    --------
    >>> seed_from(7), seed_from(7, offset=1), seed_from(None)
    (7, 8, None)
    """
    if random_state is None:
        return None
    if isinstance(random_state, (int, np.integer)) and not isinstance(random_state, bool):
        return (int(random_state) + offset) % (2**32)
    return int(check_random_state(random_state).randint(2**31)) + offset


@contextlib.contextmanager
def seeded(seed: int | None):
    """Seed torch's and numpy's global generators inside the block, then restore them.

    Code that draws from the global generators (skorch's shuffling and validation split,
    dropout, weight initialisation) becomes reproducible without leaking the seed into the
    caller's random streams. ``seed=None`` leaves everything untouched.

    Examples
    --------
    >>> import torch
    >>> with seeded(0):
    ...     a = torch.rand(1)
    >>> with seeded(0):
    ...     b = torch.rand(1)
    >>> bool(a == b)
    True
    """
    if seed is None:
        yield
        return
    numpy_state = np.random.get_state()  # noqa: NPY002 - the global stream is the point
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        np.random.seed(seed % (2**32))  # noqa: NPY002
        try:
            yield
        finally:
            np.random.set_state(numpy_state)  # noqa: NPY002
