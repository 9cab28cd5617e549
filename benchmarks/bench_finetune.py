"""Pretrain ConvTran on simulation, fine-tune it on a few contacts of robot B.

Steps (each caches what it computes in ``benchmarks/.cache/finetune/`` and skips it when
it is there):

* ``pretrain`` — ConvTran on the whole prefix deciding at 100 ms (the geometry of
  ``skcontact.presets.decide_at(100, ..., prefix=True)``: one window of 60 samples per
  contact), fitted on the 680 recordings of the generated ``scaling`` plan (nominal robot,
  new placements, ~2,000 contacts) under the protocol (``common.py``: early stopping on
  10 % of the recordings, patience ``PATIENCE``, cap ``CAP_EPOCHS``), timed, saved with
  ``skcontact.save`` to ``--pretrained`` (default: the cache; delete the cached file to
  rebuild it) — never into the installed package: to ship it, copy the file over
  ``src/skcontact/classifiers/deep_learning/data/convtran_prefix100_generated680.skc``
  in a source checkout (what ``skcontact.classifiers.deep_learning.pretrained_path()``
  reads);
* ``finetune`` — on k = 15 / 30 / 90 / 255 contacts of robot B's pool (recordings < 150
  of the ``robot-b`` plan, k / 3 recordings balanced over classes, 3 draws for k < 255):
  ConvTran initialised from the pretrained weights (``init_from``) and fine-tuned (all
  layers; at a tenth of the learning rate; the head only, the network's
  ``trainable="head"``; each also with batches of 16), ConvTran from scratch, ConvTran and Hydra
  from scratch on the 680 generated recordings plus the k contacts, and Hydra /
  MultiRocket on the whole prefix from scratch, each scored on robot B's 150 held-out
  recordings (groups >= 150);
* ``report`` — ``finetune.csv`` (method, k, decision_ms, accuracy, ci_low, ci_high,
  n_contacts; draw 0), ``finetune_runs.csv`` (every draw, with fit times and epochs),
  ``finetune_paired.csv`` and ``finetune.md`` with paired-bootstrap intervals (recordings
  as groups). Hydra on robot B's contacts at 50 / 100 / 200 ms, alone and with the
  built-in training split: ``bench_own_robot.py``.

    python benchmarks/bench_finetune.py --step pretrain [--pretrained FILE]
    python benchmarks/bench_finetune.py --step finetune
    python benchmarks/bench_finetune.py --step report --out benchmarks/results

The generated sets come from ``skcontact.datasets.load_simulated_contacts`` (the user's
cache, simulated on first use; ``skcontact simulate`` fills it ahead); ``--quick``
pretrains on 85 recordings for 2 epochs and fits k = 15 only, in separate cache files.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import common
import numpy as np

#: Generated sets (``skcontact.simulation.generated``) and this script's cache.
CACHE = Path(__file__).parent / ".cache"
OUT = CACHE / "finetune"
#: The decision time of every pipeline here (ms after the onset).
DECISION_MS = 100
#: Recordings of the scaling plan to pretrain on.
PRETRAIN_RECORDINGS = 680


def cached_model(quick: bool = False) -> Path:
    """The cached pretrained model (``--quick``: a smoke run's, apart)."""
    tag = "_quick" if quick else ""
    return OUT / f"convtran_prefix{DECISION_MS}_scaling{PRETRAIN_RECORDINGS}{tag}.skc"


def generated(name, n):
    """A generated plan's contacts (the user's cache, simulated on first use);
    ``"scaling"`` is the ``"training"`` plan."""
    from skcontact.datasets import load_simulated_contacts

    return load_simulated_contacts({"scaling": "training"}.get(name, name), n)


def convtran(seed: int = 0, quick: bool = False, **params):
    """ConvTran on the whole prefix, deciding at ``DECISION_MS``, under the protocol."""
    from skcontact import ConvTranClassifier
    from skcontact.presets import decide_at

    net = ConvTranClassifier(random_state=seed, **{**common.fit_params(quick), **params})
    return decide_at(DECISION_MS, net, prefix=True, random_state=seed)


def pretrain_step(quick: bool = False, path: Path | None = None) -> Path:
    """Pretrain on the generated scaling recordings, timed: the model at ``path``
    (default :func:`cached_model`) and its log beside it."""
    import skcontact
    from skcontact.utils import torch_threads

    path = cached_model(quick) if path is None else path
    if path.exists():
        return path
    train = generated("scaling", 85 if quick else PRETRAIN_RECORDINGS)
    clf = convtran(quick=quick, verbose=1)
    with torch_threads(1):
        fitted = common.fit(clf, train)
    net = clf.estimator_
    info = {"recordings": len(set(train.groups)), "contacts": len(train),
            "fit_s": fitted.fit_s, "epochs_run": fitted.epochs_run,
            "best_epoch": fitted.best_epoch, "capped": bool(fitted.capped),
            "cap_epochs": int(net.max_epochs), "patience": int(net.patience),
            "parameters": int(sum(p.numel() for p in net.module_.parameters())),
            "environment": common.environment(1)}
    path.parent.mkdir(parents=True, exist_ok=True)
    skcontact.save(clf, path)
    path.with_suffix(".json").write_text(json.dumps(info, indent=1))
    print(f"pretrained in {fitted.fit_s:.0f} s: {info}; wrote {path}", flush=True)
    return path


# -- fine-tuning on robot B ---------------------------------------------------------------
#: Contacts of robot B to fit on (k / 3 recordings; a recording with a bounce keeps 2).
K = (15, 30, 90, 255)
#: Draws of the k recordings (one for k = 255: 85 of the pool's 150 recordings).
DRAWS = 3
#: Robot-B recordings drawn from (plan positions below it) and held out (from it on).
POOL = 150
PRETRAINED = "ConvTran, whole prefix, pretrained"
#: Fine-tuning's learning rate in the "lr / 10" variant (ConvTran's default: 3e-3).
SMALL_LR = 3e-4
#: Batch size of the ", batch 16" variants. ConvTran's default (256) is one optimiser step
#: per epoch on <= 255 windows, so early stopping (patience 20 epochs) ends a fit from
#: scratch after ~20-40 steps: the batch-256 scratch fits predicted one class. Added after
#: seeing that (the reason, not a score on robot B); both are reported.
SMALL_BATCH = 16
BATCH_TAG = ", batch 16"
#: Methods fitted on the pretraining set plus the robot-B contacts.
GENERATED = " + generated"
#: The methods (key: name in the results). The fine-tuning variants were all fixed before
#: any was scored; the page reports every one of them, none is selected on robot B.
METHODS = {
    "pretrained, fine-tuned": f"{PRETRAINED} + fine-tuned (all layers)",
    "pretrained, fine-tuned, lr / 10": f"{PRETRAINED} + fine-tuned (all layers, lr 3e-4)",
    # "Freezer": how the committed runs froze the other layers, the same training as the
    # network's trainable="head" that the script now uses
    # (tests/classifiers/deep_learning/test_pretrained.py)
    "pretrained, head only": f"{PRETRAINED} + fine-tuned (head only, Freezer)",
    "pretrained, fine-tuned, batch 16": f"{PRETRAINED} + fine-tuned (all layers, batch 16)",
    "pretrained, fine-tuned, lr / 10, batch 16":
        f"{PRETRAINED} + fine-tuned (all layers, lr 3e-4, batch 16)",
    "pretrained, head only, batch 16": f"{PRETRAINED} + fine-tuned (head only, Freezer, "
                                       "batch 16)",
    "scratch": "ConvTran, whole prefix, robot-B only (scratch)",
    "scratch, batch 16": "ConvTran, whole prefix, robot-B only (scratch, batch 16)",
    "scratch + generated": "ConvTran, whole prefix, 680 generated recordings + robot-B "
                           "(scratch)",
    "Hydra": "Hydra, whole prefix, robot-B only (scratch)",
    "MultiRocket": "MultiRocket, whole prefix, robot-B only (scratch)",
    "Hydra + generated": "Hydra, whole prefix, 680 generated recordings + robot-B (scratch)",
}
#: The pretrained network alone (k = 0).
ZERO = f"{PRETRAINED}, not fine-tuned"


def runs(quick: bool = False) -> Path:
    """Where each fit's predictions are cached (``--quick``: apart)."""
    return OUT / ("runs_quick" if quick else "runs")


def robot_b():
    """Robot B's pool (recordings < POOL) and held-out recordings (>= POOL)."""
    import numpy as np

    from skcontact.simulation.generated import ROBOT_B_RECORDINGS

    data = generated("robot-b", ROBOT_B_RECORDINGS)
    return (data.subset(np.flatnonzero(data.groups < POOL)),
            data.subset(np.flatnonzero(data.groups >= POOL)))


def method_classifier(key: str, seed: int, path: Path, quick: bool):
    """The unfitted classifier of a method (a key of METHODS)."""
    from skcontact.presets import decide_at, fast_classifier

    params = {"batch_size": SMALL_BATCH} if key.endswith(BATCH_TAG) else {}
    key = key.removesuffix(BATCH_TAG)
    if key == "pretrained, fine-tuned":
        return convtran(seed, quick, init_from=str(path), **params)
    if key == "pretrained, fine-tuned, lr / 10":
        return convtran(seed, quick, init_from=str(path), lr=SMALL_LR, **params)
    if key == "pretrained, head only":
        return convtran(seed, quick, init_from=str(path), trainable="head", **params)
    if key.startswith("scratch"):
        return convtran(seed, quick, **params)
    name = key.removesuffix(GENERATED)
    return decide_at(DECISION_MS, fast_classifier(name, random_state=seed), prefix=True,
                     random_state=seed)


def run_file(key: str, k: int, draw: int, quick: bool = False) -> Path:
    """The cached predictions of one fit."""
    slug = key.replace(" ", "_").replace(",", "").replace("/", "div")
    return runs(quick) / f"{slug}_k{k}_draw{draw}.npz"


def finetune_run(key, k, draw, pool, held, path, quick):
    """Fit one method on draw ``draw`` of k robot-B contacts; its predictions on ``held``
    and what the fit cost, cached in :func:`runs`."""
    from skcontact.datasets import ContactSet
    from skcontact.utils import torch_threads

    out = run_file(key, k, draw, quick)
    if out.exists():
        return out
    ids = common.own_recordings(pool, k // 3, draw)
    own = pool.subset(np.flatnonzero(np.isin(pool.groups, ids)))
    data = own
    if key.endswith(GENERATED):
        simulated = generated("scaling", PRETRAIN_RECORDINGS)
        data = ContactSet.concat([simulated, own]) if k else simulated
    clf = method_classifier(key, draw, path, quick)
    with torch_threads(1):
        fitted = common.fit(clf, data)
        y_pred = clf.predict(held.X)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez(out, y_pred=np.asarray(y_pred).astype(str), k_contacts=len(own) if k else 0,
             train_contacts=len(data), fit_s=fitted.fit_s,
             epochs_run=-1 if fitted.epochs_run is None else fitted.epochs_run,
             best_epoch=-1 if fitted.best_epoch is None else fitted.best_epoch,
             capped=fitted.epochs_run is not None and fitted.capped)
    print(f"{key:24s} k={k:3d} draw {draw}: {np.mean(y_pred == held.y):.3f} "
          f"({len(data)} contacts, {fitted.fit_s:.0f} s, epochs {fitted.epochs_run}, best "
          f"{fitted.best_epoch})", flush=True)
    return out


def finetune_step(methods, quick: bool = False) -> None:
    """Every method on every k and draw (the pretrained model first, then cached runs)."""
    import skcontact

    path = pretrain_step(quick)
    pool, held = robot_b()
    zero = run_file("pretrained", 0, 0, quick)
    if not zero.exists():
        zero.parent.mkdir(parents=True, exist_ok=True)
        y_pred = skcontact.load(path).predict(held.X).astype(str)
        np.savez(zero, y_pred=y_pred, k_contacts=0, train_contacts=0, fit_s=0.0, epochs_run=0,
                 best_epoch=0, capped=False)
    for k in K[:1] if quick else K:
        for draw in range(DRAWS if k < K[-1] else 1):
            for key in methods:
                finetune_run(key, k, draw, pool, held, path, quick)
    if "Hydra" + GENERATED in methods:  # (ConvTran on the generated set alone: pretrained)
        finetune_run("Hydra" + GENERATED, 0, 0, pool, held, path, quick)


# -- the report ----------------------------------------------------------------------------
COLUMNS = ["method", "k", "decision_ms", "accuracy", "ci_low", "ci_high", "n_contacts"]


def collect(held, quick: bool = False):
    """Every cached run: one row per method, k and draw, with its predictions."""
    import pandas as pd

    from skcontact.evaluation import frontier_row

    found = [("pretrained", ZERO, 0, 0), ("Hydra" + GENERATED, METHODS["Hydra" + GENERATED],
                                          0, 0)] + [
        (key, name, k, draw) for key, name in METHODS.items() for k in K
        for draw in range(DRAWS if k < K[-1] else 1)]
    rows, predicted = [], {}
    for key, name, k, draw in found:
        path = run_file(key, k, draw, quick)
        if not path.exists():
            continue
        run = np.load(path)
        y_pred = run["y_pred"]
        r = frontier_row(name, "", DECISION_MS, held.y, y_pred, held.groups)
        rows.append({**{c: r[c] for c in COLUMNS if c != "k"}, "k": k, "draw": draw,
                     "k_contacts": int(run["k_contacts"]),
                     "train_contacts": int(run["train_contacts"]),
                     "fit_s": float(run["fit_s"]), "epochs_run": int(run["epochs_run"]),
                     "best_epoch": int(run["best_epoch"]), "capped": bool(run["capped"])})
        predicted[name, k, draw] = y_pred
    return pd.DataFrame(rows), predicted


#: What the methods that use the simulation are compared with: from scratch on robot B's
#: contacts alone, and the pretrained network without fine-tuning.
REFERENCES = ("scratch, batch 16", "scratch", "Hydra", "MultiRocket")


def with_simulation() -> list[str]:
    """The methods that use the generated (simulated) recordings."""
    return [name for key, name in METHODS.items()
            if key.startswith("pretrained") or key.endswith(GENERATED)]


def paired_rows(held, predicted) -> list[dict]:
    """Draw 0's paired bootstraps: each method that uses the simulation against each
    reference at the same k and against the pretrained network alone, and at k = 30
    against the references at 255 (the goal)."""
    from skcontact.evaluation.statistics import paired_bootstrap

    references = [METHODS[key] for key in REFERENCES]
    pairs = [((a, k), (b, k)) for a in with_simulation() for k in K for b in references]
    pairs += [((a, k), (ZERO, 0)) for a in with_simulation() for k in K]
    pairs += [((a, 30), (b, K[-1])) for a in with_simulation() for b in references]
    rows = []
    for (a, ka), (b, kb) in pairs:
        pred_a, pred_b = predicted.get((a, ka, 0)), predicted.get((b, kb, 0))
        if pred_a is None or pred_b is None:
            continue
        c = paired_bootstrap(held.y, pred_a, pred_b, held.groups, random_state=0)
        rows.append({"a": a, "k_a": ka, "b": b, "k_b": kb, "accuracy_a": c.accuracy_a,
                     "accuracy_b": c.accuracy_b, "difference": c.difference,
                     "ci_low": c.ci_low, "ci_high": c.ci_high, "n_contacts": c.n_contacts})
    return rows


def cell(rows) -> str:
    """Draw 0's accuracy with its interval, and the range over the draws if several."""
    first = rows[rows.draw == 0].iloc[0]
    text = common.interval(first.accuracy, first.ci_low, first.ci_high)
    if len(rows) > 1:
        text += f" ({rows.accuracy.min():.3f}-{rows.accuracy.max():.3f})"
    return text


def accuracy_table(runs_table):
    """Methods x k at 100 ms."""
    import pandas as pd

    names = [ZERO, *METHODS.values()]
    out = []
    for name in names:
        mine = runs_table[runs_table.method == name]
        if mine.empty:
            continue
        row = {"method": name}
        for k in (0, *K):
            at = mine[mine.k == k]
            row[f"k = {k}"] = cell(at) if len(at) else ""
        out.append(row)
    frame = pd.DataFrame(out)
    return frame.loc[:, (frame != "").any(axis=0)]


def cost_table(runs_table):
    """Per method: median fit time, epochs, best epoch and fits that reached the cap."""
    fits = runs_table[runs_table.k > 0]
    return fits.groupby("method", sort=False).agg(
        fits=("fit_s", "size"), median_fit_s=("fit_s", "median"),
        median_epochs=("epochs_run", "median"), median_best_epoch=("best_epoch", "median"),
        capped=("capped", "sum")).reset_index().round(1)


#: The references the page's tables show (``finetune_paired.csv`` has them all): ConvTran
#: from scratch at batch 256 predicts one class and is left out of them.
SHOWN = (METHODS["scratch, batch 16"], METHODS["Hydra"], METHODS["MultiRocket"])


def paired_table(paired):
    """Same-k comparisons: one row per (a, b), the differences a - b per k."""
    import pandas as pd

    shown = paired.b.isin(SHOWN[:2])
    same = pd.concat([paired[(paired.k_a == paired.k_b) & shown], paired[paired.k_b == 0]])
    same = same.copy()
    same["cell"] = [common.interval(r.difference, r.ci_low, r.ci_high, signed=True)
                    for r in same.itertuples()]
    wide = same.pivot_table(index=["a", "b"], columns="k_a", values="cell", aggfunc="first",
                            sort=False)
    wide.columns = [f"k = {k}" for k in wide.columns]
    return wide.reset_index().fillna("")


def goal_table(paired):
    """The goal: the methods using the simulation at k = 30 against 255 from scratch."""
    goal = paired[(paired.k_a == 30) & (paired.k_b == K[-1]) & paired.b.isin(SHOWN)]
    return goal.assign(**{
        "k = 30": goal.accuracy_a.round(3), "255 from scratch": goal.accuracy_b.round(3),
        "difference [95 % CI]": [
            common.interval(r.difference, r.ci_low, r.ci_high, signed=True)
            for r in goal.itertuples()],
        "goal": ["met" if r.difference >= 0 else f"missed by {-r.difference:.3f}"
                 for r in goal.itertuples()],
    })[["a", "b", "k = 30", "255 from scratch", "difference [95 % CI]", "goal"]]


def page(runs_table, paired, n_held: int) -> str:
    """``finetune.md``."""
    import skcontact

    info = json.loads(cached_model().with_suffix(".json").read_text())
    history = skcontact.load(cached_model()).estimator_.history
    best = history[info["best_epoch"] - 1]
    ended = ("the cap reached" if info["capped"] else
             f"stopped by early stopping ({info['patience']} epochs without a better "
             "validation loss)")
    return "\n".join([
        "# Pretrain on simulation, fine-tune on robot B", "",
        "Written by `benchmarks/bench_finetune.py` (see its docstring for the commands). "
        f"Every pipeline decides {DECISION_MS} ms after the onset on the whole prefix (one "
        "window of 21 channels x 60 samples per contact, `skcontact.presets.decide_at("
        f"{DECISION_MS}, ..., prefix=True)`). Scored on the {n_held} contacts of robot B's "
        f"held-out recordings ({POOL}-299, placements no fit saw); intervals are 95 % "
        "recording-bootstrap intervals; nothing was tuned on these contacts.", "",
        "## Pretraining", "",
        f"ConvTranClassifier ({info['parameters']:,} parameters, the class defaults) on the "
        f"{info['recordings']} recordings ({info['contacts']:,} contacts) of the generated "
        "`scaling` plan (nominal simulated Panda), early stopping on 10 % of the recordings "
        f"(patience {info['patience']}, cap {info['cap_epochs']}): "
        f"**{info['fit_s']:.0f} s**, {info['epochs_run']} epochs, best epoch "
        f"{info['best_epoch']}, {ended}; at the best epoch, validation loss "
        f"{best['valid_loss']:.3f} and accuracy {best['valid_acc']:.3f} (one window per "
        "contact, the held-out nominal recordings). "
        f"{info['environment']}.", "",
        "## Accuracy on robot B's held-out recordings", "",
        "k robot-B contacts (k / 3 recordings of robot-B recordings 0-149, classes in turn; "
        "the draws of `bench_generalisation.py --step own-robot`): draw 0 with its interval, "
        "in brackets the range over 3 draws (1 draw at k = 255). Fine-tuning = `init_from` "
        "the pretrained model, then the same protocol as every fit (early stopping on 10 % "
        "of the k contacts' recordings, patience 20, cap 400). The variants were fixed "
        "before any was scored and all are shown, but the batch-16 ones: ConvTran's batch "
        "of 256 is one optimiser step per epoch on <= 255 windows, and the batch-256 fits "
        "from scratch stopped early predicting one class (0.336); the batch-16 variants "
        "were added for that reason. k is the planned count: a drawn recording whose "
        "object bounced keeps 2 contacts (89 and 254 in some draws; `finetune_runs.csv` "
        "has the counts, fit times and epochs of every fit).", "",
        common.markdown_table(accuracy_table(runs_table)), "",
        "Fit cost (wall-clock, one torch thread, 2 shared cores under load):", "",
        common.markdown_table(cost_table(runs_table)), "",
        "## Paired comparisons (draw 0)", "",
        "Both methods' predictions on the same bootstrap resamples of the held-out "
        "recordings (`skcontact.evaluation.statistics.paired_bootstrap`); difference = a - b; "
        "against ConvTran from scratch (batch 16), Hydra from scratch and the pretrained "
        "network alone (every pair, MultiRocket and batch 256 included: "
        "`finetune_paired.csv`).",
        "", common.markdown_table(paired_table(paired)), "",
        "## The goal: with the simulation, k = 30 at least as accurate as 255 from scratch",
        "", common.markdown_table(goal_table(paired)), "",
    ])


def report_step(out: Path, quick: bool = False) -> None:
    """``finetune.csv``, ``finetune_paired.csv`` and ``finetune.md`` from the cached runs."""
    import pandas as pd

    _, held = robot_b()
    runs_table, predicted = collect(held, quick)
    first = runs_table[runs_table.draw == 0]
    table = first[COLUMNS].sort_values(["decision_ms", "k", "method"], kind="stable")
    out.mkdir(parents=True, exist_ok=True)
    table[COLUMNS].to_csv(out / "finetune.csv", index=False)
    runs_table.to_csv(out / "finetune_runs.csv", index=False)
    paired = pd.DataFrame(paired_rows(held, predicted))
    paired.to_csv(out / "finetune_paired.csv", index=False)
    (out / "finetune.md").write_text(page(runs_table, paired, len(held)))
    print(f"wrote {out / 'finetune.md'}", flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--step", choices=("pretrain", "finetune", "report"), required=True)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    parser.add_argument("--methods", nargs="+", choices=tuple(METHODS), default=tuple(METHODS))
    parser.add_argument("--pretrained", type=Path, default=None,
                        help="pretrain step: the model file to write (default: the cache, "
                             f"{cached_model().relative_to(Path(__file__).parent)})")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    if args.step == "pretrain":
        pretrain_step(args.quick, args.pretrained)
    elif args.step == "finetune":
        finetune_step(args.methods, args.quick)
    else:
        report_step(args.out, args.quick)
    print(f"{args.step}: {time.perf_counter() - start:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
