"""The generated contact sets of the shift and scaling protocols, simulated once and cached.

Three plans on newly drawn placements (:func:`~skcontact.simulation.plan_generated`):

* ``"robot-b"``: :data:`ROBOT_B_RECORDINGS` recordings of
  :data:`~skcontact.simulation.ROBOT_B` (20 placements per motion, every class), plan seed
  :data:`ROBOT_B_SEED`;
* ``"scaling"``: ``SIZES[-1]`` recordings of the nominal robot (91 placements per motion),
  plan seed :data:`SCALING_SEED`; the training sets of :data:`SIZES` recordings are its
  prefixes, balanced over motions and classes;
* ``"motions"``: :data:`MOTIONS_RECORDINGS` recordings of the nominal robot on
  :data:`N_NEW_MOTIONS` new motions (:func:`motions_plan`), none of the paper's five;
* ``"more-motions"``: :data:`MORE_MOTIONS_RECORDINGS` recordings on
  :data:`N_MORE_MOTIONS` further new motions (:func:`more_motions_plan`), none of the
  others.

Disjointness: every generated setup is drawn by
:func:`~skcontact.simulation.disjoint_setups`, which refuses any placement of the built-in
catalogues (train, test, benchmark); the robot-B plan also excludes every setup of the
scaling plan; :func:`generated_plans` re-checks both. Each recording is, as always, built
slightly off its setup (:meth:`~skcontact.simulation.Setup.jittered`).

:func:`generate` simulates the chunks not cached yet into a folder (a progress bar per
chunk); :func:`load_generated` reads a plan's first ``n`` recordings' contacts back.
"""

from __future__ import annotations

import itertools
import sys
import time
from pathlib import Path

import numpy as np

#: Plan seeds of the generated sets.
SCALING_SEED, ROBOT_B_SEED, MOTIONS_SEED, MORE_MOTIONS_SEED = 1, 2, 3, 4
#: Training-set sizes of the scaling protocol (recordings): the scaling plan's prefixes.
SIZES = (85, 170, 340, 680, 1360)
#: Recordings of the robot-B split.
ROBOT_B_RECORDINGS = 300
#: New motions (:func:`~skcontact.simulation.protocol.random_motions`) of the "motions"
#: plan, and its recordings (every class on every motion, blocks of setups).
N_NEW_MOTIONS, MOTIONS_RECORDINGS = 34, 340
#: Further new motions of the "more-motions" plan (named ``n000``…), and its recordings.
N_MORE_MOTIONS, MORE_MOTIONS_RECORDINGS = 68, 680
#: The generated plans.
PLANS = ("robot-b", "scaling", "motions", "more-motions")


def _setups(plan) -> set:
    from .protocol import Setup

    return {(p["motion"], Setup(**p["setup"])) for p in plan}


def generated_plans() -> dict:
    """The two plans (lists of :func:`~skcontact.simulation.simulate_recording` keyword
    arguments), their disjointness from the catalogues and from each other checked.

    Examples
    --------
    >>> plans = generated_plans()  # doctest: +SKIP
    >>> {name: len(plan) for name, plan in plans.items()}  # doctest: +SKIP
    {'scaling': 1360, 'robot-b': 300}
    """
    from .protocol import catalogued_setups
    from .robot import ROBOT_B
    from .simulate import plan_generated

    scaling = plan_generated(SIZES[-1], SCALING_SEED)
    taken = [s for _, s in _setups(scaling)]
    robot_b = plan_generated(ROBOT_B_RECORDINGS, ROBOT_B_SEED, robot=ROBOT_B, exclude=taken)
    catalogued = catalogued_setups()
    a, b = _setups(scaling), _setups(robot_b)
    if {s for _, s in a} & catalogued or {s for _, s in b} & catalogued or a & b:
        raise RuntimeError("a generated placement repeats another: the plans are not disjoint")
    return {"scaling": scaling, "robot-b": robot_b, "motions": motions_plan(),
            "more-motions": more_motions_plan()}


def motions_plan() -> list[dict]:
    """The "motions" plan: :data:`MOTIONS_RECORDINGS` recordings of the nominal robot on
    :data:`N_NEW_MOTIONS` motions none of the paper's (``random_motions(N_NEW_MOTIONS,
    MOTIONS_SEED)``, named ``m000``…), balanced over motions and classes — training data
    with variety of motion rather than volume; every contact of the built-in splits is on
    a motion it never holds.

    Examples
    --------
    >>> plan = motions_plan()  # doctest: +SKIP
    >>> len(plan), len({p["motion"].name for p in plan})  # doctest: +SKIP
    (340, 34)
    """
    return _new_motions_plan(N_NEW_MOTIONS, MOTIONS_RECORDINGS, MOTIONS_SEED, "m")


def more_motions_plan() -> list[dict]:
    """The "more-motions" plan: :data:`MORE_MOTIONS_RECORDINGS` recordings on
    :data:`N_MORE_MOTIONS` further motions (``random_motions(N_MORE_MOTIONS,
    MORE_MOTIONS_SEED)``, named ``n000``…), balanced as :func:`motions_plan`; with it,
    the two plans give training data on 102 motions none of the paper's.

    Examples
    --------
    >>> plan = more_motions_plan()  # doctest: +SKIP
    >>> len(plan), len({p["motion"].name for p in plan})  # doctest: +SKIP
    (680, 68)
    """
    return _new_motions_plan(N_MORE_MOTIONS, MORE_MOTIONS_RECORDINGS, MORE_MOTIONS_SEED, "n")


