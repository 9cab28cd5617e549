"""One decision schedule inside a stream: its windows over the shared ring buffer, its
vote and its backend (:class:`~skcontact.deployment.StreamingClassifier` runs one for a
contact classifier, one per exit for a cascade)."""

from __future__ import annotations

import numpy as np
from sklearn.base import clone

from ._export import make_backend


class StreamExit:
    """The windows of one :class:`~skcontact.deployment.DeploymentSpec`'s decision
    schedule in a stream, the running vote over them and the backend that predicts them.

    The stream owns the ring buffer (``2 * capacity`` rows, each sample written twice);
    this object holds a view of every window the ring can hold and the model input it
    copies a window into, made once, so predicting allocates no arrays in numpy.

    Parameters
    ----------
    spec : DeploymentSpec
        The schedule (length, offset, step, n_windows), the vote and the classes.
    backend : callable
        ``backend(x)`` on float32 ``(1, n_channels, length)``.
    ring : ndarray of shape (2 * capacity, n_channels)
        The stream's ring buffer.

    Attributes
    ----------
    length, offset, stride, n_windows : int
        The schedule in samples.
    vote : SequentialVote
        The vote of the current contact.
    next_end : int
        Stream position at which the next window ends (exclusively).
    n_seen : int
        Windows of the current contact reached so far (predicted or not).
    problem : str or None
        Why a window of the current contact could not be predicted (``"history"``,
        ``"bad sample in window"``, ``"model output not finite"``); the later windows are
        then not predicted.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> X, y = np.zeros((4, 3, 100), dtype="float32"), ["human", "pvc", "pvc", "pvc"]
    >>> spec = ContactClassifier(estimator=DummyClassifier()).fit(X, y).deployment_spec()
    >>> exit_ = StreamExit(spec, spec.window_proba, np.zeros((2 * 41, 3), "float32"))
    >>> exit_.start(onset=40); exit_.next_end, exit_.reach, exit_.span
    (43, -37, 45)
    """

    def __init__(self, spec, backend, ring: np.ndarray):
        schedule = spec.schedule
        self.spec = spec
        self.length, self.offset = int(schedule.length), int(schedule.offset)
        self.stride, self.n_windows = int(schedule.step), int(schedule.n_windows)
        self.vote = clone(spec.vote).sequential(1, self.n_windows, len(spec.classes),
                                                spec.classes)
        self.x = np.zeros((1, ring.shape[1], self.length), dtype=np.float32)
        self.input = self.x[0]
        self.views = {stop: ring[stop - self.length : stop].T
                      for stop in range(self.length, len(ring) + 1)}
        self.backend = backend
        self.start(0)

    @property
    def reach(self) -> int:
        """Where the first window starts, in samples after the onset (negative: before)."""
        return self.offset - self.length

    @property
    def span(self) -> int:
        """Samples after the onset until the last window is complete (at least 0)."""
        return max(self.offset, 0) + (self.n_windows - 1) * self.stride

    @property
    def complete(self) -> bool:
        """Whether every window of the current contact has been reached."""
        return self.n_seen == self.n_windows

    def warm_up(self) -> None:
        """Call the backend a few times: first calls initialise lazily."""
        for _ in range(3):
            self.backend(self.x)

    def start(self, onset: int) -> None:
        """A contact with this onset (stream position) begins."""
        self.next_end = onset + self.offset
        self.n_seen = 0
        self.problem = None
        self.vote.reset()


def exit_backends(backend, specs, n_threads, cascade: bool) -> list:
    """One backend per decision schedule (:func:`make_backend`): ``backend`` for each,
    or, for a cascade, a sequence of one per exit; errors name the exit."""
    if not cascade:
        return [make_backend(backend, specs[0], n_threads)]
    one = isinstance(backend, str) or callable(backend)
    given = [backend] * len(specs) if one else list(backend)
    if len(given) != len(specs):
        raise ValueError(f"backend holds {len(given)} backends for a cascade of "
                         f"{len(specs)} exits: give one name, or one per exit")
    backends = []
    for k, (name, spec) in enumerate(zip(given, specs, strict=True)):
        try:
            backends.append(make_backend(name, spec, n_threads))
        except TypeError as error:
            raise TypeError(f"exit {k} of the cascade: {error}") from None
    return backends
