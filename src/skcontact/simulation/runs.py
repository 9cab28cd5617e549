"""Simulated runs: one recording from its arguments, and a plan of them in parallel.

:func:`simulate_recording` draws a scenario and simulates it (the arguments that give it
again are stored in ``meta["call"]``); :func:`simulate_plan` simulates a list of such
arguments with joblib, the same recordings whatever the workers;
:func:`screen_setup` simulates a setup's contacts to accept or reject it.
"""

from __future__ import annotations

import warnings

from joblib import Parallel, delayed

from ..datasets.recording import Recording
from ..utils import progress_bar
from .catalogue import resolve_setup
from .motions import check_motion
from .physics import SimulationDiverged, run_scenario
from .scenario import check_n_passes, make_scenario


def simulate_recording(
    motion, setup, label, random_state=None, *, n_passes: int = 4, leg_duration=None,
    robot=None,
) -> Recording:
    """Simulate one recording of the paper's protocol.

    The robot repeats ``motion`` back and forth ``n_passes`` times; the object of class
    ``label`` stands where ``setup`` puts it, so that each outward pass hits it and the
    impedance controller pushes on until the motion turns back.

    Parameters
    ----------
    motion : {"a2", "a4", "b11", "c3", "c4"}
        Motion.
    setup : str or Setup
        A setup name of the motion (``"s1"``... training placements, ``"t1"``... test
        placements, ``"bm1"``... benchmark placements, see
        :func:`~skcontact.simulation.catalogue`) or a
        :class:`~skcontact.simulation.Setup`.
    label : {"human", "pvc", "aluminium"}
        Object class.
    random_state : int, numpy.random.SeedSequence, numpy.random.Generator or None
        Seed. The integer seed used is stored in ``meta["scenario"]["seed"]``: calling again
        with it (and the same other arguments) gives the same recording.
    n_passes : int, default=4
        Number of passes, i.e. of contacts.
    leg_duration : float or None
        Duration of one leg of the motion (s); None takes the motion's nominal duration.
    robot : RobotParams, dict or None
        The robot (see :func:`make_scenario`); None: the nominal one, as in every shipped
        split.

    Returns
    -------
    Recording
        200 Hz signals, the contact sensor's rows, ``source="simulation"``, and in ``meta``
        the scenario and the simulated contacts (times, duration, peak normal force).

    Examples
    --------
    >>> rec = simulate_recording("a2", "s1", "pvc", random_state=0, n_passes=1)
    >>> rec.label, rec.tau_J.shape[1], len(rec.meta["contacts"])
    ('pvc', 7, 1)
    """
    scenario = make_scenario(
        motion, setup, label, random_state, n_passes=n_passes, leg_duration=leg_duration,
        robot=robot,
    )
    rec = run_scenario(scenario)
    # the arguments that regenerate this recording: simulate_recording(**rec.meta["call"])
    rec.meta["call"] = {
        "motion": scenario.motion,
        "setup": setup
        if isinstance(setup, str)
        else resolve_setup(motion, setup)[1].to_dict(),
        "label": scenario.label,
        "random_state": scenario.seed,
        "n_passes": scenario.n_passes,
        "leg_duration": leg_duration,
    }
    if not scenario.robot.is_nominal:
        rec.meta["call"]["robot"] = scenario.robot.to_dict()
    return rec


def screen_setup(motion, setup, *, n_trials: int = 2) -> bool:
    """Whether a setup gives clean contacts: one sensor contact of 0.1 s or more per pass.

    Simulates one pass against a PVC tube and an aluminium profile (``n_trials`` instances
    each) at the motion's speed. Placements where the arm bounces off
    and stays clear of a hard object for longer than the 50 ms that end a contact are
    rejected, as an experimenter would move the object until the contacts were clean.

    Parameters
    ----------
    motion : str
        Motion name.
    setup : Setup
        Candidate placement.
    n_trials : int, default=2
        Object instances per class.

    Returns
    -------
    bool

    Examples
    --------
    >>> from skcontact.simulation import catalogue
    >>> screen_setup("a4", catalogue("a4")["s1"])  # doctest: +SKIP
    True
    """
    m = check_motion(motion)
    for label in ("aluminium", "pvc"):
        for seed in range(n_trials):
            rec = simulate_recording(m.name, setup, label, seed, n_passes=1)
            contacts = rec.meta["contacts"]
            if len(contacts) != 1 or contacts[0]["duration"] < 0.1:
                return False
    return True


def _recording_or_none(**spec) -> Recording | None:
    """:func:`simulate_recording`, or None where the simulation diverged."""
    try:
        return simulate_recording(**spec)
    except SimulationDiverged:
        return None


def simulate_plan(plan, *, n_passes: int = 4, n_jobs: int = -1, progress: bool = True,
                  desc: str = "simulating", skip_diverged: bool = False) -> list:
    """Simulate a plan (a list of :func:`simulate_recording` keyword arguments) in parallel.

    The recordings are those of calling :func:`simulate_recording` on each entry in turn,
    whatever ``n_jobs``. A recording whose simulation diverges raises
    :class:`SimulationDiverged`; with ``skip_diverged=True`` it is None in the list
    instead (one plan position per entry either way) and a warning names it.

    Examples
    --------
    >>> plan = [{"motion": "a2", "setup": "s1", "label": "pvc", "random_state": 0}]
    >>> [r.label for r in simulate_plan(plan, n_passes=1, n_jobs=1, progress=False)]
    ['pvc']
    """
    n_passes = check_n_passes(n_passes)
    run = _recording_or_none if skip_diverged else simulate_recording
    tasks = (delayed(run)(**{**spec, "n_passes": n_passes}) for spec in plan)
    results = Parallel(n_jobs=n_jobs, return_as="generator")(tasks)
    recordings = list(progress_bar(results, len(plan), desc, enabled=progress))
    for position, recording in enumerate(recordings):
        if recording is None:
            spec = plan[position]
            motion = getattr(spec.get("motion"), "name", spec.get("motion"))  # or a Motion
            warnings.warn(
                f"{desc}: plan position {position} ({motion}, "
                f"{spec.get('label')}) diverged in MuJoCo and is left out",
                UserWarning, stacklevel=2)
    return recordings
