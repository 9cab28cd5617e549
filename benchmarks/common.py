"""What the benchmark scripts share: the protocol every fit follows, the splits, the
run options, the machine and the pages' tables.

Training to convergence: each network trains with the package's defaults (learning rate,
batch size, optimiser of its class) until early stopping on the validation recordings
(10 % of the training recordings, grouped: never a window split) has seen no better
validation loss for ``PATIENCE`` epochs, best weights restored; ``CAP_EPOCHS`` is a cap that
no fit should reach (each result row says whether it did). Nothing is tuned on test
contacts: selection uses validation recordings or grouped cross-validation on the
training recordings only.

Shared by the scripts (no script imports another one; ``tests/test_architecture.py``
checks): the built-in splits and ``--quick``'s subset (:func:`load_splits`, the
package's ``commands.quick_subset``), a run's :class:`Settings` and their quick variant,
``--jobs`` / ``--threads`` / ``--seeds`` (:func:`add_run_options`, :func:`positive_int`),
the frontier's candidate pipelines (:func:`decide_at`), the machine and library versions
(:func:`machine`, :func:`versions`, :func:`environment`), intervals and tables for the
pages (:func:`interval`, :func:`mean_std`, :func:`markdown_table`, :func:`save_figure`),
memory (:func:`rss_kb`), a synthetic recording (:func:`plausible_recording`) and whether
aeon is installed (:func:`has_aeon`). A call is timed by
``skcontact.evaluation.median_call_ms``.

Not a script: run the ``bench_*.py`` scripts, which import it (``import common``).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import os
import platform
import time
from dataclasses import dataclass, replace
from importlib import metadata
from pathlib import Path
from typing import ClassVar

import numpy as np

#: Early-stopping patience (epochs without a better validation loss) of every network fit.
PATIENCE = 20
#: Epoch cap of every network fit: far above where early stopping ends the fits seen here.
CAP_EPOCHS = 400
#: The same, for ``--quick`` smoke runs.
QUICK_PATIENCE, QUICK_CAP = 1, 2


#: Said wherever a benchmark page reports a ``human`` recall: a recall measured on the
#: benchmark contacts is not a guarantee on new ones.
RECALL_NOTE = (
    "These `human` recalls are measured on the benchmark contacts, not guaranteed on new "
    "ones; `skcontact.safety.RecallGuarantee` (with `recommended_classifier(b, "
    'aim="human_recall")`) certifies a level on held-out recordings, at the price in false '
    "alarms that `safety.md` measures."
)


@dataclass
class Fitted:
    """One fitted contact classifier and what it cost."""

    clf: object
    fit_s: float
    epochs_run: int | None
    best_epoch: int | None

    @property
    def capped(self) -> bool:
        """Whether training stopped at the cap rather than by early stopping."""
        net = self.clf.estimator_
        return self.epochs_run is not None and self.epochs_run >= getattr(net, "max_epochs", 0)


@dataclass
class Settings:
    """What every run has: ``--quick`` or not, fits at once (``--jobs``) and torch threads
    per fit (``--threads``).

    A script's settings subclass it with their own fields (all with the full run's
    defaults) and put what ``--quick`` changes in ``QUICK``.
    """

    quick: bool = False
    jobs: int = 1
    threads: int = 1
    #: The fields ``--quick`` changes, and to what.
    QUICK: ClassVar[dict] = {}

    @classmethod
    def from_args(cls, args, **fields):
        """The run the command line asks for: ``--jobs`` / ``--threads`` where the parser
        has them, ``fields``, with ``--quick`` the quick variant of that, and seeds
        ``0 … N-1`` where a ``--seeds N`` is given."""
        given = {name: getattr(args, name) for name in ("jobs", "threads") if hasattr(args, name)}
        chosen = cls(**given, **fields)
        chosen = chosen.quick_variant() if args.quick else chosen
        seeds = getattr(args, "seeds", None)
        return chosen if seeds is None else replace(chosen, seeds=tuple(range(seeds)))

    def quick_variant(self):
        """The same run as a smoke test: ``quick=True`` and the changes in ``QUICK``."""
        return replace(self, quick=True, **self.QUICK)


def positive_int(text: str) -> int:
    """An argparse ``type``: a whole number >= 1 (``--jobs``, ``--threads``, ``--seeds``)."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def add_run_options(parser, *, jobs: str | None = "fits at once",
                    threads: str = "torch threads per fit") -> None:
    """``--jobs`` and ``--threads`` (both >= 1, default 1; what :class:`Settings` reads),
    each with its help text; ``jobs=None``: no ``--jobs``."""
    if jobs is not None:
        parser.add_argument("--jobs", type=positive_int, default=1, help=f"{jobs} (default 1)")
    parser.add_argument("--threads", type=positive_int, default=1,
                        help=f"{threads} (default 1)")


