"""Same ``random_state``, same results, bit for bit, in two fresh processes.

Each network (GRU, LSTM, ConvTran, alone and inside a ContactClassifier) is trained in a
new Python process and its predicted probabilities and weights are hashed; so is one short
simulated recording. Two processes must print identical hashes.

Run as a script to measure what changes with the number of torch threads::

    python tests/test_determinism.py --threads 1 --size paper
    python tests/test_determinism.py --threads 2 --size paper

(see ``docs/reliability.md`` for the results).
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _hash(*arrays) -> str:
    import numpy as np

    digest = hashlib.sha256()
    for array in arrays:
        array = np.ascontiguousarray(array)
        digest.update(str(array.dtype).encode() + str(array.shape).encode())
        digest.update(array.tobytes())
    return digest.hexdigest()[:16]


def fingerprints(size: str = "small", simulate: bool = True) -> dict:
    """Hashes of trained networks' outputs and weights (and of a simulated recording)."""

    from skcontact import (
        ContactClassifier,
        ContactWindows,
        ConvTranClassifier,
        GRUClassifier,
        LSTMClassifier,
        MajorityVote,
    )
    from skcontact.datasets import load_panda_contacts

    train = load_panda_contacts("train")
    if size == "small":
        X, y, groups = train.X[::5, :, 30:60], train.y[::5], train.groups[::5]
        nets = {
            "GRUClassifier": GRUClassifier(module__hidden_size=8, module__num_layers=2,
                                           max_epochs=3),
            "LSTMClassifier": LSTMClassifier(module__hidden_size=8, max_epochs=3),
            "ConvTranClassifier": ConvTranClassifier(module__emb_size=4, module__dim_ff=16,
                                                     lr=1e-3, max_epochs=3, batch_size=32),
        }
        windows = ContactWindows(length=10, offset_ms=0, step=5, horizon_ms=50,
                                 onset_index=10)
        vote = MajorityVote(kind="soft", n_predictions=3)
    else:  # the paper's networks on the paper's windows, a few epochs
        X, y, groups = train.X, train.y, train.groups
        nets = {
            "GRUClassifier": GRUClassifier(max_epochs=3),
            "LSTMClassifier": LSTMClassifier(max_epochs=3),
            "ConvTranClassifier": ConvTranClassifier(lr=1e-3, max_epochs=3),
        }
        windows = ContactWindows(offset_ms=15, step=4)
        vote = MajorityVote(kind="soft", n_predictions=8)
    W, contact = windows.transform_with_index(X)
    result = {}
    for name, net in nets.items():
        net.set_params(verbose=0, random_state=0)
        net.fit(W, y[contact])
        weights = [p.detach().numpy() for p in net.module_.parameters()]
        result[name] = _hash(net.predict_proba(W), *weights)
        clf = ContactClassifier(windows=windows, estimator=net, vote=vote, random_state=0)
        clf.fit(X, y, groups=groups)
        result[f"ContactClassifier({name})"] = _hash(clf.predict_proba_windows(X))
    if simulate and importlib.util.find_spec("mujoco") is not None:
        from skcontact.simulation import simulate_recording

        rec = simulate_recording("a4", "s1", "human", random_state=3, n_passes=1)
        result["simulate_recording"] = _hash(
            rec.time, rec.tau_J, rec.tau_J_d, rec.q, rec.q_d, rec.dq, rec.dq_d, rec.tau_ext,
            rec.sensor_time)
    return result


def run_fresh_process(threads: int = 1, size: str = "small", simulate: bool = True) -> dict:
    """:func:`fingerprints` in a new interpreter with ``threads`` torch threads."""
    env = {**os.environ, "OMP_NUM_THREADS": str(threads), "MKL_NUM_THREADS": str(threads),
           "PYTHONHASHSEED": "random"}
    code = (
        "import json, sys, torch; "
        f"torch.set_num_threads({threads}); "
        f"sys.path.insert(0, {str(ROOT / 'tests')!r}); "
        "import test_determinism as t; "
        f"print(json.dumps(t.fingerprints({size!r}, {simulate!r})))"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=600, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_two_fresh_processes_give_bit_identical_results():
    first = run_fresh_process()
    second = run_fresh_process()
    expected = {"GRUClassifier", "LSTMClassifier", "ConvTranClassifier"}
    assert expected <= set(first)
    assert {f"ContactClassifier({name})" for name in expected} <= set(first)
    if importlib.util.find_spec("mujoco") is not None:
        assert "simulate_recording" in first
    assert first == second


@pytest.mark.parametrize("name", ["GRUClassifier", "LSTMClassifier", "ConvTranClassifier"])
def test_another_seed_gives_other_weights(name):
    import numpy as np

    import skcontact

    rng = np.random.default_rng(0)
    X = rng.normal(size=(30, 2, 8)).astype(np.float32)
    y = np.tile(["a", "b"], 15)
    small = {"max_epochs": 1, "verbose": 0, "train_split": None}
    nets = [getattr(skcontact, name)(random_state=seed, **small).fit(X, y) for seed in (0, 1)]
    assert not np.array_equal(nets[0].predict_proba(X), nets[1].predict_proba(X))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Hash trained networks in a fresh process.",
                                     allow_abbrev=False)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--size", choices=("small", "paper"), default="small")
    parser.add_argument("--no-simulate", action="store_true")
    args = parser.parse_args(argv)
    print(json.dumps(run_fresh_process(args.threads, args.size, not args.no_simulate),
                     indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
