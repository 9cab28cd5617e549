"""What the benchmark scripts share: the protocol every fit follows, the splits, the
run options, the machine and the pages' tables.

Training to convergence: each network trains with the package's defaults (learning rate,
batch size, optimiser of its class) until early stopping on the validation recordings
(10 % of the training recordings, grouped: never a window split) has seen no better
validation loss for ``PATIENCE`` epochs, best weights restored; ``CAP_EPOCHS`` is a cap that
no fit should reach (each result row says whether it did). Nothing is tuned on test
contacts: selection uses validation recordings or grouped cross-validation on the
training recordings only.

Shared by the scripts (no script imports another one, ``tests/test_architecture.py``
checks, and none reads another's cache or results): the built-in splits and ``--quick``'s
subset (:func:`load_splits`, the package's ``cli.quick.quick_subset``), a run's
:class:`Settings` and their quick variant, ``--jobs`` / ``--threads`` / ``--seeds``
(:func:`add_run_options`, :func:`positive_int`), the frontier's candidate pipelines
(:func:`candidate_pipeline`), the machine and library versions (:func:`machine`,
:func:`versions`, :func:`environment`), intervals and tables for the pages
(:func:`interval`, :func:`mean_std`, :func:`markdown_table`, :func:`save_figure`), memory
(:func:`rss_kb`), a synthetic recording (:func:`plausible_recording`) and whether aeon is
installed (:func:`has_aeon`). Then, by family of experiments: the generalisation
experiments' methods, rows and caches (:func:`window_pipeline`, :func:`result_row`,
:class:`ExperimentCache`, :func:`leave_one_motion_out`); the human-recall guarantee
experiments' scores, calibration and check (:class:`HumanScores`, :func:`draws_check`,
:func:`calibrated_rows`); the frontier's anchors, written by ``frontier_anchors.py`` and
read by ``bench_frontier.py`` (:func:`save_anchors`, :func:`load_anchors`). A call is
timed by ``skcontact.evaluation.median_call_ms``.

Not a script: run the ``bench_*.py`` scripts, which import it (``import common``).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import os
import platform
import time
from dataclasses import dataclass, field, replace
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


def candidate_pipeline(d: float, candidate: str, *, quick: bool = False, seed: int = 0):
    """The frontier's pipeline that decides exactly ``d`` ms after the onset: the package's
    candidate ``candidate`` (``skcontact.presets.Recommendation.from_candidate``,
    e.g. ``"Hydra prefix + augmented"``; built by its ``build``), a seed ensemble of 2
    members with ``quick``, a network trained under the protocol (:func:`fit_params`)."""
    from skcontact.presets import Recommendation

    return Recommendation.from_candidate(candidate, d).build(
        random_state=seed, n_members=2 if quick else None, network_params=fit_params(quick))


def cross_validated(train, decision_ms, candidates, settings, *, folds: int = 3):
    """Out-of-fold accuracy of every candidate (:func:`candidate_pipeline` names) at every decision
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


# -- what the generalisation experiments share ---------------------------------------------
# bench_generalisation.py (the shift protocols), bench_scaling.py, bench_motion_volume.py,
# bench_motion_variety.py, bench_shift_options.py and bench_own_robot.py fit the same
# methods at the same decision times and report rows of the same columns.

#: Decision times (ms) of the generalisation experiments.
DECISIONS = (50, 100, 200)
#: Their default window methods (:func:`window_pipeline` names).
WINDOW_METHODS = ("recommended", "Hydra", "MultiRocket")
#: The paper's networks: fitted once, decided at every decision time by their truncated vote.
PAPER_NETWORKS = ("ConvTran", "GRU")
#: The columns of a generalisation row (:func:`result_row`).
ROW_COLUMNS = ["protocol", "method", "family", "decision_ms", "train_contacts", "accuracy",
               "ci_low", "ci_high", "n_contacts"]
