"""A Franka Emika Panda for MuJoCo, written from the published kinematics and dynamics.

The kinematic chain follows Franka's modified Denavit-Hartenberg table (Craig convention:
``T_i = Rot_x(alpha_i) Trans_x(a_i) Rot_z(theta_i) Trans_z(d_i)``), link masses, centres of
mass and inertias are the physically consistent identified values of Gaz et al. (2019),
"Dynamic identification of the Franka Emika Panda robot with retrieval of feasible parameters
using penalty-based optimization", IEEE RA-L. The link shapes are capsules sized like the
Panda's covers; no mesh files are needed.

The joints are elastic, as the Panda's are (harmonic drives and a strain-gauge torque sensor
between each motor and its link): every joint has a motor-side hinge (the rotor, ``rotorN``,
with the gear's reflected inertia) coupled to the link-side hinge (``jointN``) by a
spring-damper (a fixed tendon ``springN`` of length ``theta - q``). The motors drive the
rotors; the torque sensors read the spring-damper's torque. This is Spong's reduced
elastic-joint model: the rotors' kinetic energy is that of their own spin only.
"""

from __future__ import annotations

import numpy as np

#: Modified DH parameters per joint (m, m, rad), then the flange offset.
DH_A = (0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088)
DH_D = (0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0)
DH_ALPHA = (0.0, -np.pi / 2, np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2, np.pi / 2)
FLANGE_D = 0.107

#: Link masses (kg), centres of mass (m, link frame) and inertias about the centre of mass
#: (kg m², link-frame axes: xx, yy, zz, xy, xz, yz), Gaz et al. 2019.
LINK_MASS = (4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522)
LINK_COM = (
    (3.875e-03, 2.081e-03, -0.1750),
    (-3.141e-03, -2.872e-02, 3.495e-03),
    (2.7518e-02, 3.9252e-02, -6.6502e-02),
    (-5.317e-02, 1.04419e-01, 2.7454e-02),
    (-1.1953e-02, 4.1065e-02, -3.8437e-02),
    (6.0149e-02, -1.4117e-02, -1.0517e-02),
    (1.0517e-02, -4.252e-03, 6.1597e-02),
)
LINK_INERTIA = (
    (7.0337e-01, 7.0661e-01, 9.1170e-03, -1.3900e-04, 6.7720e-03, 1.9169e-02),
    (7.9620e-03, 2.8110e-02, 2.5995e-02, -3.9250e-03, 1.0254e-02, 7.0400e-04),
    (3.7242e-02, 3.6155e-02, 1.0830e-02, -4.7610e-03, -1.1396e-02, -1.2805e-02),
    (2.5853e-02, 1.9552e-02, 2.8323e-02, 7.7960e-03, -1.3320e-03, 8.6410e-03),
    (3.5549e-02, 2.9474e-02, 8.6270e-03, -2.1170e-03, -4.0370e-03, 2.2900e-04),
    (1.9640e-03, 4.3540e-03, 5.4330e-03, 1.0900e-04, -1.1580e-03, 3.4100e-04),
    (1.2516e-02, 1.0027e-02, 4.8150e-03, -4.2800e-04, -1.1960e-03, -7.4100e-04),
)
#: Franka Hand mounted on the flange (kg); modelled as a box and two finger pads.
HAND_MASS = 0.73

#: Joint position limits (rad), from Franka's data sheet.
JOINT_LIMITS = (
    (-2.8973, 2.8973),
    (-1.7628, 1.7628),
    (-2.8973, 2.8973),
    (-3.0718, -0.0698),
    (-2.8973, 2.8973),
    (-0.0175, 3.7525),
    (-2.8973, 2.8973),
)
#: Joint torque limits (Nm).
TORQUE_LIMITS = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])

