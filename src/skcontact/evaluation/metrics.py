"""Scores of contact classifiers: per-contact accuracy, per-class tables, voting rules."""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.metrics import accuracy_score, confusion_matrix, precision_recall_fscore_support
from sklearn.utils.validation import check_is_fitted, column_or_1d

from ..utils import check_choice, check_int, check_series
from ..voting import PAPER_N_PREDICTIONS, MajorityVote
from .latency import decision_latency


def _labels(y_true, y_pred, labels):
    y_true = column_or_1d(y_true)
    y_pred = column_or_1d(y_pred)
    if len(y_true) != len(y_pred):
        raise ValueError(
            f"y_true holds {len(y_true)} labels but y_pred holds {len(y_pred)}"
        )
    if labels is None:
        labels = np.unique(np.concatenate([y_true, y_pred]))
    return y_true, y_pred, np.asarray(labels)


def per_class_table(y_true, y_pred, labels=None) -> pd.DataFrame:
    """Precision, recall, F1 and support per class (the paper's per-class table).

    Parameters
    ----------
    y_true, y_pred : array-like of shape (n_contacts,)
        True and predicted contact labels.
    labels : array-like or None
        Classes, in column order; None: the sorted labels present in either.

    Returns
    -------
    DataFrame
        Rows ``precision``, ``recall``, ``f1``, ``support``; one column per class. A class
        never predicted has precision 0 (scikit-learn's ``zero_division=0``).

    Examples
    --------
    >>> from skcontact.evaluation import per_class_table
    >>> per_class_table(["a", "a", "b", "b"], ["a", "b", "b", "b"]).round(2)
                  a     b
    precision  1.00  0.67
    recall     0.50  1.00
    f1         0.67  0.80
    support    2.00  2.00
    """
    y_true, y_pred, labels = _labels(y_true, y_pred, labels)
    precision, recall, f1, support = precision_recall_fscore_support(
        y_true, y_pred, labels=labels, zero_division=0
    )
    return pd.DataFrame(
        [precision, recall, f1, support.astype(float)],
        index=["precision", "recall", "f1", "support"],
        columns=pd.Index(labels),
    )


def confusion_table(y_true, y_pred, labels=None, normalize=None) -> pd.DataFrame:
    """Confusion matrix with labelled axes: rows true class, columns predicted class.

    Parameters
    ----------
    y_true, y_pred : array-like of shape (n_contacts,)
    labels : array-like or None
        Classes in row/column order; None: sorted labels present in either.
    normalize : {None, "true", "pred", "all"}
        Counts, or fractions of each true class (rows), predicted class or all contacts.

    Examples
    --------
    >>> from skcontact.evaluation import confusion_table
    >>> confusion_table(["a", "a", "b"], ["a", "b", "b"])  # doctest: +NORMALIZE_WHITESPACE
    predicted  a  b
    true
    a          1  1
    b          0  1
    """
    y_true, y_pred, labels = _labels(y_true, y_pred, labels)
    if normalize is not None:
        check_choice(normalize, "normalize", ("true", "pred", "all"))
    matrix = confusion_matrix(y_true, y_pred, labels=labels, normalize=normalize)
    return pd.DataFrame(
        matrix,
        index=pd.Index(labels, name="true"),
        columns=pd.Index(labels, name="predicted"),
    )


@dataclass
class ContactEvaluation:
    """Scores of a contact classifier on a set of contacts (see :func:`evaluate_contacts`).

    Attributes
    ----------
    accuracy : float
        Fraction of contacts whose voted label is right.
    per_class : DataFrame
        :func:`per_class_table`.
    confusion : DataFrame
        :func:`confusion_table` (counts).
    latency : dict
        :func:`decision_latency` (None when not measured).
    n_contacts : int

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import evaluate_contacts
    >>> X = np.zeros((6, 3, 100), dtype="float32"); y = ["a", "a", "a", "a", "b", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> report = evaluate_contacts(clf, X, y, measure_latency=False)
    >>> round(report.accuracy, 3), report.n_contacts, report.latency
    (0.667, 6, None)
    >>> report.confusion.to_numpy().tolist()              # rows: true, columns: predicted
    [[4, 0], [2, 0]]
    """

    accuracy: float
    per_class: pd.DataFrame
    confusion: pd.DataFrame
    latency: dict | None
    n_contacts: int


def evaluate_contacts(clf, X, y, *, measure_latency=True, n_repeats=50) -> ContactEvaluation:
    """Score a fitted contact classifier on held-out contacts.

    Parameters
    ----------
    clf : fitted ContactClassifier
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
    y : array-like of shape (n_contacts,)
    measure_latency : bool, default=True
        Also time one window prediction (:func:`decision_latency`).
    n_repeats : int, default=50
        Timed calls for the latency.

    Returns
    -------
    ContactEvaluation

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import evaluate_contacts
    >>> X = np.zeros((4, 3, 100), dtype="float32"); y = ["a", "a", "a", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> result = evaluate_contacts(clf, X, y, measure_latency=False)
    >>> result.accuracy, result.confusion.loc["b", "a"]
    (0.75, np.int64(1))
    """
    y = column_or_1d(y)
    y_pred = clf.predict(X)
    labels = np.asarray(clf.classes_)
    return ContactEvaluation(
        accuracy=float(accuracy_score(y, y_pred)),
        per_class=per_class_table(y, y_pred, labels=labels),
        confusion=confusion_table(y, y_pred, labels=labels),
        latency=decision_latency(clf, X, n_repeats=n_repeats) if measure_latency else None,
        n_contacts=len(y),
    )


