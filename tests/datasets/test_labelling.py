"""The paper's labelling rules (skcontact.datasets.labelling)."""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from datasets_helpers import press
from skcontact.datasets import (
    contact_intervals,
    contact_mask,
    label_contacts,
    labelling,
    onset_indices,
    select_contacts,
    start_threshold,
)

T0 = 685_000.0  # a typical time base of the published data: (secs mod 1e6)


def sorted_times(min_size=0, max_size=60):
    gaps = st.lists(st.floats(0.0, 0.2), min_size=min_size, max_size=max_size)
    return gaps.map(lambda g: T0 + np.cumsum(g))


# ------------------------------------------------------------------ contact_intervals


def test_intervals_split_at_gaps_longer_than_50_ms():
    rows = T0 + np.array([0.100, 0.110, 0.160, 0.2101, 0.300, 0.300])
    # 0.110 -> 0.160 is exactly 50 ms (kept together); 0.160 -> 0.2101 is 50.1 ms (split)
    np.testing.assert_array_equal(
        contact_intervals(rows), [[rows[0], rows[2]], [rows[3], rows[3]], [rows[4], rows[5]]]
    )
    assert contact_intervals(rows, max_gap=0.1).tolist() == [[rows[0], rows[5]]]
    assert contact_intervals(rows, max_gap=0.0).shape == (5, 2)  # only the repeated row joins


def test_gap_of_exactly_max_gap_in_decimal_time_stamps():
    # decimal stamps: 685000.25 - 685000.2 is not exactly 0.05 in binary
    rows = np.array([685000.2, 685000.25, 685000.3, 685000.35])
    assert np.diff(rows).max() != 0.05
    assert contact_intervals(rows).shape == (1, 2)
    assert contact_intervals(rows, max_gap=0.0499).shape == (4, 2)


def test_intervals_edge_cases():
    assert contact_intervals([]).shape == (0, 2)
    assert contact_intervals(np.array([3.0])).tolist() == [[3.0, 3.0]]
    with pytest.raises(ValueError, match="sorted"):
        contact_intervals([1.0, 0.5])
    with pytest.raises(ValueError, match="max_gap must be >= 0"):
        contact_intervals([1.0], max_gap=-0.01)
    with pytest.raises(ValueError, match="1-D"):
        contact_intervals([[1.0, 2.0]])


@given(rows=sorted_times(), max_gap=st.floats(0.0, 0.15))
def test_intervals_property(rows, max_gap):
    intervals = contact_intervals(rows, max_gap)
    if not rows.size:
        assert intervals.shape == (0, 2)
        return
    assert intervals.shape == (1 + np.count_nonzero(np.diff(rows) > max_gap + 1e-9), 2)
    # every row lies in exactly one interval; interval ends are rows
    inside = (rows[:, None] >= intervals[:, 0]) & (rows[:, None] <= intervals[:, 1])
    assert np.all(inside.sum(axis=1) == 1)
    assert np.isin(intervals, rows).all()
    assert np.all(intervals[:, 1] >= intervals[:, 0])
    # consecutive intervals are separated by more than max_gap
    assert np.all(intervals[1:, 0] - intervals[:-1, 1] > max_gap)
    # rows inside one interval have no gap over max_gap
    for start, end in intervals:
        assert np.all(np.diff(rows[(rows >= start) & (rows <= end)]) <= max_gap + 1e-9)


# ----------------------------------------------------------------------- contact_mask


def test_tolerance_of_exactly_20_ms():
    rows = [T0 + 0.100]
    time = T0 + np.array([0.095, 0.100, 0.110, 0.120, 0.1201, 0.130])
    assert contact_mask(time, rows).tolist() == [False, True, True, True, False, False]
    assert contact_mask(time, rows, tolerance=0.0).tolist() == [False, True] + [False] * 4
    with pytest.raises(ValueError, match="tolerance"):
        contact_mask(time, rows, tolerance=-1)


# ----------------------------------------------------------------------- onset_indices


