"""One registry of the window classifiers by name: what each is, its family, the extra it
needs, and how to build it.

Every window classifier the package offers by name — the paper's networks, the fast
window classifiers of the decision-time budgets, the benchmark baselines — is one
:class:`EstimatorSpec` in :data:`ESTIMATORS`. Names are case-insensitive and have aliases
(``"gru"``, ``"GRU"``, ``"GRUClassifier"``); :func:`spec` finds one, :func:`make` builds
it, :func:`names` lists those of a role:

* ``"paper"`` — the paper's networks (:data:`skcontact.presets.MODELS`, ``skcontact tune
  --model``, the tuning spaces);
* ``"fast"`` — the fast window classifiers (random convolutional kernels and a ridge
  head: seconds to fit, well under a millisecond per window) that the recommendations
  build, by :func:`skcontact.presets.fast_classifier`
  (:data:`skcontact.choices.FAST_CLASSIFIERS`);
* ``"baseline"`` — the benchmark baselines (:data:`BASELINES`, :func:`make_baseline`).

This module imports nothing heavy: a factory imports its estimator's module (and the
extra it needs) when it is called, so the command line's ``--help`` can list the names.

Examples
--------
>>> from skcontact import registry
>>> registry.spec("GRU").name, registry.spec("gru").family
('gru', 'deep_learning')
>>> registry.names("paper")
('gru', 'lstm', 'convtran')
>>> registry.make("minirocket", random_state=0, n_kernels=84)
MiniRocketClassifier(n_kernels=84, random_state=0)
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field

from .utils import require_extra


@dataclass(frozen=True)
class EstimatorSpec:
    """One window classifier by name.

    Parameters
    ----------
    name : str
        Canonical name (lower case), the key of :data:`ESTIMATORS`.
    display : str
        How tables and the budgets name it (``"MiniRocket"``, ``"GRU"``).
    family : str
        ``"deep_learning"``, ``"convolution_based"``, ``"feature_based"``, ``"interop"``
        (an sktime classifier through :class:`~skcontact.interop.SktimeClassifier`)
        or ``"dummy"``.
    factory : str
        ``"module:Class"``, built as ``Class(random_state=...)``, or ``"module:function"``,
        called as ``function(spec, random_state)``; imported when called.
    description : str
        One line.
    aliases : tuple of str
        Other names (matched case-insensitively, as is ``name``).
    extra : str or None
        The optional extra it needs (``"sktime"``), None for none.
    roles : frozenset of str
        ``"paper"``, ``"fast"``, ``"baseline"``.

    Examples
    --------
    >>> spec("hydra").extra is None, spec("MultiRocket").extra
    (True, 'sktime')
    """

    name: str
    display: str
    family: str
    factory: str
    description: str
    aliases: tuple[str, ...] = ()
    extra: str | None = None
    roles: frozenset[str] = field(default_factory=frozenset)

    def estimator_class(self):
        """The class the factory names (only for a ``module:Class`` factory).

        Examples
        --------
        >>> spec("lstm").estimator_class().__name__
        'LSTMClassifier'
        """
        module, _, attr = self.factory.partition(":")
        found = getattr(importlib.import_module(module), attr)
        if not isinstance(found, type):
            raise TypeError(f"{self.name!r} is built by a function, not a class")
        return found

    def make(self, *, random_state=None, **params):
        """A fresh estimator with ``random_state`` and ``params`` (``set_params``).

        Examples
        --------
        >>> spec("dummy").make(random_state=0)
        DummyClassifier(random_state=0)
        """
        if self.extra is not None:
            require_extra(self.extra, f"the {self.display!r} window classifier")
        module, _, attr = self.factory.partition(":")
        factory = getattr(importlib.import_module(module), attr)
        estimator = (factory(random_state=random_state) if isinstance(factory, type)
                     else factory(self, random_state))
        return estimator.set_params(**params)


def _spec(name, display, family, factory, description, *, aliases=(), extra=None,
          roles=("baseline",)):
    return EstimatorSpec(name, display, family, factory, description, tuple(aliases), extra,
                         frozenset(roles))


_DEEP = "skcontact.classifiers.deep_learning"
_CONV = "skcontact.classifiers.convolution_based"
_HERE = "skcontact.registry"
_SKTIME = "skcontact.interop:build_sktime"
_SUMMARY = "skcontact.classifiers.feature_based:build_summary"

#: Every window classifier by canonical name (see :class:`EstimatorSpec`).
ESTIMATORS = {s.name: s for s in (
    _spec("gru", "GRU", "deep_learning", f"{_DEEP}:GRUClassifier",
          "GRUClassifier: the paper's stacked GRU (3 x 40)", aliases=("GRUClassifier",),
          roles=("paper",)),
    _spec("lstm", "LSTM", "deep_learning", f"{_DEEP}:LSTMClassifier",
          "LSTMClassifier: the paper's stacked LSTM (2 x 48)", aliases=("LSTMClassifier",),
          roles=("paper",)),
    _spec("convtran", "ConvTran", "deep_learning", f"{_DEEP}:ConvTranClassifier",
          "ConvTranClassifier: the paper's best model (tAPE + eRPE)",
          aliases=("ConvTranClassifier",), roles=("paper",)),
    _spec("dummy", "Dummy", "dummy", f"{_HERE}:build_dummy",
          "scikit-learn DummyClassifier(strategy='prior'): the class-prior floor",
          aliases=("floor",)),
    _spec("minirocket", "MiniRocket", "convolution_based", f"{_CONV}:MiniRocketClassifier",
          "MiniRocketClassifier: sktime's MiniRocket transform + ridge, fast path",
          aliases=("MiniRocketClassifier",), extra="sktime", roles=("fast", "baseline")),
    _spec("multirocket", "MultiRocket", "convolution_based", f"{_CONV}:MultiRocketClassifier",
          "MultiRocketClassifier: sktime's MultiRocket transform + ridge",
          aliases=("MultiRocketClassifier",), extra="sktime", roles=("fast", "baseline")),
    _spec("hydra", "Hydra", "convolution_based", f"{_CONV}:HydraClassifier",
          "HydraClassifier: competing convolutional kernels + ridge, in torch",
          aliases=("HydraClassifier",), roles=("fast",)),
    _spec("minirocket-sktime", "MiniRocket (sktime)", "interop", _SKTIME,
          "sktime RocketClassifier(rocket_transform='minirocket') as is", extra="sktime"),
    _spec("arsenal", "Arsenal", "interop", _SKTIME,
          "sktime Arsenal: an ensemble of ROCKET ridge classifiers (probabilities)",
          extra="sktime"),
    _spec("knn-dtw", "1-NN DTW", "interop", _SKTIME,
          "sktime 1-NN with DTW (Sakoe-Chiba band of 10 %)", extra="sktime"),
    _spec("summary", "Summary", "feature_based", _SUMMARY,
          "SummaryFeatures + random forest (200 trees): sktime's SummaryClassifier, fast"),
    _spec("summary-sktime", "Summary (sktime)", "interop", _SKTIME,
          "sktime SummaryClassifier as is (slow on many windows)", extra="sktime"),
    _spec("convtran-sktime", "ConvTran (sktime)", "interop", _SKTIME,
          "sktime ConvTranClassifierTorch, set up like ConvTranClassifier", extra="sktime"),
)}

_LOOKUP = {key.lower(): s for s in ESTIMATORS.values() for key in (s.name, s.display, *s.aliases)}


def spec(name: str, *, role: str | None = None) -> EstimatorSpec:
    """The :class:`EstimatorSpec` a name or alias (any case) names, of ``role`` if given.

    Examples
    --------
    >>> spec("ConvTranClassifier").name
    'convtran'
    >>> spec("hydra", role="paper")
    Traceback (most recent call last):
    ...
    ValueError: name must be one of ['convtran', 'gru', 'lstm'] (any case), got 'hydra'
    """
    found = _LOOKUP.get(name.lower()) if isinstance(name, str) else None
    if found is None or (role is not None and role not in found.roles):
        raise ValueError(f"name must be one of {sorted(names(role))} (any case), got {name!r}")
    return found


def names(role: str | None = None) -> tuple[str, ...]:
    """Canonical names, in the registry's order, of ``role`` (all when None).

    Examples
    --------
    >>> names("fast")
    ('minirocket', 'multirocket', 'hydra')
    """
    return tuple(n for n, s in ESTIMATORS.items() if role is None or role in s.roles)


def make(name: str, *, random_state=None, role: str | None = None, **params):
    """Build the window classifier ``name`` names (any case, or an alias).

    Parameters
    ----------
    name : str
        A name of :data:`ESTIMATORS` or an alias.
    random_state : int, RandomState or None
        Its seed (every one takes it).
    role : str or None
        Refuse names outside this role.
    **params
        Set on the built estimator (``set_params``).

    Examples
    --------
    >>> net = make("GRU", random_state=0, max_epochs=2)
    >>> type(net).__name__, net.max_epochs, net.random_state
    ('GRUClassifier', 2, 0)
    """
    return spec(name, role=role).make(random_state=random_state, **params)


def build_dummy(spec: EstimatorSpec, random_state=None):
    """The class-prior floor.

    Examples
    --------
    >>> build_dummy(ESTIMATORS["dummy"])
    DummyClassifier()
    """
    from sklearn.dummy import DummyClassifier

    return DummyClassifier(strategy="prior", random_state=random_state)


#: Baselines by name: a one-line description of each (see :func:`make_baseline`).
BASELINES = {name: ESTIMATORS[name].description for name in names("baseline")}


def make_baseline(name: str, *, random_state=None, **params):
    """Build one of the benchmark baselines for the window-level estimator slot.

    Parameters
    ----------
    name : str
        A key of :data:`BASELINES` (any case).
    random_state : int, RandomState or None
        Seed of the baseline (every one of them takes it).
    **params
        Parameters set on the built estimator (``set_params``), e.g.
        ``estimator__num_epochs=50`` for ``"convtran-sktime"``.

    Returns
    -------
    estimator
        A scikit-learn classifier taking ``(n, n_channels, length)`` windows.

    Examples
    --------
    >>> from skcontact.registry import make_baseline
    >>> make_baseline("dummy")
    DummyClassifier()
    >>> make_baseline("dummy", random_state=0)
    DummyClassifier(random_state=0)
    >>> make_baseline("MiniRocket", random_state=0, n_kernels=840)
    MiniRocketClassifier(n_kernels=840, random_state=0)
    """
    return make(name, random_state=random_state, role="baseline", **params)
