"""ROS bags: a simulated run published at 1 kHz with jitter and a drop, written by rosbags'
own writers (ROS 1, ROS 2 sqlite3 and MCAP; FrankaState and both FrankaRobotState forms),
read back onto the 200 Hz grid; the bad bags' one-line errors; the replay command."""

import sqlite3

import numpy as np
import pytest

from skcontact.datasets import (
    SAMPLING_RATE,
    SIGNALS,
    STATE_LAYOUTS,
    Recording,
    ResampleReport,
    RosbagError,
    RosbagNotFoundError,
    extract_contacts,
    read_labels,
    read_rosbag,
    rosbag_topics,
)
from skcontact.testing import as_published, write_rosbag

pytest.importorskip("rosbags")
simulation = pytest.importorskip("skcontact.simulation")

#: Publishing: 1 kHz, header stamps jittered uniformly by up to this much (ms), received
#: (bag time) this long after the stamp (ms).
PUBLISH_RATE, JITTER_MS, LATENCY_MS = 1000.0, 0.1, 0.35
#: The drop: no message from GAP_START for GAP_MS (s / ms), between the two contacts; the
#: messages on either side lie 13 ms apart, the grid samples 2.755 and 2.760 s between them.
GAP_START, GAP_MS = 2.7515, 12.0
#: A drop inside the second contact's segment (onset 4.12 s): samples 4.055 and 4.060 s.
CONTACT_GAP = (4.0515, 12.0)
#: Resampling tolerance, as a fraction of each channel's largest second difference on the
#: 200 Hz grid: linear interpolation between 1 kHz messages that straddle a grid sample
#: cuts that corner by at most (jitter / 5 ms) of it (2 %); measured up to 1.8 % (3 seeds).
TOLERANCE = 0.02
STATE_TOPIC = {s.name: s.topic for s in STATE_LAYOUTS}


@pytest.fixture(scope="module")
def source():
    """A simulated 200 Hz run (5.8 s, 2 contacts, onsets at samples 298 and 824)."""
    return simulation.simulate_recording("a4", "s1", "human", random_state=3, n_passes=2)


def publish(rec: Recording, *, drop=(GAP_START, GAP_MS), seed=0) -> Recording:
    """``rec`` published at 1 kHz with jitter, the messages within ``drop`` lost."""
    return as_published(rec, rate=PUBLISH_RATE, jitter_ms=JITTER_MS, drop=drop,
                        random_state=seed)


@pytest.fixture(scope="module")
def published(source):
    return publish(source)


def remove_definitions(bag):
    """A rosbag2 sqlite3 bag as ROS 2 before Iron records it: no message definitions (the
    writer of rosbags always stores them; its reader then finds none)."""
    with sqlite3.connect(next(bag.glob("*.db3"))) as db:
        db.execute("DELETE FROM message_definitions")
    return bag


def assert_same_run(back, source, *, gap=True):
    """Same grid, signals within TOLERANCE (NaN only in the gap), contacts and onsets."""
    assert back.n_samples == source.n_samples
    assert np.allclose(back.time, source.time, rtol=0, atol=1e-9)
    inside = (source.time > GAP_START) & (source.time < GAP_START + GAP_MS / 1000)
    for name in SIGNALS:
        got, want = getattr(back, name), getattr(source, name)
        assert np.isnan(got).all(axis=1).tolist() == (inside if gap else 0 * inside).tolist()
        scale = np.abs(np.diff(want, 2, axis=0)).max(axis=0)
        error = np.abs(got - want)[~np.isnan(got).any(axis=1)]
        assert (error <= TOLERANCE * scale + 1e-12).all(), (name, (error / scale).max())
    assert np.allclose(back.sensor_time, source.sensor_time, rtol=0, atol=2e-9)
    mine, theirs = extract_contacts([back]), extract_contacts([source])
    assert mine.meta.onset_index.tolist() == theirs.meta.onset_index.tolist() == [298, 824]
    assert mine.y.tolist() == theirs.y.tolist() == ["human", "human"]
    assert np.allclose(mine.X, theirs.X, rtol=0, atol=TOLERANCE * np.abs(theirs.X).max())
    assert len(mine.dropped) == len(theirs.dropped) == 0