#: Samples before the onset in the built-in segments.
BEFORE = 40
#: A candidate option aimed at shift (measured by the benchmarks, not in the package): each
#: contact's channels minus their pre-onset (free-motion) mean, which removes the posture's
#: gravity torque and any sensor bias; only samples before the onset, so nothing after d is
#: read.
CENTRED = " centred"
#: Candidate options aimed at shift, chosen or not by ``bench_shift_options.py``:
#: "<method> shift-augmented" fits on two perturbed copies of every contact as well, with
#: perturbations sized on the measured shifts (signal_shift.csv: robot B moves channel
#: levels by up to 11 sd, its gains by 0.75-0.8 and its noise x2; a new motion ~1.3 sd) —
#: channel offsets up to 1 sd, amplitudes +-30 %, noise 0.1 sd, onset +-2 samples;
#: "<method> tau_J only" reads the 7 joint torques alone (an arm without the desired
#: trajectory's tracking errors).
SHIFT_AUGMENTED = " shift-augmented"
SHIFT_AUGMENTATION = {"n_copies": 2, "noise": 0.1, "amplitude": 0.3, "bias": 1.0, "shift": 2}
TAU_ONLY = " tau_J only"
#: Batch size of the networks on the whole prefix ("ConvTran prefix", "GRU prefix").
NETWORK_BATCH = 32


def robot_b():
    """Robot B's contacts: the generated ``robot-b`` plan
    (``skcontact.datasets.load_simulated_contacts``: the user's cache, simulated on first
    use)."""
    from skcontact.datasets import load_simulated_contacts
    from skcontact.simulation.generated import ROBOT_B_RECORDINGS

    return load_simulated_contacts("robot-b", ROBOT_B_RECORDINGS)


def recommended_name(d) -> str:
    """The row name of the package's most accurate recommendation deciding at ``d`` ms."""
    from skcontact.presets import builtin_recommendations

    row = builtin_recommendations().rows["accuracy"][d]
    geometry = "whole prefix" if row.prefix else "sliding windows"
    option = f" + {row.option}" if row.option else ""
    return f"recommended: {row.window_classifier}, {geometry}{option}"


def pre_onset_centred(X):
    """Each contact's channels minus their mean over the samples before the onset."""
    X = np.asarray(X, dtype=np.float32)
    return X - X[:, :, :BEFORE].mean(axis=2, keepdims=True)


def joint_torques_only(X):
    """The joint-torque channels of the built-in layout (``tau_J`` first, 7 joints)."""
    from skcontact.datasets.channels import feature_channels

    return np.asarray(X)[:, feature_channels(("tau_J", "e", "de"), "tau_J")]


def window_pipeline(method: str, d: int, seed: int = 0):
    """(name, family, unfitted classifier) of a window method deciding at ``d`` ms:
    ``"recommended"`` (the package's most accurate recommendation), a fast classifier's name
    on the whole prefix (``"Hydra"``), a network on the whole prefix (``"ConvTran
    prefix"``, trained under the protocol), each optionally followed by an option aimed at
    shift (:data:`CENTRED`, :data:`SHIFT_AUGMENTED`, :data:`TAU_ONLY`)."""
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import FunctionTransformer

    from skcontact.presets import PREFIX, decide_at, fast_classifier, recommended_classifier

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
        base = method.removesuffix(PREFIX)
        # batches of NETWORK_BATCH: at the default 256, a few hundred contacts give one or
        # two steps per epoch and early stopping ends the fit before it learns (one class)
        net = network(base, seed, batch_size=NETWORK_BATCH)
        return (f"{base}, whole prefix (batch {NETWORK_BATCH})", "baseline",
                decide_at(d, net, prefix=True, random_state=seed))
    estimator = fast_classifier(method, random_state=seed)
    return (f"{method}, whole prefix", "baseline",
            decide_at(d, estimator, prefix=True, random_state=seed))


def paper_network(model: str, seed: int = 0):
    """The paper's pipeline of ``model`` (``"convtran"``), trained under the protocol."""
    from skcontact.presets import paper_pipeline

    return paper_pipeline(model, **fit_params()).set_params(random_state=seed)


def paper_network_name(method: str) -> tuple[str, str]:
    """(row name, family) of a paper network (:data:`PAPER_NETWORKS`)."""
    return f"paper {method} (truncated vote)", "paper"


def result_row(protocol_name, method, family, d, train_contacts, data, y_pred) -> dict:
    """A generalisation row (:data:`ROW_COLUMNS`): accuracy on ``data`` with its 95 %
    recording-bootstrap interval (``skcontact.evaluation.frontier_row``)."""
    from skcontact.evaluation import frontier_row

    out = frontier_row(method, family, d, data.y, y_pred, data.groups)
    out.update(protocol=protocol_name, train_contacts=int(train_contacts))
    return {k: out[k] for k in ROW_COLUMNS}


def predicted_at(clf, X, d, network: bool):
    """``clf``'s decisions at ``d`` ms: a paper network's truncated vote, else predict."""
    from skcontact.evaluation import truncated_predictions

    return truncated_predictions(clf, X, (d,))[d] if network else clf.predict(X)


