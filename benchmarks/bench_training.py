"""Training and prediction speed of the networks, per torch thread count.

On the built-in training split's windows (``ContactWindows(offset_ms=15, step=1)``: 14,674
windows of 21 channels x 40 steps, 3 classes) this measures, for

* ``ConvTran``: :class:`~skcontact.architectures.ConvTranModule` as it is ("after");
* ``ConvTran (before)``: the layer-by-layer formulation it replaced,
  ``tests/reference_convtran.py`` (same layers, weights and function);
* ``GRU 3x40`` and ``LSTM 2x48``,

the **training windows/s** of the skcontact classifier (skorch; ``train_split=None``, no
early stopping, so that both sides do the same work) and of a plain PyTorch loop on the same
module (one ``randperm`` per epoch, one gather per batch, the same optimizer, learning rate,
loss, batch size and gradient clipping); the **prediction windows/s** of the module at
batch 512 and its **latency** at batch 1 (eval mode, ``torch.no_grad``, median of many
calls); and the **achieved GFLOP/s**: training FLOPs per window times windows/s. FLOPs are
those of the matmuls and convolutions of one forward + backward pass (elementwise work is
not counted), counted by ``torch.utils.flop_counter.FlopCounterMode`` on the layer-by-layer
ConvTran (the same count is used for both ConvTran formulations: the new one recomputes
some of them) and analytically for the recurrent nets (the counter does not see the fused
CPU LSTM kernel).

A training measurement trains the classifier (one warm-up epoch, then ``--epochs`` epochs
of ``partial_fit``) and the plain loop (likewise) one epoch at a time in turn, so that both
see the same machine load; a rate is the number of windows over the median epoch time
(wall clock; ``skorch_over_plain_cpu_time`` compares process CPU time instead, which other
processes on a shared machine disturb less). Every configuration is measured
``--repeats`` times, all configurations interleaved round by round, and medians are
reported. Compare the ratios (skorch / plain, after / before) measured in the same run;
the 1-minute load average at the start and end is recorded.

Reproduce the committed results (``results/training.md``, ``results/training.csv``)::

    python benchmarks/bench_training.py --threads 1 2

``--quick`` runs tiny sizes in seconds (used by ``tests/benchmarks/test_bench_training.py``).
"""

from __future__ import annotations

import argparse
import csv
import inspect
import os
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import default_collate
from torch.utils.flop_counter import FlopCounterMode

from skcontact import ContactWindows, ConvTranClassifier, GRUClassifier, LSTMClassifier
from skcontact.datasets import load_panda_contacts
from skcontact.evaluation import median_call_ms
from skcontact.utils import torch_threads

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))
from common import machine, versions  # noqa: E402

from reference_convtran import ReferenceConvTranModule  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results"
COLUMNS = [
    "network", "threads", "skorch_windows_per_s", "plain_windows_per_s",
    "skorch_over_plain", "skorch_over_plain_cpu_time", "predict_windows_per_s_batch512",
    "predict_latency_ms_batch1",
    "train_mflop_per_window", "skorch_gflop_per_s", "plain_gflop_per_s",
]


@dataclass(frozen=True)
class Network:
    """One benchmarked network: its classifier (paper settings) and its FLOP count."""

    name: str
    classifier: type
    params: dict

    def make(self, **params):
        return self.classifier(**{**self.params, **params})


NETWORKS = [
    Network("ConvTran", ConvTranClassifier, {}),
    Network("ConvTran (before)", ConvTranClassifier, {"module": ReferenceConvTranModule}),
    Network("GRU 3x40", GRUClassifier, {}),
    Network("LSTM 2x48", LSTMClassifier, {}),
]


class ChannelsLastReference(ReferenceConvTranModule):
    """The layer-by-layer ConvTran with its convolutions in channels_last memory format."""

    def __init__(self, n_channels, n_timepoints, n_classes, emb_size=8, num_heads=1,
                 dim_ff=256, dropout=0.2):
        super().__init__(n_channels, n_timepoints, n_classes, emb_size, num_heads, dim_ff,
                         dropout)
        self.to(memory_format=torch.channels_last)

    def forward(self, X):
        series = X.unsqueeze(1).contiguous(memory_format=torch.channels_last)
        tokens = self.spatial(self.temporal(series)).squeeze(2).transpose(1, 2)
        encoded = self.position_dropout(tokens + self.position)
        x = self.norm_attention(tokens + self.attention(encoded))
        x = self.norm_feed_forward(x + self.feed_forward(x))
        return self.head(x.mean(dim=1))


