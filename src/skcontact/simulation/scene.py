"""The MuJoCo scene of a scenario: the object placed and calibrated, the robot at rest.

:func:`build_scene` compiles the elastic-joint arm with the scenario's object where the
placement solver puts it, sets the object's contact parameters from its stiffness and
damping ratio (the latter for :func:`arm_effective_mass`), plans the back-and-forth
trajectory, draws the measurement noise and puts the robot at rest at the start; the
:class:`Scene` it returns is what :func:`~skcontact.simulation.run_scenario` runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from . import objects, panda
from .controller import CONTROL_PERIOD, RobotModel
from .motions import back_and_forth, rigid_arm
from .placement import Placement, extent_function, place
from .robot import record_ticks
from .scenario import TAIL, Scenario

#: Physics time step (s): five steps per control period.
TIMESTEP = 2e-4
#: The robot state is streamed every ``RECORD_EVERY`` control periods (200 Hz).
RECORD_EVERY = 5


def arm_effective_mass(q, geom: str, point, normal) -> float:
    """The arm's effective mass at a point of one of its links along a direction (kg).

    ``1 / (nᵀ J M⁻¹ Jᵀ n)``, with ``M`` the joint-space inertia of the rigid-joint model
    (links, hand and the rotors' reflected inertia as armature) at ``q`` and ``J`` the
    Jacobian of ``point`` on the link of ``geom``: the mass of the links and rotors moving
    together that an impact at that point along ``normal`` has to stop (an approximation:
    the rotors sit on the joint springs, whose 50-64 Hz mode is about as fast as a 15-40 ms
    impact; the impact pulses of data set version 2 implied masses of this order). It is
    the mass the contacts' damping ratios refer to (:func:`objects.contact_solref`).

    Parameters
    ----------
    q : array-like of shape (7,)
        Joint positions (rad).
    geom : str
        A link geom of the arm, e.g. ``"link5_c0"``: the point moves with its body.
    point : array-like of shape (3,)
        The point in the world frame (m).
    normal : array-like of shape (3,)
        Unit direction in the world frame.

    Returns
    -------
    float

    Examples
    --------
    >>> from skcontact.simulation import MOTIONS, catalogue, sample_object
    >>> motion, setup = MOTIONS["a2"], catalogue("a2")["s1"]        # the forearm hits
    >>> where = place(motion, setup, extent_function(sample_object("pvc", random_state=0)))
    >>> q = motion.path(setup.phase + 0.01)
    >>> round(arm_effective_mass(q, setup.geom, where.point, where.normal))
    26
    """
    model = rigid_arm()
    data = mujoco.MjData(model)
    data.qpos[:7] = q
    mujoco.mj_forward(model, data)
    jacobian = np.zeros((3, model.nv))
    body = int(model.geom(geom).bodyid[0])
    where = np.asarray(point, dtype=float).reshape(3, 1)
    mujoco.mj_jac(model, data, jacobian, None, where, body)
    inertia = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, inertia)  # the dense M (d.qM before MuJoCo 4)
    row = np.asarray(normal, dtype=float) @ jacobian
    return float(1.0 / (row @ np.linalg.solve(inertia, row)))


def _calibrate_contacts(model, data, scenario: Scenario, q_touch, placement):
    """Set the object's contact ``solref`` from its stiffness and damping in SI units.

    The stiffness is normalised by the planned contact's ``efc_diagA``; the damping ratio
    refers to the arm's effective mass at the planned contact point along the contact
    normal (:func:`arm_effective_mass`). Returns ``(diag_a, arm_mass)``.
    """
    data.qpos[:] = 0.0
    data.qpos[:7] = q_touch
    mujoco.mj_forward(model, data)
    surface = model.geom("object_surface").id
    diag_a = None
    for i in range(data.ncon):
        c = data.contact[i]
        if surface in (c.geom1, c.geom2) and c.efc_address >= 0:
            diag_a = float(_efc_diag(data)[c.efc_address])
            break
    if diag_a is None:
        raise RuntimeError(f"planned contact not found for scenario {scenario.to_dict()}")
    arm_mass = arm_effective_mass(q_touch, scenario.setup.geom, placement.point,
                                  placement.normal)
    p = scenario.obj
    model.geom_solref[surface] = objects.contact_solref(
        p.stiffness, p.damping_ratio, diag_a, mass=arm_mass
    )
    if p.tissue_thickness > 0:
        bone = model.geom("object_bone").id
        model.geom_solref[bone] = objects.contact_solref(
            p.bone_stiffness, p.damping_ratio, diag_a, mass=arm_mass
        )
    return diag_a, arm_mass


def _efc_diag(data):
    """Diagonal of the constraint-space inverse inertia (``efc_diagApprox`` before MuJoCo 4)."""
    diag = getattr(data, "efc_diagA", None)
    return data.efc_diagApprox if diag is None else diag


@dataclass
class Scene:
    """A scenario built for simulation: the MuJoCo model and state, the planned motion,
    the noise draws and the index arrays of the joints (made by :func:`build_scene`).

    Attributes
    ----------
    scenario : Scenario
        What it was built from.
    model, data : mujoco.MjModel, mujoco.MjData
        The compiled scene and its state (the robot at rest at the start).
    placement : Placement
        The object's planned pose.
    diag_a : float
        MuJoCo's constraint-space inverse inertia at the planned contact.
    arm_mass : float
        The arm's effective mass at the planned contact (kg, :func:`arm_effective_mass`).
    q_d, dq_d : ndarray of shape (n, 7)
        Desired joint positions and velocities at 1 kHz.
    pass_starts : ndarray of shape (n_passes,)
        Start times of the outward legs (s).
    noise : dict
        ``"q"``, ``"dq"``, ``"tau"``: the measurement noise at 1 kHz (torque offsets in).
    joints : dict
        ``"link"``, ``"rotor"`` (``qpos`` addresses), ``"link_v"``, ``"rotor_v"`` (``qvel``).
    ticks : ndarray of int
        The control periods at which the robot state is recorded.

    Examples
    --------
    >>> from skcontact.simulation import make_scenario
    >>> scene = build_scene(make_scenario("a2", "s1", "pvc", random_state=0, n_passes=1))
    >>> scene.q_d.shape[1], scene.noise["tau"].shape == scene.q_d.shape
    (7, True)
    """
    scenario: Scenario
    model: object
    data: object
    placement: Placement
    diag_a: float
    arm_mass: float
    q_d: np.ndarray
    dq_d: np.ndarray
    pass_starts: np.ndarray
    noise: dict
    joints: dict
    ticks: np.ndarray


def build_scene(scenario: Scenario) -> Scene:
    """The scene of a scenario: object placed and calibrated, robot at rest at the start.

    Examples
    --------
    >>> from skcontact.simulation import make_scenario
    >>> scene = build_scene(make_scenario("c4", "t1", "human", random_state=1, n_passes=1))
    >>> scene.placement.pos.shape, scene.arm_mass > 0
    ((3,), True)
    """
    motion = scenario.motion_definition()
    obj = scenario.obj
    placement = place(motion, scenario.setup, extent_function(obj))
    robot = scenario.robot
    # (factors of 1 and a zero bias change no value: the nominal robot is bit for bit the same)
    xml = panda.scene_xml(
        objects.object_xml(obj, placement.pos, placement.quat), timestep=TIMESTEP,
        friction=tuple(v * robot.friction_scale for v in panda.JOINT_FRICTION),
        damping=tuple(v * robot.damping_scale for v in panda.JOINT_DAMPING),
        payload=robot.payload,
    )
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    diag_a, arm_mass = _calibrate_contacts(
        model, data, scenario, motion.path(min(scenario.setup.phase + 0.01, 1.0)), placement
    )
    q_d, dq_d, pass_starts = back_and_forth(
        motion, leg_duration=scenario.leg_duration, dwell=scenario.dwell, lead=scenario.lead,
        tail=TAIL, n_passes=scenario.n_passes, dt=CONTROL_PERIOD,
    )
    n_ms, sensor = q_d.shape[0], scenario.sensor
    rng = np.random.default_rng([scenario.seed, 1])
    noise = {"q": rng.normal(0.0, sensor.q_noise, (n_ms, 7)),
             "dq": rng.normal(0.0, sensor.dq_noise, (n_ms, 7)),
             "tau": rng.normal(0.0, 1.0, (n_ms, 7))
             * (np.asarray(sensor.tau_noise) * robot.tau_noise_scale)}
    noise["tau"] += np.asarray(sensor.tau_offset) + np.asarray(robot.tau_bias)
    joints = {
        "link": np.array([model.joint(f"joint{i + 1}").qposadr[0] for i in range(7)]),
        "rotor": np.array([model.joint(name).qposadr[0] for name in panda.ROTORS]),
        "link_v": np.array([model.joint(f"joint{i + 1}").dofadr[0] for i in range(7)]),
        "rotor_v": np.array([model.joint(name).dofadr[0] for name in panda.ROTORS]),
    }
    # start at rest, the joint springs deflected by the (true) gravity torque
    data.qpos[:] = 0.0
    data.qvel[:] = 0.0
    data.qpos[joints["link"]] = q_d[0]
    data.qpos[joints["rotor"]] = (
        q_d[0] + RobotModel()(q_d[0], np.zeros(7))[1] / np.asarray(panda.JOINT_STIFFNESS)
    )
    mujoco.mj_forward(model, data)
    ticks = record_ticks(n_ms, RECORD_EVERY, robot, scenario.seed)
    return Scene(scenario, model, data, placement, diag_a, arm_mass, q_d, dq_d, pass_starts,
                  noise, joints, ticks)
