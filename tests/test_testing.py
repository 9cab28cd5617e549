"""skcontact.testing: a recording as a state publisher sends it, and written as a bag (with
the faults of a publisher's clock) that the reader reads back."""

import numpy as np
import pytest

from skcontact.datasets import (
    SIGNALS,
    STATE_LAYOUTS,
    Recording,
    ResampleReport,
    read_rosbag,
    rosbag_topics,
)
from skcontact.testing import DEFAULT_TIME_ORIGIN_NS, as_published, write_rosbag

TOPIC = {s.name: s.topic for s in STATE_LAYOUTS}


def run(n=400, rate=200.0):
    """2 s at 200 Hz, every signal its own ramp; pressed from 1.0 to 1.2 s."""
    t = np.arange(n) / rate
    ramps = {s: t[:, None] * (k + 1) + np.arange(7) for k, s in enumerate(SIGNALS)}
    return Recording(time=t, **ramps, sensor_time=np.arange(1.0, 1.2, 0.001), label="human",
                     motion="a1", setup="s1")


def test_as_published_sends_at_the_rate_with_bounded_jitter():
    source = run()
    sent = as_published(source, rate=1000.0, jitter_ms=0.2, random_state=3)
    ideal = np.arange(sent.n_samples) / 1000.0
    assert sent.n_samples == 1996  # 1.995 s at 1 kHz, both ends included
    assert sent.time[0] == source.time[0] and sent.time[-1] == source.time[-1]
    assert 0 < np.abs(sent.time - ideal).max() <= 0.2e-3 + 1e-12
    for s in SIGNALS:  # linear ramps: interpolation is exact up to rounding
        assert np.allclose(getattr(sent, s), getattr(source, s)[:1] + (
            getattr(source, s)[1] - getattr(source, s)[0]) / 0.005 * sent.time[:, None])
    assert np.array_equal(sent.sensor_time, source.sensor_time)
    assert (sent.label, sent.motion, sent.setup) == ("human", "a1", "s1")


def test_as_published_drops_the_span_and_repeats_with_its_seed():
    source = run()
    sent = as_published(source, drop=(0.5, 30.0), random_state=1)
    assert not np.any((sent.time > 0.5) & (sent.time < 0.53))
    assert np.diff(sent.time).max() > 0.029
    again = as_published(source, drop=(0.5, 30.0), random_state=1)
    other = as_published(source, drop=(0.5, 30.0), random_state=2)
    assert np.array_equal(sent.time, again.time) and not np.array_equal(sent.time, other.time)


@pytest.fixture(scope="module")
def rosbags():
    return pytest.importorskip("rosbags")


@pytest.mark.parametrize(("layout", "storage", "name"), [
    ("franka_ros", "sqlite3", "run.bag"), ("franka_ros2-flat", "sqlite3", "flat"),
    ("franka_ros2", "sqlite3", "nested"), ("franka_ros2", "mcap", "mcap"),
])
def test_a_written_bag_reads_back_as_the_recording(rosbags, tmp_path, layout, storage, name):
    source = run()
    bag = write_rosbag(source, tmp_path / name, layout=layout, storage=storage)
    assert rosbag_topics(bag)["/contact"] == "std_msgs/msg/Bool"
    back = read_rosbag(bag, state_topic=TOPIC[layout], contact_topic="/contact",
                       label="human")
    assert back.meta["layout"] == layout and back.meta["time_origin_ns"] == (
        DEFAULT_TIME_ORIGIN_NS)
    assert np.allclose(back.time, source.time, rtol=0, atol=1e-9)
    for s in SIGNALS:  # on its own 200 Hz grid nothing is interpolated
        assert np.allclose(getattr(back, s), getattr(source, s), rtol=0, atol=1e-9), s
    assert np.allclose(back.sensor_time, source.sensor_time, rtol=0, atol=1e-9)
    assert np.array_equal(back.contact, source.contact)


def test_the_clock_faults_are_what_the_reader_reports(rosbags, tmp_path):
    source = run()
    late = write_rosbag(source, tmp_path / "late", latency_ms=2.5, contact_topic=None)
    report = ResampleReport.of(read_rosbag(late, state_topic=TOPIC["franka_ros2"],
                                           label="human"))
    assert report.clock_offset_ms == 2.5 and report.n_bag_time == 0
    unset = write_rosbag(source, tmp_path / "unset", zero_stamps=True, latency_ms=1.0,
                         time_origin_ns=10**18)
    back = read_rosbag(unset, state_topic=TOPIC["franka_ros2"], contact_topic="/contact",
                       label="human")
    report = ResampleReport.of(back)
    assert report.n_bag_time == source.n_samples and report.clock_offset_ms == 0.0
    assert back.meta["time_origin_ns"] == 10**18 + 1_000_000  # bag time only
    assert np.allclose(back.sensor_time, source.sensor_time, rtol=0, atol=1e-9)


def test_the_time_origin_of_a_read_recording_is_kept(rosbags, tmp_path):
    source = run()
    first = read_rosbag(write_rosbag(source, tmp_path / "a", time_origin_ns=123 * 10**9),
                        state_topic=TOPIC["franka_ros2"], label="human")
    second = read_rosbag(write_rosbag(first, tmp_path / "b"),
                         state_topic=TOPIC["franka_ros2"], label="human")
    assert second.meta["time_origin_ns"] == 123 * 10**9


@pytest.mark.parametrize(("kwargs", "name", "match"), [
    ({"storage": "zip"}, "run", "storage must be one of"),
    ({"layout": "ur5"}, "run", "layout must be one of"),
    ({"layout": "franka_ros"}, "run", "must be a .bag file"),
    ({"latency_ms": -1.0}, "run", "latency_ms must be a number >= 0"),
    ({"latency_ms": True}, "run", "latency_ms must be a number >= 0"),
    ({}, "exists", "exists already"),
])
def test_bad_arguments_are_refused(rosbags, tmp_path, kwargs, name, match):
    (tmp_path / "exists").mkdir()
    with pytest.raises(ValueError, match=match):
        write_rosbag(run(), tmp_path / name, **kwargs)
    assert not (tmp_path / "run").exists()
