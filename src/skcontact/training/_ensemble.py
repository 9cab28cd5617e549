"""Seed ensembles: one classifier fitted with several seeds, their probabilities averaged."""

from __future__ import annotations

from numbers import Integral
from typing import ClassVar

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.utils._param_validation import HasMethods, Interval
from sklearn.utils.validation import check_is_fitted

from ..deployment import deployment_spec, mean_spec
from ..utils import (
    arrays_under,
    estimator_state,
    fit_with_groups,
    nest_arrays,
    restore_estimator,
    seed_from,
)


def _seed_keys(classifier) -> list[str]:
    """Every ``random_state`` parameter of ``classifier``, nested ones included (a nested
    estimator with a seed of its own, e.g. a ROCKET model's kernels, would otherwise be the
    same in every member)."""
    return [key for key in classifier.get_params(deep=True)
            if key == "random_state" or key.endswith("__random_state")]


class SeedEnsemble(ClassifierMixin, BaseEstimator):
    """Average the class probabilities of one classifier fitted with ``n_members`` seeds.

    Member ``i`` is a clone of ``classifier`` with every ``random_state`` parameter in it,
    nested ones included (``estimator__random_state``, …), set to ``random_state + i``:
    weights, shuffling and validation split of a network, the random kernels of a ROCKET
    or Hydra model; all members are fitted on the same contacts. :meth:`predict_proba` is the
    members' mean, :meth:`predict` its arg-max: the seed-to-seed spread of one fit averages
    out, at ``n_members`` times the cost of fitting and predicting.

    Parameters
    ----------
    classifier : estimator
        A classifier with ``predict_proba`` and a ``random_state`` parameter, usually a
        :class:`~skcontact.ContactClassifier` (hard-voting ones give vote fractions).
    n_members : int, default=5
        Members of the ensemble.
    random_state : int or None, default=None
        Seed of member 0; None gives every member ``random_state=None`` (not reproducible).

    Attributes
    ----------
    members_ : list of estimators
        The fitted members, every random_state of member ``i`` set to ``random_state + i``.
    classes_ : ndarray
    n_features_in_ : int
        The members' (when they have one).

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact import ContactClassifier, ContactWindows, MajorityVote
    >>> from skcontact.classifiers.convolution_based import MiniRocketClassifier
    >>> rng = np.random.default_rng(0)
    >>> X = rng.normal(size=(12, 3, 100)).astype("float32"); y = np.repeat(["a", "b"], 6)
    >>> X[y == "b", :, 40:] += 2.0
    >>> ensemble = SeedEnsemble(
    ...     ContactClassifier(windows=ContactWindows(mode="fixed", offset_ms=50),
    ...                       estimator=MiniRocketClassifier(n_kernels=84, random_state=7),
    ...                       vote=MajorityVote(kind="hard", n_predictions=1)),
    ...     n_members=3, random_state=0).fit(X, y)
    >>> [m.estimator.random_state for m in ensemble.members_]   # nested seeds too
    [0, 1, 2]
    >>> ensemble.predict_proba(X).shape
    (12, 2)
    >>> ensemble.score(X, y)
    1.0
    """

    __metadata_request__fit: ClassVar[dict] = {"groups": True}

    _parameter_constraints: ClassVar[dict] = {
        "classifier": [HasMethods(["fit", "predict_proba"])],
        "n_members": [Interval(Integral, 1, None, closed="left")],
        "random_state": [Interval(Integral, 0, None, closed="left"), None],
    }

    def __init__(self, classifier, n_members=5, random_state=None):
        self.classifier = classifier
        self.n_members = n_members
        self.random_state = random_state

    def fit(self, X, y, groups=None):
        """Fit ``n_members`` seeded clones of ``classifier`` on the same contacts.

        Parameters
        ----------
        X : array-like of shape (n_contacts, n_channels, n_timepoints)
        y : array-like of shape (n_contacts,)
        groups : array-like of shape (n_contacts,), optional
            Recording of each contact, passed on to members whose ``fit`` takes it.

        Returns
        -------
        self

        Raises
        ------
        ValueError
            If ``classifier`` has no ``random_state`` parameter, nested ones included (its
            members would all be the same fit).
        """
        self._validate_params()
        keys = _seed_keys(self.classifier)
        if not keys:
            raise ValueError(
                f"classifier {type(self.classifier).__name__} has no random_state parameter, "
                "nested ones included: a seed ensemble needs one to seed its members"
            )
        self.members_ = [
            fit_with_groups(
                clone(self.classifier).set_params(
                    **dict.fromkeys(keys, seed_from(self.random_state, i))),
                X, y, groups,
            )
            for i in range(self.n_members)
        ]
        self._take_member_attributes()
        return self

    def _take_member_attributes(self) -> None:
        self.classes_ = self.members_[0].classes_
        if hasattr(self.members_[0], "n_features_in_"):
            self.n_features_in_ = self.members_[0].n_features_in_

    def predict_proba(self, X):
        """The members' mean class probabilities, columns in ``classes_`` order."""
        check_is_fitted(self, "members_")
        return np.mean([member.predict_proba(X) for member in self.members_], axis=0)

    def predict(self, X):
        """The class of highest mean probability (ties: the first in ``classes_``)."""
        check_is_fitted(self, "members_")
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]

    def decision_latency_ms(self, model_time_ms: float = 0.0) -> float:
        """The time from the onset to the decision, in ms: the members' (all clones of
        ``classifier``, so one schedule), fitted or not; what lets a seed ensemble of a
        contact classifier be an exit of :class:`~skcontact.cascade.ExitCascade`.

        Raises
        ------
        AttributeError
            If ``classifier`` has no ``decision_latency_ms`` (not a contact classifier).

        Examples
        --------
        >>> from sklearn.dummy import DummyClassifier
        >>> from skcontact.presets import decide_at
        >>> SeedEnsemble(decide_at(50, DummyClassifier()), n_members=3).decision_latency_ms()
        50.0
        """
        if not hasattr(self.classifier, "decision_latency_ms"):
            raise AttributeError(f"classifier {type(self.classifier).__name__} has no "
                                 "decision_latency_ms: it is not a contact classifier "
                                 "deciding at a fixed time")
        classifier = self.members_[0] if hasattr(self, "members_") else self.classifier
        return float(classifier.decision_latency_ms(model_time_ms))

    # -- the deployment contract (docs/architecture.md) -------------------------------
    def deployment_spec(self):
        """The members' mean as one :class:`~skcontact.deployment.DeploymentSpec`
        (:func:`skcontact.deployment.mean_spec`): their window modules averaged (one-hot
        votes for hard-voting members) under a soft vote, which decides as
        :meth:`predict` does.

        Raises
        ------
        ValueError
            If the members differ in decision schedule or have early-decision rules.

        Examples
        --------
        >>> import numpy as np
        >>> from sklearn.dummy import DummyClassifier
        >>> from skcontact import ContactClassifier
        >>> X, y = np.zeros((4, 3, 100), dtype="float32"), ["a", "b", "b", "b"]
        >>> ensemble = SeedEnsemble(ContactClassifier(estimator=DummyClassifier()),
        ...                         n_members=2, random_state=0).fit(X, y)
        >>> ensemble.deployment_spec().owner
        'SeedEnsemble(ContactClassifier(DummyClassifier) x 2)'
        """
        check_is_fitted(self, "members_")
        return mean_spec([deployment_spec(m) for m in self.members_], type(self).__name__)

    def fitted_state(self) -> tuple[dict, dict]:
        """The members' own fitted states (:func:`skcontact.utils.estimator_state`) and
        the classes, as JSON data and arrays; no pickle."""
        check_is_fitted(self, "members_")
        metas, arrays = [], {}
        for i, member in enumerate(self.members_):
            meta, member_arrays = estimator_state(member, f"members_[{i}]")
            metas.append(meta)
            arrays.update(nest_arrays(f"member{i}", member_arrays))
        return {"members_": metas}, arrays

    def restore_fitted_state(self, meta: dict, arrays: dict):
        """Make this ensemble the one :meth:`fitted_state` described; returns self."""
        self.members_ = [restore_estimator(member, arrays_under(f"member{i}", arrays))
                         for i, member in enumerate(meta["members_"])]
        self._take_member_attributes()
        return self
