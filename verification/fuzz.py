"""Fuzz the file readers: damaged files must fail with the documented exception, never hang.

Four targets, each starting from a valid file that skcontact wrote itself:

``raw``
    :func:`skcontact.datasets.read_recording` on a recording folder (``all_data.txt``,
    ``true_label.csv``, ``meta.json``) with one file mutated, emptied or removed.
    Documented: :class:`~skcontact.datasets.RecordingFormatError`.
``model``
    :func:`skcontact.load` on a saved model (``.skc``): byte mutations of the whole file,
    and structure-aware ones — the inner ``config.json`` or one ``arrays/*.npy`` member
    (format 3) mutated and the archive rebuilt (for an array with the arrays' checksum
    recomputed, so that the mutation reaches numpy's reader).
    Documented: :class:`~skcontact.deployment.ModelFileError`.
``npz``
    :func:`skcontact.datasets.read_contact_set` on a contact-set ``.npz``: byte mutations
    of the file, and of one inner ``.npy`` member with the archive rebuilt.
    Documented: :class:`~skcontact.datasets.ContactSetFileError`.
``study``
    The tuning driver's load path (:func:`skcontact.tuning.storage.open_study`, what
    :func:`skcontact.tuning.tune` calls to create or resume a study) on a mutated SQLite
    study file. Documented: :class:`~skcontact.tuning.storage.StudyStorageError`.

Mutations: bit flips, random bytes, inserted/deleted/duplicated runs, truncation, bytes
spliced from a list of troublesome tokens (``nan``, ``-1``, ``1e999``, NUL, ``]``, ...);
for text files also line deletions, duplications and swaps. Every case is reproducible
from ``(target, case number, --seed)``.

Every case runs under a time limit (``--timeout``, seconds). With ``--isolation process``
(the default here) the cases run in a child process watched by this one: a case that does
not finish in time is a *hang*, the child is killed and a new one continues — this catches
hangs inside C code too. ``--isolation alarm`` runs in-process under ``SIGALRM`` (what the
short test in ``tests/test_fuzz.py`` uses).

A case's outcome is ``ok`` (the mutated file was still valid), the name of the documented
exception, or ``UNDOCUMENTED <type>`` / ``HANG``; the campaign passes when there are no
undocumented exceptions and no hangs.

Run::

    python verification/fuzz.py                       # 5,000 cases (1,250 per target)
    python verification/fuzz.py --cases 200 --no-save # quick look
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import multiprocessing
import os
import platform
import shutil
import signal
import sys
import tempfile
import time
import traceback
import warnings
import zipfile
import zlib
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).parent / "results" / "fuzz.md"
TARGET_NAMES = ("raw", "model", "npz", "study")

# tokens that often break parsers: numbers at the edges, separators, brackets, NUL, UTF-8
TOKENS = [
    b"nan", b"inf", b"-inf", b"-1", b"0", b"1e999", b"-1e999", b"9" * 30, b"1.5", b"\x00",
    b"\xff\xfe", b"\xc3\x28", b",", b", ,", b"]", b"[", b":", b"\n", b"\r\n", b" ", b'"', b"{",
    b"}", b"null", b"true", b"[]", b"{}", b"\t", b"e", b"-", b".",
]


# ---------------------------------------------------------------------------- mutations
def mutate_bytes(data: bytes, rng: np.random.Generator, n_ops: int | None = None) -> bytes:
    """``data`` with 1-3 random byte-level mutations."""
    buf = bytearray(data)
    for _ in range(n_ops or int(rng.integers(1, 4))):
        n = len(buf)
        op = int(rng.integers(8))
        at = int(rng.integers(n + 1)) if n else 0
        if op == 0 and n:  # flip one bit
            i = min(at, n - 1)
            buf[i] ^= 1 << int(rng.integers(8))
        elif op == 1 and n:  # random byte
            buf[min(at, n - 1)] = int(rng.integers(256))
        elif op == 2:  # insert random bytes
            buf[at:at] = rng.integers(0, 256, int(rng.integers(1, 9)), dtype=np.uint8).tobytes()
        elif op == 3 and n:  # delete a run
            del buf[at : at + int(rng.integers(1, 65))]
        elif op == 4:  # truncate
            del buf[at:]
        elif op == 5 and n:  # duplicate a run
            run = buf[at : at + int(rng.integers(1, 257))]
            buf[at:at] = run
        else:  # splice a troublesome token over a few bytes
            token = TOKENS[int(rng.integers(len(TOKENS)))]
            buf[at : at + int(rng.integers(0, 4))] = token
    return bytes(buf)


def mutate_lines(data: bytes, rng: np.random.Generator) -> bytes:
    """``data`` with a line deleted, duplicated or two lines swapped."""
    lines = data.split(b"\n")
    if len(lines) < 2:
        return mutate_bytes(data, rng)
    i, j = (int(k) for k in rng.integers(len(lines), size=2))
    op = int(rng.integers(3))
    if op == 0:
        del lines[i]
    elif op == 1:
        lines.insert(i, lines[j])
    else:
        lines[i], lines[j] = lines[j], lines[i]
    return b"\n".join(lines)


def mutate_text(data: bytes, rng: np.random.Generator) -> bytes:
    return mutate_lines(data, rng) if rng.random() < 0.25 else mutate_bytes(data, rng)


def rezip(members: dict[str, bytes], compression=zipfile.ZIP_DEFLATED) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return out.getvalue()


def zip_members(path: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as z:
        return {name: z.read(name) for name in z.namelist()}


# ---------------------------------------------------------------------------- valid files
def _tiny_recording():
    from skcontact.datasets import Recording

    n = 8
    rng = np.random.default_rng(0)
    time_ = 685_000.0 + np.arange(n) * 0.005
    signals = {name: rng.normal(size=(n, 7)) for name in
               ("tau_J", "tau_J_d", "q", "q_d", "dq", "dq_d", "tau_ext")}
    return Recording(time=time_, **signals, sensor_time=time_[3:6] + 0.001, label="pvc",
                     motion="a2", setup="setup1")


def _tiny_model():
    from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
    from skcontact.utils import torch_threads

    rng = np.random.default_rng(0)
    X = rng.normal(size=(8, 2, 20)).astype(np.float32)
    y = np.tile(["human", "pvc"], 4)
    classifier = ContactClassifier(
        windows=ContactWindows(length=8, offset_ms=0, step=4, horizon_ms=8,
                               sampling_rate=1000, onset_index=8),
        estimator=GRUClassifier(module__hidden_size=3, module__num_layers=1, max_epochs=1,
                                verbose=0),
        vote=MajorityVote(n_predictions=2, stride=4), validation_fraction=None,
        random_state=0,
    )
    with torch_threads(1):  # the caller's thread count is left as it was
        return classifier.fit(X, y)


def _tiny_contact_set():
    import pandas as pd

    from skcontact.datasets import ContactSet

    X = np.arange(2 * 7 * 6, dtype=np.float32).reshape(2, 7, 6)
    meta = pd.DataFrame({"recording": [0, 1], "label": ["human", "pvc"],
                         "onset_index": [40, 41]})
    dropped = pd.DataFrame({"recording": [1], "reason": ["too short"]})
    return ContactSet(X=X, meta=meta, dropped=dropped, features=("tau_J",), before=2)


def make_seed_files(directory) -> dict[str, Path]:
    """Write one valid file (or folder) per target into ``directory``; return their paths."""
    import skcontact
    from skcontact.datasets import write_contact_set, write_recording

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = {
        "raw": write_recording(_tiny_recording(), directory / "recording"),
        "model": skcontact.save(_tiny_model(), directory / "model.skc"),
        "npz": write_contact_set(_tiny_contact_set(), directory / "contacts.npz"),
    }
    paths["study"] = _make_study_file(directory / "study.db")
    return paths


def _make_study_file(path: Path) -> Path:
    import optuna

    from skcontact.tuning.storage import make_storage, quiet_optuna

    with quiet_optuna():
        storage = make_storage(f"sqlite:///{path}")
        study = optuna.create_study(storage=storage, study_name="fuzz", direction="maximize",
                                    sampler=optuna.samplers.RandomSampler(seed=0))
        study.optimize(lambda t: t.suggest_float("x", 0, 1), n_trials=3)
        storage.engine.dispose()
    return path


# ---------------------------------------------------------------------------- targets
@dataclass
class Target:
    """How to damage one kind of file and how skcontact opens it."""

    name: str
    documented: tuple[type[BaseException], ...]
    make_case: Callable  # (seed_path, case_dir, rng) -> path to open
    open: Callable  # (path) -> None
    modes: Counter = field(default_factory=Counter)


def _raw_case(seed: Path, case_dir: Path, rng) -> Path:
    from skcontact.datasets.raw import ALL_DATA, META, TRUE_LABEL

    folder = case_dir / "recording"
    shutil.copytree(seed, folder)
    name = (ALL_DATA, TRUE_LABEL, META)[int(rng.integers(3))]
    target = folder / name
    roll = rng.random()
    if roll < 0.03:
        target.unlink()
    elif roll < 0.06:
        target.write_bytes(b"")
    else:
        target.write_bytes(mutate_text(target.read_bytes(), rng))
    return folder


def _open_raw(path: Path) -> None:
    from skcontact.datasets import read_recording

    read_recording(path)


def _model_case(seed: Path, case_dir: Path, rng) -> Path:
    path = case_dir / "model.skc"
    roll = rng.random()
    if roll < 0.4:  # the file's bytes
        path.write_bytes(mutate_bytes(seed.read_bytes(), rng))
        return path
    members = zip_members(seed)
    if roll < 0.85:  # the configuration's JSON text, archive rebuilt
        members["config.json"] = mutate_text(members["config.json"], rng)
    else:  # one array, checksum recomputed so that numpy's reader sees the damage
        arrays = sorted(name for name in members if name.startswith("arrays/"))
        name = arrays[rng.integers(len(arrays))]
        members[name] = mutate_bytes(members[name], rng)
        config = json.loads(members["config.json"])
        config["arrays_sha256"] = _arrays_sha256({n: members[n] for n in arrays})
        members["config.json"] = json.dumps(config).encode()
    path.write_bytes(rezip(members))
    return path


def _arrays_sha256(arrays: dict[str, bytes]) -> str:
    """The arrays' checksum of a format-3 model file, as the format defines it: SHA-256
    over each member's name, a NUL and the member's own SHA-256, in name order."""
    import hashlib

    digest = hashlib.sha256()
    for name in sorted(arrays):
        digest.update(name.encode() + b"\0" + hashlib.sha256(arrays[name]).digest())
    return digest.hexdigest()


def _open_model(path: Path) -> None:
    import skcontact

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # version warnings are documented
        skcontact.load(path)


def _npz_case(seed: Path, case_dir: Path, rng) -> Path:
    path = case_dir / "contacts.npz"
    if rng.random() < 0.5:
        path.write_bytes(mutate_bytes(seed.read_bytes(), rng))
        return path
    members = zip_members(seed)
    names = sorted(members)
    name = names[int(rng.integers(len(names)))]
    members[name] = mutate_bytes(members[name], rng)
    path.write_bytes(rezip(members, zipfile.ZIP_STORED))
    return path


def _open_npz(path: Path) -> None:
    from skcontact.datasets import read_contact_set

    read_contact_set(path)


def _study_case(seed: Path, case_dir: Path, rng) -> Path:
    path = case_dir / "study.db"
    data = seed.read_bytes()
    if rng.random() < 0.5:  # a few bytes anywhere
        path.write_bytes(mutate_bytes(data, rng))
    else:  # overwrite a run inside one 4 KiB page (header, schema, tables, indexes)
        buf = bytearray(data)
        page = int(rng.integers(max(len(buf) // 4096, 1)))
        start = page * 4096 + int(rng.integers(4096))
        run = int(rng.integers(1, 33))
        buf[start : start + run] = rng.integers(0, 256, run, dtype=np.uint8).tobytes()
        path.write_bytes(bytes(buf[: len(data)]))
    return path


def _open_study(path: Path) -> None:
    from skcontact.tuning.storage import make_storage, open_study, quiet_optuna, storage_errors

    url = f"sqlite:///{path}"
    with quiet_optuna():
        storage = make_storage(url)  # what tune() does first ...
        try:
            with storage_errors(url):  # ... then open_study, and it counts the trials
                study = open_study(storage, study_name="fuzz", directions=["maximize"])
                study.get_trials(deepcopy=False, states=None)
        finally:
            storage.engine.dispose()


def targets() -> dict[str, Target]:
    from skcontact.datasets import ContactSetFileError, RecordingFormatError
    from skcontact.deployment import ModelFileError
    from skcontact.tuning.storage import StudyStorageError

    return {
        "raw": Target("raw", (RecordingFormatError,), _raw_case, _open_raw),
        "model": Target("model", (ModelFileError,), _model_case, _open_model),
        "npz": Target("npz", (ContactSetFileError,), _npz_case, _open_npz),
        "study": Target("study", (StudyStorageError,), _study_case, _open_study),
    }


# ---------------------------------------------------------------------------- running
class CaseTimeout(BaseException):
    """Raised by the SIGALRM handler when a case runs past its time limit."""


@contextlib.contextmanager
def _alarm(seconds: float):
    def handler(signum, frame):
        raise CaseTimeout

    previous = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def run_case(target: Target, seed_path: Path, case: int, base_seed: int, workdir: Path,
             timeout: float | None = None) -> tuple[str, float, str]:
    """Run one case: ``(outcome, seconds, detail)``; outcome ``ok``, a documented
    exception's name, ``UNDOCUMENTED <type>`` or ``HANG`` (alarm isolation only)."""
    rng = np.random.default_rng([base_seed, zlib.crc32(target.name.encode()), case])
    case_dir = Path(tempfile.mkdtemp(dir=workdir))
    try:
        path = target.make_case(seed_path, case_dir, rng)
        start = time.perf_counter()
        try:
            with _alarm(timeout) if timeout else contextlib.nullcontext():
                target.open(path)
            outcome, detail = "ok", ""
        except CaseTimeout:
            outcome, detail = "HANG", f"over {timeout} s"
        except target.documented as error:
            outcome, detail = type(error).__name__, str(error)[:300]
        except Exception as error:  # what the campaign is looking for
            outcome = f"UNDOCUMENTED {type(error).__module__}.{type(error).__name__}"
            detail = "".join(traceback.format_exception(error)[-3:])[-1500:]
        return outcome, time.perf_counter() - start, detail
    finally:
        shutil.rmtree(case_dir, ignore_errors=True)


