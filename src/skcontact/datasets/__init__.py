"""Recordings, the published raw layout, contact extraction and the built-in data set."""

from .builtin import (
    ContactSetFileError,
    load_panda_contacts,
    panda_contacts_info,
    read_contact_set,
    write_contact_set,
)
from .channels import FEATURES, N_JOINTS, channel_names
from .contacts import SAMPLING_RATE, ContactSet, extract_contacts, sample_recordings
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
from .raw import (
    CONTACT_TYPES,
    LABELS,
    SUBSETS,
    RecordingFormatError,
    read_dataset,
    read_recording,
    write_recording,
)
from .recording import CLASSES, SIGNALS, Recording

__all__ = [
    "CLASSES",
    "CONTACT_TYPES",
    "FEATURES",
    "LABELS",
    "MATCH_TOLERANCE",
    "MAX_CONTACTS",
    "MAX_GAP",
    "N_JOINTS",
    "REFERENCE_BOUNDS",
    "SAMPLING_RATE",
    "SIGNALS",
    "SUBSETS",
    "ContactSet",
    "ContactSetFileError",
    "Recording",
    "RecordingFormatError",
    "channel_names",
    "contact_intervals",
    "contact_mask",
    "extract_contacts",
    "label_contacts",
    "load_panda_contacts",
    "onset_indices",
    "panda_contacts_info",
    "read_contact_set",
    "read_dataset",
    "read_recording",
    "sample_recordings",
    "select_contacts",
    "start_threshold",
    "write_contact_set",
    "write_recording",
]
