"""Data-set plans: which recordings a set holds, and their seeds.

A *plan* is a list of :func:`~skcontact.simulation.simulate_recording` keyword arguments,
one per recording, each with its own seed derived from one ``random_state``:
:func:`plan_split` gives the built-in training, test and benchmark splits (catalogued
setups), :func:`plan_generated` sets on newly drawn placements (:func:`plan_from_setups`
on setups already drawn). :func:`simulate_split` and :func:`simulate_recordings`
simulate a split or a set spread over motions and setups
(:func:`~skcontact.simulation.simulate_plan` runs any plan).
"""

from __future__ import annotations

from numbers import Integral

import numpy as np

from ..datasets.recording import Recording
from . import objects
from .catalogue import CATALOGUE, catalogue, disjoint_setups
from .motions import MOTIONS, check_motion
from .robot import check_robot
from .runs import simulate_plan
from .scenario import as_seed, check_n_passes

#: Index of each split's random streams (plan, recording seeds and order) under a seed.
SPLIT_STREAMS = {"train": 0, "test": 1, "benchmark": 2}
#: Seed stream index of the generated plans' setups and recordings (after SPLIT_STREAMS').
GENERATED_STREAM = 3


def _child_seeds(entropy, n: int) -> list[int]:
    """``n`` independent integer seeds derived from an int (or a list of ints)."""
    return [as_seed(child) for child in np.random.SeedSequence(entropy).spawn(n)]


def plan_split(split: str, random_state=None) -> list[dict]:
    """The data set plan of one split: 85 training, 40 test or 300 benchmark recordings.

    Training: every motion with each of its training setups (4-6 per motion, 25 in all)
    and every class (75 recordings), plus 10 repeats spread over classes and setups. Test:
    the 20 test setups (other placements, same motions), two classes each in turn (40
    recordings, 13-14 per class). These two are the paper's proportions. Benchmark: the
    100 benchmark setups (20 per motion, placements in neither of the others) with every
    class (300 recordings, 100 per class), a held-out set large enough to rank methods.
    The recordings come in a seeded, shuffled order (the position is the recording id of
    the built-in set): listed as built, the labels would cycle with period 3, and
    ``GroupKFold(3)`` would put all recordings of a class in one fold.

    Each split draws from its own streams of ``random_state`` (index 0 train, 1 test,
    2 benchmark: :data:`SPLIT_STREAMS`), so adding a split changes no other.

    Parameters
    ----------
    split : {"train", "test", "benchmark"}
        Which part.
    random_state : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Seed of the plan (the repeats) and of the recordings' seeds.

    Returns
    -------
    list of dict
        Keyword arguments of :func:`simulate_recording` (``motion``, ``setup``, ``label``,
        ``random_state``), one per recording.

    Examples
    --------
    >>> plan = plan_split("test", random_state=0)
    >>> len(plan), sorted({p["label"] for p in plan})
    (40, ['aluminium', 'human', 'pvc'])
    >>> bench = plan_split("benchmark", random_state=0)
    >>> len(bench), sorted({p["setup"][:2] for p in bench})
    (300, ['bm'])
    """
    if split not in CATALOGUE:
        raise ValueError(f"split must be one of {tuple(CATALOGUE)}, got {split!r}")
    seed = as_seed(random_state)
    stream = SPLIT_STREAMS[split]
    labels = list(objects.LABELS)
    pairs = [(m, s) for m in MOTIONS for s in catalogue(m, split)]
    plan = []
    if split == "train":
        rng = np.random.default_rng([seed, stream])
        plan = [(m, s, label) for m, s in pairs for label in labels]
        extra = rng.choice(len(pairs), size=10, replace=False)
        plan += [(*pairs[j], labels[i % 3]) for i, j in enumerate(extra)]
    elif split == "test":
        for j, (m, s) in enumerate(pairs):
            plan += [(m, s, label) for label in labels if label != labels[j % 3]]
    else:
        plan = [(m, s, label) for m, s in pairs for label in labels]
    seeds = _child_seeds([seed, stream], len(plan))
    specs = [
        {"motion": m, "setup": s, "label": label, "random_state": sd}
        for (m, s, label), sd in zip(plan, seeds, strict=True)
    ]
    order = np.random.default_rng([seed, stream, 2]).permutation(len(specs))
    return [specs[i] for i in order]