@dataclass
class Report:
    """Outcomes of a campaign, per target."""

    outcomes: dict[str, Counter] = field(default_factory=dict)
    max_seconds: dict[str, float] = field(default_factory=dict)
    total_seconds: dict[str, float] = field(default_factory=dict)
    examples: dict[str, dict[str, str]] = field(default_factory=dict)
    failures: list[tuple[str, int, str, str]] = field(default_factory=list)

    slowest: dict[str, int] = field(default_factory=dict)
    seconds: dict[str, list] = field(default_factory=dict)
    rerun_seconds: dict[str, float] = field(default_factory=dict)

    def add(self, target: str, case: int, outcome: str, seconds: float, detail: str):
        self.outcomes.setdefault(target, Counter())[outcome] += 1
        self.seconds.setdefault(target, []).append(seconds)
        if seconds >= self.max_seconds.get(target, 0.0):
            self.slowest[target] = case
        self.max_seconds[target] = max(self.max_seconds.get(target, 0.0), seconds)
        self.total_seconds[target] = self.total_seconds.get(target, 0.0) + seconds
        self.examples.setdefault(target, {}).setdefault(outcome, detail)
        if outcome.startswith(("UNDOCUMENTED", "HANG")):
            self.failures.append((target, case, outcome, detail))

    def n_cases(self, target: str | None = None) -> int:
        counters = [self.outcomes[target]] if target else self.outcomes.values()
        return sum(sum(c.values()) for c in counters)


