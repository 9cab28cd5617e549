"""Feature-based window classification: :class:`SummaryFeatures` (per-channel summary
statistics) before any scikit-learn classifier."""

from ._summary import SummaryFeatures, build_summary

__all__ = ["SummaryFeatures", "build_summary"]
