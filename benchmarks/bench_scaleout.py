"""Recordings per second of load_simulated_contacts on dask.distributed LocalClusters of 1
and 2 worker processes (one thread each): the speed-up of a second worker.

Each run simulates the first ``--recordings`` recordings of the "calibration" plan into a
fresh temporary cache; the runs alternate between the two clusters (so load from other
jobs hits both alike), after one warm-up run each (the workers import skcontact and
MuJoCo). Prints every run's rate and the medians with their ratio. Needs the ``sim`` and
``distributed`` extras.

Run::

    python benchmarks/bench_scaleout.py --recordings 8 --runs 3
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

WORKERS = (1, 2)


def rate(client, n_recordings: int) -> float:
    """Recordings per second of one run on ``client``'s cluster."""
    from joblib import parallel_config

    from skcontact.datasets import load_simulated_contacts

    with client.as_current(), parallel_config(backend="dask"):
        start = time.perf_counter()
        load_simulated_contacts("calibration", n_recordings, cache=tempfile.mkdtemp(),
                                progress=False)
        return n_recordings / (time.perf_counter() - start)


def main(argv=None) -> int:
    from dask.distributed import Client, LocalCluster

    parser = argparse.ArgumentParser(description=__doc__, allow_abbrev=False)
    parser.add_argument("--recordings", type=int, default=8, help="recordings a run")
    parser.add_argument("--runs", type=int, default=3, help="runs on each cluster")
    args = parser.parse_args(argv)
    clusters = {k: LocalCluster(n_workers=k, processes=True, threads_per_worker=1)
                for k in WORKERS}
    clients = {k: Client(cluster, set_as_default=False) for k, cluster in clusters.items()}
    for k, client in clients.items():
        rate(client, k)  # warm-up
    rates = {k: [] for k in WORKERS}
    for run in range(args.runs):
        for k, client in clients.items():
            rates[k].append(rate(client, args.recordings))
            print(f"run {run}, {k} worker(s): {rates[k][-1]:.3f} recordings/s", flush=True)
    medians = {k: statistics.median(v) for k, v in rates.items()}
    print(f"median: 1 worker {medians[1]:.3f}/s, 2 workers {medians[2]:.3f}/s, ratio "
          f"{medians[2] / medians[1]:.2f} ({args.recordings} recordings a run, {args.runs} "
          "runs each)")
    for k in WORKERS:
        clients[k].close()
        clusters[k].close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
