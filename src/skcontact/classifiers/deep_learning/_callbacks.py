"""The networks' callbacks: early stopping that notes it stopped, a plain-text epoch log,
and the validation accuracy on skorch's encoded labels."""

from __future__ import annotations

import re
import sys

import numpy as np
from sklearn.metrics import accuracy_score
from skorch.callbacks import EarlyStopping, PrintLog


def encoded_accuracy(net, X, y):
    """Validation accuracy on skorch's internal (encoded) labels: the scoring of the
    networks' ``valid_acc`` column.

    Examples
    --------
    >>> import numpy as np
    >>> class Net:
    ...     def predict_proba(self, X):
    ...         return np.eye(2)[X]
    >>> float(encoded_accuracy(Net(), np.array([0, 1, 1]), np.array([0, 1, 0])))
    0.6666666666666666
    """
    return accuracy_score(np.asarray(y), net.predict_proba(X).argmax(axis=1))


class StopEarly(EarlyStopping):
    """skorch's :class:`~skorch.callbacks.EarlyStopping`, noting on the net that it ended
    the training (skorch stops by raising KeyboardInterrupt, like a user's Ctrl-C).

    Examples
    --------
    >>> StopEarly(patience=5).patience
    5
    """

    def on_train_begin(self, net, **kwargs):
        net.stopped_early_ = False
        return super().on_train_begin(net, **kwargs)

    def on_epoch_end(self, net, **kwargs):
        try:
            super().on_epoch_end(net, **kwargs)
        except KeyboardInterrupt:
            net.stopped_early_ = True
            raise


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


class EpochLog(PrintLog):
    """skorch's table of the losses per epoch, coloured only on a terminal: written to a
    file or a pipe it is plain text.

    Examples
    --------
    >>> EpochLog().floatfmt
    '.4f'
    """

    def format_row(self, row, key, color):
        text = super().format_row(row, key, color)
        return text if _is_terminal() else _ANSI.sub("", text)


def _is_terminal() -> bool:
    isatty = getattr(sys.stdout, "isatty", None)
    return bool(isatty and isatty())

