"""Publishing a recording as a robot's state publisher would: the tests of ROS bags and
``benchmarks/bench_rosbag.py`` share it."""

from __future__ import annotations

import numpy as np

from skcontact.datasets import SIGNALS, Recording


def publish(rec: Recording, *, rate: float = 1000.0, jitter_ms: float = 0.1, drop=None,
            seed=0) -> Recording:
    """``rec`` as a publisher at ``rate`` sends it: samples interpolated at times jittered
    uniformly by up to ``jitter_ms`` (the first and last on the source's own), those within
    ``drop`` (start in s, length in ms) lost; the sensor rows and label kept."""
    rng = np.random.default_rng(seed)
    n = round((rec.time[-1] - rec.time[0]) * rate) + 1
    time = rec.time[0] + np.arange(n) / rate
    time[1:-1] += rng.uniform(-jitter_ms, jitter_ms, n - 2) / 1000.0
    if drop is not None:
        start, length = drop
        time = time[(time < start) | (time > start + length / 1000.0)]
    signals = {s: np.column_stack([np.interp(time, rec.time, x) for x in getattr(rec, s).T])
               for s in SIGNALS}
    return Recording(time=time, **signals, sensor_time=rec.sensor_time, label=rec.label,
                     motion=rec.motion, setup=rec.setup)
