"""Reading a robot run from a ROS 1 or ROS 2 bag: the topics, the messages, the recording."""

from __future__ import annotations

import operator
import sqlite3
import struct
from pathlib import Path

import numpy as np

from ...utils import progress_bar
from ..channels import N_JOINTS, SIGNALS
from ..contacts import SAMPLING_RATE
from ..exceptions import RosbagError, RosbagNotFoundError, one_line_message
from ..labels import read_labels, run_label, sensor_rows
from ..recording import Recording
from ..resample import MAX_GAP_MS, check_resampling, resample_messages
from ._layouts import (
    CONTACT_TYPE,
    STATE_LAYOUTS,
    StateLayout,
    field_paths,
    rosbag_typestore,
    typesys,
)

_NS = 1_000_000_000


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
    >>> from skcontact.testing import write_rosbag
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

    Stores, get_typestore, _ = typesys()
    try:
        reader = AnyReader([bag], default_typestore=get_typestore(Stores.LATEST))
        reader.open()
    except _read_errors() as error:
        raise RosbagError(bag, f"not a readable ROS bag: {one_line_message(error)}") from None
    return reader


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
        Stores, get_typestore, _ = typesys()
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
                                       f"bag's definition: {one_line_message(error)}") from None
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
    paths = field_paths(store, msgtype)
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
    paths = field_paths(store, msgtype)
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
    if msgtype != CONTACT_TYPE:
        raise RosbagError(
            bag, f"topic {topic!r} (contact_topic) carries {msgtype}; expected "
                 f"{CONTACT_TYPE} (true while the contact sensor is pressed)"
        )
    _, decode = _deserializer(reader, bag, connections, msgtype)
    messages = reader.messages(connections=connections)
    return np.array([ts for _, ts, raw in messages if decode(raw, msgtype).data], dtype=np.int64)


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
        Instead of ``contact_topic``: a CSV of contact onsets (see
        :func:`~skcontact.datasets.read_labels`); each ``onset``-``end`` span becomes
        sensor rows every 1 ms, an onset without an end one row. Without either, the
        recording has no sensor rows (no contacts).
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
        (NaN signals the type lacks) and ``resample`` (:class:`~skcontact.datasets.ResampleReport`,
        as a dict: :meth:`~skcontact.datasets.ResampleReport.of`).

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
    >>> from skcontact.testing import write_rosbag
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
    >>> from skcontact.datasets import ResampleReport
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
    check_resampling(sampling_rate, max_gap_ms)
    if contact_topic is not None and labels is not None:
        raise ValueError("give contact_topic or labels, not both")
    bag = _bag_path(path)
    onset, end, csv_labels = read_labels(labels) if labels is not None else (None, None, [])
    label = run_label(label, labels, csv_labels)
    reader = _open(bag)
    try:
        stamps, bag_time, signals, layout, missing = _state_messages(
            reader, bag, state_topic, progress)
        contacts = None if contact_topic is None else _contact_times(reader, bag, contact_topic)
        ros = 2 if reader.is2 else 1
    except _read_errors() as error:
        raise RosbagError(bag, f"damaged ROS bag: {one_line_message(error)}") from None
    finally:
        reader.close()
    time, columns, report, origin, offset = resample_messages(
        bag, state_topic, stamps, bag_time, signals, sampling_rate=sampling_rate,
        max_gap_ms=max_gap_ms)
    if contacts is not None:
        sensor_time = np.sort(contacts - offset - origin) / 1e9
    elif onset is not None:
        sensor_time = sensor_rows(onset, end)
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
