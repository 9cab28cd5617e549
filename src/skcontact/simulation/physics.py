"""The physics of one recording: the 1 kHz control loop, the contact sensor, the recording.

:func:`run_scenario` builds the scene of a :class:`~skcontact.simulation.Scenario`
(:func:`~skcontact.simulation.scene.build_scene`), steps MuJoCo under the joint impedance
controller, turns the object's normal force into the contact sensor's rows (grouped into
contacts by the labelling rule) and assembles the 200 Hz
:class:`~skcontact.datasets.Recording`.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import replace

import mujoco
import numpy as np

from ..datasets.labelling import MAX_GAP, contact_intervals
from ..datasets.recording import Recording
from . import panda
from .controller import (
    CONTROL_PERIOD,
    DAMPING,
    STIFFNESS,
    JointImpedanceController,
    RobotModel,
)
from .scenario import Scenario, SensorModel
from .scene import RECORD_EVERY, TIMESTEP, Scene, build_scene

#: Time constant of the first-order filter of the external-torque estimate (s).
TAU_EXT_FILTER = 0.005


class SimulationDiverged(RuntimeError):
    """MuJoCo's integration of a recording became unstable (bad accelerations or
    non-finite positions): the recording has no valid signals.

    :func:`~skcontact.simulation.simulate_plan` with ``skip_diverged=True`` leaves such
    recordings out.

    Examples
    --------
    >>> issubclass(SimulationDiverged, RuntimeError)
    True
    """


@contextmanager
def mujoco_warnings():
    """Collect MuJoCo's warnings in a list instead of its default handler, which writes
    them to ``MUJOCO_LOG.TXT`` in the working directory and to the console; the previous
    handler is restored on exit. :func:`run_scenario` runs under it (a divergence still
    raises :class:`SimulationDiverged`, now with MuJoCo's message).

    The handler is process-wide while the block runs (MuJoCo has one).

    Yields
    ------
    list of str
        MuJoCo's warning messages, in order.

    Examples
    --------
    >>> import mujoco
    >>> with mujoco_warnings() as messages:
    ...     pass
    >>> messages, mujoco.get_mju_user_warning() is None
    ([], True)
    """
    messages = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(messages.append)
    try:
        yield messages
    finally:
        mujoco.set_mju_user_warning(previous)


def _control_loop(scene: Scene, messages: list) -> tuple[dict, np.ndarray]:
    """The 1 kHz control loop: the robot's 200 Hz signals and the object's normal force
    (``messages``: MuJoCo's warnings so far, for the divergence's message)."""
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
        raise SimulationDiverged(f"simulation diverged for scenario {scene.scenario.to_dict()}"
                                 + "".join(f"; MuJoCo: {m}" for m in messages[:1]))
    return out, force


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


def _sense(scene: Scene, force: np.ndarray) -> tuple[np.ndarray, list[dict]]:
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


def _assemble(scene: Scene, out: dict, force, rows, contacts) -> Recording:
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
        See :func:`~skcontact.simulation.make_scenario`.

    Returns
    -------
    Recording

    Examples
    --------
    >>> from skcontact.simulation import make_scenario
    >>> sc = make_scenario("c4", "t1", "human", random_state=1, n_passes=1)
    >>> rec = run_scenario(sc)
    >>> rec.setup, len(rec.meta["contacts"])
    ('t1', 1)
    """
    with mujoco_warnings() as messages:
        scene = build_scene(scenario)
        out, force = _control_loop(scene, messages)
    rows, contacts = _sense(scene, force)
    return _assemble(scene, out, force, rows, contacts)
