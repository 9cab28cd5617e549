"""Throughput side by side: skcontact's fit, batch predict and one-contact predict against
aeon's and sktime's same methods, on the same data, with accuracy beside each.

Every method is fitted on the built-in training split (255 contacts) and predicts the
``benchmark`` split (900 contacts), both cut to the whole prefix up to 100 ms after the
onset — ``ContactWindows(mode="fixed", length=None, offset_ms=100)``, the first 60 samples
of each 21-channel segment — the input of the package's 100 ms prefix classifier
(``recommended_classifier(100)``, a Hydra). The pairs:

* MiniRocket, MultiRocket, Hydra (:mod:`skcontact.classifiers.convolution_based`, default
  parameters) against aeon's classifiers of those names (default parameters), and aeon's
  MultiRocket-Hydra (skcontact has none: its row has no ratio);
* ConvTran (:class:`skcontact.ConvTranClassifier`) against sktime's
  ``ConvTranClassifierTorch`` at the same size, optimiser, learning rate, batch and epochs
  as ``bench_uea.py`` sets them, trained ``--epochs`` epochs without a validation split.

Each estimator is called directly (no ``ContactClassifier`` around it): ``fit`` (median
of ``--repeats`` fits, after an untimed fit on 20 contacts that compiles numba code),
``predict`` of the 900 contacts (median of ``--repeats``) and of one contact (median of
rounds of 10 calls, ``skcontact.evaluation.median_call_ms``), with one and with two
threads (torch, numba, BLAS and the estimators' ``n_jobs``). Ratios are the peer's time
over ours from the same run, the two sides' calls interleaved (ours, the peer's, ours,
...) so that a change of load reaches both.

aeon, like ``frontier_anchors.py``'s aeon anchors, lives in the benchmark virtual
environment ``.venv-bench`` (see that script's docstring for how to make it; it downgrades
numpy, pandas and numba); without aeon its rows are skipped with a note. The full run is
one command from the repository root: 252 s on otherwise idle cores (1-minute load 1.0
to 1.7 with the run itself), 697 s at a load of 4 to 10::

    .venv-bench/bin/python benchmarks/bench_throughput.py         # the full run (results/)
    python benchmarks/bench_throughput.py --quick --out /tmp/tp   # a few seconds, no aeon

Bounds (``--bounds`` alone, or after the tables of a full run): on one thread, each part
of our fits and batch predictions (the transform of the training and of the benchmark
contacts, the ridge head's fit, the whole fit; ConvTran's training epoch and prediction)
beside the operations it cannot do without (counted from the fitted parameters, or by
torch's FlopCounterMode) and the least time they take at the core's measured rate (a
float32 matmul's GFLOP/s; the float64 Gram matrix of each head's own features; Hydra's
convolution at its shapes is measured too): "X operations at Y G op/s = Z s at least, we
take W s"::

    .venv-bench/bin/python benchmarks/bench_throughput.py --bounds    # one to two minutes

Writes ``throughput.csv``, ``throughput.md`` (the tables, then the bounds) and
``throughput_bounds.csv`` into ``--out``; ``--bounds`` alone writes
``throughput_bounds.csv`` and ``throughput_bounds.md``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import ClassVar

import common
import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"
SEED = 0
#: Samples of the whole prefix up to 100 ms: 40 before the onset, 20 after (200 Hz).
PREFIX_SAMPLES = 60
#: Columns of throughput.csv.
COLUMNS = ["method", "library", "threads", "fit_s", "predict_s", "one_ms", "fit_cpu_s",
           "predict_cpu_s", "accuracy", "n_train", "n_predict", "load_start", "load_end"]
#: The methods, each with its peer library.
METHODS = {"MiniRocket": "aeon", "MultiRocket": "aeon", "Hydra": "aeon",
           "MultiRocket-Hydra": "aeon", "ConvTran": "sktime"}
#: ConvTran's size and training, ours and sktime's (those of ``bench_uea.py``).
CONVTRAN = {"emb_size": 16, "num_heads": 8, "lr": 1e-3, "batch_size": 16}


@dataclass(frozen=True)
class Settings:
    threads: tuple = (1, 2)
    repeats: int = 3
    one_repeats: int = 30
    epochs: int = 10
    methods: tuple = tuple(METHODS)
    quick: bool = False
    #: "with": the side-by-side tables, then the bounds; "only": the bounds alone;
    #: "without": the tables alone (--quick's default).
    bounds: str = "with"
    QUICK: ClassVar[dict] = {"threads": (1,), "repeats": 1, "one_repeats": 3, "epochs": 1,
                             "quick": True, "bounds": "without"}


def ours(method: str, threads: int, settings: Settings):
    """skcontact's estimator of ``method`` (None: skcontact has none)."""
    from skcontact import ConvTranClassifier
    from skcontact.classifiers.convolution_based import (
        HydraClassifier,
        MiniRocketClassifier,
        MultiRocketClassifier,
    )

    small = {"n_kernels": 84} if settings.quick else {}
    if method == "MiniRocket":
        return MiniRocketClassifier(n_jobs=threads, random_state=SEED, **small)
    if method == "MultiRocket":
        return MultiRocketClassifier(n_jobs=threads, random_state=SEED, **small)
    if method == "Hydra":
        return HydraClassifier(random_state=SEED)
    if method == "ConvTran":
        return ConvTranClassifier(
            module__emb_size=CONVTRAN["emb_size"], module__num_heads=CONVTRAN["num_heads"],
            lr=CONVTRAN["lr"], batch_size=CONVTRAN["batch_size"], max_epochs=settings.epochs,
            train_split=None, verbose=0, random_state=SEED)
    return None


