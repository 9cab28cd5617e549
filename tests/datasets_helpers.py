"""Synthetic recordings for the tests of ``skcontact.datasets``."""

from __future__ import annotations

import numpy as np

from skcontact.datasets import SIGNALS, Recording

DT = 0.005


def press(start: float, duration: float, rate: float = 1000.0) -> np.ndarray:
    """Sensor rows of one press: every ``1 / rate`` s from ``start`` for ``duration`` s."""
    return start + np.arange(round(duration * rate) + 1) / rate


def random_recording(
    n: int = 300,
    *,
    t0: float = 685_000.0,
    sensor_time=(),
    label: str = "human",
    seed: int = 0,
    **fields,
) -> Recording:
    """A recording of random signals spanning many magnitudes, with jittered 200 Hz times."""
    rng = np.random.default_rng(seed)
    time = t0 + np.arange(n) * DT + rng.uniform(0, 1e-4, n)
    signals = {
        name: rng.normal(size=(n, 7)) * 10.0 ** rng.uniform(-6, 3, size=(n, 7))
        for name in SIGNALS
    }
    return Recording(time=time, **signals, sensor_time=np.asarray(sensor_time, float),
                     label=label, **fields)  # fmt: skip


def code(feature: str, joint: int) -> int:
    """Code of one channel in :func:`encoded_recording` (joint is 1-based)."""
    return {"tau_J": 0, "e": 10, "de": 20, "tau_J_d": 30, "tau_ext": 40}[feature] + joint


def encoded_recording(n: int = 600, *, sensor_time=(), t0: float = 0.0, **fields) -> Recording:
    """A recording whose features say what they are: ``code(feature, joint) * 1000 + sample``.

    ``q`` and ``dq`` are zero, so ``e = q_d`` and ``de = dq_d`` carry their codes too.
    """
    sample = np.arange(n, dtype=float)[:, None]
    joints = np.arange(1, 8)

    def encode(feature):
        return np.array([code(feature, j) for j in joints]) * 1000.0 + sample

    zero = np.zeros((n, 7))
    return Recording(
        time=t0 + np.arange(n) * DT,
        tau_J=encode("tau_J"),
        tau_J_d=encode("tau_J_d"),
        q=zero,
        q_d=encode("e"),
        dq=zero,
        dq_d=encode("de"),
        tau_ext=encode("tau_ext"),
        sensor_time=np.asarray(sensor_time, float),
        label=fields.pop("label", "human"),
        **fields,
    )
