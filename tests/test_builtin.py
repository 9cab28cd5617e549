"""The built-in data set: shape, proportions, determinism and regeneration."""

import numpy as np
import pytest

from skcontact.datasets import (
    ContactSet,
    load_panda_contacts,
    read_contact_set,
    write_contact_set,
)


@pytest.fixture(scope="module")
def splits():
    return load_panda_contacts("train"), load_panda_contacts("test")


def test_paper_proportions(splits):
    train, test = splits
    assert train.X.shape == (255, 21, 100) and test.X.shape == (120, 21, 100)
    assert train.X.dtype == np.float32 and np.all(np.isfinite(train.X))
    assert len(np.unique(train.groups)) == 85 and len(np.unique(test.groups)) == 40
    assert np.all(np.bincount(train.groups) == 3) and np.all(np.bincount(test.groups) == 3)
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
