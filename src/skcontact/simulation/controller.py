"""The joint impedance controller of the paper's robot, running at 1 kHz.

``tau = K (q_d - q) + D (dq_d - dq) + c(q, dq)``, the Coriolis and centrifugal torque ``c``
from the model, the rate of change of the command limited to 1 Nm per millisecond and the
command saturated so that, with the robot's own gravity compensation added, the joint
torque stays within the limits: the behaviour of Franka's joint impedance example
controller. The gains are that controller's defaults. The law acts on the measured
link-side joint positions and velocities; the motors apply the command plus the gravity
compensation of the robot's model (:class:`RobotModel`) on the motor side of the elastic
joints, as Franka's torque-controlled drives do.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from functools import lru_cache

import mujoco
import numpy as np

from .panda import TORQUE_LIMITS, scene_xml

#: Joint stiffness (Nm/rad) and damping (Nm s/rad) of Franka's joint impedance example.
STIFFNESS = np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])
DAMPING = np.array([50.0, 50.0, 50.0, 50.0, 30.0, 25.0, 15.0])
#: Largest change of the commanded torque per control period (Nm), i.e. 1000 Nm/s.
MAX_TORQUE_STEP = 1.0
#: Control period (s).
CONTROL_PERIOD = 1e-3


@dataclass
class JointImpedanceController:
    """Joint impedance law with torque-rate limiting and saturation.

    Parameters
    ----------
    stiffness, damping : ndarray of shape (7,)
        Gains ``K`` (Nm/rad) and ``D`` (Nm s/rad).
    max_torque_step : float
        Largest change of the command per call (Nm).
    torque_limits : ndarray of shape (7,)
        Joint torque limits (Nm), applied to command plus gravity torque.

    Examples
    --------
    >>> import numpy as np
    >>> ctrl = JointImpedanceController()
    >>> z = np.zeros(7)
    >>> ctrl(z, z, np.full(7, 0.01), z, z, z).round(2).tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.5]
    """

    stiffness: np.ndarray = field(default_factory=lambda: STIFFNESS.copy())
    damping: np.ndarray = field(default_factory=lambda: DAMPING.copy())
    max_torque_step: float = MAX_TORQUE_STEP
    torque_limits: np.ndarray = field(default_factory=lambda: TORQUE_LIMITS.copy())

    def __post_init__(self):
        self._last = np.zeros(len(self.stiffness))

    def reset(self, command=None):
        """Forget the last command (or set it, to start without a rate-limited ramp)."""
        self._last = np.zeros(len(self.stiffness)) if command is None else np.array(command)

    def __call__(self, q, dq, q_d, dq_d, coriolis, gravity) -> np.ndarray:
        """Commanded joint torque without gravity (Nm) for one control period.

        Parameters
        ----------
        q, dq : ndarray of shape (7,)
            Measured joint position (rad) and velocity (rad/s).
        q_d, dq_d : ndarray of shape (7,)
            Desired joint position and velocity.
        coriolis : ndarray of shape (7,)
            Model Coriolis and centrifugal torque (Nm).
        gravity : ndarray of shape (7,)
            The robot's gravity compensation torque (Nm), added outside the controller.

        Returns
        -------
        ndarray of shape (7,)
        """
        tau = self.stiffness * (q_d - q) + self.damping * (dq_d - dq) + coriolis
        step = self.max_torque_step
        tau = np.clip(tau, self._last - step, self._last + step)
        tau = np.clip(tau, -self.torque_limits - gravity, self.torque_limits - gravity)
        self._last = tau
        return tau


@lru_cache(maxsize=1)
def _rigid_arm():
    return mujoco.MjModel.from_xml_string(scene_xml(elastic=False, gravcomp=0.0))


class RobotModel:
    """The robot's own rigid-body model: gravity and Coriolis torque at measured ``q, dq``.

    Franka's controller computes them from its identified model and the link-side
    measurements; an error of the gravity model is a factor per body on its mass.

    Parameters
    ----------
    mass_factors : array-like of shape (8,), default=1.0
        The model's mass over the true mass per body (links 1-7, hand).

    Examples
    --------
    >>> rm = RobotModel()
    >>> coriolis, gravity = rm(np.array([0, -0.5, 0, -2.0, 0, 1.6, 0.8]), np.zeros(7))
    >>> float(np.abs(coriolis).max()), bool(abs(gravity[1]) > 1)
    (0.0, True)
    """

    def __init__(self, mass_factors=1.0):
        base = _rigid_arm()
        factors = np.broadcast_to(np.asarray(mass_factors, dtype=float), (8,))
        self._gravity = copy.copy(base)
        for i, name in enumerate([*(f"link{j + 1}" for j in range(7)), "hand"]):
            self._gravity.body_mass[self._gravity.body(name).id] *= factors[i]
        self._still = copy.copy(self._gravity)
        self._still.opt.gravity[:] = 0.0
        self._data = mujoco.MjData(self._gravity)
        self._bias = np.zeros(7)
        self._coriolis = np.zeros(7)

    def __call__(self, q, dq) -> tuple[np.ndarray, np.ndarray]:
        """Coriolis/centrifugal and gravity torque (Nm), each of shape (7,)."""
        m, d = self._gravity, self._data
        d.qpos[:] = q
        d.qvel[:] = dq
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, self._bias)
        mujoco.mj_rne(self._still, d, 0, self._coriolis)
        return self._coriolis.copy(), self._bias - self._coriolis
