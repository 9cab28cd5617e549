"""A progress bar on stderr for long loops (simulation, reading bags)."""

from __future__ import annotations

import sys


def progress_bar(iterable, total: int, desc: str, *, enabled: bool = True, unit: str = "it"):
    """``iterable`` with a tqdm bar on stderr (count, rate and time left), or ``iterable``
    itself when ``enabled`` is false.

    Examples
    --------
    >>> list(progress_bar(range(3), 3, "counting", enabled=False))
    [0, 1, 2]
    """
    if not enabled:
        return iterable
    from tqdm.auto import tqdm

    return tqdm(iterable, total=total, desc=desc, unit=unit, file=sys.stderr)
