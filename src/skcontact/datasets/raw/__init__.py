"""Read and write the published raw layout (humanObjectDetectionDataset).

One recording is a folder holding three files:

``all_data.txt``
    ``franka_interface_msgs/RobotState`` messages dumped as text without a separator. Each
    message is 131 lines, ``header:`` first and ``is_fresh: True`` last; as the last line of
    one message runs into the first line of the next, the file repeats every 130 lines and,
    from the second block on, a block's line 0 reads ``is_fresh: Trueheader:``. Only these
    0-based lines of a block are read (and checked): 3 ``    secs: N``, 4 ``    nsecs: N``,
    25 ``tau_J: [7 floats]``, 26 ``tau_J_d``, 28 ``q``, 29 ``q_d``, 30 ``dq``, 31 ``dq_d``
    and 37 ``tau_ext_hat_filtered``. The file holds whole blocks, optionally followed by the
    last message's closing ``is_fresh: True`` line. Sample time is
    ``(secs mod 1e6) + nsecs / 1e9`` seconds.
``true_label.csv``
    Header ``time_sec,time_nsec,timestamp,DATA0`` and one row per contact-sensor reading,
    present only while the sensor is pressed. ``time_nsec`` is a *fraction of a second*;
    the row's time is ``(time_sec mod 1e6) + time_nsec``. All four fields must be numbers.
``meta.json``
    ``date``, ``contact_type`` (``soft``, ``hard`` or ``pvc_tube``; required), ``dynamic``,
    ``start_from_time`` (``-1`` for none), ``motion_filename`` and
    ``reference_duration_multiplier_lower`` / ``_upper`` (``null`` for the defaults).

A data set root holds the subsets ``rawData``, ``testData`` and ``testData/online``, each a
folder of recording folders; folders named ``_ignore`` are skipped.

Every problem with a file raises :class:`RecordingFormatError`, which names the file and,
where it applies, the 1-based line.
"""

from ..exceptions import RecordingFormatError
from ._layout import (
    ALL_DATA,
    BLOCK_LINES,
    CONTACT_TYPES,
    CSV_HEADER,
    LABELS,
    META,
    SECONDS_MODULUS,
    SUBSETS,
    TRUE_LABEL,
)
from ._read import read_dataset, read_recording
from ._write import write_recording

__all__ = [
    "ALL_DATA",
    "BLOCK_LINES",
    "CONTACT_TYPES",
    "CSV_HEADER",
    "LABELS",
    "META",
    "SECONDS_MODULUS",
    "SUBSETS",
    "TRUE_LABEL",
    "RecordingFormatError",
    "read_dataset",
    "read_recording",
    "write_recording",
]
