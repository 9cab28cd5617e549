"""Risk control: decisions that carry a statement about how often they err.

* :mod:`~skcontact.safety.guarantee` — :class:`RecallGuarantee` and
  :func:`calibrate_threshold`: a calibrated lower bound on one class's recall ("never miss
  a human"), by Learn-then-Test over a fixed grid of thresholds with recordings as the
  unit; :func:`required_recordings` says how many calibration recordings a level needs.

Examples
--------
>>> from skcontact.safety import required_recordings
>>> required_recordings(recall=0.9, confidence=0.9) > 0
True
"""

from .guarantee import (
    DEFAULT_THRESHOLDS,
    RecallCalibration,
    RecallGuarantee,
    calibrate_threshold,
    check_thresholds,
    fixed_sequence,
    recall_p_values,
    recording_risks,
    required_recordings,
    risk_p_values,
    risk_upper_bound,
)

__all__ = [
    "DEFAULT_THRESHOLDS",
    "RecallCalibration",
    "RecallGuarantee",
    "calibrate_threshold",
    "check_thresholds",
    "fixed_sequence",
    "recall_p_values",
    "recording_risks",
    "required_recordings",
    "risk_p_values",
    "risk_upper_bound",
]
