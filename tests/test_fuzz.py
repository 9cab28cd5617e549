"""A short fuzz campaign over the file readers (the long one: ``verification/fuzz.py``).

Damaged raw recordings, model files, contact-set files and SQLite studies must raise the
documented exception of their reader — never another one, never hang.
"""

import importlib.util
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.checkout("verification")

pytest.importorskip("optuna")

FUZZ = Path(__file__).resolve().parents[1] / "verification" / "fuzz.py"
CASES_PER_TARGET = {"raw": 80, "model": 80, "npz": 80, "study": 30}


def load_fuzz_module():
    spec = importlib.util.spec_from_file_location("skcontact_fuzz", FUZZ)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def fuzz():
    return load_fuzz_module()


@pytest.fixture(scope="module")
def seeds(fuzz, tmp_path_factory):
    """One valid file per target, shared by the campaigns."""
    return fuzz.make_seed_files(tmp_path_factory.mktemp("seeds"))


@pytest.mark.filterwarnings("ignore")  # Optuna logs decode fallbacks of damaged rows
@pytest.mark.parametrize("target", sorted(CASES_PER_TARGET))
def test_damaged_files_raise_only_the_documented_exception(fuzz, seeds, target, tmp_path):
    report = fuzz.run_alarm([target], CASES_PER_TARGET[target], base_seed=12345,
                            timeout=10.0, workdir=tmp_path, seeds=seeds)
    outcomes = report.outcomes[target]
    assert report.failures == [], report.failures[:3]
    assert sum(outcomes.values()) == CASES_PER_TARGET[target]
    documented = fuzz.targets()[target].documented[0].__name__
    assert outcomes[documented] > CASES_PER_TARGET[target] // 3  # most damage is detected
    assert report.max_seconds[target] < 10.0


def test_a_hang_is_reported_not_waited_for(fuzz, tmp_path):
    import time

    target = fuzz.Target("sleep", (ValueError,), lambda seed, case_dir, rng: seed,
                         lambda path: time.sleep(5))
    outcome, seconds, _ = fuzz.run_case(target, tmp_path, 0, 0, tmp_path, timeout=0.2)
    assert outcome == "HANG" and seconds < 2


def test_mutations_are_reproducible(fuzz):
    import numpy as np

    data = bytes(range(256)) * 4
    a = fuzz.mutate_text(data, np.random.default_rng([1, 2, 3]))
    b = fuzz.mutate_text(data, np.random.default_rng([1, 2, 3]))
    assert a == b and a != data
