"""One short check of the networks on a GPU: the same outputs as on the CPU, and the speed.

For each network (GRU 3×40, LSTM 2×48, ConvTran E = 8) on windows of the built-in training
split (21 × 40):

1. correctness — one module, its weights copied to the GPU: the largest difference of the
   logits on 512 windows in eval mode (float32), and of the loss gradients in train mode
   with dropout off;
2. speed — training windows/s of the skorch classifier at batch 512 on the GPU (float32,
   and bfloat16 autocast with ``mixed_precision=True``) beside one CPU thread, each over
   3 epochs after a warm-up epoch;
3. end to end — ``ContactClassifier(estimator=ConvTranClassifier(device="cuda"))`` fitted
   for 5 epochs on the training split, its test accuracy, and the exported module's
   probabilities on the CPU against the GPU's.

Writes ``device_check.md`` into ``--out`` (default benchmarks/results). Meant for the
device machine (``device`` tool) in one short run::

    python benchmarks/device_check.py --out /tmp/dc       # about 2-4 minutes on an H100

Without a GPU it says so and exits with status 2.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch

RESULTS = Path(__file__).resolve().parent / "results"


def windows():
    from skcontact import ContactWindows
    from skcontact.datasets import load_panda_contacts

    train, test = load_panda_contacts("train"), load_panda_contacts("test")
    X, contact = ContactWindows(offset_ms=15, step=1).fit(train.X).transform_with_index(train.X)
    return np.ascontiguousarray(X, dtype=np.float32), train.y[contact], train, test


def networks(**params):
    from skcontact import ConvTranClassifier, GRUClassifier, LSTMClassifier

    return {"GRU": GRUClassifier(**params), "LSTM": LSTMClassifier(**params),
            "ConvTran": ConvTranClassifier(**params)}


def correctness(name, X, y) -> dict:
    """Largest |CPU - GPU| of logits (eval) and gradients (train, dropout off)."""
    net = networks(max_epochs=1, verbose=0, random_state=0, train_split=None)[name]
    net.set_params(module__dropout=0.0).fit(X[:1024], y[:1024])
    cpu = net.module_.float().cpu()
    gpu = type(cpu)(**_init_args(net)).cuda()
    gpu.load_state_dict(cpu.state_dict())
    x = torch.from_numpy(X[:512])
    cpu.eval(), gpu.eval()
    with torch.no_grad():
        logits = (cpu(x) - gpu(x.cuda()).cpu()).abs().max().item()
    cpu.train(), gpu.train()
    target = torch.from_numpy(np.unique(y, return_inverse=True)[1][:512])
    for module, device in ((cpu, "cpu"), (gpu, "cuda")):
        module.zero_grad()
        torch.nn.functional.cross_entropy(module(x.to(device)), target.to(device)).backward()
    grads = max((a.grad - b.grad.cpu()).abs().max().item()
                for a, b in zip(cpu.parameters(), gpu.parameters(), strict=True))
    return {"network": name, "max |Δ logits| (eval)": logits, "max |Δ grad| (train)": grads}


def _init_args(net) -> dict:
    kwargs = net.get_params_for("module")
    n_channels, n_timepoints = net.input_shape_
    kwargs.update(n_channels=n_channels, n_classes=len(net.classes_))
    if "ConvTran" in type(net).__name__:
        kwargs["n_timepoints"] = n_timepoints
    return kwargs


def speed(name, X, y, device, mixed) -> float:
    """Training windows/s of the skorch classifier at batch 512 (3 epochs after 1)."""
    net = networks(max_epochs=1, batch_size=512, verbose=0, random_state=0, train_split=None,
                   device=device, mixed_precision=mixed)[name]
    net.fit(X, y)  # warm-up: kernels, allocator
    if device == "cuda":
        torch.cuda.synchronize()
    start = time.perf_counter()
    net.set_params(warm_start=True, max_epochs=3).fit(X, y)
    if device == "cuda":
        torch.cuda.synchronize()
    return 3 * len(X) / (time.perf_counter() - start)


def end_to_end(train, test) -> str:
    from skcontact import ContactClassifier, ConvTranClassifier
    from skcontact.deployment import probability_module

    clf = ContactClassifier(estimator=ConvTranClassifier(max_epochs=5, verbose=0,
                                                         device="cuda"), random_state=0)
    start = time.perf_counter()
    clf.fit(train.X, train.y, groups=train.groups)
    fit_s = time.perf_counter() - start
    accuracy = float(np.mean(clf.predict(test.X) == test.y))
    view = clf.decision_windows(test.X[:32])
    batch = np.ascontiguousarray(view.reshape(-1, *view.shape[2:]), dtype=np.float32)
    with torch.no_grad():
        cpu = probability_module(clf)(torch.from_numpy(batch)).numpy()
    gap = float(np.abs(cpu - clf.window_proba(batch)).max())
    return (f"ContactClassifier(ConvTran, device='cuda'), 5 epochs: fit {fit_s:.1f} s, test "
            f"accuracy {accuracy:.3f} (5 epochs only: a check, not a score); exported "
            f"module on the CPU vs the GPU: max |Δ probability| {gap:.2e}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if not torch.cuda.is_available():
        print("device_check: no CUDA GPU on this machine", file=sys.stderr)
        return 2
    import pandas as pd

    X, y, train, test = windows()
    checks = pd.DataFrame([correctness(name, X, y) for name in networks()])
    torch.set_num_threads(1)
    rows = []
    for name in networks():
        cpu = speed(name, X[:4096], y[:4096], "cpu", False)
        gpu, mixed = speed(name, X, y, "cuda", False), speed(name, X, y, "cuda", True)
        rows.append({"network": name, "CPU, 1 thread": round(cpu), "GPU float32": round(gpu),
                     "GPU bfloat16 autocast": round(mixed), "GPU / CPU": f"{gpu / cpu:.0f}x"})
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "device_check.md").write_text("\n".join([
        "# The networks on a GPU", "",
        f"Command: `python benchmarks/device_check.py`. {torch.cuda.get_device_name(0)}, "
        f"torch {torch.__version__}, CUDA {torch.version.cuda}.", "",
        "## CPU against GPU, same weights", "", checks.to_markdown(index=False), "",
        "## Training windows / s (batch 512, 21 × 40 windows)", "",
        pd.DataFrame(rows).to_markdown(index=False), "", end_to_end(train, test), "",
    ]))
    print((args.out / "device_check.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
