"""Generalisation under shift, and accuracy against the amount of training data (issue 23).

Protocols (``skcontact.evaluation.shift``), every fit on recordings never scored:

* ``in-distribution`` — fitted on the built-in training split (85 recordings, 255
  contacts), scored on the benchmark split (300 recordings, 900 contacts; the same five
  motions and robot, other placements);
* ``leave-one-motion-out`` — per motion, fitted on the training split without it and
  scored on the benchmark contacts of that motion (``motion_holdout``); the five models'
  unseen-motion predictions pooled over the 900 contacts;
* ``robot-b`` — the in-distribution models scored on 300 recordings of robot B
  (``skcontact.simulation.ROBOT_B``, new placements: ``skcontact.simulation.generated``).

Methods at 50 / 100 / 200 ms: the package's recommended practice
(``skcontact.presets.recommended_classifier``, family ``skcontact``), Hydra and
MultiRocket on the whole prefix (``baseline``), the paper's ConvTran pipeline fitted once
and decided by its truncated vote (``paper``), networks trained to convergence under
``common.py``. Intervals: 95 % recording-bootstrap (``frontier_row``).

Scaling: the same window classifiers fitted on the first 85 / 170 / 340 / 680 / 1,360
recordings of the generated scaling plan (nominal robot, new placements) and scored on the
benchmark split; networks at the sizes ``--network-sizes`` names.

    python benchmarks/bench_generalisation.py --step generate --jobs 2   # cached
    python benchmarks/bench_generalisation.py --step shift
    python benchmarks/bench_generalisation.py --step scaling
    python benchmarks/bench_generalisation.py --step report --out benchmarks/results

Each step caches its rows in ``benchmarks/.cache/rows_*.csv`` and skips what is there.
"""

from __future__ import annotations

import argparse
import pickle
import time
from pathlib import Path

import common
import numpy as np
import pandas as pd

from skcontact.presets import PREFIX

#: Where the generated sets, fitted models and result rows are cached (gitignored).
CACHE = Path(__file__).parent / ".cache"

DECISIONS = (50, 100, 200)
WINDOW_METHODS = ("recommended", "Hydra", "MultiRocket")
COLUMNS = ["protocol", "method", "family", "decision_ms", "train_contacts", "accuracy",
           "ci_low", "ci_high", "n_contacts"]
ROWS = CACHE / "rows"
MODELS = CACHE / "models"


def generated(name, n=None):
    """A generated plan's contacts (``skcontact.datasets.load_simulated_contacts``: the
    user's cache, simulated on first use); ``"scaling"`` is the ``"training"`` plan."""
    from skcontact.datasets import load_simulated_contacts
    from skcontact.simulation.generated import ROBOT_B_RECORDINGS

    plan = {"scaling": "training"}.get(name, name)
    return load_simulated_contacts(plan, ROBOT_B_RECORDINGS if n is None else n)


def recommended_name(d) -> str:
    from skcontact.presets import builtin_recommendations

    row = builtin_recommendations().rows["accuracy"][d]
    geometry = "whole prefix" if row.prefix else "sliding windows"
    option = f" + {row.option}" if row.option else ""
    return f"recommended: {row.window_classifier}, {geometry}{option}"


#: Samples before the onset in the built-in segments.
BEFORE = 40
#: A candidate option aimed at shift (measured here, not in the package): each contact's
#: channels minus their pre-onset (free-motion) mean, which removes the posture's gravity
#: torque and any sensor bias; only samples before the onset, so nothing after d is read.
CENTRED = " centred"


def pre_onset_centred(X):
    """Each contact's channels minus their mean over the samples before the onset."""
    X = np.asarray(X, dtype=np.float32)
    return X - X[:, :, :BEFORE].mean(axis=2, keepdims=True)


#: Candidate options aimed at shift (issue 23, item 4), chosen or not by the select step:
#: "<method> shift-augmented" fits on two perturbed copies of every contact as well, with
#: perturbations sized on the measured shifts (signal_shift.csv: robot B moves channel
#: levels by up to 11 sd, its gains by 0.75-0.8 and its noise x2; a new motion ~1.3 sd) —
#: channel offsets up to 1 sd, amplitudes +-30 %, noise 0.1 sd, onset +-2 samples;
#: "<method> tau_J only" reads the 7 joint torques alone (an arm without the desired
#: trajectory's tracking errors).
SHIFT_AUGMENTED = " shift-augmented"
SHIFT_AUGMENTATION = {"n_copies": 2, "noise": 0.1, "amplitude": 0.3, "bias": 1.0, "shift": 2}
TAU_ONLY = " tau_J only"
#: Batch size of the networks on the whole prefix (the scaling step's "ConvTran prefix").
NETWORK_BATCH = 32
#: Smallest leave-one-motion-out CV gain that keeps an option (a fold's noise is ~0.01).
SELECT_MARGIN = 0.01


def joint_torques_only(X):
    """The joint-torque channels of the built-in layout (``tau_J`` first, 7 joints)."""
    from skcontact.datasets.channels import feature_channels

    return np.asarray(X)[:, feature_channels(("tau_J", "e", "de"), "tau_J")]


