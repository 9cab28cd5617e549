"""Labels files (skcontact.datasets.labels): the CSV of contact onsets, ends and labels that
stands in for a contact-sensor topic, its sensor rows, and the run's label."""

import numpy as np
import pytest

from skcontact.datasets import RosbagError, RosbagNotFoundError, read_labels
from skcontact.datasets.labels import LABEL_ROW_STEP, run_label, sensor_rows


def write(tmp_path, text, name="labels.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_the_columns_are_read_and_others_ignored(tmp_path):
    path = write(tmp_path, "note,onset,end,label\nx,1.5,1.75,human\ny,4.0,4.0, human \n")
    onset, end, labels = read_labels(path)
    assert onset.tolist() == [1.5, 4.0] and end.tolist() == [1.75, 4.0]
    assert labels == ["human", "human"]  # stripped
    onset, end, labels = read_labels(write(tmp_path, "onset\n2.0\n1.0\n"))
    assert onset.tolist() == [2.0, 1.0] and end is None and labels == []


@pytest.mark.parametrize(("text", "match"), [
    ("end,label\n1.0,human\n", "needs a header with an 'onset' column"),
    ("onset,end\n", "needs a header with an 'onset' column"),  # no row
    ("onset,end\n1.0,soon\n", "column 'end' must hold numbers"),
    ("onset\n1.0\nlater\n", "column 'onset' must hold numbers"),
    ("onset\nnan\n", "onsets must be finite"),
    ("onset,end\n2.0,1.5\n", "each end at or after its onset"),
])
def test_a_malformed_file_is_a_one_line_error_naming_it(tmp_path, text, match):
    path = write(tmp_path, text)
    with pytest.raises(RosbagError, match=match) as info:
        read_labels(path)
    assert info.value.path == path and "\n" not in str(info.value)


def test_a_missing_or_binary_file(tmp_path):
    with pytest.raises(RosbagNotFoundError, match="no such labels file") as info:
        read_labels(tmp_path / "none.csv")
    assert isinstance(info.value, FileNotFoundError)
    binary = tmp_path / "labels.csv"
    binary.write_bytes(b"onset\n\xff\xfe1.0\n")
    with pytest.raises(RosbagError, match="not a CSV text file"):
        read_labels(binary)


def test_sensor_rows_cover_each_span_every_millisecond():
    rows = sensor_rows(np.array([2.0, 1.0]), np.array([2.01, 1.0]))
    assert rows[0] == 1.0 and rows.size == 1 + 11  # an empty span is one row, its onset
    span = rows[1:]
    assert span[0] == 2.0 and span[-1] == 2.01
    assert np.allclose(np.diff(span), LABEL_ROW_STEP)
    assert np.all(np.diff(rows) > 0)
    assert sensor_rows(np.array([3.0, 1.0]), None).tolist() == [1.0, 3.0]
    assert sensor_rows(np.empty(0), np.empty(0)).size == 0


def test_the_run_label_comes_from_the_caller_or_the_one_label_of_the_file():
    assert run_label("pvc", None, []) == "pvc"
    assert run_label(None, "l.csv", ["human", "", "human"]) == "human"
    assert run_label("human", "l.csv", ["human"]) == "human"
    with pytest.raises(ValueError, match="label is required") as info:
        run_label(None, None, [])
    assert "several" not in str(info.value)
    with pytest.raises(ValueError, match=r"several: \['human', 'pvc'\]"):
        run_label(None, "l.csv", ["human", "pvc"])
    with pytest.raises(ValueError, match="non-empty string"):
        run_label("", None, [])
    with pytest.raises(RosbagError, match=r"gives \['human'\], but label='pvc'") as info:
        run_label("pvc", "l.csv", ["human"])
    assert str(info.value.path) == "l.csv"
