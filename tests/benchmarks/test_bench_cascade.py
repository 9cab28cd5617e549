"""``benchmarks/bench_cascade.py``'s plumbing: its exit cache returns what it stored and
recomputes for other contacts, and the default exits' probabilities it composes are a
SeedEnsemble's (the mean of the members' fitted alone)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from script_helpers import loaded_script
from skcontact.training import SeedEnsemble

pytestmark = pytest.mark.checkout("benchmarks")

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_cascade.py"


@pytest.fixture(scope="module")
def bench():
    with loaded_script(SCRIPT, "bench_cascade") as module:
        yield module


def contact_set(seed, n_recordings=12):
    rng = np.random.default_rng(seed)
    y = np.repeat(["human", "pvc"], n_recordings).astype(object)  # as a ContactSet's
    X = rng.normal(size=(len(y), 21, 100)).astype("float32")
    X[y == "human", :, 45:] += 2.0
    return SimpleNamespace(X=X, y=y, groups=np.repeat(np.arange(len(y) // 2), 2))


def test_the_exit_cache_reuses_only_the_same_contacts(bench, tmp_path):
    calls = []
    first = bench.cached(tmp_path, "oof_a", lambda: calls.append(1) or np.arange(3.0))
    again = bench.cached(tmp_path, "oof_a", lambda: calls.append(2) or np.zeros(3))
    assert calls == [1] and np.array_equal(first, again)
    as_text = contact_set(0)
    as_text.y = as_text.y.astype(str)              # the labels' text, not their objects
    assert bench.digest(contact_set(0)) == bench.digest(as_text)
    assert bench.digest(contact_set(0)) != bench.digest(contact_set(1))


def test_the_default_exits_probabilities_are_the_seed_ensembles(bench, tmp_path):
    train, test = contact_set(2), contact_set(3)
    fitted = {}
    for seed in (0, 1):
        oof, proba, _ = bench.exit_probabilities(train, test, 25, seed, tmp_path)
        fitted[25, seed] = (oof, proba)
    _, composed = bench.stacked(fitted, [25], 0, n_members=2)
    (member,) = bench.default_exits([25], random_state=0, n_members=1)
    ensemble = SeedEnsemble(member, n_members=2, random_state=0).fit(
        train.X, train.y, groups=train.groups)
    np.testing.assert_array_equal(composed[0], ensemble.predict_proba(test.X))
    assert len(list(tmp_path.iterdir())) == 4           # oof and bench, two seeds
