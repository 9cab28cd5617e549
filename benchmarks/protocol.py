"""The protocol every benchmark fit follows, and the report helpers the scripts share.

Training to convergence: each network trains with the package's defaults (learning rate,
batch size, optimiser of its class) until early stopping on the validation recordings
(10 % of the training recordings, grouped: never a window split) has seen no better
validation loss for ``PATIENCE`` epochs, best weights restored; ``CAP_EPOCHS`` is a cap that
no fit should reach (each result row says whether it did). Nothing is tuned on test
contacts: selection uses validation recordings or grouped cross-validation on the
training recordings only.

Not a script: ``bench_paper.py``, ``bench_uea.py``, ``bench_frontier.py``,
``bench_streaming.py`` and ``soak_streaming.py`` import it.
"""

from __future__ import annotations

import os
import platform
import time
from dataclasses import dataclass

import numpy as np

#: Early-stopping patience (epochs without a better validation loss) of every network fit.
PATIENCE = 20
#: Epoch cap of every network fit: far above where early stopping ends the fits seen here.
CAP_EPOCHS = 400
#: The same, for ``--quick`` smoke runs.
QUICK_PATIENCE, QUICK_CAP = 1, 2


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


def network(name: str, seed: int, *, quick: bool = False, **params):
    """One of the package's networks (``"LSTM"``, ``"GRU"``, ``"ConvTran"``) with its class
    defaults, trained to convergence under the protocol."""
    from skcontact import registry

    settings = {
        "max_epochs": QUICK_CAP if quick else CAP_EPOCHS,
        "patience": QUICK_PATIENCE if quick else PATIENCE,
        "verbose": 0,
    }
    return registry.make(name, role="paper", random_state=seed, **{**settings, **params})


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


def environment(threads: int | None) -> str:
    """One line about the machine, the library versions and the load (shared machine)."""
    import sklearn
    import torch

    load = os.getloadavg()
    per_fit = "torch's default" if threads is None else str(threads)
    return (f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
            f"torch {torch.__version__}, scikit-learn {sklearn.__version__}; torch threads per "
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


def interval(result) -> str:
    """A bootstrap result (``skcontact.evaluation.statistics``) as ``0.812 [0.771, 0.850]``."""
    return f"{result.estimate:.3f} [{result.ci_low:.3f}, {result.ci_high:.3f}]"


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