class ExperimentCache:
    """One script's cache (``benchmarks/.cache/<name>/``, gitignored): result rows
    (``rows/``) and fitted models (``models/``), each computed once and read back after."""

    def __init__(self, name: str):
        self.folder = Path(__file__).parent / ".cache" / name
        self.rows_folder = self.folder / "rows"
        self.models_folder = self.folder / "models"

    def rows(self, name: str, compute, columns=ROW_COLUMNS):
        """Rows from ``rows/name.csv``, or computed by ``compute()`` and written there."""
        import pandas as pd

        path = self.rows_folder / f"{name}.csv"
        if path.exists():
            return pd.read_csv(path)
        start = time.perf_counter()
        frame = pd.DataFrame(compute(), columns=columns)
        self.rows_folder.mkdir(parents=True, exist_ok=True)
        frame.to_csv(path, index=False)
        print(f"{name}: {len(frame)} rows in {time.perf_counter() - start:.0f} s", flush=True)
        for r in frame.itertuples():
            print(f"  {r.protocol:22s} {r.method:45s} {r.decision_ms:4.0f} ms "
                  f"{r.accuracy:.3f} [{r.ci_low:.3f}, {r.ci_high:.3f}]", flush=True)
        return frame

    def collect(self, prefix: str):
        """Every cached ``rows/<prefix>*.csv`` concatenated (no file: no rows)."""
        import pandas as pd

        frames = [pd.read_csv(p) for p in sorted(self.rows_folder.glob(f"{prefix}*.csv"))]
        return (pd.concat(frames, ignore_index=True) if frames
                else pd.DataFrame(columns=ROW_COLUMNS))

    def model(self, key: str, make, train):
        """A classifier ``make()`` fitted on ``train`` (pickled in ``models/`` once
        fitted, one torch thread)."""
        import pickle

        from skcontact.utils import torch_threads

        path = self.models_folder / f"{key}.pkl"
        if path.exists():
            with path.open("rb") as f:
                return pickle.load(f)
        with torch_threads(1):
            fitted = fit(make(), train)
        print(f"fitted {key} in {fitted.fit_s:.0f} s (epochs {fitted.epochs_run}, best "
              f"{fitted.best_epoch})", flush=True)
        self.models_folder.mkdir(parents=True, exist_ok=True)
        with path.open("wb") as f:
            pickle.dump(fitted.clf, f)
        return fitted.clf


def leave_one_motion_out(train, bench, methods, per_motion: list,
                         protocol_name: str = "leave-one-motion-out", n_jobs: int = 1,
                         predictions: dict | None = None):
    """Rows of each method under leave-one-motion-out (``skcontact.evaluation.
    motion_holdout``: per motion, fitted on ``train`` without it, scored on ``bench``'s
    contacts of it); ``per_motion`` gets each window method's per-motion table,
    ``predictions``, if given, the unseen-motion predictions per decision time."""
    from skcontact.evaluation import motion_holdout, truncated_predictions
    from skcontact.utils import torch_threads

    rows = []
    for method in methods:
        network = method in PAPER_NETWORKS
        todo = [(None, None)] if network else [(d, None) for d in DECISIONS]
        for d, _ in todo:
            if network:
                make = paper_network(method.lower())
                name, family = paper_network_name(method)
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
                rows.append(result_row(protocol_name, name, family, dd, n_train, bench, pred))
                seen = result.per_motion.assign(method=name, decision_ms=dd)
                if not network:
                    per_motion.append(seen)
    return rows


def with_intervals(frame):
    """A generalisation table for a page: accuracy and interval in one column."""
    shown = frame.copy()
    shown["accuracy [95 % CI]"] = [f"{r.accuracy:.3f} [{r.ci_low:.3f}, {r.ci_high:.3f}]"
                                   for r in frame.itertuples()]
    return shown[["protocol", "method", "family", "decision_ms", "train_contacts",
                  "accuracy [95 % CI]", "n_contacts"]]


def generalisation_header(command: str, data: str = "the generated recordings") -> list[str]:
    """The lines every generalisation page starts with, after its title: the command
    (``command``: the script and its options), where ``data`` came from, the machine, and
    what its fits and intervals are."""
    return [f"Command: `python benchmarks/{command}` ({data} from "
            "`skcontact.datasets.load_simulated_contacts`, simulated into the user's cache on "
            f"first use). {environment(1)}", "",
            "Every fit on recordings never scored; networks trained to convergence "
            f"(early stopping, patience {PATIENCE}, cap {CAP_EPOCHS}); intervals: 95 % "
            "bootstrap over recordings. Nothing was tuned on these contacts: the "
            "recommended configuration is the frontier's (grouped CV on the training split; "
            "the accuracy rows of `skcontact.presets.builtin_recommendations()`, those of "
            "2026-12-21 before the compute cap — at 100 ms the same as the deployable row), "
            "robot B's parameters were fixed before any score.", ""]


