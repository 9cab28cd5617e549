"""Simulated contact sets: the generated plans, made on first use and cached per user, and
the built-in data set's regeneration.

:func:`load_simulated_contacts` gives the contacts of a generated plan's first ``n``
recordings (:mod:`skcontact.simulation.generated`: ``"training"``, ``"calibration"``,
``"robot-b"``, ``"new-motions"``, ``"more-motions"``), simulating the recordings its cache
lacks, as scikit-learn's ``fetch_*`` functions download what their data home lacks.
:func:`simulated_fit_and_calibration` joins them into the recordings to fit a classifier
on and those to calibrate its guarantee on.

The cache (:func:`simulated_cache_dir`) is the user's cache folder
(``platformdirs.user_cache_dir("skcontact")``), or the folder of the ``SKCONTACT_CACHE``
environment variable, or ``cache=``. Each recording is one file, written atomically by the
process that asked for it, so an interrupted job resumes where it stopped and two
processes may fill one cache at once (at worst both simulate a recording; the result is
the same).

:func:`build_panda_contacts` regenerates the built-in data files
(:mod:`skcontact.datasets.builtin`) from the simulator, bit for bit on the platform they
record (:func:`simulation_platform`)::

    python -m skcontact.datasets.simulated --out src/skcontact/datasets/data
    python -m skcontact.datasets.simulated --split benchmark

This is the one module of :mod:`skcontact.datasets` that asks :mod:`skcontact.simulation`
(and so MuJoCo, the ``sim`` extra) for anything; it imports it where a recording is
simulated, so that reading the data sets needs no MuJoCo.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
import warnings
from numbers import Integral
from pathlib import Path

import numpy as np

from ..utils import atomic_write, progress_bar, require_extra
from .builtin import (
    DATASET_VERSION,
    SEED,
    SPLITS,
    load_panda_contacts,
    read_contact_set,
    split_file_name,
    write_contact_set,
)
from .contacts import ContactSet, extract_contacts

#: Environment variable naming the cache folder (instead of the user's cache folder).
CACHE_ENV = "SKCONTACT_CACHE"
#: Contacts per recording a plan asks for (passes of the back-and-forth motion).
N_PASSES = 4
#: Recordings of each plan that :func:`simulated_fit_and_calibration` uses by default.
DEFAULT_RECORDINGS = 340


def simulated_cache_dir(cache=None) -> Path:
    """The folder the simulated recordings are cached in.

    ``cache`` if given, else the ``SKCONTACT_CACHE`` environment variable if set, else
    the user's cache folder for skcontact (``platformdirs.user_cache_dir("skcontact")``:
    ``~/.cache/skcontact`` on Linux, ``~/Library/Caches/skcontact`` on macOS,
    ``%LOCALAPPDATA%\\skcontact\\Cache`` on Windows). The recordings go into its
    ``simulated-v{DATASET_VERSION}/{plan}/`` subfolders.

    Examples
    --------
    >>> simulated_cache_dir("/tmp/my-cache").as_posix()
    '/tmp/my-cache'
    """
    if cache is not None:
        return Path(cache).expanduser()
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]).expanduser()
    import platformdirs

    return Path(platformdirs.user_cache_dir("skcontact"))


def _plan_folder(cache, plan: str) -> Path:
    return simulated_cache_dir(cache) / f"simulated-v{DATASET_VERSION}" / plan


def _recording_path(folder: Path, position: int) -> Path:
    return folder / f"{position:05d}.npz"


def _diverged_path(folder: Path, position: int) -> Path:
    return folder / f"{position:05d}.diverged.json"


def simulate_contacts(spec: dict, position: int):
    """The contacts of one plan entry's recording (:func:`extract_contacts`), recording id
    ``position``; None where its simulation diverges. Runs in a joblib worker.

    Examples
    --------
    >>> from skcontact.simulation.generated import generated_plan
    >>> spec = {**generated_plan("calibration", 1)[0], "n_passes": 1}
    >>> simulate_contacts(spec, 7).groups.tolist()  # doctest: +SKIP
    [7]
    """
    from ..simulation import SimulationDiverged, simulate_recording  # needs MuJoCo

    try:
        recording = simulate_recording(**spec)
    except SimulationDiverged:
        return None
    contacts = extract_contacts([recording])
    for table in (contacts.meta, contacts.dropped):
        if len(table):
            table["recording"] = position
    return contacts


def load_simulated_contacts(plan: str, n_recordings: int, *, cache=None, n_jobs: int = -1,
                            progress: bool = True) -> ContactSet:
    """The contacts of a generated plan's first ``n_recordings`` recordings, simulated on
    first use and cached.

    What the cache lacks is simulated in parallel through joblib (``n_jobs`` processes, or
    the backend of an enclosing ``joblib.parallel_config``, e.g. ``backend="dask"`` on a
    dask.distributed cluster), about 1.4 CPU seconds a recording, with one progress bar
    over the whole job; each recording is written to the cache as soon as it is done.
    Every recording has its own seed in the plan, so the contacts are the same whatever
    ``n_jobs`` or backend, and whichever process simulated them. A recording whose
    simulation diverges in MuJoCo is left out (the cache remembers it) and a warning
    names it; the job goes on.

    Parameters
    ----------
    plan : {"training", "calibration", "robot-b", "new-motions", "more-motions"}
        The plan (:data:`skcontact.simulation.generated.PLANS`): ``"training"`` to train
        on, ``"calibration"`` (other placements) to calibrate on; the nominal robot on the
        paper's five motions, placements in no built-in split. ``"robot-b"``: another
        robot; ``"new-motions"``, ``"more-motions"``: motions none of the paper's.
    n_recordings : int
        How many recordings, from the plan's first (1 to the plan's size: 1,360 for
        ``"training"``, 680 for ``"calibration"``); any first ``n`` are balanced over
        motions and classes to within one block of setups.
    cache : path-like or None
        The cache folder; None: :func:`simulated_cache_dir`.
    n_jobs : int, default=-1
        joblib workers (-1: all cores).
    progress : bool, default=True
        Show a progress bar (count, rate and time left) on stderr while simulating.

    Returns
    -------
    ContactSet
        Recording ids (:attr:`ContactSet.groups`) are plan positions, 0 to
        ``n_recordings - 1``, those that diverged missing; ``meta["motion"]`` names each
        contact's motion.

    Raises
    ------
    ValueError
        If ``plan`` or ``n_recordings`` is not one of the above.
    ImportError
        If MuJoCo is not installed (``pip install "skcontact[sim]"``; the plans live in
        :mod:`skcontact.simulation`, reading a filled cache needs it too).

    Examples
    --------
    >>> import tempfile
    >>> data = load_simulated_contacts("calibration", 2, cache=tempfile.mkdtemp(),
    ...                                n_jobs=1, progress=False)  # doctest: +SKIP
    >>> sorted(set(data.groups.tolist()))  # doctest: +SKIP
    [0, 1]
    """
    from ..simulation.generated import check_plan  # needs MuJoCo (its package's __init__)

    size = check_plan(plan).size
    if isinstance(n_recordings, bool) or not isinstance(n_recordings, Integral) \
            or not 1 <= n_recordings <= size:
        raise ValueError(f"n_recordings must be an int from 1 to {size} (the {plan!r} "
                         f"plan's size), got {n_recordings!r}")
    folder = _plan_folder(cache, plan)
    folder.mkdir(parents=True, exist_ok=True)
    n = int(n_recordings)
    missing = [i for i in range(n) if not _recording_path(folder, i).exists()
               and not _diverged_path(folder, i).exists()]
    if missing:
        _simulate_into(folder, plan, n, missing, n_jobs, progress)
    return _read(folder, plan, n)


def _simulate_into(folder: Path, plan: str, n: int, missing: list, n_jobs, progress) -> None:
    """Simulate the plan positions ``missing`` and write each to ``folder`` when done."""
    from joblib import Parallel, delayed  # about 0.2 s: loaded when something is simulated

    from ..simulation.generated import generated_plan  # needs MuJoCo

    specs = generated_plan(plan, n)
    platform = simulation_platform()
    tasks = (delayed(simulate_contacts)({**specs[i], "n_passes": N_PASSES}, i)
             for i in missing)
    results = Parallel(n_jobs=n_jobs, return_as="generator")(tasks)
    desc = f"simulating {len(missing)} {plan!r} recordings"
    for position, contacts in zip(missing, progress_bar(results, len(missing), desc,
                                                        enabled=progress), strict=True):
        if contacts is None:
            spec = specs[position]
            motion = getattr(spec["motion"], "name", spec["motion"])
            with atomic_write(_diverged_path(folder, position), "w") as f:
                json.dump({"plan": plan, "position": position, "motion": motion,
                           "label": spec["label"], **platform}, f)
        else:
            write_contact_set(contacts, _recording_path(folder, position), plan=plan,
                              position=position, n_passes=N_PASSES, **platform)


def _read(folder: Path, plan: str, n: int) -> ContactSet:
    """The cached contacts of positions 0..n-1, a warning naming the diverged ones."""
    parts, diverged = [], []
    for i in range(n):
        path = _recording_path(folder, i)
        if path.exists():
            parts.append(read_contact_set(path))
        else:
            diverged.append(json.loads(_diverged_path(folder, i).read_text()))
    for d in diverged:
        warnings.warn(f"{plan!r} recording {d['position']} ({d['motion']}, {d['label']}) "
                      "diverged in MuJoCo and is left out", UserWarning, stacklevel=3)
    if not parts:
        raise ValueError(f"every one of the {n} {plan!r} recordings diverged")
    data = ContactSet.concat(parts)
    # concat renumbers the recordings 0, 1, ...: give them back their plan positions
    data.meta["recording"] = np.concatenate([p.meta["recording"].to_numpy() for p in parts])
    if len(data.dropped):
        data.dropped["recording"] = np.concatenate(
            [p.dropped["recording"].to_numpy() for p in parts if len(p.dropped)])
    return data


def simulated_fit_and_calibration(n_training: int = DEFAULT_RECORDINGS,
                                  n_calibration: int = DEFAULT_RECORDINGS, *, cache=None,
                                  n_jobs: int = -1, progress: bool = True):
    """Recordings to fit a classifier on and others to calibrate its guarantee on: the
    built-in training split with the first ``n_training`` recordings of the ``"training"``
    plan, and the first ``n_calibration`` of the ``"calibration"`` plan.

    Both plans' placements are in no built-in split and in neither other plan, so the
    benchmark and test splits stay for reporting (:func:`load_simulated_contacts`
    simulates what the cache lacks: about 1.4 CPU seconds a recording).

    Parameters
    ----------
    n_training, n_calibration : int, default=340
        Recordings of each plan.
    cache, n_jobs, progress
        As :func:`load_simulated_contacts`.

    Returns
    -------
    fit_set, calibration_set : ContactSet
        The fit set's ids are the training split's, then the simulated ones shifted past
        them (:meth:`ContactSet.concat`); the calibration set's are plan positions.

    Examples
    --------
    >>> fit_set, calibration_set = simulated_fit_and_calibration()  # doctest: +SKIP
    >>> len(np.unique(fit_set.groups)), len(np.unique(calibration_set.groups))  # doctest: +SKIP
    (425, 340)
    """
    options = {"cache": cache, "n_jobs": n_jobs, "progress": progress}
    training = load_simulated_contacts("training", n_training, **options)
    calibration = load_simulated_contacts("calibration", n_calibration, **options)
    return ContactSet.concat([load_panda_contacts("train"), training]), calibration


def simulation_platform() -> dict:
    """What the simulated arrays' float rounding depends on: MuJoCo, NumPy and the CPU.

    Returns
    -------
    dict
        ``mujoco_version``, ``numpy_version`` and ``cpu`` (model name and vector
        instruction sets, which pick MuJoCo's and NumPy's kernels).

    Examples
    --------
    >>> sorted(simulation_platform())
    ['cpu', 'mujoco_version', 'numpy_version']
    """
    mujoco = require_extra("sim", "simulation_platform")
    return {
        "mujoco_version": mujoco.__version__,
        "numpy_version": np.__version__,
        "cpu": _cpu(),
    }


def _cpu() -> str:
    model, flags = platform.processor() or platform.machine(), set()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                if key.strip() == "model name":
                    model = value.strip()
                elif key.strip() == "flags":
                    flags = set(value.split())
                    break
    except OSError:
        pass
    simd = sorted(flags & {"sse4_2", "avx", "avx2", "fma", "avx512f", "avx512vl", "amx_tile"})
    return " ".join([model, *simd])


def build_panda_contacts(
    out_dir, *, splits=SPLITS, n_jobs: int = -1, progress: bool = True
) -> list[Path]:
    """Simulate the splits and write the built-in data files into ``out_dir``.

    Deterministic: the same package version and :func:`simulation_platform` (MuJoCo and
    NumPy versions, CPU) give identical arrays whatever ``n_jobs`` is (each recording has
    its own seed); the files record that platform
    (:func:`~skcontact.datasets.panda_contacts_info`). Another platform gives the same
    arrays up to float rounding (:data:`~skcontact.datasets.builtin.REGENERATION_TOLERANCE`;
    seen here: MuJoCo 4.0.1 against 4.1.0, and two CPU models, differ in about 1 value in
    4,000, by at most 1.1e-8 of the channel's magnitude); another MuJoCo minor version
    simulates other signals for the same contacts
    (:data:`~skcontact.datasets.builtin.OTHER_MUJOCO_MIN_CORRELATION`: the shipped files are
    MuJoCo 4.1.0's). Each split draws from its own random streams, so building one split
    alone gives the same file as building all.
    Needs MuJoCo (``pip install ".[sim]"``); on 2 shared cores (version 3, MuJoCo 4.1.0,
    load averages 5-9) 3 and 1.5 minutes for train and test, 25 for the benchmark
    (about 12 CPU minutes for all three).

    Parameters
    ----------
    out_dir : str or path-like
        Folder to write ``panda_contacts_<split>.npz`` into (created if missing).
    splits : sequence of str, default=SPLITS
        Which of :data:`~skcontact.datasets.builtin.SPLITS` to build.
    n_jobs : int, default=-1
        Parallel workers (-1: all cores).
    progress : bool, default=True
        Show a progress bar on stderr.

    Returns
    -------
    list of Path
        The files written, one per split.

    Examples
    --------
    >>> build_panda_contacts("/tmp/panda-data", splits=["test"])  # doctest: +SKIP
    [PosixPath('/tmp/panda-data/panda_contacts_test.npz')]
    """
    from ..simulation import simulate_split  # needs MuJoCo, the `sim` extra

    splits = [splits] if isinstance(splits, str) else list(splits)
    if not splits:
        raise ValueError(f"splits must name at least one of {SPLITS}, got none")
    files = [split_file_name(split) for split in splits]
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for split, file_name in zip(splits, files, strict=True):
        recordings = simulate_split(split, random_state=SEED, n_jobs=n_jobs, progress=progress)
        contacts = extract_contacts(recordings)
        written.append(write_contact_set(
            contacts, out_dir / file_name, version=DATASET_VERSION, seed=SEED,
            split=split, **simulation_platform(),
        ))
    return written


def main(argv=None) -> int:
    """Rebuild the built-in data files: ``python -m skcontact.datasets.simulated``.

    Examples
    --------
    >>> main(["--split", "test", "--out", "/tmp/panda-data"])  # doctest: +SKIP
    test: wrote /tmp/panda-data/panda_contacts_test.npz (0.97 MB) in 95 s
    0
    """
    parser = argparse.ArgumentParser(description="Rebuild the built-in data set.",
                                     allow_abbrev=False)
    parser.add_argument("--out", default=str(Path(__file__).parent / "data"),
                        help="output folder (default: the package's data folder)")
    parser.add_argument("--split", action="append", choices=SPLITS, dest="splits",
                        help="split to build; repeat for several (default: all)")
    parser.add_argument("--n-jobs", type=int, default=-1)
    args = parser.parse_args(argv)
    for split in args.splits or SPLITS:
        start = time.perf_counter()
        (path,) = build_panda_contacts(args.out, splits=[split], n_jobs=args.n_jobs)
        print(f"{split}: wrote {path} ({path.stat().st_size / 1e6:.2f} MB) in "
              f"{time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
