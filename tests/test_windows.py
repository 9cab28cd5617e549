"""ContactWindows: the paper's window geometry, zero-copy output and clear errors."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.base import clone

from skcontact import ContactWindows
from skcontact.windows import ms_to_samples


def time_coded(n_contacts=3, n_channels=2, n_timepoints=100):
    """Segments whose value is the time index (+1000 x contact, +100000 x channel)."""
    t = np.arange(n_timepoints, dtype=np.float64)
    contact = 1000.0 * np.arange(n_contacts)[:, None, None]
    channel = 100000.0 * np.arange(n_channels)[None, :, None]
    return t[None, None, :] + contact + channel


@pytest.mark.parametrize("offset_ms", [5, 15, 25, 50, 75, 100])
@pytest.mark.parametrize("step", [1, 4])
def test_sliding_window_count_and_rows_match_the_paper(offset_ms, step):
    X = time_coded()
    windows, contact = ContactWindows(offset_ms=offset_ms, step=step).transform_with_index(X)
    expected = (60 - offset_ms // 5) // step + 1  # floor((60 - Δo/5) / Δstep) + 1
    assert windows.shape == (3 * expected, 2, 40)
    assert np.array_equal(contact, np.repeat(np.arange(3), expected))
    o = offset_ms // 5
    for c in range(3):
        for i in range(expected):
            window = windows[c * expected + i]
            end = 40 + o + i * step  # exclusive right end
            assert np.array_equal(window[0], np.arange(end - 40, end) + 1000.0 * c)
            assert np.array_equal(window[1] - window[0], np.full(40, 100000.0))
            assert end - 40 <= 100  # right end never after onset + 300 ms
    # the last window's right end is at most the horizon (60 samples after the onset)
    assert 40 + o + (expected - 1) * step <= 100


def test_window_counts_at_the_defaults():
    assert ContactWindows(offset_ms=5).n_windows() == 60
    assert ContactWindows().n_windows() == 58
    assert ContactWindows(offset_ms=100, step=4).n_windows() == 11
    ends = ContactWindows(offset_ms=15, step=4).window_ends_ms()
    assert ends[0] == 15 and ends[-1] <= 300 and np.allclose(np.diff(ends), 20)


@pytest.mark.parametrize("offset_ms", [25, 50, 75, 100, 0, -50])
def test_fixed_mode_gives_one_window_ending_offset_after_onset(offset_ms):
    X = time_coded()
    onset = 60 if offset_ms < 0 else 40  # a pre-onset window needs more history
    windows = ContactWindows(mode="fixed", offset_ms=offset_ms, onset_index=onset).fit_transform(X)
    o = offset_ms // 5
    assert windows.shape == (3, 2, 40)
    assert np.array_equal(windows[:, 0, -1] % 1000, np.full(3, onset + o - 1))


def test_fixed_mode_is_a_zero_copy_view_and_sliding_views_are_read_only():
    X = time_coded().astype(np.float32)
    fixed = ContactWindows(mode="fixed").transform(X)
    assert np.shares_memory(fixed, X) and fixed.dtype == np.float32
    view = ContactWindows().window_view(X, n_windows=5, step=3)
    assert view.shape == (3, 5, 2, 40) and np.shares_memory(view, X)
    assert not view.flags.writeable
    assert np.array_equal(view[1, 2], X[1, :, 40 + 3 + 6 - 40 : 40 + 3 + 6])


def test_two_dimensional_input_is_univariate():
    X = time_coded(n_channels=1)[:, 0, :]
    windows, contact = ContactWindows(step=4).transform_with_index(X)
    assert windows.ndim == 2 and windows.shape[1] == 40
    assert np.array_equal(windows[0], np.arange(3, 43))
    assert contact.shape == (windows.shape[0],)


def test_other_sampling_rates_and_onsets():
    X = time_coded(n_timepoints=400)
    cw = ContactWindows(length=100, offset_ms=20, step=10, horizon_ms=200, sampling_rate=1000,
                        onset_index=150)
    windows = cw.fit_transform(X)
    assert cw.n_windows() == (200 - 20) // 10 + 1
    assert windows[0, 0, -1] == 150 + 20 - 1


def test_params_clone_and_stateless_transform():
    cw = ContactWindows(offset_ms=50, step=4)
    assert cw.get_params()["offset_ms"] == 50
    assert clone(cw).set_params(step=1).n_windows() == 51
    X = time_coded()
    # no fit needed; same answer as after fit
    assert np.array_equal(cw.transform(X), clone(cw).fit(X).transform(X))


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"offset_ms": 7}, "offset_ms=7 ms is not on the sample grid"),
        ({"horizon_ms": 302}, "horizon_ms=302 ms is not on the sample grid"),
        ({"offset_ms": 305}, "offset_ms=305 lies after horizon_ms=300"),
        ({"mode": "slide"}, r"The 'mode' parameter of ContactWindows must be a str among .*"
                            r"Got 'slide'"),
        ({"step": 0}, r"The 'step' parameter of ContactWindows must be an int in the range "
                      r"\[1, inf\)"),
        ({"length": 2.5}, "The 'length' parameter of ContactWindows must be an int"),
        ({"length": True}, "length must be an integer, got True"),
        ({"sampling_rate": 0}, "The 'sampling_rate' parameter of ContactWindows must be a "
                               r"float in the range \(0.0, inf\)"),
    ],
)
def test_bad_parameters_name_the_parameter(params, message):
    with pytest.raises(ValueError, match=message):
        ContactWindows(**params).fit(time_coded())


def test_too_short_segments_are_rejected_with_the_needed_span():
    with pytest.raises(ValueError, match="too short after the onset.*60 samples.*n_timepoints=90"):
        ContactWindows().fit(time_coded(n_timepoints=90))
    with pytest.raises(ValueError, match="too short before the onset.*onset_index=30"):
        ContactWindows(onset_index=30).fit(time_coded())
    # fixed mode only needs the one window
    assert ContactWindows(mode="fixed").fit_transform(time_coded(n_timepoints=43)).shape[0] == 3


@pytest.mark.parametrize("shape", [(5,), (2, 3, 4, 5)])
def test_wrong_ndim_is_rejected(shape):
    with pytest.raises(ValueError, match="dimension|ndim|3-D"):
        ContactWindows().fit(np.zeros(shape))


def test_nan_and_channel_mismatch_are_rejected():
    X = time_coded()
    X[0, 0, 5] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        ContactWindows().transform(X)
    cw = ContactWindows().fit(time_coded(n_channels=2))
    with pytest.raises(ValueError, match="X has 3 features, but ContactWindows is expecting 2"):
        cw.transform(time_coded(n_channels=3))


def test_ms_to_samples():
    assert ms_to_samples(-15, 200, "x") == -3
    with pytest.raises(ValueError, match="multiple of 5 ms"):
        ms_to_samples(2, 200, "offset_ms")
    with pytest.raises(ValueError, match="number of milliseconds"):
        ms_to_samples("a", 200, "offset_ms")


@settings(max_examples=150, deadline=None)
@given(
    length=st.integers(1, 30),
    offset=st.integers(-10, 30),
    step=st.integers(1, 7),
    extra_horizon=st.integers(0, 30),
    onset=st.integers(0, 40),
    extra_time=st.integers(0, 5),
)
def test_property_every_window_lies_inside_its_segment(
    length, offset, step, extra_horizon, onset, extra_time
):
    horizon = offset + extra_horizon
    cw = ContactWindows(length=length, offset_ms=offset * 5, step=step,
                        horizon_ms=horizon * 5, onset_index=onset)
    n_timepoints = onset + horizon + extra_time
    X = time_coded(n_contacts=2, n_channels=1, n_timepoints=max(n_timepoints, 1))
    if onset + offset - length < 0 or onset + horizon > n_timepoints or n_timepoints < 1:
        with pytest.raises(ValueError, match="too short"):
            cw.transform(X)
        return
    windows, contact = cw.transform_with_index(X)
    n = (horizon - offset) // step + 1
    assert windows.shape == (2 * n, 1, length)
    for k, window in enumerate(windows):
        c, i = divmod(k, n)
        assert contact[k] == c
        end = onset + offset + i * step
        assert np.array_equal(window[0], X[c, 0, end - length : end])
        assert 0 <= end - length and end <= onset + horizon <= n_timepoints