#: Variants measured only when named with --networks: skorch's own per-sample batches
#: (default_collate: how the networks iterated before they gathered whole batches), the
#: layer-by-layer ConvTran in channels_last format, and torch.compile (skorch's
#: ``compile=True``; the plain loop compiles its module too; the fast ConvTran compiles
#: as its layers, see ConvTranModule.forward_layers).
PER_SAMPLE = {"iterator_train__collate_fn": default_collate,
              "iterator_valid__collate_fn": default_collate}
OPTIONAL = [
    *(Network(f"{network.name}, per-sample batches", network.classifier,
              {**network.params, **PER_SAMPLE}) for network in NETWORKS),
    Network("ConvTran (before), channels_last", ConvTranClassifier,
            {"module": ChannelsLastReference}),
    Network("ConvTran (before), torch.compile", ConvTranClassifier,
            {"module": ReferenceConvTranModule, "compile": True}),
    Network("ConvTran, torch.compile", ConvTranClassifier, {"compile": True}),
]


def load_windows(quick: bool):
    """The built-in training windows (float32) and their contacts' labels, encoded."""
    train = load_panda_contacts("train")
    windows, contact = ContactWindows(offset_ms=15, step=1).transform_with_index(train.X)
    labels = np.unique(np.asarray(train.y), return_inverse=True)[1][contact]
    if quick:  # a few windows of every contact
        keep = np.linspace(0, len(windows) - 1, 96).astype(int)
        windows, labels = windows[keep], labels[keep]
    return np.ascontiguousarray(windows, dtype=np.float32), labels.astype(np.int64)


# -- training -----------------------------------------------------------------------------
def plain_module(net, X, y) -> torch.nn.Module:
    """A fresh module of ``net``'s class and hyperparameters for the data's shape."""
    module_class = net.module
    kwargs = net.get_params_for("module")
    inferred = {"n_channels": X.shape[1], "n_timepoints": X.shape[2],
                "n_classes": len(np.unique(y))}
    accepted = inspect.signature(module_class).parameters
    return module_class(**kwargs, **{k: v for k, v in inferred.items() if k in accepted})


class PlainLoop:
    """A plain PyTorch training loop on the classifier's module and settings: one
    ``randperm`` per epoch, one gather per batch, the same optimizer, learning rate, loss,
    batch size and gradient clipping."""

    def __init__(self, net, X, y):
        torch.manual_seed(0)
        module = plain_module(net, X, y).train()
        self.optimizer = net.optimizer(module.parameters(), lr=net.lr,
                                       **net.get_params_for("optimizer"))
        self.module = torch.compile(module) if net.compile else module
        self.loss = torch.nn.CrossEntropyLoss()
        self.clip, self.batch_size = net.gradient_clip, net.batch_size
        self.X, self.y = torch.from_numpy(X), torch.from_numpy(y)

    def epoch(self) -> None:
        for batch in torch.randperm(len(self.X)).split(self.batch_size):
            self.optimizer.zero_grad()
            self.loss(self.module(self.X[batch]), self.y[batch]).backward()
            if self.clip is not None:
                torch.nn.utils.clip_grad_norm_(self.module.parameters(), self.clip)
            self.optimizer.step()


def timed(step) -> tuple[float, float]:
    """Wall-clock and process CPU seconds of ``step()``."""
    wall, cpu = time.perf_counter(), time.process_time()
    step()
    return time.perf_counter() - wall, time.process_time() - cpu


def train_epochs(network: Network, X, y, epochs: int):
    """Epoch times (wall, CPU) of the classifier and of the plain loop, the two advanced
    one epoch at a time in turn after a warm-up epoch each; and the fitted classifier."""
    net = network.make(max_epochs=1, train_split=None, patience=None, verbose=0,
                       random_state=0)
    plain = PlainLoop(net, X, y)
    net.fit(X, y)  # warm-up epochs
    plain.epoch()
    times = {"skorch": [], "plain": []}
    for _ in range(epochs):
        times["skorch"].append(timed(lambda: net.partial_fit(X, y)))
        times["plain"].append(timed(plain.epoch))
    return times, net