def window_pipeline(method: str, d: int, seed: int = 0):
    """(name, family, unfitted classifier) of a window method deciding at ``d`` ms; a
    "<method> centred" is the method after :func:`pre_onset_centred`."""
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import FunctionTransformer

    from skcontact.presets import decide_at, fast_classifier, recommended_classifier

    if method.endswith(SHIFT_AUGMENTED):
        from skcontact.training import AugmentedClassifier

        name, family, clf = window_pipeline(method.removesuffix(SHIFT_AUGMENTED), d, seed)
        return (f"{name}, shift-modelled augmentation", family,
                AugmentedClassifier(clf, onset_index=BEFORE, random_state=seed,
                                    **SHIFT_AUGMENTATION))
    if method.endswith(TAU_ONLY):
        name, family, clf = window_pipeline(method.removesuffix(TAU_ONLY), d, seed)
        return (f"{name}, joint torques only", family,
                make_pipeline(FunctionTransformer(joint_torques_only), clf))
    if method.endswith(CENTRED):
        name, family, clf = window_pipeline(method.removesuffix(CENTRED), d, seed)
        centred = FunctionTransformer(pre_onset_centred)
        return f"{name}, pre-onset mean removed", family, make_pipeline(centred, clf)
    if method == "recommended":
        return recommended_name(d), "skcontact", recommended_classifier(
            d, "accuracy", random_state=seed)
    if method.endswith(PREFIX):  # a network on the whole prefix, to convergence
        from skcontact.presets import decide_at

        base = method.removesuffix(PREFIX)
        # batches of NETWORK_BATCH: at the default 256, a few hundred contacts give one or
        # two steps per epoch and early stopping ends the fit before it learns (one class)
        net = common.network(base, seed, batch_size=NETWORK_BATCH)
        return (f"{base}, whole prefix (batch {NETWORK_BATCH})", "baseline",
                decide_at(d, net, prefix=True, random_state=seed))
    estimator = fast_classifier(method, random_state=seed)
    return (f"{method}, whole prefix", "baseline",
            decide_at(d, estimator, prefix=True, random_state=seed))


def paper_network(model: str, seed: int = 0):
    from skcontact.presets import paper_pipeline

    params = {"max_epochs": common.CAP_EPOCHS, "patience": common.PATIENCE, "verbose": 0}
    return paper_pipeline(model, **params).set_params(random_state=seed)


def row(protocol_name, method, family, d, train_contacts, data, y_pred) -> dict:
    from skcontact.evaluation import frontier_row

    out = frontier_row(method, family, d, data.y, y_pred, data.groups)
    out.update(protocol=protocol_name, train_contacts=int(train_contacts))
    return {k: out[k] for k in COLUMNS}


def cached_rows(name: str, compute) -> pd.DataFrame:
    """Rows from ``ROWS/name.csv``, or computed by ``compute()`` and written there."""
    path = ROWS / f"{name}.csv"
    if path.exists():
        return pd.read_csv(path)
    start = time.perf_counter()
    frame = pd.DataFrame(compute(), columns=COLUMNS)
    ROWS.mkdir(parents=True, exist_ok=True)
    frame.to_csv(path, index=False)
    print(f"{name}: {len(frame)} rows in {time.perf_counter() - start:.0f} s", flush=True)
    for r in frame.itertuples():
        print(f"  {r.protocol:22s} {r.method:45s} {r.decision_ms:4.0f} ms "
              f"{r.accuracy:.3f} [{r.ci_low:.3f}, {r.ci_high:.3f}]", flush=True)
    return frame


def fitted_model(key: str, make, train):
    """A classifier fitted on ``train`` (pickled in ``MODELS`` once fitted)."""
    from skcontact.utils import torch_threads

    path = MODELS / f"{key}.pkl"
    if path.exists():
        with path.open("rb") as f:
            return pickle.load(f)
    with torch_threads(1):
        fitted = common.fit(make(), train)
    print(f"fitted {key} in {fitted.fit_s:.0f} s (epochs {fitted.epochs_run}, best "
          f"{fitted.best_epoch})", flush=True)
    MODELS.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as f:
        pickle.dump(fitted.clf, f)
    return fitted.clf


def predictions(clf, X, d, network: bool):
    from skcontact.evaluation import truncated_predictions

    return truncated_predictions(clf, X, (d,))[d] if network else clf.predict(X)


# -- the shift protocols ------------------------------------------------------------------
def in_distribution_and_robot_b(train, bench, robot_b, methods):
    """Rows of in-distribution and (with ``robot_b``) robot-B, same fitted models."""
    rows = []
    for method in methods:
        network = method in ("ConvTran", "GRU")
        for d in DECISIONS:
            if network:
                name, family = f"paper {method} (truncated vote)", "paper"
                clf = fitted_model(f"in-dist_{method}", lambda m=method: paper_network(
                    m.lower()), train)
            else:
                name, family, _ = window_pipeline(method, d)
                clf = fitted_model(f"in-dist_{method}_{d}",
                                   lambda m=method, d=d: window_pipeline(m, d)[2], train)
            rows.append(row("in-distribution", name, family, d, len(train), bench,
                            predictions(clf, bench.X, d, network)))
            if robot_b is not None:
                rows.append(row("robot-b", name, family, d, len(train), robot_b,
                                predictions(clf, robot_b.X, d, network)))
    return rows


