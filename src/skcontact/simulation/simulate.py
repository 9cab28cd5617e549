"""Simulate recordings: one scenario per run, many runs in parallel, the paper's split."""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass, field, replace
from numbers import Integral

import mujoco
import numpy as np

from ..datasets.labelling import MAX_GAP, contact_intervals
from ..datasets.recording import Recording
from . import objects, panda, protocol
from .controller import (
    CONTROL_PERIOD,
    DAMPING,
    STIFFNESS,
    JointImpedanceController,
    RobotModel,
)
from .robot import RobotParams, check_robot, record_ticks

#: Physics time step (s): five steps per control period.
TIMESTEP = 2e-4
#: The robot state is streamed every ``RECORD_EVERY`` control periods (200 Hz).
RECORD_EVERY = 5
#: Time constant of the first-order filter of the external-torque estimate (s).
TAU_EXT_FILTER = 0.005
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
        Motion and setup name (``"custom"`` for a :class:`~.protocol.Setup` given directly).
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
    setup: protocol.Setup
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
    path: protocol.Motion | None = None

    def motion_definition(self) -> protocol.Motion:
        """The motion driven: ``path`` for a motion of no catalogue (a generated one,
        :func:`~skcontact.simulation.protocol.random_motions`), else the named one."""
        return self.path if self.path is not None else protocol.MOTIONS[self.motion]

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


class SimulationDiverged(RuntimeError):
    """MuJoCo's integration of a recording became unstable (bad accelerations or
    non-finite positions): the recording has no valid signals.

    :func:`simulate_plan` with ``skip_diverged=True`` leaves such recordings out.

    Examples
    --------
    >>> issubclass(SimulationDiverged, RuntimeError)
    True
    """


def _as_seed(random_state) -> int:
    """An integer seed from an int, a SeedSequence, a Generator or None."""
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


def _check_n_passes(n_passes) -> int:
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
        One of :data:`~skcontact.simulation.protocol.MOTIONS` (``"a2"``, ``"a4"``,
        ``"b11"``, ``"c3"``, ``"c4"``).
    setup : str or Setup
        A setup name of the motion's catalogues (``"s1"``..., ``"t1"``..., ``"bm1"``...)
        or a :class:`~skcontact.simulation.protocol.Setup`.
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
    m = protocol.check_motion(motion)
    setup_name, base = protocol.resolve_setup(m, setup)
    objects.check_label(label)
    robot = check_robot(robot)
    n_passes = _check_n_passes(n_passes)
    if leg_duration is not None and not (np.isfinite(leg_duration) and leg_duration > 0.2):
        raise ValueError(f"leg_duration must be a number of seconds > 0.2, got {leg_duration!r}")
    seed = _as_seed(random_state)
    rng = np.random.default_rng(seed)
    obj = objects.sample_object(label, rng)
    # re-build the set-up by hand: keep the first slightly-off placement that works
    chosen = base
    for _ in range(20):
        candidate = base.jittered(rng)
        if protocol.placement_problem(m, candidate, obj) is None:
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
        path=None if protocol.MOTIONS.get(m.name) == m else m,
    )


@functools.lru_cache(maxsize=1)
def _rigid_arm():
    """The arm with rigid joints (rotor inertia as armature), compiled once per process."""
    return mujoco.MjModel.from_xml_string(panda.scene_xml(elastic=False))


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
    >>> from skcontact.simulation import MOTIONS, catalog, protocol, sample_object
    >>> motion, setup = MOTIONS["a2"], catalog("a2")["s1"]          # the forearm hits
    >>> extent = protocol.extent_function(sample_object("pvc", random_state=0))
    >>> where = protocol.place(motion, setup, extent)
    >>> q = motion.path(setup.phase + 0.01)
    >>> round(arm_effective_mass(q, setup.geom, where.point, where.normal))
    26
    """
    model = _rigid_arm()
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


def _sensor_rows(force, sensor: SensorModel, rng):
    """Time stamps of the contact sensor's rows from the normal force sampled at 1 kHz."""
    duration = force.size * CONTROL_PERIOD
    n = int(duration * sensor.rate * 1.5) + 10
    intervals = rng.uniform(0.7, 1.3, n) / sensor.rate
    ticks = rng.uniform(0, 1 / sensor.rate) + np.cumsum(intervals)
    ticks = ticks[ticks < duration - CONTROL_PERIOD]
    # force[k] is the force at (k + 1) ms: read the last value at or before each tick
    index = np.maximum((ticks / CONTROL_PERIOD).astype(int) - 1, 0)
    pressed = force[index] > sensor.threshold
    stamps = ticks[pressed] + sensor.clock_offset
    stamps = stamps + rng.normal(0, sensor.stamp_jitter, stamps.size)
    return np.sort(stamps)


