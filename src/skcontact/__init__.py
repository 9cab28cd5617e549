"""skcontact: tell what a robot arm touched from its proprioception.

The pipeline of the paper as scikit-learn estimators: :class:`ContactWindows` cuts windows
out of contact segments, a window-level network (:class:`LSTMClassifier`,
:class:`GRUClassifier`, :class:`ConvTranClassifier`) classifies them, :class:`MajorityVote`
aggregates a contact's predictions, and :class:`ContactClassifier` composes the three.

The names below are imported on first use, so that ``import skcontact`` (and the
command line's ``--help``) does not load torch and scikit-learn before they are needed.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

__version__ = "0.2.0"

#: public name -> module of the package that defines it
_SOURCES = {
    "ContactClassifier": "contact",
    "ContactWindows": "windows",
    "ConvTranClassifier": "classifiers.deep_learning",
    "GRUClassifier": "classifiers.deep_learning",
    "LSTMClassifier": "classifiers.deep_learning",
    "MajorityVote": "voting",
    "load": "deployment",
    "save": "deployment",
}

__all__ = [
    "ContactClassifier",
    "ContactWindows",
    "ConvTranClassifier",
    "GRUClassifier",
    "LSTMClassifier",
    "MajorityVote",
    "__version__",
    "load",
    "save",
]

if TYPE_CHECKING:  # static analysers and documentation tools see the plain imports
    from .classifiers.deep_learning import ConvTranClassifier, GRUClassifier, LSTMClassifier
    from .contact import ContactClassifier
    from .deployment import load, save
    from .voting import MajorityVote
    from .windows import ContactWindows


def __getattr__(name: str):
    if name not in _SOURCES:
        raise AttributeError(f"module 'skcontact' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_SOURCES[name]}", __name__), name)
    globals()[name] = value  # import once
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_SOURCES})
