"""Read a robot run from a ROS 1 or ROS 2 bag into a :class:`Recording`.

:func:`read_rosbag` reads the robot-state topic of a bag (a ROS 1 ``.bag`` file, or a
ROS 2 bag folder with sqlite3 or MCAP storage, through the pure-Python ``rosbags``
library; ``pip install "skcontact[ros]"``), the contact sensor's ``std_msgs/msg/Bool``
topic or a CSV of contact onsets, and resamples the joint signals onto the classifier's
clock (:data:`~skcontact.datasets.SAMPLING_RATE`, 200 Hz).

**Message types.** Each state type is read through one field layout
(:data:`STATE_LAYOUTS`): the field path of every joint signal.

* ``franka_msgs/msg/FrankaState`` (franka_ros, ROS 1): ``tau_J``, ``tau_J_d``, ``q``,
  ``q_d``, ``dq``, ``dq_d``, ``tau_ext_hat_filtered``;
* ``franka_msgs/msg/FrankaRobotState``, flat form (franka_ros2 v0.1.0-v0.1.9): the same in
  lower case (``tau_j``, ...);
* ``franka_msgs/msg/FrankaRobotState``, nested form (franka_ros2 from v0.1.10):
  ``measured_joint_state`` and ``desired_joint_state`` (``sensor_msgs/JointState``:
  ``position``, ``velocity``, ``effort``) and ``tau_ext_hat_filtered.effort``;
* ``sensor_msgs/msg/JointState``: refused, it has no desired trajectory (``q_d``, ``dq_d``).

The definitions of the Franka types ship with the package (``skcontact/datasets/msg/``) and
are used when a bag does not carry them (rosbag2 sqlite3 bags before ROS 2 Iron); the two
FrankaRobotState forms share one name, so the one that reads the bag's first message is
taken.

**Time.** Samples are placed at their header time stamps (a message whose stamp is zero
at its bag time, moved onto the header clock by the topic's median difference of the two),
sorted, and linearly interpolated onto a grid of ``sampling_rate`` from the first
message on. Where two consecutive messages lie more than ``max_gap_ms`` apart, the grid
samples strictly between them are *not* interpolated: every signal is NaN there. The
recording keeps its uniform grid, so sample indices stay times; downstream,
:func:`~skcontact.datasets.extract_contacts` drops a contact whose segment holds such a
sample (with its reason) and :class:`~skcontact.deployment.StreamingClassifier` flags those
samples ``"nan"`` and applies its ``on_bad_sample`` policy. What was read, resampled and
flagged is in the recording's ``meta["resample"]`` (:class:`ResampleReport`).

``std_msgs/msg/Bool`` has no header: contact rows (the messages whose ``data`` is true)
are placed at their bag time, moved onto the header clock by the state topic's median
(bag time - header stamp).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import operator
import sqlite3
import struct
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..utils import progress_bar, require_extra
from .channels import N_JOINTS, SIGNALS
from .contacts import SAMPLING_RATE
from .recording import Recording

__all__ = [
    "MAX_GAP_MS",
    "STATE_LAYOUTS",
    "ResampleReport",
    "RosbagError",
    "RosbagNotFoundError",
    "StateLayout",
    "is_rosbag",
    "read_labels",
    "read_rosbag",
    "resample_to_grid",
    "rosbag_topics",
    "rosbag_typestore",
    "write_rosbag",
]

#: Longest interval between two state messages (ms) that resampling interpolates across:
#: two periods of the 200 Hz classifier. A longer one is a gap (NaN samples, reported).
MAX_GAP_MS = 10.0

#: Spacing of the contact rows made from a labels CSV's ``onset``-``end`` spans (s), as
#: a contact sensor pressed at 1 kHz reports them.
LABEL_ROW_STEP = 0.001

#: Joint signals without which no default feature can be computed (``tau_J``, ``e``,
#: ``de``); the others are NaN when a type lacks them.
REQUIRED_SIGNALS = ("tau_J", "q", "q_d", "dq", "dq_d")

_CONTACT_TYPE = "std_msgs/msg/Bool"
_NS = 1_000_000_000


class RosbagError(ValueError):
    """A bag, one of its topics or a labels file cannot be read as a robot run.

    Parameters
    ----------
    path : str or path-like
        The bag (or labels file) at fault.
    message : str
        What is wrong and what was expected.

    Examples
    --------
    >>> err = RosbagError("run.bag", "no topic '/state'; the bag has: /joint_states")
    >>> print(err)
    run.bag: no topic '/state'; the bag has: /joint_states
    """

    def __init__(self, path, message: str):
        self.path = Path(path)
        self.message = message
        super().__init__(f"{self.path}: {message}")

    def __reduce__(self):
        return type(self), (self.path, self.message)


class RosbagNotFoundError(RosbagError, FileNotFoundError):
    """The bag (or labels file) does not exist; a :class:`FileNotFoundError` too.

    Examples
    --------
    >>> err = RosbagNotFoundError("missing.bag", "no such file or folder")
    >>> isinstance(err, FileNotFoundError), isinstance(err, ValueError)
    (True, True)
    """


# ----------------------------------------------------------------------------- layouts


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


#: The robot-state message types :func:`read_rosbag` reads (and :func:`write_rosbag`
#: writes), one field layout each.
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
    spec = _layout_named(layout)
    Stores, get_typestore, get_types_from_msg = _typesys()
    store = get_typestore(Stores.ROS1_NOETIC if spec.ros == 1 else Stores.LATEST)
    folder = resources.files("skcontact.datasets") / "msg"
    types: dict = {}
    for definition in spec.definitions:
        text = (folder / definition).read_text(encoding="utf-8")
        types.update(get_types_from_msg(text, f"franka_msgs/msg/{Path(definition).stem}"))
    store.register(types)
    return store


def _layout_named(name: str) -> StateLayout:
    for layout in STATE_LAYOUTS:
        if layout.name == name:
            return layout
    raise ValueError(
        f"layout must be one of {[s.name for s in STATE_LAYOUTS]}, got {name!r}"
    )


def _typesys():
    require_extra("ros", "reading ROS bags")
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    return Stores, get_typestore, get_types_from_msg


def _field_paths(store, msgtype: str, prefix: str = "") -> set[str]:
    """Every dotted field path of ``msgtype`` (sub-messages expanded)."""
    from rosbags.typesys.base import Nodetype

    paths = set()
    for name, (kind, spec) in store.fielddefs[msgtype][1]:
        path = f"{prefix}{name}"
        paths.add(path)
        if kind == Nodetype.NAME:
            paths |= _field_paths(store, spec, f"{path}.")
    return paths


# ----------------------------------------------------------------------------- time


@dataclass(frozen=True)
class ResampleReport:
    """What :func:`read_rosbag` read from the state topic, resampled and flagged.

    Attributes
    ----------
    topic : str
        The state topic.
    n_messages : int
        State messages read.
    n_samples : int
        Samples of the recording (on the ``sampling_rate`` grid).
    sampling_rate : float
        Rate of the recording (Hz).
    median_rate : float
        1 / the median interval between messages (Hz).
    jitter_ms : float
        Standard deviation of the intervals between messages, gaps left out (ms).
    max_interval_ms : float
        Longest interval between two messages (ms).
    max_gap_ms : float
        Intervals longer than this were gaps.
    gaps : tuple of (float, float)
        Each gap's last message before and first after, in recording time (s).
    n_flagged : int
        Samples inside gaps, NaN in every signal.
    n_repeated : int
        Messages left out because their time stamp repeated an earlier message's.
    n_reordered : int
        Messages that came earlier than one before them in the bag (sorted in).
    n_bag_time : int
        Messages with a zero header stamp, placed at their bag time.
    clock_offset_ms : float
        Median (bag time - header stamp) of the state messages (0 without stamps); the
        contact rows' bag times are moved by it.

    Examples
    --------
    >>> report = ResampleReport("/state", 1001, 201, 200.0, 1000.0, 0.02, 13.0, 10.0,
    ...                         ((0.5, 0.513),), 2, 0, 0, 0, 0.4)
    >>> print(report.summary().replace("; ", ";\\n"))
    /state: 1001 messages, median 1000.0 Hz (jitter 0.020 ms), resampled to 201 samples at 200 Hz;
    1 gap > 10 ms flagged (2 samples NaN): 0.500-0.513 s
    >>> ResampleReport.from_dict(report.to_dict()) == report
    True
    """

    topic: str
    n_messages: int
    n_samples: int
    sampling_rate: float
    median_rate: float
    jitter_ms: float
    max_interval_ms: float
    max_gap_ms: float
    gaps: tuple[tuple[float, float], ...]
    n_flagged: int
    n_repeated: int
    n_reordered: int
    n_bag_time: int
    clock_offset_ms: float

    def to_dict(self) -> dict[str, Any]:
        """The report as plain JSON-able values (as ``meta["resample"]`` holds it)."""
        values = dataclasses.asdict(self)
        values["gaps"] = [list(gap) for gap in self.gaps]
        return values

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> ResampleReport:
        """The report back from :meth:`to_dict`'s values."""
        values = dict(values)
        values["gaps"] = tuple((float(a), float(b)) for a, b in values["gaps"])
        return cls(**values)

    @classmethod
    def of(cls, recording: Recording) -> ResampleReport:
        """The report of a recording :func:`read_rosbag` made (its ``meta["resample"]``)."""
        if "resample" not in recording.meta:
            raise ValueError(
                f"recording {recording.source!r} has no resampling report: it was not read "
                "from a bag by read_rosbag"
            )
        return cls.from_dict(recording.meta["resample"])

    def summary(self) -> str:
        """One line: messages, rate and jitter, the grid, and the gaps flagged."""
        line = (
            f"{self.topic}: {self.n_messages} messages, median {self.median_rate:.1f} Hz "
            f"(jitter {self.jitter_ms:.3f} ms), resampled to {self.n_samples} samples at "
            f"{self.sampling_rate:g} Hz"
        )
        notes = [
            f"{n} {what}"
            for n, what in ((self.n_repeated, "repeated stamps left out"),
                            (self.n_reordered, "out-of-order messages sorted in"),
                            (self.n_bag_time, "messages at bag time (zero stamp)"))
            if n
        ]  # fmt: skip
        if self.gaps:
            shown = ", ".join(f"{a:.3f}-{b:.3f} s" for a, b in self.gaps[:5])
            more = f" and {len(self.gaps) - 5} more" if len(self.gaps) > 5 else ""
            plural = "s" if len(self.gaps) > 1 else ""
            notes.append(
                f"{len(self.gaps)} gap{plural} > {self.max_gap_ms:g} ms flagged "
                f"({self.n_flagged} samples NaN): {shown}{more}"
            )
        else:
            notes.append(f"no gap > {self.max_gap_ms:g} ms")
        return "; ".join([line, *notes])


