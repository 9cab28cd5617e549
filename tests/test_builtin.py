"""The built-in data set: shape, proportions, determinism and regeneration."""

import numpy as np
import pytest

from skcontact.datasets import (
    ContactSet,
    extract_contacts,
    load_panda_contacts,
    read_contact_set,
    write_contact_set,
)
from skcontact.datasets.builtin import SEED


@pytest.fixture(scope="module")
def splits():
    return load_panda_contacts("train"), load_panda_contacts("test")


def test_paper_proportions(splits):
    train, test = splits
    # 3 contacts per recording but where the paper's duration rule drops one (as in the
    # paper's own set: 253-254 of 255 usable)
    assert train.X.shape == (253, 21, 100) and test.X.shape == (119, 21, 100)
    assert train.X.dtype == np.float32 and np.all(np.isfinite(train.X))
    assert len(np.unique(train.groups)) == 85 and len(np.unique(test.groups)) == 40
    for part in splits:
        per_recording = np.bincount(part.groups)
        assert per_recording.max() == 3 and per_recording.min() >= 1
        assert len(part.dropped) > 0 and set(part.dropped["recording"]) <= set(part.groups)
    for part in splits:
        assert set(part.y) == {"aluminium", "human", "pvc"}
        assert set(part.meta["motion"]) == {"a2", "a4", "b11", "c3", "c4"}
        # each recording touches one object
        assert part.meta.groupby("recording")["label"].nunique().max() == 1
    # test placements differ from training placements
    assert not set(train.meta["setup"]) & set(test.meta["setup"])
    assert train.onset_index == 40 and train.channel_names[0] == "tau_J_1"


def test_loading_is_deterministic_and_unknown_split_is_rejected(splits):
    again = load_panda_contacts("train")
    assert np.array_equal(again.X, splits[0].X) and again.meta.equals(splits[0].meta)
    with pytest.raises(ValueError, match="split must be one of"):
        load_panda_contacts("validation")


def test_contact_set_files_round_trip(tmp_path, splits):
    path = write_contact_set(splits[1], tmp_path / "test.npz", version=1)
    back = read_contact_set(path)
    assert np.array_equal(back.X, splits[1].X)
    assert back.meta.equals(splits[1].meta) and back.dropped.equals(splits[1].dropped)
    assert isinstance(back, ContactSet) and back.features == splits[1].features
    assert not (tmp_path / "test.npz.tmp").exists()


def test_bad_contact_set_file(tmp_path):
    path = tmp_path / "broken.npz"
    path.write_bytes(b"not a zip file")
    with pytest.raises(ValueError, match="broken.npz is not a readable contact-set file"):
        read_contact_set(path)


def test_a_shipped_recording_regenerates_bit_for_bit(splits):
    pytest.importorskip("mujoco")
    from skcontact.simulation import plan_split, simulate_recording

    test = splits[1]
    plan = plan_split("test", random_state=SEED)
    recording = 7
    regenerated = extract_contacts([simulate_recording(**plan[recording])])
    shipped = test.X[test.groups == recording]
    assert np.array_equal(regenerated.X, shipped)
    assert regenerated.y.tolist() == test.y[test.groups == recording].tolist()
