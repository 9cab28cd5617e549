"""The scenario of one simulated recording: what is drawn before the physics runs.

:func:`make_scenario` draws, from one seed, the object instance, its placement as built by
hand (the setup slightly off), the motion's timing, the controller's gravity model and
the contact sensor with the robot's measurement noise (:class:`SensorModel`); the
:class:`Scenario` holds them all, and :func:`~skcontact.simulation.run_scenario` simulates
it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from numbers import Integral

import numpy as np

from . import objects
from .catalogue import resolve_setup
from .motions import MOTIONS, Motion, check_motion
from .placement import Setup, placement_problem
from .robot import RobotParams, check_robot

#: Rest before the first pass and after the last one (s).
LEAD = (0.5, 0.7)
TAIL = 0.3
#: Rest at the start configuration between passes (s).
DWELL = (0.3, 0.5)


@dataclass(frozen=True)
class SensorModel:
    """The contact sensor on the object and the robot's measurement noise.

    Attributes
    ----------
    rate : float
        Mean row rate of the contact sensor (Hz); intervals vary by ±30 %.
    threshold : float
        Normal force (N) above which the sensor reports rows.
    clock_offset : float
        Offset of the sensor's time stamps from the robot's clock (s).
    stamp_jitter : float
        Standard deviation of each row's time stamp (s).
    tau_noise, tau_offset : tuple of 7 floats
        Standard deviation (Nm) and calibration offset (Nm) of the joint torque sensors.
    q_noise, dq_noise : float
        Standard deviation of the measured joint position (rad) and velocity (rad/s).

    Examples
    --------
    >>> from skcontact.simulation import make_scenario
    >>> sensor = make_scenario("a2", "s1", "human", random_state=0).sensor
    >>> len(sensor.tau_noise), len(sensor.tau_offset), sensor.rate > 0, sensor.threshold > 0
    (7, 7, True, True)
    """

    rate: float
    threshold: float
    clock_offset: float
    stamp_jitter: float
    tau_noise: tuple
    tau_offset: tuple
    q_noise: float
    dq_noise: float

    @classmethod
    def sample(cls, rng: np.random.Generator) -> SensorModel:
        """Draw a sensor and noise model."""
        return cls(
            rate=float(rng.uniform(150.0, 400.0)),
            threshold=float(rng.uniform(2.0, 10.0)),
            clock_offset=float(rng.uniform(-0.005, 0.005)),
            stamp_jitter=float(rng.uniform(0.0002, 0.001)),
            tau_noise=tuple(float(v) for v in rng.uniform(0.03, 0.10, 7)),
            tau_offset=tuple(float(v) for v in rng.normal(0.0, 0.15, 7)),
            q_noise=float(rng.uniform(1e-5, 4e-5)),
            dq_noise=float(rng.uniform(5e-4, 2e-3)),
        )


@dataclass(frozen=True)
class Scenario:
    """Everything that determines one simulated recording.

    Attributes
    ----------
    motion, setup_name : str
        Motion and setup name (``"custom"`` for a :class:`~skcontact.simulation.Setup`
        given directly).
    setup : Setup
        The placement as built for this run (the catalogue setup, slightly off).
    label : str
        Object class.
    obj : ObjectParams
        The object instance.
    leg_duration, dwell, lead : float
        Timing of the back-and-forth motion (s).
    n_passes : int
        Number of passes, i.e. of contacts.
    gravity_model : tuple of 8 floats
        The controller's gravity model over the true one, per body (links 1-7, hand).
    sensor : SensorModel
        Contact sensor and measurement noise.
    seed : int
        Seed of the run's noise (and of the draws above when made by :func:`make_scenario`).
    robot : RobotParams
        How the robot differs from the nominal one (default: not at all).
    path : Motion or None
        The motion itself when it is none of :data:`~skcontact.simulation.MOTIONS` (a
        generated one); None for a named motion.

    Examples
    --------
    >>> from skcontact.simulation import make_scenario
    >>> scenario = make_scenario("a4", "s1", "pvc", random_state=0, n_passes=2)
    >>> scenario.motion, scenario.setup_name, scenario.label, scenario.n_passes
    ('a4', 's1', 'pvc', 2)
    >>> scenario == make_scenario("a4", "s1", "pvc", random_state=0, n_passes=2)  # same seed
    True
    >>> scenario.obj.label, scenario.sensor.rate > 0
    ('pvc', True)
    """

    motion: str
    setup_name: str
    setup: Setup
    label: str
    obj: objects.ObjectParams
    leg_duration: float
    dwell: float
    lead: float
    n_passes: int
    gravity_model: tuple
    sensor: SensorModel
    seed: int
    robot: RobotParams = field(default_factory=RobotParams)
    placement: dict = field(default_factory=dict, compare=False)
    path: Motion | None = None

    def motion_definition(self) -> Motion:
        """The motion driven: ``path`` for a motion of no catalogue (a generated one,
        :func:`~skcontact.simulation.random_motions`), else the named one."""
        return self.path if self.path is not None else MOTIONS[self.motion]

    def to_dict(self) -> dict:
        """A JSON-friendly description (stored in :attr:`Recording.meta`); ``"robot"`` only
        for a robot other than the nominal one."""
        robot = {} if self.robot.is_nominal else {"robot": self.robot.to_dict()}
        return {
            "motion": self.motion,
            "setup": self.setup_name,
            "setup_params": self.setup.to_dict(),
            "label": self.label,
            "object": self.obj.to_dict(),
            "leg_duration": self.leg_duration,
            "dwell": self.dwell,
            "lead": self.lead,
            "n_passes": self.n_passes,
            "gravity_model": list(self.gravity_model),
            "sensor": {
                k: (list(v) if isinstance(v, tuple) else v) for k, v in self.sensor.__dict__.items()
            },
            "seed": self.seed,
            **robot,
            **({} if self.path is None else {"path": self.path.to_dict()}),
            "placement": self.placement,
        }


def as_seed(random_state) -> int:
    """An integer seed from an int, a SeedSequence, a Generator or None (a fresh one).

    Examples
    --------
    >>> as_seed(7), as_seed(np.random.SeedSequence(0)) == as_seed(np.random.SeedSequence(0))
    (7, True)
    """
    if isinstance(random_state, (bool, np.bool_)):
        raise TypeError(f"random_state must be an int, a Generator or None, got {random_state!r}")
    if isinstance(random_state, Integral):
        if random_state < 0:
            raise ValueError(f"random_state must be a non-negative int, got {random_state!r}")
        return int(random_state)
    if random_state is None:
        random_state = np.random.SeedSequence()
    if isinstance(random_state, np.random.SeedSequence):
        return int(random_state.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))
    if isinstance(random_state, np.random.Generator):
        return int(random_state.integers(0, 2**63 - 1))
    raise TypeError(
        "random_state must be an int, a numpy SeedSequence or Generator, or None, "
        f"got {type(random_state).__name__}"
    )


def check_n_passes(n_passes) -> int:
    """``n_passes`` as an int, or ValueError unless it is an int >= 1.

    Examples
    --------
    >>> check_n_passes(2)
    2
    """
    if isinstance(n_passes, bool) or not isinstance(n_passes, Integral) or n_passes < 1:
        raise ValueError(f"n_passes must be an int >= 1, got {n_passes!r}")
    return int(n_passes)


def make_scenario(
    motion, setup, label, random_state=None, *, n_passes: int = 4, leg_duration=None,
    robot=None,
) -> Scenario:
    """Draw the scenario of one recording: object instance, placement, timing, sensor.

    Parameters
    ----------
    motion : str
        One of :data:`~skcontact.simulation.MOTIONS` (``"a2"``, ``"a4"``,
        ``"b11"``, ``"c3"``, ``"c4"``).
    setup : str or Setup
        A setup name of the motion's catalogues (``"s1"``..., ``"t1"``..., ``"bm1"``...)
        or a :class:`~skcontact.simulation.Setup`.
    label : {"human", "pvc", "aluminium"}
        Object class.
    random_state : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Seed of everything random in the run.
    n_passes : int, default=4
        Out-and-back passes (contacts).
    leg_duration : float or None
        Duration of one leg (s); None takes the motion's (the paper repeats the same
        predefined motions, so the approach speed at the contact varies only with where
        the object stands along the path).
    robot : RobotParams, dict or None
        The robot (:class:`~skcontact.simulation.RobotParams`, e.g.
        :data:`~skcontact.simulation.ROBOT_B`); None: the nominal one. It draws nothing
        random here, so the same seed gives the same object, placement and timing on
        every robot.

    Returns
    -------
    Scenario

    Examples
    --------
    >>> sc = make_scenario("a2", "s1", "human", random_state=0)
    >>> sc.obj.label, sc.n_passes, sc.seed
    ('human', 4, 0)
    """
    m = check_motion(motion)
    setup_name, base = resolve_setup(m, setup)
    objects.check_label(label)
    robot = check_robot(robot)
    n_passes = check_n_passes(n_passes)
    if leg_duration is not None and not (np.isfinite(leg_duration) and leg_duration > 0.2):
        raise ValueError(f"leg_duration must be a number of seconds > 0.2, got {leg_duration!r}")
    seed = as_seed(random_state)
    rng = np.random.default_rng(seed)
    obj = objects.sample_object(label, rng)
    # re-build the set-up by hand: keep the first slightly-off placement that works
    chosen = base
    for _ in range(20):
        candidate = base.jittered(rng)
        if placement_problem(m, candidate, obj) is None:
            chosen = candidate
            break
    if leg_duration is None:
        leg_duration = m.leg_duration
    return Scenario(
        motion=m.name,
        setup_name=setup_name,
        setup=chosen,
        label=label,
        obj=obj,
        leg_duration=float(leg_duration),
        dwell=float(rng.uniform(*DWELL)),
        lead=float(rng.uniform(*LEAD)),
        n_passes=n_passes,
        gravity_model=tuple(float(v) for v in np.clip(1 + rng.normal(0, 0.02, 8), 0.94, 1.06)),
        sensor=SensorModel.sample(rng),
        seed=seed,
        robot=robot,
        path=None if MOTIONS.get(m.name) == m else m,
    )
