"""Soak test of the streaming classifier: an hour of 200 Hz samples with injected faults.

A :class:`~skcontact.deployment.StreamingClassifier` (``on_bad_sample="hold"``, the default)
is fed 720,000 samples — one hour at 200 Hz — built from the built-in test contacts
(:func:`~skcontact.datasets.load_panda_contacts`): each contact segment (40 samples before
the onset, 60 from it on, the contact flag on from the onset) follows a quiet stretch of
100-300 samples that continues its first sample with a little noise. Faults are injected
at random places, inside contacts and between them, one at most per contact:

* NaN bursts: 1-8 consecutive samples with NaN in some channels;
* dropped samples: 1-10 consecutive samples never delivered (their time stamps missing);
* duplicated time stamps: a sample delivered twice with the same stamp;
* a stuck contact flag: every 100th stretch, the flag stays on for 12.5 s of quiet
  samples (longer than the classifier's ``max_contact_ms`` of 10 s).

Checked and reported:

* the classifier's own counts (``status``) against the injected faults: NaN samples,
  gaps (one per drop), bad time stamps (one per duplicate), stuck-flag episodes;
* every decision of a contact whose voting windows no fault touched equals the offline
  ``ContactClassifier.predict`` of its segment (no silent corruption), and no decision
  is flagged without an injected fault in its segment;
* resident memory (``VmRSS`` and its peak ``VmHWM`` from ``/proc/self/status``) after the
  warm-up and every 60,000 samples (5 minutes of stream), and the number of Python memory
  blocks alive (``sys.getallocatedblocks``).

Run::

    python benchmarks/soak_streaming.py                     # 720,000 samples
    python benchmarks/soak_streaming.py --samples 50000 --no-save   # quick look

``tests/deployment/test_faults.py`` runs a 30,000-sample version.
"""

from __future__ import annotations

import argparse
import gc
import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from common import machine, rss_kb, versions

RESULTS = Path(__file__).parent / "results" / "soak.md"
PERIOD = 0.005
STUCK_SAMPLES = 2500  # 12.5 s with the flag on: longer than max_contact_ms = 10 s
FAULTS = ("nan", "drop", "duplicate")


def train_classifier(quick: bool = False, random_state: int = 0):
    """A GRU pipeline trained on the built-in training split (small and fast)."""
    from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
    from skcontact.datasets import load_panda_contacts

    train = load_panda_contacts("train")
    X, y, groups = train.X, train.y, train.groups
    if quick:
        X, y, groups = X[::3], y[::3], groups[::3]
    return ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=8 if quick else 4),
        estimator=GRUClassifier(module__hidden_size=8 if quick else 24, module__num_layers=1,
                                max_epochs=2 if quick else 15, lr=0.01, batch_size=256,
                                verbose=0),
        vote=MajorityVote(kind="soft", n_predictions=8),
        random_state=random_state,
    ).fit(X, y, groups=groups)


@dataclass
class Chunk:
    """A stretch of the stream: quiet samples, then a contact (or a stuck flag)."""

    samples: np.ndarray  # (n, channels), what is delivered (faults applied)
    flags: np.ndarray  # (n,) bool
    stamps: np.ndarray  # (n,) float
    contact: int  # index of the test contact, -1 for a stuck-flag episode
    fault: str | None
    fault_count: int  # NaN samples / dropped samples / duplicates injected
    complete: bool  # False for the last chunk, cut at n_samples


def make_chunks(X, n_samples: int, seed: int = 0, fault_rate: float = 0.5,
                stuck_every: int = 100):
    """Yield chunks until ``n_samples`` samples (real time, drops included) are used."""
    rng = np.random.default_rng(seed)
    n_channels = X.shape[1]
    onset = 40
    used = 0
    index = 0
    while used < n_samples:
        index += 1
        stuck = index % stuck_every == 0
        quiet = int(rng.integers(100, 301))
        if stuck:
            base = X[int(rng.integers(len(X)))][:, 0]
            body = base + rng.normal(0, 0.01, size=(STUCK_SAMPLES + quiet, n_channels))
            flags = np.zeros(len(body), dtype=bool)
            flags[quiet:] = True
            contact = -1
        else:
            contact = int(rng.integers(len(X)))
            segment = X[contact].T.astype(np.float64)  # (length, channels)
            filler = segment[0] + rng.normal(0, 0.01, size=(quiet, n_channels))
            body = np.concatenate([filler, segment])
            flags = np.zeros(len(body), dtype=bool)
            flags[quiet + onset:] = True  # on from the onset to the segment's end
        n = min(len(body), n_samples - used)
        complete = n == len(body)
        body, flags = body[:n], flags[:n]
        stamps = (used + np.arange(n)) * PERIOD + 1000.0
        used += n
        fault, count = None, 0
        if not stuck and complete and rng.random() < fault_rate:
            fault = FAULTS[int(rng.integers(len(FAULTS)))]
            at = int(rng.integers(5, n - 12))
            if fault == "nan":
                count = int(rng.integers(1, 9))
                channels = rng.random(n_channels) < 0.3
                channels[int(rng.integers(n_channels))] = True
                body = body.copy()
                body[at : at + count, channels] = np.nan
            elif fault == "drop":
                count = int(rng.integers(1, 11))
                keep = np.ones(n, dtype=bool)
                keep[at : at + count] = False
                body, flags, stamps = body[keep], flags[keep], stamps[keep]
            else:  # the sample at `at` is delivered twice
                count = 1
                repeat = np.arange(n + 1) - (np.arange(n + 1) > at)
                body, flags, stamps = body[repeat], flags[repeat], stamps[repeat]
        yield Chunk(body, flags, stamps, contact, fault, count, complete)


