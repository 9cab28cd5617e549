"""Training-time augmentation of contact segments: noise, amplitude scaling, channel bias,
onset shift."""

from __future__ import annotations

from numbers import Integral, Real
from typing import ClassVar

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.utils import check_random_state
from sklearn.utils._param_validation import HasMethods, Interval
from sklearn.utils.metaestimators import available_if
from sklearn.utils.validation import check_is_fitted, column_or_1d

from ..deployment import deployment_spec
from ..utils import check_labels, check_series, estimator_state, fit_with_groups, restore_estimator


def augment_contacts(
    X, y, groups=None, *, onset_index, n_copies=1, noise=0.0, amplitude=0.0, shift=0,
    bias=0.0, random_state=None,
):
    """The contacts ``X`` followed by ``n_copies`` perturbed copies of each.

    Each copy of a contact segment is, in this order:

    * **shifted** by ``s`` samples, ``s`` drawn uniformly from ``-shift … shift``: the
      signal moves ``s`` samples later (earlier for ``s < 0``), edge values fill the gap,
      so the contact's onset lands ``s`` samples from ``onset_index`` — the onset
      detector's jitter;
    * **amplitude-scaled** per channel around its pre-onset level ``b`` (the mean of the
      samples before ``onset_index``): ``b + f (x - b)`` with ``f`` uniform in
      ``[1 - amplitude, 1 + amplitude]`` — a firmer or softer contact on the same posture;
    * **offset** per channel by ``u · bias`` times the channel's standard deviation over
      all of ``X``, ``u`` uniform in ``[-1, 1]`` — a torque-sensor bias, another payload
      or posture (another arm shifts its channels' levels, ``evaluation.channel_shift``);
    * **noised**: Gaussian noise of standard deviation ``noise`` times each channel's
      standard deviation over all of ``X`` (channels keep their units).

    Parameters
    ----------
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
        Contact segments, onset at ``onset_index``; 2-D input is read as univariate
        ``(n_contacts, n_timepoints)`` and returned 2-D.
    y : array-like of shape (n_contacts,)
        Labels; each copy keeps its contact's label.
    groups : array-like of shape (n_contacts,), optional
        Recording of each contact; each copy keeps its contact's. None: each contact is its
        own group, so a grouped split keeps a contact and its copies together.
    onset_index : int
        Index of the onset sample in each segment (at least 1: the pre-onset level needs a
        sample before the onset).
    n_copies : int, default=1
        Perturbed copies per contact (0: ``X`` unchanged).
    noise, amplitude : float, default=0
        Relative noise level and amplitude range (``amplitude < 1``).
    shift : int, default=0
        Largest onset shift, in samples.
    bias : float, default=0
        Largest channel offset, in channel standard deviations (0: none; the draws of the
        other perturbations are the same with or without it).
    random_state : int, RandomState or None
        Seeds every draw; same seed, same copies.

    Returns
    -------
    X_augmented : ndarray of shape (n_contacts * (1 + n_copies), n_channels, n_timepoints)
        The original contacts first, then copy 1 of every contact, copy 2, …
    y_augmented, groups_augmented : ndarray of shape (n_contacts * (1 + n_copies),)

    Examples
    --------
    >>> import numpy as np
    >>> X = np.zeros((2, 1, 6)); X[:, 0, 3:] = 1.0          # a step at the onset, index 3
    >>> Xa, ya, ga = augment_contacts(X, ["a", "b"], onset_index=3, shift=1, random_state=0)
    >>> Xa.shape, ya.tolist(), ga.tolist()
    ((4, 1, 6), ['a', 'b', 'a', 'b'], [0, 1, 0, 1])
    >>> Xa[2:, 0].tolist()                           # copies: the steps moved by -1 and 0
    [[0.0, 0.0, 1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]]
    """
    X3, _, univariate = check_series(X)
    y = check_labels(y, len(X3), "contacts")
    groups = np.arange(len(X3)) if groups is None else column_or_1d(groups)
    if len(groups) != len(X3):
        raise ValueError(f"groups holds {len(groups)} entries but X holds {len(X3)} contacts")
    n_timepoints = X3.shape[-1]
    _check_augmentation(onset_index, n_copies, noise, amplitude, shift, n_timepoints, bias)
    rng = check_random_state(random_state)
    spread = X3.std(axis=(0, 2), dtype=np.float64)[None, :, None]
    copies = [X3]
    for _ in range(n_copies):
        copy = _shifted(X3, rng.randint(-shift, shift + 1, size=len(X3)))
        if amplitude:
            level = copy[:, :, :onset_index].mean(axis=2, keepdims=True)
            factor = rng.uniform(1 - amplitude, 1 + amplitude, size=(*copy.shape[:2], 1))
            copy = level + factor * (copy - level)
        if bias:
            copy = copy + bias * spread * rng.uniform(-1, 1, size=(*copy.shape[:2], 1))
        if noise:
            copy = copy + noise * spread * rng.standard_normal(copy.shape)
        copies.append(copy.astype(X3.dtype, copy=False))
    repeat = 1 + n_copies
    X_augmented = np.concatenate(copies)
    if univariate:
        X_augmented = X_augmented[:, 0, :]
    return X_augmented, np.tile(y, repeat), np.tile(groups, repeat)


