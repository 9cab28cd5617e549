"""Tests of skcontact.simulation: the MuJoCo Panda and its data collection."""

import json
import subprocess
import sys

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from skcontact.datasets import SIGNALS, Recording, contact_mask  # noqa: E402
from skcontact.simulation import (  # noqa: E402
    CATALOGUE,
    MOTIONS,
    PARAMETER_RANGES,
    Setup,
    catalogue,
    draw_setups,
    panda,
    plan_split,
    sample_object,
    simulate_recording,
    simulate_recordings,
)

LIMITS = panda.TORQUE_LIMITS


@pytest.fixture(scope="module")
def recs():
    """One short recording (one contact) of each class, same motion and setup."""
    return {
        label: simulate_recording("a4", "s1", label, random_state=3, n_passes=1)
        for label in ("human", "pvc", "aluminium")
    }


def _gravity(rec, true=False):
    """The controller's (or the true) gravity torque at the recorded positions."""
    factors = 1.0 if true else np.asarray(rec.meta["scenario"]["gravity_model"])
    model = mujoco.MjModel.from_xml_string(panda.scene_xml(gravcomp=factors, elastic=False))
    data = mujoco.MjData(model)
    out = np.empty((rec.n_samples, 7))
    for i, q in enumerate(rec.q):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        out[i] = data.qfrc_gravcomp
    return out


def test_recording_fields(recs):
    rec = recs["human"]
    assert isinstance(rec, Recording)
    assert (rec.source, rec.label, rec.motion, rec.setup) == ("simulation", "human", "a4", "s1")
    assert np.allclose(np.diff(rec.time), 0.005)
    for name in SIGNALS:
        value = getattr(rec, name)
        assert value.shape == (rec.n_samples, 7), name
        assert np.all(np.isfinite(value)), name
    assert np.all(np.diff(rec.sensor_time) >= 0)
    scenario = rec.meta["scenario"]
    assert scenario["object"]["label"] == "human" and scenario["seed"] == 3
    assert {"setup_params", "sensor", "placement", "leg_duration"} <= set(scenario)
    # the same predefined motion every time: the approach speed depends on the placement only
    assert scenario["leg_duration"] == MOTIONS["a4"].leg_duration


@pytest.mark.parametrize("label", ["human", "pvc", "aluminium"])
def test_contacts_and_limits(recs, label):
    rec = recs[label]
    contacts = rec.meta["contacts"]
    assert len(contacts) == 1
    assert 0.1 <= contacts[0]["duration"] <= 1.2
    assert rec.contact.any() and not rec.contact[:20].any()
    # the commanded joint torque plus the robot's gravity compensation stays within limits
    total = rec.tau_J_d + _gravity(rec)
    assert np.all(np.abs(total) <= LIMITS + 1e-6)
    assert np.all(np.isfinite(rec.meta["contact_force"]))


def test_class_differences(recs):
    """Harder objects: faster force rise at impact, bigger tracking-error jump."""

    def force_rate(rec):
        return np.max(np.diff(rec.meta["contact_force"])) * rec.meta["contact_force_rate"]

    def de_jump(rec):
        onset = int(np.flatnonzero(contact_mask(rec.time, rec.sensor_time))[0])
        return np.abs(np.diff(rec.de[onset - 2 : onset + 4], axis=0)).max()

    rates = {k: force_rate(r) for k, r in recs.items()}
    assert rates["aluminium"] > rates["pvc"] > rates["human"]
    assert de_jump(recs["aluminium"]) > de_jump(recs["human"])
    peaks = {k: r.meta["contacts"][0]["peak_force"] for k, r in recs.items()}
    assert peaks["aluminium"] > peaks["human"]


