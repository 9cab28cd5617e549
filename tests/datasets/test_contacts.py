"""Contact segments (skcontact.datasets.contacts)."""

from __future__ import annotations

import dataclasses
import doctest

import numpy as np
import pandas as pd
import pytest

from datasets_helpers import DT, code, encoded_recording, press, random_recording
from skcontact.datasets import (
    FEATURES,
    ContactSet,
    contacts,
    extract_contacts,
    read_recording,
    write_recording,
)

# presses of 0.2 s starting exactly on samples 100, 250 and 400 of an encoded recording
STARTS = (100, 250, 400)


def pressed(starts=STARTS, durations=None, n=600, **fields):
    durations = durations or [0.2] * len(starts)
    rows = np.concatenate([press(s * DT, d) for s, d in zip(starts, durations, strict=True)])
    return encoded_recording(n, sensor_time=rows, **fields)


def test_shape_dtype_and_channel_layout():
    rec = pressed(source="demo", motion="a2", setup="s1")
    cs = extract_contacts([rec])
    assert cs.X.shape == (3, 21, 100) and cs.X.dtype == np.float32
    assert len(cs) == 3 and cs.onset_index == 40 and cs.after == 60
    assert cs.sampling_rate == 200
    names = cs.channel_names
    assert names[:8] == ("tau_J_1", "tau_J_2", "tau_J_3", "tau_J_4", "tau_J_5", "tau_J_6",
                         "tau_J_7", "e_1")  # fmt: skip
    assert names[-1] == "de_7" and len(names) == 21
    expected_code = [code(f, j) for f in ("tau_J", "e", "de") for j in range(1, 8)]
    for c, onset in enumerate(STARTS):
        samples = np.arange(onset - 40, onset + 60)
        expected = np.array(expected_code)[:, None] * 1000.0 + samples
        np.testing.assert_array_equal(cs.X[c], expected)
        np.testing.assert_array_equal(cs.X[c, :, cs.onset_index] % 1000, onset)


@pytest.mark.parametrize("features", [("de", "tau_J"), ("tau_ext",), ("e", "tau_J_d", "de")])
def test_features_pick_the_channels_in_order(features):
    cs = extract_contacts(pressed(), before=5, after=3, features=features)
    assert cs.X.shape == (3, 7 * len(features), 8)
    codes = np.array([code(f, j) for f in features for j in range(1, 8)])
    np.testing.assert_array_equal(cs.X[0, :, 5], codes * 1000.0 + STARTS[0])
    assert cs.channel_names[0] == f"{features[0]}_1"


def test_raw_signal_features():
    rec = random_recording(300, t0=0.0, sensor_time=press(0.5, 0.2))
    cs = extract_contacts(rec, before=10, after=20, features=("q", "dq_d", "e"))
    onset = int(cs.meta.onset_index[0])
    window = slice(onset - 10, onset + 20)
    np.testing.assert_array_equal(cs.X[0, :7], rec.q[window].T.astype(np.float32))
    np.testing.assert_array_equal(cs.X[0, 7:14], rec.dq_d[window].T.astype(np.float32))
    np.testing.assert_array_equal(cs.X[0, 14:], (rec.q_d - rec.q)[window].T.astype(np.float32))


def test_meta_and_labels():
    recs = [pressed(source="a", label="pvc", motion="c3", setup="s2"),
            pressed(starts=(120,), source="b", label="human")]  # fmt: skip
    cs = extract_contacts(recs)
    assert cs.y.tolist() == ["pvc"] * 3 + ["human"]
    assert cs.groups.tolist() == [0, 0, 0, 1]
    assert list(cs.meta.columns) == list(contacts.META_COLUMNS)
    row = cs.meta.iloc[1].to_dict()
    assert {k: row[k] for k in ("recording", "source", "motion", "setup", "label", "contact",
                                "onset_index")} == {
        "recording": 0, "source": "a", "motion": "c3", "setup": "s2", "label": "pvc",
        "contact": 2, "onset_index": 250,
    }  # fmt: skip
    np.testing.assert_allclose(cs.meta.onset_time, np.array([100, 250, 400, 120]) * DT)
    np.testing.assert_allclose(cs.meta.start, cs.meta.onset_time)
    np.testing.assert_allclose(cs.meta.duration, 0.2, atol=1e-9)
    np.testing.assert_allclose(cs.meta.end, cs.meta.start + 0.2, atol=1e-9)
    assert cs.dropped.empty and list(cs.dropped.columns) == list(contacts.DROPPED_COLUMNS)


