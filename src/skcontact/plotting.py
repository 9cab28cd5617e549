"""Looking at contact data: signals around the onset, by class (matplotlib, optional)."""

from __future__ import annotations

import numpy as np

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
        start = 7 * contacts.features.index(feature)
        for label in labels:
            members = np.flatnonzero(contacts.y == label)
            x = contacts.X[members, start : start + 7].astype(np.float64)
            chosen = x[min(example, len(x) - 1)]
            axes[0, col].plot(t, chosen.T, color=colours[label], lw=1, alpha=0.8)
            change = np.linalg.norm(x - x[:, :, base : base + 1], axis=1)
            q1, median, q3 = np.percentile(change, [25, 50, 75], axis=0)
            axes[1, col].plot(t, median, color=colours[label], label=f"{label} ({len(x)})")
            axes[1, col].fill_between(t, q1, q3, color=colours[label], alpha=0.2)
        axes[0, col].set_title(f"{feature}: one contact per class, 7 joints")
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