#: Coulomb friction (Nm): half the saturation level of Gaz et al.'s sigmoid friction model.
JOINT_FRICTION = (0.27, 0.44, 0.32, 0.64, 0.42, 0.15, 0.28)
#: Viscous joint damping (Nm s/rad) and reflected rotor inertia (kg m²); assumed values of
#: the order of magnitude reported for the Panda's drives. The rotor inertia is the motor
#: side of the elastic joint: what the motor accelerates through the gear, as it appears
#: under Franka's inner torque loop, which feeds the torque sensor back and so scales the
#: physical reflected inertia (about twice this) down.
JOINT_DAMPING = (0.2, 0.2, 0.2, 0.2, 0.1, 0.1, 0.1)
JOINT_ARMATURE = (0.2, 0.2, 0.2, 0.2, 0.05, 0.05, 0.05)
#: Joint (harmonic drive + torque sensor) stiffness (Nm/rad): of the order of 1e4-3e4 Nm/rad
#: on the big joints of lightweight torque-controlled arms, lower on the wrist.
JOINT_STIFFNESS = (2.5e4, 2.5e4, 2.0e4, 2.0e4, 8.0e3, 8.0e3, 5.0e3)
#: Damping ratio of the rotor on its joint spring: the harmonic drive's losses and the
#: damping of Franka's inner torque loop, lumped. With 0.05-0.1 the 1 kHz link-side
#: impedance law (non-collocated through the spring, one control period of delay) drives
#: the joint mode into a limit cycle in free motion, 0.12 is marginal, 0.15 clean; the real
#: robot is stable with these gains, so its joints are damped at least that much.
JOINT_SPRING_DAMPING_RATIO = 0.2
#: Damping of the joint spring (Nm s/rad), from :data:`JOINT_SPRING_DAMPING_RATIO`.
JOINT_SPRING_DAMPING = tuple(
    round(2 * JOINT_SPRING_DAMPING_RATIO * float(np.sqrt(k * b)), 3)
    for k, b in zip(JOINT_STIFFNESS, JOINT_ARMATURE, strict=True)
)
#: Names of the rotor hinges (motor side) and joint springs.
ROTORS = tuple(f"rotor{i + 1}" for i in range(7))
SPRINGS = tuple(f"spring{i + 1}" for i in range(7))

#: Capsules (from, to, radius) per link, in link-frame coordinates (m).
LINK_CAPSULES = (
    (((0, 0, -0.29), (0, 0, -0.02), 0.065),),
    (((0, 0, -0.055), (0, 0, 0.055), 0.06), ((0, 0, 0), (0, -0.17, 0), 0.06)),
    (((0, 0, -0.17), (0, 0, -0.02), 0.06), ((0, 0, -0.055), (0.0825, 0, -0.055), 0.055)),
    (((0, 0, -0.055), (0, 0, 0.055), 0.058), ((0, 0, 0), (-0.0825, 0.08, 0), 0.055)),
    (((0, 0, -0.31), (0, 0, -0.06), 0.055),),
    (((0, 0, -0.05), (0, 0, 0.02), 0.05), ((0, 0, 0), (0.088, 0, 0), 0.045)),
    (((0, 0, -0.04), (0, 0, FLANGE_D), 0.045),),
)
#: Names of the collision bodies a contact can be planned on.
LINKS = ("link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand")


def _fmt(values) -> str:
    return " ".join(f"{float(v):.10g}" for v in np.ravel(values))


def _link_frame(i: int) -> tuple[np.ndarray, np.ndarray]:
    """Position and quaternion (w, x, y, z) of link ``i``'s frame in its parent's frame."""
    a, d, alpha = DH_A[i], DH_D[i], DH_ALPHA[i]
    pos = np.array([a, -d * np.sin(alpha), d * np.cos(alpha)])
    quat = np.array([np.cos(alpha / 2), np.sin(alpha / 2), 0.0, 0.0])
    return pos, quat


