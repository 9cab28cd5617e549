"""Recordings, the published raw layout, ROS bags and labels files, contact extraction, the
built-in data set and the simulated ones made on first use."""

from .builtin import (
    load_panda_contacts,
    panda_contacts_info,
    read_contact_set,
    write_contact_set,
)
from .channels import FEATURES, N_JOINTS, channel_names
from .contacts import SAMPLING_RATE, ContactSet, extract_contacts, sample_recordings
from .exceptions import (
    ContactSetFileError,
    RecordingFormatError,
    RosbagError,
    RosbagNotFoundError,
)
from .labelling import (
    MATCH_TOLERANCE,
    MAX_CONTACTS,
    MAX_GAP,
    REFERENCE_BOUNDS,
    contact_intervals,
    contact_mask,
    label_contacts,
    onset_indices,
    select_contacts,
    start_threshold,
)
from .labels import read_labels
from .raw import (
    CONTACT_TYPES,
    LABELS,
    SUBSETS,
    read_dataset,
    read_recording,
    write_recording,
)
from .recording import CLASSES, SIGNALS, Recording
from .resample import MAX_GAP_MS, ResampleReport, resample_to_grid
from .rosbag import STATE_LAYOUTS, StateLayout, is_rosbag, read_rosbag, rosbag_topics
from .simulated import (
    CACHE_ENV,
    load_simulated_contacts,
    simulated_cache_dir,
    simulated_fit_and_calibration,
)

__all__ = [
    "CACHE_ENV",
    "CLASSES",
    "CONTACT_TYPES",
    "FEATURES",
    "LABELS",
    "MATCH_TOLERANCE",
    "MAX_CONTACTS",
    "MAX_GAP",
    "MAX_GAP_MS",
    "N_JOINTS",
    "REFERENCE_BOUNDS",
    "SAMPLING_RATE",
    "SIGNALS",
    "STATE_LAYOUTS",
    "SUBSETS",
    "ContactSet",
    "ContactSetFileError",
    "Recording",
    "RecordingFormatError",
    "ResampleReport",
    "RosbagError",
    "RosbagNotFoundError",
    "StateLayout",
    "channel_names",
    "contact_intervals",
    "contact_mask",
    "extract_contacts",
    "is_rosbag",
    "label_contacts",
    "load_panda_contacts",
    "load_simulated_contacts",
    "onset_indices",
    "panda_contacts_info",
    "read_contact_set",
    "read_dataset",
    "read_labels",
    "read_recording",
    "read_rosbag",
    "resample_to_grid",
    "rosbag_topics",
    "sample_recordings",
    "select_contacts",
    "simulated_cache_dir",
    "simulated_fit_and_calibration",
    "start_threshold",
    "write_contact_set",
    "write_recording",
]
