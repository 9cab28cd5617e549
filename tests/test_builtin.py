"""The built-in data set: shape, proportions, determinism and regeneration."""

import numpy as np
import pytest
from sklearn.model_selection import GroupKFold

from skcontact.datasets import (
    ContactSet,
    extract_contacts,
    load_panda_contacts,
    read_contact_set,
    write_contact_set,
)
from skcontact.datasets.builtin import (
    DATASET_VERSION,
    REGENERATION_TOLERANCE,
    SEED,
    panda_contacts_info,
    simulation_platform,
)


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


def test_a_shipped_recording_regenerates(splits):
    """Bit for bit on the platform the files record; within the stated tolerance elsewhere
    (another MuJoCo, NumPy or CPU rounds differently: CI resolves the newest versions)."""
    pytest.importorskip("mujoco")
    from skcontact.simulation import plan_split, simulate_recording

    test = splits[1]
    info = panda_contacts_info("test")
    plan = plan_split("test", random_state=info["seed"])
    recording = 7
    regenerated = extract_contacts([simulate_recording(**plan[recording])])
    shipped = test.X[test.groups == recording]
    assert regenerated.y.tolist() == test.y[test.groups == recording].tolist()
    assert regenerated.X.shape == shipped.shape
    recorded = {key: info[key] for key in simulation_platform()}
    if simulation_platform() == recorded:
        assert np.array_equal(regenerated.X, shipped)
    else:
        scale = np.abs(shipped).max(axis=(0, 2), keepdims=True)
        assert np.all(np.abs(regenerated.X - shipped) <= REGENERATION_TOLERANCE * scale)


def test_the_files_record_how_they_were_made():
    for split in ("train", "test"):
        info = panda_contacts_info(split)
        assert info["split"] == split and info["version"] == DATASET_VERSION
        assert info["seed"] == SEED and info["features"] == ["tau_J", "e", "de"]
        assert {"mujoco_version", "numpy_version", "cpu"} <= set(info)
        assert info["mujoco_version"].split(".")[0].isdigit()


@pytest.mark.parametrize("split", ["train", "test"])
def test_group_k_fold_keeps_every_class_in_every_training_fold(splits, split):
    """Recordings are not numbered by a cycle of the labels (GroupKFold(3) then held all
    recordings of one class in one fold, and every training fold missed a class)."""
    contacts = splits[0] if split == "train" else splits[1]
    classes = set(contacts.y)
    for k in range(2, 11):
        for train, _ in GroupKFold(k).split(contacts.X, contacts.y, contacts.groups):
            assert set(contacts.y[train]) == classes, f"GroupKFold({k})"
