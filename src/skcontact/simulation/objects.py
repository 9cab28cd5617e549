"""The three contact objects of the paper's set-up and the spread of their physical parameters.

Every object is a rigid body on a compliant mount (three spring-damper slides: what holds
it in place), touched through a soft MuJoCo contact whose stiffness and damping are set in
physical units (N/m, N s/m) by :func:`contact_solref`. The mounts are those of the paper's
fixtures ("static objects that were fixed in place"):

- ``"human"``: a forearm dummy, a round soft-tissue layer over a bone, lying on or strapped
  to its support. The tissue contact rises smoothly (an impedance ramp over the first
  millimetres) and the stiffer bone is reached only when the tissue is compressed by more
  than its thickness. Its support (straps, rubber feet, the dummy's elbow) is compliant and
  well damped, but stiffer than the tissue, which dominates what the arm feels.
- ``"pvc"``: a rigid PVC tube clamped on a stand: round, stiff (tube wall ovalisation),
  light; the stand and the tube's overhang beyond the clamp make a compliant, lightly
  damped mount, so it rings against it.
- ``"aluminium"``: an aluminium profile with a square section bolted into a profile frame:
  very stiff contact and a stiff, lightly damped mount (the profile's bending between the
  frame's uprights): a sharp, nearly inelastic impact (the arm does not bounce off it),
  then the profile rings on its mount.

The contact's damping is a ratio of critical damping for the *arm's* effective mass at the
contact (the links and rotors that an impact stops: 4 kg at the hand to 53 kg at the
elbow on the training setups), not for the contact's own inverse-inertia diagonal
(``1 / efc_diagA``, about the object's mass): see :func:`contact_solref`. With the
object's mass the arm's impact was nearly undamped and the arm bounced off the aluminium
profile on the forearm motions (built-in data set version 2;
``benchmarks/results/contact_durations.md``).

The ranges overlap between classes where the fixtures allow it (see
:data:`PARAMETER_RANGES`): a stiff PVC tube is as stiff as a compliant aluminium contact,
the bone of a thin-tissued dummy as stiff as a PVC tube, a firmly clamped tube's mount as
stiff as the dummy's support; a bolted profile frame is stiffer than any clamped stand.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

#: Impedance of every contact at full engagement (MuJoCo ``solimp`` dmax). Small, so that
#: the contact behaves like a linear spring-damper whose constants :func:`contact_solref` sets.
D_MAX = 0.02
#: Impedance at zero penetration, as a fraction of :data:`D_MAX` (start of the ramp): tissue
#: engages from almost nothing (spring and damper grow with penetration, as in a
#: Hunt-Crossley contact), the rigid objects from a third of it (MuJoCo's damping grows
#: with the impedance, its stiffness with its square: 30 % and 9 % at first touch).
D_MIN_RATIO = {"human": 0.02, "pvc": 0.3, "aluminium": 0.3}

#: Engagement depth of the dummy's bone under the tissue (m).
BONE_RAMP = 2e-4

#: Parameter ranges per class: name -> (low, high, scale); ``"log"`` draws log-uniformly.
#: Units: m, kg, N/m, N s/m; ratios are dimensionless.
PARAMETER_RANGES: dict[str, dict[str, tuple[float, float, str]]] = {
    "human": {
        "radius": (0.035, 0.050, "lin"),  # forearm dummy, outer surface
        "half_length": (0.10, 0.14, "lin"),
        "mass": (1.0, 2.5, "lin"),  # the part of the dummy that moves on its mount
        "stiffness": (6e3, 4e4, "log"),  # soft tissue (ISO/TS 15066 forearm: 4e4 N/m)
        "damping_ratio": (0.4, 1.0, "lin"),  # viscoelastic tissue
        "ramp": (1.0e-3, 4.0e-3, "lin"),  # tissue engagement depth
        "friction": (0.6, 1.2, "lin"),
        "tissue_thickness": (0.006, 0.020, "lin"),
        "bone_stiffness": (1.5e5, 8e5, "log"),
        "mount_stiffness": (3e4, 3e5, "log"),  # support, straps, the dummy's elbow
        "mount_damping_ratio": (0.20, 0.60, "lin"),  # soft straps, rubber, padding
    },
    "pvc": {
        "radius": (0.020, 0.040, "lin"),  # 40-80 mm tubes
        "half_length": (0.10, 0.16, "lin"),
        "mass": (0.3, 1.0, "lin"),  # tube and the moving part of the clamp
        "stiffness": (8e4, 6e5, "log"),  # wall ovalisation in series with the link cover
        "damping_ratio": (0.2, 0.5, "lin"),
        "ramp": (1.0e-4, 6.0e-4, "lin"),
        "friction": (0.25, 0.50, "lin"),
        "mount_stiffness": (2e4, 2e5, "log"),  # stand and overhang beyond the clamp
        "mount_damping_ratio": (0.03, 0.15, "lin"),  # PVC losses, clamp pads
    },
    "aluminium": {
        "radius": (0.015, 0.0225, "lin"),  # half side of 30-45 mm profiles
        "half_length": (0.10, 0.16, "lin"),
        "mass": (0.5, 2.0, "lin"),  # effective (modal) mass of profile and brackets
        "stiffness": (3e5, 2.5e6, "log"),  # Hertzian line contact in series with the link
        # of the arm's effective mass: a nearly inelastic impact, as reported for Panda
        # impacts on rigid surfaces
        "damping_ratio": (0.5, 0.9, "lin"),
        # the sensor film and the link's cover: spring and damper grow over the first
        # 2-3 mm (a full damper from first touch makes kN force spikes; over 1-2 mm the
        # arm still bounces off on some forearm impacts)
        "ramp": (2.0e-3, 3.0e-3, "lin"),
        "friction": (0.20, 0.45, "lin"),
        "mount_stiffness": (5e5, 5e6, "log"),  # bending of a bolted-in profile
        "mount_damping_ratio": (0.02, 0.08, "lin"),  # bolted aluminium structure
    },
}

#: Shape of each class's cross-section.
SHAPES = {"human": "capsule", "pvc": "capsule", "aluminium": "box"}
LABELS = tuple(sorted(PARAMETER_RANGES))
#: Largest extent of any object from its axis (m), used to check placements.
MAX_RADIUS = max(r["radius"][1] for r in PARAMETER_RANGES.values()) * np.sqrt(2)
MAX_HALF_LENGTH = max(r["half_length"][1] for r in PARAMETER_RANGES.values())


@dataclass(frozen=True)
class ObjectParams:
    """Physical parameters of one object instance.

    Attributes
    ----------
    label : str
        ``"human"``, ``"pvc"`` or ``"aluminium"``.
    shape : str
        ``"capsule"`` (round) or ``"box"`` (square section).
    radius, half_length : float
        Capsule radius or half side of the square section, and half length (m).
    mass : float
        Moving mass on the mount (kg).
    stiffness : float
        Contact stiffness (N/m) of the surface (the tissue for a human).
    damping_ratio : float
        Contact damping as a fraction of critical damping of the contact stiffness with the
        arm's effective mass at the planned contact, along the contact normal (for a linear
        spring-damper 0.2: restitution ≈ 0.5; 0.5: ≈ 0.16; 0.7: ≈ 0.05; the engagement
        ramp lowers it further). Before version 3 of the built-in data the mass was that
        of the contact, ``1 / efc_diagA`` (about the object's), and the same ratio damped
        the arm's impact 2-6 times less.
    ramp : float
        Penetration over which the contact engages (m), from :data:`D_MIN_RATIO` of the
        stiffness at first touch to all of it.
    friction : float
        Sliding friction coefficient.
    mount_stiffness, mount_damping_ratio : float
        Spring constant (N/m) along the impact direction and damping ratio of the mount; the
        tangential mount is ``tangent_ratio`` times as stiff, the axial one three times.
    tangent_ratio : float
        Tangential to normal mount stiffness.
    tissue_thickness, bone_stiffness : float
        Human only: soft layer thickness (m) and stiffness of the bone under it (N/m);
        0 for the other classes.

    Examples
    --------
    >>> from skcontact.simulation import sample_object
    >>> profile = sample_object("aluminium", random_state=0)   # one drawn instance
    >>> profile.label, profile.shape, profile.tissue_thickness
    ('aluminium', 'box', 0.0)
    >>> arm = sample_object("human", random_state=0)
    >>> arm.shape, arm.tissue_thickness > 0
    ('capsule', True)
    """

    label: str
    shape: str
    radius: float
    half_length: float
    mass: float
    stiffness: float
    damping_ratio: float
    ramp: float
    friction: float
    mount_stiffness: float
    mount_damping_ratio: float
    tangent_ratio: float
    tissue_thickness: float = 0.0
    bone_stiffness: float = 0.0

    def to_dict(self) -> dict:
        """The parameters as a plain dict (JSON-friendly)."""
        return {k: (v if isinstance(v, str) else float(v)) for k, v in asdict(self).items()}

    @property
    def extent(self) -> float:
        """Largest distance of the object's surface from its axis (m)."""
        return self.radius * (np.sqrt(2) if self.shape == "box" else 1.0)


def check_label(label) -> str:
    """Return ``label`` if it is a known object class, else raise a ValueError."""
    if label not in PARAMETER_RANGES:
        raise ValueError(f"label must be one of {LABELS}, got {label!r}")
    return label


def sample_object(label: str, random_state=None) -> ObjectParams:
    """Draw one object instance of a class from :data:`PARAMETER_RANGES`.

    Parameters
    ----------
    label : {"human", "pvc", "aluminium"}
        Object class.
    random_state : int, numpy.random.Generator or None
        Seed or generator.

    Returns
    -------
    ObjectParams

    Examples
    --------
    >>> p = sample_object("pvc", random_state=0)
    >>> p.shape, 8e4 <= p.stiffness <= 6e5
    ('capsule', True)
    """
    ranges = PARAMETER_RANGES[check_label(label)]
    rng = np.random.default_rng(random_state)
    values = {}
    for name, (low, high, scale) in ranges.items():
        if scale == "log":
            values[name] = float(np.exp(rng.uniform(np.log(low), np.log(high))))
        else:
            values[name] = float(rng.uniform(low, high))
    values["tangent_ratio"] = float(rng.uniform(0.5, 2.0))
    return ObjectParams(label=label, shape=SHAPES[label], **values)


def contact_solref(
    stiffness: float, damping_ratio: float, diag_a: float, mass: float | None = None
) -> tuple[float, float]:
    """MuJoCo direct ``solref`` for a contact of given stiffness and damping ratio.

    MuJoCo's direct form is normalised by the contact's inverse effective mass ``diagA``
    (the contact row of ``J M^-1 J^T``): with impedance ``d`` the contact force is
    ``(s r + b v) / ((1 - d) diagA)`` for penetration ``r`` and approach speed ``v``. The
    damping is ``2 ζ sqrt(k m)``. The simulator passes the arm's effective mass at the
    contact as ``m`` (:func:`skcontact.simulation.arm_effective_mass`): ``diagA``
    takes the object and the arm's link side together and comes out at about the lighter
    one's mass, the object's, while the mass that an impact stops is the arm's.

    Parameters
    ----------
    stiffness : float
        Contact stiffness (N/m).
    damping_ratio : float
        Fraction of critical damping.
    diag_a : float
        Inverse effective mass of the contact normal (1/kg), MuJoCo's normalisation.
    mass : float or None, default=None
        Mass (kg) the damping ratio refers to; None takes ``1 / diag_a`` (the mass of the
        contact itself, as before version 3 of the built-in data).

    Returns
    -------
    tuple of float
        ``(-s, -b)``.

    Examples
    --------
    >>> [round(float(v), 1) for v in contact_solref(1e5, 0.5, 0.5)]
    [-49000.0, -219.1]
    >>> [round(float(v), 1) for v in contact_solref(1e5, 0.5, 0.5, mass=8.0)]  # 4x the mass
    [-49000.0, -438.3]
    """
    mass = 1.0 / diag_a if mass is None else mass
    if not (np.isfinite(mass) and mass > 0):
        raise ValueError(f"mass must be a positive number of kg, got {mass!r}")
    scale = (1.0 - D_MAX) * diag_a
    damping = 2.0 * damping_ratio * np.sqrt(stiffness * mass)
    return (float(-stiffness * scale), float(-damping * scale))


def solimp(ramp: float, start: float) -> str:
    """``solimp`` of a contact engaging over ``ramp`` metres from ``start`` of its stiffness."""
    return f"{start * D_MAX:.6g} {D_MAX:.6g} {ramp:.6g} 0.5 2"


def object_xml(params: ObjectParams, pos, quat) -> str:
    """MJCF of an object on its mount, with a touch-sensor site covering its surface.

    The body frame has ``x`` along the impact direction (into the object), ``z`` along the
    object's axis. Geoms are named ``object_surface`` (and ``object_bone`` for a human);
    their ``solref`` is a placeholder to be calibrated with :func:`contact_solref` once the
    model is compiled. The mount slides are ``mount_x``, ``mount_y``, ``mount_z``.

    Parameters
    ----------
    params : ObjectParams
        The object.
    pos : array-like of shape (3,)
        Position of the object's axis centre in the world (m).
    quat : array-like of shape (4,)
        Orientation (w, x, y, z) of the body frame.

    Returns
    -------
    str
        XML text for ``<worldbody>``.
    """
    p = params
    k = p.mount_stiffness
    c = 2.0 * p.mount_damping_ratio * np.sqrt(k * p.mass)
    stiff = {"x": k, "y": k * p.tangent_ratio, "z": 3.0 * k}
    r, h = p.radius, p.half_length
    if p.shape == "box":
        surface = f'type="box" size="{r:.6g} {r:.6g} {h:.6g}"'
    else:
        surface = f'type="capsule" fromto="0 0 {-h:.6g} 0 0 {h:.6g}" size="{r:.6g}"'
    common = f'class="object" friction="{p.friction:.6g} 0.005 0.0001" solref="-1 -1"'
    pad = p.extent + 0.01
    # the inertia of a rod of the object's mass; it only matters through the mount
    ixx = p.mass * (3 * r**2 + (2 * h) ** 2) / 12
    izz = p.mass * r**2 / 2
    lines = [
        f'<body name="object" pos="{_vec(pos)}" quat="{_vec(quat)}" gravcomp="1">',
        f'<inertial pos="0 0 0" mass="{p.mass:.6g}" diaginertia="{ixx:.6g} {ixx:.6g} {izz:.6g}"/>',
    ]
    for axis, vec in (("x", "1 0 0"), ("y", "0 1 0"), ("z", "0 0 1")):
        lines.append(
            f'<joint name="mount_{axis}" type="slide" axis="{vec}" '
            f'stiffness="{stiff[axis]:.6g}" damping="{c:.6g}"/>'
        )
    imp = solimp(p.ramp, D_MIN_RATIO[p.label])
    lines.append(f'<geom name="object_surface" {surface} {common} solimp="{imp}"/>')
    if p.tissue_thickness > 0:
        bone = (
            f'type="capsule" fromto="0 0 {-h:.6g} 0 0 {h:.6g}" size="{r - p.tissue_thickness:.6g}"'
        )
        imp = solimp(BONE_RAMP, D_MIN_RATIO["pvc"])
        lines.append(f'<geom name="object_bone" {bone} {common} solimp="{imp}"/>')
    lines.append(f'<site name="object_pad" type="box" size="{pad:.6g} {pad:.6g} {h + pad:.6g}"/>')
    lines.append("</body>")
    return "\n".join(lines)


def _vec(values) -> str:
    return " ".join(f"{float(v):.10g}" for v in np.ravel(values))