def resample_to_grid(time, values, *, sampling_rate: float = SAMPLING_RATE,
                     max_gap_ms: float = MAX_GAP_MS):
    """Linearly interpolate irregular samples onto a uniform grid, NaN across gaps.

    Parameters
    ----------
    time : array-like of shape (n,)
        Sample times (s), strictly increasing, at least 2.
    values : array-like of shape (n, n_channels)
        The samples.
    sampling_rate : float, default=200
        Rate of the grid (Hz); the grid starts at ``time[0]`` and ends at or before
        ``time[-1]``.
    max_gap_ms : float, default=10
        Grid points strictly between two samples more than this apart (with 1 ns of
        slack) are NaN.

    Returns
    -------
    grid : ndarray of shape (n_grid,)
        Grid times (s).
    resampled : ndarray of shape (n_grid, n_channels)
    gaps : ndarray of int, shape (n_gaps,)
        Index ``i`` of each gap (between ``time[i]`` and ``time[i + 1]``).

    Examples
    --------
    >>> t = [0.0, 0.004, 0.010, 0.030, 0.031]
    >>> grid, x, gaps = resample_to_grid(t, [[0.0], [4.0], [10.0], [30.0], [31.0]])
    >>> grid.tolist(), x[:, 0].tolist(), gaps.tolist()
    ([0.0, 0.005, 0.01, 0.015, 0.02, 0.025, 0.03], [0.0, 5.0, 10.0, nan, nan, nan, 30.0], [2])
    """
    time = np.asarray(time, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if time.ndim != 1 or time.size < 2 or values.shape[:1] != time.shape:
        raise ValueError(
            f"time must be 1-D with at least 2 samples and values (n, n_channels) with the "
            f"same n; got {time.shape} and {values.shape}"
        )
    if not np.all(np.diff(time) > 0):
        raise ValueError("time must be strictly increasing")
    _check_positive(sampling_rate, "sampling_rate")
    _check_positive(max_gap_ms, "max_gap_ms")
    n_grid = math.floor((time[-1] - time[0]) * sampling_rate + 1e-9) + 1
    grid = time[0] + np.arange(n_grid) / sampling_rate
    left = np.clip(np.searchsorted(time, grid, side="right") - 1, 0, time.size - 2)
    step = time[left + 1] - time[left]
    weight = ((grid - time[left]) / step)[:, None]
    resampled = values[left] * (1.0 - weight) + values[left + 1] * weight
    is_gap = np.diff(time) > max_gap_ms / 1000.0 + 1e-9  # 1 ns of slack for rounding
    inside = is_gap[left] & (grid > time[left]) & (grid < time[left + 1])
    resampled[inside] = np.nan
    return grid, resampled, np.flatnonzero(is_gap)


def _check_positive(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) or not (
        0 < value < math.inf
    ):
        raise ValueError(f"{name} must be a number > 0, got {value!r}")
    return float(value)


# ----------------------------------------------------------------------------- reading


def is_rosbag(path) -> bool:
    """Whether ``path`` looks like a bag: a ``.bag`` file, a folder holding
    ``metadata.yaml`` (ROS 2), or a ``.db3`` / ``.mcap`` file inside such a folder.

    Examples
    --------
    >>> is_rosbag("run.bag"), is_rosbag("recordings/run1")
    (True, False)
    """
    path = Path(path)
    if path.suffix == ".bag":
        return True
    if path.suffix in (".db3", ".mcap"):
        return (path.parent / "metadata.yaml").is_file()
    return (path / "metadata.yaml").is_file()


def _bag_path(path) -> Path:
    """The path rosbags opens: the ``.bag`` file or the ROS 2 bag folder."""
    path = Path(path)
    if not path.exists():
        raise RosbagNotFoundError(path, "no such file or folder")
    if path.is_file() and path.suffix in (".db3", ".mcap") and is_rosbag(path):
        return path.parent
    if path.is_file() and path.suffix != ".bag":
        raise RosbagError(
            path, "not a ROS bag: a ROS 1 bag is a .bag file, a ROS 2 bag a folder holding "
                  "metadata.yaml"
        )
    if path.is_dir() and not is_rosbag(path):
        raise RosbagError(path, "not a ROS 2 bag: the folder holds no metadata.yaml")
    return path


def rosbag_topics(path) -> dict[str, str]:
    """The topics of a bag and their message types.

    Parameters
    ----------
    path : str or path-like
        A ROS 1 ``.bag`` file or a ROS 2 bag folder.

    Returns
    -------
    dict of str to str
        Topic name -> message type (``"mixed"`` for a topic of several types), sorted
        by name; the robot-state topics of :data:`STATE_LAYOUTS` types are the candidates
        for ``read_rosbag``'s ``state_topic``.

    Raises
    ------
    RosbagNotFoundError, RosbagError
        As :func:`read_rosbag`.

    Examples
    --------
    >>> import tempfile
    >>> t = 0.001 * np.arange(10)
    >>> z = np.zeros((10, 7))
    >>> run = Recording(time=t, tau_J=z, tau_J_d=z, q=z, q_d=z, dq=z, dq_d=z, tau_ext=z,
    ...                 sensor_time=np.empty(0), label="pvc")
    >>> bag = write_rosbag(run, Path(tempfile.mkdtemp()) / "run")
    >>> for topic, msgtype in rosbag_topics(bag).items():
    ...     print(topic, msgtype)
    /contact std_msgs/msg/Bool
    /franka_robot_state_broadcaster/robot_state franka_msgs/msg/FrankaRobotState
    """
    bag = _bag_path(path)
    reader = _open(bag)
    try:
        return {name: info.msgtype or "mixed" for name, info in sorted(reader.topics.items())}
    finally:
        reader.close()


def _read_errors() -> tuple[type[BaseException], ...]:
    """What rosbags (and the storage below it) raises for a damaged or foreign file."""
    from rosbags.highlevel import AnyReaderError
    from rosbags.rosbag1 import ReaderError as Reader1Error
    from rosbags.rosbag2 import ReaderError as Reader2Error
    from rosbags.serde import SerdeError
    from rosbags.typesys import TypesysError

    return (AnyReaderError, Reader1Error, Reader2Error, SerdeError, TypesysError,
            sqlite3.Error, struct.error, EOFError, UnicodeDecodeError, KeyError, IndexError,
            AssertionError)  # fmt: skip


def _open(bag: Path):
    """An open ``AnyReader`` on the bag (ROS 2 standard types for definition-less bags)."""
    from rosbags.highlevel import AnyReader

    Stores, get_typestore, _ = _typesys()
    try:
        reader = AnyReader([bag], default_typestore=get_typestore(Stores.LATEST))
        reader.open()
    except _read_errors() as error:
        raise RosbagError(bag, f"not a readable ROS bag: {_message(error)}") from None
    return reader


def _message(error: BaseException) -> str:
    return " ".join(str(error).split()) or type(error).__name__


def _connections(reader, bag: Path, topic: str, parameter: str):
    """The connections of ``topic`` (one message type), or a RosbagError naming the topics."""
    topics = reader.topics
    if topic not in topics:
        have = ", ".join(f"{name} ({info.msgtype})" for name, info in topics.items())
        raise RosbagError(bag, f"no topic {topic!r} ({parameter}); the bag has: "
                               f"{have or 'no topics'}")
    info = topics[topic]
    if info.msgtype is None:
        types = sorted({c.msgtype for c in info.connections})
        raise RosbagError(bag, f"topic {topic!r} ({parameter}) carries several types: {types}")
    if not info.msgcount:
        raise RosbagError(bag, f"topic {topic!r} ({parameter}) has no messages")
    return info.connections, info.msgtype, info.msgcount


def _deserializer(reader, bag: Path, connections, msgtype: str):
    """``(typestore, raw -> message)`` for a topic: the bag's own definitions (or the
    standard ones), else the first shipped definition of the type that reads the topic's
    first message (both FrankaRobotState forms are named alike)."""
    if msgtype in reader.typestore.fielddefs:
        stores = [reader.typestore]
    else:  # the shipped definitions, then the standard types (the bag carries others only)
        ros = 2 if reader.is2 else 1
        stores = [rosbag_typestore(s.name) for s in STATE_LAYOUTS
                  if s.msgtype == msgtype and s.definitions and s.ros == ros]
        Stores, get_typestore, _ = _typesys()
        standard = get_typestore(Stores.LATEST if reader.is2 else Stores.ROS1_NOETIC)
        stores += [standard] if msgtype in standard.fielddefs else []
    _, _, first = next(reader.messages(connections=connections))
    for store in stores:
        decode = store.deserialize_cdr if reader.is2 else store.deserialize_ros1
        try:
            decode(first, msgtype)
        except _read_errors() as error:
            if store is reader.typestore:
                raise RosbagError(bag, f"cannot read the first {msgtype} message with the "
                                       f"bag's definition: {_message(error)}") from None
            continue
        return store, decode
    shipped = [s.description for s in STATE_LAYOUTS if s.msgtype == msgtype and s.definitions]
    tried = (f"none of the shipped ones ({'; '.join(shipped)}) reads its messages" if shipped
             else "skcontact ships none")
    raise RosbagError(
        bag, f"unknown definitions: the bag carries no definition of {msgtype} and {tried}; "
             "record the bag with its message definitions (ROS 1, MCAP, or sqlite3 from "
             "ROS 2 Iron on)"
    )


def _choose_layout(bag: Path, topic: str, msgtype: str, store) -> StateLayout:
    """The field layout of ``msgtype``, or a RosbagError naming the missing fields."""
    candidates = [s for s in STATE_LAYOUTS if s.msgtype == msgtype]
    if not candidates:
        known = sorted({s.msgtype for s in STATE_LAYOUTS})
        raise RosbagError(
            bag, f"topic {topic!r} (state_topic) carries {msgtype}, not a robot state "
                 f"skcontact reads; supported types: {', '.join(known)}"
        )
    paths = _field_paths(store, msgtype)
    best = min(candidates, key=lambda s: len(s.missing(paths)))
    missing = best.missing(paths)
    if missing or best.stamp not in paths:
        needed = [best.fields.get(s) or s for s in missing]
        raise RosbagError(
            bag,
            f"{msgtype} on {topic!r} (state_topic) lacks the fields of {', '.join(missing)} "
            f"(looked for {', '.join(map(str, needed))}): the default features tau_J, "
            f"e = q_d - q and de = dq_d - dq need them; record the robot's full state "
            f"(e.g. {STATE_LAYOUTS[0].msgtype} or {STATE_LAYOUTS[2].msgtype})",
        )
    return best


def _state_messages(reader, bag: Path, topic: str, progress: bool):
    """Header stamps, bag times (int ns) and the signals (n, 7) of the state topic."""
    connections, msgtype, count = _connections(reader, bag, topic, "state_topic")
    store, decode = _deserializer(reader, bag, connections, msgtype)
    layout = _choose_layout(bag, topic, msgtype, store)
    paths = _field_paths(store, msgtype)
    read = {s: operator.attrgetter(p) for s, p in layout.fields.items() if p in paths}
    stamp_of = operator.attrgetter(layout.stamp)
    signals = {s: np.full((count, N_JOINTS), np.nan) for s in SIGNALS}
    stamps = np.zeros(count, dtype=np.int64)
    bag_time = np.zeros(count, dtype=np.int64)
    messages = reader.messages(connections=connections)
    messages = progress_bar(messages, count, f"reading {topic}", enabled=progress, unit="msg")
    k = 0
    for k, (_, timestamp, raw) in enumerate(messages):
        message = decode(raw, msgtype)
        stamp = stamp_of(message)
        stamps[k] = stamp.sec * _NS + stamp.nanosec
        bag_time[k] = timestamp
        for signal, get in read.items():
            value = get(message)
            if len(value) != N_JOINTS:
                raise RosbagError(
                    bag, f"message {k} of {topic!r}: {layout.fields[signal]} holds "
                         f"{len(value)} values, expected {N_JOINTS} (one per joint)"
                )
            signals[signal][k] = value
    n = k + 1
    missing = [s for s in SIGNALS if s not in read]
    return stamps[:n], bag_time[:n], {s: v[:n] for s, v in signals.items()}, layout, missing


def _contact_times(reader, bag: Path, topic: str) -> np.ndarray:
    """Bag times (int ns) of the contact topic's messages whose ``data`` is true."""
    connections, msgtype, _ = _connections(reader, bag, topic, "contact_topic")
    if msgtype != _CONTACT_TYPE:
        raise RosbagError(
            bag, f"topic {topic!r} (contact_topic) carries {msgtype}; expected "
                 f"{_CONTACT_TYPE} (true while the contact sensor is pressed)"
        )
    _, decode = _deserializer(reader, bag, connections, msgtype)
    messages = reader.messages(connections=connections)
    return np.array([ts for _, ts, raw in messages if decode(raw, msgtype).data], dtype=np.int64)


def _order(stamps: np.ndarray) -> tuple[np.ndarray, int, int]:
    """Indices that sort the stamps, first of each repeated stamp only; counts of
    out-of-order and repeated messages."""
    reordered = int(np.sum(stamps < np.maximum.accumulate(stamps)))
    order = np.argsort(stamps, kind="stable")
    keep = np.concatenate(([True], np.diff(stamps[order]) > 0))
    return order[keep], reordered, int(np.sum(~keep))


def _resample_state(bag, topic, stamps, bag_time, signals, sampling_rate, max_gap_ms):
    """Recording time, resampled signals, the report and the time origin (ns)."""
    zero = stamps == 0
    offset = int(np.median(bag_time[~zero] - stamps[~zero])) if np.any(~zero) else 0
    times = np.where(zero, bag_time - offset, stamps)
    order, reordered, repeated = _order(times)
    if order.size < 2:
        raise RosbagError(bag, f"topic {topic!r} (state_topic) has {order.size} message(s) "
                               "with distinct times; resampling needs at least 2")
    times = times[order]
    origin = int(times[0])
    time = (times - origin) / 1e9
    intervals = np.diff(times) / 1e6  # ms, from the integer stamps
    median = float(np.median(intervals))
    if median > max_gap_ms:
        raise RosbagError(
            bag, f"topic {topic!r} (state_topic) is published at {1000.0 / median:.4g} Hz "
                 f"(median interval {median:.3g} ms), slower than max_gap_ms={max_gap_ms:g} "
                 f"allows: publish the robot state at {sampling_rate:g} Hz or more (franka_ros: "
                 "franka_state_controller's publish_rate) or raise max_gap_ms"
        )
    stacked = np.concatenate([signals[s][order] for s in SIGNALS], axis=1)
    grid, resampled, gaps = resample_to_grid(time, stacked, sampling_rate=sampling_rate,
                                             max_gap_ms=max_gap_ms)
    flagged = np.isnan(resampled).all(axis=1)
    regular = intervals[np.diff(time) <= max_gap_ms / 1000.0 + 1e-9]  # as resample_to_grid
    report = ResampleReport(
        topic=topic, n_messages=int(stamps.size), n_samples=int(grid.size),
        sampling_rate=float(sampling_rate), median_rate=1000.0 / median,
        jitter_ms=float(regular.std()) if regular.size else 0.0,
        max_interval_ms=float(intervals.max()), max_gap_ms=float(max_gap_ms),
        gaps=tuple((float(time[i]), float(time[i + 1])) for i in gaps),
        n_flagged=int(flagged.sum()), n_repeated=repeated, n_reordered=reordered,
        n_bag_time=int(zero.sum()), clock_offset_ms=offset / 1e6,
    )  # fmt: skip
    columns = {s: resampled[:, i * N_JOINTS : (i + 1) * N_JOINTS] for i, s in enumerate(SIGNALS)}
    return grid, columns, report, origin, offset


def read_labels(path) -> tuple[np.ndarray, np.ndarray | None, list[str]]:
    """Read a labels CSV: a header, then one row per contact.

    Columns: ``onset`` (s, on the recording's time axis: seconds since the bag's first
    state message), optionally ``end`` (s) and ``label``; other columns are ignored.

    Returns
    -------
    onset, end : ndarray of shape (n_contacts,), end None without an ``end`` column
    labels : list of str
        The ``label`` column (empty without one).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
    ...     _ = f.write("onset,end,label\\n1.5,1.7,human\\n4.0,4.2,human\\n")
    >>> onset, end, labels = read_labels(f.name)
    >>> onset.tolist(), end.tolist(), labels
    ([1.5, 4.0], [1.7, 4.2], ['human', 'human'])
    """
    path = Path(path)
    if not path.is_file():
        raise RosbagNotFoundError(path, "no such labels file")
    try:
        rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
    except (UnicodeDecodeError, csv.Error) as error:
        raise RosbagError(path, f"not a CSV text file: {_message(error)}") from None
    columns = set(rows[0]) if rows else set()
    if "onset" not in columns:
        raise RosbagError(path, "a labels CSV needs a header with an 'onset' column (s) and "
                                "at least one row; optional columns: end, label")
    values = {}
    for column in ("onset", "end"):
        if column in columns:
            try:
                values[column] = np.array([float(row[column]) for row in rows])
            except (TypeError, ValueError):
                raise RosbagError(path, f"column {column!r} must hold numbers (s)") from None
    onset, end = values["onset"], values.get("end")
    if not np.all(np.isfinite(onset)) or (end is not None and not np.all(end >= onset)):
        raise RosbagError(path, "onsets must be finite and each end at or after its onset")
    labels = [str(row["label"]).strip() for row in rows] if "label" in columns else []
    return onset, end, labels


def _rows_from_labels(onset: np.ndarray, end: np.ndarray | None) -> np.ndarray:
    """Contact-sensor rows for labelled contacts: one per onset, or every
    :data:`LABEL_ROW_STEP` from onset to end."""
    if end is None:
        return np.sort(onset)
    pieces = [np.append(np.arange(a, b, LABEL_ROW_STEP), b) for a, b in zip(onset, end,
                                                                              strict=True)]
    return np.sort(np.concatenate(pieces)) if pieces else np.empty(0)


def _run_label(label, labels_file, labels: list[str]) -> str:
    given = sorted(set(labels) - {""})
    if label is None:
        if len(given) == 1:
            return given[0]
        raise ValueError(
            "label is required: what the robot touched in this run (e.g. 'human'); pass "
            "label=..., or a labels CSV whose 'label' column gives one"
            + (f" (the CSV gives several: {given}; a Recording is one run of one label)"
               if given else "")
        )
    if not isinstance(label, str) or not label:
        raise ValueError(f"label must be a non-empty string, got {label!r}")
    if given and given != [label]:
        raise RosbagError(labels_file, f"the 'label' column gives {given}, but label={label!r}")
    return label


def read_rosbag(
    path,
    *,
    state_topic: str,
    contact_topic: str | None = None,
    labels=None,
    label: str | None = None,
    sampling_rate: float = SAMPLING_RATE,
    max_gap_ms: float = MAX_GAP_MS,
    progress: bool = False,
) -> Recording:
    """Read one robot run from a ROS 1 or ROS 2 bag.

    Parameters
    ----------
    path : str or path-like
        A ROS 1 ``.bag`` file, or a ROS 2 bag folder (sqlite3 or MCAP storage; its
        ``.db3`` / ``.mcap`` file is accepted too).
    state_topic : str
        The robot-state topic, of a type of :data:`STATE_LAYOUTS` (e.g.
        ``/franka_state_controller/franka_states`` in ROS 1,
        ``/franka_robot_state_broadcaster/robot_state`` in ROS 2).
    contact_topic : str or None, default=None
        A ``std_msgs/msg/Bool`` topic, true while the contact sensor is pressed: its true
        messages become the recording's ``sensor_time`` rows.
    labels : str, path-like or None, default=None
        Instead of ``contact_topic``: a CSV of contact onsets (see :func:`read_labels`);
        each ``onset``-``end`` span becomes sensor rows every 1 ms, an onset without an
        end one row. Without either, the recording has no sensor rows (no contacts).
    label : str or None, default=None
        What the robot touched in this run; None takes the CSV's ``label`` column if it
        gives one label.
    sampling_rate : float, default=200
        Rate of the recording (Hz): the classifier's (:data:`SAMPLING_RATE`).
    max_gap_ms : float, default=10
        Longest interval between state messages that is interpolated across; grid samples
        inside a longer one are NaN (see the module's notes).
    progress : bool, default=False
        Show a progress bar (tqdm, on stderr) while reading the state messages.

    Returns
    -------
    Recording
        On the uniform grid, times in seconds since the first state message;
        ``source`` the bag path; ``meta`` holds ``bag``, ``state_topic``,
        ``state_type``, ``layout``, ``contact_topic``, ``labels``, ``time_origin_ns``
        (the first state message's time, ns since the epoch), ``missing_signals``
        (NaN signals the type lacks) and ``resample`` (:class:`ResampleReport`, as a
        dict: :meth:`ResampleReport.of`).

    Raises
    ------
    RosbagNotFoundError
        If the bag or the labels file does not exist.
    RosbagError
        If the bag cannot be read, a topic is missing (the message lists the bag's), the
        state type lacks a needed field or its definition is unknown, or the labels file
        is malformed (a :class:`ValueError`).
    ValueError
        If a parameter is invalid.
    ImportError
        If the ``rosbags`` library is not installed.

    Examples
    --------
    >>> import tempfile
    >>> t = 0.001 * np.arange(3000)                     # 3 s, published at 1 kHz
    >>> q = np.sin(t)[:, None] * np.ones(7)
    >>> z = np.zeros_like(q)
    >>> run = Recording(time=t, tau_J=z, tau_J_d=z, q=q, q_d=q + 0.01, dq=z, dq_d=z,
    ...                 tau_ext=z, sensor_time=np.arange(1.0, 1.2, 0.001), label="human")
    >>> bag = write_rosbag(run, Path(tempfile.mkdtemp()) / "run.bag", layout="franka_ros")
    >>> rec = read_rosbag(bag, state_topic="/franka_state_controller/franka_states",
    ...                   contact_topic="/contact", label="human")
    >>> rec.n_samples, rec.meta["layout"], bool(np.allclose(rec.e, 0.01))
    (600, 'franka_ros', True)
    >>> report = ResampleReport.of(rec)
    >>> report.n_messages, report.median_rate, report.gaps
    (3000, 1000.0, ())
    >>> try:
    ...     read_rosbag(bag, state_topic="/state", label="human")
    ... except RosbagError as error:
    ...     print(error.message.replace(", ", ",\\n"))
    no topic '/state' (state_topic); the bag has: /contact (std_msgs/msg/Bool),
    /franka_state_controller/franka_states (franka_msgs/msg/FrankaState)
    """
    _check_positive(sampling_rate, "sampling_rate")
    _check_positive(max_gap_ms, "max_gap_ms")
    if contact_topic is not None and labels is not None:
        raise ValueError("give contact_topic or labels, not both")
    bag = _bag_path(path)
    onset, end, csv_labels = read_labels(labels) if labels is not None else (None, None, [])
    label = _run_label(label, labels, csv_labels)
    reader = _open(bag)
    try:
        stamps, bag_time, signals, layout, missing = _state_messages(
            reader, bag, state_topic, progress)
        contacts = None if contact_topic is None else _contact_times(reader, bag, contact_topic)
        ros = 2 if reader.is2 else 1
    except _read_errors() as error:
        raise RosbagError(bag, f"damaged ROS bag: {_message(error)}") from None
    finally:
        reader.close()
    time, columns, report, origin, offset = _resample_state(
        bag, state_topic, stamps, bag_time, signals, sampling_rate, max_gap_ms)
    if contacts is not None:
        sensor_time = np.sort(contacts - offset - origin) / 1e9
    elif onset is not None:
        sensor_time = _rows_from_labels(onset, end)
    else:
        sensor_time = np.empty(0)
    meta = {
        "bag": str(bag), "ros": ros, "state_topic": state_topic, "state_type": layout.msgtype,
        "layout": layout.name, "contact_topic": contact_topic,
        "labels": None if labels is None else str(labels), "time_origin_ns": origin,
        "missing_signals": missing, "resample": report.to_dict(),
    }  # fmt: skip
    return Recording(time=time, **columns, sensor_time=sensor_time, label=label,
                     source=str(bag), meta=meta)


# ----------------------------------------------------------------------------- writing

#: Time origin of bags written from recordings that carry none (ns since the epoch:
#: 2023-11-14 22:13:20 UTC).
DEFAULT_TIME_ORIGIN_NS = 1_700_000_000 * _NS
#: Contact topic :func:`write_rosbag` writes by default.
DEFAULT_CONTACT_TOPIC = "/contact"
_STORAGES = ("sqlite3", "mcap")


def write_rosbag(
    recording: Recording,
    path,
    *,
    layout: str = "franka_ros2",
    storage: str = "sqlite3",
    state_topic: str | None = None,
    contact_topic: str | None = DEFAULT_CONTACT_TOPIC,
    latency_ms: float = 0.0,
    zero_stamps: bool = False,
    time_origin_ns: int | None = None,
) -> Path:
    """Write a recording as a bag that :func:`read_rosbag` reads: one state message per
    sample, at the sample's own time, and the contact sensor as ``std_msgs/msg/Bool``.

    To publish at another rate or with jitter and drops, give the recording those sample
    times (e.g. interpolated from another one); nothing is resampled here.

    Parameters
    ----------
    recording : Recording
        Samples to publish; its signals go into the layout's fields (fields the layout
        lacks are left out, the other fields of the message are zero).
    path : str or path-like
        A ``.bag`` file for the ROS 1 layout, else a ROS 2 bag folder; must not exist (its
        parent folders are created).
    layout : str, default="franka_ros2"
        A :attr:`StateLayout.name` of :data:`STATE_LAYOUTS`.
    storage : {"sqlite3", "mcap"}, default="sqlite3"
        Storage of a ROS 2 bag (ignored for ROS 1).
    state_topic : str or None, default=None
        None: the layout's default topic (:attr:`StateLayout.topic`).
    contact_topic : str or None, default="/contact"
        Bool topic: true at each of the recording's sensor rows, false at each sample
        out of contact; None writes none.
    latency_ms : float, default=0
        Bag (receive) time minus header stamp of every message.
    zero_stamps : bool, default=False
        Write zero header stamps (a publisher that leaves them unset): readers fall back
        to bag time.
    time_origin_ns : int or None, default=None
        ROS time (ns since the epoch) of the recording's time 0; None takes
        ``recording.meta["time_origin_ns"]`` (a recording :func:`read_rosbag` made), else
        :data:`DEFAULT_TIME_ORIGIN_NS`.

    Returns
    -------
    Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> t = np.arange(400) * 0.005                       # 2 s at 200 Hz
    >>> q = np.sin(t)[:, None] * np.ones(7)
    >>> z = np.zeros_like(q)
    >>> rec = Recording(time=t, tau_J=z + 1.0, tau_J_d=z, q=q, q_d=q + 0.01, dq=z, dq_d=z,
    ...                 tau_ext=z, sensor_time=np.arange(1.0, 1.2, 0.001), label="human")
    >>> bag = write_rosbag(rec, Path(tempfile.mkdtemp()) / "run", storage="mcap")
    >>> back = read_rosbag(bag, state_topic="/franka_robot_state_broadcaster/robot_state",
    ...                    contact_topic="/contact", label="human")
    >>> back.n_samples, bool(np.allclose(back.e, 0.01)), int(back.contact.sum())
    (400, True, 44)
    """
    spec = _layout_named(layout)
    if storage not in _STORAGES:
        raise ValueError(f"storage must be one of {_STORAGES}, got {storage!r}")
    path = Path(path)
    if path.exists():
        raise ValueError(f"{path} exists already: write_rosbag does not overwrite a bag")
    if spec.ros == 1 and path.suffix != ".bag":
        raise ValueError(f"a ROS 1 bag ({layout!r}) must be a .bag file, got {path}")
    origin = time_origin_ns if time_origin_ns is not None else recording.meta.get(
        "time_origin_ns", DEFAULT_TIME_ORIGIN_NS)
    latency = round(_check_latency(latency_ms) * 1e6)
    stamps = origin + np.rint(recording.time * 1e9).astype(np.int64)
    store = rosbag_typestore(layout)
    topic = state_topic or spec.topic
    path.parent.mkdir(parents=True, exist_ok=True)
    streams = [(topic, spec.msgtype, _state_stream(recording, spec, store, stamps, zero_stamps))]
    if contact_topic is not None:
        rows = origin + np.rint(recording.sensor_time * 1e9).astype(np.int64)
        streams.append((contact_topic, _CONTACT_TYPE, _contact_stream(
            store, spec.ros, rows, stamps[~recording.contact])))
    _write_streams(path, spec.ros, storage, store, streams, latency)
    return path


def _check_latency(value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
        0 <= value < math.inf
    ):
        raise ValueError(f"latency_ms must be a number >= 0, got {value!r}")
    return float(value)


def _default_message(store, msgtype: str):
    """A message of ``msgtype`` with every field zero, empty or false."""
    from rosbags.interfaces import Nodetype

    def value(kind, spec):
        if kind == Nodetype.BASE:
            return "" if spec[0] == "string" else (False if spec[0] == "bool" else 0)
        if kind == Nodetype.NAME:
            return _default_message(store, spec)
        (element_kind, element), length = spec
        if element_kind == Nodetype.BASE and element[0] != "string":
            return np.zeros(length if kind == Nodetype.ARRAY else 0, dtype=element[0])
        return [value(element_kind, element) for _ in range(length if kind == Nodetype.ARRAY
                                                            else 0)]

    fields = {name: value(kind, spec) for name, (kind, spec) in store.fielddefs[msgtype][1]}
    return store.types[msgtype](**fields)


def _state_stream(recording, spec: StateLayout, store, stamps, zero_stamps: bool):
    """``(stamp, serialized message)`` of every sample, in time order."""
    message = _default_message(store, spec.msgtype)
    targets = []
    for signal, path in spec.fields.items():
        if path is not None:
            parent, _, name = path.rpartition(".")
            owner = operator.attrgetter(parent)(message) if parent else message
            targets.append((owner, name, getattr(recording, signal)))
    joints = [f"panda_joint{j}" for j in range(1, N_JOINTS + 1)]
    for owner, name, _ in targets:
        if hasattr(owner, "name") and name in ("position", "velocity", "effort"):
            owner.name = joints  # a JointState
    header = operator.attrgetter(spec.stamp.rpartition(".")[0])(message)
    Time = store.types["builtin_interfaces/msg/Time"]
    serialize = store.serialize_ros1 if spec.ros == 1 else store.serialize_cdr
    for k, stamp in enumerate(stamps.tolist()):
        header.stamp = Time(sec=0, nanosec=0) if zero_stamps else Time(
            sec=stamp // _NS, nanosec=stamp % _NS)
        for owner, name, values in targets:
            setattr(owner, name, values[k])
        yield stamp, serialize(message, spec.msgtype)


def _contact_stream(store, ros: int, rows, released):
    """``(time, serialized Bool)``: true at the sensor rows, false at ``released``."""
    Bool = store.types[_CONTACT_TYPE]
    serialize = store.serialize_ros1 if ros == 1 else store.serialize_cdr
    pressed = serialize(Bool(data=True), _CONTACT_TYPE)
    free = serialize(Bool(data=False), _CONTACT_TYPE)
    times = np.concatenate([rows, released])
    data = np.concatenate([np.ones(rows.size, bool), np.zeros(released.size, bool)])
    order = np.argsort(times, kind="stable")
    for time, on in zip(times[order].tolist(), data[order].tolist(), strict=True):
        yield time, pressed if on else free


def _write_streams(path: Path, ros: int, storage: str, store, streams, latency: int) -> None:
    """Write the streams' messages, merged in time order, at bag time = time + latency."""
    import heapq

    if ros == 1:
        from rosbags.rosbag1 import Writer

        writer = Writer(path)
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer = Writer(path, version=9, storage_plugin=plugin)
    with writer:
        connections = [writer.add_connection(topic, msgtype, typestore=store)
                       for topic, msgtype, _ in streams]
        tagged = [_tag(stream, connection)
                  for (_, _, stream), connection in zip(streams, connections, strict=True)]
        for time, connection, data in heapq.merge(*tagged, key=operator.itemgetter(0)):
            writer.write(connection, time + latency, data)


def _tag(stream, connection):
    for time, data in stream:
        yield time, connection, data
