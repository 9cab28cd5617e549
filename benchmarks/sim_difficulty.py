"""How hard is the simulated data set? Linear and tree models on single windows, and a GRU.

Simulates the paper's split (85 training, 40 test recordings; test placements differ from
training placements) with the built-in data set's seed for both splits, cuts the contacts
with :func:`skcontact.datasets.extract_contacts` and fits a logistic regression on one
window per contact: rows ``[onset + 3 - 40, onset + 3)`` of the 21 features (tau_J, e, de)
flattened (the paper's fixed window, Δoffset = 15 ms), raw and with the last pre-onset
sample subtracted (the pre-contact baseline). It also fits the same model on the 40 samples
*before* the onset only, which must score at chance if nothing but the contact tells the
classes apart, and an ExtraTrees on the same windows. ``--network`` adds the paper's GRU
(3×40) through :class:`skcontact.ContactClassifier` (sliding windows Δo = 15 ms, Δstep = 4,
hard vote over 15 predictions).

``--builtin`` reads the shipped train and test files instead of simulating them (the same
contacts: the built-in set is this seed's split, regenerated bit for bit by the
simulator). A hand-written ``## Context`` section of the former report is kept.

Run::

    python benchmarks/sim_difficulty.py --n-jobs 2 --cache /tmp/sim_split.pkl --network \
        --figure docs/img/sim_signals.png --out benchmarks/results/simulation_difficulty.md
    python benchmarks/sim_difficulty.py --builtin --network \
        --out benchmarks/results/simulation_difficulty.md
"""

from __future__ import annotations

import argparse
import pickle
import time
from pathlib import Path

import numpy as np
from sklearn.ensemble import ExtraTreesClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import confusion_matrix
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from skcontact.datasets import extract_contacts, load_panda_contacts

OFFSET = 3  # samples after onset at the window's exclusive right end (15 ms)
WINDOW = 40
EXAMPLE = ("a4", "s1")  # motion and setup of the figure's example contacts


def build(seed: int, n_jobs: int, cache: Path | None):
    if cache is not None and cache.exists():
        with cache.open("rb") as f:
            return pickle.load(f), None
    from skcontact.simulation import simulate_split

    t0 = time.perf_counter()
    train = simulate_split("train", random_state=seed, n_jobs=n_jobs)
    test = simulate_split("test", random_state=seed, n_jobs=n_jobs)
    elapsed = time.perf_counter() - t0
    if cache is not None:
        with cache.open("wb") as f:
            pickle.dump((train, test), f)
    return (train, test), elapsed


def windows(cs, start: int, stop: int, baseline: bool = False) -> np.ndarray:
    x = cs.X[:, :, start:stop].astype(np.float64)
    if baseline:  # the change since the last sample before the onset
        x = x - cs.X[:, :, cs.onset_index - 1 : cs.onset_index]
    return x.reshape(len(cs), -1)


def fit_score(cs_train, cs_test, start, stop, seed, *, baseline=False, trees=False):
    if trees:
        model = ExtraTreesClassifier(n_estimators=300, random_state=seed, n_jobs=1)
    else:
        model = make_pipeline(
            StandardScaler(), LogisticRegression(max_iter=5000, random_state=seed)
        )
    model.fit(windows(cs_train, start, stop, baseline), cs_train.y)
    pred = model.predict(windows(cs_test, start, stop, baseline))
    labels = sorted(set(cs_train.y))
    return float(np.mean(pred == cs_test.y)), confusion_matrix(cs_test.y, pred, labels=labels)


def network_score(cs_train, cs_test, seed):
    """The paper's GRU through the package's pipeline: (train, test) accuracy, seconds."""
    from skcontact import ContactClassifier, ContactWindows, GRUClassifier

    t0 = time.perf_counter()
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4),
        estimator=GRUClassifier(max_epochs=60, patience=10, verbose=0),
        random_state=seed,
    ).fit(cs_train.X, cs_train.y, groups=cs_train.groups)
    elapsed = time.perf_counter() - t0
    pred = clf.predict(cs_test.X)
    labels = sorted(set(cs_train.y))
    return (
        clf.score(cs_train.X, cs_train.y),
        float(np.mean(pred == cs_test.y)),
        confusion_matrix(cs_test.y, pred, labels=labels),
        elapsed,
    )


