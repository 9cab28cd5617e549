"""Evaluation of contact classifiers: per-contact scores, latency, model selection.

Everything here scores *contacts* (one voted decision per contact), never windows, and
every split holds out whole recordings. Every name is imported on first use, so that
``import skcontact.evaluation.statistics`` loads numpy and scipy only:

* :mod:`~skcontact.evaluation.metrics` — :func:`evaluate_contacts` (accuracy, per-class
  precision / recall / F1, confusion matrix, decision latency), :func:`per_class_table`,
  :func:`confusion_table`, :func:`voting_table` (accuracy across voting rules and N_p from
  one pass of window predictions), :func:`revoted`, :func:`max_n_predictions`;
* :mod:`~skcontact.evaluation.latency` — :func:`model_time_ms` (one window prediction),
  :func:`decision_latency` (``offset + (N_p - 1) · stride + model time``) and
  :func:`median_call_ms` (the median of repeated calls, how both time a call),
  :func:`streamed_compute` (every prediction's compute in a streaming replay);
* :mod:`~skcontact.evaluation.frontier` — accuracy at each decision time after the onset
  (:func:`truncated_predictions`, :func:`frontier_row` with recording-level intervals),
  and early deciders' accuracy, decision time and harmonic mean (:func:`early_summary`);
* :mod:`~skcontact.evaluation.exits` — :func:`calibrate_confidence`: the confidence exit
  of the earliest decisions that keep a target accuracy, chosen by grouped CV;
* :mod:`~skcontact.evaluation.shift` — distribution shift: :class:`LeaveOneMotionOut`
  (a splitter), :func:`motion_holdout` (fit without a motion, score it) and
  :func:`channel_shift` (how far a shift moves each channel; a drift check);
* :mod:`~skcontact.evaluation.model_selection` — :func:`recording_cv`,
  :class:`RepeatedRecordingCV`, :func:`recording_folds`, :func:`cv_splits`,
  :func:`cross_validate_contacts`: the one grouped cross-validation of the package (tuning
  uses it too).

The paper's constants and grid are in :mod:`skcontact.presets`, the figures in
:mod:`skcontact.evaluation.plotting`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..utils import lazy_exports

__all__ = [
    "CONFIDENCE_GRID",
    "DECISION_TIMES_MS",
    "HORIZON_MS",
    "ContactEvaluation",
    "ExitCalibration",
    "LeaveOneMotionOut",
    "MotionHoldout",
    "RepeatedRecordingCV",
    "StreamedCompute",
    "calibrate_confidence",
    "channel_shift",
    "check_contact_arrays",
    "choose_per_decision_time",
    "confusion_table",
    "cross_validate_contacts",
    "cv_splits",
    "decision_latency",
    "early_summary",
    "evaluate_contacts",
    "frontier_row",
    "harmonic_mean",
    "max_n_predictions",
    "median_call_ms",
    "model_time_ms",
    "motion_holdout",
    "per_class_recall",
    "per_class_table",
    "recording_cv",
    "recording_folds",
    "revoted",
    "streamed_compute",
    "truncated_predictions",
    "voting_table",
]

if TYPE_CHECKING:  # static analysers and documentation tools see the plain imports
    from .exits import CONFIDENCE_GRID, ExitCalibration, calibrate_confidence
    from .frontier import (
        DECISION_TIMES_MS,
        HORIZON_MS,
        choose_per_decision_time,
        early_summary,
        frontier_row,
        harmonic_mean,
        per_class_recall,
        truncated_predictions,
    )
    from .latency import (
        StreamedCompute,
        decision_latency,
        median_call_ms,
        model_time_ms,
        streamed_compute,
    )
    from .metrics import (
        ContactEvaluation,
        confusion_table,
        evaluate_contacts,
        max_n_predictions,
        per_class_table,
        revoted,
        voting_table,
    )
    from .model_selection import (
        RepeatedRecordingCV,
        check_contact_arrays,
        cross_validate_contacts,
        cv_splits,
        recording_cv,
        recording_folds,
    )
    from .shift import LeaveOneMotionOut, MotionHoldout, channel_shift, motion_holdout

#: public name -> module of this package that defines it
_SOURCES = {
    **dict.fromkeys(("CONFIDENCE_GRID", "ExitCalibration", "calibrate_confidence"), ".exits"),
    **dict.fromkeys(("DECISION_TIMES_MS", "HORIZON_MS", "choose_per_decision_time",
                     "early_summary", "frontier_row", "harmonic_mean", "per_class_recall",
                     "truncated_predictions"), ".frontier"),
    **dict.fromkeys(("StreamedCompute", "decision_latency", "median_call_ms", "model_time_ms",
                     "streamed_compute"), ".latency"),
    **dict.fromkeys(("ContactEvaluation", "confusion_table", "evaluate_contacts",
                     "max_n_predictions", "per_class_table", "revoted", "voting_table"),
                    ".metrics"),
    **dict.fromkeys(("RepeatedRecordingCV", "check_contact_arrays", "cross_validate_contacts",
                     "cv_splits", "recording_cv", "recording_folds"), ".model_selection"),
    **dict.fromkeys(("LeaveOneMotionOut", "MotionHoldout", "channel_shift", "motion_holdout"),
                    ".shift"),
}

__getattr__, __dir__ = lazy_exports(__name__, _SOURCES)
