"""Helpers for users' tests and ours: robot runs as a ROS bag would hold them.

A pipeline that reads bags (:func:`~skcontact.datasets.read_rosbag`, ``skcontact replay
BAG``) is tested on bags made from a known :class:`~skcontact.datasets.Recording`:
:func:`as_published` gives the recording as a robot's state publisher sends it (at its
rate, with jitter in the message times and dropped messages), and :func:`write_rosbag`
writes it as a ROS 1 or ROS 2 bag of any :data:`~skcontact.datasets.STATE_LAYOUTS` type,
with the faults of a publisher's clock on request (a latency between header stamp and bag
time, zero stamps). Needs the ``ros`` extra (``pip install "skcontact[ros]"``) for writing.

Examples
--------
>>> import tempfile
>>> from pathlib import Path
>>> import numpy as np
>>> from skcontact.datasets import Recording, read_rosbag
>>> t = np.arange(200) * 0.005                            # 1 s at 200 Hz
>>> z = np.zeros((200, 7))
>>> run = Recording(time=t, tau_J=z, tau_J_d=z, q=z, q_d=z + 0.01, dq=z, dq_d=z, tau_ext=z,
...                 sensor_time=np.arange(0.5, 0.6, 0.001), label="human")
>>> sent = as_published(run, rate=1000.0, drop=(0.2, 30.0), random_state=0)
>>> bag = write_rosbag(sent, Path(tempfile.mkdtemp()) / "run", latency_ms=1.5)
>>> back = read_rosbag(bag, state_topic="/franka_robot_state_broadcaster/robot_state",
...                    contact_topic="/contact", label="human")
>>> back.meta["resample"]["n_flagged"] > 0, back.meta["resample"]["clock_offset_ms"]
(True, 1.5)
"""

from __future__ import annotations

import heapq
import math
import operator
from pathlib import Path

import numpy as np

from .datasets import N_JOINTS, SIGNALS, Recording
from .datasets.rosbag import CONTACT_TYPE, StateLayout, rosbag_typestore, state_layout

__all__ = ["DEFAULT_CONTACT_TOPIC", "DEFAULT_TIME_ORIGIN_NS", "as_published", "write_rosbag"]

_NS = 1_000_000_000


def as_published(recording: Recording, *, rate: float = 1000.0, jitter_ms: float = 0.1,
                 drop=None, random_state=0) -> Recording:
    """A recording as a robot's state publisher at ``rate`` sends it.

    The signals are interpolated linearly at the publisher's message times: every
    ``1 / rate`` s from the recording's first sample, each but the first and last moved
    uniformly by up to ``jitter_ms``, those within ``drop`` lost. The sensor rows, label,
    motion and setup are the recording's.

    Parameters
    ----------
    recording : Recording
        The run to publish.
    rate : float, default=1000
        Messages per second (Hz).
    jitter_ms : float, default=0.1
        Largest shift of a message time (ms).
    drop : (float, float) or None, default=None
        ``(start, length)``: the messages from ``start`` (s) for ``length`` (ms) are lost
        (a gap that reading flags); None loses none.
    random_state : int, numpy.random.Generator or None, default=0
        Seed of the jitter (None: a fresh one each call).

    Returns
    -------
    Recording
        At the message times.

    Examples
    --------
    >>> t = np.arange(201) * 0.005                        # 1 s at 200 Hz
    >>> z = np.zeros((201, 7))
    >>> run = Recording(time=t, tau_J=z, tau_J_d=z, q=z + t[:, None], q_d=z, dq=z, dq_d=z,
    ...                 tau_ext=z, sensor_time=np.empty(0), label="pvc")
    >>> sent = as_published(run, drop=(0.5, 20.0), random_state=0)
    >>> sent.n_samples, bool(np.all(np.diff(sent.time) > 0)), sent.label
    (980, True, 'pvc')
    >>> bool(np.allclose(sent.q[:, 0], sent.time))        # interpolated at the new times
    True
    """
    rng = np.random.default_rng(random_state)
    n = round((recording.time[-1] - recording.time[0]) * rate) + 1
    time = recording.time[0] + np.arange(n) / rate
    time[1:-1] += rng.uniform(-jitter_ms, jitter_ms, n - 2) / 1000.0
    if drop is not None:
        start, length = drop
        time = time[(time < start) | (time > start + length / 1000.0)]
    signals = {s: np.column_stack([np.interp(time, recording.time, x)
                                   for x in getattr(recording, s).T]) for s in SIGNALS}
    return Recording(time=time, **signals, sensor_time=recording.sensor_time,
                     label=recording.label, motion=recording.motion, setup=recording.setup)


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
    """Write a recording as a bag that :func:`~skcontact.datasets.read_rosbag` reads: one
    state message per sample, at the sample's own time, and the contact sensor as
    ``std_msgs/msg/Bool``.

    To publish at another rate or with jitter and drops, give the recording those sample
    times (:func:`as_published`); nothing is resampled here. ``latency_ms`` and
    ``zero_stamps`` make the faults of a publisher's clock.

    Parameters
    ----------
    recording : Recording
        Samples to publish; its signals go into the layout's fields (fields the layout
        lacks are left out, the other fields of the message are zero).
    path : str or path-like
        A ``.bag`` file for the ROS 1 layout, else a ROS 2 bag folder; must not exist (its
        parent folders are created).
    layout : str, default="franka_ros2"
        A :attr:`~skcontact.datasets.StateLayout.name` of
        :data:`~skcontact.datasets.STATE_LAYOUTS`.
    storage : {"sqlite3", "mcap"}, default="sqlite3"
        Storage of a ROS 2 bag (ignored for ROS 1).
    state_topic : str or None, default=None
        None: the layout's default topic (:attr:`~skcontact.datasets.StateLayout.topic`).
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
        ``recording.meta["time_origin_ns"]`` (a recording ``read_rosbag`` made), else
        :data:`DEFAULT_TIME_ORIGIN_NS`.

    Returns
    -------
    Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from skcontact.datasets import read_rosbag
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
    spec = state_layout(layout)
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
        streams.append((contact_topic, CONTACT_TYPE, _contact_stream(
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
    Bool = store.types[CONTACT_TYPE]
    serialize = store.serialize_ros1 if ros == 1 else store.serialize_cdr
    pressed = serialize(Bool(data=True), CONTACT_TYPE)
    free = serialize(Bool(data=False), CONTACT_TYPE)
    times = np.concatenate([rows, released])
    data = np.concatenate([np.ones(rows.size, bool), np.zeros(released.size, bool)])
    order = np.argsort(times, kind="stable")
    for time, on in zip(times[order].tolist(), data[order].tolist(), strict=True):
        yield time, pressed if on else free


def _write_streams(path: Path, ros: int, storage: str, store, streams, latency: int) -> None:
    """Write the streams' messages, merged in time order, at bag time = time + latency."""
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