def simulate_split(
    split: str,
    random_state=None,
    *,
    n_passes: int = 4,
    n_jobs: int = -1,
    progress: bool = True,
) -> list[Recording]:
    """Simulate the training (85 recordings), test (40) or benchmark (300) set.

    See :func:`plan_split` for the plans. The splits' placements differ whatever the seeds,
    and each split draws its noise from its own stream of ``random_state``.

    Parameters
    ----------
    split : {"train", "test", "benchmark"}
        Which part.
    random_state : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Seed.
    n_passes : int, default=4
        Contacts per recording.
    n_jobs : int, default=-1
        Parallel workers (-1: all cores).
    progress : bool, default=True
        Show a progress bar on stderr.

    Returns
    -------
    list of Recording

    Examples
    --------
    >>> test = simulate_split("test", random_state=1, n_jobs=2)  # doctest: +SKIP
    >>> len(test)  # doctest: +SKIP
    40
    """
    return simulate_plan(plan_split(split, random_state), n_passes=n_passes, n_jobs=n_jobs,
                         progress=progress, desc=f"simulating {split}")


def simulate_recordings(
    n_per_class: int = 10,
    *,
    motions=None,
    labels=objects.LABELS,
    split: str = "train",
    random_state=None,
    n_passes: int = 4,
    n_jobs: int = -1,
    progress: bool = True,
) -> list[Recording]:
    """Simulate ``n_per_class`` recordings of each class, spread over motions and setups.

    Recording ``i`` of a class uses motion ``motions[i % len(motions)]`` and that motion's
    setups in turn. Each recording gets its own seed, derived from ``random_state``, so the
    result does not depend on ``n_jobs`` or on the joblib backend (use
    ``joblib.parallel_config(backend="dask")`` or ``"ray"`` to spread the work).

    Parameters
    ----------
    n_per_class : int, default=10
        Recordings per class (>= 1).
    motions : sequence of str or None
        Motions to use; None uses all five.
    labels : sequence of str, default=("aluminium", "human", "pvc")
        Classes.
    split : {"train", "test", "benchmark"}, default="train"
        Which setup catalogue to place the objects from.
    random_state : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Seed of the whole set.
    n_passes : int, default=4
        Contacts per recording.
    n_jobs : int, default=-1
        Parallel workers (joblib; -1: all cores).
    progress : bool, default=True
        Show a progress bar on stderr.

    Returns
    -------
    list of Recording

    Examples
    --------
    >>> recs = simulate_recordings(1, motions=["a2"], random_state=0, n_passes=1,
    ...                            n_jobs=1, progress=False)  # doctest: +SKIP
    >>> [r.label for r in recs]  # doctest: +SKIP
    ['aluminium', 'human', 'pvc']
    """
    if isinstance(n_per_class, bool) or not isinstance(n_per_class, Integral) or n_per_class < 1:
        raise ValueError(f"n_per_class must be an int >= 1, got {n_per_class!r}")
    motions = list(MOTIONS) if motions is None else list(motions)
    if not motions:
        raise ValueError("motions must name at least one motion")
    for m in motions:
        check_motion(m)
    labels = list(labels)
    if not labels:
        raise ValueError("labels must name at least one class")
    for label in labels:
        objects.check_label(label)
    n_passes = check_n_passes(n_passes)
    specs = []
    for i in range(n_per_class):
        motion = motions[i % len(motions)]
        names = list(catalogue(motion, split))
        setup = names[(i // len(motions)) % len(names)]
        specs.extend({"motion": motion, "setup": setup, "label": label} for label in labels)
    seeds = _child_seeds(as_seed(random_state), len(specs))
    for spec, seed in zip(specs, seeds, strict=True):
        spec["random_state"] = seed
    return simulate_plan(specs, n_passes=n_passes, n_jobs=n_jobs, progress=progress)


def plan_generated(n_recordings: int, random_state=None, *, robot=None, exclude=(),
                   motions=None) -> list[dict]:
    """A plan of ``n_recordings`` recordings on newly drawn placements.

    Setups are drawn per motion by :func:`~skcontact.simulation.disjoint_setups`
    (never a catalogued placement, nor one of ``exclude``); block ``j`` holds setup ``j``
    of every motion with every class, and the recordings come block after block, so that
    any first ``n`` recordings are balanced over motions and classes to within one block
    (15 recordings for the five motions). Setup ``j`` and the seed of recording ``i``
    depend only on ``random_state`` and their position: a larger plan extends a smaller
    one, and nested training sets are the plan's prefixes.

    Parameters
    ----------
    n_recordings : int
        Number of recordings (>= 1).
    random_state : int or None
        Seed of the setups (stream ``[seed, 3, k]`` for motion ``k``) and of the
        recordings' seeds (stream ``[seed, 3]``).
    robot : RobotParams, dict or None
        Set on every recording (None: the nominal robot).
    exclude : iterable of Setup
        Placements to avoid besides the catalogues' (another plan's setups).
    motions : sequence of str or None
        Motions (None: the five).

    Returns
    -------
    list of dict
        Keyword arguments of :func:`simulate_recording`; ``setup`` is a dict of
        :class:`~skcontact.simulation.Setup` fields (recordings' ``setup`` is then
        ``"custom"``).

    Examples
    --------
    >>> plan = plan_generated(20, random_state=5)  # doctest: +SKIP
    >>> len(plan), plan[:15] == plan_generated(15, random_state=5)  # doctest: +SKIP
    (20, True)
    """
    if isinstance(n_recordings, bool) or not isinstance(n_recordings, Integral) \
            or n_recordings < 1:
        raise ValueError(f"n_recordings must be an int >= 1, got {n_recordings!r}")
    seed = as_seed(random_state)
    motions = list(MOTIONS) if motions is None else list(motions)
    setups = draw_generated_setups(motions, setups_per_motion(n_recordings, len(motions)),
                                   seed, exclude=exclude)
    return plan_from_setups(setups, n_recordings, seed, robot=robot)


def draw_generated_setups(motions, n_blocks: int, random_state, *, exclude=()) -> dict:
    """The setups of :func:`plan_generated`: ``n_blocks`` per motion, drawn by
    :func:`~skcontact.simulation.disjoint_setups` from stream
    ``[random_state, 3, k]`` for motion ``k``.

    Examples
    --------
    >>> setups = draw_generated_setups(["a2"], 1, 5)  # doctest: +SKIP
    >>> len(setups["a2"])  # doctest: +SKIP
    1
    """
    seed, exclude = as_seed(random_state), list(exclude)
    return {m: disjoint_setups(m, n_blocks, [seed, GENERATED_STREAM, k],
                                        exclude=exclude)
            for k, m in enumerate(motions)}


def setups_per_motion(n_recordings: int, n_motions: int) -> int:
    """Blocks (setups per motion) of a :func:`plan_generated` plan of ``n_recordings``:
    one block holds a setup of every motion with every class.

    Examples
    --------
    >>> setups_per_motion(16, 5)          # 15 recordings a block
    2
    """
    return -(-int(n_recordings) // (n_motions * len(objects.LABELS)))


def plan_from_setups(setups: dict, n_recordings: int, random_state, *, robot=None) -> list:
    """The plan of :func:`plan_generated` on setups already drawn: block ``j`` holds setup
    ``j`` of every motion with every class, block after block, and recording ``i`` gets
    the ``i``-th seed of stream ``[random_state, 3]``.

    Parameters
    ----------
    setups : dict
        Motion (a name or a :class:`~skcontact.simulation.Motion`) -> its
        :class:`~skcontact.simulation.Setup` list, at least
        :func:`setups_per_motion` long.
    n_recordings : int
    random_state : int
    robot : RobotParams, dict or None

    Returns
    -------
    list of dict

    Examples
    --------
    >>> from skcontact.simulation import catalogue
    >>> plan = plan_from_setups({"a2": [catalogue("a2")["s1"]]}, 2, 0)
    >>> [(p["motion"], p["label"]) for p in plan]
    [('a2', 'aluminium'), ('a2', 'human')]
    """
    labels = list(objects.LABELS)
    n_blocks = setups_per_motion(n_recordings, len(setups))
    short = [getattr(m, "name", m) for m, rows in setups.items() if len(rows) < n_blocks]
    if short:
        raise ValueError(f"{n_recordings} recordings need {n_blocks} setups of every "
                         f"motion; {short} have fewer")
    plan = [(m, setups[m][j], label) for j in range(n_blocks) for m in setups
            for label in labels][:n_recordings]
    seeds = _child_seeds([as_seed(random_state), GENERATED_STREAM], len(plan))
    robot = check_robot(robot)
    extra = {} if robot.is_nominal else {"robot": robot.to_dict()}
    return [{"motion": m, "setup": setup.to_dict(), "label": label, "random_state": sd, **extra}
            for (m, setup, label), sd in zip(plan, seeds, strict=True)]