def _check_augmentation(onset_index, n_copies, noise, amplitude, shift, n_timepoints,
                        bias=0.0):
    if n_timepoints < 2:
        raise ValueError(
            f"X holds segments of {n_timepoints} time point: augmentation needs at least one "
            "sample before the onset and the onset itself"
        )
    checks = (
        ("onset_index", onset_index, isinstance(onset_index, Integral)
         and 1 <= onset_index < n_timepoints, f"an int in [1, {n_timepoints - 1}]"),
        ("n_copies", n_copies, isinstance(n_copies, Integral) and n_copies >= 0,
         "an int >= 0"),
        ("noise", noise, isinstance(noise, Real) and noise >= 0, "a float >= 0"),
        ("amplitude", amplitude, isinstance(amplitude, Real) and 0 <= amplitude < 1,
         "a float in [0, 1)"),
        ("shift", shift, isinstance(shift, Integral) and 0 <= shift < n_timepoints,
         f"an int in [0, {n_timepoints - 1}]"),
        ("bias", bias, isinstance(bias, Real) and bias >= 0, "a float >= 0"),
    )
    for name, value, ok, expected in checks:
        if not ok or isinstance(value, bool):
            raise ValueError(f"{name} must be {expected}, got {value!r}")


def _shifted(X3, shifts) -> np.ndarray:
    """Each series moved ``shifts[i]`` samples later, edge values filling the gap."""
    n_timepoints = X3.shape[-1]
    source = np.clip(np.arange(n_timepoints)[None, :] - shifts[:, None], 0, n_timepoints - 1)
    return np.take_along_axis(X3, source[:, None, :], axis=2)


