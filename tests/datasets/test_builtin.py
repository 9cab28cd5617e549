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
    OTHER_MUJOCO_MIN_CORRELATION,
    REGENERATION_TOLERANCE,
    SEED,
    SPLITS,
    panda_contacts_info,
)
from skcontact.datasets.simulated import simulation_platform


@pytest.fixture(scope="module")
def splits():
    return load_panda_contacts("train"), load_panda_contacts("test")


@pytest.fixture(scope="module")
def benchmark():
    return load_panda_contacts("benchmark")


def test_paper_proportions(splits):
    train, test = splits
    # 3 contacts per recording, as the paper kept of each of its 85 + 40 recordings
    assert train.X.shape == (255, 21, 100) and test.X.shape == (120, 21, 100)
    assert train.X.dtype == np.float32 and np.all(np.isfinite(train.X))
    assert len(np.unique(train.groups)) == 85 and len(np.unique(test.groups)) == 40
    for part in splits:
        per_recording = np.bincount(part.groups)
        assert per_recording.max() == 3 and per_recording.min() >= 1
        assert len(part.dropped) > 0 and set(part.dropped["recording"]) <= set(part.groups)
    assert train.meta["label"].value_counts().to_dict() == {"aluminium": 87, "human": 84,
                                                            "pvc": 84}
    assert test.meta["label"].value_counts().to_dict() == {"pvc": 42, "aluminium": 39,
                                                           "human": 39}
    for part in splits:
        assert set(part.y) == {"aluminium", "human", "pvc"}
        assert set(part.meta["motion"]) == {"a2", "a4", "b11", "c3", "c4"}
        # each recording touches one object
        assert part.meta.groupby("recording")["label"].nunique().max() == 1
    # test placements differ from training placements
    assert not set(train.meta["setup"]) & set(test.meta["setup"])
    assert train.onset_index == 40 and train.channel_names[0] == "tau_J_1"


@pytest.mark.parametrize("split", ["train", "test", "benchmark"])
def test_no_recording_bounces(splits, benchmark, split):
    """One sensor contact per pass, none of them a short bounce (data set version 2: the
    arm bounced off the aluminium profile on every forearm pass, and the duration rule
    then kept the 3-35 ms bounces and dropped the sustained pushes)."""
    contacts = {"train": splits[0], "test": splits[1], "benchmark": benchmark}[split]
    every = np.concatenate([contacts.meta["recording"], contacts.dropped["recording"]])
    assert set(np.bincount(every.astype(int))) == {4}  # 4 passes, 4 sensor contacts
    assert contacts.meta["duration"].min() > 0.1 and contacts.dropped["duration"].min() > 0.1
    assert set(np.bincount(contacts.groups)) == {3}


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


@pytest.mark.parametrize(("split", "recording"), [("test", 7), ("benchmark", 123)])
def test_a_shipped_recording_regenerates(splits, benchmark, split, recording):
    """Bit for bit on the platform the files record; within the stated rounding tolerance
    on another NumPy or CPU, or MuJoCo patch release; the same contacts, closely correlated,
    under another MuJoCo minor version (its physics differs: CI resolves the newest)."""
    pytest.importorskip("mujoco")
    from skcontact.simulation import plan_split, simulate_recording

    shipped_set = splits[1] if split == "test" else benchmark
    info = panda_contacts_info(split)
    plan = plan_split(split, random_state=info["seed"])
    regenerated = extract_contacts([simulate_recording(**plan[recording])])
    shipped = shipped_set.X[shipped_set.groups == recording]
    assert regenerated.y.tolist() == shipped_set.y[shipped_set.groups == recording].tolist()
    assert regenerated.X.shape == shipped.shape
    shipped_meta = shipped_set.meta[shipped_set.groups == recording]
    np.testing.assert_allclose(regenerated.meta["onset_time"], shipped_meta["onset_time"],
                               atol=1.01 / 200)  # within a sample at 200 Hz
    platform = simulation_platform()
    recorded = {key: info[key] for key in platform}
    minor = [v["mujoco_version"].split(".")[:2] for v in (platform, recorded)]
    if platform == recorded:
        assert np.array_equal(regenerated.X, shipped)
    elif minor[0] == minor[1]:
        scale = np.abs(shipped).max(axis=(0, 2), keepdims=True)
        assert np.all(np.abs(regenerated.X - shipped) <= REGENERATION_TOLERANCE * scale)
    else:
        for channel in range(shipped.shape[1]):
            r = np.corrcoef(regenerated.X[:, channel].ravel(), shipped[:, channel].ravel())
            assert r[0, 1] >= OTHER_MUJOCO_MIN_CORRELATION, shipped_set.channel_names[channel]