def test_onset_is_first_flagged_sample_at_or_after_start():
    time = T0 + np.arange(20) * 0.005
    rows = np.concatenate([press(T0 + 0.012, 0.02), press(T0 + 0.090, 0.0), [T0 + 0.5]])
    intervals = contact_intervals(rows)
    assert intervals.shape == (3, 2)
    # 0.012 -> sample 3 (0.015); 0.090 is sample 18 itself; 0.5 is after the last sample
    assert onset_indices(time, rows, intervals).tolist() == [3, 18, -1]


def test_onset_of_a_row_between_samples_beyond_the_tolerance():
    time = T0 + np.array([0.0, 0.1, 0.2])
    rows = [T0 + 0.05]  # the next sample is 50 ms later, beyond the 20 ms tolerance
    assert onset_indices(time, rows, [[rows[0], rows[0]]]).tolist() == [-1]
    assert onset_indices(time, rows, [[rows[0], rows[0]]], tolerance=0.05).tolist() == [1]


def test_onset_must_belong_to_the_contact():
    time = T0 + np.arange(40) * 0.005
    rows = [T0 + 0.0501, T0 + 0.15]
    # with a 1 ms tolerance only the sample at 0.15 is flagged: it is not the first's onset
    first = [[T0 + 0.0501, T0 + 0.0501]]
    assert onset_indices(time, rows, first, tolerance=0.001).tolist() == [-1]


@settings(max_examples=60)
@given(
    rows=sorted_times(min_size=1),
    dt=st.sampled_from([0.001, 0.005, 0.01]),
    tolerance=st.floats(0.0, 0.03),
)
def test_onset_property(rows, dt, tolerance):
    time = T0 - 0.1 + np.arange(int((rows[-1] - T0 + 0.3) / dt)) * dt
    intervals = contact_intervals(rows)
    onset = onset_indices(time, rows, intervals, tolerance)
    flagged = contact_mask(time, rows, tolerance)
    for (start, end), i in zip(intervals, onset, strict=True):
        after_start = time >= start - 1e-9
        candidates = np.flatnonzero(flagged & after_start & (time <= end + tolerance + 1e-9))
        if i < 0:
            assert candidates.size == 0
        else:
            assert flagged[i] and time[i] >= start - 1e-9
            assert not np.any(flagged[after_start & (time < time[i])])
            assert i == candidates[0]


# --------------------------------------------------------------------- select_contacts


def test_reference_duration_rule_with_inclusive_bounds():
    ref = 0.2
    durations = [ref, 0.85 * ref, 1.2 * ref, 0.849 * ref, 1.201 * ref]
    intervals = [[10.0 * k, 10.0 * k + d] for k, d in enumerate(durations)]
    reasons = select_contacts(intervals, max_contacts=None)
    assert reasons[:3] == [None, None, None]
    assert reasons[3] == "duration 0.170 s outside [0.85, 1.2] x reference 0.200 s"
    assert reasons[4] == "duration 0.240 s outside [0.85, 1.2] x reference 0.200 s"
    assert select_contacts(intervals, reference_bounds=(0.8, 1.3), max_contacts=None) == [None] * 5


def test_at_most_max_contacts_are_kept():
    intervals = [[k, k + 0.2] for k in range(6)]
    assert select_contacts(intervals) == [None] * 3 + ["beyond max_contacts=3"] * 3
    assert select_contacts(intervals, max_contacts=1) == [None] + ["beyond max_contacts=1"] * 5
    assert select_contacts(intervals, max_contacts=None) == [None] * 6


def test_dropped_contacts_do_not_count_towards_max_contacts():
    intervals = [[0, 0.2], [1, 1.5], [2, 2.2], [3, 3.6], [4, 4.2], [5, 5.2]]
    reasons = select_contacts(intervals)
    assert [r is None for r in reasons] == [True, False, True, False, True, False]
    assert reasons[5] == "beyond max_contacts=3"