BAGS = {  # name: (layout, storage, file name, without definitions, zero header stamps)
    "ros1-FrankaState": ("franka_ros", "sqlite3", "run.bag", False, False),
    "ros1-zero-stamps": ("franka_ros", "sqlite3", "run.bag", False, True),
    "ros2-sqlite3-flat": ("franka_ros2-flat", "sqlite3", "run", False, False),
    "ros2-mcap-nested": ("franka_ros2", "mcap", "run", False, False),
    "ros2-sqlite3-nested-no-definitions": ("franka_ros2", "sqlite3", "run", True, False),
    "ros2-sqlite3-flat-no-definitions": ("franka_ros2-flat", "sqlite3", "run", True, False),
}


@pytest.mark.parametrize("name", list(BAGS))
def test_a_bag_reads_back_as_the_run_it_was_published_from(source, published, tmp_path, name):
    layout, storage, file_name, bare, zero = BAGS[name]
    bag = write_rosbag(published, tmp_path / file_name, layout=layout, storage=storage,
                       latency_ms=LATENCY_MS, zero_stamps=zero)
    if bare:
        from rosbags.highlevel import AnyReader, AnyReaderError

        remove_definitions(bag)
        with pytest.raises(AnyReaderError, match="no type definitions"):
            AnyReader([bag]).open()  # rosbags alone cannot read it: the shipped ones must
    back = read_rosbag(bag, state_topic=STATE_TOPIC[layout], contact_topic="/contact",
                       label="human")
    assert_same_run(back, source)
    assert back.meta["layout"] == layout and back.label == "human"
    report = ResampleReport.of(back)
    assert report.n_messages == published.n_samples
    assert report.n_samples == source.n_samples and report.sampling_rate == SAMPLING_RATE
    assert 990 < report.median_rate < 1010 and report.jitter_ms < 0.2
    assert len(report.gaps) == 1  # the drop: flagged, not interpolated across
    start, end = report.gaps[0]
    assert start < GAP_START < GAP_START + GAP_MS / 1000 < end < start + 0.016
    assert report.n_flagged == 2 and "1 gap > 10 ms flagged (2 samples NaN)" in report.summary()
    assert report.n_bag_time == (published.n_samples if zero else 0)
    assert report.clock_offset_ms == (0.0 if zero else pytest.approx(LATENCY_MS))


def test_a_gap_inside_a_contact_drops_it_with_its_reason(source, tmp_path):
    bag = write_rosbag(publish(source, drop=CONTACT_GAP), tmp_path / "run", layout="franka_ros2")
    back = read_rosbag(bag, state_topic=STATE_TOPIC["franka_ros2"], contact_topic="/contact",
                       label="human")
    contacts = extract_contacts([back])
    assert contacts.meta.onset_index.tolist() == [298]
    assert len(contacts.dropped) == 1
    assert contacts.dropped.reason[0].startswith("segment holds non-finite values (NaN/inf) at 2 ")


def test_a_labels_csv_instead_of_a_contact_topic(source, published, tmp_path):
    bag = write_rosbag(published, tmp_path / "run.bag", layout="franka_ros", contact_topic=None)
    theirs = extract_contacts([source])
    starts, ends = theirs.meta.start.to_numpy(), theirs.meta.end.to_numpy()
    csv = tmp_path / "labels.csv"
    csv.write_text("onset,end,label\n" + "".join(f"{float(a)!r},{float(b)!r},human\n"
                                                 for a, b in zip(starts, ends, strict=True)))
    back = read_rosbag(bag, state_topic=STATE_TOPIC["franka_ros"], labels=csv)
    assert back.label == "human" and back.meta["labels"] == str(csv)
    mine = extract_contacts([back])
    assert mine.meta.onset_index.tolist() == theirs.meta.onset_index.tolist()
    assert np.allclose(mine.meta.duration, theirs.meta.duration, atol=1e-3)
    # onsets only: one row per contact, the same onsets
    csv.write_text("onset\n" + "".join(f"{float(a)!r}\n" for a in starts))
    onsets_only = read_rosbag(bag, state_topic=STATE_TOPIC["franka_ros"], labels=csv,
                              label="human")
    assert extract_contacts([onsets_only]).meta.onset_index.tolist() == [298, 824]
    with pytest.raises(ValueError, match="label is required"):
        read_rosbag(bag, state_topic=STATE_TOPIC["franka_ros"], labels=csv)
    assert read_labels(csv)[1] is None


