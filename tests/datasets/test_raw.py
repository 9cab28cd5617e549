"""Reading and writing the published raw layout (skcontact.datasets.raw)."""

from __future__ import annotations

import dataclasses
import doctest
import json
import pickle
import re

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from datasets_helpers import press, random_recording
from skcontact.datasets import (
    CONTACT_TYPES,
    LABELS,
    SIGNALS,
    RecordingFormatError,
    read_dataset,
    read_recording,
    write_recording,
)
from skcontact.datasets.raw import _read as raw_reading
from skcontact.datasets.raw import _write as raw_writing

BLOCK = 130


def lines_of(folder, name="all_data.txt"):
    return (folder / name).read_text().split("\n")


def save_lines(folder, lines, name="all_data.txt"):
    (folder / name).write_text("\n".join(lines))


@pytest.fixture
def written(tmp_path):
    """A 5-message recording with a press, written to ``tmp_path / "setup3"``."""
    rec = random_recording(5, sensor_time=press(685_000.004, 0.01), label="pvc",
                           motion="c4", setup="setup3")  # fmt: skip
    return rec, write_recording(rec, tmp_path / "setup3")


# --------------------------------------------------------------------------- round trip


def test_round_trip_is_exact(tmp_path):
    meta = {"date": "2024-03-01", "dynamic": True, "operator": "x"}
    rec = random_recording(300, sensor_time=press(685_000.3, 0.25), motion="a2", setup="s1",
                           meta=meta)  # fmt: skip
    back = read_recording(write_recording(rec, tmp_path / "s1"))
    for name in SIGNALS:
        np.testing.assert_array_equal(getattr(back, name), getattr(rec, name), err_msg=name)
    assert np.max(np.abs(back.time - rec.time)) <= 0.5e-9 + 1e-10
    np.testing.assert_array_equal(back.sensor_time, rec.sensor_time)
    np.testing.assert_array_equal(back.contact, rec.contact)
    assert back.contact.sum() > 0
    assert (back.label, back.motion, back.setup) == ("human", "a2", "s1")
    assert back.source == str(tmp_path / "s1")
    assert back.meta == {
        "date": "2024-03-01",
        "dynamic": True,
        "operator": "x",
        "start_from_time": -1,
        "reference_duration_multiplier_lower": None,
        "reference_duration_multiplier_upper": None,
        "contact_type": "soft",
        "motion_filename": "a2.csv",
        "setup": "s1",
    }
    assert back.equals(rec, atol=1e-9)


def test_round_trip_keeps_special_values(tmp_path):
    rec = random_recording(3)
    tau = rec.tau_J.copy()
    tau[0, :4] = [np.nan, np.inf, -np.inf, -0.0]
    tau[1, :3] = [5e-324, 1.7976931348623157e308, 1e-300]
    rec = dataclasses.replace(rec, tau_J=tau)
    back = read_recording(write_recording(rec, tmp_path / "r"))
    np.testing.assert_array_equal(back.tau_J, tau)
    assert np.signbit(back.tau_J[0, 3])


@pytest.mark.parametrize("precision", [1, 4, 9])
def test_round_trip_to_precision(tmp_path, precision):
    rec = random_recording(20)
    back = read_recording(write_recording(rec, tmp_path / "r", precision=precision))
    rounded = np.vectorize(lambda x: float(f"{x:.{precision}g}"))
    for name in SIGNALS:
        np.testing.assert_array_equal(getattr(back, name), rounded(getattr(rec, name)))
    assert np.max(np.abs(back.time - rec.time)) <= 0.5e-9 + 1e-10  # times are never rounded


@pytest.mark.parametrize("precision", [0, -1, 2.5, True, "3"])
def test_bad_precision(tmp_path, precision):
    with pytest.raises(ValueError, match="precision"):
        write_recording(random_recording(3), tmp_path / "r", precision=precision)


