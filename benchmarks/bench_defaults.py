"""Which training settings make ``ContactClassifier()`` converge fastest, at what accuracy.

``ContactClassifier()`` is the paper's pipeline (ConvTran E = 8, sliding windows Δoffset
15 ms Δstep 1, hard vote over 15): only the network's learning rate and batch size are
free. Each candidate trains to early-stopping convergence (validation recordings, the
network's ``patience``, best weights restored) on the built-in training split, with
seeds 0, 1, 2; the table reports the fit time, the epochs, and the test accuracy (mean ±
std over seeds, and the 95 % recording-bootstrap interval of the three seeds' pooled
predictions). The paper's setting (lr 1e-4, batch 512) is the first row::

    python benchmarks/bench_defaults.py                   # benchmarks/results/defaults.md
    python benchmarks/bench_defaults.py --quick --out /tmp/d
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import common
import numpy as np
import pandas as pd

RESULTS = Path(__file__).resolve().parent / "results"
#: (learning rate, batch size) candidates; the paper's first.
CANDIDATES = ((1e-4, 512), (1e-3, 512), (1e-3, 128), (3e-3, 256))


def fit_one(lr, batch_size, seed, train, test, quick, threads):
    from skcontact import ContactClassifier, ConvTranClassifier
    from skcontact.utils import torch_threads

    # the full run: the class's own epochs and patience
    net = ConvTranClassifier(lr=lr, batch_size=batch_size,
                             **(common.fit_params(quick=True) if quick else {"verbose": 0}))
    clf = ContactClassifier(estimator=net, random_state=seed)
    with torch_threads(threads):
        fitted = common.fit(clf, train)
    return {"lr": lr, "batch_size": batch_size, "seed": seed, "fit_s": fitted.fit_s,
            "epochs": fitted.epochs_run, "best_epoch": fitted.best_epoch,
            "capped": fitted.capped, "accuracy": float(np.mean(fitted.clf.predict(test.X)
                                                               == test.y)),
            "predicted": fitted.clf.predict(test.X)}


def summary(rows, test) -> pd.DataFrame:
    from skcontact.evaluation.statistics import bootstrap_accuracy

    frame = pd.DataFrame(rows)
    out = []
    for (lr, batch), group in frame.groupby(["lr", "batch_size"], sort=False):
        pooled = bootstrap_accuracy(np.tile(test.y, len(group)), np.concatenate(
            list(group.predicted)), np.tile(test.groups, len(group)), random_state=0)
        out.append({"lr": lr, "batch": batch,
                    "fit time s (median; max)": f"{group.fit_s.median():.0f}; "
                                                f"{group.fit_s.max():.0f}",
                    "epochs (median; best)": f"{group.epochs.median():.0f}; "
                                             f"{group.best_epoch.median():.0f}",
                    "cap reached": int(group.capped.sum()),
                    "test accuracy (mean ± std)": common.mean_std(group.accuracy),
                    "pooled [95 % interval]": common.interval(pooled.estimate, pooled.ci_low,
                                                                pooled.ci_high),
                    "seeds": len(group)})
    return pd.DataFrame(out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="2 epochs, 1 seed, a few recordings: a smoke test")
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--threads", type=int, default=None,
                        help="torch threads (default: torch's, all cores: the default fit)")
    args = parser.parse_args(argv)
    train, test = common.load_splits("train", "test", quick=args.quick)
    seeds = (0,) if args.quick else (0, 1, 2)
    start = time.perf_counter()
    rows = []
    for lr, batch in CANDIDATES[:2] if args.quick else CANDIDATES:
        for seed in seeds:
            rows.append(fit_one(lr, batch, seed, train, test, args.quick, args.threads))
            print(f"lr {lr:g} batch {batch}: seed {seed} fit {rows[-1]['fit_s']:.0f} s, "
                  f"{rows[-1]['epochs']} epochs, test {rows[-1]['accuracy']:.3f}", flush=True)
    table = summary(rows, test)
    args.out.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).drop(columns="predicted").to_csv(args.out / "defaults.csv", index=False)
    (args.out / "defaults.md").write_text("\n".join([
        "# Training settings of ContactClassifier(): convergence time and accuracy",
        "",
        f"Command: `python benchmarks/bench_defaults.py{' --quick' if args.quick else ''}`. "
        f"{common.environment(args.threads)}. Total "
        f"{(time.perf_counter() - start) / 60:.0f} min.",
        "",
        f"`ContactClassifier(estimator=ConvTranClassifier(lr=…, batch_size=…), random_state="
        f"seed)` on the built-in training split ({len(train)} contacts), early stopping on "
        "10 % of the training recordings; test split "
        f"{len(test)} contacts of {len(set(test.groups))} recordings.",
        "",
        common.markdown_table(table),
        "",
    ]))
    print(f"wrote {args.out / 'defaults.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
