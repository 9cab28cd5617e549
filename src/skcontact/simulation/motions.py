"""The motions: the paper's five point-to-point joint-space motions and their trajectories.

As in the paper, the robot repeats a point-to-point joint-space motion back and forth
(:func:`back_and_forth`, minimum-jerk legs: :func:`quintic`); an object stands in its way
so that one link hits it on every outward pass (where: :mod:`skcontact.simulation.placement`).
:func:`~skcontact.simulation.random_motions` draws new motions like these.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import mujoco
import numpy as np

from . import panda


@dataclass(frozen=True)
class Motion:
    """A point-to-point joint-space motion, repeated back and forth.

    Attributes
    ----------
    name : str
        Motion name.
    q_start, q_end : tuple of 7 floats
        Start and end joint configurations (rad).
    leg_duration : float
        Nominal duration of one leg (s); each recording scales it (approach speed).
    geoms : tuple of str
        Link capsules (geom names) a setup may plan the contact on.

    Examples
    --------
    >>> from skcontact.simulation import MOTIONS
    >>> sorted(MOTIONS)                                  # the paper's five motions
    ['a2', 'a4', 'b11', 'c3', 'c4']
    >>> motion = MOTIONS["a2"]
    >>> motion.name, len(motion.q_start), len(motion.q_end), motion.leg_duration > 0
    ('a2', 7, 7, True)
    """

    name: str
    q_start: tuple
    q_end: tuple
    leg_duration: float
    geoms: tuple

    def path(self, phase) -> np.ndarray:
        """Desired joint positions at ``phase`` in [0, 1] of the outward leg (quintic)."""
        s = quintic(np.asarray(phase, dtype=float))[0]
        q0, q1 = np.asarray(self.q_start), np.asarray(self.q_end)
        return q0 + np.multiply.outer(s, q1 - q0)

    def to_dict(self) -> dict:
        """The motion's fields, JSON-friendly (what a recording of a generated motion
        stores as ``meta["scenario"]["path"]``; :meth:`from_dict` reads it back).

        Examples
        --------
        >>> Motion.from_dict(MOTIONS["a2"].to_dict()) == MOTIONS["a2"]
        True
        """
        return {"name": self.name, "q_start": list(self.q_start), "q_end": list(self.q_end),
                "leg_duration": self.leg_duration, "geoms": list(self.geoms)}

    @classmethod
    def from_dict(cls, fields: dict) -> Motion:
        """The motion of :meth:`to_dict`'s fields."""
        return cls(str(fields["name"]), tuple(float(v) for v in fields["q_start"]),
                   tuple(float(v) for v in fields["q_end"]), float(fields["leg_duration"]),
                   tuple(str(g) for g in fields["geoms"]))


#: The five motions (names as in the published data set).
MOTIONS = {
    m.name: m
    for m in (
        Motion("a2", (-0.52, 0.12, 0.02, -1.96, 0.0, 2.08, 0.8),
               (0.32, 0.18, 0.08, -1.84, 0.0, 2.02, 0.8), 1.6, ("link5_c0",)),
        Motion("a4", (0.1, -0.55, 0.0, -2.55, 0.0, 2.01, 0.8),
               (0.1, 0.35, 0.0, -1.65, 0.0, 2.09, 0.8), 1.1, ("link7_c0",)),
        Motion("b11", (0.48, -0.19, 0.2, -2.22, 0.2, 2.12, 0.62),
               (-0.18, 0.14, -0.1, -1.68, -0.1, 1.88, 0.98), 1.6, ("hand_c0",)),
        Motion("c3", (-0.28, 0.08, -0.22, -2.06, 0.33, 1.86, 0.45),
               (0.28, 0.02, 0.22, -1.94, -0.33, 2.24, 1.05), 1.6, ("link5_c0",)),
        Motion("c4", (0.29, 0.31, 0.01, -1.52, 0.05, 1.88, 0.78),
               (0.21, -0.41, 0.09, -2.48, 0.45, 2.52, 0.62), 1.1, ("link3_c0",)),
    )
}  # fmt: skip


def check_motion(motion) -> Motion:
    """Return the :class:`Motion` named ``motion`` (or ``motion`` itself if one)."""
    if isinstance(motion, Motion):
        return motion
    if motion not in MOTIONS:
        raise ValueError(f"motion must be one of {tuple(MOTIONS)}, got {motion!r}")
    return MOTIONS[motion]


