"""The contact classifier: windows -> window-level estimator -> majority vote, per contact."""

from __future__ import annotations

from numbers import Real
from typing import ClassVar

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.model_selection import GroupShuffleSplit, ShuffleSplit, StratifiedShuffleSplit
from sklearn.utils._param_validation import HasMethods, Interval
from sklearn.utils.validation import check_is_fitted, column_or_1d

from .classifiers.deep_learning import ConvTranClassifier
from .deployment import DeploymentSpec, window_module_of
from .utils import (
    MODEL_CODEC,
    arrays_under,
    check_labels,
    check_like_fit,
    check_series,
    check_two_classes,
    estimator_state,
    known_label_accuracy,
    nest_arrays,
    restore_estimator,
    seed_from,
    uses_validation_split,
    validation_split,
)
from .voting import MajorityVote
from .windows import ContactWindows

#: The component each parameter stands for when left at None: the paper's best pipeline.
DEFAULT_COMPONENTS = {
    "windows": ContactWindows,
    "estimator": ConvTranClassifier,
    "vote": MajorityVote,
}


class ContactClassifier(ClassifierMixin, BaseEstimator):
    """Classify whole contacts: window them, classify the windows, vote per contact.

    One sample is one *contact segment* ``(n_channels, n_timepoints)`` with the onset at
    ``windows.onset_index``, so scikit-learn's splitters, scorers and searches work on
    contacts — and with ``groups`` = recording ids, on recordings — and no split can leak
    overlapping windows of one contact across folds.

    **fit** cuts the training windows of every contact with ``windows`` (fixed or sliding),
    gives each window its contact's label and fits ``estimator`` on them. For an estimator
    that uses a validation split (the networks:
    :func:`skcontact.utils.uses_validation_split`), the validation data used for early
    stopping is a split *by contact* (by recording when ``groups`` are given), never by
    window, handed to the estimator with :func:`skcontact.utils.validation_split`.

    **predict** reads, per contact, ``vote.n_predictions`` windows whose exclusive right
    ends lie at ``onset + offset_ms + k * vote.stride`` samples (k = 0 … N_p - 1) — the
    windows a robot predicting every ``stride``-th sample after the first window sees —
    classifies them and votes. The decision is available after the decision latency
    ``λ = offset_ms + (N_p - 1) · stride · 1000 / sampling_rate ms + model time``
    (:meth:`decision_latency_ms`): 225 ms plus model time for the defaults.

    Parameters
    ----------
    windows : ContactWindows or None
        Window geometry for training and prediction; None means ``ContactWindows()``
        (sliding, Δoffset 15 ms, Δstep 1, length 40, horizon 300 ms, onset index 40).
    estimator : classifier or None
        Window-level classifier taking ``(n_windows, n_channels, length)`` arrays; None
        means ``ConvTranClassifier()``. Any scikit-learn classifier that accepts 3-D input
        works (e.g. a :class:`sklearn.pipeline.Pipeline` that flattens first).
    vote : MajorityVote or None
        Voting rule; None means ``MajorityVote()`` (hard, N_p = 15, stride 3).
    validation_fraction : float or None, default=0.1
        Share of the training contacts (of the recordings, with ``groups``) held out as
        validation data for early stopping of an estimator that uses a validation split
        (the networks). None or 0 trains them without validation (no early stopping).
        Other estimators always see all training windows.
    random_state : int, RandomState or None
        Seeds the validation split, and the estimator when its own ``random_state`` is None.

    Attributes
    ----------
    classes_ : ndarray of shape (n_classes,)
        Contact labels, sorted.
    windows_, estimator_, vote_ : fitted components.
    n_features_in_ : int
        Channels of the training segments.
    n_training_windows_ : int
        Windows the estimator was trained on (validation windows excluded).
    validation_contacts_ : ndarray of int
        Indices of the training contacts held out for early stopping (may be empty).

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(24, 4, 100)).astype("float32")   # 24 contacts, onset at 40
    >>> y = np.repeat(["human", "pvc"], 12)
    >>> X[y == "pvc", 0, 40:] += 1.0                         # pvc contacts push channel 0
    >>> clf = ContactClassifier(
    ...     windows=ContactWindows(offset_ms=15, step=4),
    ...     estimator=GRUClassifier(module__hidden_size=8, max_epochs=5, verbose=0),
    ...     vote=MajorityVote(kind="hard", n_predictions=5),
    ...     random_state=0,
    ... ).fit(X, y)
    >>> clf.predict(X[[0, -1]]).shape, clf.score(X, y) > 0.75, clf.decision_latency_ms()
    ((2,), True, 75.0)
    """

    # with scikit-learn's metadata routing on, searches route ``groups`` to fit (the
    # splitter's groups are the recordings the validation split must respect)
    __metadata_request__fit: ClassVar[dict] = {"groups": True}

    _parameter_constraints: ClassVar[dict] = {
        "windows": [HasMethods(["schedule", "transform_with_index"]), None],
        "estimator": [
            HasMethods(["fit", "predict"]), HasMethods(["fit", "predict_proba"]), None
        ],
        "vote": [HasMethods(["check_rules", "decide_sequential"]), None],
        "validation_fraction": [Interval(Real, 0, 1, closed="left"), None],
        "random_state": ["random_state"],
    }

    def __init__(
        self, windows=None, estimator=None, vote=None, validation_fraction=0.1,
        random_state=None,
    ):
        self.windows = windows
        self.estimator = estimator
        self.vote = vote
        self.validation_fraction = validation_fraction
        self.random_state = random_state

    # -- components and nested parameters -----------------------------------------------
    def component(self, name: str):
        """The ``windows``, ``estimator`` or ``vote`` in use: the one set, else its default.

        The defaults (:data:`DEFAULT_COMPONENTS`, the paper's best pipeline) are made here
        and nowhere else; ``fit`` clones what this returns.

        Examples
        --------
        >>> ContactClassifier().component("vote").n_predictions
        15
        >>> type(ContactClassifier().component("estimator")).__name__
        'ConvTranClassifier'
        """
        if name not in DEFAULT_COMPONENTS:
            raise ValueError(f"name must be one of {tuple(DEFAULT_COMPONENTS)}, got {name!r}")
        value = getattr(self, name)
        return DEFAULT_COMPONENTS[name]() if value is None else value

    def set_params(self, **params):
        """Set parameters. A nested one (``windows__step``) on a component left at None
        first makes that component's default (:meth:`component`), so that searches over
        ``ContactClassifier()`` reach the default components' parameters."""
        for key in params:
            name, nested, _ = key.partition("__")
            if nested and name in DEFAULT_COMPONENTS and name not in params:
                if getattr(self, name) is None:
                    setattr(self, name, DEFAULT_COMPONENTS[name]())
        return super().set_params(**params)

    # -- fitting ------------------------------------------------------------------------
    def fit(self, X, y, groups=None):
        """Fit the window-level estimator on the windows of the contacts ``X``.

        Parameters
        ----------
        X : array-like of shape (n_contacts, n_channels, n_timepoints)
            Contact segments, onset at ``windows.onset_index``.
        y : array-like of shape (n_contacts,)
            Contact labels (any type).
        groups : array-like of shape (n_contacts,), optional
            Recording of each contact; the early-stopping validation split then holds out
            whole recordings. With metadata routing enabled, ``groups`` is requested by
            default, so searches pass their splitter's groups here too.

        Returns
        -------
        self

        Raises
        ------
        ValueError
            If ``X`` is not a finite, non-empty array of segments (see
            :func:`~skcontact.utils.check_series`), the segments are too short for
            the training or the voting windows (the message names the parameters that ask
            for them), ``y`` or ``groups`` do not hold one entry per contact, ``y`` holds a
            single class, or a component's parameter is invalid.
        TypeError
            If ``X`` holds non-numbers.
        KeyboardInterrupt
            When training is interrupted. With a skcontact network the classifier is then
            usable, with the weights reached so far (``estimator_.interrupted_`` is True);
            with other estimators it is as usable as the interrupted estimator.
        """
        self._validate_params()
        X3, n_features, _ = check_series(X)
        y = check_labels(y, len(X3), "contacts")
        self.classes_, y_index = np.unique(y, return_inverse=True)
        check_two_classes(self.classes_)
        if groups is not None:
            groups = column_or_1d(groups)
            if len(groups) != len(X3):
                raise ValueError(
                    f"groups holds {len(groups)} entries but X holds {len(X3)} contacts"
                )
        self.n_features_in_ = n_features
        self.windows_ = clone(self.component("windows")).fit(X3)
        self.vote_ = clone(self.component("vote")).fit()
        _, n_predictions, stride = self.vote_.check_params()
        self.decision_schedule_ = self.windows_.schedule(n_windows=n_predictions, step=stride)
        # fail before training if segments cannot be voted on
        self.decision_schedule_.check(X3.shape[-1], self._vote_context())
        self.vote_.check_rules(len(self.classes_), self.classes_)
        windows, contact = self.windows_.transform_with_index(X3)
        self.estimator_ = self._prepared_estimator()
        self._fit_estimator(windows, y_index, contact, groups)
        return self

    def restore_fitted(
        self, *, classes, n_features_in, windows, vote, estimator, n_training_windows=0,
        validation_contacts=(),
    ):
        """Make this classifier fitted from components fitted elsewhere (a model file).

        What :func:`skcontact.load` does after reading a file: the classifier then
        predicts as the one that was saved. ``windows`` and ``vote`` become ``windows_``
        and ``vote_`` (validated), ``estimator`` (fitted, on class indices
        ``0 … n_classes - 1``) becomes ``estimator_``.

        Returns
        -------
        self

        Examples
        --------
        >>> import numpy as np
        >>> from sklearn.dummy import DummyClassifier
        >>> from skcontact import ContactWindows, MajorityVote
        >>> net = DummyClassifier().fit(np.zeros((2, 1)), [0, 1])
        >>> clf = ContactClassifier().restore_fitted(
        ...     classes=np.array(["a", "b"]), n_features_in=3, windows=ContactWindows(),
        ...     vote=MajorityVote(n_predictions=8), estimator=net)
        >>> clf.decision_latency_ms(), clf.classes_.tolist()
        (120.0, ['a', 'b'])
        """
        self.classes_ = np.asarray(classes)
        check_two_classes(self.classes_)
        self.n_features_in_ = int(n_features_in)
        self.windows_, self.vote_ = windows, vote.fit()
        _, n_predictions, stride = vote.check_params()
        self.decision_schedule_ = windows.schedule(n_windows=n_predictions, step=stride)
        self.vote_.check_rules(len(self.classes_), self.classes_)
        self.estimator_ = estimator
        self.n_training_windows_ = int(n_training_windows)
        self.validation_contacts_ = np.asarray(validation_contacts, dtype=np.int64)
        return self

    # -- the deployment contract (docs/architecture.md) -------------------------------
    def deployment_spec(self):
        """What deployment needs: a :class:`~skcontact.deployment.DeploymentSpec` of the
        classes, channels, ``decision_schedule_``, ``vote_``, :meth:`window_proba` and the
        window estimator's ``inference_module()`` (when it has one).

        Examples
        --------
        >>> import numpy as np
        >>> from sklearn.dummy import DummyClassifier
        >>> X, y = np.zeros((4, 3, 100), dtype="float32"), ["a", "b", "b", "b"]
        >>> spec = ContactClassifier(estimator=DummyClassifier()).fit(X, y).deployment_spec()
        >>> spec.classes.tolist(), spec.input_shape, spec.vote.n_predictions
        (['a', 'b'], (3, 40), 15)
        """
        check_is_fitted(self, "estimator_")
        owner = f"{type(self).__name__}({type(self.estimator_).__name__})"
        n_classes = len(self.classes_)
        columns = np.asarray(getattr(self.estimator_, "classes_", np.arange(n_classes)))
        aligned = len(columns) == n_classes and np.array_equal(columns, np.arange(n_classes))
        return DeploymentSpec(
            owner=owner, classes=self.classes_, n_features_in=int(self.n_features_in_),
            schedule=self.decision_schedule_, vote=self.vote_, window_proba=self.window_proba,
            window_module=lambda: window_module_of(self.estimator_, owner),
            check_segments=self.check_segments,
            window_columns=None if aligned else columns.astype(np.int64),
        )

    def fitted_state(self) -> tuple[dict, dict]:
        """The fitted classifier as JSON data and named arrays (no pickle): the fitted
        windows, vote, classes and shapes, and the window estimator's own
        ``fitted_state()`` (:func:`skcontact.utils.estimator_state`). Read back by
        :meth:`restore_fitted_state` on a clone; :func:`skcontact.save` writes it.

        Raises
        ------
        TypeError
            If the window estimator has no ``fitted_state``, naming it.

        Examples
        --------
        >>> import numpy as np
        >>> from sklearn.base import clone
        >>> from skcontact import GRUClassifier, ContactWindows
        >>> X = np.random.default_rng(0).normal(size=(8, 2, 100)).astype("float32")
        >>> clf = ContactClassifier(windows=ContactWindows(step=10), random_state=0,
        ...     estimator=GRUClassifier(module__hidden_size=4, max_epochs=1, verbose=0)
        ...     ).fit(X, np.tile(["a", "b"], 4))
        >>> meta, arrays = clf.fitted_state()
        >>> copy = clone(clf).restore_fitted_state(meta, arrays)
        >>> bool(np.array_equal(copy.predict_proba(X), clf.predict_proba(X)))
        True
        """
        check_is_fitted(self, "estimator_")
        estimator, arrays = estimator_state(self.estimator_, "estimator_")
        meta = {
            "windows_": MODEL_CODEC.encode(self.windows_, "windows_"),
            "vote_": MODEL_CODEC.encode(self.vote_, "vote_"),
            "classes_": MODEL_CODEC.array(self.classes_),
            "n_features_in_": int(self.n_features_in_),
            "n_training_windows_": int(self.n_training_windows_),
            "validation_contacts_": self.validation_contacts_.tolist(),
            "estimator_": estimator,
        }
        return meta, nest_arrays("estimator_", arrays)

    def restore_fitted_state(self, meta: dict, arrays: dict):
        """Make this (unfitted) classifier the one :meth:`fitted_state` described.

        Returns
        -------
        self
        """
        return self.restore_fitted(
            classes=MODEL_CODEC.unarray(meta["classes_"]),
            n_features_in=meta["n_features_in_"],
            windows=MODEL_CODEC.decode(meta["windows_"]),
            vote=MODEL_CODEC.decode(meta["vote_"]),
            estimator=restore_estimator(meta["estimator_"], arrays_under("estimator_", arrays)),
            n_training_windows=meta["n_training_windows_"],
            validation_contacts=meta["validation_contacts_"],
        )

    def _fit_estimator(self, windows, y_index, contact, groups) -> None:
        """Fit ``estimator_`` on the windows, holding out validation contacts for a net."""
        valid = self._validation_contacts(y_index, groups)
        self.validation_contacts_ = np.flatnonzero(valid)
        train = ~valid[contact]
        self.n_training_windows_ = int(train.sum())
        X, y = windows[train], y_index[contact[train]]
        if not uses_validation_split(self.estimator_):
            self.estimator_.fit(X, y)
            return
        held_out = valid[contact]
        X_valid, y_valid = (
            (windows[held_out], y_index[contact[held_out]]) if held_out.any() else (None, None))
        # the estimator's labels are the contact classifier's class indices; all of them,
        # even if a class ends up only in the validation contacts
        with validation_split(self.estimator_, X_valid, y_valid,
                              classes=range(len(self.classes_))):
            self.estimator_.fit(X, y)

    def _prepared_estimator(self):
        estimator = clone(self.component("estimator"))
        if self.vote_.kind == "soft" and not hasattr(estimator, "predict_proba"):
            raise ValueError(
                f"vote.kind='soft' needs an estimator with predict_proba; "
                f"{type(estimator).__name__} has none (use vote.kind='hard')"
            )
        params = estimator.get_params(deep=False)
        if "random_state" in params and params["random_state"] is None:
            estimator.set_params(random_state=seed_from(self.random_state))
        return estimator

    def _validation_contacts(self, y_index, groups) -> np.ndarray:
        """Boolean mask of the contacts held out for the estimator's early stopping."""
        n = len(y_index)
        mask = np.zeros(n, dtype=bool)
        fraction = self.validation_fraction
        if not fraction or not uses_validation_split(self.estimator_):
            return mask
        seed = seed_from(self.random_state)
        if groups is not None:
            if len(np.unique(groups)) < 2:
                raise ValueError(
                    "groups holds a single recording: the validation split needs at least 2 "
                    "(or set validation_fraction=None)"
                )
            splitter = GroupShuffleSplit(n_splits=1, test_size=fraction, random_state=seed)
        else:
            counts = np.bincount(y_index)
            n_valid = int(np.ceil(fraction * n))
            stratify = counts.min() >= 2 and len(counts) <= n_valid <= n - len(counts)
            splitter = (StratifiedShuffleSplit if stratify else ShuffleSplit)(
                n_splits=1, test_size=fraction, random_state=seed
            )
        _, held_out = next(splitter.split(np.zeros(n), y_index, groups))
        mask[held_out] = True
        return mask

    # -- prediction ---------------------------------------------------------------------
    def _vote_context(self) -> str:
        return f"vote.n_predictions={self.vote_.n_predictions}, vote.stride={self.vote_.stride}"

    def decision_windows(self, X) -> np.ndarray:
        """The voting windows of each contact, read-only views of ``X``.

        Window k of a contact ends (exclusively) ``offset_ms + k * stride`` samples after
        the onset (``decision_schedule_``): what :meth:`predict` classifies and votes on,
        and what a :class:`~skcontact.deployment.StreamingClassifier` predicts on online.

        Returns
        -------
        ndarray of shape (n_contacts, n_predictions, n_channels, length)
        """
        X3 = self.check_segments(X)
        return self.decision_schedule_.cut(X3, self._vote_context())

    def check_segments(self, X) -> np.ndarray:
        """``X`` validated as contact segments of the fitted channels, as a 3-D array."""
        check_is_fitted(self, "estimator_")
        return check_like_fit(self, X)[0]

    def window_proba(self, windows) -> np.ndarray:
        """Class probabilities of windows ``(n, n_channels, length)``, columns in
        ``classes_`` order (a one-hot vote for an estimator without ``predict_proba``)."""
        check_is_fitted(self, "estimator_")
        n_classes = len(self.classes_)
        if hasattr(self.estimator_, "predict_proba"):
            proba = self.estimator_.predict_proba(windows)
            columns = np.asarray(getattr(self.estimator_, "classes_", np.arange(n_classes)))
            if proba.shape[1] == n_classes and np.array_equal(columns, np.arange(n_classes)):
                return proba
            aligned = np.zeros((len(windows), n_classes))
            aligned[:, columns.astype(int)] = proba
            return aligned
        return np.eye(n_classes)[np.asarray(self.estimator_.predict(windows), dtype=int)]

    def predict_proba_windows(self, X) -> np.ndarray:
        """Class probabilities of each contact's voting windows.

        Returns
        -------
        ndarray of shape (n_contacts, n_predictions, n_classes)
        """
        view = self.decision_windows(X)
        proba = self.window_proba(view.reshape(-1, *view.shape[2:]))
        return proba.reshape(len(view), -1, len(self.classes_))

    def predict_windows(self, X) -> np.ndarray:
        """Label of each contact's voting windows, shape (n_contacts, n_predictions)."""
        proba = self.predict_proba_windows(X)
        return self.classes_[proba.argmax(axis=2)]

    def predict_proba(self, X) -> np.ndarray:
        """Voted class scores per contact: vote fractions (hard) or mean probabilities (soft).

        Returns
        -------
        ndarray of shape (n_contacts, n_classes)
        """
        proba = self.predict_proba_windows(X)
        return self.vote_.aggregate(proba)

    def predict(self, X) -> np.ndarray:
        """Voted label per contact (ties: first in ``classes_``, see :class:`MajorityVote`).

        The vote's early-decision rules apply (:meth:`MajorityVote.decide_sequential`);
        with none set this is the argmax of :meth:`predict_proba`.
        """
        return self.predict_with_latency(X)[0]

    def predict_with_latency(self, X, model_time_ms: float = 0.0):
        """Voted label per contact, with the predictions it used and its decision latency.

        Parameters
        ----------
        X : array-like of shape (n_contacts, n_channels, n_timepoints)
            Contact segments.
        model_time_ms : float, default=0.0
            Compute time of one prediction, added to each latency.

        Returns
        -------
        y_pred : ndarray of shape (n_contacts,)
            Labels, as :meth:`predict`.
        n_used : ndarray of int of shape (n_contacts,)
            Predictions the vote read before deciding (``n_predictions`` without early
            decisions).
        latency_ms : ndarray of shape (n_contacts,)
            ``offset_ms + (n_used - 1) * stride * 1000 / sampling_rate + model_time_ms``,
            see :meth:`decision_latency_ms`.
        """
        proba = self.predict_proba_windows(X)
        decisions, n_used = self.vote_.decide_sequential(proba, classes=self.classes_)
        latency = self.decision_schedule_.latency_ms(n_used, model_time_ms)
        return self.classes_[decisions], n_used, np.asarray(latency, dtype=np.float64)

    def score(self, X, y, sample_weight=None) -> float:
        """Accuracy over contacts; labels never seen at fit count as wrong (with a
        UserWarning), as in scikit-learn."""
        check_is_fitted(self, "classes_")
        return known_label_accuracy(self, X, y, sample_weight, unit="contacts")

    def decision_latency_ms(self, model_time_ms: float = 0.0) -> float:
        """Time from the onset to the voted decision, in ms.

        ``offset_ms + (n_predictions - 1) * stride * 1000 / sampling_rate + model_time_ms``:
        the last voting window's data is complete ``offset_ms + (N_p - 1) * stride``
        samples after the onset, and its prediction takes ``model_time_ms``. Before
        ``fit``, computed from the components' parameters.
        """
        if hasattr(self, "decision_schedule_"):
            schedule = self.decision_schedule_
        else:
            _, n_predictions, stride = self.component("vote").check_params()
            schedule = self.component("windows").schedule(n_windows=n_predictions, step=stride)
        return float(schedule.latency_ms(schedule.n_windows, model_time_ms))
