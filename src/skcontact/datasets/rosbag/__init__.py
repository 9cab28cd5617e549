"""Read a robot run from a ROS 1 or ROS 2 bag into a :class:`~skcontact.datasets.Recording`.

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
flagged is in the recording's ``meta["resample"]``
(:class:`~skcontact.datasets.ResampleReport`; the resampling is
:mod:`skcontact.datasets.resample`'s).

``std_msgs/msg/Bool`` has no header: contact rows (the messages whose ``data`` is true)
are placed at their bag time, moved onto the header clock by the state topic's median
(bag time - header stamp).

The package holds the message layouts (``_layouts.py``) and the reading (``_read.py``);
the resampling onto the grid and the labels files are the modules
:mod:`skcontact.datasets.resample` and :mod:`skcontact.datasets.labels`, and a bag for a
test is written by :func:`skcontact.testing.write_rosbag`.
"""

from ..exceptions import RosbagError, RosbagNotFoundError
from ._layouts import (
    CONTACT_TYPE,
    REQUIRED_SIGNALS,
    STATE_LAYOUTS,
    StateLayout,
    rosbag_typestore,
    state_layout,
)
from ._read import is_rosbag, read_rosbag, rosbag_topics

__all__ = [
    "CONTACT_TYPE",
    "REQUIRED_SIGNALS",
    "STATE_LAYOUTS",
    "RosbagError",
    "RosbagNotFoundError",
    "StateLayout",
    "is_rosbag",
    "read_rosbag",
    "rosbag_topics",
    "rosbag_typestore",
    "state_layout",
]
