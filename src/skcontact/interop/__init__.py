"""sktime both ways: :class:`SktimeClassifier` (an sktime classifier as a window
classifier of the package) and :class:`AsSktimeClassifier` (a classifier of the package as
an sktime classifier).

Both need the ``sktime`` extra; ``AsSktimeClassifier`` derives from sktime's
``BaseClassifier`` and is imported on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..utils import lazy_exports
from ._from_sktime import SktimeClassifier, build_sktime

__all__ = ["AsSktimeClassifier", "SktimeClassifier", "build_sktime"]

if TYPE_CHECKING:  # static analysers and documentation tools see the plain import
    from ._to_sktime import AsSktimeClassifier

__getattr__, __dir__ = lazy_exports(__name__, {"AsSktimeClassifier": "._to_sktime"})