def _new_motions_plan(n_motions: int, n_recordings: int, seed: int, prefix: str) -> list:
    from .protocol import random_motions
    from .simulate import plan_generated

    motions = random_motions(n_motions, seed, prefix=prefix)
    return plan_generated(n_recordings, seed, motions=motions)


def chunks() -> list[tuple[str, int, int]]:
    """``(plan, first, last)`` of every cached chunk, in generation order (robot B first,
    then the scaling plan in the steps of :data:`SIZES`).

    Examples
    --------
    >>> chunks()[:3]
    [('robot-b', 0, 300), ('scaling', 0, 85), ('scaling', 85, 170)]
    """
    return [("robot-b", 0, ROBOT_B_RECORDINGS)] + [
        ("scaling", lo, hi) for lo, hi in itertools.pairwise((0, *SIZES))] + [
        ("motions", 0, MOTIONS_RECORDINGS), ("more-motions", 0, MORE_MOTIONS_RECORDINGS)]


def chunk_path(folder, name: str, first: int, last: int) -> Path:
    """The cache file of one chunk.

    Examples
    --------
    >>> chunk_path("cache", "scaling", 85, 170).name
    'scaling_0085-0170.npz'
    """
    return Path(folder) / f"{name}_{first:04d}-{last:04d}.npz"


def load_generated(name: str, n: int, folder):
    """The contacts of the first ``n`` recordings of a generated plan, from the cache.

    Parameters
    ----------
    name : {"robot-b", "scaling", "motions", "more-motions"}
    n : int
        Recordings (the plan's first ``n``; recording ids are plan positions).
    folder : path-like
        The cache folder :func:`generate` wrote.

    Returns
    -------
    ContactSet

    Raises
    ------
    FileNotFoundError
        If a chunk the first ``n`` recordings need is not generated yet.

    Examples
    --------
    >>> load_generated("scaling", 85, "benchmarks/.cache")  # doctest: +SKIP
    ContactSet(n_contacts=255, ...)
    """
    from ..datasets import ContactSet, read_contact_set

    if name not in PLANS:
        raise ValueError(f"name must be one of {PLANS}, got {name!r}")
    parts, ids = [], []
    for plan, lo, hi in chunks():
        if plan != name or lo >= n:
            continue
        path = chunk_path(folder, plan, lo, hi)
        if not path.exists():
            raise FileNotFoundError(f"{path} is not generated yet (skcontact.simulation."
                                    "generated.generate writes it)")
        part = read_contact_set(path)
        parts.append(part)
        ids.append(part.meta["recording"].to_numpy() + lo)
    if not parts:
        raise ValueError(f"n must be >= 1, got {n!r}")
    data = ContactSet.concat(parts) if len(parts) > 1 else parts[0]
    data.meta["recording"] = np.concatenate(ids)
    return data.subset(np.flatnonzero(data.groups < n))


def generate(folder, *, n_jobs: int = -1, progress: bool = True, plans=PLANS) -> list[Path]:
    """Simulate and cache every chunk of ``plans`` not in ``folder`` yet.

    About 1.4 CPU seconds per recording (4 passes); each chunk is written when done, so an
    interrupted run resumes at the next chunk. A recording whose simulation diverges in
    MuJoCo is left out with a warning (the chunk's metadata lists its plan position as
    ``diverged_positions``); the others keep their plan positions as recording ids.

    Returns
    -------
    list of Path
        The chunks written by this call.

    Examples
    --------
    >>> generate("benchmarks/.cache", n_jobs=2)  # doctest: +SKIP
    """
    from ..datasets import extract_contacts, write_contact_set
    from ..datasets.builtin import simulation_platform
    from .simulate import simulate_plan

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    all_plans, written = None, []
    for name, lo, hi in chunks():
        path = chunk_path(folder, name, lo, hi)
        if name not in plans or path.exists():
            continue
        all_plans = all_plans or generated_plans()
        start = time.perf_counter()
        simulated = simulate_plan(all_plans[name][lo:hi], n_jobs=n_jobs, progress=progress,
                                  desc=f"{name} {lo}-{hi}", skip_diverged=True)
        kept = np.array([i for i, r in enumerate(simulated) if r is not None], dtype=int)
        recordings = [simulated[i] for i in kept]
        contacts = extract_contacts(recordings)
        # recording ids stay plan positions (within the chunk) where one diverged
        for table in (contacts.meta, contacts.dropped):
            if len(table):
                table["recording"] = kept[table["recording"].to_numpy(dtype=np.int64)]
        bounced = sum(len(r.meta["contacts"]) > r.meta["scenario"]["n_passes"]
                      for r in recordings)
        diverged = sorted(set(range(hi - lo)) - set(kept.tolist()))
        write_contact_set(contacts, path, plan=name, first=lo, last=hi,
                          bounced_recordings=int(bounced),
                          diverged_positions=[lo + i for i in diverged], **simulation_platform())
        print(f"{name} {lo}-{hi}: {len(contacts)} contacts of {len(recordings)} recordings "
              f"({bounced} with more sensor contacts than passes; {len(diverged)} diverged "
              f"and left out: plan positions {[lo + i for i in diverged]}) in "
              f"{time.perf_counter() - start:.0f} s -> {path}", file=sys.stderr, flush=True)
        written.append(path)
    return written
