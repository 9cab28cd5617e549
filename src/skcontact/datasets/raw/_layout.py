"""The published raw layout's format: file names, labels and the lines of a message block.

Reading (``_read.py``) and writing (``_write.py``) share these; the layout itself is
described in :mod:`skcontact.datasets.raw`.
"""

from __future__ import annotations

#: Label of each published ``contact_type``.
LABELS = {"soft": "human", "hard": "aluminium", "pvc_tube": "pvc"}

#: ``contact_type`` written for each label (the inverse of :data:`LABELS`).
CONTACT_TYPES = {"human": "soft", "aluminium": "hard", "pvc": "pvc_tube"}

#: Subsets of a published data set root, relative to it.
SUBSETS = ("rawData", "testData", "testData/online")

#: File of a recording folder holding the robot's messages.
ALL_DATA = "all_data.txt"
#: File of a recording folder holding the contact sensor's rows.
TRUE_LABEL = "true_label.csv"
#: File of a recording folder describing the recording.
META = "meta.json"
#: Header of ``true_label.csv``.
CSV_HEADER = ("time_sec", "time_nsec", "timestamp", "DATA0")
#: Folders of this name in a subset are skipped.
IGNORED_FOLDER = "_ignore"

#: Lines per repeating block of ``all_data.txt``.
BLOCK_LINES = 130
#: Time stamps are taken modulo this many seconds, as in the published code.
SECONDS_MODULUS = 1_000_000

#: (0-based line in a block, key prefix) of the integer lines that are read (the stamp), and
#: (line, signal, key prefix) of the float lines (the joint signals).
INT_LINES = ((3, b"    secs: "), (4, b"    nsecs: "))
FLOAT_LINES = (
    (25, "tau_J", b"tau_J: ["),
    (26, "tau_J_d", b"tau_J_d: ["),
    (28, "q", b"q: ["),
    (29, "q_d", b"q_d: ["),
    (30, "dq", b"dq: ["),
    (31, "dq_d", b"dq_d: ["),
    (37, "tau_ext", b"tau_ext_hat_filtered: ["),
)
#: The last line of a message (and, as the file has no separator, the start of the next).
CLOSING_LINE = b"is_fresh: True"