def test_times_are_ros_stamps_modulo_1e6(tmp_path):
    rec = random_recording(4, t0=1_686_000_123.0, sensor_time=[1_686_000_123.0075])
    folder = write_recording(rec, tmp_path / "r")
    lines = lines_of(folder)
    secs, nsecs = int(lines[3].split(": ")[1]), int(lines[4].split(": ")[1])
    assert lines[3] == f"    secs: {secs}" and secs == 1_686_000_123
    assert nsecs == round((rec.time[0] - secs) * 1e9)
    assert lines_of(folder, "true_label.csv")[1].startswith("1686000123,0.00")
    back = read_recording(folder)
    np.testing.assert_allclose(back.time, rec.time - 1_686_000_000, rtol=0, atol=1e-6)
    assert back.time[0] == 123 + nsecs / 1e9
    np.testing.assert_allclose(back.sensor_time, [123.0075], rtol=0, atol=1e-6)


def test_nanoseconds_round_and_carry(tmp_path):
    time = np.array([5.0, 5.9999999999, 6.0049999996, 6.01])
    rec = dataclasses.replace(random_recording(4), time=time)
    lines = lines_of(write_recording(rec, tmp_path / "r"))
    stamps = [(lines[k * BLOCK + 3], lines[k * BLOCK + 4]) for k in range(4)]
    assert stamps == [
        ("    secs: 5", "    nsecs: 0"),
        ("    secs: 6", "    nsecs: 0"),  # 5.9999999999 rounds up into the next second
        ("    secs: 6", "    nsecs: 5000000"),
        ("    secs: 6", "    nsecs: 10000000"),
    ]


def test_writer_refuses_what_it_cannot_write(tmp_path):
    rec = random_recording(3)
    with pytest.raises(ValueError, match=">= 0"):
        write_recording(dataclasses.replace(rec, time=rec.time - 1e7), tmp_path / "a")
    with pytest.raises(ValueError, match="same nanosecond"):
        write_recording(dataclasses.replace(rec, time=np.array([1.0, 1.0000000001, 2.0])),
                        tmp_path / "b")  # fmt: skip


def test_file_layout(written):
    rec, folder = written
    lines = lines_of(folder)
    assert len(lines) == 5 * BLOCK + 2  # 5 blocks, the closing line and the final newline
    assert lines[-2:] == ["is_fresh: True", ""]
    assert lines[0] == "header: "
    assert [lines[k * BLOCK] for k in range(1, 5)] == ["is_fresh: Trueheader: "] * 4
    for k in range(5):
        block = lines[k * BLOCK : (k + 1) * BLOCK]
        assert block[1] == f"  seq: {k}" and block[2] == "  stamp: "
        assert block[5] == "  frame_id: ''"
        keys = {i: block[i].split(":")[0] for i in (3, 4, 25, 26, 28, 29, 30, 31, 37)}
        assert keys == {3: "    secs", 4: "    nsecs", 25: "tau_J", 26: "tau_J_d", 28: "q",
                        29: "q_d", 30: "dq", 31: "dq_d", 37: "tau_ext_hat_filtered"}  # fmt: skip
        assert block[25] == "tau_J: [" + ", ".join(map(repr, rec.tau_J[k].tolist())) + "]"
        assert block[37].startswith("tau_ext_hat_filtered: [" + repr(float(rec.tau_ext[k, 0])))
        assert all(": " in line or line.endswith(":") for line in block[1:])
    csv = lines_of(folder, "true_label.csv")
    assert csv[0] == "time_sec,time_nsec,timestamp,DATA0"
    assert len(csv) == rec.sensor_time.size + 2
    first = float(rec.sensor_time[0])
    assert csv[1] == f"685000,{first - 685000!r},{first!r},1"