def quintic(tau):
    """Minimum-jerk profile: position, velocity and acceleration at normalised time ``tau``.

    Examples
    --------
    >>> [float(v) for v in quintic(0.5)]
    [0.5, 1.875, 0.0]
    """
    tau = np.clip(tau, 0.0, 1.0)
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    ds = 30 * tau**2 * (1 - tau) ** 2
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau)
    return s, ds, dds


def back_and_forth(motion: Motion, *, leg_duration, dwell, lead, tail, n_passes, dt):
    """Desired joint trajectory of a recording: rest, then out-and-back passes.

    Parameters
    ----------
    motion : Motion
        The motion.
    leg_duration : float
        Duration of each outward and return leg (s).
    dwell : float
        Rest at the start configuration between passes (s).
    lead, tail : float
        Rest before the first and after the last pass (s).
    n_passes : int
        Number of out-and-back passes (one contact each).
    dt : float
        Sample period (s).

    Returns
    -------
    q_d, dq_d : ndarray of shape (n, 7)
        Desired joint positions (rad) and velocities (rad/s) at ``t = k dt``.
    pass_starts : ndarray of shape (n_passes,)
        Start times of the outward legs (s).

    Examples
    --------
    >>> q_d, dq_d, starts = back_and_forth(MOTIONS["a2"], leg_duration=1.0, dwell=0.2,
    ...                                    lead=0.5, tail=0.3, n_passes=2, dt=1e-3)
    >>> q_d.shape, starts.tolist()
    ((5000, 7), [0.5, 2.7])
    """
    period = 2 * leg_duration + dwell
    total = lead + n_passes * period - dwell + tail
    n = round(total / dt)
    t = np.arange(n) * dt
    rel = np.mod(t - lead, period)
    started = t >= lead
    done = t >= lead + n_passes * period - dwell
    outward = started & ~done & (rel < leg_duration)
    back = started & ~done & (rel >= leg_duration) & (rel < 2 * leg_duration)
    s = np.zeros(n)
    ds = np.zeros(n)
    s_out, ds_out, _ = quintic(rel[outward] / leg_duration)
    s_back, ds_back, _ = quintic(rel[back] / leg_duration - 1.0)
    s[outward], ds[outward] = s_out, ds_out / leg_duration
    s[back], ds[back] = 1.0 - s_back, -ds_back / leg_duration
    q0, q1 = np.asarray(motion.q_start), np.asarray(motion.q_end)
    q_d = q0 + np.outer(s, q1 - q0)
    dq_d = np.outer(ds, q1 - q0)
    return q_d, dq_d, lead + period * np.arange(n_passes)


def path_clearance(motion: Motion, n_points: int = 21) -> float:
    """The smallest distance (m) along the outward leg between the capsules of two links
    that are not neighbours, or between a capsule of link 3 or beyond and the floor
    (negative: they overlap; MuJoCo ignores both contacts in the simulation, a real arm
    would not).

    Examples
    --------
    >>> round(path_clearance(MOTIONS["a4"]), 3)   # links 3 and 5, 7 mm apart
    0.007
    """
    model = rigid_arm()
    data = mujoco.MjData(model)
    geoms = [model.geom(i) for i in range(model.ngeom)]
    arm = [g for g in geoms if g.name != "floor" and g.name != "link0_c0"]
    floor = next(g.id for g in geoms if g.name == "floor")
    body = {g.id: int(model.geom_bodyid[g.id]) for g in arm}
    pairs = [(a.id, b.id) for i, a in enumerate(arm) for b in arm[i + 1:]
             if abs(body[a.id] - body[b.id]) > 1]
    pairs += [(floor, g.id) for g in arm if body[g.id] >= 3]
    fromto = np.zeros(6)
    smallest = np.inf
    for q in motion.path(np.linspace(0.0, 1.0, n_points)):
        data.qpos[:7] = q
        mujoco.mj_kinematics(model, data)
        for a, b in pairs:
            smallest = min(smallest, mujoco.mj_geomDistance(model, data, a, b, 1.0, fromto))
    return float(smallest)


@lru_cache(maxsize=1)
def rigid_arm():
    """The arm with rigid joints (rotor inertia as armature) and the floor, compiled once per
    process: the kinematics of path clearances and placements, the inertia of the arm's
    effective mass. Shared and read only: each caller makes its own ``mujoco.MjData``.

    Examples
    --------
    >>> rigid_arm() is rigid_arm(), rigid_arm().nq            # the 7 joints
    (True, 7)
    """
    return mujoco.MjModel.from_xml_string(panda.scene_xml(elastic=False))