def test_a_bag_with_reordered_and_repeated_messages_reads_back(source, tmp_path):
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Writer

    # a copy of a bag in which message 50 is sent twice and messages 10 and 11 arrive
    # swapped: the repeat is left out, the pair sorted back, and both are reported
    good = write_rosbag(publish(source, drop=None), tmp_path / "good", layout="franka_ros2",
                        contact_topic=None)
    with AnyReader([good]) as reader, Writer(tmp_path / "odd", version=9) as writer:
        (connection,) = reader.connections
        copy = writer.add_connection(connection.topic, connection.msgtype,
                                     msgdef=connection.msgdef.data, rihs01=connection.digest)
        messages = [(timestamp, raw) for _, timestamp, raw in reader.messages()]
        (t10, raw10), (t11, raw11) = messages[10], messages[11]
        messages[10], messages[11] = (t10, raw11), (t11, raw10)
        messages.insert(51, (messages[50][0] + 1, messages[50][1]))
        for timestamp, raw in messages:
            writer.write(copy, timestamp, raw)
    back = read_rosbag(tmp_path / "odd", state_topic=STATE_TOPIC["franka_ros2"], label="human")
    report = ResampleReport.of(back)
    assert (report.n_messages, report.n_repeated, report.n_reordered, report.gaps) == (
        len(messages), 1, 1, ())
    assert "1 repeated stamps left out; 1 out-of-order messages sorted in" in report.summary()
    scale = np.abs(np.diff(source.q, 2, axis=0)).max(axis=0)
    assert (np.abs(back.q - source.q) <= TOLERANCE * scale + 1e-12).all()


# -- bad bags: one line naming the input ---------------------------------------------------
def joint_state_bag(path):
    rec = publish(simulation_free_run(), drop=None)
    return write_rosbag(rec, path, layout="joint_state", contact_topic=None)


def simulation_free_run(n=200, rate=200.0):
    t = np.arange(n) / rate
    z = np.zeros((n, 7))
    return Recording(time=t, tau_J=z, tau_J_d=z, q=z + t[:, None], q_d=z, dq=z, dq_d=z,
                     tau_ext=z, sensor_time=np.empty(0), label="pvc")


def custom_type_bag(path):
    """A bag of a type nobody ships, without its definition."""
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.LATEST)
    store.register(get_types_from_msg("float64[7] torque\n", "my_msgs/msg/ArmState"))
    with Writer(path, version=9) as writer:
        topic = writer.add_connection("/arm", "my_msgs/msg/ArmState", typestore=store)
        message = store.types["my_msgs/msg/ArmState"](torque=np.zeros(7))
        writer.write(topic, 1, store.serialize_cdr(message, topic.msgtype))
    return remove_definitions(path)