# -- what the human-recall guarantee experiments share -------------------------------------
# bench_safety.py (the choice and the guarantee on the built-in splits),
# bench_safety_generated.py (calibrated on generated recordings) and
# bench_safety_trained.py (generated recordings to fit and to calibrate) score candidates
# by their contact-level P(human), calibrate thresholds and check them by repeated draws.

#: The guaranteed recalls 1 - alpha, and the confidence 1 - delta of every guarantee.
RECALLS = (0.90, 0.95, 0.98)
CONFIDENCE = 0.9
#: Out-of-fold human recall at which the candidates' false alarms are compared.
CHOICE_RECALL = 0.95
#: Calibration share of each class's recordings in a draw of the check.
CALIBRATION_SHARE = 2 / 3
#: One-sided normal quantile of the held-out recall's own sampling noise (95 %).
NOISE_Z = 1.645


@dataclass
class SafetySettings(Settings):
    """The run: draws of the check, CV folds of the choice, ensemble members."""

    draws: int = 200
    folds: int = 5
    members: int = 5
    #: --quick: one decision time (100 ms, Hydra), the whole splits (the temperature's
    #: 5 folds need 5 windows per class), 10 draws
    QUICK: ClassVar[dict] = {"draws": 10, "folds": 2, "members": 2}


@dataclass
class HumanScores:
    """A fitted candidate's contact-level P(human) and own decisions on a split."""

    p_human: np.ndarray
    own: np.ndarray                       # the classifier's own label per contact
    proba: np.ndarray = field(repr=False)  # all columns, classes_ order
    classes: np.ndarray = field(repr=False)


def hydra_candidates(decision_ms, row, settings) -> dict:
    """Graded Hydra on the prefix and its seed ensemble at ``decision_ms``, each unless
    ``row`` (a Recommendation) is already that configuration."""
    from skcontact.presets import decide_at, fast_classifier, with_option

    found = {}
    hydra = decide_at(decision_ms, fast_classifier("Hydra", random_state=0, graded=True),
                      prefix=True, random_state=0)
    if not (row.window_classifier == "Hydra" and row.prefix and row.option is None):
        found["Hydra prefix, graded"] = hydra
    if not (row.window_classifier == "Hydra" and row.prefix and row.option == "seed ensemble"):
        found["Hydra prefix, graded, seed ensemble"] = with_option(
            hydra, "seed ensemble", random_state=0, n_members=settings.members)
    return found


def fitted_candidate(name, clf, train, decision_ms, settings, cache: Path, tag=""):
    """``clf`` fitted on ``train`` (cached in the folder ``cache`` for full runs; ``tag``
    names a training set other than the training split)."""
    import joblib

    path = cache / (f"{tag}{decision_ms:g}ms-"
                    f"{name.replace(', ', '-').replace(' ', '_')}.joblib")
    if not settings.quick and path.exists():
        return joblib.load(path)
    start = time.perf_counter()
    fit(clf, train)
    print(f"  fitted {name} at {decision_ms:g} ms in {time.perf_counter() - start:.0f} s",
          flush=True)
    if not settings.quick:
        cache.mkdir(parents=True, exist_ok=True)
        joblib.dump(clf, path)
    return clf


def human_scores(clf, data) -> HumanScores:
    proba = np.asarray(clf.predict_proba(data.X), dtype=float)
    classes = np.asarray(clf.classes_)
    return HumanScores(proba[:, list(classes).index("human")], np.asarray(clf.predict(data.X)),
                  proba, classes)


def false_alarms_at_recall(p_human, own, y, recall) -> float:
    """Object contacts called human at the lowest threshold reaching ``recall``
    (contact level; a contact is called human when its P(human) reaches the threshold
    or its own decision is human)."""
    human = y == "human"
    candidates_ = np.unique(np.concatenate([[0.0], p_human]))[::-1]
    for threshold in candidates_:
        called = (p_human >= threshold) | (own == "human")
        if called[human].mean() >= recall:
            return float(called[~human].mean())
    return 1.0