def test_only_the_listed_lines_are_read(written):
    rec, folder = written
    lines = lines_of(folder)
    for k in range(5):
        for i in set(range(1, BLOCK)) - {3, 4, 25, 26, 28, 29, 30, 31, 37}:
            lines[k * BLOCK + i] = "garbage: [not, a, number"
    save_lines(folder, lines)
    assert read_recording(folder).equals(rec, atol=1e-9)


@pytest.mark.parametrize("ending", ["is_fresh: True", "is_fresh: True\n", "", "\n\n"])
def test_file_may_end_with_or_without_the_closing_line(written, ending):
    rec, folder = written
    text = (folder / "all_data.txt").read_text()
    body = text[: text.rindex("is_fresh: True")]
    (folder / "all_data.txt").write_text(body + ending)
    assert read_recording(folder).equals(rec, atol=1e-9)


def test_many_chunks(tmp_path, monkeypatch):
    rec = random_recording(50, sensor_time=press(685_000.05, 0.1))
    folder = write_recording(rec, tmp_path / "r")
    monkeypatch.setattr(raw_reading, "_CHUNK_BYTES", 20_000)  # about 2.6 blocks per read
    back = read_recording(folder)
    for name in SIGNALS:
        np.testing.assert_array_equal(getattr(back, name), getattr(rec, name))
    lines = lines_of(folder)
    lines[41 * BLOCK + 29] = "q_d: [1.0, 2.0]"
    save_lines(folder, lines)
    with pytest.raises(RecordingFormatError) as info:
        read_recording(folder)
    assert info.value.line == 41 * BLOCK + 30


# ------------------------------------------------------------------------------ labels


@pytest.mark.parametrize("label", sorted(CONTACT_TYPES))
def test_label_maps_to_contact_type_and_back(tmp_path, label):
    folder = write_recording(random_recording(3, label=label), tmp_path / "r")
    meta = json.loads((folder / "meta.json").read_text())
    assert meta["contact_type"] == CONTACT_TYPES[label]
    assert LABELS[meta["contact_type"]] == label
    assert read_recording(folder).label == label


def test_label_maps_are_inverse():
    assert {v: k for k, v in LABELS.items()} == CONTACT_TYPES
    assert LABELS == {"soft": "human", "hard": "aluminium", "pvc_tube": "pvc"}


def test_unknown_label_needs_contact_type_in_meta(tmp_path):
    rec = random_recording(3, label="wood")
    with pytest.raises(ValueError, match="'wood' has no published contact_type"):
        write_recording(rec, tmp_path / "a")
    rec = random_recording(3, label="wood", meta={"contact_type": "hard"})
    assert read_recording(write_recording(rec, tmp_path / "b")).label == "aluminium"


def test_meta_contradicting_the_recording_is_refused(tmp_path):
    with pytest.raises(ValueError, match="contact_type 'hard'"):
        write_recording(random_recording(3, meta={"contact_type": "hard"}), tmp_path / "a")
    rec = random_recording(3, motion="a4", meta={"motion_filename": "b11.csv"})
    with pytest.raises(ValueError, match=r"'b11\.csv' is not of motion 'a4'"):
        write_recording(rec, tmp_path / "b")


def test_motion_and_setup(tmp_path):
    rec = random_recording(3, motion="b11", meta={"motion_filename": "b11.json"})
    folder = write_recording(rec, tmp_path / "setup5")
    back = read_recording(folder)
    assert back.motion == "b11" and back.meta["motion_filename"] == "b11.json"
    assert back.setup == "setup5" and back.meta["setup"] is None  # no setup: the folder's name
    meta = json.loads((folder / "meta.json").read_text())
    meta["motion_filename"] = None
    meta["setup"] = "placement 2"
    (folder / "meta.json").write_text(json.dumps(meta))
    back = read_recording(folder)
    assert back.motion is None and back.setup == "placement 2"


def test_published_meta_without_optional_keys(written):
    _, folder = written
    (folder / "meta.json").write_text('{"contact_type": "hard"}')
    back = read_recording(folder)
    assert (back.label, back.motion, back.setup, back.meta) == (
        "aluminium", None, "setup3", {"contact_type": "hard"}
    )  # fmt: skip