@dataclass
class SoakResult:
    n_samples: int = 0  # real-time samples (drops included)
    delivered: int = 0  # update() calls
    injected: Counter = field(default_factory=Counter)  # fault events and samples
    reported: dict = field(default_factory=dict)  # the classifier's status at the end
    decisions: Counter = field(default_factory=Counter)
    mismatches: list = field(default_factory=list)
    memory: list = field(default_factory=list)  # (samples, VmRSS kB, VmHWM kB, blocks)
    seconds: float = 0.0
    compute_ms: list = field(default_factory=list)


def run_soak(classifier, X, n_samples: int, seed: int = 0, report_every: int = 60_000,
             progress: bool = False, max_contact_ms: float = 10_000.0,
             stuck_every: int = 100) -> SoakResult:
    """Stream ``n_samples`` samples with faults through a StreamingClassifier."""
    from skcontact.deployment import StreamingClassifier

    expected = classifier.predict(X)
    stream = StreamingClassifier(classifier, on_bad_sample="hold",
                                 max_contact_ms=max_contact_ms)
    result = SoakResult()
    # warm-up: a few clean contacts, then the memory baseline
    for t in range(X.shape[2]):
        stream.update(X[0, :, t], t >= 40)
    stream.reset()
    gc.collect()
    blocks_start = sys.getallocatedblocks()  # Python objects alive, without tracing costs
    result.memory.append((0, *rss_kb(), 0))
    next_report = report_every
    started = time.perf_counter()
    real = 0
    for chunk in make_chunks(X, n_samples, seed, stuck_every=stuck_every):
        if chunk.fault is not None:
            result.injected[chunk.fault] += 1
            result.injected[f"{chunk.fault}_samples"] += chunk.fault_count
        if chunk.contact < 0:
            result.injected["stuck"] += 1
        faulty = chunk.fault is not None
        seen = 0
        for i in range(len(chunk.flags)):
            decision = stream.update(chunk.samples[i], chunk.flags[i], chunk.stamps[i])
            if decision is None:
                continue
            seen += 1
            kind = "stuck-flag episode" if chunk.contact < 0 else (
                "abstained" if decision.abstained else "flagged" if decision.flags else "clean")
            result.decisions[kind] += 1
            if chunk.contact < 0:
                continue
            if decision.flags and not faulty:
                result.mismatches.append(("flagged without a fault", decision.flags))
            if not decision.flags and not decision.abstained:
                result.decisions["checked"] += 1
                if decision.label != expected[chunk.contact]:
                    result.mismatches.append(("clean decision differs from offline",
                                              chunk.contact, decision.label,
                                              expected[chunk.contact], chunk.fault))
        if chunk.contact >= 0 and chunk.complete:
            result.decisions["contacts"] += 1
            if seen == 0:
                result.decisions["no decision"] += 1
        real += len(chunk.flags) + (chunk.fault_count if chunk.fault == "drop" else 0) - (
            1 if chunk.fault == "duplicate" else 0)
        result.delivered += len(chunk.flags)
        if real >= next_report:
            gc.collect()
            blocks = sys.getallocatedblocks() - blocks_start
            result.memory.append((real, *rss_kb(), blocks))
            next_report += report_every
            if progress:
                rss, hwm = rss_kb()
                print(f"  {real:>8} samples  RSS {rss / 1024:.1f} MB  peak {hwm / 1024:.1f} MB"
                      f"  blocks {blocks:+d}", flush=True)
    result.seconds = time.perf_counter() - started
    gc.collect()
    if result.memory[-1][0] != real:
        result.memory.append((real, *rss_kb(), sys.getallocatedblocks() - blocks_start))
    result.n_samples = real
    status = stream.status
    result.reported = {**status["bad_samples"], "stuck": status["stuck_contacts"]}
    result.compute_ms = stream.compute_times_ms().tolist()
    return result


