"""Every figure of the package (matplotlib, optional): contact signals around the onset by
class, and the paper's figures — confusion matrix, accuracy over preprocessing and voting."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..datasets.channels import N_JOINTS, feature_channels

#: Colour of each of the paper's classes; other labels get matplotlib's cycle.
CLASS_COLOURS = {"human": "tab:green", "pvc": "tab:blue", "aluminium": "tab:red"}


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError(
            'plotting needs matplotlib: pip install ".[plot]"'
        ) from error
    return plt


def plot_contacts(contacts, *, features=None, window_ms=(-185, 15), baseline_ms=-15,
                  xlim_ms=(-100, 300), example=0, figsize=(14, 7)):
    """Signals around the contact onset, by class, as engineers inspect such data.

    Top row: every joint of one example contact per class. Bottom row: per class, the
    median and quartiles over contacts of the size of the change since ``baseline_ms``
    (Euclidean norm over the 7 joints) — how fast and how far each object stops the arm,
    independent of the direction of the motion.

    Parameters
    ----------
    contacts : ContactSet
        Contact segments (e.g. :func:`~skcontact.datasets.load_panda_contacts`).
    features : sequence of str or None
        Feature blocks to show (default: all of ``contacts.features``).
    window_ms : (float, float) or None
        Shade this span (ms from onset), e.g. the paper's window at Δoffset = 15 ms.
    baseline_ms : float
        Time (ms from onset) the change in the bottom row is measured from.
    xlim_ms : (float, float)
        Time axis limits in ms from onset.
    example : int
        Which contact of each class the top row shows (its index within the class).
    figsize : (float, float)

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from skcontact.datasets import load_panda_contacts
    >>> fig = plot_contacts(load_panda_contacts("test"))
    >>> len(fig.axes)
    6
    """
    plt = _pyplot()
    features = tuple(contacts.features if features is None else features)
    unknown = set(features) - set(contacts.features)
    if unknown:
        raise ValueError(
            f"features {sorted(unknown)} are not in the contact set's {contacts.features}"
        )
    if len(contacts) == 0:
        raise ValueError("contacts is empty: nothing to plot")
    period = 1000.0 / contacts.sampling_rate
    onset = contacts.onset_index
    t = (np.arange(contacts.X.shape[2]) - onset) * period
    base = onset + round(baseline_ms / period)
    if not 0 <= base < contacts.X.shape[2]:
        raise ValueError(f"baseline_ms={baseline_ms} lies outside the segments")
    labels = sorted(set(contacts.y))
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colours = {
        label: CLASS_COLOURS.get(label, cycle[i % len(cycle)]) for i, label in enumerate(labels)
    }
    fig, axes = plt.subplots(2, len(features), figsize=figsize, sharex=True, squeeze=False)
    for col, feature in enumerate(features):
        channels = feature_channels(contacts.features, feature)
        for label in labels:
            members = np.flatnonzero(contacts.y == label)
            x = contacts.X[members, channels].astype(np.float64)
            chosen = x[min(example, len(x) - 1)]
            axes[0, col].plot(t, chosen.T, color=colours[label], lw=1, alpha=0.8)
            change = np.linalg.norm(x - x[:, :, base : base + 1], axis=1)
            q1, median, q3 = np.percentile(change, [25, 50, 75], axis=0)
            axes[1, col].plot(t, median, color=colours[label], label=f"{label} ({len(x)})")
            axes[1, col].fill_between(t, q1, q3, color=colours[label], alpha=0.2)
        axes[0, col].set_title(f"{feature}: one contact per class, {N_JOINTS} joints")
        axes[1, col].set_title(f"|change of {feature}| (median, quartiles)")
        axes[1, col].set_xlabel("time from onset (ms)")
        for ax in axes[:, col]:
            ax.axvline(0, color="k", lw=0.8)
            if window_ms is not None:
                ax.axvspan(*window_ms, color="0.9", zorder=0)
    axes[1, 0].legend(title="class (contacts)")
    axes[0, 0].set_xlim(*xlim_ms)
    fig.tight_layout()
    return fig


# -- the paper's figures ------------------------------------------------------------
def _axes(ax, figsize):
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=figsize, layout="constrained")
    return ax


def plot_confusion_matrix(confusion: pd.DataFrame, *, normalize=True, ax=None, title=None):
    """Draw a confusion matrix (:func:`skcontact.evaluation.confusion_table`) as a heat map.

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
    >>> from skcontact.evaluation import confusion_table
    >>> from skcontact.evaluation.plotting import plot_confusion_matrix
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
    >>> from skcontact.evaluation.plotting import plot_preprocessing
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
    >>> from skcontact.evaluation.plotting import plot_voting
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