def peer(method: str, threads: int, settings: Settings):
    """The peer library's estimator of ``method`` (None: that library is not installed)."""
    if METHODS[method] == "sktime":
        from sktime.classification.deep_learning.convtran import ConvTranClassifierTorch

        from skcontact.interop import SktimeClassifier

        return SktimeClassifier(ConvTranClassifierTorch(
            emb_size=CONVTRAN["emb_size"], num_heads=CONVTRAN["num_heads"], dim_ff=256,
            dropout=0.2, num_epochs=settings.epochs, batch_size=CONVTRAN["batch_size"],
            optimizer="RAdam",
            optimizer_kwargs={"weight_decay": 0.2, "decoupled_weight_decay": True},
            callbacks=None, lr=CONVTRAN["lr"], random_state=None), has_proba=True,
            random_state=SEED)
    if not common.has_aeon():
        return None
    from aeon.classification import convolution_based as aeon

    shared = {"n_jobs": threads, "random_state": SEED}
    if method == "MiniRocket":
        return aeon.MiniRocketClassifier(**shared)
    if method == "MultiRocket":
        return aeon.MultiRocketClassifier(**shared)
    if method == "Hydra":
        return aeon.HydraClassifier(**shared)
    return aeon.MultiRocketHydraClassifier(**shared)


def interleaved(calls: dict, repeats: int) -> tuple[dict, dict]:
    """Median wall time and median process CPU time of each ``calls[name]()`` over
    ``repeats`` rounds, in seconds; a round calls each once, in turn, so that a change of
    the machine's load between rounds reaches every side alike. CPU time (all of the
    process's threads) is what other processes on a shared machine disturb least."""
    wall = {name: [] for name in calls}
    cpu = {name: [] for name in calls}
    for _ in range(repeats):
        for name, call in calls.items():
            start, start_cpu = time.perf_counter(), time.process_time()
            call()
            wall[name].append(time.perf_counter() - start)
            cpu[name].append(time.process_time() - start_cpu)
    return ({name: statistics.median(t) for name, t in wall.items()},
            {name: statistics.median(t) for name, t in cpu.items()})


