"""Evaluation of contact classifiers: per-contact scores, latency, voting, splits, plots.

Everything here scores *contacts* (one voted decision per contact), never windows, and
every split holds out whole recordings:

* :func:`evaluate_contacts` — accuracy, per-class precision / recall / F1, confusion matrix
  and decision latency of a fitted :class:`~skcontact.ContactClassifier`;
* :func:`per_class_table`, :func:`confusion_table` — the paper's tables from labels;
* :func:`model_time_ms`, :func:`decision_latency` — the time one window prediction takes,
  and the resulting decision latency ``offset + (N_p - 1) · stride + model time``;
* :func:`voting_table` — accuracy across voting rules and N_p from one pass of window
  predictions; :func:`revoted` — a fitted classifier with another voting rule, no refit;
* :func:`recording_cv`, :func:`recording_folds`, :func:`cross_validate_contacts` —
  cross-validation by recording;
* :func:`paper_grid` — the paper's preprocessing grid as ``set_params`` dictionaries;
* :func:`plot_confusion_matrix`, :func:`plot_preprocessing`, :func:`plot_voting` — the
  paper's figures (matplotlib is imported only when plotting).
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass

import numpy as np
import pandas as pd
import torch
from sklearn.metrics import accuracy_score, confusion_matrix, precision_recall_fscore_support
from sklearn.model_selection import StratifiedGroupKFold, cross_validate
from sklearn.utils.validation import check_is_fitted, column_or_1d

from ._validation import check_choice, check_int, check_series
from .voting import MajorityVote

#: The paper's voting comparison: hard and soft voting over N_p predictions.
PAPER_N_PREDICTIONS = (8, 10, 12, 15)
#: The paper's preprocessing grid: Δoffset (ms) and Δstep (samples).
PAPER_OFFSETS_MS = (5, 15, 25, 50, 75, 100)
PAPER_STEPS = (1, 4)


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


def _decision_window(clf, X) -> np.ndarray:
    """The first voting window of the first contact of ``X``, shape (1, C, L)."""
    return np.array(clf.decision_windows(np.asarray(X)[:1])[0, :1])


def model_time_ms(clf, X, n_repeats=50, warmup=5, threads=1) -> float:
    """Median wall time of one window prediction (batch of 1), in ms.

    This is ``Δ_model`` of the paper: the fitted estimator classifies a single window, as
    a streaming classifier does every ``stride`` samples. The estimator's
    ``predict_proba`` is timed when it has one, else ``predict``; torch runs with
    ``threads`` threads meanwhile (a real-time loop keeps to one core; on a busy machine
    several threads contend for it).

    Parameters
    ----------
    clf : fitted ContactClassifier
    X : array-like of shape (n_contacts, n_channels, n_timepoints)
        Contact segments; the first voting window of the first one is used.
    n_repeats : int, default=50
        Timed calls; the median is returned.
    warmup : int, default=5
        Untimed calls first (lazy initialisation, caches, JIT).
    threads : int or None, default=1
        torch threads during the measurement (restored afterwards); None leaves them.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import model_time_ms
    >>> X = np.zeros((4, 3, 100), dtype="float32"); y = ["a", "b", "a", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> model_time_ms(clf, X, n_repeats=5) < 100
    True
    """
    check_is_fitted(clf, "estimator_")
    n_repeats = check_int(n_repeats, "n_repeats", minimum=1)
    warmup = check_int(warmup, "warmup", minimum=0)
    window = _decision_window(clf, X)
    estimator = clf.estimator_
    method = getattr(estimator, "predict_proba", None) or estimator.predict
    previous = torch.get_num_threads()
    if threads is not None:
        torch.set_num_threads(check_int(threads, "threads", minimum=1))
    try:
        for _ in range(warmup):
            method(window)
        times = []
        for _ in range(n_repeats):
            start = time.perf_counter()
            method(window)
            times.append(time.perf_counter() - start)
    finally:
        torch.set_num_threads(previous)
    return float(np.median(times) * 1000.0)


def decision_latency(clf, X, n_repeats=50) -> dict:
    """Decision latency of a fitted contact classifier, split into data and model time.

    ``data_ms = offset_ms + (N_p - 1) · stride · 1000 / sampling_rate`` is the time after
    the onset at which the last voting window is complete; ``model_ms`` the measured time
    of one window prediction (:func:`model_time_ms`). The paper's estimate
    ``N_p · 3 · 5 ms + Δ_model`` counts a full stride per prediction instead.

    Returns
    -------
    dict
        ``data_ms``, ``model_ms`` and ``latency_ms`` (their sum).

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import decision_latency
    >>> X = np.zeros((4, 3, 100), dtype="float32"); y = ["a", "b", "a", "b"]
    >>> clf = ContactClassifier(estimator=DummyClassifier()).fit(X, y)
    >>> decision_latency(clf, X, n_repeats=3)["data_ms"]
    225.0
    """
    data_ms = clf.decision_latency_ms()
    model_ms = model_time_ms(clf, X, n_repeats=n_repeats)
    return {"data_ms": data_ms, "model_ms": model_ms, "latency_ms": data_ms + model_ms}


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


def recording_cv(n_splits=5, random_state=None) -> StratifiedGroupKFold:
    """Cross-validation splitter that holds out whole recordings, stratified by class.

    Pass the recording ids as ``groups`` to its ``split`` (or to
    :func:`cross_validate_contacts`, scikit-learn's ``cross_validate``,
    ``GridSearchCV.fit``).

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.evaluation import recording_cv
    >>> groups = np.repeat(np.arange(6), 3); y = np.repeat([0, 1, 0, 1, 0, 1], 3)
    >>> for train, test in recording_cv(3, random_state=0).split(groups, y, groups):
    ...     assert not set(groups[train]) & set(groups[test])
    """
    return StratifiedGroupKFold(
        n_splits=check_int(n_splits, "n_splits", minimum=2),
        shuffle=random_state is not None,
        random_state=random_state,
    )


def recording_folds(y, groups, n_splits=5, random_state=None) -> np.ndarray:
    """Fold number of each contact for :func:`recording_cv`'s folds, as one array.

    Tools that split without ``groups`` — sktime's ``evaluate`` calls ``cv.split(X)`` —
    still split by recording with ``PredefinedSplit(recording_folds(y, groups))``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.model_selection import PredefinedSplit
    >>> from skcontact.evaluation import recording_folds
    >>> groups = np.repeat(np.arange(6), 2); y = np.repeat([0, 1, 2, 0, 1, 2], 2)
    >>> folds = recording_folds(y, groups, n_splits=2, random_state=0)
    >>> all(len(set(folds[groups == g])) == 1 for g in groups)
    True
    >>> PredefinedSplit(folds).get_n_splits()
    2
    """
    y = column_or_1d(y)
    groups = column_or_1d(groups)
    folds = np.full(len(y), -1)
    splitter = recording_cv(n_splits, random_state)
    for fold, (_, test) in enumerate(splitter.split(np.zeros(len(y)), y, groups)):
        folds[test] = fold
    return folds


def cross_validate_contacts(
    clf, X, y, groups, *, cv=5, scoring="accuracy", random_state=None, n_jobs=None
) -> pd.DataFrame:
    """Cross-validate a contact classifier with folds that hold out whole recordings.

    Each fold's ``fit`` receives the training recordings' ids as ``groups`` too, so a
    network's early-stopping split also holds out recordings.

    Parameters
    ----------
    clf : ContactClassifier (unfitted)
    X, y : contact segments and labels
    groups : array-like of shape (n_contacts,)
        Recording id of each contact (required: splits are by recording).
    cv : int or splitter, default=5
        Number of folds (:func:`recording_cv`) or a group-aware splitter.
    scoring : str or callable, default="accuracy"
    random_state : int or None
        Shuffles the recordings before building folds (with an int ``cv``).
    n_jobs : int or None

    Returns
    -------
    DataFrame
        One row per fold: ``test_score``, ``fit_time``, ``score_time``.

    Examples
    --------
    >>> import numpy as np
    >>> from sklearn.dummy import DummyClassifier
    >>> from skcontact import ContactClassifier
    >>> from skcontact.evaluation import cross_validate_contacts
    >>> X = np.zeros((12, 3, 100), dtype="float32")
    >>> y = np.repeat(["a", "b"], 6); groups = np.repeat(np.arange(6), 2)
    >>> scores = cross_validate_contacts(ContactClassifier(estimator=DummyClassifier()),
    ...                                  X, y, groups, cv=3)
    >>> len(scores), scores.test_score.between(0, 1).all()
    (3, np.True_)
    """
    if groups is None:
        raise ValueError("groups (the recording of each contact) is required: contacts of "
                         "one recording must not land on both sides of a split")
    groups = column_or_1d(groups)
    splitter = recording_cv(cv, random_state) if isinstance(cv, int) else cv
    result = cross_validate(
        clf, X, y, groups=groups, cv=splitter, scoring=scoring, n_jobs=n_jobs,
        params={"groups": groups},
    )
    return pd.DataFrame(result)


def paper_grid(offsets_ms=PAPER_OFFSETS_MS, steps=PAPER_STEPS, fixed=True) -> list[dict]:
    """The paper's preprocessing grid as ``ContactClassifier.set_params`` dictionaries.

    Fixed windows at every Δoffset (Δstep does not apply to them), then sliding windows at
    every Δoffset × Δstep: 6 + 12 = 18 configurations for the paper's values.

    Examples
    --------
    >>> from skcontact.evaluation import paper_grid
    >>> grid = paper_grid(offsets_ms=(15,), steps=(1, 4))
    >>> [sorted(p.items()) for p in grid][0]
    [('windows__mode', 'fixed'), ('windows__offset_ms', 15)]
    >>> len(paper_grid())
    18
    """
    grid = []
    if fixed:
        grid += [{"windows__mode": "fixed", "windows__offset_ms": o} for o in offsets_ms]
    grid += [
        {"windows__mode": "sliding", "windows__offset_ms": o, "windows__step": s}
        for s in steps
        for o in offsets_ms
    ]
    return grid


# -- plots ------------------------------------------------------------------------------
def _axes(ax, figsize):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=figsize, layout="constrained")
    return ax


def plot_confusion_matrix(confusion: pd.DataFrame, *, normalize=True, ax=None, title=None):
    """Draw a confusion matrix (from :func:`confusion_table`) as an annotated heat map.

    Parameters
    ----------
    confusion : DataFrame
        Counts, rows true class, columns predicted class.
    normalize : bool, default=True
        Colour by the fraction of each true class; cells show count and percentage.
    ax : matplotlib Axes or None
    title : str or None

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> from skcontact.evaluation import confusion_table, plot_confusion_matrix
    >>> ax = plot_confusion_matrix(confusion_table(["a", "b", "b"], ["a", "b", "a"]))
    >>> ax.get_xlabel()
    'predicted'
    """
    ax = _axes(ax, (4.2, 3.6))
    counts = confusion.to_numpy(dtype=float)
    totals = counts.sum(axis=1, keepdims=True)
    share = np.divide(counts, totals, out=np.zeros_like(counts), where=totals > 0)
    image = ax.imshow(share if normalize else counts, cmap="Blues",
                      vmin=0, vmax=1 if normalize else None)
    for i in range(counts.shape[0]):
        for j in range(counts.shape[1]):
            text = f"{counts[i, j]:g}\n{share[i, j]:.0%}" if normalize else f"{counts[i, j]:g}"
            dark = (share if normalize else counts / max(counts.max(), 1))[i, j] > 0.5
            ax.text(j, i, text, ha="center", va="center", fontsize=9,
                    color="white" if dark else "black")
    ax.set_xticks(range(counts.shape[1]), [str(c) for c in confusion.columns])
    ax.set_yticks(range(counts.shape[0]), [str(c) for c in confusion.index])
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    ax.figure.colorbar(image, ax=ax, fraction=0.046)
    if title:
        ax.set_title(title)
    return ax


def _mean_spread(frame: pd.DataFrame, keys: list[str], value: str) -> pd.DataFrame:
    grouped = frame.groupby(keys, dropna=False, sort=True)[value]
    return pd.DataFrame({"mean": grouped.mean(), "std": grouped.std(ddof=0)}).reset_index()


def plot_preprocessing(results: pd.DataFrame, *, value="accuracy", ax=None, title=None):
    """Accuracy across preprocessing parameters, like the paper's per-model figure.

    One line per window scheme — fixed, sliding Δstep = 1, sliding Δstep = 4 … — over
    Δoffset; with several rows per configuration (seeds) the line is their mean and the
    error bars their standard deviation.

    Parameters
    ----------
    results : DataFrame
        Columns ``mode`` ("fixed"/"sliding"), ``offset_ms``, ``step`` (ignored for fixed)
        and ``value``.
    value : str, default="accuracy"
    ax : matplotlib Axes or None
    title : str or None

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import pandas as pd
    >>> from skcontact.evaluation import plot_preprocessing
    >>> results = pd.DataFrame({"mode": ["fixed", "sliding", "sliding"],
    ...                         "offset_ms": [15, 15, 15], "step": [None, 1, 4],
    ...                         "accuracy": [0.6, 0.8, 0.75]})
    >>> [t.get_text() for t in plot_preprocessing(results).get_legend().get_texts()]
    ['fixed', 'sliding, Δstep = 1', 'sliding, Δstep = 4']
    """
    ax = _axes(ax, (5.0, 3.4))
    frame = results.copy()
    frame["scheme"] = [
        "fixed" if mode == "fixed" else f"sliding, Δstep = {int(step)}"
        for mode, step in zip(frame["mode"], frame["step"], strict=True)
    ]
    summary = _mean_spread(frame, ["scheme", "offset_ms"], value)
    for scheme, rows in summary.groupby("scheme", sort=True):
        ax.errorbar(rows["offset_ms"], rows["mean"], yerr=rows["std"].fillna(0.0),
                    marker="o", capsize=3, linestyle="--" if scheme == "fixed" else "-",
                    label=scheme)
    ax.set_xlabel("Δoffset (ms)")
    ax.set_ylabel(value)
    ax.set_xticks(sorted(frame["offset_ms"].unique()))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return ax


def plot_voting(results: pd.DataFrame, *, value="accuracy", ax=None, title=None):
    """Accuracy across voting parameters: soft (SV) and hard (HV) voting over N_p.

    Parameters
    ----------
    results : DataFrame
        Columns ``kind``, ``n_predictions``, ``value`` and optionally ``model`` (one line
        per model and rule); several rows per point (seeds) give mean and std error bars.
    value : str, default="accuracy"
    ax : matplotlib Axes or None
    title : str or None

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import pandas as pd
    >>> from skcontact.evaluation import plot_voting
    >>> results = pd.DataFrame({"kind": ["hard", "hard", "soft", "soft"],
    ...                         "n_predictions": [8, 15, 8, 15],
    ...                         "accuracy": [0.8, 0.85, 0.78, 0.84]})
    >>> [t.get_text() for t in plot_voting(results).get_legend().get_texts()]
    ['HV', 'SV']
    """
    ax = _axes(ax, (5.0, 3.4))
    frame = results.copy()
    if "model" not in frame:
        frame["model"] = ""
    summary = _mean_spread(frame, ["model", "kind", "n_predictions"], value)
    colours = {}
    for (model, kind), rows in summary.groupby(["model", "kind"], sort=True):
        colour = colours.setdefault(model, f"C{len(colours)}")
        rule = "HV" if kind == "hard" else "SV"
        ax.errorbar(rows["n_predictions"], rows["mean"], yerr=rows["std"].fillna(0.0),
                    marker="o" if kind == "hard" else "s", capsize=3, color=colour,
                    linestyle="-" if kind == "hard" else ":",
                    label=f"{model} {rule}".strip())
    ax.set_xlabel("N_p (predictions voted on)")
    ax.set_ylabel(value)
    ax.set_xticks(sorted(frame["n_predictions"].unique()))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    if title:
        ax.set_title(title)
    return ax