def test_elastic_joints_and_torque_sensor(recs):
    """Motor-side rotors on joint springs; tau_J is the spring torque, i.e. gravity at rest."""
    model = mujoco.MjModel.from_xml_string(panda.scene_xml())
    assert (model.nv, model.nu, model.ntendon) == (14, 7, 7)
    assert [model.actuator(i).trnid[0] for i in range(7)] == [
        model.joint(name).id for name in panda.ROTORS
    ]
    stiffness, rotor = np.array(panda.JOINT_STIFFNESS), np.array(panda.JOINT_ARMATURE)
    assert np.all((stiffness[:4] >= 1e4) & (stiffness[:4] <= 3e4))
    assert np.all(stiffness[4:] < stiffness[:4].min())
    # a rotor ringing on its spring against a stopped link: tens of Hz, big joints below
    # the 100 Hz Nyquist frequency of the 200 Hz stream
    freq = np.sqrt(stiffness / rotor) / (2 * np.pi)
    assert np.all((freq > 30) & (freq < 100))
    # at rest the torque sensors carry the links' weight (offsets of a few tenths of Nm)
    rec = recs["human"]
    rest = slice(40, 90)  # 0.2-0.45 s: before the first pass, after the start-up
    error = np.abs(rec.tau_J[rest] - _gravity(rec, true=True)[rest]).mean(axis=0)
    assert error.max() < 0.8
    assert np.abs(rec.tau_J[rest, 1]).mean() > 5  # the shoulder holds the arm


def test_impact_rings_in_the_torque_sensors(recs):
    """A hard impact excites the joints' oscillation, seen over several 5 ms samples."""

    def ringing(rec):
        onset = int(np.flatnonzero(contact_mask(rec.time, rec.sensor_time))[0])
        curvature = np.abs(np.diff(rec.tau_J[onset - 2 : onset + 10], 2, axis=0)).max(axis=1)
        return curvature, np.abs(np.diff(rec.tau_J[onset - 12 : onset - 2], 2, axis=0)).max()

    ring = {k: ringing(r) for k, r in recs.items()}
    alu, quiet = ring["aluminium"]
    assert (alu > 5 * quiet).sum() >= 3  # several samples, not a single spike
    assert alu.max() > 2 * ring["human"][0].max()


def test_deterministic_and_regenerable(recs):
    rec = recs["pvc"]
    again = simulate_recording(**rec.meta["call"])
    assert rec.equals(again)
    assert np.array_equal(rec.sensor_time, again.sensor_time)
    other = simulate_recording("a4", "s1", "pvc", random_state=4, n_passes=1)
    assert not np.array_equal(rec.tau_J, other.tau_J)


def test_raw_layout_round_trip(recs, tmp_path):
    """A simulated recording is stored in the published layout and read back unchanged."""
    from skcontact.datasets import read_recording, write_recording

    rec = recs["aluminium"]
    json.dumps(rec.meta)
    back = read_recording(write_recording(rec, tmp_path / "sim"))
    assert back.label == "aluminium" and back.motion == "a4"
    assert np.allclose(back.tau_J, rec.tau_J) and np.allclose(back.sensor_time, rec.sensor_time)


def test_parallel_equals_serial():
    kwargs = {"motions": ["c4"], "random_state": 7, "n_passes": 1, "progress": False}
    serial = simulate_recordings(1, n_jobs=1, **kwargs)
    parallel = simulate_recordings(1, n_jobs=2, **kwargs)
    assert [r.label for r in serial] == ["aluminium", "human", "pvc"]
    for a, b in zip(serial, parallel, strict=True):
        assert a.equals(b) and np.array_equal(a.sensor_time, b.sensor_time)


def test_custom_setup_and_draw():
    setup = draw_setups("b11", 1, random_state=0)[0]
    assert isinstance(setup, Setup) and setup.geom in MOTIONS["b11"].geoms
    rec = simulate_recording("b11", setup.to_dict(), "human", random_state=0, n_passes=1)
    assert rec.setup == "custom" and rec.meta["call"]["setup"] == setup.to_dict()
    assert len(rec.meta["contacts"]) == 1


def test_plan_split():
    train, test = plan_split("train", 0), plan_split("test", 0)
    assert len(train) == 85 and len(test) == 40
    for plan in (train, test):
        counts = np.unique([p["label"] for p in plan], return_counts=True)[1]
        assert counts.max() - counts.min() <= 1
        assert {p["motion"] for p in plan} == set(MOTIONS)
        assert len({p["random_state"] for p in plan}) == len(plan)
    for motion in MOTIONS:
        assert 4 <= len(catalogue(motion, "train")) <= 6
        train_setups = set(CATALOGUE["train"][motion])
        assert not train_setups & set(CATALOGUE["test"][motion])
    assert {p["setup"][0] for p in train} == {"s"} and {p["setup"][0] for p in test} == {"t"}
    assert plan_split("train", 0) == train


