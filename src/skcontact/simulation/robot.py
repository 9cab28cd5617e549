"""Robot-to-robot differences: one arm's dynamics, controller and sensors against another's.

:class:`RobotParams` holds what really differs between two Pandas, or one Panda on two
days: an unmodelled payload, joint friction and damping, the impedance controller's gains,
the torque sensors' noise, bias and quantisation, and the jitter of the 200 Hz sampling.
``RobotParams()`` is the simulator's nominal robot (every split the package ships was
simulated with it; passing it changes no value of a recording). :data:`ROBOT_B` is the
documented second robot of the ``robot-b`` evaluation protocol.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from numbers import Real

import numpy as np

#: Largest sampling-instant offset (ms) that ``sample_jitter`` can give one sample.
MAX_JITTER_MS = 2


@dataclass(frozen=True)
class RobotParams:
    """How a simulated robot differs from the nominal one (every default: no difference).

    Attributes
    ----------
    payload : float, default=0.0
        Mass (kg) on the hand, 10 cm beyond the flange, that the controller's gravity model
        does not know (a tool or gripper fingers left out of the model).
    friction_scale, damping_scale : float, default=1.0
        Factors on the joints' Coulomb friction and viscous damping
        (:data:`~skcontact.simulation.panda.JOINT_FRICTION`, ``JOINT_DAMPING``): worn or
        cold drives.
    stiffness_gain, damping_gain : float, default=1.0
        Factors on the joint impedance controller's gains ``K`` and ``D``
        (:data:`~skcontact.simulation.controller.STIFFNESS`, ``DAMPING``): another user's
        controller settings.
    tau_noise_scale : float, default=1.0
        Factor on each recording's torque-sensor noise (its standard deviation).
    tau_bias : tuple of 7 floats, default=zeros
        Bias (Nm) every torque sensor of this robot adds, on top of each recording's own
        calibration offset.
    tau_quantum : float, default=0.0
        Resolution (Nm) of the measured joint torques ``tau_J`` (0: not quantised).
    sample_jitter : float, default=0.0
        Standard deviation (s) of each 200 Hz sample's instant around its nominal tick,
        rounded to the 1 kHz control period and clipped to ±2 ms; the time stamps stay
        nominal (a robot that stamps its packets with the period it should have).

    Examples
    --------
    >>> from skcontact.simulation import ROBOT_B, RobotParams
    >>> RobotParams().is_nominal, ROBOT_B.is_nominal
    (True, False)
    >>> RobotParams.from_dict(ROBOT_B.to_dict()) == ROBOT_B
    True
    """

    payload: float = 0.0
    friction_scale: float = 1.0
    damping_scale: float = 1.0
    stiffness_gain: float = 1.0
    damping_gain: float = 1.0
    tau_noise_scale: float = 1.0
    tau_bias: tuple = (0.0,) * 7
    tau_quantum: float = 0.0
    sample_jitter: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            if f.name == "tau_bias":
                continue
            value = getattr(self, f.name)
            positive = f.name.endswith(("_scale", "_gain"))
            if (isinstance(value, bool) or not isinstance(value, Real)
                    or not np.isfinite(value) or value < 0 or (positive and value == 0)):
                bound = "> 0" if positive else ">= 0"
                raise ValueError(f"RobotParams.{f.name} must be a finite number {bound}, "
                                 f"got {value!r}")
        bias = tuple(float(v) for v in np.ravel(np.asarray(self.tau_bias, dtype=float)))
        if len(bias) != 7 or not np.all(np.isfinite(bias)):
            raise ValueError(f"RobotParams.tau_bias must be 7 finite numbers (Nm, joints 1-7), "
                             f"got {self.tau_bias!r}")
        object.__setattr__(self, "tau_bias", bias)

    @property
    def is_nominal(self) -> bool:
        """Whether this is the simulator's nominal robot."""
        return self == RobotParams()

    def to_dict(self) -> dict:
        """The parameters as a JSON-friendly dict."""
        out = asdict(self)
        out["tau_bias"] = list(self.tau_bias)
        return out

    @classmethod
    def from_dict(cls, values: dict) -> RobotParams:
        """The parameters from :meth:`to_dict`'s dict."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"robot parameters must be among {sorted(known)}, got {unknown}")
        return cls(**{k: tuple(v) if k == "tau_bias" else v for k, v in values.items()})


def check_robot(robot) -> RobotParams:
    """A :class:`RobotParams` from None (nominal), a RobotParams or a dict of its fields.

    Examples
    --------
    >>> check_robot(None).is_nominal, check_robot({"payload": 0.5}).payload
    (True, 0.5)
    """
    if robot is None:
        return RobotParams()
    if isinstance(robot, RobotParams):
        return robot
    if isinstance(robot, dict):
        return RobotParams.from_dict(robot)
    raise TypeError(f"robot must be a RobotParams, a dict of its fields or None, "
                    f"got {type(robot).__name__}")


def record_ticks(n_ms: int, every: int, robot: RobotParams, seed: int) -> np.ndarray:
    """The control periods (ms index) at which the 200 Hz samples are taken.

    ``every``-th ticks for a robot without sampling jitter; otherwise each shifted by its
    own rounded, clipped normal draw (stream ``[seed, 3]``), kept inside the run.

    Examples
    --------
    >>> record_ticks(20, 5, RobotParams(), 0).tolist()
    [0, 5, 10, 15]
    >>> ticks = record_ticks(2000, 5, RobotParams(sample_jitter=0.001), 0)
    >>> int(np.abs(ticks - np.arange(0, 2000, 5)).max()) <= MAX_JITTER_MS
    True
    """
    ticks = np.arange(0, n_ms, every)
    if robot.sample_jitter == 0:
        return ticks
    rng = np.random.default_rng([seed, 3])
    shift = np.rint(rng.normal(0.0, robot.sample_jitter * 1e3, ticks.size)).astype(int)
    return np.clip(ticks + np.clip(shift, -MAX_JITTER_MS, MAX_JITTER_MS), 0, n_ms - 1)


#: Robot B of the ``robot-b`` protocol: a 0.8 kg unmodelled payload, 1.5x joint friction,
#: 2x viscous damping, impedance gains K x0.75 and D x0.8, torque sensors twice as noisy,
#: biased by 0.1-0.4 Nm and read at 0.02 Nm resolution, and 1 ms of sampling jitter. Chosen
#: before any model was scored on it, as plausible differences between two arms or two
#: days, not to make any method look good or bad.
ROBOT_B = RobotParams(
    payload=0.8,
    friction_scale=1.5,
    damping_scale=2.0,
    stiffness_gain=0.75,
    damping_gain=0.8,
    tau_noise_scale=2.0,
    tau_bias=(0.3, -0.4, 0.2, 0.35, -0.15, 0.1, -0.1),
    tau_quantum=0.02,
    sample_jitter=0.001,
)