def leave_one_motion_out(train, bench, methods, per_motion: list,
                         protocol_name: str = "leave-one-motion-out", n_jobs: int = 1,
                         predictions: dict | None = None):
    """Rows of each method under leave-one-motion-out (``predictions``, if given, gets
    the unseen-motion predictions per decision time)."""
    from skcontact.evaluation import motion_holdout, truncated_predictions
    from skcontact.utils import torch_threads

    rows = []
    for method in methods:
        network = method in ("ConvTran", "GRU")
        todo = [(None, None)] if network else [(d, None) for d in DECISIONS]
        for d, _ in todo:
            if network:
                make, name, family = paper_network(method.lower()), \
                    f"paper {method} (truncated vote)", "paper"
            else:
                name, family, make = window_pipeline(method, d)
            with torch_threads(1):
                result = motion_holdout(make, train, bench, n_jobs=n_jobs)
            n_train = round(result.per_motion.train_contacts.mean())
            motions = bench.meta["motion"].to_numpy()
            for dd in (DECISIONS if network else (d,)):
                if network:
                    pred = np.empty(len(bench), dtype=object)
                    for motion, clf in result.estimators.items():
                        held = motions == motion
                        pred[held] = truncated_predictions(clf, bench.X[held], (dd,))[dd]
                else:
                    pred = result.unseen_pred
                if predictions is not None:
                    predictions[dd] = pred
                rows.append(row(protocol_name, name, family, dd, n_train, bench, pred))
                seen = result.per_motion.assign(method=name, decision_ms=dd)
                if not network:
                    per_motion.append(seen)
    return rows


def shift_step(methods, lomo: bool = True, n_jobs: int = 1):
    from skcontact.datasets import load_panda_contacts

    train, bench = load_panda_contacts("train"), load_panda_contacts("benchmark")
    try:
        robot_b = generated("robot-b")
    except FileNotFoundError:
        robot_b = None
        print("robot-b not generated yet: in-distribution only", flush=True)
    for method in methods:
        tag = "" if robot_b is not None else "_no-robot-b"
        cached_rows(f"in-dist{tag}_{method}",
                    lambda m=method: in_distribution_and_robot_b(train, bench, robot_b, [m]))
        if not lomo:
            continue
        per_motion = []
        cached_rows(f"lomo_{method}", lambda m=method, pm=per_motion: leave_one_motion_out(
            train, bench, [m], pm, n_jobs=n_jobs))
        if per_motion:
            pd.concat(per_motion).to_csv(ROWS / f"lomo-per-motion_{method}.csv", index=False)


# -- choosing an option aimed at shift, on the training split only -----------------------
def select_step(methods):
    """Leave-one-motion-out cross-validation on the built-in training split (never the
    scored contacts): the accuracy that may choose between a method and its variant."""
    from sklearn.model_selection import cross_val_predict

    from skcontact.datasets import load_panda_contacts
    from skcontact.evaluation import LeaveOneMotionOut
    from skcontact.utils import torch_threads

    train = load_panda_contacts("train")
    path = ROWS / "select.csv"
    done = pd.read_csv(path) if path.exists() else pd.DataFrame(
        columns=["method", "decision_ms", "lomo_cv_accuracy"])
    rows = done.to_dict("records")
    for method in methods:
        if window_pipeline(method, DECISIONS[0])[0] in set(done.method):
            continue
        for d in DECISIONS:
            name, _, clf = window_pipeline(method, d)
            route = "contactclassifier__groups" if hasattr(clf, "steps") else "groups"
            with torch_threads(1):
                pred = cross_val_predict(clf, train.X, train.y,
                                         cv=LeaveOneMotionOut(train.meta["motion"]),
                                         params={route: train.groups})
            rows.append({"method": name, "decision_ms": d,
                         "lomo_cv_accuracy": float(np.mean(pred == train.y))})
            print(f"select {name} {d} ms: {rows[-1]['lomo_cv_accuracy']:.3f}", flush=True)
    frame = pd.DataFrame(rows)
    ROWS.mkdir(parents=True, exist_ok=True)
    frame.to_csv(path, index=False)
    return frame


# -- does volume close the unseen-motion gap? ----------------------------------------------
def lomo_volume_step(methods, n: int):
    """Leave-one-motion-out with the first ``n`` generated recordings as training set."""
    from skcontact.datasets import load_panda_contacts

    bench, train = load_panda_contacts("benchmark"), generated("scaling", n)
    name = f"leave-one-motion-out, {n} generated recordings"
    for method in methods:
        per_motion = []
        cached_rows(f"lomo{n:04d}_{method}", lambda m=method, pm=per_motion:
                    leave_one_motion_out(train, bench, [m], pm, name))
        if per_motion:
            pd.concat(per_motion).to_csv(ROWS / f"lomo-per-motion{n:04d}_{method}.csv",
                                         index=False)