class AugmentedClassifier(ClassifierMixin, BaseEstimator):
    """Fit a contact classifier on its training contacts plus perturbed copies of them.

    ``fit`` calls :func:`augment_contacts` and fits a clone of ``classifier`` on the result
    (each copy in its contact's recording, so a grouped validation split or search never
    separates a contact from its copies); prediction is the fitted classifier's, on the
    contacts as they are. ``classifier_`` is a plain fitted classifier: save it, stream
    with it. Every parameter is searchable (``noise``, ``classifier__windows__step``, …).

    Parameters
    ----------
    classifier : estimator
        A contact classifier, usually a :class:`~skcontact.ContactClassifier`.
    n_copies, noise, amplitude, shift, bias :
        As in :func:`augment_contacts`. The defaults perturb nothing but add one copy of
        every contact; set at least one of ``noise``, ``amplitude``, ``shift``, ``bias``.
    onset_index : int or None, default=None
        Onset sample of the segments. None: the classifier's
        ``component("windows").onset_index`` (a :class:`~skcontact.ContactClassifier`'s);
        other classifiers need it set.
    random_state : int, RandomState or None
        Seeds the copies (the classifier keeps its own ``random_state``).

    Attributes
    ----------
    classifier_ : estimator
        The classifier fitted on the augmented contacts.
    classes_ : ndarray
    n_features_in_ : int
        The fitted classifier's (when it has one).
    n_training_contacts_ : int
        Contacts it was fitted on, copies included.

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import ContactClassifier, ContactWindows, MajorityVote
    >>> from skcontact.classifiers.convolution_based import MiniRocketClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(12, 3, 100)).astype("float32"); y = np.repeat(["a", "b"], 6)
    >>> X[y == "b", :, 40:] += 2.0
    >>> clf = AugmentedClassifier(
    ...     ContactClassifier(windows=ContactWindows(mode="fixed", offset_ms=50),
    ...                       estimator=MiniRocketClassifier(n_kernels=84),
    ...                       vote=MajorityVote(kind="hard", n_predictions=1), random_state=0),
    ...     n_copies=2, noise=0.05, shift=2, random_state=0).fit(X, y)
    >>> clf.n_training_contacts_, clf.score(X, y)
    (36, 1.0)
    """

    # the recordings reach fit through searches with metadata routing on, as for
    # ContactClassifier
    __metadata_request__fit: ClassVar[dict] = {"groups": True}

    _parameter_constraints: ClassVar[dict] = {
        "classifier": [HasMethods(["fit", "predict"])],
        "n_copies": [Interval(Integral, 0, None, closed="left")],
        "noise": [Interval(Real, 0, None, closed="left")],
        "amplitude": [Interval(Real, 0, 1, closed="left")],
        "shift": [Interval(Integral, 0, None, closed="left")],
        "bias": [Interval(Real, 0, None, closed="left")],
        "onset_index": [Interval(Integral, 1, None, closed="left"), None],
        "random_state": ["random_state"],
    }

    def __init__(
        self, classifier, n_copies=1, noise=0.0, amplitude=0.0, shift=0, onset_index=None,
        random_state=None, bias=0.0,
    ):
        self.classifier = classifier
        self.n_copies = n_copies
        self.noise = noise
        self.amplitude = amplitude
        self.shift = shift
        self.onset_index = onset_index
        self.random_state = random_state
        self.bias = bias

    def _onset_index(self) -> int:
        if self.onset_index is not None:
            return self.onset_index
        component = getattr(self.classifier, "component", None)
        if component is None:
            raise ValueError(
                f"onset_index=None reads the onset from a ContactClassifier's windows; "
                f"{type(self.classifier).__name__} has none: set onset_index"
            )
        return component("windows").onset_index

    def fit(self, X, y, groups=None):
        """Fit a clone of ``classifier`` on ``X`` and its perturbed copies.

        Parameters
        ----------
        X : array-like of shape (n_contacts, n_channels, n_timepoints)
        y : array-like of shape (n_contacts,)
        groups : array-like of shape (n_contacts,), optional
            Recording of each contact, passed on (with the copies') to the classifier's
            ``fit`` when it takes ``groups``.

        Returns
        -------
        self
        """
        self._validate_params()
        X_aug, y_aug, groups_aug = augment_contacts(
            X, y, groups, onset_index=self._onset_index(), n_copies=self.n_copies,
            noise=self.noise, amplitude=self.amplitude, shift=self.shift, bias=self.bias,
            random_state=self.random_state,
        )
        self.classifier_ = fit_with_groups(clone(self.classifier), X_aug, y_aug, groups_aug)
        self.n_training_contacts_ = len(X_aug)
        self._take_classifier_attributes()
        return self

    def _take_classifier_attributes(self) -> None:
        self.classes_ = self.classifier_.classes_
        if hasattr(self.classifier_, "n_features_in_"):
            self.n_features_in_ = self.classifier_.n_features_in_

    def predict(self, X):
        """The fitted classifier's predictions for the contacts ``X``."""
        check_is_fitted(self, "classifier_")
        return self.classifier_.predict(X)

    @available_if(lambda self: hasattr(self.classifier, "predict_proba"))
    def predict_proba(self, X):
        """The fitted classifier's class probabilities (when it has them)."""
        check_is_fitted(self, "classifier_")
        return self.classifier_.predict_proba(X)

    # -- the deployment contract (docs/architecture.md) -------------------------------
    def deployment_spec(self):
        """The fitted classifier's :class:`~skcontact.deployment.DeploymentSpec`
        (augmentation acts at fit only).

        Examples
        --------
        >>> import numpy as np
        >>> from sklearn.dummy import DummyClassifier
        >>> from skcontact import ContactClassifier
        >>> X, y = np.zeros((4, 3, 100), dtype="float32"), ["a", "b", "b", "b"]
        >>> clf = AugmentedClassifier(ContactClassifier(estimator=DummyClassifier()),
        ...                           noise=0.1, random_state=0).fit(X, y)
        >>> clf.deployment_spec().owner
        'ContactClassifier(DummyClassifier)'
        """
        check_is_fitted(self, "classifier_")
        return deployment_spec(self.classifier_)

    def fitted_state(self) -> tuple[dict, dict]:
        """The fitted classifier's own state (:func:`skcontact.utils.estimator_state`)
        and the count of training contacts; no pickle."""
        check_is_fitted(self, "classifier_")
        meta, arrays = estimator_state(self.classifier_, "classifier_")
        return {"classifier_": meta, "n_training_contacts_": self.n_training_contacts_}, arrays

    def restore_fitted_state(self, meta: dict, arrays: dict):
        """Make this classifier the one :meth:`fitted_state` described; returns self."""
        self.classifier_ = restore_estimator(meta["classifier_"], arrays)
        self.n_training_contacts_ = int(meta["n_training_contacts_"])
        self._take_classifier_attributes()
        return self