def bad_inputs(tmp_path, published):
    """name -> (path, read_rosbag keyword arguments, expected message part)."""
    good = write_rosbag(published, tmp_path / "good.bag", layout="franka_ros")
    truncated = tmp_path / "truncated.bag"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    for name, data in {"some.bag": b"\x89PNG\r\n\x1a\n" + bytes(range(256)),
                       "empty.bag": b"", "notes.csv": b"onset\n1.0\n"}.items():
        (tmp_path / name).write_bytes(data)
    (tmp_path / "folder").mkdir()
    slow = simulation_free_run(90, 30.0)  # 3 s at 30 Hz, franka_ros's default publish_rate
    ros2 = write_rosbag(published, tmp_path / "ros2", layout="franka_ros2")
    db3 = next(ros2.glob("*.db3"))
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "metadata.yaml").write_bytes((ros2 / "metadata.yaml").read_bytes())
    (cut / db3.name).write_bytes(db3.read_bytes()[:5000])
    state = STATE_TOPIC["franka_ros"]
    return {
        "missing": (tmp_path / "nope.bag", {}, "no such file or folder"),
        "png": (tmp_path / "some.bag", {}, "not a readable ROS bag"),
        "empty": (tmp_path / "empty.bag", {}, "not a readable ROS bag"),
        "truncated": (truncated, {}, "ROS bag"),
        "not-a-bag": (tmp_path / "notes.csv", {}, "not a ROS bag"),
        "folder": (tmp_path / "folder", {}, "not a ROS 2 bag"),
        "cut-db3": (cut, {"state_topic": STATE_TOPIC["franka_ros2"]}, "ROS bag"),
        "no-topic": (good, {"state_topic": "/state"},
                     f"no topic '/state' (state_topic); the bag has: /contact "
                     f"(std_msgs/msg/Bool), {state} (franka_msgs/msg/FrankaState)"),
        "no-contact-topic": (good, {"contact_topic": "/sensor"}, "no topic '/sensor'"),
        "contact-type": (good, {"contact_topic": state},
                         "carries franka_msgs/msg/FrankaState; expected std_msgs/msg/Bool"),
        "state-type": (good, {"state_topic": "/contact"},
                       "carries std_msgs/msg/Bool, not a robot state"),
        "joint-state": (joint_state_bag(tmp_path / "js"), {"state_topic": "/joint_states"},
                        "lacks the fields of q_d, dq_d"),
        "unknown-definitions": (custom_type_bag(tmp_path / "custom"), {"state_topic": "/arm"},
                                "unknown definitions: the bag carries no definition of "
                                "my_msgs/msg/ArmState and skcontact ships none"),
        "30-hz": (write_rosbag(slow, tmp_path / "slow.bag", layout="franka_ros"), {},
                  "is published at 30 Hz"),
        "labels-missing": (good, {"labels": tmp_path / "labels.csv"}, "no such labels file"),
    }


@pytest.fixture(scope="module")
def bad(tmp_path_factory, published):
    return bad_inputs(tmp_path_factory.mktemp("bad"), published)


BAD = ["missing", "png", "empty", "truncated", "not-a-bag", "folder", "cut-db3", "no-topic",
       "no-contact-topic", "contact-type", "state-type", "joint-state", "unknown-definitions",
       "30-hz", "labels-missing"]


@pytest.mark.parametrize("name", BAD)
def test_each_bad_bag_gives_its_one_line_error(bad, name):
    path, kwargs, expected = bad[name]
    kwargs = {"state_topic": STATE_TOPIC["franka_ros"], "label": "human", **kwargs}
    with pytest.raises(RosbagError) as info:
        read_rosbag(path, **kwargs)
    message = str(info.value)
    assert "\n" not in message and expected in message, message
    assert message.startswith(str(info.value.path))
    if name in ("missing", "labels-missing"):
        assert isinstance(info.value, (RosbagNotFoundError, FileNotFoundError))


def test_parameters_are_checked(bad):
    path = bad["no-topic"][0]
    for kwargs, match in (({"sampling_rate": 0}, "sampling_rate must be"),
                          ({"max_gap_ms": -1}, "max_gap_ms must be"),
                          ({"labels": "x.csv", "contact_topic": "/contact"}, "not both")):
        with pytest.raises(ValueError, match=match):
            read_rosbag(path, state_topic="/x", label="human", **kwargs)
    assert rosbag_topics(path) == {"/contact": "std_msgs/msg/Bool",
                                   STATE_TOPIC["franka_ros"]: "franka_msgs/msg/FrankaState"}


# -- the replay command ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    """A tiny fitted 200 Hz ContactClassifier, saved as .skc."""
    import skcontact
    from skcontact import ContactClassifier, ContactWindows, MajorityVote
    from tiny_models import tiny_gru

    rng = np.random.default_rng(0)
    X = rng.normal(size=(12, 21, 100)).astype(np.float32)
    clf = ContactClassifier(windows=ContactWindows(step=10), vote=MajorityVote(n_predictions=3),
                            estimator=tiny_gru(module__hidden_size=4, max_epochs=1),
                            random_state=0).fit(X, np.tile(["human", "pvc", "aluminium"], 4))
    return skcontact.save(clf, tmp_path_factory.mktemp("model") / "model.skc")


