"""Where the object stands: setups, the placement solver, and the draws it screens.

A *setup* (:class:`Setup`) fixes where the object stands relative to a motion: which link
is hit, where along it, at which point of the motion, from which direction and with which
orientation of the object. :func:`place` plans the object's pose from it, so that the link
reaches the object at the planned phase and the joint impedance controller keeps pushing
(the desired trajectory runs on through the object until the motion turns back);
:func:`check_placement` and :func:`placement_problem` say why a placement is unusable.
:func:`draw_setups` draws setups that suit every object class, and
:func:`random_motions` new motions on which such setups can be found (both screened by
the solver). The named setups of each motion are the frozen catalogue
(:mod:`skcontact.simulation.catalogue`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import mujoco
import numpy as np

from . import objects, panda
from .motions import MOTIONS, Motion, check_motion, path_clearance, rigid_arm

#: Slowest approach of a planned contact point along the contact normal (m/s).
MIN_APPROACH_SPEED = 0.10
#: Fastest approach at the nominal leg duration (m/s).
MAX_APPROACH_SPEED = 0.3
#: Shallowest planned push of the desired trajectory past the object's surface (m).
MIN_PUSH_DEPTH = 0.012

#: Ranges of a drawn setup's along, phase, tilt, cross and roll (:class:`Setup`).
SETUP_RANGES = ((0.15, 0.68, -0.35, -0.8, -0.3), (0.85, 0.84, 0.35, 0.8, 0.3))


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
    >>> from skcontact.simulation import MOTIONS, catalogue
    >>> setups = catalogue("a2")                           # the training placements of a2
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

    Examples
    --------
    >>> from skcontact.simulation import catalogue
    >>> placement = place("c4", catalogue("c4")["s1"], lambda roll: 0.03)
    >>> placement.pos.shape, placement.quat.shape, bool(placement.push_depth > 0)
    ((3,), (4,), True)
    """

    pos: np.ndarray
    quat: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    approach_speed: float
    push_depth: float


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
    >>> from skcontact.simulation import catalogue
    >>> p = place("a2", catalogue("a2")["s1"], lambda roll: 0.04)
    >>> p.pos.shape, bool(MIN_APPROACH_SPEED <= p.approach_speed <= MAX_APPROACH_SPEED)
    ((3,), True)
    """
    motion = check_motion(motion)
    # the compiled arm is shared, its state is not: threads may plan at once
    model = rigid_arm()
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


def extent_function(params: objects.ObjectParams):
    """``extent_of(roll)`` for :func:`place`: the object's depth along the contact normal.

    Examples
    --------
    >>> from skcontact.simulation import sample_object
    >>> tube = sample_object("pvc", random_state=0)
    >>> extent_function(tube)(0.3) == tube.radius                    # round: the radius
    True
    >>> profile = sample_object("aluminium", random_state=0)         # square: by the roll
    >>> bool(extent_function(profile)(0.3) > extent_function(profile)(0.0) == profile.radius)
    True
    """
    if params.shape == "box":
        return lambda roll: params.radius * (abs(np.cos(roll)) + abs(np.sin(roll)))
    return lambda roll: params.radius


def placement_problem(motion, setup: Setup, params: objects.ObjectParams) -> str | None:
    """Plan a placement for an object and say why it is unusable (None if usable).

    Examples
    --------
    >>> from skcontact.simulation.objects import sample_object
    >>> from skcontact.simulation import catalogue
    >>> placement_problem("a2", catalogue("a2")["s1"], sample_object("pvc", 0)) is None
    True
    """
    placement = place(motion, setup, extent_function(params))
    model = mujoco.MjModel.from_xml_string(
        panda.scene_xml(objects.object_xml(params, placement.pos, placement.quat), elastic=False)
    )
    return check_placement(motion, setup, placement, model, mujoco.MjData(model))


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
    :func:`placement_problem`) and ``accept`` agrees. The named catalogues
    (:func:`~skcontact.simulation.catalogue`) were drawn this way.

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
        :func:`skcontact.simulation.screen_setup`, which simulates the contact).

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


# ---------------------------------------------------------------- new motions, screened

#: Link capsules a generated motion's contacts are planned on (the paper motions' ones).
GENERATED_GEOMS = ("link3_c0", "link5_c0", "link7_c0", "hand_c0")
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
