"""Draw the documentation's figures: ``python docs/figures.py`` (needs matplotlib).

``docs/img/window_geometry.png``: where the windows of one contact lie relative to the
onset — one fixed window, the sliding training windows (Δoffset, Δstep, horizon) and the
voting windows read at prediction time (every ``stride`` samples, N_p of them), with the
decision latency. The geometry comes from :class:`skcontact.ContactWindows` and
:class:`skcontact.ContactClassifier` themselves, the signal from the built-in data set
(the mean joint-torque change of its human training contacts).

``docs/img/leakage.png`` and ``docs/snippets/leakage.md``: how much a window-level (or
contact-level) cross-validation overstates accuracy, against folds that hold out whole
recordings and against the held-out test recordings of the built-in data set. The
classifier is a 1-nearest-neighbour on the windows, the extreme case of memorising.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from skcontact import ContactClassifier, ContactWindows, MajorityVote

DOCS = Path(__file__).resolve().parent
IMG = DOCS / "img"
SNIPPETS = DOCS / "snippets"
PERIOD_MS = 5.0  # 200 Hz


def signal_trace():
    """Time (ms from onset) and the mean tau_J change of the built-in human contacts."""
    from skcontact.datasets import load_panda_contacts

    train = load_panda_contacts("train")
    human = train.X[train.y == "human"][:, :7].astype(np.float64)  # tau_J, joints 1-7
    human = human - human[:, :, train.onset_index - 1 : train.onset_index].mean(axis=0)
    mean = human.mean(axis=0)
    joint = int(np.abs(mean).max(axis=1).argmax())
    t = (np.arange(train.X.shape[2]) - train.onset_index) * PERIOD_MS
    return t, mean[joint], joint + 1


def draw_windows(ax, ends_ms, length_ms, y0, height, color, label):
    for k, end in enumerate(ends_ms):
        ax.broken_barh([(end - length_ms, length_ms)], (y0 + k * height, height * 0.8),
                       facecolor=color, edgecolor="white", linewidth=0.4,
                       alpha=0.85, label=label if k == 0 else None)


def window_geometry(path: Path, offset_ms=15, step=4, n_predictions=15, stride=3):
    windows = ContactWindows(offset_ms=offset_ms, step=step)
    length_ms = windows.length * PERIOD_MS
    horizon = windows.horizon_ms
    clf = ContactClassifier(windows=windows,
                            vote=MajorityVote(n_predictions=n_predictions, stride=stride))
    latency = clf.decision_latency_ms()
    sliding = windows.window_ends_ms()
    voting = offset_ms + np.arange(n_predictions) * stride * PERIOD_MS

    t, trace, joint = signal_trace()
    fig, axes = plt.subplots(4, 1, figsize=(9, 8.2), sharex=True,
                             gridspec_kw={"height_ratios": [1.3, 0.45, 2.2, 2.2]})
    sig, fixed, slide, vote = axes
    sig.plot(t, trace, color="black", lw=1.4)
    sig.set_ylabel(f"Δτ_J, joint {joint}\n(Nm)")
    sig.set_title("One contact segment: 200 ms before the onset, 300 ms from it (200 Hz)",
                  fontsize=10)

    draw_windows(fixed, [offset_ms], length_ms, 0, 1, "tab:orange", "fixed window")
    fixed.set_yticks([])
    fixed.set_ylabel("fixed", rotation=0, ha="right", va="center")
    fixed.annotate("", xy=(offset_ms, 0.4), xytext=(0, 0.4),
                   arrowprops={"arrowstyle": "<->", "lw": 1.2})
    fixed.text(offset_ms + 4, 0.4, f"Δoffset = {offset_ms} ms", va="center", fontsize=8)

    draw_windows(slide, sliding, length_ms, 0, 1, "tab:blue", "sliding windows")
    slide.set_yticks([])
    slide.set_ylabel(f"sliding\n(training)\n{len(sliding)} windows", rotation=0,
                     ha="right", va="center")
    slide.annotate("", xy=(sliding[1], 1.4), xytext=(sliding[0], 1.4),
                   arrowprops={"arrowstyle": "<->", "lw": 1.0})
    slide.text(sliding[1] + 4, 1.4, f"Δstep = {step} samples = {step * PERIOD_MS:g} ms",
               va="center", fontsize=8)
    slide.text(-190, len(sliding) - 0.5,
               f"windows move right by Δstep while their right end\nis at most the horizon, "
               f"{horizon:g} ms after the onset", ha="left", va="top", fontsize=8)

    draw_windows(vote, voting, length_ms, 0, 1, "tab:green", "voting windows")
    vote.set_yticks([])
    vote.set_ylabel(f"voting\n(prediction)\nN_p = {n_predictions}", rotation=0,
                    ha="right", va="center")
    vote.annotate("", xy=(voting[1], 1.4), xytext=(voting[0], 1.4),
                  arrowprops={"arrowstyle": "<->", "lw": 1.0})
    vote.text(voting[1] + 4, 1.4, f"stride = {stride} samples = {stride * PERIOD_MS:g} ms",
              va="center", fontsize=8)
    vote.axvline(latency, color="tab:red", lw=1.5)
    vote.text(latency - 4, 0.4, f"decision: λ = {latency:g} ms + model time",
              color="tab:red", fontsize=8, ha="right", va="center")
    vote.text(-190, n_predictions - 0.5,
              "a prediction every stride samples from the first\nwindow on; the vote "
              "decides after the N_p-th", ha="left", va="top", fontsize=8)
    vote.set_xlabel("time from the contact onset (ms)")

    for ax in axes:
        ax.axvline(0, color="0.3", ls="--", lw=1)
        ax.axvline(horizon, color="0.6", ls=":", lw=1)
        ax.set_xlim(t[0] - 5, t[-1] + 10)
    sig.text(2, sig.get_ylim()[1] * 0.9, "onset", fontsize=8, color="0.3")
    sig.text(horizon - 2, sig.get_ylim()[1] * 0.9, "horizon", fontsize=8, color="0.4",
             ha="right")
    fig.suptitle(f"Window geometry: windows of 40 samples ({length_ms:g} ms), "
                 "exclusive right end Δoffset after the onset", fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def leakage(figure: Path, table: Path, offset_ms=15, step=4, folds=5):
    """Cross-validation by window, by contact and by recording vs the test recordings."""
    from sklearn.model_selection import GroupKFold, KFold, cross_val_score
    from sklearn.neighbors import KNeighborsClassifier
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    from skcontact.datasets import load_panda_contacts

    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    cut = ContactWindows(offset_ms=offset_ms, step=step)
    windows, contact = cut.transform_with_index(train.X)
    X, y = windows.reshape(len(windows), -1), train.y[contact]
    model = make_pipeline(StandardScaler(), KNeighborsClassifier(n_neighbors=1))
    schemes = [
        ("windows (shuffled KFold)", KFold(folds, shuffle=True, random_state=0), None),
        ("contacts (GroupKFold, groups = contacts)", GroupKFold(folds), contact),
        ("recordings (GroupKFold, groups = recordings)", GroupKFold(folds),
         train.groups[contact]),
    ]
    rows = []
    for name, cv, groups in schemes:
        scores = cross_val_score(model, X, y, cv=cv, groups=groups)
        rows.append((f"{folds}-fold CV by {name}", scores.mean(), scores.std()))
    test_windows, test_contact = cut.transform_with_index(test.X)
    fitted = model.fit(X, y)
    accuracy = float(np.mean(
        fitted.predict(test_windows.reshape(len(test_windows), -1)) == test.y[test_contact]))
    rows.append(("held-out test recordings (fit on all training windows)", accuracy, None))

    lines = [
        f"| estimate of window accuracy ({len(X)} training windows of {len(train)} contacts, "
        f"{len(np.unique(train.groups))} recordings) | accuracy |",
        "| --- | --- |",
    ]
    for name, mean, std in rows:
        spread = f" ± {std:.3f}" if std is not None else ""
        lines.append(f"| {name} | {mean:.3f}{spread} |")
    lines.append("")
    lines.append(f"*1-nearest-neighbour on standardised sliding windows (Δoffset {offset_ms} "
                 f"ms, Δstep {step}) of the built-in data set; ± is the standard deviation "
                 "over folds. Written by `python docs/figures.py`.*")
    table.parent.mkdir(parents=True, exist_ok=True)
    table.write_text("\n".join(lines) + "\n")

    fig, ax = plt.subplots(figsize=(8, 2.8))
    names = ["CV by window", "CV by contact", "CV by recording", "test recordings"]
    colors = ["tab:red", "tab:red", "tab:green", "tab:blue"]
    ax.barh(names[::-1], [r[1] for r in rows][::-1], xerr=[r[2] or 0 for r in rows][::-1],
            color=colors[::-1], alpha=0.85)
    for k, (_, mean, std) in enumerate(rows[::-1]):
        ax.text(mean + (std or 0) + 0.02, k, f"{mean:.2f}", va="center", fontsize=9)
    ax.axvline(1 / len(np.unique(train.y)), color="0.4", ls=":", lw=1)
    ax.set_xlim(0, 1.1)
    ax.set_xlabel("accuracy of a 1-nearest-neighbour window classifier")
    ax.set_title("Overlapping windows and repeated contacts leak across window-level splits",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    return figure, table


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--out", type=Path, default=IMG, help="folder (default docs/img)")
    args = parser.parse_args(argv)
    print(f"wrote {window_geometry(args.out / 'window_geometry.png')}")
    figure, table = leakage(args.out / "leakage.png", SNIPPETS / "leakage.md")
    print(f"wrote {figure} and {table}:")
    print(table.read_text())


if __name__ == "__main__":
    main()
