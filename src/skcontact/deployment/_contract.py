"""The deployment contract: what save, export, the backends and streaming ask an estimator.

Two levels (``docs/architecture.md``, "The deployment contract"):

* a **window classifier** (a network, Hydra, MiniRocket, MultiRocket) offers
  ``inference_module()`` — a new torch module, eval mode, on the CPU, mapping float32
  ``(batch, n_channels, n_timepoints)`` to ``(batch, n_classes)`` probabilities in its
  ``classes_`` order (one-hot rows of ``predict``'s decision for a head without
  ``predict_proba``; TypeError for a head it cannot express) — and ``fitted_state()`` /
  ``restore_fitted_state(meta, arrays)`` (JSON data and named arrays, no pickle);
* a **contact classifier** (:class:`~skcontact.ContactClassifier`,
  :class:`~skcontact.training.AugmentedClassifier`, :class:`~skcontact.training.SeedEnsemble`)
  offers ``deployment_spec()``: a :class:`DeploymentSpec` (classes, channels, decision
  schedule, vote, window probabilities, window module) and the same two state methods.

:func:`deployment_spec` reads the spec of any of them, and of a scikit-learn
:class:`~sklearn.pipeline.Pipeline` whose transformers offer ``inference_module()`` (a
:class:`~skcontact.training.ChannelScaler`) before a contact classifier. Deployment code
asks these methods; it never tests for a class.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import ClassVar

import numpy as np
import torch

from ..exit_rule import ExitRule


class _Chain(torch.nn.Module):
    """Transformer modules, then a window module (a pipeline's)."""

    def __init__(self, modules):
        super().__init__()
        self.steps = torch.nn.ModuleList(modules)

    def forward(self, x):
        for step in self.steps:
            x = step(x)
        return x

    def runtime_node(self, graph, x) -> dict:
        """The bundle's ``chain`` node (:class:`~skcontact.deployment.RuntimeGraph`)."""
        return {"op": "chain", "steps": graph.nodes(self.steps, x)}


class _Columns(torch.nn.Module):
    """A module's probability columns placed at their class indices among ``n_classes``
    (a window estimator that saw fewer classes than the contact classifier)."""

    def __init__(self, module, columns, n_classes: int):
        super().__init__()
        self.module = module
        placement = torch.zeros(len(columns), n_classes)
        placement[torch.arange(len(columns)), torch.as_tensor(columns, dtype=torch.long)] = 1
        self.register_buffer("placement", placement)

    def forward(self, x):
        return self.module(x) @ self.placement

    def runtime_node(self, graph, x) -> dict:
        """A ``chain`` of the module's node and a ``columns`` node."""
        inner, _ = graph.node(self.module, x)
        return {"op": "chain", "steps": [
            inner, {"op": "columns", "placement": graph.array("placement", self.placement)}]}


class _OneHot(torch.nn.Module):
    """One-hot rows of a module's arg-max (first maximum): a hard-voting member's vote."""

    def __init__(self, module, n_classes: int):
        super().__init__()
        self.module = module
        self.register_buffer("eye", torch.eye(n_classes))

    def forward(self, x):
        return self.eye[self.module(x).argmax(dim=-1)]

    def runtime_node(self, graph, x) -> dict:
        """The bundle's ``onehot`` node around the module's."""
        return {"op": "onehot", "inner": graph.node(self.module, x)[0],
                "n_classes": int(self.eye.shape[0])}


class _Mean(torch.nn.Module):
    """The mean of the members' outputs."""

    def __init__(self, modules):
        super().__init__()
        self.members = torch.nn.ModuleList(modules)

    def forward(self, x):
        total = self.members[0](x)
        for member in self.members[1:]:
            total = total + member(x)
        return total / len(self.members)

    def runtime_node(self, graph, x) -> dict:
        """The bundle's ``mean`` node of the members' nodes."""
        return {"op": "mean", "members": [graph.node(m, x)[0] for m in self.members]}


class UndeployableError(TypeError):
    """A fitted contact classifier whose decision no spec expresses (a
    :class:`DeploymentSpec`: one decision schedule, one vote, one window module; a
    :class:`CascadeSpec`: exits that share channels, sampling and onset and vote without
    early-decision rules): its ``deployment_spec()`` raises this, naming why. It still
    saves and loads (:func:`~skcontact.deployment.save`, through its ``fitted_state()``);
    streaming, export and the bundle refuse it with the message.

    Examples
    --------
    >>> issubclass(UndeployableError, TypeError)
    True
    """


@dataclass(frozen=True, eq=False)
class DeploymentSpec:
    """What a fitted contact classifier gives deployment: how it decides, one window at a
    time, and with what model.

    Attributes
    ----------
    owner : str
        The estimator it describes, for messages (``"ContactClassifier(HydraClassifier)"``).
    classes : ndarray
        Contact labels; the columns of every window probability.
    n_features_in : int
        Channels per sample.
    schedule : WindowSchedule
        The voting windows (length, offset, stride, N_p, onset index, sampling rate).
    vote : MajorityVote
        The fitted vote (its early-decision rules included).
    window_proba : callable
        ``window_proba(windows)``: float32 ``(n, n_channels, length)`` -> ``(n, n_classes)``
        window probabilities (or one-hot votes), computed by the estimator itself: the
        ``"estimator"`` backend.
    window_module : callable
        ``window_module()``: a new torch module computing ``window_proba``, or TypeError
        saying why there is none (use :meth:`module`).
    check_segments : callable
        ``check_segments(X)``: contact segments validated for this classifier, 3-D.
    window_columns : ndarray of int or None
        Class index of each column of ``window_module()``'s output when it has fewer
        columns than ``classes`` (None: all, in order).
    guarantee : dict or None
        The recall guarantee the vote's priority rule carries (a
        :class:`~skcontact.safety.RecallGuarantee`'s ``target_class``, ``recall``,
        ``confidence``, ``threshold``, ``n_calibration_recordings``), None without one.
    decision : str
        ``"vote"`` (a class attribute; a :class:`CascadeSpec`'s is ``"cascade"``).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> X, y = np.zeros((4, 3, 100), dtype="float32"), ["human", "pvc", "pvc", "pvc"]
    >>> spec = ContactClassifier(estimator=DummyClassifier()).fit(X, y).deployment_spec()
    >>> spec.owner, spec.schedule.n_windows, spec.window_proba(X[:1, :, :40]).tolist()
    ('ContactClassifier(DummyClassifier)', 15, [[0.25, 0.75]])
    >>> try:
    ...     spec.module()
    ... except TypeError as error:
    ...     print(str(error)[:60])
    the window estimator DummyClassifier has no inference_module
    """

    owner: str
    classes: np.ndarray
    n_features_in: int
    schedule: object
    vote: object
    window_proba: Callable[[np.ndarray], np.ndarray]
    window_module: Callable[[], torch.nn.Module]
    check_segments: Callable[[object], np.ndarray]
    window_columns: np.ndarray | None = field(default=None)
    guarantee: dict | None = field(default=None)
    #: How the spec decides (the bundle's ``decision``): one vote over one schedule.
    decision: ClassVar[str] = "vote"

    def deployment_spec(self) -> DeploymentSpec:
        """The spec itself: a spec is accepted wherever an estimator is."""
        return self

    @property
    def period_ms(self) -> float:
        """Sampling period (the schedule's)."""
        return self.schedule.period_ms

    @property
    def input_shape(self) -> tuple[int, int]:
        """``(n_channels, length)`` of one voting window."""
        return (int(self.n_features_in), int(self.schedule.length))

    def module(self) -> torch.nn.Module:
        """A new torch module, eval mode, on the CPU: float32 windows ``(batch,
        n_channels, length)`` -> ``(batch, n_classes)`` probabilities in ``classes``
        order (what :attr:`window_proba` computes).

        Raises
        ------
        TypeError
            If the classifier has no such module, naming it and why.
        """
        module = self.window_module()
        if self.window_columns is not None:
            module = _Columns(module, self.window_columns, len(self.classes))
        return module.to("cpu").eval()

    def unavailable_reason(self) -> str | None:
        """Why :meth:`module` raises (its message), or None when the module exists.

        Builds the module once to find out.
        """
        try:
            self.module()
        except TypeError as error:
            return str(error)
        return None


@dataclass(frozen=True, eq=False)
class CascadeSpec:
    """What a fitted exit cascade (:class:`~skcontact.cascade.ExitCascade`) gives
    deployment: one :class:`DeploymentSpec` per exit, the exits' decision times and the
    rule that resolves them in order.

    Every exit reads the same channels at the same sampling rate from the same onset
    and votes over all its windows (no early-decision rules: the cascade's rule decides
    when to stop); it is checked at construction.

    Attributes
    ----------
    owner : str
        The cascade, for messages.
    classes : ndarray
        Contact labels; every exit's classes.
    exits : tuple of DeploymentSpec
        Exit k's windows, vote and model.
    exit_ms : tuple of float
        Exit k's decision time (ms after the onset), strictly increasing: its last
        window's end.
    rule : ExitRule
        λ, τ and the target's column.
    guarantee : dict
        The calibration's statement: ``max_excess_error``, ``confidence``, ``recall`` and
        ``target_class`` (None without a guard), ``n_calibration_recordings``.
    decision : str
        ``"cascade"`` (a class attribute; a :class:`DeploymentSpec`'s is ``"vote"``).

    Raises
    ------
    UndeployableError
        At construction, naming the exit: early-decision rules in its vote, other
        channels, sampling rate, onset or classes, or a decision time that is not its
        last window's end; fewer than two exits or times not increasing.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact.exit_rule import ExitRule
    >>> from skcontact.presets import decide_at
    >>> X, y = np.zeros((4, 3, 100), dtype="float32"), ["human", "pvc", "pvc", "pvc"]
    >>> exits = [decide_at(ms, DummyClassifier(), prefix=True).fit(X, y).deployment_spec()
    ...          for ms in (25, 50)]
    >>> spec = CascadeSpec("two exits", exits[0].classes, tuple(exits), (25.0, 50.0),
    ...                    ExitRule(0.9), {})
    >>> spec.n_features_in, spec.period_ms, spec.capacity
    (3, 5.0, 50)
    """

    owner: str
    classes: np.ndarray
    exits: tuple
    exit_ms: tuple
    rule: ExitRule
    guarantee: dict
    #: How the spec decides (the bundle's ``decision``): exits resolved by a rule.
    decision: ClassVar[str] = "cascade"

    def __post_init__(self):
        if len(self.exits) < 2 or len(self.exit_ms) != len(self.exits) or any(
                np.diff(self.exit_ms) <= 0):
            raise UndeployableError(
                f"{self.owner}: a cascade needs two or more exits at strictly increasing "
                f"times, got {len(self.exits)} exits at {list(self.exit_ms)} ms")
        first = self.exits[0]
        n_classes = len(self.classes)
        if self.rule.target_index is not None and not self.rule.target_index < n_classes:
            raise UndeployableError(f"{self.owner}: the rule's target_index "
                                    f"{self.rule.target_index} is not a class index")
        for k, spec in enumerate(self.exits):
            schedule = spec.schedule
            problem = (
                "early-decision rules in its vote (an exit votes over all its windows; the "
                "cascade's rule decides when to stop)"
                if spec.vote.check_rules(len(spec.classes), spec.classes).active
                else "other classes" if not np.array_equal(spec.classes, self.classes)
                else "other channels" if spec.n_features_in != first.n_features_in
                else "another sampling rate"
                if schedule.sampling_rate != first.schedule.sampling_rate
                else "another onset_index" if schedule.onset_index != first.schedule.onset_index
                else f"its last window ending at {schedule.latency_ms(schedule.n_windows):g} "
                     f"ms, not at its decision time {self.exit_ms[k]:g} ms"
                if not abs(schedule.latency_ms(schedule.n_windows) - self.exit_ms[k]) < 1e-9
                else None)
            if problem:
                raise UndeployableError(
                    f"{self.owner}: exit {k} ({spec.owner}) has {problem}; the cascade is "
                    "deployed only with exits that share channels, sampling and onset and "
                    "vote without early-decision rules")

    def deployment_spec(self) -> CascadeSpec:
        """The spec itself: a spec is accepted wherever an estimator is."""
        return self

    @property
    def n_features_in(self) -> int:
        """Channels per sample (every exit's)."""
        return int(self.exits[0].n_features_in)

    @property
    def period_ms(self) -> float:
        """Sampling period (every exit's)."""
        return self.exits[0].schedule.period_ms

    @property
    def capacity(self) -> int:
        """Samples of history the exits' windows need when they are predicted on (the
        longest exit's)."""
        return max(s.schedule.length + max(0, 1 - s.schedule.offset) for s in self.exits)

    def check_segments(self, X) -> np.ndarray:
        """Contact segments validated for the cascade (every exit's windows), 3-D."""
        X3 = self.exits[0].check_segments(X)
        for k, spec in enumerate(self.exits):
            spec.schedule.check(X3.shape[-1], f"exit {k}'s voting windows")
        return X3

    def module(self) -> torch.nn.Module:
        """Refused: the cascade has one window model per exit.

        Raises
        ------
        TypeError
            Always, saying what to export instead.
        """
        raise TypeError(single_model_message(self))


def single_model_message(spec, what: str = "this") -> str:
    """Why one window model of a cascade's spec cannot be had (``what``: who asks)."""
    return (f"{what} takes one window model, and {spec.owner} decides with one per exit "
            f"({len(spec.exits)}): export each exit alone (the cascade's exits_[k], a "
            "fixed-time classifier) or the whole decision with export_bundle")


def single_spec(model, what: str) -> DeploymentSpec:
    """:func:`deployment_spec` of a model that must have one window model (``what``
    names who asks, for the message), or TypeError for a cascade.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> X, y = np.zeros((4, 3, 100), dtype="float32"), ["human", "pvc", "pvc", "pvc"]
    >>> single_spec(ContactClassifier(estimator=DummyClassifier()).fit(X, y), "export").owner
    'ContactClassifier(DummyClassifier)'
    """
    spec = deployment_spec(model)
    if spec.decision == "cascade":
        raise TypeError(single_model_message(spec, what))
    return spec


def deployment_spec(model) -> DeploymentSpec:
    """The :class:`DeploymentSpec` of a fitted contact-level model.

    Parameters
    ----------
    model : fitted estimator or DeploymentSpec
        Anything with ``deployment_spec()`` (:class:`~skcontact.ContactClassifier`,
        :class:`~skcontact.training.AugmentedClassifier`,
        :class:`~skcontact.training.SeedEnsemble`, a spec), or a
        :class:`~sklearn.pipeline.Pipeline` of transformers with ``inference_module()``
        (e.g. :class:`~skcontact.training.ChannelScaler`; their modules must act on every
        time point alone, as per-channel scaling does) and such a model as its last step.

    Returns
    -------
    DeploymentSpec

    Raises
    ------
    TypeError
        If ``model`` is none of these, naming it (and the pipeline step).
    sklearn.exceptions.NotFittedError
        If it is not fitted.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.pipeline import make_pipeline
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.training import ChannelScaler
    >>> X, y = np.ones((4, 3, 100), dtype="float32"), ["human", "pvc", "pvc", "pvc"]
    >>> pipe = make_pipeline(ChannelScaler(), ContactClassifier(estimator=DummyClassifier()))
    >>> deployment_spec(pipe.fit(X, y)).owner
    'Pipeline(ChannelScaler, ContactClassifier(DummyClassifier))'
    """
    method = getattr(model, "deployment_spec", None)
    if callable(method):
        return method()
    from sklearn.pipeline import Pipeline

    if isinstance(model, Pipeline):
        return _pipeline_spec(model)
    raise TypeError(
        f"{type(model).__name__} has no deployment spec: deployment takes a fitted "
        "ContactClassifier, AugmentedClassifier, SeedEnsemble, or a Pipeline of "
        "ChannelScaler(s) and one of these (or any estimator with deployment_spec())"
    )


def _pipeline_spec(pipeline) -> DeploymentSpec:
    *transformers, (_, last) = [(name, step) for name, step in pipeline.steps
                                if step not in (None, "passthrough")]
    for name, step in transformers:
        if not callable(getattr(step, "inference_module", None)):
            raise TypeError(
                f"pipeline step {name!r} ({type(step).__name__}) has no inference_module(): "
                "deployment folds only transformers that offer one (e.g. ChannelScaler) "
                "into the window model"
            )
    final = single_spec(last, "a pipeline's deployment")
    steps = [step for _, step in transformers]

    def window_proba(windows):
        for step in steps:
            windows = step.transform(windows)
        return final.window_proba(windows)

    def window_module():
        return _Chain([*(step.inference_module() for step in steps), final.module()])

    owner = ", ".join([*(type(step).__name__ for step in steps), final.owner])
    return replace(final, owner=f"Pipeline({owner})", window_proba=window_proba,
                   window_module=window_module, window_columns=None)


def window_module_of(estimator, owner: str) -> torch.nn.Module:
    """``estimator.inference_module()`` (a window classifier's), or TypeError naming
    ``owner`` and the estimator when it has none.

    Examples
    --------
    >>> from sklearn.dummy import DummyClassifier
    >>> try:
    ...     window_module_of(DummyClassifier(), "ContactClassifier")
    ... except TypeError as error:
    ...     print(str(error)[:58])
    the window estimator DummyClassifier has no inference_modu
    """
    method = getattr(estimator, "inference_module", None)
    if not callable(method):
        raise TypeError(
            f"the window estimator {type(estimator).__name__} has no inference_module() "
            f"(in {owner}): only its own predict_proba/predict computes its probabilities"
        )
    return method()


def mean_spec(specs, owner: str) -> DeploymentSpec:
    """One spec for the mean of several contact classifiers' scores (a seed ensemble).

    The members' window modules (for hard-voting members their one-hot votes) are averaged
    and the mean soft-voted: exactly the mean of the members' ``predict_proba`` when they
    share the decision schedule, the classes, and have no early-decision rules.

    Raises
    ------
    ValueError
        If the members differ in schedule, classes or channels, or a vote has
        early-decision rules (the mean is then not what the ensemble decides).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> X, y = np.zeros((4, 3, 100), dtype="float32"), ["human", "pvc", "pvc", "pvc"]
    >>> specs = [ContactClassifier(estimator=DummyClassifier()).fit(X, y).deployment_spec()
    ...          for _ in range(2)]
    >>> spec = mean_spec(specs, "SeedEnsemble")
    >>> spec.vote.kind, spec.window_proba(X[:1, :, :40]).tolist()   # hard members: one-hot
    ('soft', [[0.0, 1.0]])
    """
    first = specs[0]
    for i, spec in enumerate(specs):
        problem = (
            "another decision schedule" if spec.schedule != first.schedule
            else "other classes" if not np.array_equal(spec.classes, first.classes)
            else "other channels" if spec.n_features_in != first.n_features_in
            else "early-decision rules in its vote" if spec.vote.check_rules(
                len(spec.classes), spec.classes).active
            else None
        )
        if problem:
            raise ValueError(
                f"{owner}: member {i} ({spec.owner}) has {problem}; deployment runs the "
                "members' mean only for members with one decision schedule and classes and "
                "no early-decision rules"
            )
    n_classes = len(first.classes)
    eye = np.eye(n_classes)

    def member_proba(spec, windows):
        proba = spec.window_proba(windows)
        return eye[np.argmax(proba, axis=1)] if spec.vote.kind == "hard" else proba

    def window_proba(windows):
        return np.mean([member_proba(spec, windows) for spec in specs], axis=0)

    def window_module():
        return _Mean([_OneHot(spec.module(), n_classes) if spec.vote.kind == "hard"
                      else spec.module() for spec in specs])

    from ..voting import MajorityVote

    vote = MajorityVote(kind="soft", n_predictions=first.schedule.n_windows,
                        stride=first.schedule.step).fit()
    return replace(first, owner=f"{owner}({first.owner} x {len(specs)})", vote=vote,
                   window_proba=window_proba, window_module=window_module,
                   window_columns=None)
