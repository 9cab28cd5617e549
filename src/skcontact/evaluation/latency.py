"""Decision latency: the time one window prediction takes, and onset to decision."""

from __future__ import annotations

import time

import numpy as np
from sklearn.utils.validation import check_is_fitted

from ..utils import check_int, check_threads, torch_threads


def _decision_window(clf, X) -> np.ndarray:
    """The first voting window of the first contact of ``X``, shape (1, C, L)."""
    return np.array(clf.decision_windows(np.asarray(X)[:1])[0, :1])


def median_call_ms(function, inputs, n_repeats=50, warmup=5, threads=None) -> float:
    """Median wall time of ``function(input)`` over repeated calls, in ms.

    Call ``k`` (from 0) takes ``inputs[k % len(inputs)]``; the ``warmup`` untimed calls
    before take ``inputs[0]``. One way to time a call, for :func:`model_time_ms` and the
    benchmarks alike.

    Parameters
    ----------
    function : callable
        Called with one argument.
    inputs : sequence
        The arguments, cycled through (one element: the same input every call).
    n_repeats : int, default=50
        Timed calls; the median is returned.
    warmup : int, default=5
        Untimed calls first (lazy initialisation, caches, JIT).
    threads : int or None, default=None
        torch threads during the measurement (restored afterwards); None leaves them.

    Examples
    --------
    >>> from skcontact.evaluation import median_call_ms
    >>> seen = []
    >>> median_call_ms(seen.append, [1, 2, 3], n_repeats=4, warmup=1) < 100
    True
    >>> seen
    [1, 1, 2, 3, 1]
    """
    n_repeats = check_int(n_repeats, "n_repeats", minimum=1)
    warmup = check_int(warmup, "warmup", minimum=0)
    if len(inputs) == 0:
        raise ValueError("inputs must hold at least one argument for function, got none")
    times = []
    with torch_threads(check_threads(threads, "threads")):
        for _ in range(warmup):
            function(inputs[0])
        for k in range(n_repeats):
            argument = inputs[k % len(inputs)]
            start = time.perf_counter()
            function(argument)
            times.append(time.perf_counter() - start)
    return float(np.median(times) * 1000.0)


def model_time_ms(clf, X, n_repeats=50, warmup=5, threads=1) -> float:
    """Median wall time of one window prediction (batch of 1), in ms.

    This is ``Δ_model`` of the paper: the fitted estimator classifies a single window, as
    a streaming classifier does every ``stride`` samples. The estimator's
    ``predict_proba`` is timed when it has one, else ``predict``; torch runs with
    ``threads`` threads meanwhile (a real-time loop keeps to one core; on a busy machine
    several threads contend for it).

    Parameters
    ----------
    clf : fitted ContactClassifier
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
        Contact segments; the first voting window of the first one is used.
    n_repeats : int, default=50
        Timed calls; the median is returned.
    warmup : int, default=5
        Untimed calls first (lazy initialisation, caches, JIT).
    threads : int or None, default=1
        torch threads during the measurement (restored afterwards); None leaves them.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import model_time_ms
    >>> X = np.zeros((4, 3, 100), dtype="float32"); y = ["a", "b", "a", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> model_time_ms(clf, X, n_repeats=5) < 100
    True
    """
    check_is_fitted(clf, "estimator_")
    estimator = clf.estimator_
    method = getattr(estimator, "predict_proba", None) or estimator.predict
    return median_call_ms(method, [_decision_window(clf, X)], n_repeats, warmup, threads)


def decision_latency(clf, X, n_repeats=50) -> dict:
    """Decision latency of a fitted contact classifier, split into data and model time.

    ``data_ms = offset_ms + (N_p - 1) · stride · 1000 / sampling_rate`` is the time after
    the onset at which the last voting window is complete; ``model_ms`` the measured time
    of one window prediction (:func:`model_time_ms`). The paper's estimate
    ``N_p · 3 · 5 ms + Δ_model`` counts a full stride per prediction instead.

    Returns
    -------
    dict
        ``data_ms``, ``model_ms`` and ``latency_ms`` (their sum).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import decision_latency
    >>> X = np.zeros((4, 3, 100), dtype="float32"); y = ["a", "b", "a", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> decision_latency(clf, X, n_repeats=3)["data_ms"]
    225.0
    """
    data_ms = clf.decision_latency_ms()
    model_ms = model_time_ms(clf, X, n_repeats=n_repeats)
    return {"data_ms": data_ms, "model_ms": model_ms, "latency_ms": data_ms + model_ms}