def test_not_before_drops_early_contacts_and_moves_the_reference():
    intervals = [[1.0, 1.5], [2.0, 2.2], [3.0, 3.21], [4.0, 4.5]]
    reasons = select_contacts(intervals, not_before=2.0)  # a contact at 2.0 exactly is kept
    assert reasons[0] == "starts at 1.000 s, before start_from_time (2.000 s)"
    assert reasons[1:3] == [None, None]
    assert reasons[3].startswith("duration 0.500 s outside [0.85, 1.2] x reference 0.200 s")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"reference_bounds": (1.2, 0.85)}, "lower <= upper"),
        ({"reference_bounds": (-0.1, 1.0)}, "0 <= lower"),
        ({"reference_bounds": 0.85}, "two numbers"),
        ({"reference_bounds": (0.8, "x")}, "two numbers"),
        ({"max_contacts": 0}, "max_contacts"),
        ({"max_contacts": 2.0}, "max_contacts"),
        ({"max_contacts": True}, "max_contacts"),
    ],
)
def test_select_contacts_checks_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        select_contacts([[0.0, 0.2]], **kwargs)


def test_select_contacts_checks_intervals():
    with pytest.raises(ValueError, match="shape"):
        select_contacts([[0.0, 0.2, 0.3]])
    assert select_contacts(np.empty((0, 2))) == []


@given(
    durations=st.lists(st.floats(0.0, 1.0), max_size=12),
    lower=st.floats(0.0, 1.0),
    extra=st.floats(0.0, 1.0),
    max_contacts=st.one_of(st.none(), st.integers(1, 5)),
    skip=st.integers(0, 4),
)
def test_select_contacts_property(durations, lower, extra, max_contacts, skip):
    upper = lower + extra
    n = len(durations)
    intervals = np.array([[2.0 * k, 2.0 * k + d] for k, d in enumerate(durations)]).reshape(-1, 2)
    not_before = 2.0 * skip if skip else None
    reasons = select_contacts(
        intervals, reference_bounds=(lower, upper), not_before=not_before, max_contacts=max_contacts
    )
    assert len(reasons) == n
    kept = [i for i, r in enumerate(reasons) if r is None]
    eligible = [i for i in range(n) if not_before is None or 2.0 * i >= not_before]
    for i in set(range(n)) - set(eligible):
        assert "before start_from_time" in reasons[i]
    if not eligible:
        assert kept == []
        return
    # durations as the intervals hold them (2k + d - 2k need not round back to d)
    seen = intervals[:, 1] - intervals[:, 0]
    ref = seen[eligible[0]]

    def within(i):
        return lower * ref - 1e-9 <= seen[i] <= upper * ref + 1e-9

    # the reference is kept, whatever the bounds; later contacts must lie within them
    candidates = eligible[:1] + [i for i in eligible[1:] if within(i)]
    assert kept == candidates[: max_contacts or None]
    for i in set(eligible[1:]) - set(candidates):
        assert reasons[i].startswith(f"duration {seen[i]:.3f} s outside")
    for i in set(candidates) - set(kept):
        assert reasons[i] == f"beyond max_contacts={max_contacts}"


# --------------------------------------------------------------------- start_threshold


def test_start_threshold_rule():
    assert start_threshold(None, T0) is None
    assert start_threshold(-1, T0) is None
    assert start_threshold(T0 + 5.0, T0) == T0 + 5.0  # absolute on the recording's time base
    assert start_threshold(T0, T0) == T0
    assert start_threshold(5.0, T0) == T0 + 5.0  # below the first sample: relative to it
    assert start_threshold(5.0, 0.0) == 5.0  # time starting at 0: both readings agree
    assert start_threshold(0, 3.0) == 3.0
    with pytest.raises(ValueError, match="start_from_time must be -1 or a time >= 0"):
        start_threshold(-2, T0)


# ---------------------------------------------------------------------- label_contacts


def recording_like(durations, starts, n=600):
    time = T0 + np.arange(n) * 0.005
    rows = np.concatenate([press(T0 + s, d) for s, d in zip(starts, durations, strict=True)])
    return time, rows


