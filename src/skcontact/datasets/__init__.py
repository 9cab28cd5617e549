"""Recordings, the published raw layout, contact extraction and the built-in data set."""

from .labelling import contact_mask
from .recording import CLASSES, SIGNALS, Recording

__all__ = ["CLASSES", "SIGNALS", "Recording", "contact_mask"]