def out_of_fold(tag, name, clf, data, settings, cache: Path) -> tuple[np.ndarray, np.ndarray]:
    """Out-of-fold P(human) and own decisions of ``clf`` on ``data`` (grouped
    ``settings.folds``-fold CV; cached in the folder ``cache`` as ``oof-<tag>-<name>`` for full
    runs)."""
    from sklearn.base import clone

    from skcontact.evaluation import recording_cv

    path = cache / f"oof-{tag}-{name.replace(', ', '-').replace(' ', '_')}.npz"
    if not settings.quick and path.exists():
        saved = np.load(path, allow_pickle=False)
        return saved["p_human"], saved["own"]
    y = np.asarray(data.y)
    p_human, own = np.zeros(len(y)), np.empty(len(y), dtype=object)
    cv = recording_cv(n_splits=settings.folds, random_state=0)
    for fit_rows, held in cv.split(data.X, y, data.groups):
        fold = clone(clf)
        fit(fold, data.subset(fit_rows))
        held_scores = human_scores(fold, data.subset(held))
        p_human[held], own[held] = held_scores.p_human, held_scores.own
    own = own.astype(str)
    if not settings.quick:
        cache.mkdir(parents=True, exist_ok=True)
        np.savez(path, p_human=p_human, own=own)
    return p_human, own


def human_rates(called_human, y, groups, *, seed=0) -> dict:
    """Human recall, false alarms and accuracy-free counts with recording intervals."""
    from skcontact.evaluation.statistics import bootstrap_recall

    human = y == "human"
    recall = bootstrap_recall(y, np.where(called_human, "human", "other"), groups,
                              label="human", random_state=seed)
    alarm_truth = np.where(human, "h", "alarm")
    alarm_pred = np.where(called_human, "alarm", "none")
    alarms = bootstrap_recall(alarm_truth[~human], alarm_pred[~human], groups[~human],
                              label="alarm", random_state=seed)
    return {"human_recall": recall.estimate, "recall_low": recall.ci_low,
            "recall_high": recall.ci_high, "false_alarms": alarms.estimate,
            "alarms_low": alarms.ci_low, "alarms_high": alarms.ci_high,
            "n_human": int(human.sum()), "n_objects": int((~human).sum())}


def draws_check(decision_ms, name, pool_scores, y, groups, settings) -> list[dict]:
    """Repeated calibration: how often the held-out recall falls below the guarantee."""
    import pandas as pd

    from skcontact.safety import calibrate_threshold

    rng = np.random.default_rng(0)
    recordings = pd.Series(y).groupby(groups).first()
    human = y == "human"
    out = []
    for recall in RECALLS:
        realised, alarms, refused = [], [], 0
        for _ in range(settings.draws):
            chosen = np.concatenate([
                rng.choice(ids.index.to_numpy(), round(CALIBRATION_SHARE * len(ids)),
                           replace=False)
                for _, ids in recordings.groupby(recordings)])
            cal = np.isin(groups, chosen)
            try:
                result = calibrate_threshold(
                    pool_scores.p_human[cal & human], pool_scores.own[cal & human] == "human",
                    groups[cal & human], recall=recall, confidence=CONFIDENCE)
            except ValueError:
                refused += 1
                continue
            called = (pool_scores.p_human >= result.threshold) | (pool_scores.own == "human")
            held_human = ~cal & human
            realised.append(called[held_human].mean())
            alarms.append(called[~cal & ~human].mean())
        held_recordings = len(np.unique(groups[~np.isin(groups, chosen) & human]))
        margin = NOISE_Z * np.sqrt(recall * (1 - recall) / max(held_recordings, 1))
        realised, alarms = np.asarray(realised), np.asarray(alarms)
        out.append({
            "decision_ms": decision_ms, "method": name, "recall": recall,
            "confidence": CONFIDENCE, "draws": settings.draws, "refused": refused,
            "held_out_human_recordings": held_recordings,
            "below_target": float(np.mean(realised < recall)) if len(realised) else np.nan,
            "below_target_minus_noise": (float(np.mean(realised < recall - margin))
                                         if len(realised) else np.nan),
            "noise_margin": margin,
            "median_recall": float(np.median(realised)) if len(realised) else np.nan,
            "median_false_alarms": float(np.median(alarms)) if len(alarms) else np.nan,
            "false_alarms_p05": float(np.quantile(alarms, 0.05)) if len(alarms) else np.nan,
            "false_alarms_p95": float(np.quantile(alarms, 0.95)) if len(alarms) else np.nan,
        })
    return out