def test_onset_is_the_first_flagged_sample_after_a_start_between_samples():
    rec = encoded_recording(600, sensor_time=press(100 * DT + 0.0012, 0.2))
    cs = extract_contacts(rec)
    assert cs.meta.onset_index.tolist() == [101]
    assert cs.X[0, 0, 40] == 1000.0 + 101
    assert rec.contact[101] and not rec.contact[100]


def test_dropped_contacts_are_reported():
    # 1: reference; 2: kept; 3: too long; 4: kept, the third; 5, 6: beyond max_contacts.
    # Then 1 lacks room before its onset: the labelling rules chose the recording's three
    # contacts, the segments' room comes after. Recording 1: too late for 60 samples after.
    starts = (30, 100, 170, 250, 330, 480)
    durations = [0.2, 0.2, 0.3, 0.2, 0.2, 0.2]
    recs = [pressed(starts, durations, source="r0"), pressed((590,), source="r1")]
    cs = extract_contacts(recs)
    assert cs.meta.contact.tolist() == [2, 4]
    dropped = cs.dropped
    assert dropped[["recording", "contact"]].values.tolist() == [
        [0, 1], [0, 3], [0, 5], [0, 6], [1, 1]
    ]  # fmt: skip
    assert dropped.reason.tolist() == [
        "needs 40 samples before onset, has 30",
        "duration 0.300 s outside [0.85, 1.2] x reference 0.200 s",
        "beyond max_contacts=3",
        "beyond max_contacts=3",
        "needs 60 samples from onset on, has 10",
    ]
    assert dropped.source.tolist() == ["r0"] * 4 + ["r1"]
    assert len(cs) + len(dropped) == 7
    cs = extract_contacts(recs, before=20)
    assert cs.meta.contact.tolist() == [1, 2, 4] and len(cs.dropped) == 4
    assert extract_contacts(recs, max_contacts=None).meta.contact.tolist() == [2, 4, 5, 6]


def test_meta_of_each_recording_sets_its_rules():
    starts, durations = (100, 250, 400), [0.2, 0.4, 0.2]
    plain = pressed(starts, durations)
    assert extract_contacts(plain).meta.contact.tolist() == [1, 3]
    wide = pressed(starts, durations, meta={"reference_duration_multiplier_upper": 2.5})
    late = pressed(starts, durations, meta={"start_from_time": 1.0})
    assert extract_contacts(wide).meta.contact.tolist() == [1, 2, 3]
    cs = extract_contacts(late)  # contact 2 becomes the reference
    assert cs.meta.contact.tolist() == [2]
    assert cs.dropped.reason.tolist() == [
        "starts at 0.500 s, before start_from_time (1.000 s)",
        "duration 0.200 s outside [0.85, 1.2] x reference 0.400 s",
    ]
    assert extract_contacts(wide, reference_bounds=(0.85, 1.2)).meta.contact.tolist() == [1, 3]


def test_no_contacts():
    cs = extract_contacts([encoded_recording(100)], before=4, after=6, features=("q",))
    assert cs.X.shape == (0, 7, 10) and cs.X.dtype == np.float32
    assert cs.y.shape == (0,) and cs.groups.dtype == np.int64
    assert cs.meta.empty and cs.dropped.empty
    assert extract_contacts([]).X.shape == (0, 21, 100)


def test_works_on_read_recordings(tmp_path):
    rec = random_recording(400, sensor_time=press(685_000.6, 0.2), setup="s1")
    back = read_recording(write_recording(rec, tmp_path / "s1"))
    a, b = extract_contacts(rec), extract_contacts(back)
    np.testing.assert_array_equal(a.X, b.X)
    assert b.meta.source.tolist() == [str(tmp_path / "s1")]
    pd.testing.assert_frame_equal(a.meta.drop(columns="source"), b.meta.drop(columns="source"))