def test_contact_damping_refers_to_the_arm_s_effective_mass():
    """The damping ratio is taken for the arm's mass at the contact (data set version 3):
    the forearm is heavier than the hand, and the recorded placement says which mass."""
    from skcontact.simulation import arm_effective_mass, extent_function, objects, place

    masses = {}
    for motion, geom in (("a2", "link5_c0"), ("b11", "hand_c0")):
        setup = catalogue(motion)["s1"]
        assert setup.geom == geom
        where = place(MOTIONS[motion], setup, extent_function(sample_object("pvc", 0)))
        q = MOTIONS[motion].path(setup.phase + 0.01)
        masses[motion] = arm_effective_mass(q, geom, where.point, where.normal)
    assert 20 < masses["a2"] < 30 and 3 < masses["b11"] < 5
    # critical damping for that mass; MuJoCo's normalisation stays 1 / efc_diagA
    s, b = objects.contact_solref(1e6, 0.7, 1.0, mass=25.0)
    assert np.isclose(-s, 0.98e6) and np.isclose(-b, 0.98 * 2 * 0.7 * np.sqrt(25e6))
    assert objects.contact_solref(1e6, 0.7, 0.04) == objects.contact_solref(1e6, 0.7, 0.04, 25)
    with pytest.raises(ValueError, match="mass must be"):
        objects.contact_solref(1e6, 0.7, 1.0, mass=0.0)


def test_the_arm_does_not_bounce_off_the_profile_on_a_forearm_motion():
    """Data set version 2 bounced on every such pass (a 3-35 ms contact, > 50 ms clear)."""
    rec = simulate_recording("a2", "s1", "aluminium", random_state=1, n_passes=1)
    (contact,) = rec.meta["contacts"]
    assert contact["duration"] > 0.3
    placement = rec.meta["scenario"]["placement"]
    assert placement["arm_mass"] > 10 / placement["diag_a"]  # the arm, not the profile


def test_parameter_ranges():
    """Contact stiffness overlaps between neighbours; mounts follow the fixtures."""
    r = PARAMETER_RANGES
    assert r["pvc"]["stiffness"][1] > r["aluminium"]["stiffness"][0]
    assert r["human"]["bone_stiffness"][1] > r["pvc"]["stiffness"][0]
    # a clamped tube's stand overlaps the dummy's support; a bolted profile is stiffer
    assert r["human"]["mount_stiffness"][1] > r["pvc"]["mount_stiffness"][0]
    assert r["aluminium"]["mount_stiffness"][0] >= r["pvc"]["mount_stiffness"][1]
    # the dummy's mount is stiffer than its tissue: the tissue dominates what the arm feels
    assert r["human"]["mount_stiffness"][0] > r["human"]["stiffness"][0]
    p = sample_object("human", 0)
    assert p.shape == "capsule" and 0 < p.tissue_thickness < p.radius


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: simulate_recording("zz", "s1", "human"), "motion must be one of"),
        (lambda: simulate_recording("a2", "s1", "wood"), "label must be one of"),
        (lambda: simulate_recording("a2", "s9", "human"), "setup must be"),
        (lambda: simulate_recording("a2", "s1", "human", n_passes=0), "n_passes"),
        (lambda: simulate_recording("a2", "s1", "human", leg_duration=-1), "leg_duration"),
        (lambda: simulate_recordings(0), "n_per_class must be an int >= 1"),
        (lambda: simulate_recordings(1, motions=["a9"]), "motion must be one of"),
        (lambda: simulate_recordings(1, labels=["glass"]), "label must be one of"),
        (lambda: plan_split("validation"), "split must be one of"),
        (lambda: simulate_recording("a2", {"geom": "link5_c0"}, "human"), "fields of Setup"),
    ],
)
def test_bad_arguments(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_bad_random_state():
    with pytest.raises(TypeError, match="random_state"):
        simulate_recording("a2", "s1", "human", random_state="seed")


def test_import_error_without_mujoco(monkeypatch):
    for name in [m for m in sys.modules if m.startswith("skcontact.simulation")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(ImportError, match=r'pip install ".\[sim\]"'):
        import skcontact.simulation  # noqa: F401


def test_package_import_does_not_load_mujoco():
    code = "import sys, skcontact, skcontact.datasets; assert 'mujoco' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
