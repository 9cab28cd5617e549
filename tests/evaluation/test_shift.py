"""Tests of the shift protocols (skcontact.evaluation.shift) and the simulator's robot B."""

import numpy as np
import pandas as pd
import pytest
from sklearn.dummy import DummyClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.model_selection import cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler

from skcontact.datasets import load_panda_contacts
from skcontact.evaluation import LeaveOneMotionOut, channel_shift, motion_holdout


def _onset_means(X):
    return np.asarray(X)[:, :, 40:60].mean(axis=2)


def _small_model():
    return make_pipeline(FunctionTransformer(_onset_means), StandardScaler(),
                         LogisticRegression(max_iter=500))


# -- LeaveOneMotionOut ----------------------------------------------------------------------
def test_leave_one_motion_out_folds_partition_by_motion():
    train = load_panda_contacts("train")
    motions = train.meta["motion"].to_numpy()
    cv = LeaveOneMotionOut(motions)
    assert cv.get_n_splits() == 5
    seen = []
    for fit_idx, test_idx in cv.split(train.X):
        assert len({*motions[test_idx]}) == 1
        assert motions[test_idx][0] not in set(motions[fit_idx])
        assert not set(train.groups[fit_idx]) & set(train.groups[test_idx])
        seen.extend(test_idx.tolist())
    assert sorted(seen) == list(range(len(train)))


def test_leave_one_motion_out_in_cross_val_score():
    train = load_panda_contacts("train")
    cv = LeaveOneMotionOut(train.meta["motion"])
    scores = cross_val_score(DummyClassifier(strategy="most_frequent"), train.X.reshape(
        len(train), -1), train.y, cv=cv, groups=train.groups)
    assert scores.shape == (5,)
    for (_, test_idx), score in zip(cv.split(train.X), scores, strict=True):
        counts = pd.Series(train.y[test_idx]).value_counts()
        assert score <= counts.max() / counts.sum() + 1e-12


def test_leave_one_motion_out_errors():
    with pytest.raises(ValueError, match="at least two distinct motions"):
        LeaveOneMotionOut(["a2", "a2"]).get_n_splits()
    with pytest.raises(ValueError, match="X has 3 contacts but motions has 2"):
        list(LeaveOneMotionOut(["a2", "c4"]).split(np.zeros(3)))


# -- motion_holdout -------------------------------------------------------------------------
def test_motion_holdout_predicts_each_motion_by_the_model_without_it():
    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    result = motion_holdout(_small_model(), train, test)
    motions = test.meta["motion"].to_numpy()
    table = result.per_motion.set_index("motion")
    for motion, clf in result.estimators.items():
        held = motions == motion
        assert np.array_equal(result.unseen_pred[held], clf.predict(test.X[held]))
        assert table.loc[motion, "train_contacts"] == int(
            (train.meta["motion"] != motion).sum())
        assert table.loc[motion, "n_unseen"] == held.sum()
        expected = np.mean(clf.predict(test.X[~held]) == test.y[~held])
        assert table.loc[motion, "seen_accuracy"] == pytest.approx(expected)
    pooled = result.unseen_accuracy(test.y, test.groups)
    assert pooled.estimate == pytest.approx(np.mean(result.unseen_pred == test.y))
    assert pooled.ci_low <= pooled.estimate <= pooled.ci_high


def test_motion_holdout_in_parallel_gives_the_same_fits():
    from skcontact.classifiers.feature_based import SummaryFeatures

    # worker processes unpickle the model: package parts only (not this test module's)
    model = make_pipeline(SummaryFeatures(), StandardScaler(), LogisticRegression(max_iter=500))
    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    one = motion_holdout(model, train, test)
    two = motion_holdout(model, train, test, n_jobs=2)
    assert np.array_equal(one.unseen_pred, two.unseen_pred)
    pd.testing.assert_frame_equal(one.per_motion, two.per_motion)
    assert list(two.estimators) == list(one.estimators)


def test_motion_holdout_refuses_a_test_motion_missing_from_train():
    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    without = train.subset(np.flatnonzero(train.meta["motion"].to_numpy() != "a4"))
    with pytest.raises(ValueError, match=r"test holds motions that train lacks: \['a4'\]"):
        motion_holdout(_small_model(), without, test)


# -- channel_shift --------------------------------------------------------------------------
def test_channel_shift_values():
    rng = np.random.default_rng(0)
    a = rng.normal(2.0, 0.5, (300, 3, 20))
    b = a.copy()
    b[:, 0] += 0.25                      # half a standard deviation
    b[:, 1] = 2.0 + (b[:, 1] - 2.0) * 3  # three times the spread
    table = channel_shift(a, b, ["x", "y", "z"])
    assert table.channel.tolist() == ["x", "y", "z"]
    assert table.mean_shift[0] == pytest.approx(0.25 / a[:, 0].std(), rel=1e-9)
    assert table.std_ratio[0] == pytest.approx(1.0, rel=1e-9)
    assert table.std_ratio[1] == pytest.approx(3.0, rel=1e-9)
    assert table.mean_shift[2] == 0 and table.std_ratio[2] == 1
    assert channel_shift(a[:, :, 0], b[:, :, 0]).channel.tolist()[0] == "channel 0"