def max_n_predictions(clf, n_timepoints: int) -> int:
    """Largest N_p whose voting windows fit segments of ``n_timepoints`` (0 if none).

    With the onset at index 40 of 100-sample segments (60 samples after the onset), a
    stride of 3 and Δoffset = 100 ms (20 samples) this is 14: N_p = 15 would need data
    until 310 ms after the onset.

    Examples
    --------
    >>> from skcontact import ContactClassifier, ContactWindows
    >>> from skcontact.evaluation import max_n_predictions
    >>> max_n_predictions(ContactClassifier(windows=ContactWindows(offset_ms=100)), 100)
    14
    """
    if hasattr(clf, "decision_schedule_"):
        schedule = clf.decision_schedule_
    else:
        schedule = clf.component("windows").schedule(step=clf.component("vote").stride)
    return schedule.max_windows(n_timepoints)


def revoted(clf, kind=None, n_predictions=None):
    """A shallow copy of a fitted contact classifier that votes differently.

    Voting happens at inference only, so a fitted classifier can vote with another rule
    or N_p (same stride) without refitting; the copy shares the fitted windows and
    estimator with ``clf``, which is left unchanged.

    Parameters
    ----------
    clf : fitted ContactClassifier
    kind : {"hard", "soft"} or None
        None keeps ``clf.vote_.kind``.
    n_predictions : int or None
        None keeps ``clf.vote_.n_predictions``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import revoted
    >>> X = np.zeros((4, 3, 100), dtype="float32"); y = ["a", "b", "a", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> revoted(clf, "soft", 8).decision_latency_ms(), clf.decision_latency_ms()
    (120.0, 225.0)
    """
    check_is_fitted(clf, "vote_")
    copied = copy.copy(clf)
    copied.vote_ = MajorityVote(
        kind=clf.vote_.kind if kind is None else kind,
        n_predictions=clf.vote_.n_predictions if n_predictions is None else n_predictions,
        stride=clf.vote_.stride,
    ).fit()
    copied.decision_schedule_ = clf.decision_schedule_.with_windows(copied.vote_.n_predictions)
    return copied


def voting_table(
    clf, X, y, kinds=("hard", "soft"), n_predictions=PAPER_N_PREDICTIONS
) -> pd.DataFrame:
    """Contact accuracy of a fitted classifier under each voting rule and N_p.

    The window predictions are computed once, for the largest N_p, and every rule votes
    over the first N_p of them — what the fitted classifier would give with
    ``vote=MajorityVote(kind, N_p, stride)``, stride unchanged.

    Parameters
    ----------
    clf : fitted ContactClassifier
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
    y : array-like of shape (n_contacts,)
    kinds : tuple of {"hard", "soft"}
    n_predictions : tuple of int
        N_p values. Those whose windows do not fit the segments
        (:func:`max_n_predictions`) get accuracy NaN, and so does soft voting for an
        estimator without ``predict_proba``.

    Returns
    -------
    DataFrame
        Columns ``kind``, ``n_predictions``, ``accuracy``, ``data_latency_ms``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import voting_table
    >>> X = np.zeros((4, 3, 100), dtype="float32"); y = ["a", "a", "a", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> voting_table(clf, X, y, n_predictions=(8, 15)).accuracy.tolist()
    [0.75, 0.75, 0.75, 0.75]
    """
    check_is_fitted(clf, "vote_")
    kinds = [check_choice(kind, "kinds", ("hard", "soft")) for kind in kinds]
    counts = [check_int(n, "n_predictions", minimum=1) for n in n_predictions]
    X3, _, _ = check_series(X)
    y = column_or_1d(y)
    fits = max_n_predictions(clf, X3.shape[2])
    n_read = min(max(counts), fits)
    proba = None
    if n_read >= 1:
        proba = revoted(clf, "hard", n_read).predict_proba_windows(X3)
    has_proba = hasattr(clf.estimator_, "predict_proba")
    rows = []
    for kind in kinds:
        for n in counts:
            accuracy = np.nan
            if n <= fits and (kind == "hard" or has_proba):
                decided = MajorityVote(kind=kind, n_predictions=n).decide(proba[:, :n])
                accuracy = float(np.mean(clf.classes_[decided] == y))
            rows.append({
                "kind": kind, "n_predictions": n, "accuracy": accuracy,
                "data_latency_ms": float(clf.decision_schedule_.latency_ms(n)),
            })
    return pd.DataFrame(rows)
