"""One robot run: time stamps, joint signals, contact-sensor rows and what was touched."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .channels import FEATURES, N_JOINTS, SIGNALS
from .labelling import contact_mask

#: Classes of the paper's set-up. Any other label strings are allowed.
CLASSES = ("aluminium", "human", "pvc")


@dataclass(frozen=True, eq=False)
class Recording:
    """One robot run sampled at 200 Hz, with the contact sensor's rows and its label.

    Parameters
    ----------
    time : ndarray of shape (n_samples,)
        Robot sample times in seconds, strictly increasing.
    tau_J, tau_J_d, q, q_d, dq, dq_d, tau_ext : ndarray of shape (n_samples, 7)
        Measured and desired joint torque (Nm), measured and desired joint position (rad)
        and velocity (rad/s), and the robot's filtered external-torque estimate (Nm).
    sensor_time : ndarray of shape (n_rows,)
        Times (s) of the contact sensor's rows; the sensor reports rows only while it is
        pressed. Per-sample contact flags follow from them (:attr:`contact`).
    label : str
        What the robot touched in this run, e.g. ``"human"``, ``"aluminium"``, ``"pvc"``.
    motion, setup : str or None
        Name of the robot motion and of the object placement.
    source : str or None
        Where the recording came from (a folder, or ``"simulation"``).
    meta : dict
        Everything else known about the run (the published ``meta.json`` keys, simulation
        parameters, ...).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(5) * 0.005
    >>> z = np.zeros((5, 7))
    >>> rec = Recording(time=t, tau_J=z, tau_J_d=z, q=z, q_d=z, dq=z, dq_d=z, tau_ext=z,
    ...                 sensor_time=np.array([0.011]), label="human")
    >>> rec.n_samples, rec.contact.tolist()
    (5, [False, False, False, True, True])
    """

    time: np.ndarray
    tau_J: np.ndarray
    tau_J_d: np.ndarray
    q: np.ndarray
    q_d: np.ndarray
    dq: np.ndarray
    dq_d: np.ndarray
    tau_ext: np.ndarray
    sensor_time: np.ndarray
    label: str
    motion: str | None = None
    setup: str | None = None
    source: str | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        where = f" (recording {self.source!r})" if self.source else ""
        time = np.asarray(self.time, dtype=np.float64)
        if time.ndim != 1:
            raise ValueError(f"time must be 1-D, got shape {time.shape}{where}")
        if time.size > 1 and not np.all(np.diff(time) > 0):
            bad = int(np.flatnonzero(np.diff(time) <= 0)[0]) + 1
            raise ValueError(
                f"time must be strictly increasing; sample {bad} ({time[bad]!r} s) does not "
                f"follow sample {bad - 1} ({time[bad - 1]!r} s){where}"
            )
        object.__setattr__(self, "time", time)
        for name in SIGNALS:
            value = np.asarray(getattr(self, name), dtype=np.float64)
            if value.shape != (time.size, N_JOINTS):
                raise ValueError(
                    f"{name} must have shape (n_samples, {N_JOINTS}) = ({time.size}, "
                    f"{N_JOINTS}), got {value.shape}{where}"
                )
            object.__setattr__(self, name, value)
        sensor = np.asarray(self.sensor_time, dtype=np.float64).reshape(-1)
        if sensor.size > 1 and np.any(np.diff(sensor) < 0):
            raise ValueError(f"sensor_time must be sorted in increasing order{where}")
        object.__setattr__(self, "sensor_time", sensor)
        if not isinstance(self.label, str) or not self.label:
            raise ValueError(f"label must be a non-empty string, got {self.label!r}{where}")

    @property
    def n_samples(self) -> int:
        """Number of robot samples."""
        return int(self.time.size)

    @property
    def e(self) -> np.ndarray:
        """Joint position error ``q_d - q`` (n_samples, 7)."""
        return self.q_d - self.q

    @property
    def de(self) -> np.ndarray:
        """Joint velocity error ``dq_d - dq`` (n_samples, 7)."""
        return self.dq_d - self.dq

    @property
    def contact(self) -> np.ndarray:
        """Per-sample contact flags by the paper's 20 ms rule (see :func:`contact_mask`)."""
        return contact_mask(self.time, self.sensor_time)

    def feature(self, name: str) -> np.ndarray:
        """Return one feature block by name: a signal of :data:`SIGNALS`, ``"e"`` or ``"de"``."""
        if name in FEATURES:
            return getattr(self, name)
        raise ValueError(f"unknown feature {name!r}; expected one of {FEATURES}")

    def equals(self, other: Recording, *, atol: float = 0.0) -> bool:
        """Whether two recordings hold the same samples, sensor rows and labels."""
        if not isinstance(other, Recording) or other.n_samples != self.n_samples:
            return False
        arrays = ("time", "sensor_time", *SIGNALS)
        same_arrays = all(
            getattr(self, a).shape == getattr(other, a).shape
            and np.allclose(getattr(self, a), getattr(other, a), rtol=0.0, atol=atol)
            for a in arrays
        )
        return same_arrays and (self.label, self.motion, self.setup) == (
            other.label,
            other.motion,
            other.setup,
        )