def test_header_only_true_label_means_no_contact(written):
    _, folder = written
    (folder / "true_label.csv").write_text("time_sec,time_nsec,timestamp,DATA0\n")
    back = read_recording(folder)
    assert back.sensor_time.size == 0 and not back.contact.any()


# ----------------------------------------------------------------------------- dataset


def test_read_dataset(tmp_path):
    def put(subset, name, seed):
        write_recording(random_recording(3, seed=seed, setup=name), tmp_path / subset / name)

    for name, seed in [("s2", 1), ("s10", 2), ("s1", 3), ("_ignore", 4)]:
        put("rawData", name, seed)
    for name, seed in [("t1", 5), ("_ignore", 6)]:
        put("testData", name, seed)
    for name, seed in [("o2", 7), ("o1", 8), ("_ignore", 9)]:
        put("testData/online", name, seed)
    write_recording(random_recording(3), tmp_path / "rawData" / "_ignore" / "nested")

    train = read_dataset(tmp_path)
    assert [r.setup for r in train] == ["s1", "s10", "s2"]
    assert [r.source for r in train] == [str(tmp_path / "rawData" / n) for n in ("s1", "s10", "s2")]
    assert train[0].equals(random_recording(3, seed=3, setup="s1"), atol=1e-9)
    assert [r.setup for r in read_dataset(tmp_path, "testData")] == ["t1"]
    assert [r.setup for r in read_dataset(tmp_path, subset="testData/online")] == ["o1", "o2"]
    assert [r.setup for r in read_dataset(str(tmp_path))] == ["s1", "s10", "s2"]


@pytest.mark.parametrize("subset", ["raw", "testData/", "online", None])
def test_read_dataset_checks_subset(tmp_path, subset):
    with pytest.raises(ValueError, match="subset must be one of"):
        read_dataset(tmp_path, subset)


def test_read_dataset_missing_subset_and_stray_files(tmp_path):
    with pytest.raises(RecordingFormatError, match="does not exist") as info:
        read_dataset(tmp_path, "testData")
    assert info.value.path == tmp_path / "testData"
    write_recording(random_recording(3), tmp_path / "rawData" / "s1")
    (tmp_path / "rawData" / "notes.txt").write_text("x")
    with pytest.raises(RecordingFormatError, match="found a file") as info:
        read_dataset(tmp_path)
    assert info.value.path == tmp_path / "rawData" / "notes.txt"
    (tmp_path / "rawData" / "notes.txt").unlink()
    (tmp_path / "rawData" / "s0").mkdir()
    with pytest.raises(RecordingFormatError, match=r"missing meta\.json") as info:
        read_dataset(tmp_path)
    assert info.value.path == tmp_path / "rawData" / "s0" / "meta.json"


# -------------------------------------------------------------------------- bad files


def check_error(folder, name, line, match):
    with pytest.raises(RecordingFormatError, match=match) as info:
        read_recording(folder)
    assert info.value.path == folder / name
    assert info.value.line == line
    assert str(info.value).startswith(str(folder / name) + (f", line {line}:" if line else ":"))
    return info.value


def test_error_names_file_and_line():
    err = RecordingFormatError("a/all_data.txt", 27, "bad")
    assert isinstance(err, ValueError)
    assert str(err) == "a/all_data.txt, line 27: bad"
    again = pickle.loads(pickle.dumps(err))
    assert (str(again), again.path, again.line, again.message) == (str(err), err.path, 27, "bad")
    assert str(RecordingFormatError("a/meta.json", None, "bad")) == "a/meta.json: bad"


@pytest.mark.parametrize("name", ["all_data.txt", "true_label.csv", "meta.json"])
def test_missing_file(written, name):
    _, folder = written
    (folder / name).unlink()
    check_error(folder, name, None, f"missing {re.escape(name)}")