def run_alarm(names, n_cases: int, base_seed: int = 0, timeout: float = 10.0,
              workdir=None, seeds: dict[str, Path] | None = None) -> Report:
    """Run ``n_cases`` cases per target in this process, each under ``SIGALRM``
    (``seeds``: valid files from :func:`make_seed_files`, made here if None)."""
    report = Report()
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        seeds = seeds or make_seed_files(Path(tmp) / "seeds")
        all_targets = targets()
        for name in names:
            for case in range(n_cases):
                outcome, seconds, detail = run_case(
                    all_targets[name], seeds[name], case, base_seed, Path(tmp), timeout)
                report.add(name, case, outcome, seconds, detail)
    return report


def _worker(connection, names, n_cases, base_seed, tmp, start):
    """Child process: run the cases from ``start`` on, sending each result."""
    import torch

    torch.set_num_threads(1)
    seeds = {name: Path(tmp) / "seeds" / p for name, p in
             (("raw", "recording"), ("model", "model.skc"), ("npz", "contacts.npz"),
              ("study", "study.db"))}
    all_targets = targets()
    jobs = [(name, case) for name in names for case in range(n_cases)]
    for index in range(start, len(jobs)):
        name, case = jobs[index]
        connection.send(("start", index))
        outcome, seconds, detail = run_case(all_targets[name], seeds[name], case, base_seed,
                                            Path(tmp))
        connection.send(("done", index, outcome, seconds, detail))
    connection.send(("end",))