def measure(estimators: dict, train, bench, settings: Settings) -> dict:
    """Per library of ``estimators``: fit, batch and one-contact predict times and the
    accuracy, each kind of call interleaved across the libraries."""
    from sklearn.base import clone

    from skcontact.evaluation import median_call_ms

    for estimator in estimators.values():  # compiles numba code, warms caches
        clone(estimator).fit(train.X[:20], train.y[:20])
    models, predicted = {}, {}

    def fit(name):
        return lambda: models.__setitem__(name, clone(estimators[name]).fit(train.X, train.y))

    def predict(name):
        return lambda: predicted.__setitem__(name, models[name].predict(bench.X))

    load_start = os.getloadavg()[0]
    fit_s, fit_cpu_s = interleaved({name: fit(name) for name in estimators}, settings.repeats)
    predict_s, predict_cpu_s = interleaved({name: predict(name) for name in estimators},
                                           settings.repeats)
    contacts = [bench.X[i : i + 1] for i in range(10)]
    one_ms = {name: [] for name in estimators}
    for _ in range(settings.one_repeats // 10 or 1):  # rounds of 10 calls per library
        for name, model in models.items():
            one_ms[name].append(median_call_ms(model.predict, contacts, n_repeats=10,
                                               warmup=1))
    load_end = os.getloadavg()[0]
    return {name: {"fit_s": fit_s[name], "predict_s": predict_s[name],
                   "one_ms": statistics.median(one_ms[name]), "fit_cpu_s": fit_cpu_s[name],
                   "predict_cpu_s": predict_cpu_s[name],
                   "accuracy": float(np.mean(predicted[name] == bench.y)),
                   "n_train": len(train.y), "n_predict": len(bench.y),
                   "load_start": load_start, "load_end": load_end}
            for name in estimators}


def prefixes(quick: bool):
    """The training and benchmark splits cut to the prefix up to 100 ms, as writeable
    C-ordered float64 arrays (aeon's numba code has no signature for read-only ones)."""
    train, bench = common.load_splits("train", "benchmark", quick=quick, seed=SEED)
    return tuple(replace(s, X=np.array(s.X[:, :, :PREFIX_SAMPLES], dtype=np.float64,
                                       order="C"))
                 for s in (train, bench))


def run(settings: Settings, out: Path) -> list[Path]:
    start = time.perf_counter()
    train, bench = prefixes(settings.quick)
    out.mkdir(parents=True, exist_ok=True)
    written = [] if settings.bounds == "only" else side_by_side(settings, train, bench, out)
    if settings.bounds == "without":
        return written
    import pandas as pd

    rows, rates = bounds(train, bench, settings)
    csv_path = out / "throughput_bounds.csv"
    pd.DataFrame(rows, columns=BOUND_COLUMNS).to_csv(csv_path, index=False, float_format="%.6g")
    if written:  # a full run: the bounds close throughput.md, whose header names the run
        md_path = written[-1]
        md_path.write_text(md_path.read_text().rstrip("\n") + "\n\n"
                           + "\n".join(bounds_section(rows, rates)))
        return [*written, csv_path]
    md_path = out / "throughput_bounds.md"
    md_path.write_text(bounds_page(rows, rates, time.perf_counter() - start))
    return [csv_path, md_path]


def side_by_side(settings: Settings, train, bench, out: Path) -> list[Path]:
    """The side-by-side tables: throughput.csv and throughput.md in ``out``."""
    import pandas as pd
    from threadpoolctl import threadpool_limits

    from skcontact.utils import torch_threads

    start = time.perf_counter()
    rows, notes = [], []
    if not common.has_aeon():
        notes.append("aeon is not installed in this environment: its rows are skipped "
                     "(run the script with `.venv-bench`'s Python).")
    csv_path, md_path = out / "throughput.csv", out / "throughput.md"
    for threads in settings.threads:
        with threadpool_limits(threads), torch_threads(threads):
            for method in settings.methods:
                built = {library: build(method, threads, settings)
                         for library, build in (("skcontact", ours), (METHODS[method], peer))}
                built = {library: e for library, e in built.items() if e is not None}
                for library, row in measure(built, train, bench, settings).items():
                    rows.append({"method": method, "library": library, "threads": threads,
                                 **row})
                    print(f"{threads} thread(s) {method:18s} {library:9s} "
                          f"fit {row['fit_s']:.3f} s, predict {row['predict_s']:.3f} s, one "
                          f"{row['one_ms']:.2f} ms, accuracy {row['accuracy']:.3f}", flush=True)
        # written after each thread count: a long run leaves its finished part
        frame = pd.DataFrame(rows, columns=COLUMNS)
        frame.to_csv(csv_path, index=False, float_format="%.6g")
        md_path.write_text(page(frame, settings, notes, time.perf_counter() - start))
    return [csv_path, md_path]


# -- bounds: each part's arithmetic against the core's measured rate --------------------
#: Columns of throughput_bounds.csv.
BOUND_COLUMNS = ["method", "part", "gop", "rate_gop_s", "rate_of", "minimum_s", "ours_s"]


#: Calls per rate of :func:`core_rates` (short calls: the fastest is one a shared machine
#: did not interrupt).
RATE_REPEATS = 20


def best_seconds(call, repeats: int = RATE_REPEATS) -> float:
    """The fastest of ``repeats`` calls (after one untimed call), in seconds: a rate is
    what the core can do, the least disturbed call shows it best."""
    call()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def core_rates() -> dict:
    """G op/s of one thread, the fastest of :data:`RATE_REPEATS` calls: a float32 matmul
    (torch, 512³: the core's arithmetic peak as torch's BLAS reaches it), Hydra's
    convolution at its own shapes, and torch's GELU (G elements/s: ConvTran's embedding
    applies it to 4E values per channel and time point)."""
    import torch

    a = torch.randn(512, 512)
    signal = torch.randn(64, 96, 1, PREFIX_SAMPLES).contiguous(memory_format=torch.channels_last)
    kernels = torch.randn(768, 1, 1, 9)
    values = torch.randn(2**20)
    conv = lambda: torch.nn.functional.conv2d(signal, kernels, padding=(0, 4),  # noqa: E731
                                              groups=96)
    return {
        "float32 matmul 512³ (torch)": 2 * 512**3 / best_seconds(lambda: a @ a) / 1e9,
        "Hydra's conv2d (torch)": 2 * 64 * 768 * 9 * PREFIX_SAMPLES / best_seconds(conv) / 1e9,
        "GELU (torch, G elements/s)": 2**20 / best_seconds(
            lambda: torch.nn.functional.gelu(values)) / 1e9,
    }


def hydra_gop(clf, n_timepoints: int) -> float:
    """Giga-operations of Hydra's transform per window: the convolutions' multiply-adds
    (2 each), the channel subsets' sums, and per group and time point the 2 (k - 1)
    comparisons and 2 additions of the counts; both representations (T and T - 1)."""
    n_dilations, half, k = len(clf.dilations_), clf.n_groups // 2, clf.n_kernels
    per_group = clf.channels_[0].shape[-1]
    total = 0
    for length in (n_timepoints, n_timepoints - 1):
        groups = n_dilations * half
        total += groups * length * (2 * k * 9 + (per_group - 1) + 2 * (k - 1) + 2)
    return total / 1e9


def rocket_gop(parameters, n_channels: int, n_timepoints: int, statistics: int) -> float:
    """Giga-operations of one representation of MiniRocket's / MultiRocket's transform
    per window, from the fitted parameters: per dilation the nine taps' sums (9 additions
    per channel and time point), per kernel 4 additions per channel of its combination
    and time point, per bias and time point 2 operations per pooled statistic (1 for
    MiniRocket's proportion of positive values)."""
    n_per_combination, _, dilations, n_per_dilation, _ = parameters
    total, combination = 0, 0
    for index in range(len(dilations)):
        total += 9 * n_channels * n_timepoints
        for _ in range(84):
            total += 4 * int(n_per_combination[combination]) * n_timepoints
            total += statistics * int(n_per_dilation[index]) * n_timepoints
            combination += 1
    return total / 1e9


def ridge_gop(n: int, p: int, n_alphas: int, n_targets: int) -> float:
    """Giga-FLOPs of the ridge head's fit through the samples' Gram matrix: the Gram
    matrix (2 n² p), its eigendecomposition (≈ 9 n³), per penalty the leave-one-out
    residuals (≈ 2 n² (targets + 1)), the coefficients once (2 p n targets)."""
    per_alpha = 2 * n * n * (n_targets + 1)
    return (2 * n * n * p + 9 * n**3 + n_alphas * per_alpha + 2 * p * n * n_targets) / 1e9


def convtran_gflop(net, X, batch_size: int) -> tuple[float, float]:
    """Giga-FLOPs of ConvTran's matmuls and convolutions (torch's FlopCounterMode on the
    layer-by-layer formulation): a training epoch over ``X`` (forward and backward) and
    one prediction of ``X``."""
    import torch
    from torch.utils.flop_counter import FlopCounterMode

    module = net.module_
    x = torch.from_numpy(np.asarray(X, dtype=np.float32))
    with FlopCounterMode(display=False) as counter:
        module.forward_layers(x[:batch_size]).sum().backward()
    train = counter.get_total_flops() / batch_size * len(x)
    module.zero_grad()
    with torch.no_grad(), FlopCounterMode(display=False) as counter:
        module.forward_layers(x[:batch_size])
    return train / 1e9, counter.get_total_flops() / batch_size * len(x) / 1e9


def bounds(train, bench, settings: Settings) -> tuple[list[dict], dict]:
    """One thread: each part of our fits and batch predictions, its operations and the
    least time the core's measured rate allows them (work / rate), beside the time we
    take (the fastest of ``settings.repeats`` calls). Returns the rows and the rates."""
    from sklearn.base import clone
    from threadpoolctl import threadpool_limits

    from skcontact.utils import torch_threads

    rows = []
    repeats = settings.repeats
    with threadpool_limits(1), torch_threads(1):
        rates = core_rates()
        peak = rates["float32 matmul 512³ (torch)"]

        def row(method, part, gop, rate, rate_of, call=None):
            """One part; without ``call``, a share of the part before it (not timed)."""
            rows.append({"method": method, "part": part, "gop": gop, "rate_gop_s": rate,
                         "rate_of": rate_of, "minimum_s": gop / rate,
                         "ours_s": np.nan if call is None else best_seconds(call, repeats)})

        n_channels, n_timepoints = train.X.shape[1:]
        # ConvTran first: after the convolution fits, one process trained and predicted it
        # 3-8x slower on the shared machine (with or without the numba kernels)
        if "ConvTran" in settings.methods:
            net = ours("ConvTran", 1, settings).fit(train.X, train.y)
            epoch, predict = convtran_gflop(net, train.X, CONVTRAN["batch_size"])
            one_epoch = clone(net).set_params(max_epochs=1)
            row("ConvTran", f"training epoch of {len(train.y)}", epoch, peak, "float32 matmul",
                lambda: one_epoch.fit(train.X, train.y))
            # the GELU of the temporal embedding: forward, recomputed and backward in training
            gelu_values = 4 * CONVTRAN["emb_size"] * n_channels * n_timepoints / 1e9
            row("ConvTran", "  its embedding's GELU (forward, recomputed, backward)",
                3 * gelu_values * len(train.y), rates["GELU (torch, G elements/s)"], "GELU")
            row("ConvTran", f"predict of {len(bench.y)}", predict * len(bench.y) / len(train.y),
                peak, "float32 matmul", lambda: net.predict(bench.X))
            row("ConvTran", "  its embedding's GELU", gelu_values * len(bench.y),
                rates["GELU (torch, G elements/s)"], "GELU")
        fitted = {m: ours(m, 1, settings).fit(train.X, train.y)
                  for m in settings.methods if m in ("MiniRocket", "MultiRocket", "Hydra")}
        for method, clf in fitted.items():
            if method == "Hydra":
                per_window, rate, rate_of = hydra_gop(clf, n_timepoints), peak, "float32 matmul"
            else:
                statistics = 1 if method == "MiniRocket" else 8
                transformer = clf.transformer_
                sets = ([transformer.parameters] if method == "MiniRocket"
                        else [transformer.parameter, transformer.parameter1])
                per_window = sum(rocket_gop(s, n_channels, n_timepoints - i, statistics)
                                 for i, s in enumerate(sets))
                # additions and comparisons: one operation per lane where an FMA is two
                rate, rate_of = peak / 2, "float32 matmul / 2 (no FMA)"
            train_features = clf.features(train.X)
            for split, data in (("fit", train), ("predict", bench)):
                row(method, f"transform of {len(data.y)} ({split})", per_window * len(data.y),
                    rate, rate_of, lambda clf=clf, data=data: clf.features(data.X))
            n, p = train_features.shape
            head = clf.head_
            x64 = np.ascontiguousarray(train_features, dtype=np.float64)
            gram = 2 * n * n * p / best_seconds(lambda x64=x64: x64 @ x64.T) / 1e9
            rates[f"{method}'s float64 Gram X Xᵀ (numpy)"] = gram
            row(method, f"ridge head fit ({n} × {p})",
                ridge_gop(n, p, len(head[-1].alphas), len(clf.classes_)), gram,
                "float64 Gram", lambda head=head, f=train_features: clone(head).fit(f, train.y))
            row(method, f"whole fit of {n}", np.nan, np.nan, "",
                lambda clf=clf: clone(clf).fit(train.X, train.y))
    return rows, rates


def bounds_section(rows: list[dict], rates: dict) -> list[str]:
    """The bounds' section of a page: the core's rates, per part its work, the least time
    that work takes at the rate and the time we take, as a table and in words."""
    import pandas as pd

    frame = pd.DataFrame(rows, columns=BOUND_COLUMNS)
    frame["ours / minimum"] = frame.ours_s / frame.minimum_s
    shown = frame.rename(columns={"gop": "work (G op)", "rate_gop_s": "rate (G op/s)",
                                  "rate_of": "rate of", "minimum_s": "minimum (s)",
                                  "ours_s": "ours (s)"})
    words = [f"- {r.method}, {r.part}: {r.gop:.3g} G op at {r.rate_gop_s:.3g} G op/s = "
             f"{r.minimum_s:.3g} s at least; we take {r.ours_s:.3g} s "
             f"({r.ours_s / r.minimum_s:.1f}x the minimum)."
             if np.isfinite(r.gop) and np.isfinite(r.ours_s)
             else f"- {r.method}, {r.part.strip()}: {r.gop:.3g} G op at {r.rate_gop_s:.3g} "
             f"G op/s = {r.minimum_s:.3g} s at least (a share of the part above)."
             if np.isfinite(r.gop) else f"- {r.method}, {r.part}: we take {r.ours_s:.3g} s."
             for r in frame.itertuples()]
    return [
        "## Bounds: each part's work against the core's measured rate (one thread)",
        "",
        "Rates (GFLOP/s, one thread, the fastest of the repeats): "
        + "; ".join(f"{name}: {rate:.1f}" for name, rate in rates.items()) + ".",
        "",
        "Work: the operations a part cannot do without (Hydra: the convolutions' "
        "multiply-adds, the channel sums and the counts' comparisons and additions; "
        "MiniRocket / MultiRocket: the taps' sums, the kernels' additions and the pooling, "
        "from the fitted parameters; the ridge head: the Gram matrix, its "
        "eigendecomposition, the leave-one-out residuals and the coefficients; ConvTran: "
        "its matmuls' and convolutions' FLOPs, FlopCounterMode). Minimum: work / rate, "
        "the time the part would take if every operation ran at the core's measured rate "
        "(additions and comparisons count one per SIMD lane where an FMA counts two). "
        "Ours: the fastest of the repeats of the part alone (the transform: "
        "`features`; the head: its `fit` on the training features; ConvTran: one epoch's "
        "`fit`, including its set-up).",
        "",
        common.markdown_table(shown.round(4)),
        "",
        *words,
        "",
    ]


def bounds_page(rows: list[dict], rates: dict, total_s: float) -> str:
    """throughput_bounds.md (``--bounds`` alone): :func:`bounds_section` under a title."""
    return "\n".join([
        "# Throughput bounds",
        "",
        f"Generated by `benchmarks/bench_throughput.py --bounds` in {total_s:.0f} s. "
        f"{common.environment(None)}.",
        "",
        *bounds_section(rows, rates),
    ])


def load_note(frame) -> str:
    """A warning when the machine was busier than half its CPUs during the run (the
    1-minute load average before and after each method's measurement)."""
    cpus = os.cpu_count() or 1
    loads = frame[["load_start", "load_end"]].to_numpy() if len(frame) else np.zeros(1)
    if loads.max() <= cpus / 2:
        return ""
    return (f"**Measured under load** (1-minute load average {loads.min():.1f} to "
            f"{loads.max():.1f} on {cpus} CPUs, per method in the tables): every wall time "
            "is an upper bound and the same call varies between runs; compare the ratios, "
            "whose two times come from the same run one after the other (the CPU-time "
            "ratios are the least disturbed), and re-run on idle cores for absolute figures.")


def ratios(frame):
    """Per method and thread count: the peer's time over ours (fit, batch, one contact)
    and both accuracies; NaN where one side is missing."""
    import pandas as pd

    table = []
    for (method, threads), group in frame.groupby(["method", "threads"], sort=False):
        mine = group[group.library == "skcontact"]
        theirs = group[group.library != "skcontact"]
        row = {"method": method, "threads": threads,
               "peer": theirs.library.iloc[0] if len(theirs) else "—"}
        size = bench_size(frame)
        for column, name in (("fit_s", "fit"), ("predict_s", f"predict {size}"),
                             ("one_ms", "one contact"), ("fit_cpu_s", "fit CPU"),
                             ("predict_cpu_s", f"predict {size} CPU")):
            row[f"{name}: peer / ours"] = (theirs[column].iloc[0] / mine[column].iloc[0]
                                           if len(mine) and len(theirs) else np.nan)
        row["accuracy ours / peer"] = (
            f"{mine.accuracy.iloc[0] if len(mine) else np.nan:.3f} / "
            f"{theirs.accuracy.iloc[0] if len(theirs) else np.nan:.3f}")
        table.append(row)
    return pd.DataFrame(table)


def bench_size(frame) -> int:
    return int(frame.n_predict.iloc[0]) if len(frame) else 0


def page(frame, settings: Settings, notes, total_s: float) -> str:
    lines = [
        "# Throughput side by side: skcontact against aeon and sktime",
        "",
        "Generated by `benchmarks/bench_throughput.py`"
        + (" (`--quick`: a subset, small kernels, not a result)" if settings.quick else "")
        + f" in {total_s:.0f} s. {common.environment(None)}; "
        + common.versions("numpy", "numba", "sktime", "aeon") + ".",
        "",
        f"Data: the built-in training split ({len(frame) and int(frame.n_train.iloc[0])} "
        f"contacts) and benchmark split ({bench_size(frame)} contacts), each the whole "
        f"prefix up to 100 ms ({PREFIX_SAMPLES} samples × 21 channels). Fit: median of "
        f"{settings.repeats} fits; batch predict: median of {settings.repeats} predictions "
        f"of the {bench_size(frame)} contacts; one contact: median over "
        f"{max(settings.one_repeats // 10, 1)} rounds of each round's median of 10 calls; "
        f"the two sides' calls interleaved. ConvTran: {settings.epochs} epochs, batch "
        f"{CONVTRAN['batch_size']}, no validation split. Ratios > 1: skcontact is faster; "
        "each ratio's two times come from the same run, one after the other. CPU: the "
        "process's CPU seconds of the same calls (median), all its threads; load: the "
        "1-minute load average before and after each method's measurement.",
        "",
        *[f"*{note}*\n" for note in notes],
        *([load_note(frame), ""] if load_note(frame) else []),
    ]
    for threads in settings.threads:
        part = frame[frame.threads == threads]
        if not len(part):
            continue
        shown = part.drop(columns=["threads", "n_train", "n_predict"]).rename(columns={
            "fit_s": "fit (s)", "predict_s": f"predict {bench_size(frame)} (s)",
            "one_ms": "one contact (ms)", "fit_cpu_s": "fit CPU (s)",
            "predict_cpu_s": f"predict {bench_size(frame)} CPU (s)", "load_start": "load before",
            "load_end": "load after"})
        lines += [f"## {threads} thread{'s' if threads > 1 else ''}", "",
                  common.markdown_table(shown.round(4)), "",
                  "Peer's time over ours:", "",
                  common.markdown_table(ratios(part).drop(columns="threads").round(2)), ""]
    return "\n".join(lines)


def settings_from(args) -> Settings:
    settings = Settings(**Settings.QUICK) if args.quick else Settings()
    changes = {}
    if args.threads:
        changes["threads"] = tuple(args.threads)
    if args.repeats:
        changes["repeats"] = args.repeats
    if args.epochs:
        changes["epochs"] = args.epochs
    if args.methods:
        unknown = sorted(set(args.methods) - set(METHODS))
        if unknown:
            raise SystemExit(f"--methods: unknown {unknown}; choose from {list(METHODS)}")
        changes["methods"] = tuple(args.methods)
    if args.bounds:
        changes["bounds"] = "only"
    return replace(settings, **changes)


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="a subset of the contacts, small kernels, 1 epoch, 1 thread")
    parser.add_argument("--threads", type=common.positive_int, nargs="+",
                        help="thread counts to measure (default 1 2)")
    parser.add_argument("--repeats", type=common.positive_int,
                        help="fits and batch predictions per median (default 3)")
    parser.add_argument("--epochs", type=common.positive_int,
                        help="ConvTran's training epochs (default 10)")
    parser.add_argument("--methods", nargs="+", help=f"a subset of {list(METHODS)}")
    parser.add_argument("--bounds", action="store_true",
                        help="only the bounds (throughput_bounds.md: each part's work against "
                             "the core's measured rate), one thread; a full run writes both")
    parser.add_argument("--out", type=Path, default=RESULTS)
    return parser.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    for path in run(settings_from(args), args.out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