def test_sampling_rate_is_checked():
    rec = pressed(source="slow.bag", setup="s9")
    slow = dataclasses.replace(rec, time=rec.time * 2)
    message = r"recording 1 \(source='slow.bag', setup='s9'\) is sampled at about 100 Hz"
    with pytest.raises(ValueError, match=message):
        extract_contacts([rec, slow])
    jittery = dataclasses.replace(rec, time=rec.time * 1.04)  # 192 Hz: within 5 %
    assert len(extract_contacts(jittery)) == 3
    single = encoded_recording(1)
    with pytest.raises(ValueError, match=r"recording 0 .* has 1 sample"):
        extract_contacts(single)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"before": 0}, "before must be an integer >= 1"),
        ({"after": -5}, "after must be an integer >= 1"),
        ({"before": 2.5}, "before must be an integer"),
        ({"after": True}, "after must be an integer"),
        ({"features": ("tau_J", "force")}, r"unknown: \['force'\]"),
        ({"features": ()}, "non-empty"),
        ({"features": ("e", "e")}, "must not repeat"),
        ({"max_contacts": 0}, "max_contacts"),
    ],
)
def test_parameters_are_checked(kwargs, match):
    with pytest.raises(ValueError, match=match):
        extract_contacts([pressed()], **kwargs)


def test_unknown_feature_error_lists_the_valid_ones():
    with pytest.raises(ValueError) as info:
        extract_contacts([pressed()], features=("force",))
    assert all(name in str(info.value) for name in FEATURES)
    with pytest.raises(TypeError, match=r"recordings\[0\] must be a Recording"):
        extract_contacts([np.zeros(3)])


def test_single_feature_name_and_single_recording():
    cs = extract_contacts(pressed(), features="de")
    assert cs.features == ("de",) and cs.X.shape == (3, 7, 100)


# ------------------------------------------------------------------------ ContactSet


@pytest.fixture
def two_recordings():
    recs = [pressed(label="pvc"), pressed((100, 250, 560), label="human")]
    return extract_contacts(recs)  # recording 1's last contact is dropped


def test_subset(two_recordings):
    cs = two_recordings
    part = cs.subset(cs.y == "human")
    assert len(part) == 2 and part.groups.tolist() == [1, 1]
    np.testing.assert_array_equal(part.X, cs.X[3:])
    assert part.meta.index.tolist() == [0, 1]
    assert part.dropped.recording.tolist() == [1]
    first = cs.subset([0, 2])
    assert first.meta.contact.tolist() == [1, 3] and first.dropped.empty
    assert len(cs.subset(slice(None, 4))) == 4
    with pytest.raises(IndexError):
        cs.subset(np.ones(2, dtype=bool))


def test_concat_keeps_recording_ids_unique(two_recordings):
    cs = two_recordings
    other = extract_contacts([encoded_recording(100), pressed(label="aluminium")])
    both = ContactSet.concat([cs, other])
    assert len(both) == 8
    assert both.groups.tolist() == [0, 0, 0, 1, 1, 3, 3, 3]
    assert both.dropped.recording.tolist() == [1]
    assert both.y.tolist()[-1] == "aluminium"
    np.testing.assert_array_equal(both.X, np.concatenate([cs.X, other.X]))
    assert ContactSet.concat([cs]).groups.tolist() == cs.groups.tolist()
    with pytest.raises(ValueError, match="share features"):
        ContactSet.concat([cs, extract_contacts([pressed()], before=10)])
    with pytest.raises(ValueError, match="at least one"):
        ContactSet.concat([])


def test_contact_set_is_checked():
    meta = pd.DataFrame({"recording": [0], "label": ["human"]})
    with pytest.raises(ValueError, match="shape"):
        ContactSet(np.zeros((1, 8, 10)), meta, pd.DataFrame(), features=("q",), before=2)
    with pytest.raises(ValueError, match="smaller than the segment length"):
        ContactSet(np.zeros((1, 7, 10)), meta, pd.DataFrame(), features=("q",), before=10)
    with pytest.raises(ValueError, match="one row per contact"):
        ContactSet(np.zeros((2, 7, 10)), meta, pd.DataFrame(), features=("q",), before=2)
    with pytest.raises(ValueError, match="missing \\['label'\\]"):
        ContactSet(np.zeros((1, 7, 10)), meta[["recording"]], pd.DataFrame(), ("q",), 2)
    cs = ContactSet(np.zeros((1, 7, 10), dtype=np.float64), meta, pd.DataFrame(), ("q",), 2)
    assert cs.X.dtype == np.float32


def test_repr(two_recordings):
    assert repr(two_recordings) == (
        "ContactSet(n_contacts=5, channels=21, timepoints=100, before=40, "
        "classes={'human': 2, 'pvc': 3}, recordings=2, dropped=1)"
    )


def test_docstring_examples():
    assert doctest.testmod(contacts, raise_on_error=False).failed == 0