def run_isolated(names, n_cases: int, base_seed: int = 0, timeout: float = 10.0,
                 progress: bool = True) -> Report:
    """Run the cases in a watched child process; a case past ``timeout`` is a hang."""
    report = Report()
    jobs = [(name, case) for name in names for case in range(n_cases)]
    context = multiprocessing.get_context("fork")
    with tempfile.TemporaryDirectory() as tmp:
        make_seed_files(Path(tmp) / "seeds")
        start = 0
        while start < len(jobs):
            parent, child = context.Pipe()
            process = context.Process(
                target=_worker, args=(child, names, n_cases, base_seed, tmp, start))
            process.start()
            child.close()
            current = None
            while True:
                if not parent.poll(timeout if current is not None else 600):
                    if current is None:
                        raise RuntimeError("the fuzz worker did not start")
                    name, case = jobs[current]
                    report.add(name, case, "HANG", timeout, f"no result within {timeout} s")
                    process.kill()
                    process.join()
                    start = current + 1
                    break
                try:
                    message = parent.recv()
                except EOFError:  # the worker died (e.g. a crash in C code)
                    process.join()
                    if current is not None:
                        name, case = jobs[current]
                        report.add(name, case, f"UNDOCUMENTED crash (exit {process.exitcode})",
                                   0.0, "worker process died")
                        start = current + 1
                    break
                if message[0] == "start":
                    current = message[1]
                elif message[0] == "done":
                    _, index, outcome, seconds, detail = message
                    name, case = jobs[index]
                    report.add(name, case, outcome, seconds, detail)
                    current = None
                    if progress and (index + 1) % 250 == 0:
                        print(f"  {index + 1}/{len(jobs)} cases", flush=True)
                else:
                    process.join()
                    start = len(jobs)
                    break
        # the slowest case of each target once more, alone: a slow parse or a load spike?
        seeds = {name: Path(tmp) / "seeds" / p for name, p in
                 (("raw", "recording"), ("model", "model.skc"), ("npz", "contacts.npz"),
                  ("study", "study.db"))}
        all_targets = targets()
        for name, case in report.slowest.items():
            _, seconds, _ = run_case(all_targets[name], seeds[name], case, base_seed,
                                     Path(tmp), timeout)
            report.rerun_seconds[name] = seconds
    return report