def test_missing_folder(tmp_path):
    with pytest.raises(RecordingFormatError, match="does not exist") as info:
        read_recording(tmp_path / "nope")
    assert info.value.path == tmp_path / "nope" and info.value.line is None


def edit_line(folder, line, new):
    lines = lines_of(folder)
    lines[line - 1] = new(lines[line - 1]) if callable(new) else new
    save_lines(folder, lines)


# (1-based line, replacement, expected message) in the fixture's 5-block file
BAD_LINES = [
    (2 * BLOCK + 26, "tau_X: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]", "starting with 'tau_J: \\['"),
    (2 * BLOCK + 27, "tau_J: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]", "starting with 'tau_J_d: \\['"),
    (BLOCK + 29, "q: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]", "expected 7 comma-separated numbers in q"),
    (BLOCK + 29, "q: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]", "in q, got 8"),
    (BLOCK + 29, "q: [1.0 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]", "value 1 of q, got '1.0 2.0'"),
    (3 * BLOCK + 31, "dq: [1.0, 2.0, abc, 4.0, 5.0, 6.0, 7.0]", "value 3 of dq, got ' abc'"),
    (3 * BLOCK + 31, "dq: [1.0, 2.0, , 4.0, 5.0, 6.0, 7.0]", "value 3 of dq, got ' '"),
    (3 * BLOCK + 31, "dq: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0,]", "got 8"),
    (3 * BLOCK + 31, "dq: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0", "dq to end with '\\]'"),
    (3 * BLOCK + 31, "dq: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0] ", "dq to end with '\\]'"),
    (3 * BLOCK + 31, "dq: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0x7]", "value 7 of dq, got ' 0x7'"),
    (3 * BLOCK + 31, "dq: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 1_0]", "value 7 of dq"),
    (3 * BLOCK + 31, "dq: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 1e]", "value 7 of dq"),
    (3 * BLOCK + 31, "dq: [1.0,\t2.0, 3.0, 4.0, 5.0, 6.0, 7.0]", "value 2 of dq"),
    (4 * BLOCK + 38, "tau_ext_hat_filtered: []", "numbers in tau_ext_hat_filtered, got 1"),
    (4 * BLOCK + 38, "", "starting with 'tau_ext_hat_filtered: \\['"),
    (4, "    secs: 12.5", "secs to be an integer"),
    (4, "    secs: -3", "secs to be an integer"),
    (4, "    secs: 1234567890123456789", "secs to be an integer of 1 to 18 digits"),
    (BLOCK + 5, "    nsecs:", "starting with '    nsecs: '"),
    (BLOCK + 5, "    nsecs: ", "nsecs to be an integer"),
    (BLOCK + 4, "  secs: 685000", "starting with '    secs: '"),
]  # fmt: skip


@pytest.mark.parametrize(("line", "new", "match"), BAD_LINES)
def test_malformed_line(written, line, new, match):
    _, folder = written
    edit_line(folder, line, new)
    check_error(folder, "all_data.txt", line, match)


FLOAT_LINES = {26: "tau_J", 27: "tau_J_d", 29: "q", 30: "q_d", 31: "dq", 32: "dq_d",
               38: "tau_ext"}  # fmt: skip
NUMBER = st.floats(allow_nan=True).map(repr)
FIELD = st.one_of(NUMBER, st.text(alphabet=" 0123456789.eE+-naifINFty_x\t[]", max_size=8))


