"""Resampling onto the uniform grid (skcontact.datasets.resample): linear interpolation, NaN
across gaps, the bag-time fallback for unset stamps, and the report of what was done."""

import numpy as np
import pytest

from skcontact.datasets import (
    MAX_GAP_MS,
    SIGNALS,
    ResampleReport,
    RosbagError,
    resample_to_grid,
)
from skcontact.datasets.resample import check_resampling, resample_messages

NS = 1_000_000_000


def test_the_grid_interpolates_and_leaves_gaps_nan():
    grid, values, gaps = resample_to_grid([0.0, 0.004, 0.010, 0.030, 0.031],
                                          [[0.0], [4.0], [10.0], [30.0], [31.0]])
    assert np.allclose(grid, np.arange(7) * 0.005)
    assert np.isnan(values[3:6, 0]).all() and gaps.tolist() == [2]
    assert np.allclose(values[[0, 1, 2, 6], 0], [0.0, 5.0, 10.0, 30.0])
    # a gap just within max_gap_ms is interpolated across
    _, values, gaps = resample_to_grid([0.0, 0.010, 0.020], [[0.0], [10.0], [20.0]],
                                       max_gap_ms=10.0)
    assert gaps.size == 0 and np.all(np.isfinite(values))


@pytest.mark.parametrize(("time", "values", "match"), [
    ([0.0], [[1.0]], "at least 2 samples"),
    ([0.0, 0.01], [[1.0]], "same n"),
    ([0.0, 0.01, 0.01], [[1.0], [2.0], [3.0]], "strictly increasing"),
])
def test_bad_samples_are_refused(time, values, match):
    with pytest.raises(ValueError, match=match):
        resample_to_grid(time, values)


@pytest.mark.parametrize(("rate", "gap", "name"), [(0, 10.0, "sampling_rate"),
                                                   (200, float("inf"), "max_gap_ms"),
                                                   (True, 10.0, "sampling_rate"),
                                                   (200, "10", "max_gap_ms")])
def test_the_parameters_are_checked(rate, gap, name):
    with pytest.raises(ValueError, match=f"{name} must be a number > 0"):
        check_resampling(rate, gap)


def messages(n, step_ns=1_000_000):
    stamps = 5 * NS + np.arange(n, dtype=np.int64) * step_ns
    rows = np.arange(n, dtype=float)[:, None] * np.ones(7)
    return stamps, {s: rows + k for k, s in enumerate(SIGNALS)}


def test_messages_with_unset_stamps_are_placed_at_their_bag_time():
    stamps, signals = messages(40)
    bag_time = stamps + 300_000  # received 0.3 ms after the stamp
    unset = stamps.copy()
    unset[[4, 5, 6]] = 0  # the grid sample at 5 ms is message 5
    time, columns, report, origin, offset = resample_messages(
        "run.bag", "/state", unset, bag_time, signals)
    assert origin == stamps[0] and offset == 300_000 and report.n_bag_time == 3
    assert np.allclose(columns["tau_J"][:, 0], time * 1000.0)  # where the messages are
    assert report.clock_offset_ms == 0.3 and report.n_messages == 40
    assert report.n_samples == time.size == 8 and report.gaps == ()


def test_repeated_and_reordered_messages_are_reported():
    stamps, signals = messages(40)
    stamps[[10, 11]] = stamps[[11, 10]]
    stamps[20] = stamps[19]
    _, columns, report, _, _ = resample_messages("run.bag", "/state", stamps, stamps, signals)
    assert (report.n_reordered, report.n_repeated) == (1, 1)
    # sorted by stamp (10 ms is message 11's now), the repeat of 19 ms left out
    assert np.allclose(columns["tau_J"][[2, 4], 0], [11.0, 20.0])
    assert report.median_rate == 1000.0 and report.max_gap_ms == MAX_GAP_MS
    assert ResampleReport.from_dict(report.to_dict()) == report
    assert "1 repeated stamps left out; 1 out-of-order messages sorted in" in report.summary()


def test_too_few_or_too_slow_messages_are_an_error_naming_the_bag():
    stamps, signals = messages(3)
    with pytest.raises(RosbagError, match="has 1 message.s. with distinct times") as info:
        resample_messages("run.bag", "/state", stamps * 0 + stamps[0], stamps, signals)
    assert str(info.value.path) == "run.bag"
    stamps, signals = messages(30, step_ns=NS // 30)
    with pytest.raises(RosbagError, match="is published at 30 Hz"):
        resample_messages("run.bag", "/state", stamps, stamps, signals)


def test_a_report_is_only_of_a_read_recording():
    from skcontact.datasets import Recording

    z = np.zeros((2, 7))
    rec = Recording(time=np.array([0.0, 0.005]), tau_J=z, tau_J_d=z, q=z, q_d=z, dq=z,
                    dq_d=z, tau_ext=z, sensor_time=np.empty(0), label="pvc", source="x")
    with pytest.raises(ValueError, match="no resampling report: it was not read"):
        ResampleReport.of(rec)
