"""``benchmarks/bench_training.py --quick`` end to end, its FLOP count, and the premise of
its skorch-versus-plain-loop comparison: the networks' batched data path gives skorch's
own batches (the same fits, bit for bit) with one gather per batch."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
import torch
from skorch.dataset import Dataset
from skorch.helper import predefined_split
from torch.utils.data import DataLoader, default_collate
from torch.utils.flop_counter import FlopCounterMode

from script_helpers import loaded_script
from skcontact import ConvTranClassifier, GRUClassifier
from skcontact.architectures import GRUModule, LSTMModule

pytestmark = pytest.mark.checkout("benchmarks")

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_training.py"


@pytest.fixture(scope="module")
def bench():
    with loaded_script(SCRIPT, "bench_training") as module:
        yield module


def test_quick_run_writes_the_table_and_the_page(bench, tmp_path):
    assert bench.main(["--quick", "--threads", "1", "--out", str(tmp_path)]) == 0
    with open(tmp_path / "training.csv") as file:
        reader = csv.DictReader(file)
        rows = list(reader)
    assert reader.fieldnames == bench.COLUMNS
    assert [row["network"] for row in rows] == [n.name for n in bench.NETWORKS]
    for row in rows:
        assert row["threads"] == "1"
        assert all(float(row[column]) > 0 for column in bench.COLUMNS[2:]), row
    page = (tmp_path / "training.md").read_text()
    assert "## 1 torch thread" in page and "## ConvTran: after / before" in page


def test_recurrent_flop_count_agrees_with_the_flop_counter(bench):
    gru = GRUModule(21, 3).train()  # the counter sees the GRU's matmuls (not the LSTM's)
    with FlopCounterMode(display=False) as counter:
        gru(torch.zeros(8, 21, 40)).sum().backward()
    counted = counter.get_total_flops() / 8
    head = 3 * 2 * 40 * 3
    assert bench.recurrent_flops(gru.rnn, 40) + head == pytest.approx(counted, rel=0.01)
    lstm = LSTMModule(21, 3).rnn  # 2 layers x 48: 8 H (in + H) per step and layer
    forward = 2 * 4 * 48 * (21 + 48) * 40 + 2 * 4 * 48 * 96 * 40
    assert bench.recurrent_flops(lstm, 40) == 3 * forward - 2 * 4 * 48 * 21 * 40


def _windows(n=150, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 4, 12)).astype(np.float32), np.arange(n) % 3


@pytest.mark.parametrize("cls", [GRUClassifier, ConvTranClassifier])
def test_batched_data_path_trains_exactly_as_skorchs_per_sample_path(cls):
    X, y = _windows()
    settings = {"max_epochs": 2, "verbose": 0, "random_state": 3, "batch_size": 32}
    per_sample = {"iterator_train__collate_fn": default_collate,
                  "iterator_valid__collate_fn": default_collate}
    for extra in ({}, {"iterator_train__shuffle": False, "iterator_train__drop_last": True}):
        batched = cls(**settings, **extra).fit(X, y)
        reference = cls(**settings, **extra, **per_sample).fit(X, y)
        assert np.array_equal(batched.predict_proba(X), reference.predict_proba(X))
        assert batched.history[:, "valid_loss"] == reference.history[:, "valid_loss"]


def test_batches_are_one_gather_or_a_view_and_match_the_dataloaders():
    X, y = _windows(100)
    net = GRUClassifier(batch_size=16, verbose=0, train_split=None).fit(X[:20], y[:20])
    dataset = net.get_dataset(X, y)
    assert np.shares_memory(dataset.X_tensor.numpy(), X)  # no copy of the windows
    torch.manual_seed(7)
    batches = [(xb, yb) for xb, yb in net.get_iterator(dataset, training=True)]
    torch.manual_seed(7)
    expected = list(DataLoader(Dataset(X, y), batch_size=16, shuffle=True))
    assert len(batches) == len(expected) == 7
    for (xb, yb), (xe, ye) in zip(batches, expected, strict=True):
        assert torch.equal(xb, xe) and torch.equal(yb, ye)
    sequential = [xb for xb, _ in net.get_iterator(dataset, training=False)]
    assert all(np.shares_memory(xb.numpy(), X) for xb in sequential)  # views
    assert torch.equal(torch.cat(sequential), torch.from_numpy(X))


def test_iterator_parameters_and_other_datasets():
    X, y = _windows(100)
    net = GRUClassifier(batch_size=16, verbose=0, train_split=None,
                        iterator_train__batch_size=30, iterator_train__drop_last=True)
    net.fit(X[:40], y[:40])
    sizes = [len(xb) for xb, _ in net.get_iterator(net.get_dataset(X, y), training=True)]
    assert sizes == [30, 30, 30]
    # predefined_split's skorch Dataset of arrays is batched too, in order
    valid = Dataset(X[:37], y[:37])
    net.set_params(train_split=predefined_split(valid), max_epochs=2)
    batches = list(net.get_iterator(valid, training=False))
    assert [len(xb) for xb, _ in batches] == [16, 16, 5]
    assert torch.equal(torch.cat([yb for _, yb in batches]), torch.from_numpy(y[:37]))
    net.fit(X, y)
    assert len(net.history) == 2 and "valid_loss" in net.history[-1]
    # a user's own sampler: skorch's per-sample iteration, as before
    net = GRUClassifier(iterator_train__sampler=list(range(10)), iterator_train__shuffle=False,
                        iterator_train__batch_size=4)
    sizes = [len(xb) for xb, _ in net.get_iterator(net.get_dataset(X, y), training=True)]
    assert sizes == [4, 4, 2]


def test_every_network_and_variant_builds_its_plain_module(bench):
    X = np.zeros((6, 3, 16), np.float32)
    y = np.arange(6) % 3
    for network in bench.NETWORKS + bench.OPTIONAL:
        module = bench.plain_module(network.make(), X, y)
        assert module(torch.from_numpy(X)).shape == (6, 3), network.name
