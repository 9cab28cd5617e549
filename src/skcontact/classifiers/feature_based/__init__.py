"""Feature-based window classification: :class:`SummaryFeatures` (per-channel summary
statistics) before any scikit-learn classifier."""

from ._summary import SummaryFeatures

__all__ = ["SummaryFeatures"]