def test_the_benchmark_split_is_large_balanced_and_on_other_placements(splits, benchmark):
    assert len(np.unique(benchmark.groups)) >= 300 and len(benchmark) >= 800
    assert benchmark.X.shape[1:] == (21, 100) and np.all(np.isfinite(benchmark.X))
    recordings = benchmark.meta.groupby("recording")[["label", "motion"]].first()
    assert set(recordings["label"].value_counts()) == {100}  # 100 recordings per class
    assert set(recordings["motion"].value_counts()) == {60}  # 20 setups x 3 classes
    counts = benchmark.meta["label"].value_counts()
    assert set(counts.index) == {"aluminium", "human", "pvc"} and counts.min() >= 250
    # placements in neither the training nor the test split, by name and by value
    setups = set(benchmark.meta["setup"])
    assert all(name.startswith("bm") for name in setups)
    assert not setups & (set(splits[0].meta["setup"]) | set(splits[1].meta["setup"]))


def test_the_benchmark_catalogue_is_disjoint_from_the_others():
    pytest.importorskip("mujoco")
    from skcontact.simulation import CATALOGUE, MOTIONS, catalogue

    for motion in MOTIONS:
        rows = CATALOGUE["benchmark"][motion]
        assert len(rows) == len(set(rows)) == 20
        assert not set(rows) & (set(CATALOGUE["train"][motion]) | set(CATALOGUE["test"][motion]))
        names = [set(catalogue(motion, split)) for split in CATALOGUE]
        assert sum(len(n) for n in names) == len(set().union(*names))  # no name twice
        assert not set().union(*names) & set(MOTIONS)  # no setup named like a motion


def test_the_benchmark_plan():
    pytest.importorskip("mujoco")
    from skcontact.simulation import MOTIONS, plan_split

    plan = plan_split("benchmark", SEED)
    assert len(plan) == 300 and plan == plan_split("benchmark", SEED)
    cells = {(p["motion"], p["setup"], p["label"]) for p in plan}
    assert len(cells) == 300  # every benchmark setup with every class, once
    assert {p["motion"] for p in plan} == set(MOTIONS)
    seeds = {p["random_state"] for p in plan}
    others = {p["random_state"] for split in ("train", "test") for p in plan_split(split, SEED)}
    assert len(seeds) == 300 and not seeds & others  # its own stream
    # shuffled: the labels neither come sorted nor cycle in the order of the plan
    labels = [p["label"] for p in plan]
    assert labels != sorted(labels) and labels != labels[:3] * 100


def test_one_split_builds_alone(tmp_path, monkeypatch):
    """``--split`` builds only the named split (the simulation itself is stubbed here)."""
    from skcontact.datasets import simulated

    built = []
    monkeypatch.setattr(
        simulated, "build_panda_contacts",
        lambda out, *, splits, n_jobs: built.append(splits) or [_tiny_file(tmp_path)],
    )
    assert simulated.main(["--split", "benchmark", "--out", str(tmp_path)]) == 0
    assert built == [["benchmark"]]
    built.clear()
    simulated.main(["--out", str(tmp_path)])
    assert built == [[split] for split in SPLITS]
    with pytest.raises(SystemExit):
        simulated.main(["--split", "validation"])
    with pytest.raises(SystemExit):
        simulated.main(["--spl", "test"])  # no abbreviated options


def _tiny_file(folder):
    path = folder / "tiny.npz"
    path.write_bytes(b"x")
    return path


def test_build_rejects_unknown_splits(tmp_path):
    from skcontact.datasets.simulated import build_panda_contacts

    with pytest.raises(ValueError, match="split must be one of"):
        build_panda_contacts(tmp_path, splits=["validation"])
    with pytest.raises(ValueError, match="splits must name at least one"):
        build_panda_contacts(tmp_path, splits=[])


def test_the_files_record_how_they_were_made():
    for split in ("train", "test", "benchmark"):
        info = panda_contacts_info(split)
        assert info["split"] == split and info["version"] == DATASET_VERSION
        assert info["seed"] == SEED and info["features"] == ["tau_J", "e", "de"]
        assert {"mujoco_version", "numpy_version", "cpu"} <= set(info)
        assert info["mujoco_version"].split(".")[0].isdigit()


@pytest.mark.parametrize("split", ["train", "test", "benchmark"])
def test_group_k_fold_keeps_every_class_in_every_training_fold(splits, benchmark, split):
    """Recordings are not numbered by a cycle of the labels (GroupKFold(3) then held all
    recordings of one class in one fold, and every training fold missed a class)."""
    contacts = {"train": splits[0], "test": splits[1], "benchmark": benchmark}[split]
    classes = set(contacts.y)
    for k in range(2, 11):
        for train, _ in GroupKFold(k).split(contacts.X, contacts.y, contacts.groups):
            assert set(contacts.y[train]) == classes, f"GroupKFold({k})"