def load_splits(*names: str, quick: bool = False, seed: int = 0) -> tuple:
    """The built-in splits called ``names`` (``"train"``, ``"benchmark"``, ``"test"``);
    with ``quick``, each one's ``--quick`` subset (``skcontact.cli.quick.quick_subset``: the
    same few recordings per class as every command's ``--quick``)."""
    from skcontact.cli.quick import quick_subset
    from skcontact.datasets import load_panda_contacts

    splits = tuple(load_panda_contacts(name) for name in names)
    return tuple(quick_subset(s, seed) for s in splits) if quick else splits


def fit_params(quick: bool = False) -> dict:
    """``max_epochs``, ``patience`` and ``verbose`` of a network fit under the protocol."""
    return {"max_epochs": QUICK_CAP if quick else CAP_EPOCHS,
            "patience": QUICK_PATIENCE if quick else PATIENCE, "verbose": 0}


def network(name: str, seed: int, *, quick: bool = False, **params):
    """One of the package's networks (``"LSTM"``, ``"GRU"``, ``"ConvTran"``) with its class
    defaults, trained to convergence under the protocol."""
    from skcontact import registry

    return registry.make(name, role="paper", random_state=seed,
                         **{**fit_params(quick), **params})


def decide_at(d: float, candidate: str, *, quick: bool = False, seed: int = 0):
    """The frontier's pipeline that decides exactly ``d`` ms after the onset: the package's
    candidate ``candidate`` (``skcontact.presets.Recommendation.from_candidate``,
    e.g. ``"Hydra prefix + augmented"``; built by its ``build``), a seed ensemble of 2
    members with ``quick``, a network trained under the protocol (:func:`fit_params`)."""
    from skcontact.presets import Recommendation

    return Recommendation.from_candidate(candidate, d).build(
        random_state=seed, n_members=2 if quick else None, network_params=fit_params(quick))


def cross_validated(train, decision_ms, candidates, settings, *, folds: int = 3):
    """Out-of-fold accuracy of every candidate (:func:`decide_at` names) at every decision
    time, on the training recordings only: the package's
    ``skcontact.presets.cross_validate_candidates`` (``recording_cv(folds,
    random_state=0)``, the frontier's folds, every fit seeded 0) with the protocol's
    network fits — ``decision_ms, candidate, correct, n, fit_s, cv_accuracy``."""
    from skcontact.presets import cross_validate_candidates

    return cross_validate_candidates(
        train.X, train.y, train.groups, decision_ms=decision_ms, candidates=candidates,
        cv=folds, random_state=0, n_jobs=settings.jobs, n_threads=settings.threads,
        n_members=2 if settings.quick else None, network_params=fit_params(settings.quick),
        verbose=True)


def fit(clf, data) -> Fitted:
    """Fit ``clf`` on a ContactSet, timed, with its epoch counts (of a ContactClassifier's
    network; None for other classifiers). The recordings reach a ContactClassifier, also
    as the last step of a scikit-learn Pipeline."""
    from skcontact.utils import fit_with_groups

    start = time.perf_counter()
    fit_with_groups(clf, data.X, data.y, data.groups)
    fit_s = time.perf_counter() - start
    history = getattr(getattr(clf, "estimator_", None), "history", None)
    if not history:
        return Fitted(clf, fit_s, None, None)
    losses = [row.get("valid_loss", np.inf) for row in history]
    return Fitted(clf, fit_s, len(history), int(np.argmin(losses)) + 1)


def own_recordings(pool, n_recordings: int, seed: int) -> np.ndarray:
    """Ids of ``n_recordings`` recordings of ``pool`` (a ContactSet), classes in turn, each
    class's recordings shuffled (stream ``[23, seed]``): the robot-B draws of
    ``bench_generalisation.py --step own-robot`` and ``bench_finetune.py``."""
    rng = np.random.default_rng([23, seed])
    per_recording = pool.meta.groupby("recording")["label"].first()
    queues = {label: list(rng.permutation(ids.index.to_numpy()))
              for label, ids in per_recording.groupby(per_recording)}
    chosen, labels = [], sorted(queues)
    while len(chosen) < n_recordings:
        label = labels[len(chosen) % len(labels)]
        chosen.append(queues[label].pop())
    return np.asarray(chosen)


def pin(cpu: int | None) -> str:
    """Pin this process to one CPU (``cpu``: an index into the allowed ones, out of range:
    the last; None: not pinned) and say which."""
    if cpu is None:
        return "not pinned to a CPU"
    cpus = sorted(os.sched_getaffinity(0))
    chosen = cpus[cpu] if -len(cpus) <= cpu < len(cpus) else cpus[-1]
    os.sched_setaffinity(0, {chosen})
    return f"pinned to CPU {chosen}"


