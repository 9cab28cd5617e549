"""Generated plans: a recording that diverges in MuJoCo raises unless skipped, then named;
random motions are seeded and simulate (the cached sets: test_simulated.py)."""

import pytest

from skcontact.simulation import SimulationDiverged, plan_generated, runs, simulate_plan

PLAN = plan_generated(3, 1)


@pytest.fixture
def diverging_second(monkeypatch):
    """simulate_recording diverges for the plan's second entry."""
    real = runs.simulate_recording

    def fake(**spec):
        if spec["random_state"] == PLAN[1]["random_state"]:
            raise SimulationDiverged("simulation diverged for scenario (test)")
        return real(**spec)

    monkeypatch.setattr(runs, "simulate_recording", fake)


def test_a_diverged_recording_raises_unless_skipped(diverging_second):
    with pytest.raises(SimulationDiverged):
        simulate_plan(PLAN[:2], n_passes=1, n_jobs=1, progress=False)
    with pytest.warns(UserWarning, match="plan position 1 .* diverged"):
        out = simulate_plan(PLAN[:2], n_passes=1, n_jobs=1, progress=False,
                            skip_diverged=True)
    assert out[1] is None and out[0].label == PLAN[0]["label"]


def test_random_motions_are_seeded_clear_of_collisions_and_simulate():
    from skcontact.datasets import extract_contacts
    from skcontact.simulation import (
        GENERATED_GEOMS,
        MOTIONS,
        Motion,
        path_clearance,
        random_motions,
    )

    motions = random_motions(2, random_state=4, prefix="x")
    assert motions == random_motions(2, random_state=4, prefix="x")
    assert [m.name for m in motions] == ["x000", "x001"]
    for m in motions:
        assert path_clearance(m) > 0 and set(m.geoms) <= set(GENERATED_GEOMS)
        assert m.name not in MOTIONS and Motion.from_dict(m.to_dict()) == m
    plan = plan_generated(3, 9, motions=motions[:1])
    [recording] = simulate_plan(plan[:1], n_passes=1, n_jobs=1, progress=False)
    assert recording.meta["scenario"]["motion"] == "x000"
    assert Motion.from_dict(recording.meta["scenario"]["path"]) == motions[0]
    assert extract_contacts([recording]).meta["motion"].tolist() == ["x000"]
    with pytest.raises(ValueError, match="n must be an int >= 1"):
        random_motions(0)


def test_the_divergence_warning_names_a_generated_motion_by_its_name(monkeypatch):
    from dataclasses import replace

    from skcontact.simulation import MOTIONS

    def diverging(**spec):
        raise SimulationDiverged("simulation diverged for scenario (test)")

    motion = replace(MOTIONS["a2"], name="m007")
    monkeypatch.setattr(runs, "simulate_recording", diverging)
    with pytest.warns(UserWarning, match=r"plan position 0 \(m007, human\) diverged"):
        simulate_plan([{"motion": motion, "label": "human"}], n_jobs=1, progress=False,
                      skip_diverged=True)