def window_rows(method, key, protocol_name, train, bench) -> list[dict]:
    """Rows of a window method fitted on ``train`` (cached as ``key_<d>``) at every
    decision time, scored on ``bench``."""
    out = []
    for d in DECISIONS:
        name, family, _ = window_pipeline(method, d)
        clf = fitted_model(f"{key}_{d}", lambda d=d: window_pipeline(method, d)[2], train)
        out.append(row(protocol_name, name, family, d, len(train), bench,
                       predictions(clf, bench.X, d, False)))
    return out


# -- does variety of motion close it? ------------------------------------------------------
def variety_step(methods, n_jobs: int = 1):
    """Training on the generated sets of new motions (none of the paper's): alone, scored
    on every benchmark contact (all on unseen motions); and added to the built-in training
    split under leave-one-motion-out on the paper's five motions. Twice: the "motions"
    plan's 34 new motions, then with the "more-motions" plan's 68 further ones (102)."""
    from skcontact.datasets import ContactSet, load_panda_contacts
    from skcontact.simulation.generated import (
        MORE_MOTIONS_RECORDINGS,
        N_MORE_MOTIONS,
        N_NEW_MOTIONS,
    )
    from skcontact.simulation.generated import NEW_MOTIONS_RECORDINGS as MOTIONS_RECORDINGS

    bench, train = load_panda_contacts("benchmark"), load_panda_contacts("train")
    new = generated("new-motions", MOTIONS_RECORDINGS)
    sets = [("", f"{MOTIONS_RECORDINGS} recordings of {N_NEW_MOTIONS} new motions", new)]
    more = generated("more-motions", MORE_MOTIONS_RECORDINGS)
    sets.append(("102", f"{MOTIONS_RECORDINGS + MORE_MOTIONS_RECORDINGS} recordings of "
                        f"{N_NEW_MOTIONS + N_MORE_MOTIONS} new motions",
                 ContactSet.concat([new, more])))
    for suffix, tag, variety in sets:
        both = ContactSet.concat([train, variety])
        for method in methods:
            for key, label, data in (
                    (f"variety{suffix}", f"unseen motions, trained on {tag} only", variety),
                    (f"variety{suffix}-seen", f"in-distribution, built-in train + {tag}", both)):
                cached_rows(f"{key}_{method}", lambda m=method, k=key, p=label, data=data:
                            window_rows(m, f"{k}_{m}", p, data, bench))
            per_motion, unseen = [], {}
            cached_rows(f"lomo-variety{suffix}_{method}",
                        lambda m=method, pm=per_motion, data=both, t=tag, u=unseen:
                        leave_one_motion_out(data, bench, [m], pm,
                                             f"leave-one-motion-out, built-in train + {t}",
                                             n_jobs=n_jobs, predictions=u))
            if per_motion:
                pd.concat(per_motion).to_csv(
                    ROWS / f"lomo-per-motion-variety{suffix}_{method}.csv", index=False)
            if unseen:
                paired_loss(method, f"variety{suffix}-seen_{method}", unseen, both,
                            bench).to_csv(
                    ROWS / f"lomo-paired-variety{suffix}_{method}.csv", index=False)


def paired_loss(method, seen_key, unseen: dict, train, bench) -> pd.DataFrame:
    """The unseen-motion loss with a paired interval: ``method`` fitted on ``train`` with
    every motion seen (cached as ``seen_key``) against the leave-one-motion-out
    predictions ``unseen`` (per decision time) on the same benchmark contacts, recordings
    resampled jointly."""
    from skcontact.evaluation.statistics import paired_bootstrap

    rows = []
    for d, pred in sorted(unseen.items()):
        seen = fitted_model(f"{seen_key}_{d}", lambda d=d: window_pipeline(method, d)[2],
                            train).predict(bench.X)
        paired = paired_bootstrap(bench.y, seen, pred, bench.groups, random_state=0)
        rows.append({"method": method, "decision_ms": d, "in_distribution": paired.accuracy_a,
                     "leave_one_motion_out": paired.accuracy_b, "loss": paired.difference,
                     "ci_low": paired.ci_low, "ci_high": paired.ci_high,
                     "n_contacts": paired.n_contacts})
    return pd.DataFrame(rows)


# -- scaling ------------------------------------------------------------------------------
def scaling_step(methods, sizes):
    from skcontact.datasets import load_panda_contacts

    bench = load_panda_contacts("benchmark")
    for n in sizes:
        try:
            train = generated("scaling", n)
        except FileNotFoundError as missing:
            print(f"scaling {n}: {missing}", flush=True)
            break
        for method in methods:
            network = method in ("ConvTran", "GRU")

            def compute(m=method, n=n, train=train, network=network):
                out = []
                for d in DECISIONS:
                    if network:
                        name, family = f"paper {m} (truncated vote)", "paper"
                        clf = fitted_model(f"scaling{n}_{m}", lambda: paper_network(
                            m.lower()), train)
                    else:
                        name, family, _ = window_pipeline(m, d)
                        clf = fitted_model(f"scaling{n}_{m}_{d}",
                                           lambda d=d: window_pipeline(m, d)[2], train)
                    out.append(row(f"in-distribution, {n} generated recordings", name,
                                   family, d, len(train), bench,
                                   predictions(clf, bench.X, d, network)))
                return out

            cached_rows(f"scaling{n:04d}_{method}", compute)