def test_channel_shift_errors():
    a = np.zeros((4, 2, 5)) + np.arange(5)
    with pytest.raises(ValueError, match="reference has 2 channels but other has 3"):
        channel_shift(a, np.zeros((4, 3, 5)))
    with pytest.raises(ValueError, match="channel_names has 1 names for 2 channels"):
        channel_shift(a, a, ["x"])
    with pytest.raises(ValueError, match="other holds NaN"):
        channel_shift(a, np.full((4, 2, 5), np.nan))
    with pytest.raises(ValueError, match="reference must be an array of shape"):
        channel_shift(np.zeros(3), a)


# -- robot parameters (no MuJoCo needed) ----------------------------------------------------
def test_robot_params_validation_and_round_trip():
    from skcontact.simulation.robot import ROBOT_B, RobotParams, check_robot

    assert RobotParams().is_nominal and not ROBOT_B.is_nominal
    assert RobotParams.from_dict(ROBOT_B.to_dict()) == ROBOT_B
    assert check_robot(None) == RobotParams() and check_robot(ROBOT_B) is ROBOT_B
    with pytest.raises(ValueError, match="stiffness_gain must be a finite number > 0"):
        RobotParams(stiffness_gain=0.0)
    with pytest.raises(ValueError, match="payload must be a finite number >= 0"):
        RobotParams(payload=-1.0)
    with pytest.raises(ValueError, match="tau_bias must be 7 finite numbers"):
        RobotParams(tau_bias=(0.1, 0.2))
    with pytest.raises(ValueError, match=r"must be among .*got \['mass'\]"):
        RobotParams.from_dict({"mass": 1.0})
    with pytest.raises(TypeError, match="robot must be a RobotParams"):
        check_robot(3)


def test_record_ticks():
    from skcontact.simulation.robot import MAX_JITTER_MS, RobotParams, record_ticks

    nominal = record_ticks(1003, 5, RobotParams(), 0)
    assert np.array_equal(nominal, np.arange(0, 1003, 5))
    ticks = record_ticks(1003, 5, RobotParams(sample_jitter=0.002), 1)
    assert ticks.shape == nominal.shape and np.all(np.diff(ticks) > 0)
    assert 0 < np.abs(ticks - nominal).max() <= MAX_JITTER_MS
    assert ticks.min() >= 0 and ticks.max() < 1003
    assert np.array_equal(ticks, record_ticks(1003, 5, RobotParams(sample_jitter=0.002), 1))


# -- the simulator with robot parameters ----------------------------------------------------
def test_nominal_robot_changes_nothing():
    pytest.importorskip("mujoco")
    from skcontact.simulation import RobotParams, panda, simulate_recording

    assert panda.scene_xml() == panda.scene_xml(friction=panda.JOINT_FRICTION,
                                                damping=panda.JOINT_DAMPING, payload=0.0)
    plain = simulate_recording("c4", "t1", "pvc", random_state=2, n_passes=1)
    explicit = simulate_recording("c4", "t1", "pvc", random_state=2, n_passes=1,
                                  robot=RobotParams())
    assert plain.equals(explicit) and np.array_equal(plain.sensor_time, explicit.sensor_time)
    assert "robot" not in plain.meta["scenario"] and "robot" not in plain.meta["call"]


def test_robot_b_recording():
    pytest.importorskip("mujoco")
    from skcontact.simulation import ROBOT_B, simulate_recording

    nominal = simulate_recording("c4", "t1", "human", random_state=2, n_passes=1)
    rec = simulate_recording("c4", "t1", "human", random_state=2, n_passes=1, robot=ROBOT_B)
    assert rec.meta["scenario"]["robot"] == ROBOT_B.to_dict()
    assert rec.meta["scenario"]["object"] == nominal.meta["scenario"]["object"]
    steps = rec.tau_J / ROBOT_B.tau_quantum
    assert np.allclose(steps, np.round(steps), atol=1e-6)
    assert not np.allclose(rec.tau_J, nominal.tau_J, atol=0.05)
    # the unmodelled payload and softer gains: the tracking error grows in free motion
    free = slice(0, 60)
    assert np.abs((rec.q_d - rec.q)[free]).mean() > np.abs((nominal.q_d - nominal.q)[free]).mean()
    again = simulate_recording(**rec.meta["call"])
    assert rec.equals(again)


def test_plan_generated_is_disjoint_and_nested():
    pytest.importorskip("mujoco")
    from skcontact.simulation import ROBOT_B, Setup, catalogued_setups, plan_generated

    plan = plan_generated(20, random_state=5)
    assert len(plan) == 20 and plan[:15] == plan_generated(15, random_state=5)
    assert [p["motion"] for p in plan[:15:3]] == ["a2", "a4", "b11", "c3", "c4"]
    assert [p["label"] for p in plan[:3]] == ["aluminium", "human", "pvc"]
    setups = {Setup(**p["setup"]) for p in plan}
    assert not setups & catalogued_setups()
    other = plan_generated(15, random_state=5, robot=ROBOT_B, exclude=setups)
    assert not {Setup(**p["setup"]) for p in other} & setups
    assert all(p["robot"] == ROBOT_B.to_dict() for p in other)
    with pytest.raises(ValueError, match="n_recordings must be an int >= 1"):
        plan_generated(0)