def test_replaying_a_bag_prints_the_decisions_of_predict(source, model_file, tmp_path, capsys):
    import pandas as pd

    import skcontact
    from skcontact.cli import main

    # a gap inside the second contact's segment: its decision is flagged
    bag = write_rosbag(publish(source, drop=CONTACT_GAP), tmp_path / "run.bag", layout="franka_ros")
    out = tmp_path / "decisions.csv"
    code = main(["replay", str(bag), "--model", str(model_file), "--state-topic",
                 STATE_TOPIC["franka_ros"], "--contact-topic", "/contact", "--label", "human",
                 "--backend", "torch", "--out", str(out), "--no-progress"])
    printed = capsys.readouterr().out
    assert code == 0, printed
    lines = [line for line in printed.splitlines() if line.startswith("t=")]
    back = read_rosbag(bag, state_topic=STATE_TOPIC["franka_ros"], contact_topic="/contact",
                       label="human")
    model = skcontact.load(model_file)
    first = extract_contacts([back])  # the second contact holds the gap: dropped
    assert first.meta.onset_index.tolist() == [298]
    expected = model.predict(first.X)
    assert len(lines) == 2
    assert f"onset {back.time[298]:9.3f} s" in lines[0]
    assert f"decided {expected[0]:<10}" in lines[0] and "flags" not in lines[0]
    assert f"onset {back.time[824]:9.3f} s" in lines[1] and "flags nan" in lines[1]
    assert "1 gap > 10 ms flagged (2 samples NaN)" in printed and "accuracy" in printed
    table = pd.read_csv(out, keep_default_na=False)
    assert table.label.tolist()[:1] == expected.tolist()
    assert table.onset_time_s.round(3).tolist() == [round(back.time[298], 3),
                                                    round(back.time[824], 3)]
    assert table["flags"].tolist() == ["", "nan"]
    assert (table.onset_ros_time_ns == back.meta["time_origin_ns"]
            + np.rint(table.onset_time_s * 1e9)).all()
    # the whole recording, no gap: every decision equals predict on its extracted contact
    clean = write_rosbag(publish(source, drop=None), tmp_path / "clean", layout="franka_ros2",
                         storage="mcap")
    assert main(["replay", str(clean), "--model", str(model_file), "--state-topic",
                 STATE_TOPIC["franka_ros2"], "--contact-topic", "/contact", "--label", "human",
                 "--backend", "torch", "--quiet", "--out", str(out)]) == 0
    both = extract_contacts([read_rosbag(clean, state_topic=STATE_TOPIC["franka_ros2"],
                                         contact_topic="/contact", label="human")])
    assert pd.read_csv(out).label.tolist() == model.predict(both.X).tolist()


@pytest.mark.parametrize("case", ["missing", "no-state-topic", "no-topic", "joint-state",
                                  "no-label", "out-folder"])
def test_replay_errors_are_one_line_and_write_nothing(bad, model_file, tmp_path, capsys, case):
    from skcontact.cli import main

    good = bad["no-topic"][0]
    state = ["--state-topic", STATE_TOPIC["franka_ros"]]
    argv = {
        "missing": [str(bad["missing"][0]), *state],
        "no-state-topic": [str(good)],
        "no-topic": [str(good), "--state-topic", "/state"],
        "joint-state": [str(bad["joint-state"][0]), "--state-topic", "/joint_states"],
        "no-label": [str(good), *state],
        "out-folder": [str(good), *state, "--label", "human"],
    }[case]
    out = tmp_path / ("missing-folder/d.csv" if case == "out-folder" else "d.csv")
    status = main(["replay", *argv, "--model", str(model_file), "--out", str(out),
                   "--no-progress", *(["--label", "human"] if case != "no-label" else [])])
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert status == 2 and len(lines) == 1, captured.err
    assert lines[0].startswith("skcontact replay: error: ") and "Traceback" not in captured.err
    assert not out.exists()
    if case == "no-state-topic":
        assert "--state-topic is required" in lines[0]
        assert "/contact (std_msgs/msg/Bool)" in lines[0]
