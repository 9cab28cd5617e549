"""A few contacts of the robot itself: Hydra fitted on k contacts of robot B.

Hydra on the whole prefix (``common.window_pipeline("Hydra", d)``) at 50 / 100 / 200 ms,
fitted from scratch on k = 15 / 30 / 90 / 255 contacts of robot B (k / 3 recordings drawn
from robot-B recordings 0-149, classes in turn: ``common.own_recordings``; 3 draws for
k < 255), alone or with the 255 built-in training contacts, and on the built-in training
split alone; scored on robot B's held-out recordings 150-299 (other placements; the
generated ``robot-b`` plan, ``skcontact.datasets.load_simulated_contacts``, simulated into
the user's cache on first use). Paired bootstrap intervals (recordings resampled for both)
against 255 robot-B contacts alone. A network pretrained on simulation and fine-tuned on
these contacts: ``bench_finetune.py``.

Writes ``own_robot.csv`` (draw 0, with its recording-bootstrap interval) and
``own_robot.md`` into ``--out`` (default ``benchmarks/results``)::

    python benchmarks/bench_own_robot.py

The fits' rows are cached in ``benchmarks/.cache/own_robot/`` and not computed again
(delete the folder to rerun).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import common
import numpy as np
import pandas as pd

CACHE = common.ExperimentCache("own_robot")
#: Contacts of robot B to fit on (k recordings' worth: k / 3 recordings).
OWN_K = (15, 30, 90, 255)
#: Robot-B recordings drawn from for fitting (plan positions below it; 10 placement blocks)
#: and held out (from it on: 150 recordings on the other 10 blocks' placements).
OWN_POOL = 150
OWN_COLUMNS = ["method", "k", "decision_ms", "accuracy", "ci_low", "ci_high", "n_contacts",
               "draw"]
#: The method fitted (MultiRocket: 10x the fit time, not run here).
METHOD = "Hydra"


def pool_and_held():
    """The built-in training split, robot B's pool (recordings < OWN_POOL) and its
    held-out recordings (>= OWN_POOL)."""
    from skcontact.datasets import load_panda_contacts

    robot_b = common.robot_b()
    return (load_panda_contacts("train"),
            robot_b.subset(np.flatnonzero(robot_b.groups < OWN_POOL)),
            robot_b.subset(np.flatnonzero(robot_b.groups >= OWN_POOL)))


def own_contacts(pool, k: int, draw: int):
    """Draw ``draw`` of k robot-B contacts' recordings (k / 3) from ``pool``."""
    ids = common.own_recordings(pool, k // 3, draw)
    return pool.subset(np.flatnonzero(np.isin(pool.groups, ids)))


def own_robot_rows(train, pool, held, draws: int = 3) -> list[dict]:
    """Hydra (whole prefix) on k robot-B contacts alone, and with the 255 built-in
    training contacts; scored on the 150 held-out robot-B recordings."""
    from skcontact.datasets import ContactSet
    from skcontact.evaluation import frontier_row
    from skcontact.utils import torch_threads

    rows = []
    for d in common.DECISIONS:
        base = CACHE.model(f"in-dist_{METHOD}_{d}",
                           lambda d=d: common.window_pipeline(METHOD, d)[2], train)
        r = frontier_row(f"{METHOD}, whole prefix, built-in train only", "baseline", d,
                         held.y, base.predict(held.X), held.groups)
        rows.append({**r, "k": 0, "draw": 0})
        for k in OWN_K:
            for draw in range(draws if k < OWN_K[-1] else 1):
                own = own_contacts(pool, k, draw)
                for tag, data in (("robot-B only", own),
                                  ("built-in train + robot-B", ContactSet.concat([train, own]))):
                    _, _, clf = common.window_pipeline(METHOD, d)
                    with torch_threads(1):
                        common.fit(clf, data)
                    r = frontier_row(f"{METHOD}, whole prefix, {tag} (scratch)", "baseline", d,
                                     held.y, clf.predict(held.X), held.groups)
                    rows.append({**r, "k": len(own), "draw": draw})
        print(f"own robot: {METHOD} {d} ms done", flush=True)
    return [{k: r[k] for k in OWN_COLUMNS} for r in rows]


def paired_rows(train, pool, held) -> pd.DataFrame:
    """Paired bootstrap on the held-out robot-B recordings: the built-in training contacts
    plus k robot-B contacts (draw 0) against 255 robot-B contacts alone (Hydra)."""
    from skcontact.datasets import ContactSet
    from skcontact.evaluation.statistics import paired_bootstrap
    from skcontact.utils import torch_threads

    def predict(data, d):
        _, _, clf = common.window_pipeline(METHOD, d)
        with torch_threads(1):
            common.fit(clf, data)
        return clf.predict(held.X)

    rows = []
    for d in common.DECISIONS:
        reference = predict(own_contacts(pool, OWN_K[-1], 0), d)
        for k in (0, *OWN_K):
            data = train if k == 0 else ContactSet.concat([train, own_contacts(pool, k, 0)])
            c = paired_bootstrap(held.y, predict(data, d), reference, held.groups,
                                 random_state=0)
            rows.append({"a": f"built-in train + {k} robot-B contacts",
                         "b": f"robot-B only, {OWN_K[-1]} contacts", "decision_ms": d,
                         "accuracy_a": c.accuracy_a, "accuracy_b": c.accuracy_b,
                         "difference": c.difference, "ci_low": c.ci_low,
                         "ci_high": c.ci_high, "n_contacts": c.n_contacts})
        print(f"own robot pairs: {d} ms done", flush=True)
    return pd.DataFrame(rows)


def computed() -> tuple[pd.DataFrame, pd.DataFrame, int]:
    """Every draw's rows, the paired rows (both cached) and the held-out contacts."""
    train, pool, held = pool_and_held()
    path, paired = CACHE.rows_folder / "own-robot.csv", CACHE.rows_folder / "paired.csv"
    if not path.exists():
        CACHE.rows_folder.mkdir(parents=True, exist_ok=True)
        pd.DataFrame(own_robot_rows(train, pool, held), columns=OWN_COLUMNS).to_csv(
            path, index=False)
    if not paired.exists():
        paired_rows(train, pool, held).to_csv(paired, index=False)
    return pd.read_csv(path), pd.read_csv(paired), len(held)


def report(own: pd.DataFrame, paired: pd.DataFrame, n_held: int, out: Path) -> None:
    """``own_robot.csv`` (draw 0, k as planned) and ``own_robot.md``."""
    # a drawn recording may keep 2 contacts (a bounce): k is the planned count
    own = own.assign(k_planned=[0 if k == 0 else min(OWN_K, key=lambda n, k=k: abs(n - k))
                                for k in own.k])
    first = own[own.draw == 0].rename(columns={"k": "k_contacts", "k_planned": "k"})
    columns = ["method", "k", "decision_ms", "accuracy", "ci_low", "ci_high", "n_contacts"]
    out.mkdir(parents=True, exist_ok=True)
    first[columns].sort_values(["decision_ms", "k", "method"], kind="stable").to_csv(
        out / "own_robot.csv", index=False)
    spread = own.groupby(["method", "k_planned", "decision_ms"], as_index=False).agg(
        draws=("accuracy", "size"), mean=("accuracy", "mean"), low=("accuracy", "min"),
        high=("accuracy", "max"))
    lines = ["# A few contacts of robot B", "",
             *common.generalisation_header("bench_own_robot.py", "robot B's recordings"),
             f"Hydra on the whole prefix fitted from scratch on k robot-B contacts (k / 3 "
             f"recordings drawn from robot-B recordings 0-{OWN_POOL - 1}, classes in turn), "
             "alone or with the 255 built-in training contacts, scored on the "
             f"{n_held} contacts of robot-B recordings {OWN_POOL}-299 (other "
             "placements). `own_robot.csv` holds draw 0 with its recording-bootstrap "
             "interval; below, the mean and range over the draws (3 for k < 255). The "
             "network pretrained on the generated set and fine-tuned on these contacts "
             "(`init_from`) is `bench_finetune.py`'s, in `finetune.md`.", "",
             common.markdown_table(first[["method", "k", "k_contacts", "decision_ms"]]
                                   .assign(**{"accuracy [95 % CI]": [
                                       f"{r.accuracy:.3f} [{r.ci_low:.3f}, {r.ci_high:.3f}]"
                                       for r in first.itertuples()]})), "",
             common.markdown_table(spread.round(3)), "",
             "Paired bootstrap (the same held-out recordings resampled for both):", "",
             common.markdown_table(paired.round(3)), ""]
    (out / "own_robot.md").write_text("\n".join(lines))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    report(*computed(), args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