@settings(max_examples=150, deadline=None)
@given(
    offset=st.sampled_from(sorted(FLOAT_LINES)),
    fields=st.one_of(st.lists(NUMBER, min_size=7, max_size=7), st.lists(FIELD, max_size=9)),
    separator=st.sampled_from([", ", ",", " ,"]),
    closing=st.sampled_from(["]", "]", "]", "", "] ", "]]"]),
)
def test_fast_parser_agrees_with_the_line_checker(tmp_path_factory, offset, fields, separator,
                                                  closing):  # fmt: skip
    """A mutated float line is read as Python reads it, or refused at that very line."""
    folder = tmp_path_factory.mktemp("fuzz")
    rec = random_recording(3)
    write_recording(rec, folder)
    line = BLOCK + offset  # 1-based, in the second block
    lines = lines_of(folder)
    key = lines[line - 1].split(": [")[0]
    body = separator.join(fields) + closing
    edit_line(folder, line, f"{key}: [{body}")
    problem = raw_reading._line_error(f"{key}: [{body}".encode(), f"{key}: [".encode(), offset - 1)
    event("valid" if problem is None else "refused")
    if problem is None:
        back = read_recording(folder)
        expected = [float(v) for v in body[:-1].split(",")]
        np.testing.assert_array_equal(getattr(back, FLOAT_LINES[offset])[1], expected)
    else:
        with pytest.raises(RecordingFormatError) as info:
            read_recording(folder)
        assert (info.value.line, info.value.message) == (line, problem)


def test_first_malformed_line_is_reported(written):
    _, folder = written
    edit_line(folder, 3 * BLOCK + 38, "tau_ext_hat_filtered: [x]")
    edit_line(folder, 3 * BLOCK + 26, lambda s: s.replace(",", ";", 1))
    edit_line(folder, 4 * BLOCK + 4, "    secs: x")
    check_error(folder, "all_data.txt", 3 * BLOCK + 26, "in tau_J, got 6")


def test_extra_line_shifts_the_blocks(written):
    _, folder = written
    lines = lines_of(folder)
    lines.insert(BLOCK + 50, "extra: 1")
    save_lines(folder, lines)
    check_error(folder, "all_data.txt", 2 * BLOCK + 4, "starting with '    secs: '")


@pytest.mark.parametrize("keep", [1, 38, BLOCK - 1])
def test_truncated_last_block(written, keep):
    _, folder = written
    lines = lines_of(folder)[: 4 * BLOCK + keep]
    save_lines(folder, [*lines, ""])
    err = check_error(folder, "all_data.txt", 4 * BLOCK + 1, "truncated last block")
    assert f"{4 * BLOCK + keep} lines, not a whole number of 130-line blocks" in err.message
    assert f"only {keep} lines" in err.message


def test_file_of_less_than_one_block(written):
    _, folder = written
    save_lines(folder, lines_of(folder)[:100])
    check_error(folder, "all_data.txt", 1, "truncated last block")


def test_file_without_line_breaks(written, monkeypatch):
    _, folder = written
    monkeypatch.setattr(raw_reading, "_CHUNK_BYTES", 20_000)
    (folder / "all_data.txt").write_bytes(b"x" * 50_000)
    check_error(folder, "all_data.txt", 1, "no complete 130-line block")


@pytest.mark.parametrize("text", ["", "\n", "is_fresh: True\n"])
def test_no_messages(written, text):
    _, folder = written
    (folder / "all_data.txt").write_text(text)
    check_error(folder, "all_data.txt", None, "no RobotState messages")


def test_nsecs_out_of_range(written):
    _, folder = written
    edit_line(folder, 2 * BLOCK + 5, "    nsecs: 1000000000")
    check_error(folder, "all_data.txt", 2 * BLOCK + 5, "nsecs must be below 1e9")


def test_time_must_increase(written):
    _, folder = written
    edit_line(folder, 3 * BLOCK + 4, "    secs: 684999")
    check_error(folder, "all_data.txt", 3 * BLOCK + 4, "time must increase: message 4")


def test_not_utf8(written):
    _, folder = written
    (folder / "true_label.csv").write_bytes(b"time_sec,time_nsec,timestamp,DATA0\n1,0.5,\xff,1\n")
    check_error(folder, "true_label.csv", 2, "not UTF-8")


