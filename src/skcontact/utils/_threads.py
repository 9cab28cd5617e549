"""How many CPU threads torch uses: the package's one policy.

* **One fit alone** uses every core: torch's own default (its intra-op threads = the
  physical cores), which skcontact leaves as it is.
* **Several fits at once** get one thread each (cores / workers): scikit-learn's
  ``GridSearchCV(n_jobs=k)`` runs fits in joblib's worker processes, which joblib starts
  with ``OMP_NUM_THREADS = cores // k`` (torch reads it), and
  :func:`skcontact.tuning.tune` gives each of its ``n_workers`` processes
  :func:`threads_per_worker`. Nothing oversubscribes the cores.
* **Real-time inference** runs one window at a time: one thread, set only around each
  prediction (:class:`~skcontact.export.TorchBackend`), not for the whole process.
* Every command takes ``--threads``; the benchmark scripts default to one thread per fit,
  so that their timings on a shared machine stay comparable.

Examples
--------
>>> import torch
>>> before = torch.get_num_threads()
>>> with torch_threads(1):
...     torch.get_num_threads()
1
>>> torch.get_num_threads() == before
True
"""

from __future__ import annotations

import contextlib
import os

from ._validation import check_int


def check_threads(n_threads, name: str = "n_threads") -> int | None:
    """``n_threads`` as an int >= 1, or None (leave torch's setting), else ValueError.

    Examples
    --------
    >>> check_threads(2), check_threads(None)
    (2, None)
    """
    return None if n_threads is None else check_int(n_threads, name, minimum=1)


def threads_per_worker(n_workers: int) -> int:
    """Threads each of ``n_workers`` concurrent fits gets: the cores shared out, at least 1.

    Examples
    --------
    >>> threads_per_worker(10 ** 6)
    1
    """
    return max(1, (os.cpu_count() or 1) // check_int(n_workers, "n_workers", minimum=1))


@contextlib.contextmanager
def torch_threads(n_threads):
    """Use ``n_threads`` torch intra-op threads inside the block, then restore the setting
    (None: leave it as it is).

    Examples
    --------
    >>> import torch
    >>> with torch_threads(1):
    ...     torch.get_num_threads()
    1
    """
    import torch

    n_threads = check_threads(n_threads)
    previous = torch.get_num_threads()
    if n_threads is not None and n_threads != previous:
        torch.set_num_threads(n_threads)
    try:
        yield
    finally:
        if torch.get_num_threads() != previous:
            torch.set_num_threads(previous)