def panda_body_xml(
    *,
    gravcomp: float | np.ndarray = 1.0,
    arm_class: str = "arm",
    hand: bool = True,
    elastic: bool = False,
    friction=JOINT_FRICTION,
    damping=JOINT_DAMPING,
    payload: float = 0.0,
) -> str:
    """Return the MJCF ``<body>`` tree of the arm (links 1-7 and the hand).

    Parameters
    ----------
    gravcomp : float or array-like of shape (8,), default=1.0
        Gravity compensation factor per body (links 1-7, hand), routed through the joints'
        actuators. 1 compensates exactly; a value off 1 mimics an error of the controller's
        gravity model. Ignored when ``elastic`` (the controller then adds its own gravity
        model to the motor torque).
    arm_class : str, default="arm"
        MJCF default class the collision geoms use.
    hand : bool, default=True
        Whether a Franka Hand is mounted on the flange.
    elastic : bool, default=False
        Whether the joints are elastic: the link-side joints then carry no rotor inertia
        (it moves to the rotors of :func:`rotor_xml`) and no gravity compensation.
    friction, damping : sequence of 7 floats, default=JOINT_FRICTION, JOINT_DAMPING
        The joints' Coulomb friction (Nm) and viscous damping (Nm s/rad).
    payload : float, default=0.0
        Point-like mass (kg) on the hand 10 cm beyond the flange (none at 0).

    Returns
    -------
    str
        XML text, to be placed inside ``<worldbody>``.
    """
    gc = np.broadcast_to(np.asarray(gravcomp, dtype=float), (8,))
    if elastic:
        gc = np.zeros(8)
    lines = []
    for i in range(7):
        pos, quat = _link_frame(i)
        ixx, iyy, izz, ixy, ixz, iyz = LINK_INERTIA[i]
        lo, hi = JOINT_LIMITS[i]
        lines.append(
            f'<body name="link{i + 1}" pos="{_fmt(pos)}" quat="{_fmt(quat)}" '
            f'gravcomp="{gc[i]:.6g}">'
        )
        lines.append(
            f'<inertial pos="{_fmt(LINK_COM[i])}" mass="{LINK_MASS[i]}" '
            f'fullinertia="{_fmt((ixx, iyy, izz, ixy, ixz, iyz))}"/>'
        )
        if elastic:
            drive = ""
        else:
            drive = (
                f'armature="{JOINT_ARMATURE[i]}" actuatorfrcrange="{-TORQUE_LIMITS[i]} '
                f'{TORQUE_LIMITS[i]}" actuatorgravcomp="true"'
            )
        lines.append(
            f'<joint name="joint{i + 1}" range="{lo} {hi}" '
            f'frictionloss="{friction[i]}" damping="{damping[i]}" {drive}/>'
        )
        for j, (p0, p1, r) in enumerate(LINK_CAPSULES[i]):
            lines.append(
                f'<geom name="link{i + 1}_c{j}" class="{arm_class}" type="capsule" '
                f'fromto="{_fmt((*p0, *p1))}" size="{r}"/>'
            )
    if hand:
        # the hand is turned by -45 degrees about the flange axis, as mounted on the Panda
        c, s = np.cos(-np.pi / 8), np.sin(-np.pi / 8)
        lines.append(
            f'<body name="hand" pos="0 0 {FLANGE_D}" quat="{c:.10g} 0 0 {s:.10g}" '
            f'gravcomp="{gc[7]:.6g}">'
        )
        lines.append(
            f'<inertial pos="0 0 0.04" mass="{HAND_MASS}" diaginertia="0.003 0.0005 0.003"/>'
        )
        lines.append(
            f'<geom name="hand_c0" class="{arm_class}" type="capsule" '
            f'fromto="0 -0.08 0.055 0 0.08 0.055" size="0.03"/>'
        )
        lines.append(
            f'<geom name="hand_c1" class="{arm_class}" type="box" pos="0 0 0.09" '
            f'size="0.01 0.04 0.02"/>'
        )
        if payload > 0:
            lines.append(
                f'<body name="payload" pos="0 0 0.1"><inertial pos="0 0 0" mass="{payload}" '
                f'diaginertia="1e-4 1e-4 1e-4"/></body>'
            )
        lines.append("</body>")
    lines.extend("</body>" for _ in range(7))
    return "\n".join(lines)


def rotor_xml() -> str:
    """MJCF of the seven rotors (motor sides of the elastic joints), for ``<worldbody>``.

    Each rotor is a body of negligible mass on a hinge ``rotorN`` whose armature is the
    reflected rotor inertia :data:`JOINT_ARMATURE`; it carries no geometry. Its angle is
    the motor position in link units (``theta``), measured like ``q`` from the zero
    configuration, so that the joint spring's deflection is ``theta - q``.
    """
    lines = []
    for i, name in enumerate(ROTORS):
        lines.append(
            f'<body name="{name}_body" pos="{-0.5 - 0.1 * i:.3g} -1 0">'
            '<inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>'
            f'<joint name="{name}" type="hinge" axis="0 0 1" armature="{JOINT_ARMATURE[i]}"/>'
            "</body>"
        )
    return "\n".join(lines)


