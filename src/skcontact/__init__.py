"""skcontact: tell what a robot arm touched from its proprioception.

The pipeline of the paper as scikit-learn estimators: :class:`ContactWindows` cuts windows
out of contact segments, a window-level network (:class:`LSTMClassifier`,
:class:`GRUClassifier`, :class:`ConvTranClassifier`) classifies them, :class:`MajorityVote`
aggregates a contact's predictions, and :class:`ContactClassifier` composes the three.
"""

from .classifier import ContactClassifier
from .networks import ConvTranClassifier, GRUClassifier, LSTMClassifier
from .persistence import load, save
from .voting import MajorityVote
from .windows import ContactWindows

__version__ = "0.1.0"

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
