"""Decision latency: the time one window prediction takes, onset to decision, and the
compute of each prediction in a streaming replay."""

from __future__ import annotations

import gc
import time
from dataclasses import dataclass

import numpy as np
from sklearn.utils.validation import check_is_fitted

from ..deployment import StreamingClassifier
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


@dataclass(frozen=True)
class StreamedCompute:
    """What :func:`streamed_compute` measured: the compute time of every prediction of a
    :class:`~skcontact.deployment.StreamingClassifier` replaying contacts, its
    :class:`~skcontact.deployment.Decision` per contact, the backend it ran on and the
    stream itself.

    Examples
    --------
    >>> run = StreamedCompute(np.array([0.2, 0.3, 0.9]), [], "torch", None)
    >>> [round(v, 2) for v in run.percentiles((50, 100))]
    [0.3, 0.9]
    """

    times_ms: np.ndarray
    decisions: list
    backend: str
    stream: object

    @property
    def labels(self) -> np.ndarray:
        """Each replayed contact's decided label (None where it abstained)."""
        return np.array([d.label for d in self.decisions], dtype=object)

    def percentiles(self, q=(50, 99, 100)) -> tuple[float, ...]:
        """Percentiles ``q`` of the per-prediction compute times, in ms."""
        return tuple(float(v) for v in np.percentile(self.times_ms, q))


def streamed_compute(model, X, backend="auto", n_threads=1) -> StreamedCompute:
    """Replay contacts sample by sample through a streaming classifier and time it.

    Every prediction inside ``update`` is timed (window copy, backend call, vote: the
    stream's compute log), with Python's garbage collector frozen meanwhile, as a
    real-time loop would run it; the stream is built (and its backend exported) before.

    Parameters
    ----------
    model : fitted contact classifier
        Anything :class:`~skcontact.deployment.StreamingClassifier` takes.
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
        Contact segments, replayed one after the other.
    backend : str or callable, default="auto"
        The streaming backend (see :func:`~skcontact.deployment.make_backend`).
    n_threads : int or None, default=1
        Inference threads.

    Returns
    -------
    StreamedCompute

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> X = np.zeros((4, 3, 100), dtype="float32"); y = ["a", "b", "a", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> run = streamed_compute(clf, X, backend="estimator")
    >>> [str(v) for v in run.labels], run.backend, len(run.times_ms) == 4 * clf.vote_.n_predictions
    (['a', 'a', 'a', 'a'], 'estimator', True)
    """
    stream = StreamingClassifier(model, backend=backend, n_threads=n_threads)
    stream.compute_times_ms()
    gc.collect()
    gc.freeze()
    try:
        decisions = stream.replay_contacts(X)
    finally:
        gc.unfreeze()
    # a cascade's stream holds one backend per exit
    backends = stream.backend if isinstance(stream.backend, tuple) else (stream.backend,)
    names = dict.fromkeys(getattr(b, "name", type(b).__name__) for b in backends)
    return StreamedCompute(stream.compute_times_ms(), decisions, ", ".join(names), stream)