def expected_counts(result: SoakResult) -> dict:
    """What the classifier should report for the injected faults."""
    return {
        "nan": result.injected["nan_samples"],
        "gap": result.injected["drop"],
        "time": result.injected["duplicate"],
        "shape": 0,
        "stuck": result.injected["stuck"],
    }


def markdown(result: SoakResult, args, train_s: float) -> str:
    expected = expected_counts(result)
    names = {"nan": "NaN samples (bursts)", "gap": "gaps (dropped-sample runs)",
             "time": "bad time stamps (duplicates)", "shape": "wrong-shape samples",
             "stuck": "stuck contact flag (> 10 s)"}
    rows = [f"| {names[k]} | {expected[k]} | {result.reported.get(k)} |" for k in names]
    start, end = result.memory[0], result.memory[-1]
    memory_rows = [f"| {n:,} | {rss:,} | {hwm:,} | {blocks:+d} |"
                   for n, rss, hwm, blocks in result.memory]
    d = result.decisions
    compute = np.asarray(result.compute_ms) if result.compute_ms else np.zeros(1)
    lines = [
        "# Streaming soak test: one hour of samples with injected faults",
        "",
        f"`python benchmarks/soak_streaming.py --samples {args.samples} --seed {args.seed}` "
        f"on {machine()}, {versions('torch')} (a shared, loaded machine). Model: a 1-layer "
        f"GRU (24 units) trained on the built-in training split in {train_s:.0f} s; soft vote "
        "over 8 predictions; "
        f"`on_bad_sample=\"hold\"`, torch backend, 1 thread.",
        "",
        f"{result.n_samples:,} samples of stream time ({result.n_samples / 200 / 60:.1f} "
        f"min at 200 Hz), {result.delivered:,} `update` calls, {result.seconds:.0f} s wall "
        f"time ({1e6 * result.seconds / result.delivered:.1f} µs per call on average, "
        "predictions included).",
        "",
        "## Faults: injected against reported by `StreamingClassifier.status`",
        "",
        f"Injected events: {result.injected['nan']} NaN bursts, {result.injected['drop']} "
        f"drops ({result.injected['drop_samples']} samples), {result.injected['duplicate']} "
        f"duplicated stamps, {result.injected['stuck']} stuck-flag episodes.",
        "",
        "| fault | injected | reported |",
        "|---|---:|---:|",
        *rows,
        "",
        "## Decisions",
        "",
        f"{d['contacts']} contacts streamed: {d['clean']} decided clean, {d['flagged']} "
        f"decided with flags, {d['abstained']} abstained, {d['no decision']} without a "
        f"decision; {d['stuck-flag episode']} decisions on stuck-flag episodes (the flag "
        "first looks like a contact). "
        f"{d['checked']} clean decisions compared with the offline `ContactClassifier."
        f"predict` of the same segment: {len(result.mismatches)} mismatches or false flags.",
        "",
        f"Compute per prediction (last {len(compute)}): median {np.median(compute):.2f} ms, "
        f"99th percentile {np.percentile(compute, 99):.2f} ms, max {compute.max():.2f} ms.",
        "",
        "## Memory",
        "",
        f"Resident memory after the warm-up: {start[1]:,} kB (peak so far "
        f"{start[2]:,} kB); at the end: {end[1]:,} kB (peak {end[2]:,} kB), a change of "
        f"{end[1] - start[1]:+,} kB; Python objects alive (memory blocks of Python's "
        f"allocator, `sys.getallocatedblocks()` after garbage collection) {end[3]:+d} "
        "against the start.",
        "",
        "| samples | VmRSS kB | VmHWM kB | allocated blocks vs start |",
        "|---:|---:|---:|---:|",
        *memory_rows,
        "",
    ]
    if result.mismatches:
        lines += ["## Mismatches", "", *[f"- {m}" for m in result.mismatches[:20]], ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--samples", type=int, default=720_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-save", action="store_true")
    args = parser.parse_args(argv)

    import torch

    from skcontact.datasets import load_panda_contacts

    torch.set_num_threads(1)
    started = time.perf_counter()
    classifier = train_classifier()
    train_s = time.perf_counter() - started
    X = load_panda_contacts("test").X
    result = run_soak(classifier, X, args.samples, seed=args.seed, progress=True)
    text = markdown(result, args, train_s)
    print(text)
    if not args.no_save:
        RESULTS.write_text(text)
        print(f"wrote {RESULTS}")
    ok = expected_counts(result) == result.reported and not result.mismatches
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
