"""The torch modules of the networks (``nn.Module``): the recurrent classifiers and ConvTran.

Every module takes a batch of multivariate series ``(batch, n_channels, n_timepoints)``
and returns class logits ``(batch, n_classes)``; the skorch classifiers of
:mod:`skcontact.classifiers.deep_learning` wrap them. Importing this package loads torch.
"""

from ._convtran import ConvTranModule, RelativeAttention, tape_encoding
from ._recurrent import GRUModule, LSTMModule

__all__ = ["ConvTranModule", "GRUModule", "LSTMModule", "RelativeAttention", "tape_encoding"]
