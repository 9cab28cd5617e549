"""The data-collection protocol: motions, object placements (setups) and one run's scenario.

As in the paper, the robot repeats a point-to-point joint-space motion back and forth; an
object stands in its way so that one link hits it on every outward pass, and the joint
impedance controller keeps pushing because the desired trajectory runs on through the
object until the motion turns back. A *setup* fixes where the object stands relative to the
motion: which link is hit, where along it, at which point of the motion, from which
direction and with which orientation of the object. Each motion has a catalogue of
training setups (``"s1"``, ``"s2"``, ...), of test setups (``"t1"``, ...) and of benchmark
setups (``"bm1"``, ...) drawn independently, so that test and benchmark placements differ
from training placements (and from each other) while the motions are the same.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from functools import lru_cache

import mujoco
import numpy as np

from . import objects, panda

#: Slowest approach of a planned contact point along the contact normal (m/s).
MIN_APPROACH_SPEED = 0.10
#: Fastest approach at the nominal leg duration (m/s).
MAX_APPROACH_SPEED = 0.3
#: Shallowest planned push of the desired trajectory past the object's surface (m).
MIN_PUSH_DEPTH = 0.012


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


#: Link capsules a generated motion's contacts are planned on (the paper motions' ones).
GENERATED_GEOMS = ("link3_c0", "link5_c0", "link7_c0", "hand_c0")
#: Ranges of a drawn setup's along, phase, tilt, cross and roll (:class:`Setup`).
SETUP_RANGES = ((0.15, 0.68, -0.35, -0.8, -0.3), (0.85, 0.84, 0.35, 0.8, 0.3))
#: A generated motion plans contacts on a capsule where at least ``MIN_USABLE`` of
#: ``USABILITY_DRAWS`` random setups suit every object class.
USABILITY_DRAWS, MIN_USABLE = 30, 5
#: Smallest clearance (m) between the capsules of two links that are not neighbours, and
#: between a capsule of link 3 or beyond and the floor, along a generated motion (the
#: paper's motion a4 brings links 3 and 5 within 7 mm).
MIN_CLEARANCE = 0.0


def _paper_ranges() -> tuple[np.ndarray, np.ndarray, tuple, tuple]:
    """Per joint, the paper motions' configuration range widened by 0.3 rad (within the
    limits), and the range of their joint displacements' norms and mean joint speeds."""
    q = np.array([c for m in MOTIONS.values() for c in (m.q_start, m.q_end)])
    limits = np.array(panda.JOINT_LIMITS)
    low = np.maximum(q.min(0) - 0.3, limits[:, 0] + 0.05)
    high = np.minimum(q.max(0) + 0.3, limits[:, 1] - 0.05)
    norms = [np.linalg.norm(np.subtract(m.q_end, m.q_start)) for m in MOTIONS.values()]
    speeds = [n / m.leg_duration for n, m in zip(norms, MOTIONS.values(), strict=True)]
    return low, high, (min(norms), max(norms)), (min(speeds), max(speeds))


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
    model = _kinematic_arm()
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
def _kinematic_arm():
    return mujoco.MjModel.from_xml_string(panda.scene_xml(elastic=False))