def spring_xml() -> str:
    """MJCF ``<tendon>`` block coupling each rotor to its link by the joint spring-damper."""
    lines = ["<tendon>"]
    for i in range(7):
        lines.append(
            f'<fixed name="{SPRINGS[i]}" stiffness="{JOINT_STIFFNESS[i]:.6g}" '
            f'damping="{JOINT_SPRING_DAMPING[i]:.6g}" springlength="0">'
            f'<joint joint="{ROTORS[i]}" coef="1"/><joint joint="joint{i + 1}" coef="-1"/>'
            "</fixed>"
        )
    lines.append("</tendon>")
    return "\n".join(lines)


def scene_xml(
    object_xml: str = "",
    *,
    gravcomp: float | np.ndarray = 1.0,
    timestep: float = 2e-4,
    elastic: bool = True,
    friction=JOINT_FRICTION,
    damping=JOINT_DAMPING,
    payload: float = 0.0,
) -> str:
    """Return a complete MJCF scene: the Panda on its base, one object, motors, sensors.

    With ``elastic`` (the default) the motors drive the rotors of the elastic joints
    (``ctrl`` = the motor torque, gravity compensation included, limited to
    :data:`TORQUE_LIMITS`), and the links feel the joint springs; the degrees of freedom are
    the 7 link joints, then the object's mount (if any), then the 7 rotors. Without it the
    joints are rigid, the motors drive them directly (``ctrl`` = commanded torque without
    gravity) and the robot's gravity compensation is MuJoCo's, routed through the actuators
    (a kinematic or rigid-body model of the arm, used for planning).

    Parameters
    ----------
    object_xml : str, default=""
        Object body XML (see :func:`skcontact.simulation.objects.object_xml`); its
        ``object_pad`` site feeds a touch sensor.
    gravcomp : float or array-like of shape (8,), default=1.0
        Gravity model factor per body (links 1-7, hand) of the rigid model, see
        :func:`panda_body_xml`; ignored when ``elastic``.
    timestep : float, default=2e-4
        Physics time step (s).
    elastic : bool, default=True
        Elastic joints (motor-side rotors and joint springs) or rigid joints.
    friction, damping, payload
        The joints' friction and damping and a payload on the hand, see
        :func:`panda_body_xml` (:class:`~skcontact.simulation.RobotParams` scales them).

    Returns
    -------
    str
        MJCF text.

    Examples
    --------
    >>> import mujoco
    >>> m = mujoco.MjModel.from_xml_string(scene_xml())
    >>> m.nv, m.nu, m.ntendon
    (14, 7, 7)
    >>> mujoco.MjModel.from_xml_string(scene_xml(elastic=False)).nv
    7
    """
    driven = ROTORS if elastic else tuple(f"joint{i + 1}" for i in range(7))
    motors = "\n".join(
        f'<motor name="motor{i + 1}" joint="{driven[i]}" ctrlrange="{-lim} {lim}"/>'
        for i, lim in enumerate(TORQUE_LIMITS)
    )
    sensor = '<sensor><touch name="pad" site="object_pad"/></sensor>' if object_xml else ""
    body = panda_body_xml(gravcomp=gravcomp, elastic=elastic, friction=friction,
                          damping=damping, payload=payload)
    return f"""<mujoco model="panda_contact">
<compiler angle="radian" autolimits="true"/>
<option timestep="{timestep}" cone="elliptic" integrator="implicitfast"/>
<default>
  <default class="arm"><geom contype="1" conaffinity="0" condim="3" rgba="0.9 0.9 0.9 1"/></default>
  <default class="object"><geom contype="2" conaffinity="1" condim="3" priority="1"
    rgba="0.8 0.4 0.2 1"/></default>
</default>
<worldbody>
<geom name="floor" type="plane" size="2 2 0.1" contype="0" conaffinity="0"/>
<geom name="link0_c0" class="arm" type="capsule" fromto="-0.04 0 0.02 -0.04 0 0.14" size="0.09"/>
{body}
{object_xml}
{rotor_xml() if elastic else ""}
</worldbody>
{spring_xml() if elastic else ""}
<actuator>
{motors}
</actuator>
{sensor}
</mujoco>"""
