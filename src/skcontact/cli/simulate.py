"""Simulate a generated plan's recordings into the cache, as load_simulated_contacts does.

Makes the contacts of the first --recordings recordings of --plan
(skcontact.simulation.generated.PLANS: "training" to train on, "calibration" to calibrate
a guarantee on, "robot-b", "new-motions", "more-motions"; placements in no built-in split)
and caches them, one file per recording: in --cache, else the folder of the SKCONTACT_CACHE
environment variable, else the user's cache folder. What is cached already is not simulated
again, so an interrupted run resumes; afterwards
skcontact.datasets.load_simulated_contacts(PLAN, N) reads them in seconds. About 1.4 CPU
seconds a recording (MuJoCo: pip install "skcontact[sim]").
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    # the plans' names written out: importing skcontact.simulation would load MuJoCo
    parser.add_argument("--plan", required=True, metavar="NAME",
                        help="the generated plan (skcontact.simulation.generated.PLANS): "
                             "training (1,360 recordings, to train on), calibration (680, "
                             "other placements, to calibrate a guarantee on), robot-b (300, "
                             "another robot), new-motions (340, 34 motions none of the "
                             "paper's), more-motions (680, 68 further new motions)")
    parser.add_argument("--recordings", required=True, type=int, metavar="N",
                        help="the plan's first N recordings")
    parser.add_argument("--cache", type=Path, default=None, metavar="DIR",
                        help="cache folder (default: $SKCONTACT_CACHE, else the user's cache "
                             "folder)")
    parser.add_argument("--jobs", type=int, default=-1, metavar="J",
                        help="parallel workers (default -1: every core)")


def run(args) -> int:
    from ..datasets import load_simulated_contacts, simulated_cache_dir

    started = time.perf_counter()
    contacts = load_simulated_contacts(args.plan, args.recordings, cache=args.cache,
                                       n_jobs=args.jobs)
    held = len(set(contacts.groups.tolist()))
    print(f"{args.plan!r}: {len(contacts)} contacts of {held} of its first {args.recordings} "
          f"recordings in {time.perf_counter() - started:.0f} s; cached in "
          f"{simulated_cache_dir(args.cache)}")
    print(f"load them: skcontact.datasets.load_simulated_contacts({args.plan!r}, "
          f"{args.recordings})")
    return 0