@dataclass
class _Scene:
    """A scenario built for simulation: the MuJoCo model and state, the planned motion,
    the noise draws and the index arrays of the joints (see :func:`run_scenario`)."""

    scenario: Scenario
    model: object
    data: object
    placement: protocol.Placement
    diag_a: float
    arm_mass: float
    q_d: np.ndarray
    dq_d: np.ndarray
    pass_starts: np.ndarray
    noise: dict
    joints: dict
    ticks: np.ndarray


def _build(scenario: Scenario) -> _Scene:
    """The scene of a scenario: object placed and calibrated, robot at rest at the start."""
    motion = scenario.motion_definition()
    obj = scenario.obj
    placement = protocol.place(motion, scenario.setup, protocol.extent_function(obj))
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
    q_d, dq_d, pass_starts = protocol.back_and_forth(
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
    return _Scene(scenario, model, data, placement, diag_a, arm_mass, q_d, dq_d, pass_starts,
                  noise, joints, ticks)


def _run(scene: _Scene) -> tuple[dict, np.ndarray]:
    """The 1 kHz control loop: the robot's 200 Hz signals and the object's normal force."""
    model, data, noise, joints = scene.model, scene.data, scene.noise, scene.joints
    link, rotor, link_v, rotor_v = (joints[k] for k in ("link", "rotor", "link_v", "rotor_v"))
    stiffness = np.asarray(panda.JOINT_STIFFNESS)
    spring_damping = np.asarray(panda.JOINT_SPRING_DAMPING)
    # the robot's own model (gravity off by the scenario's factors, Coriolis), link side
    params = scene.scenario.robot
    robot = RobotModel(scene.scenario.gravity_model)
    controller = JointImpedanceController(stiffness=STIFFNESS * params.stiffness_gain,
                                          damping=DAMPING * params.damping_gain)
    quantum = params.tau_quantum
    alpha = CONTROL_PERIOD / (TAU_EXT_FILTER + CONTROL_PERIOD)
    n_ms = scene.q_d.shape[0]
    n_rec = scene.ticks.size
    slot = np.full(n_ms, -1)
    slot[scene.ticks] = np.arange(n_rec)
    out = {name: np.empty((n_rec, 7)) for name in ("tau_J", "tau_J_d", "q", "dq", "tau_ext")}
    force, tau_ext = np.empty(n_ms), np.zeros(7)
    qpos, qvel = data.qpos, data.qvel
    # views (the springs are the model's only tendons, in joint order)
    assert [model.tendon(name).id for name in panda.SPRINGS] == list(range(7))
    ten_length, ten_velocity = data.ten_length[:7], data.ten_velocity[:7]
    for k in range(n_ms):
        q, dq = qpos[link], qvel[link_v]
        # the torque sensors: the torque the joint spring-damper transmits to the link
        tau_j = (stiffness * (qpos[rotor] - q) + spring_damping * (qvel[rotor_v] - dq)
                 + noise["tau"][k])
        q_meas, dq_meas = q + noise["q"][k], dq + noise["dq"][k]
        # external torque estimate: what the link-side model does not explain, filtered
        # (the spring torque as of the passive forces' evaluation, from the tendon state)
        transmitted = stiffness * ten_length + spring_damping * ten_velocity
        residual = data.qfrc_passive[link_v] - transmitted + data.qfrc_constraint[link_v]
        tau_ext += alpha * (noise["tau"][k] - residual - tau_ext)
        coriolis, gravity = robot(q_meas, dq_meas)
        command = controller(q_meas, dq_meas, scene.q_d[k], scene.dq_d[k], coriolis, gravity)
        i = slot[k]
        if i >= 0:
            if quantum > 0:
                tau_j = np.round(tau_j / quantum) * quantum
            for name, value in (("tau_J", tau_j), ("tau_J_d", command), ("q", q_meas),
                                ("dq", dq_meas), ("tau_ext", tau_ext)):
                out[name][i] = value
        # the motors: command plus the model's gravity compensation, on the rotors
        data.ctrl[:] = command + gravity
        mujoco.mj_step(model, data, round(CONTROL_PERIOD / TIMESTEP))
        force[k] = data.sensordata[0]
    unstable = data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0
    if unstable or not np.all(np.isfinite(data.qpos)):
        raise SimulationDiverged(f"simulation diverged for scenario {scene.scenario.to_dict()}")
    return out, force


def _sense(scene: _Scene, force: np.ndarray) -> tuple[np.ndarray, list[dict]]:
    """The contact sensor's rows, and each contact (the labelling rule's grouping of the
    rows) with its peak force."""
    rows = _sensor_rows(force, scene.scenario.sensor,
                        np.random.default_rng([scene.scenario.seed, 2]))
    contacts = []
    for start, end in contact_intervals(rows, MAX_GAP).tolist():
        span = force[int(start / CONTROL_PERIOD) - 10 : int(end / CONTROL_PERIOD) + 10]
        contacts.append({"start": start, "end": end, "duration": end - start,
                         "peak_force": float(span.max()) if span.size else 0.0})
    return rows, contacts


def _assemble(scene: _Scene, out: dict, force, rows, contacts) -> Recording:
    """The Recording: signals at 200 Hz, sensor rows, the scenario and ground truth."""
    scenario, placement = scene.scenario, scene.placement
    motion = scenario.motion_definition()
    placement_info = {
        "pos": placement.pos.tolist(), "quat": placement.quat.tolist(),
        "contact_point": placement.point.tolist(), "normal": placement.normal.tolist(),
        "approach_speed": placement.approach_speed * motion.leg_duration / scenario.leg_duration,
        "push_depth": placement.push_depth, "diag_a": scene.diag_a,
        "arm_mass": scene.arm_mass,
    }
    meta = {
        "scenario": replace(scenario, placement=placement_info).to_dict(),
        "contacts": contacts,
        "pass_starts": scene.pass_starts.tolist(),
        # the object's normal contact force at 1 kHz (ground truth, not a robot signal)
        "contact_force": np.round(force, 3).tolist(),
        "contact_force_rate": 1.0 / CONTROL_PERIOD,
    }
    sl = scene.ticks
    return Recording(
        time=np.arange(len(out["q"])) * (RECORD_EVERY * CONTROL_PERIOD),
        tau_J=out["tau_J"], tau_J_d=out["tau_J_d"], q=out["q"], q_d=scene.q_d[sl],
        dq=out["dq"], dq_d=scene.dq_d[sl], tau_ext=out["tau_ext"], sensor_time=rows,
        label=scenario.label, motion=scenario.motion, setup=scenario.setup_name,
        source="simulation", meta=meta,
    )


def run_scenario(scenario: Scenario) -> Recording:
    """Simulate a scenario and return its :class:`~skcontact.datasets.Recording`.

    Four steps: build the scene (object placed and calibrated, robot at rest), run the
    1 kHz control loop, sense (the contact sensor's rows, grouped into contacts by the
    labelling rule of :func:`~skcontact.datasets.contact_intervals`), assemble the
    recording.

    Parameters
    ----------
    scenario : Scenario
        See :func:`make_scenario`.

    Returns
    -------
    Recording

    Examples
    --------
    >>> sc = make_scenario("c4", "t1", "human", random_state=1, n_passes=1)
    >>> rec = run_scenario(sc)
    >>> rec.setup, len(rec.meta["contacts"])
    ('t1', 1)
    """
    scene = _build(scenario)
    out, force = _run(scene)
    rows, contacts = _sense(scene, force)
    return _assemble(scene, out, force, rows, contacts)


def simulate_recording(
    motion, setup, label, random_state=None, *, n_passes: int = 4, leg_duration=None,
    robot=None,
) -> Recording:
    """Simulate one recording of the paper's protocol.

    The robot repeats ``motion`` back and forth ``n_passes`` times; the object of class
    ``label`` stands where ``setup`` puts it, so that each outward pass hits it and the
    impedance controller pushes on until the motion turns back.

    Parameters
    ----------
    motion : {"a2", "a4", "b11", "c3", "c4"}
        Motion.
    setup : str or Setup
        A setup name of the motion (``"s1"``... training placements, ``"t1"``... test
        placements, ``"bm1"``... benchmark placements, see
        :func:`~skcontact.simulation.protocol.catalog`) or a
        :class:`~skcontact.simulation.protocol.Setup`.
    label : {"human", "pvc", "aluminium"}
        Object class.
    random_state : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Seed. The integer seed used is stored in ``meta["scenario"]["seed"]``: calling again
        with it (and the same other arguments) gives the same recording.
    n_passes : int, default=4
        Number of passes, i.e. of contacts.
    leg_duration : float or None
        Duration of one leg of the motion (s); None takes the motion's nominal duration.
    robot : RobotParams, dict or None
        The robot (see :func:`make_scenario`); None: the nominal one, as in every shipped
        split.

    Returns
    -------
    Recording
        200 Hz signals, the contact sensor's rows, ``source="simulation"``, and in ``meta``
        the scenario and the simulated contacts (times, duration, peak normal force).

    Examples
    --------
    >>> rec = simulate_recording("a2", "s1", "pvc", random_state=0, n_passes=1)
    >>> rec.label, rec.tau_J.shape[1], len(rec.meta["contacts"])
    ('pvc', 7, 1)
    """
    scenario = make_scenario(
        motion, setup, label, random_state, n_passes=n_passes, leg_duration=leg_duration,
        robot=robot,
    )
    rec = run_scenario(scenario)
    # the arguments that regenerate this recording: simulate_recording(**rec.meta["call"])
    rec.meta["call"] = {
        "motion": scenario.motion,
        "setup": setup
        if isinstance(setup, str)
        else protocol.resolve_setup(motion, setup)[1].to_dict(),
        "label": scenario.label,
        "random_state": scenario.seed,
        "n_passes": scenario.n_passes,
        "leg_duration": leg_duration,
    }
    if not scenario.robot.is_nominal:
        rec.meta["call"]["robot"] = scenario.robot.to_dict()
    return rec


def screen_setup(motion, setup, *, n_trials: int = 2) -> bool:
    """Whether a setup gives clean contacts: one sensor contact of 0.1 s or more per pass.

    Simulates one pass against a PVC tube and an aluminium profile (``n_trials`` instances
    each) at the motion's speed. Placements where the arm bounces off
    and stays clear of a hard object for longer than the 50 ms that end a contact are
    rejected, as an experimenter would move the object until the contacts were clean.

    Parameters
    ----------
    motion : str
        Motion name.
    setup : Setup
        Candidate placement.
    n_trials : int, default=2
        Object instances per class.

    Returns
    -------
    bool

    Examples
    --------
    >>> from skcontact.simulation import catalog
    >>> screen_setup("a4", catalog("a4")["s1"])  # doctest: +SKIP
    True
    """
    m = protocol.check_motion(motion)
    for label in ("aluminium", "pvc"):
        for seed in range(n_trials):
            rec = simulate_recording(m.name, setup, label, seed, n_passes=1)
            contacts = rec.meta["contacts"]
            if len(contacts) != 1 or contacts[0]["duration"] < 0.1:
                return False
    return True


def _child_seeds(entropy, n: int) -> list[int]:
    """``n`` independent integer seeds derived from an int (or a list of ints)."""
    return [_as_seed(child) for child in np.random.SeedSequence(entropy).spawn(n)]


def _recording_or_none(**spec) -> Recording | None:
    """:func:`simulate_recording`, or None where the simulation diverged."""
    try:
        return simulate_recording(**spec)
    except SimulationDiverged:
        return None


def _run_specs(specs, n_jobs, progress, desc, skip_diverged=False) -> list:
    from joblib import Parallel, delayed

    from ..utils import progress_bar

    run = _recording_or_none if skip_diverged else simulate_recording
    tasks = (delayed(run)(**spec) for spec in specs)
    results = Parallel(n_jobs=n_jobs, return_as="generator")(tasks)
    return list(progress_bar(results, len(specs), desc, enabled=progress))


def simulate_recordings(
    n_per_class: int = 10,
    *,
    motions=None,
    labels=objects.LABELS,
    split: str = "train",
    random_state=None,
    n_passes: int = 4,
    n_jobs: int = -1,
    progress: bool = True,
) -> list[Recording]:
    """Simulate ``n_per_class`` recordings of each class, spread over motions and setups.

    Recording ``i`` of a class uses motion ``motions[i % len(motions)]`` and that motion's
    setups in turn. Each recording gets its own seed, derived from ``random_state``, so the
    result does not depend on ``n_jobs`` or on the joblib backend (use
    ``joblib.parallel_config(backend="dask")`` or ``"ray"`` to spread the work).

    Parameters
    ----------
    n_per_class : int, default=10
        Recordings per class (>= 1).
    motions : sequence of str or None
        Motions to use; None uses all five.
    labels : sequence of str, default=("aluminium", "human", "pvc")
        Classes.
    split : {"train", "test", "benchmark"}, default="train"
        Which setup catalogue to place the objects from.
    random_state : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Seed of the whole set.
    n_passes : int, default=4
        Contacts per recording.
    n_jobs : int, default=-1
        Parallel workers (joblib; -1: all cores).
    progress : bool, default=True
        Show a progress bar on stderr.

    Returns
    -------
    list of Recording

    Examples
    --------
    >>> recs = simulate_recordings(1, motions=["a2"], random_state=0, n_passes=1,
    ...                            n_jobs=1, progress=False)  # doctest: +SKIP
    >>> [r.label for r in recs]  # doctest: +SKIP
    ['aluminium', 'human', 'pvc']
    """
    if isinstance(n_per_class, bool) or not isinstance(n_per_class, Integral) or n_per_class < 1:
        raise ValueError(f"n_per_class must be an int >= 1, got {n_per_class!r}")
    motions = list(protocol.MOTIONS) if motions is None else list(motions)
    if not motions:
        raise ValueError("motions must name at least one motion")
    for m in motions:
        protocol.check_motion(m)
    labels = list(labels)
    if not labels:
        raise ValueError("labels must name at least one class")
    for label in labels:
        objects.check_label(label)
    n_passes = _check_n_passes(n_passes)
    specs = []
    for i in range(n_per_class):
        motion = motions[i % len(motions)]
        names = list(protocol.catalog(motion, split))
        setup = names[(i // len(motions)) % len(names)]
        specs.extend(
            {"motion": motion, "setup": setup, "label": label, "n_passes": n_passes}
            for label in labels
        )
    seeds = _child_seeds(_as_seed(random_state), len(specs))
    for spec, seed in zip(specs, seeds, strict=True):
        spec["random_state"] = seed
    return _run_specs(specs, n_jobs, progress, "simulating")


#: Index of each split's random streams (plan, recording seeds and order) under a seed.
SPLIT_STREAMS = {"train": 0, "test": 1, "benchmark": 2}


def plan_split(split: str, random_state=None) -> list[dict]:
    """The data set plan of one split: 85 training, 40 test or 300 benchmark recordings.

    Training: every motion with each of its training setups (4-6 per motion, 25 in all)
    and every class (75 recordings), plus 10 repeats spread over classes and setups. Test:
    the 20 test setups (other placements, same motions), two classes each in turn (40
    recordings, 13-14 per class). These two are the paper's proportions. Benchmark: the
    100 benchmark setups (20 per motion, placements in neither of the others) with every
    class (300 recordings, 100 per class), a held-out set large enough to rank methods.
    The recordings come in a seeded, shuffled order (the position is the recording id of
    the built-in set): listed as built, the labels would cycle with period 3, and
    ``GroupKFold(3)`` would put all recordings of a class in one fold.

    Each split draws from its own streams of ``random_state`` (index 0 train, 1 test,
    2 benchmark: :data:`SPLIT_STREAMS`), so adding a split changes no other.

    Parameters
    ----------
    split : {"train", "test", "benchmark"}
        Which part.
    random_state : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Seed of the plan (the repeats) and of the recordings' seeds.

    Returns
    -------
    list of dict
        Keyword arguments of :func:`simulate_recording` (``motion``, ``setup``, ``label``,
        ``random_state``), one per recording.

    Examples
    --------
    >>> plan = plan_split("test", random_state=0)
    >>> len(plan), sorted({p["label"] for p in plan})
    (40, ['aluminium', 'human', 'pvc'])
    >>> bench = plan_split("benchmark", random_state=0)
    >>> len(bench), sorted({p["setup"][:2] for p in bench})
    (300, ['bm'])
    """
    if split not in protocol.CATALOG:
        raise ValueError(f"split must be one of {tuple(protocol.CATALOG)}, got {split!r}")
    seed = _as_seed(random_state)
    stream = SPLIT_STREAMS[split]
    labels = list(objects.LABELS)
    pairs = [(m, s) for m in protocol.MOTIONS for s in protocol.catalog(m, split)]
    plan = []
    if split == "train":
        rng = np.random.default_rng([seed, stream])
        plan = [(m, s, label) for m, s in pairs for label in labels]
        extra = rng.choice(len(pairs), size=10, replace=False)
        plan += [(*pairs[j], labels[i % 3]) for i, j in enumerate(extra)]
    elif split == "test":
        for j, (m, s) in enumerate(pairs):
            plan += [(m, s, label) for label in labels if label != labels[j % 3]]
    else:
        plan = [(m, s, label) for m, s in pairs for label in labels]
    seeds = _child_seeds([seed, stream], len(plan))
    specs = [
        {"motion": m, "setup": s, "label": label, "random_state": sd}
        for (m, s, label), sd in zip(plan, seeds, strict=True)
    ]
    order = np.random.default_rng([seed, stream, 2]).permutation(len(specs))
    return [specs[i] for i in order]


#: Seed stream index of the generated plans' setups and recordings (after SPLIT_STREAMS').
GENERATED_STREAM = 3


def plan_generated(n_recordings: int, random_state=None, *, robot=None, exclude=(),
                   motions=None) -> list[dict]:
    """A plan of ``n_recordings`` recordings on newly drawn placements.

    Setups are drawn per motion by :func:`~skcontact.simulation.protocol.disjoint_setups`
    (never a catalogued placement, nor one of ``exclude``); block ``j`` holds setup ``j``
    of every motion with every class, and the recordings come block after block, so that
    any first ``n`` recordings are balanced over motions and classes to within one block
    (15 recordings for the five motions). Setup ``j`` and the seed of recording ``i``
    depend only on ``random_state`` and their position: a larger plan extends a smaller
    one, and nested training sets are the plan's prefixes.

    Parameters
    ----------
    n_recordings : int
        Number of recordings (>= 1).
    random_state : int or None
        Seed of the setups (stream ``[seed, 3, k]`` for motion ``k``) and of the
        recordings' seeds (stream ``[seed, 3]``).
    robot : RobotParams, dict or None
        Set on every recording (None: the nominal robot).
    exclude : iterable of Setup
        Placements to avoid besides the catalogues' (another plan's setups).
    motions : sequence of str or None
        Motions (None: the five).

    Returns
    -------
    list of dict
        Keyword arguments of :func:`simulate_recording`; ``setup`` is a dict of
        :class:`~skcontact.simulation.protocol.Setup` fields (recordings' ``setup`` is then
        ``"custom"``).

    Examples
    --------
    >>> plan = plan_generated(20, random_state=5)  # doctest: +SKIP
    >>> len(plan), plan[:15] == plan_generated(15, random_state=5)  # doctest: +SKIP
    (20, True)
    """
    if isinstance(n_recordings, bool) or not isinstance(n_recordings, Integral) \
            or n_recordings < 1:
        raise ValueError(f"n_recordings must be an int >= 1, got {n_recordings!r}")
    seed = _as_seed(random_state)
    motions = list(protocol.MOTIONS) if motions is None else list(motions)
    setups = draw_generated_setups(motions, setups_per_motion(n_recordings, len(motions)),
                                   seed, exclude=exclude)
    return plan_from_setups(setups, n_recordings, seed, robot=robot)


def draw_generated_setups(motions, n_blocks: int, random_state, *, exclude=()) -> dict:
    """The setups of :func:`plan_generated`: ``n_blocks`` per motion, drawn by
    :func:`~skcontact.simulation.protocol.disjoint_setups` from stream
    ``[random_state, 3, k]`` for motion ``k``.

    Examples
    --------
    >>> setups = draw_generated_setups(["a2"], 1, 5)  # doctest: +SKIP
    >>> len(setups["a2"])  # doctest: +SKIP
    1
    """
    seed, exclude = _as_seed(random_state), list(exclude)
    return {m: protocol.disjoint_setups(m, n_blocks, [seed, GENERATED_STREAM, k],
                                        exclude=exclude)
            for k, m in enumerate(motions)}


def setups_per_motion(n_recordings: int, n_motions: int) -> int:
    """Blocks (setups per motion) of a :func:`plan_generated` plan of ``n_recordings``:
    one block holds a setup of every motion with every class.

    Examples
    --------
    >>> setups_per_motion(16, 5)          # 15 recordings a block
    2
    """
    return -(-int(n_recordings) // (n_motions * len(objects.LABELS)))


def plan_from_setups(setups: dict, n_recordings: int, random_state, *, robot=None) -> list:
    """The plan of :func:`plan_generated` on setups already drawn: block ``j`` holds setup
    ``j`` of every motion with every class, block after block, and recording ``i`` gets
    the ``i``-th seed of stream ``[random_state, 3]``.

    Parameters
    ----------
    setups : dict
        Motion (a name or a :class:`~skcontact.simulation.protocol.Motion`) -> its
        :class:`~skcontact.simulation.protocol.Setup` list, at least
        :func:`setups_per_motion` long.
    n_recordings : int
    random_state : int
    robot : RobotParams, dict or None

    Returns
    -------
    list of dict

    Examples
    --------
    >>> from skcontact.simulation import catalog
    >>> plan = plan_from_setups({"a2": [catalog("a2")["s1"]]}, 2, 0)
    >>> [(p["motion"], p["label"]) for p in plan]
    [('a2', 'aluminium'), ('a2', 'human')]
    """
    labels = list(objects.LABELS)
    n_blocks = setups_per_motion(n_recordings, len(setups))
    short = [getattr(m, "name", m) for m, rows in setups.items() if len(rows) < n_blocks]
    if short:
        raise ValueError(f"{n_recordings} recordings need {n_blocks} setups of every "
                         f"motion; {short} have fewer")
    plan = [(m, setups[m][j], label) for j in range(n_blocks) for m in setups
            for label in labels][:n_recordings]
    seeds = _child_seeds([_as_seed(random_state), GENERATED_STREAM], len(plan))
    robot = check_robot(robot)
    extra = {} if robot.is_nominal else {"robot": robot.to_dict()}
    return [{"motion": m, "setup": setup.to_dict(), "label": label, "random_state": sd, **extra}
            for (m, setup, label), sd in zip(plan, seeds, strict=True)]


def simulate_plan(plan, *, n_passes: int = 4, n_jobs: int = -1, progress: bool = True,
                  desc: str = "simulating", skip_diverged: bool = False) -> list:
    """Simulate a plan (a list of :func:`simulate_recording` keyword arguments) in parallel.

    The recordings are those of calling :func:`simulate_recording` on each entry in turn,
    whatever ``n_jobs``. A recording whose simulation diverges raises
    :class:`SimulationDiverged`; with ``skip_diverged=True`` it is None in the list
    instead (one plan position per entry either way) and a warning names it.

    Examples
    --------
    >>> plan = [{"motion": "a2", "setup": "s1", "label": "pvc", "random_state": 0}]
    >>> [r.label for r in simulate_plan(plan, n_passes=1, n_jobs=1, progress=False)]
    ['pvc']
    """
    n_passes = _check_n_passes(n_passes)
    recordings = _run_specs([{**spec, "n_passes": n_passes} for spec in plan], n_jobs,
                            progress, desc, skip_diverged)
    for position, recording in enumerate(recordings):
        if recording is None:
            spec = plan[position]
            motion = getattr(spec.get("motion"), "name", spec.get("motion"))  # or a Motion
            warnings.warn(
                f"{desc}: plan position {position} ({motion}, "
                f"{spec.get('label')}) diverged in MuJoCo and is left out",
                UserWarning, stacklevel=2)
    return recordings


def simulate_split(
    split: str,
    random_state=None,
    *,
    n_passes: int = 4,
    n_jobs: int = -1,
    progress: bool = True,
) -> list[Recording]:
    """Simulate the training (85 recordings), test (40) or benchmark (300) set.

    See :func:`plan_split` for the plans. The splits' placements differ whatever the seeds,
    and each split draws its noise from its own stream of ``random_state``.

    Parameters
    ----------
    split : {"train", "test", "benchmark"}
        Which part.
    random_state : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Seed.
    n_passes : int, default=4
        Contacts per recording.
    n_jobs : int, default=-1
        Parallel workers (-1: all cores).
    progress : bool, default=True
        Show a progress bar on stderr.

    Returns
    -------
    list of Recording

    Examples
    --------
    >>> test = simulate_split("test", random_state=1, n_jobs=2)  # doctest: +SKIP
    >>> len(test)  # doctest: +SKIP
    40
    """
    plan = plan_split(split, random_state)
    n_passes = _check_n_passes(n_passes)
    for spec in plan:
        spec["n_passes"] = n_passes
    return _run_specs(plan, n_jobs, progress, f"simulating {split}")