# ---------------------------------------------------------------------------- report
def markdown(report: Report, args, wall_s: float) -> str:
    lines = [
        "# Fuzzing the file readers",
        "",
        f"`python verification/fuzz.py --cases {args.cases} --seed {args.seed} --timeout "
        f"{args.timeout}` ({args.isolation} isolation) on {platform.platform()}, Python "
        f"{platform.python_version()}, {os.cpu_count()} CPUs; {wall_s:.0f} s wall time.",
        "",
        "Each case damages a valid file skcontact wrote (see the docstring of "
        "`verification/fuzz.py` for the mutations) and opens it with the reader; the outcome is "
        "`ok` (the damaged file was still valid), the documented exception, or a failure "
        "(an undocumented exception, a crash, or a hang past the time limit).",
        "",
        "| target | reader | cases | outcomes | undocumented / hangs | max s per case "
        "(case) | mean / 99th pct. ms per case |",
        "|---|---|---:|---|---:|---:|---:|",
    ]
    readers = {
        "raw": "`read_recording`", "model": "`skcontact.load`",
        "npz": "`read_contact_set`", "study": "`tuning.storage.open_study` (SQLite)",
    }
    for name in report.outcomes:
        counts = report.outcomes[name]
        n = sum(counts.values())
        bad = sum(v for k, v in counts.items() if k.startswith(("UNDOCUMENTED", "HANG")))
        outcome_text = ", ".join(f"{k} {v}" for k, v in counts.most_common())
        lines.append(
            f"| {name} | {readers[name]} | {n} | {outcome_text} | {bad} | "
            f"{report.max_seconds[name]:.3f} ({report.slowest[name]}) | "
            f"{1000 * report.total_seconds[name] / n:.1f} / "
            f"{1000 * np.percentile(report.seconds[name], 99):.1f} |"
        )
    total = report.n_cases()
    lines += ["", f"Total: {total} cases, {len(report.failures)} failures.", ""]
    if report.rerun_seconds:
        reruns = ", ".join(f"{name} {seconds:.3f} s" for name, seconds in
                           report.rerun_seconds.items())
        lines += [
            "Times are wall-clock on a shared, loaded machine. The slowest case of each "
            f"target, run once more alone after the campaign: {reruns}.", "",
        ]
    lines += ["## One message per outcome", ""]
    for name, examples in report.examples.items():
        for outcome, detail in examples.items():
            if outcome != "ok":
                text = " ".join(detail.split())[:240].replace("|", "\\|")
                lines.append(f"- **{name}**, {outcome}: `{text}`")
    if report.failures:
        lines += ["", "## Failures", ""]
        for name, case, outcome, detail in report.failures[:50]:
            lines += [f"- {name} case {case}: {outcome}", "", "```", detail.strip(), "```", ""]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--cases", type=int, default=1250, help="cases per target")
    parser.add_argument("--targets", nargs="+", default=list(TARGET_NAMES),
                        choices=TARGET_NAMES)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds per case")
    parser.add_argument("--isolation", choices=("process", "alarm"), default="process")
    parser.add_argument("--no-save", action="store_true")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    if args.isolation == "process":
        report = run_isolated(args.targets, args.cases, args.seed, args.timeout)
    else:
        report = run_alarm(args.targets, args.cases, args.seed, args.timeout)
    text = markdown(report, args, time.perf_counter() - start)
    print(text)
    if not args.no_save:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(text)
        print(f"wrote {RESULTS}")
    return 1 if report.failures else 0


if __name__ == "__main__":
    sys.exit(main())
