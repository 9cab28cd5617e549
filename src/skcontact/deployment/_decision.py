"""What a :class:`~skcontact.deployment.StreamingClassifier` decided about one contact."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Decision:
    """What a :class:`StreamingClassifier` decided about one contact.

    Attributes
    ----------
    label : object or None
        Decided class label; None when the classifier abstained.
    class_index : int
        Position of ``label`` in ``classes_`` (-1 when abstaining).
    proba : ndarray of shape (n_classes,) or None
        Vote scores over the predictions used (:meth:`MajorityVote.aggregate`: vote
        fractions or mean probabilities); None when abstaining.
    n_predictions : int
        Predictions the vote read (a cascade's: the deciding exit's windows).
    latency_ms : float
        Time from the onset sample to the decision: ``(decided_sample + 1 -
        onset_sample)`` sampling periods plus ``compute_ms``. For ``offset_ms`` of at
        least one period this is ``offset_ms + (n_predictions - 1) * stride * period +
        compute_ms``, the offline :meth:`ContactClassifier.predict_with_latency`.
    compute_ms : float
        Compute time of the prediction that decided (window copy, model, vote).
    max_compute_ms : float
        Slowest prediction of this contact.
    onset_sample, decided_sample : int
        Stream positions (samples on the classifier's clock since the last reset) of the
        onset and of the sample that brought the decision.
    flags : tuple of str
        Reasons (:data:`FLAGS`) of bad samples or gaps seen while classifying the contact
        (and of the last one before the onset, if it lies in the first window).
    reason : str or None
        Why the classifier abstained.
    exit : int or None
        The exit of a cascade that decided (its index); None for one classifier and for
        an abstention.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.deployment import StreamingClassifier
    >>> X = np.zeros((4, 3, 100), dtype="float32")      # 4 contacts, onset at index 40
    >>> y = ["human", "pvc", "pvc", "pvc"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> decision = StreamingClassifier(clf, backend="estimator").replay_contacts(X[:1])[0]
    >>> str(decision.label), decision.n_predictions, decision.abstained, decision.flags
    ('pvc', 15, False, ())
    >>> round(decision.latency_ms - decision.compute_ms, 6)   # 15 ms + 14 x 15 ms
    225.0
    """

    label: object
    class_index: int
    proba: np.ndarray | None
    n_predictions: int
    latency_ms: float
    compute_ms: float
    max_compute_ms: float
    onset_sample: int
    decided_sample: int
    flags: tuple[str, ...] = ()
    reason: str | None = None
    exit: int | None = None

    @property
    def abstained(self) -> bool:
        """Whether no class was decided."""
        return self.label is None