CSV_HEADER = "time_sec,time_nsec,timestamp,DATA0"
BAD_CSV = [
    ("", 1, "empty file; expected the header 'time_sec,time_nsec,timestamp,DATA0'"),
    ("time_sec,time_nsec,timestamp\n", 1, "expected the header"),
    ("time,time_nsec,timestamp,DATA0\n", 1, "got 'time,time_nsec,timestamp,DATA0'"),
    (f"{CSV_HEADER}\n685000,0.1,685000.1,1\n685000,0.2,685000.2\n", 3, "expected 4 fields, got 3"),
    (f"{CSV_HEADER}\n685000,0.1,685000.1,1\n\n685000,0.2,685000.2,1\n", 3, "got 0"),
    (f"{CSV_HEADER}\n685000,abc,685000.1,1\n", 2, "time_nsec must be a number, got 'abc'"),
    (f"{CSV_HEADER}\n685000,0.1,685000.1,\n", 2, "DATA0 must be a number, got ''"),
    (f"{CSV_HEADER}\n685000,0.1,685000.1,1\nx,0.1,685000.1,1\n", 3, "time_sec must be a number"),
    (f"{CSV_HEADER}\n685000,123456789,685000.1,1\n", 2, "fraction of a second in \\[0, 1\\)"),
    (f"{CSV_HEADER}\n685000,1.0,685000.1,1\n", 2, "fraction of a second"),
    (f"{CSV_HEADER}\n685000,0.2,685000.2,1\n685000,0.1,685000.1,1\n", 3, "earlier than"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "line", "match"), BAD_CSV)
def test_malformed_true_label(written, text, line, match):
    _, folder = written
    (folder / "true_label.csv").write_text(text)
    check_error(folder, "true_label.csv", line, match)


def test_true_label_times_and_line_endings(written):
    _, folder = written
    (folder / "true_label.csv").write_bytes(
        f"{CSV_HEADER}\r\n1686000001,0.25,1686000001.25,1\r\n1686000001,0.5,x1,1\r\n".encode()
    )
    with pytest.raises(RecordingFormatError, match="timestamp must be a number") as info:
        read_recording(folder)
    assert info.value.line == 3
    (folder / "true_label.csv").write_text(f"{CSV_HEADER}\n1686000001,0.25,1686000001.25,1\n")
    np.testing.assert_array_equal(read_recording(folder).sensor_time, [1.25])


BAD_META = [
    ('{"contact_type": "soft",\n "date": }', 2, "malformed JSON"),
    ("[1, 2]", 1, "expected a JSON object, got list"),
    ('{"date": "x"}', None, "missing key 'contact_type'"),
    ('{\n"date": "x",\n"contact_type": "metal"}', 3, "unknown contact_type 'metal'"),
    ('{"contact_type": "soft",\n"start_from_time": "10"}', 2, "start_from_time must be -1"),
    ('{"contact_type": "soft", "start_from_time": -2}', 1, "start_from_time must be -1"),
    ('{"contact_type": "soft", "start_from_time": true}', 1, "start_from_time must be -1"),
    ('{"contact_type": "soft",\n\n"reference_duration_multiplier_lower": "0.8"}', 3,
     "reference_duration_multiplier_lower must be null or a number"),
    ('{"contact_type": "soft", "reference_duration_multiplier_upper": -1}', 1,
     "reference_duration_multiplier_upper must be null"),
    ('{"contact_type": "soft", "motion_filename": 3}', 1, "motion_filename must be null or"),
    ('{"contact_type": "soft", "setup": ""}', 1, "setup must be null or a non-empty string"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "line", "match"), BAD_META)
def test_malformed_meta(written, text, line, match):
    _, folder = written
    (folder / "meta.json").write_text(text)
    check_error(folder, "meta.json", line, match)


@pytest.mark.parametrize("module", [raw_reading, raw_writing], ids=["reading", "writing"])
def test_docstring_examples(module):
    assert doctest.testmod(module, raise_on_error=False).failed == 0