# -- prediction and FLOPs -----------------------------------------------------------------
def prediction_rates(module: torch.nn.Module, X, calls: int):
    """Windows/s at batch 512 and the batch-1 latency (ms), eval mode, no autograd."""
    module.eval()
    X = torch.from_numpy(X)
    big, one = X[:512], X[:1]

    with torch.no_grad():
        big_ms = median_call_ms(module, [big], n_repeats=max(3, calls // 20), warmup=1)
        return 1e3 * len(big) / big_ms, median_call_ms(module, [one], n_repeats=calls, warmup=1)


def recurrent_flops(rnn: torch.nn.RNNBase, n_timepoints: int) -> float:
    """Matmul FLOPs of one window through ``rnn``, forward + backward: 2 per multiply-add,
    backward twice the forward, less the first layer's unneeded input gradient."""
    gates = {"GRU": 3, "LSTM": 4}[rnn.mode]
    hidden, forward, first_input = rnn.hidden_size, 0, 0
    for layer in range(rnn.num_layers):
        inputs = rnn.input_size if layer == 0 else hidden
        forward += 2 * gates * hidden * (inputs + hidden) * n_timepoints
        first_input = first_input or 2 * gates * hidden * inputs * n_timepoints
    return 3 * forward - first_input


def train_flops_per_window(network: Network, X, y) -> float:
    """Training FLOPs per window (see the module docstring for what is counted)."""
    net = network.make(compile=False)
    module = plain_module(net, X, y).train()
    if hasattr(module, "rnn"):
        head = 3 * 2 * module.head.in_features * module.head.out_features
        return recurrent_flops(module.rnn, X.shape[2]) + head
    reference = plain_module(network.make(module=ReferenceConvTranModule, compile=False), X,
                             y).train()
    batch = torch.from_numpy(X[:64])
    with FlopCounterMode(display=False) as counter:
        reference(batch).sum().backward()
    return counter.get_total_flops() / len(batch)


# -- the run ------------------------------------------------------------------------------
def measure(args, X, y, report) -> None:
    """Every configuration ``args.repeats`` times, interleaved; after each round, calls
    ``report(rows, rounds)`` with one row of medians per configuration so far."""
    flops = {network.name: train_flops_per_window(network, X, y) for network in args.networks}
    samples: dict[tuple, dict[str, list]] = {}
    for rounds in range(1, args.repeats + 1):
        for threads in args.threads:
            with torch_threads(threads):
                for network in args.networks:
                    found = samples.setdefault((network.name, threads), {})
                    _measure_once(network, threads, X, y, args, found)
        report([_summary(name, threads, found, len(X), flops[name])
                for (name, threads), found in samples.items()], rounds)


def _measure_once(network, threads, X, y, args, found) -> None:
    times, net = train_epochs(network, X, y, args.epochs)
    for trainer, pairs in times.items():
        found.setdefault(trainer, []).extend(wall for wall, _ in pairs)
        found.setdefault(f"{trainer}_cpu", []).extend(cpu for _, cpu in pairs)
    big, latency = prediction_rates(net.module_, X, args.calls)
    found.setdefault("big", []).append(big)
    found.setdefault("latency", []).append(latency)
    _progress(network.name, threads, times, len(X))


def _progress(name, threads, times, n_windows) -> None:
    rates = {trainer: n_windows / statistics.median(wall for wall, _ in pairs)
             for trainer, pairs in times.items()}
    print(f"{name}, {threads} thread(s): skorch {rates['skorch']:.0f}, plain "
          f"{rates['plain']:.0f} windows/s (load {os.getloadavg()[0]:.2f})", file=sys.stderr)


def _summary(name, threads, found, n_windows, flops) -> dict:
    m = {key: statistics.median(values) for key, values in found.items()}
    skorch, plain = n_windows / m["skorch"], n_windows / m["plain"]
    return {
        "network": name, "threads": threads,
        "skorch_windows_per_s": round(skorch, 1), "plain_windows_per_s": round(plain, 1),
        "skorch_over_plain": round(skorch / plain, 3),
        "skorch_over_plain_cpu_time": round(m["plain_cpu"] / m["skorch_cpu"], 3),
        "predict_windows_per_s_batch512": round(m["big"], 1),
        "predict_latency_ms_batch1": round(m["latency"], 4),
        "train_mflop_per_window": round(flops / 1e6, 4),
        "skorch_gflop_per_s": round(flops * skorch / 1e9, 3),
        "plain_gflop_per_s": round(flops * plain / 1e9, 3),
    }


def write_csv(rows, path: Path) -> None:
    with open(path, "w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)


def _row(rows, name, threads):
    return next(r for r in rows if r["network"] == name and r["threads"] == threads)


def markdown(rows, args, n_windows, loads, rounds) -> str:
    """The results page: one table per thread count, then ConvTran after / before."""
    lines = [
        "# Training speed", "",
        f"`python benchmarks/bench_training.py {' '.join(args.argv)}`".replace(" `", "`"),
        "",
        f"{n_windows:,} training windows (21 x 40), {args.epochs} timed epoch(s) after one "
        f"warm-up epoch per fit, medians over {rounds} of {args.repeats} interleaved "
        f"repeats; {machine()}, {versions('torch')}; "
        f"1-minute load average {loads[0]:.2f} at the start, {loads[1]:.2f} at the end "
        "(a shared machine: compare ratios within this run).", "",
        "Training: the skcontact classifier (skorch, `train_split=None`, no early stopping) "
        "and a plain PyTorch loop on the same module and settings, trained one epoch at a "
        "time in turn, windows/s (wall clock; the CPU-time column compares process CPU "
        "seconds per epoch instead). Prediction: "
        "the module in eval mode under `torch.no_grad`. GFLOP/s: matmul and convolution "
        "FLOPs of forward + backward (FlopCounterMode on the layer-by-layer ConvTran, "
        "analytic for GRU/LSTM) times training windows/s.", "",
    ]
    for threads in args.threads:
        lines += [f"## {threads} torch thread{'s' if threads > 1 else ''}", "",
                  "| network | skorch windows/s | plain loop windows/s | skorch / plain "
                  "| (CPU time) | predict windows/s (batch 512) | latency ms (batch 1) "
                  "| MFLOP/window | GFLOP/s (skorch) |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for row in (r for r in rows if r["threads"] == threads):
            lines.append(
                f"| {row['network']} | {row['skorch_windows_per_s']:,.0f} "
                f"| {row['plain_windows_per_s']:,.0f} | {row['skorch_over_plain']:.3f} "
                f"| {row['skorch_over_plain_cpu_time']:.3f} "
                f"| {row['predict_windows_per_s_batch512']:,.0f} "
                f"| {row['predict_latency_ms_batch1']:.3f} "
                f"| {row['train_mflop_per_window']:.2f} | {row['skorch_gflop_per_s']:.2f} |")
        lines.append("")
    lines += _convtran_ratios(rows, args)
    return "\n".join(lines) + "\n"


def _convtran_ratios(rows, args) -> list[str]:
    names = {network.name for network in args.networks}
    if not {"ConvTran", "ConvTran (before)"} <= names:
        return []
    lines = ["## ConvTran: after / before (same run)", "",
             "| threads | training, skorch | training, plain loop | prediction, batch 512 "
             "| latency, batch 1 (before / after) |", "|---:|---:|---:|---:|---:|"]
    for threads in args.threads:
        new, old = _row(rows, "ConvTran", threads), _row(rows, "ConvTran (before)", threads)
        speedups = [new[key] / old[key] for key in (
            "skorch_windows_per_s", "plain_windows_per_s", "predict_windows_per_s_batch512")]
        speedups.append(old["predict_latency_ms_batch1"] / new["predict_latency_ms_batch1"])
        lines.append(f"| {threads} | " + " | ".join(f"{x:.2f}x" for x in speedups) + " |")
    return [*lines, ""]


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], allow_abbrev=False)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2],
                        help="torch thread counts to measure (default: 1 2)")
    parser.add_argument("--epochs", type=int, default=2, help="timed epochs per fit")
    parser.add_argument("--repeats", type=int, default=3, help="interleaved repeats")
    parser.add_argument("--calls", type=int, default=200, help="batch-1 calls timed")
    parser.add_argument("--networks", nargs="+",
                        choices=[n.name for n in NETWORKS + OPTIONAL],
                        help="networks to measure (default: the four without "
                             "'per-sample batches')")
    parser.add_argument("--quick", action="store_true", help="tiny sizes, seconds")
    parser.add_argument("--out", type=Path, default=RESULTS, help="results folder")
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    if min(args.threads) < 1 or args.epochs < 1 or args.repeats < 1 or args.calls < 1:
        parser.error("--threads, --epochs, --repeats and --calls must be >= 1")
    chosen = set(args.networks or [n.name for n in NETWORKS])
    args.networks = [n for n in NETWORKS + OPTIONAL if n.name in chosen]
    if args.quick:
        args.epochs, args.repeats, args.calls = 1, 1, 5
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    X, y = load_windows(args.quick)
    start_load = os.getloadavg()[0]
    args.out.mkdir(parents=True, exist_ok=True)

    def report(rows, rounds):  # written after every round: a long run leaves results
        write_csv(rows, args.out / "training.csv")
        page = markdown(rows, args, len(X), (start_load, os.getloadavg()[0]), rounds)
        (args.out / "training.md").write_text(page)
        if rounds == args.repeats:
            print(page)

    measure(args, X, y, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