def concat_scores(a: HumanScores, b: HumanScores) -> HumanScores:
    return HumanScores(np.concatenate([a.p_human, b.p_human]), np.concatenate([a.own, b.own]),
                  np.concatenate([a.proba, b.proba]), a.classes)


def calibrated_rows(decision_ms, name, cal: HumanScores, cal_groups, held: dict, held_out: dict,
                    recalls=RECALLS) -> list[dict]:
    """Per guaranteed recall: :func:`skcontact.safety.calibrate_threshold` (what
    ``RecallGuarantee.fit`` runs) on the calibration human contacts' scores ``cal``, then
    the guarded decisions scored on each held-out split (``held``: its scores)."""
    from skcontact.evaluation.statistics import bootstrap_accuracy
    from skcontact.safety import calibrate_threshold

    rows = []
    for recall in recalls:
        result = calibrate_threshold(cal.p_human, cal.own == "human", cal_groups,
                                     recall=recall, confidence=CONFIDENCE)
        for split, data in held_out.items():
            y, groups = np.asarray(data.y), np.asarray(data.groups)
            s = held[split]
            labels = np.where(s.p_human >= result.threshold, "human", s.own)
            accuracy = bootstrap_accuracy(y, labels, groups, random_state=0)
            rows.append({"decision_ms": decision_ms, "method": name, "recall": recall,
                         "scored_on": split, "threshold": result.threshold,
                         "recall_bound": result.recall_bound,
                         "calibration_recordings": result.n_recordings,
                         **human_rates(labels == "human", y, groups),
                         "accuracy": accuracy.estimate, "accuracy_low": accuracy.ci_low,
                         "accuracy_high": accuracy.ci_high})
        print(f"  {decision_ms:g} ms {name}, recall {recall}: threshold "
              f"{result.threshold:.3g}", flush=True)
    return rows


def pooled_labels(*sets) -> tuple[np.ndarray, np.ndarray]:
    """Labels and recording ids of ``sets`` joined (ids prefixed by the set's position)."""
    y = np.concatenate([d.y for d in sets]).astype(str)
    groups = np.concatenate([np.char.add(f"s{i}-", np.asarray(d.groups, str))
                             for i, d in enumerate(sets)])
    return y, groups


# -- the frontier's anchors: written by frontier_anchors.py, compared by bench_frontier.py ---
#: Leading columns of the anchors' and the frontier's rows (per-class recall columns follow).
FRONTIER_COLUMNS = ["method", "family", "decision_ms", "accuracy", "ci_low", "ci_high",
                    "n_contacts"]
#: Columns of the early-decision rows.
EARLY_COLUMNS = ["method", "family", "accuracy", "mean_decision_ms", "median_decision_ms",
                 "harmonic_mean", "n_contacts"]
#: The anchors' files in a results folder: rows, early-decision rows, per-contact labels.
ANCHOR_FILES = ("frontier_anchors.csv", "early_anchors.csv", "frontier_anchors_predictions.npz")


def save_anchors(out: Path, rows, early, predictions: dict) -> list[Path]:
    """Write the anchors' rows, early-decision rows and per-contact labels
    (``"method@d"`` -> labels in benchmark order, which ``bench_frontier.py`` pairs its
    pipelines with) into ``out``; returns the three paths."""
    paths = [out / name for name in ANCHOR_FILES]
    rows.to_csv(paths[0], index=False)
    early.to_csv(paths[1], index=False)
    np.savez_compressed(paths[2], **predictions)
    return paths


def load_anchors(folder: Path | None, decision_ms):
    """The anchors' rows, per-contact predictions (``(method, d)`` -> labels) and early
    rows that :func:`save_anchors` wrote in ``folder`` (empty where they were not run),
    restricted to the decision times ``decision_ms``."""
    import pandas as pd

    if folder is None or not (folder / ANCHOR_FILES[0]).is_file():
        return (pd.DataFrame(columns=FRONTIER_COLUMNS), {},
                pd.DataFrame(columns=EARLY_COLUMNS))
    rows = pd.read_csv(folder / ANCHOR_FILES[0])
    rows = rows[rows.decision_ms.isin([float(d) for d in decision_ms])]
    early = pd.read_csv(folder / ANCHOR_FILES[1])
    predictions = {}
    saved = folder / ANCHOR_FILES[2]
    if saved.is_file():
        with np.load(saved, allow_pickle=False) as data:
            for key in data.files:
                method, _, d = key.rpartition("@")
                predictions[method, float(d)] = data[key]
    return rows, predictions, early