def test_label_contacts_table():
    time, rows = recording_like([0.2, 0.21, 0.5, 0.2, 0.2], [0.1, 0.6, 1.1, 1.9, 2.5])
    table = label_contacts(time, rows)
    assert list(table.columns) == list(labelling.CONTACT_COLUMNS)
    assert table.contact.tolist() == [1, 2, 3, 4, 5]
    assert table.onset_index.tolist() == [20, 120, 220, 380, 500]
    np.testing.assert_allclose(table.onset_time, time[[20, 120, 220, 380, 500]])
    np.testing.assert_allclose(table.start, T0 + np.array([0.1, 0.6, 1.1, 1.9, 2.5]))
    np.testing.assert_allclose(table.duration, [0.2, 0.21, 0.5, 0.2, 0.2], atol=1e-6)
    assert table.reason.tolist() == [
        None,
        None,
        "duration 0.500 s outside [0.85, 1.2] x reference 0.200 s",
        None,
        "beyond max_contacts=3",
    ]


def test_meta_overrides_the_duration_bounds():
    time, rows = recording_like([0.2, 0.5, 0.1], [0.1, 1.0, 2.0])
    meta = {"reference_duration_multiplier_lower": None, "reference_duration_multiplier_upper": 3}
    reasons = label_contacts(time, rows, meta=meta).reason.tolist()
    assert reasons[:2] == [None, None]
    assert reasons[2] == "duration 0.100 s outside [0.85, 3] x reference 0.200 s"
    meta["reference_duration_multiplier_lower"] = 0.4
    assert label_contacts(time, rows, meta=meta).reason.tolist() == [None] * 3
    # explicit bounds win over meta
    reasons = label_contacts(time, rows, meta=meta, reference_bounds=(0.85, 1.2)).reason
    assert reasons.notna().tolist() == [False, True, True]


@pytest.mark.parametrize(
    ("meta_start", "argument", "kept"),
    [
        (-1, None, [True, True, True]),
        (T0 + 0.9, None, [False, True, True]),  # absolute
        (0.9, None, [False, True, True]),  # below the first sample time: relative
        (T0 + 2.0, None, [False, False, True]),
        (None, None, [True, True, True]),
        (0.9, -1, [True, True, True]),  # -1 as argument overrides meta
        (-1, T0 + 2.0, [False, False, True]),
    ],
)
def test_start_from_time(meta_start, argument, kept):
    time, rows = recording_like([0.2, 0.2, 0.2], [0.1, 1.0, 2.0])
    meta = {} if meta_start is None else {"start_from_time": meta_start}
    table = label_contacts(time, rows, meta=meta, start_from_time=argument)
    assert table.reason.isna().tolist() == kept
    for reason in table.reason.dropna():
        assert reason.startswith("starts at 68500") and "before start_from_time (68500" in reason


def test_contacts_the_robot_did_not_see():
    time = T0 + 1.0 + np.arange(200) * 0.005
    rows = np.concatenate([press(T0 + 0.98, 0.2), press(T0 + 1.5, 0.2), press(T0 + 2.5, 0.2)])
    reasons = label_contacts(time, rows).reason.tolist()
    assert reasons[0] == "starts at 685000.980 s, before the first robot sample (685001.000 s)"
    assert reasons[1] is None
    assert reasons[2] == "no robot sample in contact at or after its start"


def test_label_contacts_checks_inputs():
    with pytest.raises(ValueError, match="at least one sample"):
        label_contacts([], [])
    with pytest.raises(ValueError, match="meta\\['start_from_time'\\]"):
        label_contacts([0.0], [], meta={"start_from_time": "5"})
    with pytest.raises(ValueError, match="reference_duration_multiplier_upper"):
        label_contacts([0.0], [], meta={"reference_duration_multiplier_upper": "2"})
    assert label_contacts([0.0], []).empty


def test_docstring_examples():
    assert doctest.testmod(labelling, raise_on_error=False).failed == 0
