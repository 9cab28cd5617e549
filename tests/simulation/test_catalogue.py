"""Tests of skcontact.simulation.catalogue: the frozen setups as package data."""

import hashlib
import json

import pytest

pytest.importorskip("mujoco")

from skcontact.simulation import CATALOGUE, MOTIONS, Setup, catalogue
from skcontact.simulation.catalogue import CATALOGUE_FILE, read_catalogue

#: sha256 of ``repr`` of the catalogue as it was frozen in the source (a dict of tuples), the
#: numbers the shipped recordings were drawn from: the JSON file must give the very same.
FROZEN_SHA256 = "0cbc1f0c7a594f340797a4a77829d9324c8d290c5a0cf36eec88d9679fe04a7c"


def test_the_shipped_catalogue_is_the_frozen_one():
    assert hashlib.sha256(repr(CATALOGUE).encode()).hexdigest() == FROZEN_SHA256
    assert read_catalogue() == CATALOGUE
    sizes = {split: sum(len(rows) for rows in motions.values())
             for split, motions in CATALOGUE.items()}
    assert sizes == {"train": 25, "test": 20, "benchmark": 100}
    for motions in CATALOGUE.values():
        assert sorted(motions) == sorted(MOTIONS)
        for motion, rows in motions.items():
            assert isinstance(rows, tuple)
            for row in rows:
                assert isinstance(row, tuple) and row[0] in MOTIONS[motion].geoms
                assert all(isinstance(v, float) for v in row[1:]) and len(row) == 6


def test_a_catalogue_file_reads_back_the_floats_written(tmp_path):
    rows = {"train": {"a2": [["link5_c0", 0.1, 1 / 3, -0.0, 1e-17, 0.333]]}}
    path = tmp_path / "catalogue.json"
    path.write_text(json.dumps(rows))
    read = read_catalogue(path)
    assert read == {"train": {"a2": (("link5_c0", 0.1, 1 / 3, -0.0, 1e-17, 0.333),)}}
    assert str(read["train"]["a2"][0][3]) == "-0.0"
    assert CATALOGUE_FILE.name == "catalogue.json" and CATALOGUE_FILE.is_file()


def test_named_setups_come_from_the_catalogue():
    setups = catalogue("c4", "benchmark")
    assert list(setups)[:3] == ["bm1", "bm2", "bm3"] and len(setups) == 20
    assert setups["bm3"] == Setup(*CATALOGUE["benchmark"]["c4"][2])
    with pytest.raises(ValueError, match="split must be one of"):
        catalogue("c4", "validation")
    with pytest.raises(ValueError, match="motion must be one of"):
        catalogue("z9")