def random_motions(n: int, random_state=None, *, prefix: str = "r") -> list[Motion]:
    """Draw ``n`` new point-to-point motions like the paper's, for variety in training.

    Start and end configurations are uniform in the paper motions' joint ranges widened by
    0.3 rad (within the joint limits); the displacement's norm and the mean joint speed
    (its norm over the leg duration) uniform in the ranges of the paper's five motions;
    contacts may be planned on the paper motions' capsules (:data:`GENERATED_GEOMS`). A
    draw is kept when no two links that are not neighbours, nor a link and the floor, come
    closer than :data:`MIN_CLEARANCE` along the path (:func:`path_clearance`); its contacts
    are planned on the capsules where at least :data:`MIN_USABLE` of
    :data:`USABILITY_DRAWS` random setups suit every object class (:func:`draw_setups`
    then finds setups readily), and a motion with none is dropped. Each motion is a
    :class:`Motion` named ``f"{prefix}{i:03d}"``, usable wherever a motion name is.

    Parameters
    ----------
    n : int
        Motions to draw (>= 1).
    random_state : int, sequence of int, numpy.random.Generator or None
    prefix : str, default="r"
        Names: ``prefix`` and the motion's number.

    Returns
    -------
    list of Motion

    Examples
    --------
    >>> [m.name for m in random_motions(2, random_state=0)]
    ['r000', 'r001']
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be an int >= 1, got {n!r}")
    rng = np.random.default_rng(random_state)
    low, high, norms, speeds = _paper_ranges()
    motions = []
    while len(motions) < n:
        start = rng.uniform(low, high)
        direction = rng.normal(size=7)
        end = start + direction / np.linalg.norm(direction) * rng.uniform(*norms)
        if np.any(end < low) or np.any(end > high):
            continue
        norm = float(np.linalg.norm(end - start))
        motion = Motion(f"{prefix}{len(motions):03d}", tuple(np.round(start, 3).tolist()),
                        tuple(np.round(end, 3).tolist()),
                        round(norm / rng.uniform(*speeds), 3), GENERATED_GEOMS)
        if path_clearance(motion) <= MIN_CLEARANCE:
            continue
        geoms = _usable_geoms(motion, rng)
        if geoms:
            motions.append(replace(motion, geoms=geoms))
    return motions


def _usable_geoms(motion: Motion, rng) -> tuple[str, ...]:
    """The capsules of ``motion`` where enough random setups suit every object class."""
    envelopes = _envelopes()
    usable = []
    for geom in motion.geoms:
        hits = sum(
            all(placement_problem(motion, Setup(geom, *np.round(v, 3).tolist()), p) is None
                for p in envelopes)
            for v in rng.uniform(*SETUP_RANGES, size=(USABILITY_DRAWS, 5)))
        if hits >= MIN_USABLE:
            usable.append(geom)
    return tuple(usable)


@dataclass(frozen=True)
class Setup:
    """Where the object stands, relative to a motion.

    Attributes
    ----------
    geom : str
        Link capsule the contact is planned on (``"link5_c0"``: link 5's first capsule, see
        :data:`skcontact.simulation.panda.LINK_CAPSULES`; ``"hand_c0"``: the hand).
    along : float
        Position of the contact point along that capsule, 0 to 1.
    phase : float
        Point of the outward leg (0 to 1) at which the desired trajectory reaches the object;
        the rest of the leg drives the link into it.
    tilt : float
        Angle (rad) between the contact normal and the link's direction of motion, about the
        link axis.
    cross : float
        Angle (rad) of the object's axis away from perpendicular to the link.
    roll : float
        Rotation (rad) of a square profile about its axis (0: a flat face is hit).

    Examples
    --------
    >>> from skcontact.simulation import MOTIONS, catalog
    >>> setups = catalog("a2")                           # the training placements of a2
    >>> setup = setups["s1"]
    >>> setup.geom in MOTIONS["a2"].geoms, 0 <= setup.along <= 1, 0 <= setup.phase <= 1
    (True, True, True)
    """

    geom: str
    along: float
    phase: float
    tilt: float
    cross: float
    roll: float

    def jittered(self, rng: np.random.Generator) -> Setup:
        """The same setup re-built by hand: a few millimetres and degrees off."""
        return replace(
            self,
            along=float(np.clip(self.along + rng.normal(0, 0.03), 0.05, 0.95)),
            phase=float(self.phase + rng.normal(0, 0.006)),
            tilt=float(self.tilt + rng.normal(0, 0.05)),
            cross=float(self.cross + rng.normal(0, 0.08)),
            roll=float(self.roll + rng.normal(0, 0.05)),
        )

    @property
    def link(self) -> str:
        """Name of the link body the contact is planned on."""
        return self.geom.rsplit("_", 1)[0]

    def to_dict(self) -> dict:
        """The setup as a plain dict."""
        return asdict(self)


#: Prefix of the setup names of each catalogue (``"s1"``, ``"t1"``, ``"bm1"``): "b" alone
#: would give a setup ``"b11"``, the name of a motion.
SETUP_PREFIXES = {"train": "s", "test": "t", "benchmark": "bm"}

#: Setup catalogues: split -> motion -> rows of :class:`Setup` fields. Drawn once with
#: ``draw_setups(motion, n, [20250605, k, split], accept=screen_setup)`` (k: motion index,
#: split: 0 train / 1 test / 2 benchmark; ``screen_setup`` of the rigid-joint simulator of
#: commit f8fc86c, which screened all three, see :func:`catalog`) and frozen, so that a
#: setup name always means the same placement.
CATALOG = {
    "train": {
        "a2": (
            ("link5_c0", 0.84, 0.685, -0.075, -0.174, 0.124),
            ("link5_c0", 0.844, 0.763, 0.08, 0.274, 0.119),
            ("link5_c0", 0.781, 0.809, -0.333, 0.563, 0.064),
            ("link5_c0", 0.834, 0.697, -0.176, 0.54, 0.194),
            ("link5_c0", 0.713, 0.786, -0.3, -0.358, 0.28),
        ),
        "a4": (
            ("link7_c0", 0.469, 0.774, 0.2, -0.501, -0.167),
            ("link7_c0", 0.709, 0.714, -0.207, -0.569, 0.043),
            ("link7_c0", 0.492, 0.76, 0.248, 0.712, -0.282),
            ("link7_c0", 0.716, 0.713, 0.336, 0.094, 0.075),
            ("link7_c0", 0.847, 0.705, -0.293, -0.672, -0.138),
            ("link7_c0", 0.775, 0.78, -0.269, -0.39, -0.165),
        ),
        "b11": (
            ("hand_c0", 0.705, 0.783, 0.146, -0.429, -0.265),
            ("hand_c0", 0.572, 0.762, 0.281, 0.632, -0.257),
            ("hand_c0", 0.685, 0.759, 0.225, -0.378, 0.242),
            ("hand_c0", 0.521, 0.713, 0.307, -0.672, 0.182),
        ),
        "c3": (
            ("link5_c0", 0.673, 0.746, -0.235, -0.277, -0.087),
            ("link5_c0", 0.806, 0.802, -0.285, 0.675, 0.221),
            ("link5_c0", 0.684, 0.73, -0.152, 0.297, 0.195),
            ("link5_c0", 0.327, 0.725, -0.275, 0.148, 0.177),
            ("link5_c0", 0.787, 0.683, -0.13, 0.624, 0.247),
        ),
        "c4": (
            ("link3_c0", 0.22, 0.784, 0.199, 0.264, -0.143),
            ("link3_c0", 0.849, 0.73, 0.042, -0.321, -0.003),
            ("link3_c0", 0.428, 0.763, -0.129, -0.513, 0.126),
            ("link3_c0", 0.316, 0.709, 0.271, 0.235, -0.211),
            ("link3_c0", 0.68, 0.696, 0.199, 0.01, -0.075),
        ),
    },
    "test": {
        "a2": (
            ("link5_c0", 0.841, 0.729, 0.176, 0.798, 0.286),
            ("link5_c0", 0.782, 0.798, -0.223, 0.696, 0.092),
            ("link5_c0", 0.842, 0.741, -0.141, 0.352, 0.202),
            ("link5_c0", 0.675, 0.789, -0.345, 0.013, 0.189),
        ),
        "a4": (
            ("link7_c0", 0.184, 0.741, -0.145, 0.359, -0.018),
            ("link7_c0", 0.765, 0.803, -0.098, -0.371, -0.209),
            ("link7_c0", 0.55, 0.743, 0.196, 0.53, -0.252),
            ("link7_c0", 0.449, 0.775, 0.036, 0.457, 0.161),
        ),
        "b11": (
            ("hand_c0", 0.715, 0.709, 0.192, -0.185, 0.104),
            ("hand_c0", 0.64, 0.754, 0.259, -0.203, -0.208),
            ("hand_c0", 0.475, 0.716, 0.345, -0.786, -0.091),
            ("hand_c0", 0.456, 0.729, 0.338, 0.53, -0.05),
        ),
        "c3": (
            ("link5_c0", 0.787, 0.744, -0.061, 0.155, -0.278),
            ("link5_c0", 0.494, 0.728, -0.148, -0.015, 0.101),
            ("link5_c0", 0.809, 0.708, 0.113, 0.344, 0.292),
            ("link5_c0", 0.548, 0.72, -0.342, -0.092, -0.032),
        ),
        "c4": (
            ("link3_c0", 0.791, 0.723, 0.165, -0.501, -0.035),
            ("link3_c0", 0.747, 0.702, -0.345, 0.179, -0.235),
            ("link3_c0", 0.244, 0.69, -0.037, -0.232, -0.167),
            ("link3_c0", 0.515, 0.689, 0.25, -0.15, -0.027),
        ),
    },
    "benchmark": {
        "a2": (
            ("link5_c0", 0.846, 0.684, -0.161, -0.122, 0.109),
            ("link5_c0", 0.776, 0.724, -0.33, 0.484, 0.217),
            ("link5_c0", 0.705, 0.7, -0.187, -0.153, 0.143),
            ("link5_c0", 0.735, 0.753, -0.348, -0.02, -0.174),
            ("link5_c0", 0.674, 0.772, -0.333, 0.258, -0.174),
            ("link5_c0", 0.772, 0.7, -0.136, 0.044, 0.15),
            ("link5_c0", 0.76, 0.711, -0.343, 0.65, -0.084),
            ("link5_c0", 0.686, 0.683, -0.32, 0.162, 0.189),
            ("link5_c0", 0.837, 0.746, 0.334, 0.265, 0.1),
            ("link5_c0", 0.815, 0.756, -0.07, 0.588, -0.26),
            ("link5_c0", 0.796, 0.725, 0.13, 0.228, 0.108),
            ("link5_c0", 0.77, 0.701, -0.231, 0.011, -0.294),
            ("link5_c0", 0.773, 0.77, -0.142, -0.094, 0.11),
            ("link5_c0", 0.738, 0.7, -0.234, 0.673, 0.072),
            ("link5_c0", 0.781, 0.693, -0.105, 0.045, 0.271),
            ("link5_c0", 0.796, 0.743, 0.259, 0.789, 0.103),
            ("link5_c0", 0.779, 0.686, -0.134, -0.192, 0.092),
            ("link5_c0", 0.78, 0.708, -0.295, 0.574, 0.174),
            ("link5_c0", 0.633, 0.743, -0.279, 0.227, 0.19),
            ("link5_c0", 0.726, 0.69, -0.291, 0.286, 0.171),
        ),
        "a4": (
            ("link7_c0", 0.284, 0.77, -0.13, -0.12, -0.022),
            ("link7_c0", 0.24, 0.782, 0.051, -0.532, -0.137),
            ("link7_c0", 0.243, 0.806, 0.174, -0.038, -0.029),
            ("link7_c0", 0.243, 0.713, 0.185, 0.023, -0.135),
            ("link7_c0", 0.364, 0.735, 0.141, -0.667, -0.108),
            ("link7_c0", 0.68, 0.8, -0.258, -0.622, -0.163),
            ("link7_c0", 0.392, 0.744, 0.155, -0.74, 0.253),
            ("link7_c0", 0.779, 0.702, 0.13, 0.18, 0.161),
            ("link7_c0", 0.582, 0.753, 0.061, 0.485, -0.129),
            ("link7_c0", 0.797, 0.733, 0.029, 0.551, 0.276),
            ("link7_c0", 0.188, 0.772, 0.207, -0.236, -0.288),
            ("link7_c0", 0.552, 0.698, -0.329, -0.119, 0.079),
            ("link7_c0", 0.612, 0.751, -0.23, -0.67, -0.062),
            ("link7_c0", 0.249, 0.758, 0.027, -0.669, -0.033),
            ("link7_c0", 0.25, 0.76, -0.304, 0.003, -0.128),
            ("link7_c0", 0.731, 0.779, -0.074, 0.434, -0.055),
            ("link7_c0", 0.547, 0.783, 0.105, -0.505, 0.227),
            ("link7_c0", 0.443, 0.77, 0.091, 0.114, 0.23),
            ("link7_c0", 0.545, 0.792, -0.12, -0.141, -0.015),
            ("link7_c0", 0.501, 0.73, 0.139, 0.63, -0.191),
        ),
        "b11": (
            ("hand_c0", 0.714, 0.77, 0.134, -0.231, -0.218),
            ("hand_c0", 0.632, 0.732, 0.241, 0.768, -0.238),
            ("hand_c0", 0.832, 0.803, 0.273, -0.339, -0.268),
            ("hand_c0", 0.67, 0.716, 0.169, 0.503, -0.09),
            ("hand_c0", 0.571, 0.77, 0.218, -0.173, -0.111),
            ("hand_c0", 0.678, 0.786, 0.253, 0.352, -0.197),
            ("hand_c0", 0.785, 0.725, 0.011, 0.182, -0.262),
            ("hand_c0", 0.759, 0.773, 0.218, -0.586, 0.234),
            ("hand_c0", 0.683, 0.738, 0.174, -0.119, -0.232),
            ("hand_c0", 0.81, 0.797, 0.028, 0.685, 0.259),
            ("hand_c0", 0.269, 0.697, 0.095, -0.208, 0.057),
            ("hand_c0", 0.805, 0.731, 0.158, -0.18, -0.246),
            ("hand_c0", 0.804, 0.796, -0.11, 0.641, 0.078),
            ("hand_c0", 0.673, 0.774, 0.274, -0.511, 0.058),
            ("hand_c0", 0.377, 0.688, 0.159, -0.447, 0.248),
            ("hand_c0", 0.499, 0.728, 0.295, 0.177, 0.001),
            ("hand_c0", 0.527, 0.748, 0.215, 0.656, -0.049),
            ("hand_c0", 0.46, 0.742, 0.345, -0.13, 0.202),
            ("hand_c0", 0.629, 0.72, 0.299, 0.496, 0.11),
            ("hand_c0", 0.601, 0.719, 0.143, 0.598, 0.085),
        ),
        "c3": (
            ("link5_c0", 0.506, 0.728, -0.259, 0.543, 0.126),
            ("link5_c0", 0.818, 0.778, -0.213, 0.419, -0.0),
            ("link5_c0", 0.828, 0.708, 0.327, 0.632, 0.008),
            ("link5_c0", 0.76, 0.695, -0.149, 0.393, -0.116),
            ("link5_c0", 0.749, 0.791, 0.073, 0.402, 0.258),
            ("link5_c0", 0.749, 0.752, -0.31, 0.293, -0.201),
            ("link5_c0", 0.814, 0.681, 0.225, -0.199, -0.117),
            ("link5_c0", 0.788, 0.77, -0.183, 0.09, -0.101),
            ("link5_c0", 0.432, 0.746, -0.298, -0.572, 0.254),
            ("link5_c0", 0.56, 0.758, -0.29, -0.109, 0.21),
            ("link5_c0", 0.682, 0.79, -0.061, 0.352, 0.243),
            ("link5_c0", 0.735, 0.735, -0.182, 0.478, -0.213),
            ("link5_c0", 0.716, 0.813, -0.217, -0.451, 0.007),
            ("link5_c0", 0.478, 0.734, -0.259, -0.513, 0.295),
            ("link5_c0", 0.826, 0.682, 0.178, -0.065, 0.109),
            ("link5_c0", 0.682, 0.694, -0.179, 0.782, -0.205),
            ("link5_c0", 0.69, 0.786, -0.316, -0.111, 0.131),
            ("link5_c0", 0.828, 0.706, -0.249, 0.712, -0.099),
            ("link5_c0", 0.691, 0.689, -0.191, -0.343, -0.146),
            ("link5_c0", 0.456, 0.726, -0.233, -0.067, 0.17),
        ),
        "c4": (
            ("link3_c0", 0.279, 0.706, -0.139, -0.565, 0.14),
            ("link3_c0", 0.712, 0.759, 0.28, 0.329, -0.013),
            ("link3_c0", 0.228, 0.768, -0.118, 0.062, -0.178),
            ("link3_c0", 0.241, 0.734, 0.096, 0.275, 0.022),
            ("link3_c0", 0.782, 0.74, -0.072, -0.199, -0.055),
            ("link3_c0", 0.504, 0.742, -0.12, 0.13, -0.152),
            ("link3_c0", 0.192, 0.704, -0.033, 0.12, -0.178),
            ("link3_c0", 0.599, 0.764, -0.072, -0.503, -0.133),
            ("link3_c0", 0.539, 0.702, 0.125, 0.346, 0.064),
            ("link3_c0", 0.224, 0.746, 0.223, 0.73, 0.068),
            ("link3_c0", 0.208, 0.767, 0.001, -0.676, -0.024),
            ("link3_c0", 0.423, 0.759, -0.308, -0.554, 0.145),
            ("link3_c0", 0.313, 0.69, 0.009, 0.142, -0.083),
            ("link3_c0", 0.322, 0.701, -0.128, 0.757, -0.142),
            ("link3_c0", 0.35, 0.775, 0.084, 0.607, 0.083),
            ("link3_c0", 0.302, 0.704, -0.331, 0.342, 0.117),
            ("link3_c0", 0.542, 0.706, -0.275, -0.357, 0.083),
            ("link3_c0", 0.766, 0.736, -0.24, -0.017, -0.127),
            ("link3_c0", 0.75, 0.743, -0.256, 0.452, -0.172),
            ("link3_c0", 0.82, 0.687, 0.349, 0.404, 0.068),
        ),
    },
}


@dataclass(frozen=True)
class Placement:
    """An object pose planned from a setup (world frame, metres).

    Attributes
    ----------
    pos : ndarray of shape (3,)
        Object axis centre.
    quat : ndarray of shape (4,)
        Body orientation (x: impact direction into the object, z: object axis).
    point : ndarray of shape (3,)
        Planned contact point on the link surface.
    normal : ndarray of shape (3,)
        Contact normal (from the link into the object).
    approach_speed : float
        Speed of the contact point along the normal at the nominal leg duration (m/s).
    push_depth : float
        How far the desired trajectory drives the contact point past the surface (m).
    """

    pos: np.ndarray
    quat: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    approach_speed: float
    push_depth: float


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


# ----------------------------------------------------------------------------- placement



def _capsule(model, data, geom, q):
    data.qpos[:7] = q
    mujoco.mj_kinematics(model, data)
    gid = model.geom(geom).id
    center = data.geom_xpos[gid].copy()
    axis = data.geom_xmat[gid].reshape(3, 3)[:, 2].copy()
    return center, axis, float(model.geom_size[gid, 1]), float(model.geom_size[gid, 0])


def _rotate(v, axis, angle):
    """Rotate ``v`` about unit ``axis`` by ``angle`` (Rodrigues)."""
    return (
        v * np.cos(angle)
        + np.cross(axis, v) * np.sin(angle)
        + axis * np.dot(axis, v) * (1 - np.cos(angle))
    )


def place(motion, setup: Setup, extent_of) -> Placement:
    """Plan the object pose for a setup so that the link reaches it at ``setup.phase``.

    Parameters
    ----------
    motion : str or Motion
        The motion.
    setup : Setup
        The placement description.
    extent_of : callable
        ``extent_of(roll) -> float``: distance from the object's axis to its surface along
        the contact normal (the radius of a round object; for a square profile it depends on
        the roll).

    Returns
    -------
    Placement

    Examples
    --------
    >>> p = place("a2", catalog("a2")["s1"], lambda roll: 0.04)
    >>> p.pos.shape, bool(MIN_APPROACH_SPEED <= p.approach_speed <= MAX_APPROACH_SPEED)
    ((3,), True)
    """
    motion = check_motion(motion)
    # the compiled arm is shared, its state is not: threads may plan at once
    model = _kinematic_arm()
    data = mujoco.MjData(model)
    gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, str(setup.geom))
    if not (
        gid >= 0
        and setup.geom.startswith(("link", "hand"))
        and model.geom_type[gid] == mujoco.mjtGeom.mjGEOM_CAPSULE
    ):
        raise ValueError(
            f"setup.geom must name a link capsule, e.g. 'link5_c0', got {setup.geom!r}"
        )
    geom = setup.geom
    eps = 1e-3

    def point(phase):
        center, axis, half, radius = _capsule(model, data, geom, motion.path(phase))
        return center + (2 * setup.along - 1) * half * axis, axis, radius

    p, u, radius = point(setup.phase)
    p_prev, _, _ = point(setup.phase - eps)
    p_next, _, _ = point(setup.phase + eps)
    velocity = (p_next - p_prev) / (2 * eps) / motion.leg_duration
    v_perp = velocity - np.dot(velocity, u) * u
    n = _rotate(v_perp / max(np.linalg.norm(v_perp), 1e-12), u, setup.tilt)
    surface = p + radius * n
    w = np.cross(n, u)
    axis = np.cos(setup.cross) * w + np.sin(setup.cross) * u
    x = _rotate(n, axis, setup.roll)
    pos = surface + extent_of(setup.roll) * n
    rot = np.column_stack([x, np.cross(axis, x), axis])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rot.ravel())
    p_end, _, _ = point(1.0)
    return Placement(
        pos=pos,
        quat=quat,
        point=surface,
        normal=n,
        approach_speed=float(np.dot(velocity, n)),
        push_depth=float(np.dot(p_end - p, n)),
    )


def check_placement(motion, setup: Setup, placement: Placement, model, data) -> str | None:
    """Why a placement is unusable, or None if it is fine.

    The desired trajectory must not touch the object (nor the object the base) before the
    planned phase, and must touch it with the planned link just after it; the object must
    stand clear of the floor and the approach must be fast enough.
    """
    motion = check_motion(motion)
    if not MIN_APPROACH_SPEED <= placement.approach_speed <= MAX_APPROACH_SPEED:
        return f"approach speed {placement.approach_speed:.3f} m/s is out of range"
    if placement.push_depth < MIN_PUSH_DEPTH:
        return f"push depth {placement.push_depth:.3f} m is too shallow"
    obj = model.body("object").id
    half = objects.MAX_HALF_LENGTH
    axis_z = abs(np.asarray(_quat_axis(placement.quat))[2])
    if placement.pos[2] - half * axis_z - objects.MAX_RADIUS < 0.03:
        return "the object would reach into the floor"
    for phase in np.linspace(0.0, setup.phase - 0.015, 50):
        if _touching(model, data, motion.path(phase), obj):
            return f"the arm touches the object early (phase {phase:.2f})"
    bodies = _touching(model, data, motion.path(min(setup.phase + 0.03, 1.0)), obj)
    if setup.link not in bodies:
        return f"the planned link {setup.link} does not reach the object (touching: {bodies})"
    return None


def _quat_axis(quat):
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, dtype=float))
    return rot.reshape(3, 3)[:, 2]


def _touching(model, data, q, obj_body) -> set:
    """Names of the bodies touching the object at configuration ``q`` (kinematics only)."""
    data.qpos[:7] = q
    data.qpos[7:] = 0.0
    mujoco.mj_kinematics(model, data)
    mujoco.mj_collision(model, data)
    names = set()
    for c in data.contact[: data.ncon]:
        b1, b2 = model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]
        if obj_body in (b1, b2):
            other = b2 if b1 == obj_body else b1
            names.add(model.body(other).name or "world")
    return names


def _envelopes():
    """Extreme object shapes a catalogue setup must accommodate."""
    out = []
    for label, ranges in objects.PARAMETER_RANGES.items():
        for radius in ranges["radius"][:2]:
            p = objects.sample_object(label, 0)
            out.append(replace(p, radius=radius, half_length=ranges["half_length"][1]))
    return out


def draw_setups(motion, n: int, random_state=None, *, accept=None) -> list[Setup]:
    """Draw ``n`` usable setups for a motion, each on another link capsule where possible.

    A setup is kept when it suits the largest and the smallest object of every class (see
    :func:`placement_problem`) and ``accept`` agrees. The named catalogues (:func:`catalog`)
    were drawn this way.

    Parameters
    ----------
    motion : str or Motion
        The motion.
    n : int
        Number of setups.
    random_state : int, sequence of int, numpy.random.Generator or None
        Seed or generator.
    accept : callable or None
        ``accept(motion_name, setup) -> bool``, a further test (for instance
        :func:`skcontact.simulation.simulate.screen_setup`, which simulates the contact).

    Returns
    -------
    list of Setup
        Angles and fractions rounded to 3 decimals.

    Examples
    --------
    >>> [s.geom for s in draw_setups("a2", 2, random_state=0)]  # doctest: +SKIP
    ['link6_c1', 'link7_c0']
    """
    m = check_motion(motion)
    rng = np.random.default_rng(random_state)
    geoms = [str(g) for g in rng.permutation(m.geoms)]
    envelopes = _envelopes()
    setups = []
    tries = max(40, 200 // len(geoms))
    for j in range(n):
        # move on to the next capsule when one gives no usable placement
        for attempt in range(tries * len(geoms)):
            values = rng.uniform(*SETUP_RANGES)
            setup = Setup(geoms[(j + attempt // tries) % len(geoms)], *np.round(values, 3).tolist())
            if all(placement_problem(m, setup, p) is None for p in envelopes) and (
                accept is None or accept(m.name, setup)
            ):
                setups.append(setup)
                break
        else:
            raise RuntimeError(f"no usable setup found for motion {m.name!r}")
    return setups


def catalogued_setups() -> set[Setup]:
    """Every placement of the named catalogues (train, test and benchmark, all motions).

    Examples
    --------
    >>> len(catalogued_setups())                    # 25 train + 20 test + 100 benchmark
    145
    """
    return {Setup(*row) for split in CATALOG.values() for rows in split.values()
            for row in rows}


def disjoint_setups(motion, n: int, random_state=None, *, exclude=()) -> list[Setup]:
    """Draw ``n`` setups of a motion that are none of the catalogues' nor of ``exclude``.

    The setups of :func:`draw_setups` (each usable with every object class), minus any
    equal to a catalogued placement (:func:`catalogued_setups`) or to one in ``exclude``;
    such a draw is replaced by the next one of the same stream. Fields are continuous
    draws rounded to 3 decimals, so an exact repeat is rare; this makes it impossible.
    Setup ``j`` depends only on the draws before it, so more setups extend fewer.

    Parameters
    ----------
    motion : str or Motion
    n : int
        Number of setups (>= 1).
    random_state : int, sequence of int, numpy.random.Generator or None
    exclude : iterable of Setup
        Further placements to avoid (another generated set's).

    Returns
    -------
    list of Setup

    Examples
    --------
    >>> setups = disjoint_setups("a2", 2, random_state=[7, 0])  # doctest: +SKIP
    >>> set(setups) & catalogued_setups()  # doctest: +SKIP
    set()
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be an int >= 1, got {n!r}")
    taken = catalogued_setups() | set(exclude)
    rng = np.random.default_rng(random_state)
    out = []
    while len(out) < n:
        for setup in draw_setups(motion, n - len(out), rng):
            if setup not in taken:
                taken.add(setup)
                out.append(setup)
    return out


def catalog(motion, split: str = "train") -> dict[str, Setup]:
    """The named setups of a motion: ``"s1"``... training, ``"t1"``... test, ``"bm1"``...
    benchmark.

    The three catalogues were drawn independently (:data:`CATALOG`), so no placement is in
    two of them: 4-6 training setups per motion (25 in all, the paper's proportions), 4 test
    setups (20) and 20 benchmark setups (100), the latter for a test set large enough to
    rank methods (``plan_split("benchmark")``).

    Parameters
    ----------
    motion : str or Motion
        Motion name.
    split : {"train", "test", "benchmark"}
        Which catalogue.

    Returns
    -------
    dict of str to Setup

    Examples
    --------
    >>> sorted(catalog("a2", "test"))
    ['t1', 't2', 't3', 't4']
    >>> len(catalog("a2", "benchmark")), list(catalog("a2", "benchmark"))[:2]
    (20, ['bm1', 'bm2'])
    """
    m = check_motion(motion)
    if split not in CATALOG:
        raise ValueError(f"split must be one of {tuple(CATALOG)}, got {split!r}")
    prefix = SETUP_PREFIXES[split]
    return {f"{prefix}{j + 1}": Setup(*row) for j, row in enumerate(CATALOG[split][m.name])}


def resolve_setup(motion, setup) -> tuple[str, Setup]:
    """Name and :class:`Setup` for a catalogue name, a :class:`Setup` or a dict of its fields.

    Examples
    --------
    >>> name, setup = resolve_setup("c4", "bm3")
    >>> name, setup == catalog("c4", "benchmark")["bm3"]
    ('bm3', True)
    >>> resolve_setup("c4", setup.to_dict())[0]
    'custom'
    """
    m = check_motion(motion)
    if isinstance(setup, Setup):
        return "custom", setup
    if isinstance(setup, dict):
        try:
            return "custom", Setup(**setup)
        except TypeError as exc:
            raise ValueError(f"setup dict must hold the fields of Setup: {exc}") from None
    for split in CATALOG:
        named = catalog(m, split)
        if setup in named:
            return setup, named[setup]
    names = ", ".join(
        f"{SETUP_PREFIXES[split]}1-{SETUP_PREFIXES[split]}{len(CATALOG[split][m.name])}"
        for split in CATALOG
    )
    raise ValueError(
        f"setup must be a Setup, a dict of its fields or one of motion {m.name!r}'s setups "
        f"({names}), got {setup!r}"
    )


def extent_function(params: objects.ObjectParams):
    """``extent_of(roll)`` for :func:`place`: the object's depth along the contact normal."""
    if params.shape == "box":
        return lambda roll: params.radius * (abs(np.cos(roll)) + abs(np.sin(roll)))
    return lambda roll: params.radius


def placement_problem(motion, setup: Setup, params: objects.ObjectParams) -> str | None:
    """Plan a placement for an object and say why it is unusable (None if usable).

    Examples
    --------
    >>> from skcontact.simulation.objects import sample_object
    >>> placement_problem("a2", catalog("a2")["s1"], sample_object("pvc", 0)) is None
    True
    """
    placement = place(motion, setup, extent_function(params))
    model = mujoco.MjModel.from_xml_string(
        panda.scene_xml(objects.object_xml(params, placement.pos, placement.quat), elastic=False)
    )
    return check_placement(motion, setup, placement, model, mujoco.MjData(model))