#: Heading of the report's hand-written part, which a rerun keeps.
CONTEXT = "## Context"


def contact_stats(recs, cs):
    """Sensor contacts per recording, every sensor contact's duration (s) and the kept
    contacts per recording, from the recordings (or, ``recs=None``, from the contact set's
    kept and dropped contacts)."""
    if recs is None:
        every = np.concatenate([cs.meta["recording"], cs.dropped["recording"]]).astype(int)
        n_sensor = np.bincount(every).tolist()
        durations = np.concatenate([cs.meta["duration"], cs.dropped["duration"]])
        return n_sensor, durations, np.bincount(cs.groups, minlength=len(n_sensor))
    n_sensor = [len(r.meta["contacts"]) for r in recs]
    durations = np.concatenate([[c["duration"] for c in r.meta["contacts"]] for r in recs])
    kept = np.bincount(cs.groups, minlength=len(recs))
    return n_sensor, durations, kept


def figure(cs, path: Path) -> None:
    """Class-wise signals around the onset: one example per class and the spread of changes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    onset = cs.onset_index
    t = (np.arange(cs.X.shape[2]) - onset) * 5.0
    colours = {"human": "tab:green", "pvc": "tab:blue", "aluminium": "tab:red"}
    blocks = (("tau_J (Nm)", 0), ("e = q_d - q (rad)", 7), ("de = dq_d - dq (rad/s)", 14))
    fig, axes = plt.subplots(2, 3, figsize=(14, 7), sharex=True)
    # the examples: the first contact of each class at one motion and setup (a4, s1)
    meta = cs.meta
    example = {
        label: int(
            np.flatnonzero((cs.y == label) & (meta.motion == motion) & (meta.setup == setup))[0]
        )
        for label in colours
        for motion, setup in [EXAMPLE]
    }
    for col, (name, start) in enumerate(blocks):
        for label, colour in colours.items():
            sel = np.flatnonzero(cs.y == label)
            x = cs.X[sel, start : start + 7].astype(float)
            # top: every joint of the example contact of the class
            axes[0, col].plot(t, cs.X[example[label], start : start + 7].T, color=colour, lw=1)
            # bottom: norm of the change since 15 ms before onset, median and quartiles
            change = np.linalg.norm(x - x[:, :, onset - 3 : onset - 2], axis=1)
            q1, med, q3 = np.percentile(change, [25, 50, 75], axis=0)
            axes[1, col].plot(t, med, color=colour, label=label)
            axes[1, col].fill_between(t, q1, q3, color=colour, alpha=0.2)
        axes[0, col].set_title(f"{name}: {EXAMPLE[0]}/{EXAMPLE[1]}, 7 joints")
        axes[1, col].set_title(f"|change of {name.split(' ')[0]}| (median, quartiles)")
        for ax in axes[:, col]:
            ax.axvline(0, color="k", lw=0.8)
            ax.axvspan(15 - 200, 15, color="0.9", zorder=0)
        axes[1, col].set_xlabel("time from sensor onset (ms)")
    axes[1, 0].legend()
    axes[0, 0].set_xlim(-100, 300)
    fig.suptitle("Simulated contacts (training set); grey: the window [onset+15-200, onset+15) ms")
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=None, help="pickle of the recordings")
    parser.add_argument("--out", type=Path, default=None, help="write a markdown report")
    parser.add_argument("--figure", type=Path, default=None, help="save a signal figure")
    parser.add_argument("--network", action="store_true", help="also fit the paper's GRU")
    parser.add_argument("--builtin", action="store_true",
                        help="read the shipped train and test files instead of simulating")
    args = parser.parse_args(argv)

    if args.builtin:
        if args.seed != 0:
            parser.error("--builtin holds the splits of seed 0")
        train = test = elapsed = None
        cs_train, cs_test = load_panda_contacts("train"), load_panda_contacts("test")
    else:
        (train, test), elapsed = build(args.seed, args.n_jobs, args.cache)
        cs_train, cs_test = extract_contacts(train), extract_contacts(test)
    onset = cs_train.onset_index
    n_train, n_test = len(set(cs_train.groups)), len(set(cs_test.groups))
    lines = [
        f"# Simulated data set: difficulty (seed {args.seed})",
        "",
        f"- recordings: {n_train} train, {n_test} test"
        + (f"; built in {elapsed:.1f} s with n_jobs={args.n_jobs}" if elapsed else "")
        + ("; read from the shipped files (`--builtin`)" if args.builtin else ""),
        f"- contacts kept by the paper's rules: {len(cs_train)} train, {len(cs_test)} test",
    ]
    for name, recs, cs in (("train", train, cs_train), ("test", test, cs_test)):
        n_sensor, durations, kept = contact_stats(recs, cs)
        per_class = {c: int(np.sum(cs.y == c)) for c in sorted(set(cs.y))}
        lines += [
            f"- {name}: sensor contacts per recording {min(n_sensor)}-{max(n_sensor)} "
            f"(mean {np.mean(n_sensor):.2f}); kept per recording {kept.min()}-{kept.max()}; "
            f"durations {durations.min():.3f}-{durations.max():.3f} s "
            f"(median {np.median(durations):.3f} s); kept per class {per_class}",
        ]
    win = (onset + OFFSET - WINDOW, onset + OFFSET)
    acc, cm = fit_score(cs_train, cs_test, *win, args.seed)
    acc_base, _ = fit_score(cs_train, cs_test, *win, args.seed, baseline=True)
    acc_pre, cm_pre = fit_score(cs_train, cs_test, onset - WINDOW, onset, args.seed)
    late = (onset + 10 - WINDOW, onset + 10)
    acc_late, _ = fit_score(cs_train, cs_test, *late, args.seed)
    acc_tree, _ = fit_score(cs_train, cs_test, *win, args.seed, trees=True)
    acc_tree_pre, _ = fit_score(cs_train, cs_test, onset - WINDOW, onset, args.seed, trees=True)
    labels = sorted(set(cs_train.y))
    lines += [
        "",
        "One window per contact, train -> test (logistic regression standardised):",
        "",
        "| model, window | test accuracy |",
        "| --- | --- |",
        f"| LR, rows [onset+{OFFSET}-{WINDOW}, onset+{OFFSET}) | {acc:.3f} |",
        f"| LR, same, minus the last pre-onset sample | {acc_base:.3f} |",
        f"| LR, rows [onset-{WINDOW}, onset) (pre-contact only) | {acc_pre:.3f} |",
        f"| LR, rows [onset+10-{WINDOW}, onset+10) (Δoffset = 50 ms) | {acc_late:.3f} |",
        f"| ExtraTrees (300), rows [onset+{OFFSET}-{WINDOW}, onset+{OFFSET}) | {acc_tree:.3f} |",
        f"| ExtraTrees (300), pre-contact only | {acc_tree_pre:.3f} |",
        "",
        f"Confusion matrix (rows: true, columns: predicted; {', '.join(labels)}):",
        "",
        "```",
        str(cm),
        "```",
        "",
        "Pre-contact confusion matrix:",
        "",
        "```",
        str(cm_pre),
        "```",
    ]
    if args.network:
        acc_fit, acc_net, cm_net, seconds = network_score(cs_train, cs_test, args.seed)
        lines += [
            "",
            "GRU 3×40 through `ContactClassifier` (sliding windows Δo = 15 ms, Δstep = 4, hard "
            f"vote N_p = 15, max_epochs=60, patience=10, random_state={args.seed}; fitted in "
            f"{seconds:.0f} s): train {acc_fit:.3f}, **test {acc_net:.3f}**.",
            "",
            "```",
            str(cm_net),
            "```",
        ]
    lines += [
        "",
        "Reproduce: `python benchmarks/sim_difficulty.py --n-jobs 2"
        + (" --builtin" if args.builtin else "")
        + (" --network" if args.network else "")
        + " --out benchmarks/results/simulation_difficulty.md` (2 shared CPU cores; the build "
        "and fit times depend on the load).",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out is not None:
        old = args.out.read_text() if args.out.exists() else ""
        if "\n" + CONTEXT in old:  # the hand-written context below the figures: keep it
            text += "\n" + CONTEXT + old.split("\n" + CONTEXT, 1)[1]
        args.out.write_text(text)
    if args.figure is not None:
        figure(cs_train, args.figure)


if __name__ == "__main__":
    main()