# -- a few contacts of the robot itself (robot B) ------------------------------------------
#: Contacts of robot B to fit on (k recordings' worth: k / 3 recordings).
OWN_K = (15, 30, 90, 255)
#: Robot-B recordings drawn from for fitting (plan positions below it; 10 placement blocks)
#: and held out (from it on: 150 recordings on the other 10 blocks' placements).
OWN_POOL = 150
OWN_COLUMNS = ["method", "k", "decision_ms", "accuracy", "ci_low", "ci_high", "n_contacts",
               "draw"]


def own_robot_step(draws: int = 3):
    """Hydra (whole prefix) on k robot-B contacts alone, and with the 255 built-in
    training contacts; scored on the 150 held-out robot-B recordings."""
    from skcontact.datasets import ContactSet, load_panda_contacts
    from skcontact.evaluation import frontier_row
    from skcontact.utils import torch_threads

    train, robot_b = load_panda_contacts("train"), generated("robot-b")
    pool = robot_b.subset(np.flatnonzero(robot_b.groups < OWN_POOL))
    held = robot_b.subset(np.flatnonzero(robot_b.groups >= OWN_POOL))

    def compute():
        rows = []
        for method in ("Hydra",):  # MultiRocket: 10x the fit time, not run here
            for d in DECISIONS:
                base = fitted_model(f"in-dist_{method}_{d}",
                                    lambda m=method, d=d: window_pipeline(m, d)[2], train)
                r = frontier_row(f"{method}, whole prefix, built-in train only", "baseline", d,
                                 held.y, base.predict(held.X), held.groups)
                rows.append({**r, "k": 0, "draw": 0})
                for k in OWN_K:
                    for draw in range(draws if k < OWN_K[-1] else 1):
                        ids = common.own_recordings(pool, k // 3, draw)
                        own = pool.subset(np.flatnonzero(np.isin(pool.groups, ids)))
                        for tag, data in (("robot-B only", own),
                                          ("built-in train + robot-B",
                                           ContactSet.concat([train, own]))):
                            _, _, clf = window_pipeline(method, d)
                            with torch_threads(1):
                                common.fit(clf, data)
                            r = frontier_row(f"{method}, whole prefix, {tag} (scratch)",
                                             "baseline", d, held.y, clf.predict(held.X),
                                             held.groups)
                            rows.append({**r, "k": len(own), "draw": draw})
                print(f"own robot: {method} {d} ms done", flush=True)
        return [{k: r[k] for k in OWN_COLUMNS} for r in rows]

    path = ROWS / "own-robot.csv"
    if not path.exists():
        ROWS.mkdir(parents=True, exist_ok=True)
        pd.DataFrame(compute(), columns=OWN_COLUMNS).to_csv(path, index=False)
    paired = ROWS / "own-robot-paired.csv"
    if not paired.exists():
        own_robot_pairs(train, pool, held).to_csv(paired, index=False)
    return pd.read_csv(path)


def own_robot_pairs(train, pool, held) -> pd.DataFrame:
    """Paired bootstrap on the held-out robot-B recordings: the built-in training contacts
    plus k robot-B contacts (draw 0) against 255 robot-B contacts alone (Hydra)."""
    from skcontact.datasets import ContactSet
    from skcontact.evaluation.statistics import paired_bootstrap
    from skcontact.utils import torch_threads

    def predict(data, d):
        _, _, clf = window_pipeline("Hydra", d)
        with torch_threads(1):
            common.fit(clf, data)
        return clf.predict(held.X)

    def own(k):
        ids = common.own_recordings(pool, k // 3, 0)
        return pool.subset(np.flatnonzero(np.isin(pool.groups, ids)))

    rows = []
    for d in DECISIONS:
        reference = predict(own(OWN_K[-1]), d)
        for k in (0, *OWN_K):
            data = train if k == 0 else ContactSet.concat([train, own(k)])
            c = paired_bootstrap(held.y, predict(data, d), reference, held.groups,
                                 random_state=0)
            rows.append({"a": f"built-in train + {k} robot-B contacts",
                         "b": f"robot-B only, {OWN_K[-1]} contacts", "decision_ms": d,
                         "accuracy_a": c.accuracy_a, "accuracy_b": c.accuracy_b,
                         "difference": c.difference, "ci_low": c.ci_low,
                         "ci_high": c.ci_high, "n_contacts": c.n_contacts})
        print(f"own robot pairs: {d} ms done", flush=True)
    return pd.DataFrame(rows)


# -- signal shift -------------------------------------------------------------------------
def signal_shift_table() -> pd.DataFrame:
    """Per channel: robot B against the benchmark split (whole segments and pre-onset
    samples), and each motion against the other four (benchmark split)."""
    from skcontact.datasets import load_panda_contacts
    from skcontact.evaluation import channel_shift

    bench, train = load_panda_contacts("benchmark"), load_panda_contacts("train")
    names = bench.channel_names
    before = bench.onset_index
    # no shift: the training split (other placements, same robot) against the benchmark's
    same = channel_shift(bench.X, train.X, names)
    same_pre = channel_shift(bench.X[:, :, :before], train.X[:, :, :before], names)
    out = pd.DataFrame({"channel": names, "no_shift_mean_shift": same.mean_shift,
                        "no_shift_std_ratio": same.std_ratio,
                        "no_shift_pre_onset_mean_shift": same_pre.mean_shift,
                        "no_shift_pre_onset_std_ratio": same_pre.std_ratio})
    try:
        robot_b = generated("robot-b")
        table = channel_shift(bench.X, robot_b.X, names)
        pre = channel_shift(bench.X[:, :, :before], robot_b.X[:, :, :before], names)
        out = out.assign(mean_ref=table.mean_ref, std_ref=table.std_ref,
                         mean_robot_b=table.mean_other, std_robot_b=table.std_other,
                         robot_b_mean_shift=table.mean_shift,
                         robot_b_std_ratio=table.std_ratio,
                         robot_b_pre_onset_mean_shift=pre.mean_shift,
                         robot_b_pre_onset_std_ratio=pre.std_ratio)
    except FileNotFoundError:
        pass
    motions = bench.meta["motion"].to_numpy()
    shifts, ratios, pre_shifts = [], [], []
    for motion in np.unique(motions):
        rest, held = bench.X[motions != motion], bench.X[motions == motion]
        t = channel_shift(rest, held, names)
        shifts.append(t.mean_shift.abs().to_numpy())
        ratios.append(t.std_ratio.to_numpy())
        pre = channel_shift(rest[:, :, :before], held[:, :, :before], names)
        pre_shifts.append(pre.mean_shift.abs().to_numpy())
    return out.assign(unseen_motion_abs_mean_shift=np.mean(shifts, axis=0),
                      unseen_motion_std_ratio=np.mean(ratios, axis=0),
                      unseen_motion_pre_onset_abs_mean_shift=np.mean(pre_shifts, axis=0))


# -- report -------------------------------------------------------------------------------
def collect(prefix: str) -> pd.DataFrame:
    frames = [pd.read_csv(p) for p in sorted(ROWS.glob(f"{prefix}*.csv"))]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=COLUMNS)


def scaling_figure(scaling: pd.DataFrame, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(DECISIONS), figsize=(12, 3.8), sharey=True)
    for ax, d in zip(axes, DECISIONS, strict=True):
        part = scaling[scaling.decision_ms == d]
        for method, rows in part.groupby("method"):
            rows = rows.sort_values("train_contacts")
            recommended = method.startswith("recommended")
            ax.errorbar(rows.train_contacts, rows.accuracy,
                        yerr=[rows.accuracy - rows.ci_low, rows.ci_high - rows.accuracy],
                        marker="s" if recommended else "o", capsize=3, label=method,
                        ls="--" if recommended else "-", alpha=0.8)
        ax.axhline(0.95, color="grey", ls=":", lw=1)
        ax.set_xscale("log")
        ticks = sorted(part.train_contacts.unique())
        ax.set_xticks(ticks, [str(t) for t in ticks])
        ax.minorticks_off()
        ax.legend(fontsize=6, loc="lower right")
        ax.set_title(f"decision at {d} ms")
        ax.set_xlabel("training contacts (generated)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("benchmark accuracy (900 contacts, 95 % CI)")
    fig.tight_layout()
    return common.save_figure(fig, path)


def report(out: Path) -> None:
    table = pd.concat([collect("in-dist_"), collect("lomo_"), collect("lomo0"),
                       collect("variety_"), collect("variety-seen_"),
                       collect("lomo-variety_"), collect("variety102_"),
                       collect("variety102-seen_"), collect("lomo-variety102_")],
                      ignore_index=True)
    table = table.drop_duplicates(["protocol", "method", "decision_ms"], keep="last")
    scaling = collect("scaling")
    if len(scaling):
        best = scaling[scaling.train_contacts == scaling.train_contacts.max()]
        table = pd.concat([table, best], ignore_index=True)
    order = {"in-distribution": 0, "leave-one-motion-out": 1, "robot-b": 2}
    table = table.assign(_o=table.protocol.map(order).fillna(3)).sort_values(
        ["_o", "protocol", "decision_ms", "family", "method"]).drop(columns="_o")
    table[COLUMNS].to_csv(out / "generalisation.csv", index=False)
    if len(scaling):
        scaling.sort_values(["method", "decision_ms", "train_contacts"]).to_csv(
            out / "scaling.csv", index=False)
        scaling_figure(scaling, out / "scaling.png")
    signals = signal_shift_table()
    signals.to_csv(out / "signal_shift.csv", index=False)
    per_motion = collect("lomo-per-motion_")
    own = own_robot_tables(out)
    with (out / "generalisation.md").open("w") as f:
        f.write("\n".join([page(table, scaling, signals, per_motion), paired_losses(),
                           selection(), own]))


def paired_losses() -> str:
    """The page's section on the unseen-motion loss with paired intervals (variety step)."""
    paths = sorted(ROWS.glob("lomo-paired-variety*.csv"))
    if not paths:
        return ""
    frames = []
    for path in paths:
        suffix = path.stem.removeprefix("lomo-paired-variety").split("_")[0]
        frames.append(pd.read_csv(path).assign(new_motions=int(suffix or 34)))
    frame = pd.concat(frames, ignore_index=True)
    return "\n".join([
        "## The unseen-motion loss, paired", "",
        "The built-in training split plus the generated new motions: fitted with every "
        "motion seen, against leave-one-motion-out on the same data (each benchmark contact "
        "predicted by the model without its motion), on the same 900 benchmark contacts; "
        "loss = in-distribution minus leave-one-motion-out accuracy, 95 % paired bootstrap "
        "interval over recordings (`skcontact.evaluation.statistics.paired_bootstrap`).", "",
        common.markdown_table(frame[["method", "new_motions", "decision_ms",
                                       "in_distribution", "leave_one_motion_out", "loss",
                                       "ci_low", "ci_high", "n_contacts"]].round(3)), ""])


def selection() -> str:
    """The page's section on the options aimed at shift, chosen on the training split."""
    path = ROWS / "select.csv"
    if not path.exists():
        return ""
    frame = pd.read_csv(path)
    wide = frame.pivot(index="decision_ms", columns="method", values="lomo_cv_accuracy")
    plain = min(wide.columns, key=len)  # the method without an option
    verdicts = []
    for option in (c for c in wide.columns if c != plain):
        change = wide[option] - wide[plain]
        kept = [f"{d:.0f} ms" for d in wide.index if change[d] >= SELECT_MARGIN]
        verdicts.append(f"- {option.removeprefix(plain + ', ')}: "
                        + ", ".join(f"{d:.0f} ms {change[d]:+.3f}" for d in wide.index)
                        + (f" — kept at {', '.join(kept)}" if kept else " — not kept"))
    return "\n".join([
        "## Options aimed at shift, chosen on the training split only", "",
        "Each option is kept at a decision time only where leave-one-motion-out "
        "cross-validation on the built-in training split (`--step select`; never the scored "
        f"contacts) gains at least {SELECT_MARGIN} over the plain method (`{plain}`); the "
        "table above shows every option's scores under every shift for the record, not as "
        "a choice.", "", common.markdown_table(frame.round(3)), "",
        "Cross-validated change (option minus plain):", "", *verdicts, ""])


def own_robot_tables(out: Path) -> str:
    """``finetune.csv`` (draw 0, k as planned) and the page's section on robot-B contacts."""
    path, paired = ROWS / "own-robot.csv", ROWS / "own-robot-paired.csv"
    if not path.exists():
        return ""
    own = pd.read_csv(path)
    # a drawn recording may keep 2 contacts (a bounce): k is the planned count
    own["k_planned"] = [0 if k == 0 else min(OWN_K, key=lambda n, k=k: abs(n - k))
                        for k in own.k]
    first = own[own.draw == 0].rename(columns={"k": "k_contacts", "k_planned": "k"})
    columns = ["method", "k", "decision_ms", "accuracy", "ci_low", "ci_high", "n_contacts"]
    # finetune.csv is shared with bench_finetune.py: each script replaces its own rows
    shared = out / "finetune.csv"
    others = pd.read_csv(shared) if shared.exists() else pd.DataFrame(columns=columns)
    others = others[~others.method.isin(set(first.method))]
    pd.concat([others, first[columns]], ignore_index=True).sort_values(
        ["decision_ms", "k", "method"], kind="stable").to_csv(shared, index=False)
    spread = own.groupby(["method", "k_planned", "decision_ms"], as_index=False).agg(
        draws=("accuracy", "size"), mean=("accuracy", "mean"), low=("accuracy", "min"),
        high=("accuracy", "max"))
    lines = ["## A few contacts of robot B (`finetune.csv`)", "",
             f"Hydra on the whole prefix fitted from scratch on k robot-B contacts (k / 3 "
             f"recordings drawn from robot-B recordings 0-{OWN_POOL - 1}, classes in turn), "
             "alone or with the 255 built-in training contacts, scored on the "
             f"{shift_len()} contacts of robot-B recordings {OWN_POOL}-299 (other "
             "placements). `finetune.csv` holds draw 0 with its recording-bootstrap "
             "interval; below, the mean and range over the draws (3 for k < 255). The "
             "network pretrained on the generated set and fine-tuned on these contacts "
             "(`init_from`) is `bench_finetune.py`'s, in `finetune.md`.", "",
             common.markdown_table(first[["method", "k", "k_contacts", "decision_ms"]]
                                     .assign(**{"accuracy [95 % CI]": [
                                         f"{r.accuracy:.3f} [{r.ci_low:.3f}, {r.ci_high:.3f}]"
                                         for r in first.itertuples()]})), "",
             common.markdown_table(spread.round(3)), ""]
    if paired.exists():
        lines += ["Paired bootstrap (the same held-out recordings resampled for both):", "",
                  common.markdown_table(pd.read_csv(paired).round(3)), ""]
    return "\n".join(lines)


def shift_len() -> int:
    return int((generated("robot-b").groups >= OWN_POOL).sum())


def _fmt(frame) -> pd.DataFrame:
    shown = frame.copy()
    shown["accuracy [95 % CI]"] = [f"{r.accuracy:.3f} [{r.ci_low:.3f}, {r.ci_high:.3f}]"
                                   for r in frame.itertuples()]
    return shown[["protocol", "method", "family", "decision_ms", "train_contacts",
                  "accuracy [95 % CI]", "n_contacts"]]


def page(table, scaling, signals, per_motion) -> str:
    lines = ["# Generalisation under shift, and data scaling (issue 23)", "",
             "Commands: `python benchmarks/bench_generalisation.py --step generate --jobs 2` "
             "(simulates the generated plans into the user's cache, "
             "`skcontact.simulation.generated`), then `python "
             "benchmarks/bench_generalisation.py --step shift`, `--step scaling`, `--step "
             "report --out benchmarks/results`. " + common.environment(1), "",
             "Every fit on recordings never scored; networks trained to convergence "
             f"(early stopping, patience {common.PATIENCE}, cap {common.CAP_EPOCHS}); "
             "intervals: 95 % bootstrap over recordings. Nothing was tuned on these "
             "contacts: the recommended configuration is the frontier's (grouped CV on the "
             "training split; the accuracy rows of `skcontact.presets.builtin_recommendations()`,"
             " those of 2026-12-21 before the compute cap — at 100 ms the same as the deployable"
             " row), robot B's parameters were "
             "fixed before any score.", "",
             "## Generalisation table", "", common.markdown_table(_fmt(table)), ""]
    if len(per_motion):
        lines += ["## Leave-one-motion-out, per motion (benchmark contacts)", "",
                  "Unseen: the held-out motion's contacts; seen: the other four motions' "
                  "contacts, by the same model.", "",
                  common.markdown_table(per_motion[["method", "decision_ms", "motion",
                                                      "unseen_accuracy", "seen_accuracy",
                                                      "n_unseen", "train_contacts"]].round(3)),
                  ""]
    if len(scaling):
        lines += ["## Data scaling (benchmark split, 900 contacts)", "",
                  "Training sets: the first n recordings of the generated scaling plan "
                  "(nominal robot, placements in no built-in split), balanced over motions "
                  "and classes. Figure: `scaling.png`.", "",
                  common.markdown_table(_fmt(scaling.sort_values(
                      ["decision_ms", "method", "train_contacts"]))), ""]
    lines += ["## How far each shift moves the signals", "",
              "Per channel (`skcontact.evaluation.channel_shift`, over contacts and the 100 "
              "samples of each segment): robot B against the benchmark split (nominal robot), "
              "the change of the mean in the benchmark's standard deviations and the ratio of "
              "spreads, over whole segments and over the 40 pre-onset (free-motion) samples; "
              "as a no-shift reference, the built-in training split (same robot and motions, "
              "other placements) against the benchmark split; "
              "and each motion against the other four (benchmark split), |mean shift| and "
              "spread ratio averaged over the five motions.", "",
              common.markdown_table(signals.round(3)), ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--step", choices=("generate", "shift", "select", "scaling",
                                           "lomo-volume", "variety", "own-robot", "report"),
                        required=True)
    parser.add_argument("--jobs", type=int, default=2,
                        help="simulation workers (generate); motions fitted in parallel "
                             "under leave-one-motion-out (shift, variety)")
    parser.add_argument("--methods", nargs="+", default=[*WINDOW_METHODS, "ConvTran"])
    parser.add_argument("--sizes", nargs="+", type=int, default=[85, 170, 340, 680, 1360],
                        help="scaling training sets (recordings; the generated plan's "
                             "prefixes: the 'training' plan's)")
    parser.add_argument("--no-lomo", action="store_true",
                        help="shift step: in-distribution and robot-b only")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    if args.step == "generate":
        from skcontact.datasets import load_simulated_contacts
        from skcontact.simulation.generated import PLANS

        for plan in PLANS.values():  # into the user's cache (skcontact simulate does one)
            load_simulated_contacts(plan.name, plan.size, n_jobs=args.jobs)
    elif args.step == "shift":
        shift_step(args.methods, lomo=not args.no_lomo, n_jobs=args.jobs)
    elif args.step == "lomo-volume":
        lomo_volume_step(args.methods, max(args.sizes))
    elif args.step == "variety":
        variety_step(args.methods, n_jobs=args.jobs)
    elif args.step == "select":
        select_step(args.methods)
    elif args.step == "own-robot":
        own_robot_step()
    elif args.step == "scaling":
        scaling_step(args.methods, args.sizes)
    else:
        report(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
