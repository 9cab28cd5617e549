"""Risk control: decisions that carry a statement about how often they err.

* :mod:`~skcontact.safety.guarantee` — :class:`RecallGuarantee` and
  :func:`calibrate_threshold`: a calibrated lower bound on one class's recall ("never miss
  a human"), by Learn-then-Test over a fixed grid of thresholds with recordings as the
  unit; :func:`required_recordings` says how many calibration recordings a level needs;
* :mod:`~skcontact.safety.learn_then_test` — the Learn-then-Test arithmetic it shares
  with :class:`skcontact.cascade.ExitCascade`: recording-level risks
  (:func:`recording_risks`), Hoeffding-Bentkus p-values (:func:`risk_p_values`),
  fixed-sequence testing (:func:`fixed_sequence`) and the upper bound
  (:func:`risk_upper_bound`).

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
    recall_p_values,
    required_recordings,
)
from .learn_then_test import fixed_sequence, recording_risks, risk_p_values, risk_upper_bound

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
