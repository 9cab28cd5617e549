"""The simulator's generated plans: recordings on placements in no built-in split.

Each plan (:data:`PLANS`) is a list of :func:`~skcontact.simulation.simulate_recording`
keyword arguments built by :func:`~skcontact.simulation.plan_generated` from its seed:

* ``"training"``: :data:`TRAINING_RECORDINGS` recordings of the nominal robot on the
  paper's five motions, to train on (the benchmark scripts' former ``scaling`` plan);
* ``"calibration"``: :data:`CALIBRATION_RECORDINGS` more of the nominal robot on other
  placements, to calibrate a guarantee (:class:`~skcontact.safety.RecallGuarantee`) on
  recordings the classifier never saw;
* ``"robot-b"``: :data:`ROBOT_B_RECORDINGS` recordings of
  :data:`~skcontact.simulation.ROBOT_B`, another robot;
* ``"new-motions"``: :data:`NEW_MOTIONS_RECORDINGS` recordings on :data:`N_NEW_MOTIONS`
  motions none of the paper's (:func:`~skcontact.simulation.random_motions`, named
  ``m000``…);
* ``"more-motions"``: :data:`MORE_MOTIONS_RECORDINGS` recordings on
  :data:`N_MORE_MOTIONS` further new motions (named ``n000``…).

Any first ``n`` recordings of a plan are balanced over its motions and classes (blocks of
setups, :func:`~skcontact.simulation.plan_generated`), so a plan's prefixes are nested
training sets.

Disjointness: every setup is drawn by :func:`~skcontact.simulation.disjoint_setups`, which
refuses any placement of the built-in catalogues (train, test, benchmark); ``robot-b``
also excludes every setup of ``training``, and ``calibration`` those of ``training`` and
``robot-b``; :func:`draw_plans` checks it all again.

Drawing the setups and motions takes minutes (:func:`~skcontact.simulation.placement.
placement_problem` for each candidate), so they are drawn once and shipped as package data
(``simulation/data/generated_plans.json``); :func:`generated_plan` builds a plan's first
``n`` entries from it in milliseconds. ``python -m skcontact.simulation.generated``
draws them again and rewrites the file (same seeds, same file).
:func:`skcontact.datasets.load_simulated_contacts` simulates and caches the recordings.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import astuple, dataclass
from functools import lru_cache
from numbers import Integral
from pathlib import Path

from ..utils import atomic_write
from .catalogue import catalogued_setups
from .motions import MOTIONS, Motion
from .placement import Setup, random_motions
from .plans import draw_generated_setups, plan_from_setups, setups_per_motion
from .robot import ROBOT_B, RobotParams

#: Recordings of each plan.
TRAINING_RECORDINGS, CALIBRATION_RECORDINGS, ROBOT_B_RECORDINGS = 1360, 680, 300
#: New motions of the "new-motions" plan and its recordings (every class on every motion).
N_NEW_MOTIONS, NEW_MOTIONS_RECORDINGS = 34, 340
#: Further new motions of the "more-motions" plan and its recordings.
N_MORE_MOTIONS, MORE_MOTIONS_RECORDINGS = 68, 680
#: The shipped setups and motions (package data).
PLANS_FILE = Path(__file__).parent / "data" / "generated_plans.json"


@dataclass(frozen=True)
class GeneratedPlan:
    """How one generated plan is drawn.

    Attributes
    ----------
    name : str
        The plan's name.
    size : int
        Its recordings.
    seed : int
        Seed of its setups, motions and recordings (:func:`plan_generated`'s
        ``random_state``; :func:`random_motions`'s too).
    robot : str
        ``"nominal"`` or ``"robot-b"`` (:data:`~skcontact.simulation.ROBOT_B`).
    n_motions : int
        New motions drawn for it (0: the paper's five).
    prefix : str
        Names of its new motions (``prefix`` and a number).
    exclude : tuple of str
        The plans whose setups it avoids.
    summary : str
        What it holds, for a user.

    Examples
    --------
    >>> PLANS["calibration"].exclude
    ('training', 'robot-b')
    """

    name: str
    size: int
    seed: int
    robot: str = "nominal"
    n_motions: int = 0
    prefix: str = ""
    exclude: tuple = ()
    summary: str = ""


#: The generated plans, in drawing order (a plan's exclusions come before it).
PLANS = {p.name: p for p in (
    GeneratedPlan("training", TRAINING_RECORDINGS, 1,
                  summary="nominal robot, the paper's five motions: to train on"),
    GeneratedPlan("robot-b", ROBOT_B_RECORDINGS, 2, robot="robot-b", exclude=("training",),
                  summary="another robot (ROBOT_B), the paper's five motions"),
    GeneratedPlan("new-motions", NEW_MOTIONS_RECORDINGS, 3, n_motions=N_NEW_MOTIONS,
                  prefix="m", summary=f"nominal robot, {N_NEW_MOTIONS} motions none of "
                                      "the paper's"),
    GeneratedPlan("more-motions", MORE_MOTIONS_RECORDINGS, 4, n_motions=N_MORE_MOTIONS,
                  prefix="n", summary=f"nominal robot, {N_MORE_MOTIONS} further new motions"),
    GeneratedPlan("calibration", CALIBRATION_RECORDINGS, 5,
                  exclude=("training", "robot-b"),
                  summary="nominal robot, the paper's five motions, other placements: to "
                          "calibrate a guarantee on"),
)}


def check_plan(name) -> GeneratedPlan:
    """The plan called ``name``, or ValueError listing the plans.

    Examples
    --------
    >>> check_plan("training").size
    1360
    """
    if name not in PLANS:
        raise ValueError(f"plan must be one of {tuple(PLANS)}, got {name!r}")
    return PLANS[name]


def _robot(plan: GeneratedPlan) -> RobotParams:
    return ROBOT_B if plan.robot == "robot-b" else RobotParams()


def generated_plan(name: str, n_recordings: int | None = None) -> list[dict]:
    """The first ``n_recordings`` entries of a generated plan, from the shipped setups.

    Parameters
    ----------
    name : {"training", "calibration", "robot-b", "new-motions", "more-motions"}
        The plan (:data:`PLANS`).
    n_recordings : int or None
        How many (1 to the plan's size); None: all.

    Returns
    -------
    list of dict
        Keyword arguments of :func:`~skcontact.simulation.simulate_recording`, the same as
        :func:`~skcontact.simulation.plan_generated` on the drawn setups.

    Examples
    --------
    >>> plan = generated_plan("calibration", 4)
    >>> len(plan), sorted({p["label"] for p in plan[:3]})
    (4, ['aluminium', 'human', 'pvc'])
    >>> generated_plan("training", 20)[:15] == generated_plan("training", 15)
    True
    """
    plan = check_plan(name)
    n = plan.size if n_recordings is None else n_recordings
    if isinstance(n, bool) or not isinstance(n, Integral) or not 1 <= n <= plan.size:
        raise ValueError(f"n_recordings must be an int from 1 to {plan.size} (the "
                         f"{name!r} plan's size), got {n_recordings!r}")
    drawn = _shipped()[name]
    motions = {m["name"]: Motion.from_dict(m) for m in drawn.get("motions", [])}
    setups = {motions.get(m, m): [Setup(*row) for row in rows]
              for m, rows in drawn["setups"].items()}
    return plan_from_setups(setups, int(n), plan.seed, robot=_robot(plan))


@lru_cache(maxsize=1)
def _shipped() -> dict:
    drawn = json.loads(PLANS_FILE.read_text())
    for name, plan in PLANS.items():
        if drawn.get(name, {}).get("seed") != plan.seed:
            raise RuntimeError(f"{PLANS_FILE} does not hold the {name!r} plan of seed "
                               f"{plan.seed}: rebuild it with python -m "
                               "skcontact.simulation.generated")
    return drawn


def draw_plans(*, verbose: bool = True) -> dict:
    """Draw every plan's setups (and new motions) from its seed, disjointness checked.

    What :data:`PLANS_FILE` holds; minutes on one core (most of it the new motions).

    Returns
    -------
    dict
        Plan name -> ``{"seed", "setups": {motion: rows of Setup fields}, "motions":
        [Motion fields]}`` (``"motions"`` for plans of new motions only).

    Examples
    --------
    >>> drawn = draw_plans()  # doctest: +SKIP
    >>> drawn["training"]["seed"]  # doctest: +SKIP
    1
    """
    drawn, taken = {}, {}
    for plan in PLANS.values():
        start = time.perf_counter()
        motions = (random_motions(plan.n_motions, plan.seed, prefix=plan.prefix)
                   if plan.n_motions else list(MOTIONS))
        exclude = [s for other in plan.exclude for s in taken[other]]
        n_blocks = setups_per_motion(plan.size, len(motions))
        setups = {getattr(m, "name", m): rows for m, rows in
                  draw_generated_setups(motions, n_blocks, plan.seed, exclude=exclude).items()}
        taken[plan.name] = [s for rows in setups.values() for s in rows]
        drawn[plan.name] = {"seed": plan.seed,
                            "setups": {m: [list(astuple(s)) for s in rows]
                                       for m, rows in setups.items()}}
        if plan.n_motions:
            drawn[plan.name]["motions"] = [m.to_dict() for m in motions]
        if verbose:
            print(f"{plan.name}: {len(motions)} motions x {n_blocks} setups in "
                  f"{time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)
    catalogued = catalogued_setups()
    names = list(taken)
    for i, name in enumerate(names):
        # placements of new motions are on other paths: only the paper motions' can clash
        mine = {(m, tuple(r)) for m, rows in drawn[name]["setups"].items() for r in rows}
        clash = set(taken[name]) & catalogued if not PLANS[name].n_motions else set()
        for other in names[i + 1:]:
            clash |= mine & {(m, tuple(r)) for m, rows in drawn[other]["setups"].items()
                             for r in rows}
        if clash:
            raise RuntimeError(f"plan {name!r} repeats a placement of another: {clash}")
    return drawn


def _main(argv=None) -> int:
    """Draw the plans again and write :data:`PLANS_FILE` (or ``--out``)."""
    parser = argparse.ArgumentParser(prog="python -m skcontact.simulation.generated",
                                     description=_main.__doc__, allow_abbrev=False)
    parser.add_argument("--out", type=Path, default=PLANS_FILE)
    args = parser.parse_args(argv)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(args.out, "w") as f:
        json.dump(draw_plans(), f, separators=(",", ":"))
        f.write("\n")
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_main())