class realtime_priority:
    """SCHED_FIFO for the timed loops (``--fifo``), as a robot's real-time loop runs: other
    processes on the core then wait instead of preempting a prediction.

    A real-time loop idles between samples; a benchmark that never sleeps would run into
    the kernel's real-time throttling (by default 50 ms off in every second), so under
    ``--fifo`` the loops sleep 0.2 ms after each timed call and every 10 samples
    (:meth:`pause`), which keeps the real-time share well under the throttling limit."""

    def __init__(self, enabled: bool):
        self.enabled = enabled

    def pause(self) -> None:
        if self.enabled:
            time.sleep(0.0002)

    def __enter__(self):
        if self.enabled:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))
        return self

    def __exit__(self, *exc):
        if self.enabled:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))


def has_aeon() -> bool:
    """Whether aeon is installed (the benchmark venv's peer library; the package's own venv
    lacks it, and the scripts then leave its rows out and say so)."""
    return importlib.util.find_spec("aeon") is not None


def machine() -> str:
    """The machine in words: architecture, CPU count and, where Linux says, the CPU model."""
    model = ""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = f", {line.split(':', 1)[1].strip()}"
                break
    return f"{platform.machine()}, {os.cpu_count()} CPUs{model}"


def versions(*packages: str) -> str:
    """``Python 3.11.9, numpy 2.4.0, …``: Python's version and each installed package's
    (its distribution name, e.g. ``"scikit-learn"``); ``"aeon: absent"`` for a missing one."""
    parts = [f"Python {platform.python_version()}"]
    for package in packages:
        try:
            parts.append(f"{package} {metadata.version(package)}")
        except metadata.PackageNotFoundError:
            parts.append(f"{package}: absent")
    return ", ".join(parts)


def environment(threads: int | None) -> str:
    """One line about the machine, the library versions and the load (shared machine)."""
    load = os.getloadavg()
    per_fit = "torch's default" if threads is None else str(threads)
    return (f"{machine()}, {versions('torch', 'scikit-learn')}; torch threads per "
            f"fit: {per_fit}; load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} "
            "(1 / 5 / 15 min) when written — the machine is shared, times are wall-clock")


def mean_std(values) -> str:
    """``mean ± std`` of the values (population std), or the single value."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if len(values) == 0:
        return "n/a"
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{values.mean():.3f} ± {values.std(ddof=0):.3f}"


def interval(estimate, low, high, *, signed: bool = False) -> str:
    """An estimate with its interval, ``0.812 [0.771, 0.850]`` (``signed``: ``+0.012
    [-0.020, +0.044]``, for a difference); ``—`` where the estimate is not finite."""
    if not np.isfinite(estimate):
        return "—"
    f = "+.3f" if signed else ".3f"
    return f"{estimate:{f}} [{low:{f}}, {high:{f}}]"


def markdown_table(frame) -> str:
    """A DataFrame as a markdown table (no index)."""
    return frame.to_markdown(index=False)


def save_figure(figure, path):
    """Save and close a matplotlib figure; returns the path."""
    import matplotlib.pyplot as plt

    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path


def rss_kb() -> tuple[int, int]:
    """(VmRSS, VmHWM) of this process in kB."""
    fields = {}
    with open("/proc/self/status") as status:
        for line in status:
            key, _, value = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                fields[key] = int(value.split()[0])
    return fields["VmRSS"], fields["VmHWM"]


def plausible_recording(n_samples: int, seed: int = 0):
    """Smooth joint motions tracked by an impedance controller, with three presses."""
    from skcontact.datasets import Recording

    rng = np.random.default_rng(seed)
    t = 685_000.0 + np.arange(n_samples) * 0.005 + rng.normal(0, 2e-5, n_samples)
    phase = rng.uniform(0, 2 * np.pi, 7)
    amplitude = rng.uniform(0.2, 0.8, 7)
    w = 2 * np.pi / 8.0  # one motion cycle every 8 s
    s = t - t[0]
    q_d = amplitude * np.sin(w * s[:, None] + phase)
    dq_d = amplitude * w * np.cos(w * s[:, None] + phase)
    q = q_d - rng.normal(0, 2e-4, (n_samples, 7))
    dq = dq_d - rng.normal(0, 2e-3, (n_samples, 7))
    gravity = np.array([0.0, -20.0, 0.5, 15.0, 0.8, 2.0, 0.05])
    tau_J = gravity * np.cos(q) + rng.normal(0, 0.05, (n_samples, 7))
    tau_J_d = tau_J + rng.normal(0, 0.02, (n_samples, 7))
    tau_ext = rng.normal(0, 0.3, (n_samples, 7))
    presses = [t[0] + k * s[-1] / 4 + np.arange(0, 0.25, 0.001) for k in (1, 2, 3)]
    return Recording(
        time=t, tau_J=tau_J, tau_J_d=tau_J_d, q=q, q_d=q_d, dq=dq, dq_d=dq_d, tau_ext=tau_ext,
        sensor_time=np.concatenate(presses), label="human", motion="a2", setup="bench",
    )  # fmt: skip
