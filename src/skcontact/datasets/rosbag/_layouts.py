"""The robot-state message types a bag may carry, and where each keeps the joint signals.

A :class:`StateLayout` names the field path of every joint signal of one message type;
:data:`STATE_LAYOUTS` are the types the package reads, and :func:`rosbag_typestore` a
``rosbags`` typestore that knows one of them (with the definitions shipped in
``skcontact/datasets/msg/``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from ...utils import require_extra

#: Joint signals without which no default feature can be computed (``tau_J``, ``e``,
#: ``de``); the others are NaN when a type lacks them.
REQUIRED_SIGNALS = ("tau_J", "q", "q_d", "dq", "dq_d")

#: Message type of the contact sensor's topic: true while the sensor is pressed.
CONTACT_TYPE = "std_msgs/msg/Bool"


@dataclass(frozen=True)
class StateLayout:
    """Where one robot-state message type keeps the joint signals.

    Parameters
    ----------
    name : str
        Short name, e.g. ``"franka_ros2"``.
    msgtype : str
        ROS message type, e.g. ``"franka_msgs/msg/FrankaRobotState"``.
    ros : {1, 2}
        ROS version whose bags carry it.
    fields : mapping of str to str or None
        Field path (dotted) of each signal of :data:`~skcontact.datasets.SIGNALS`, or
        None where the type has none.
    definitions : tuple of str
        Shipped ``.msg`` files (relative to ``skcontact/datasets/msg/``) defining the type
        and the package-specific types it uses; the first defines ``msgtype``.
    description : str
        Where the type comes from.
    topic : str
        The topic its publisher uses by default.
    stamp : str
        Field path of the time stamp.

    Examples
    --------
    >>> layout = next(s for s in STATE_LAYOUTS if s.name == "franka_ros2")
    >>> layout.fields["q_d"], layout.ros
    ('desired_joint_state.position', 2)
    """

    name: str
    msgtype: str
    ros: int
    fields: Mapping[str, str | None]
    definitions: tuple[str, ...] = ()
    description: str = ""
    topic: str = ""
    stamp: str = "header.stamp"

    def missing(self, names: set[str]) -> list[str]:
        """Signals of :data:`REQUIRED_SIGNALS` that this layout cannot give, for a message
        whose field paths are ``names``."""
        return [s for s in REQUIRED_SIGNALS if self.fields.get(s) not in names]


#: The robot-state message types :func:`~skcontact.datasets.read_rosbag` reads (and
#: :func:`skcontact.testing.write_rosbag` writes), one field layout each.
STATE_LAYOUTS: tuple[StateLayout, ...] = (
    StateLayout(
        "franka_ros",
        "franka_msgs/msg/FrankaState",
        1,
        {"tau_J": "tau_J", "tau_J_d": "tau_J_d", "q": "q", "q_d": "q_d", "dq": "dq",
         "dq_d": "dq_d", "tau_ext": "tau_ext_hat_filtered"},
        ("ros1/FrankaState.msg", "ros1/Errors.msg"),
        "franka_ros FrankaState (ROS 1)",
        "/franka_state_controller/franka_states",
    ),
    StateLayout(
        "franka_ros2-flat",
        "franka_msgs/msg/FrankaRobotState",
        2,
        {"tau_J": "tau_j", "tau_J_d": "tau_j_d", "q": "q", "q_d": "q_d", "dq": "dq",
         "dq_d": "dq_d", "tau_ext": "tau_ext_hat_filtered"},
        ("ros2/flat/FrankaRobotState.msg", "ros2/Errors.msg"),
        "franka_ros2 v0.1.0-v0.1.9 FrankaRobotState (flat)",
        "/franka_robot_state_broadcaster/robot_state",
    ),
    StateLayout(
        "franka_ros2",
        "franka_msgs/msg/FrankaRobotState",
        2,
        {"tau_J": "measured_joint_state.effort", "tau_J_d": "desired_joint_state.effort",
         "q": "measured_joint_state.position", "q_d": "desired_joint_state.position",
         "dq": "measured_joint_state.velocity", "dq_d": "desired_joint_state.velocity",
         "tau_ext": "tau_ext_hat_filtered.effort"},
        ("ros2/nested/FrankaRobotState.msg", "ros2/Errors.msg",
         "ros2/nested/CollisionIndicators.msg", "ros2/nested/Elbow.msg"),
        "franka_ros2 v0.1.10+ FrankaRobotState (nested)",
        "/franka_robot_state_broadcaster/robot_state",
    ),
    StateLayout(
        "joint_state",
        "sensor_msgs/msg/JointState",
        2,
        {"tau_J": "effort", "tau_J_d": None, "q": "position", "q_d": None, "dq": "velocity",
         "dq_d": None, "tau_ext": None},
        (),
        "sensor_msgs JointState (no desired trajectory)",
        "/joint_states",
    ),
)  # fmt: skip


def rosbag_typestore(layout: str):
    """A ``rosbags`` typestore that knows the message types of one layout.

    The ROS 1 (Noetic) or latest ROS 2 standard types, plus the layout's shipped ``.msg``
    definitions: what writing a bag of that layout needs (``rosbags.rosbag1.Writer``,
    ``rosbags.rosbag2.Writer``), and what reading one without embedded definitions uses.

    Parameters
    ----------
    layout : str
        A :attr:`StateLayout.name` of :data:`STATE_LAYOUTS`.

    Returns
    -------
    rosbags.typesys.store.Typestore

    Examples
    --------
    >>> store = rosbag_typestore("franka_ros2")
    >>> [name for name, _ in store.fielddefs["franka_msgs/msg/Elbow"][1]][:2]
    ['position', 'desired_position']
    """
    spec = state_layout(layout)
    Stores, get_typestore, get_types_from_msg = typesys()
    store = get_typestore(Stores.ROS1_NOETIC if spec.ros == 1 else Stores.LATEST)
    folder = resources.files("skcontact.datasets") / "msg"
    types: dict = {}
    for definition in spec.definitions:
        text = (folder / definition).read_text(encoding="utf-8")
        types.update(get_types_from_msg(text, f"franka_msgs/msg/{Path(definition).stem}"))
    store.register(types)
    return store


def state_layout(name: str) -> StateLayout:
    """The layout of :data:`STATE_LAYOUTS` named ``name``.

    Examples
    --------
    >>> state_layout("franka_ros").msgtype
    'franka_msgs/msg/FrankaState'
    >>> state_layout("ur5")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: layout must be one of ['franka_ros', ...], got 'ur5'
    """
    for layout in STATE_LAYOUTS:
        if layout.name == name:
            return layout
    raise ValueError(
        f"layout must be one of {[s.name for s in STATE_LAYOUTS]}, got {name!r}"
    )


def typesys():
    """``(Stores, get_typestore, get_types_from_msg)`` of ``rosbags.typesys``, or an
    ImportError saying how to install the ``ros`` extra.

    Examples
    --------
    >>> Stores, get_typestore, _ = typesys()
    >>> "std_msgs/msg/Bool" in get_typestore(Stores.LATEST).fielddefs
    True
    """
    require_extra("ros", "reading ROS bags")
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    return Stores, get_typestore, get_types_from_msg


def field_paths(store, msgtype: str, prefix: str = "") -> set[str]:
    """Every dotted field path of ``msgtype`` (sub-messages expanded).

    Examples
    --------
    >>> paths = field_paths(rosbag_typestore("franka_ros2"), "franka_msgs/msg/FrankaRobotState")
    >>> "measured_joint_state.effort" in paths, "header.stamp.sec" in paths
    (True, True)
    """
    from rosbags.typesys.base import Nodetype

    paths = set()
    for name, (kind, spec) in store.fielddefs[msgtype][1]:
        path = f"{prefix}{name}"
        paths.add(path)
        if kind == Nodetype.NAME:
            paths |= field_paths(store, spec, f"{path}.")
    return paths
