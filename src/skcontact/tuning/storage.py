"""Study storage: RDB URLs with heartbeats, and exact trial claims across worker processes.

* ``sqlite:///study.db`` (the embedded default of ``skcontact tune``) and any other Optuna
  RDB URL (``postgresql://user:pw@host/db``, ``mysql+pymysql://...``) become an
  :class:`optuna.storages.RDBStorage` with a heartbeat: a worker killed mid-trial (even by
  SIGKILL) leaves a trial whose heartbeat stops, and the next worker to look marks it
  failed after ``grace_period`` seconds. Completed trials are committed as they finish.
* Several workers share one study through its storage. Before creating a trial a worker
  holds a *claim lock* while it counts the study's trials, so a study stops at exactly the
  requested number: a file lock next to a SQLite database (workers on one machine), a
  PostgreSQL advisory lock (workers on many machines). Other storages have no claim lock;
  concurrent workers may then overshoot by at most ``n_workers - 1`` trials.
* A storage that cannot be opened or read — a damaged SQLite file, rows that are not what
  Optuna wrote — raises :class:`StudyStorageError` naming the storage; an existing SQLite
  file is checked with ``PRAGMA quick_check`` before it is used.
"""

from __future__ import annotations

import contextlib
import json
import os
import sqlite3
import warnings
import zlib

import optuna
import sqlalchemy
from optuna.storages import BaseStorage, RDBStorage

#: Seconds between heartbeats of a running trial, and before a silent one counts as failed.
HEARTBEAT_INTERVAL = 10
GRACE_PERIOD = 30


class StudyStorageError(ValueError):
    """A study storage that cannot be opened or read (names the storage and the problem)."""


# what SQLAlchemy, the sqlite3 driver and Optuna raise for a damaged database: broken
# pages, undecodable text, rows or schema versions that are not what Optuna wrote
_STORAGE_ERRORS = (
    sqlalchemy.exc.SQLAlchemyError, sqlite3.Error, optuna.exceptions.StorageInternalError,
    UnicodeDecodeError, json.JSONDecodeError, RuntimeError, KeyError,
)


def _describe_storage(storage) -> str:
    """The storage's URL (password hidden), or its type."""
    url = storage if isinstance(storage, str) else getattr(storage, "url", None)
    if not isinstance(url, str):
        return type(storage).__name__
    with contextlib.suppress(Exception):
        url = sqlalchemy.engine.make_url(url).render_as_string(hide_password=True)
    return repr(url)


@contextlib.contextmanager
def storage_errors(storage):
    """Turn what a damaged storage raises inside the block into :class:`StudyStorageError`."""
    try:
        yield
    except StudyStorageError:
        raise
    except _STORAGE_ERRORS as error:
        detail = str(error).strip().splitlines()[0] if str(error).strip() else ""
        raise StudyStorageError(
            f"the study storage {_describe_storage(storage)} cannot be opened or read "
            f"({type(error).__name__}: {detail[:300]}); restore it from a backup or use "
            "another storage"
        ) from error


def _check_sqlite_file(url: str) -> None:
    """``PRAGMA quick_check`` of an existing SQLite study file; StudyStorageError if damaged."""
    path = _sqlite_path(url)
    if path is None or not os.path.exists(path):
        return
    with storage_errors(url):
        connection = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=120)
        try:
            rows = connection.execute("PRAGMA quick_check").fetchall()
        finally:
            connection.close()
        if rows != [("ok",)]:
            problems = "; ".join(str(row[0]) for row in rows[:3])
            raise StudyStorageError(
                f"the study storage {_describe_storage(url)} is a damaged SQLite file "
                f"({path}: {problems}); "
                "restore it from a backup or use another storage"
            )


def make_storage(storage, *, heartbeat_interval=HEARTBEAT_INTERVAL, grace_period=GRACE_PERIOD):
    """An Optuna storage from a URL, with heartbeats; storages and None pass through.

    Parameters
    ----------
    storage : str, optuna.storages.BaseStorage or None
        An RDB URL (``sqlite:///study.db``, ``postgresql://...``), a storage object (used as
        is, e.g. a :class:`~optuna.storages.JournalStorage`), or None (in memory, lost when
        the process ends).
    heartbeat_interval, grace_period : int
        Heartbeat settings of a storage built from a URL (seconds); ``heartbeat_interval=None``
        disables them (interrupted trials then stay RUNNING).

    Returns
    -------
    optuna.storages.BaseStorage or None

    Examples
    --------
    >>> storage = make_storage("sqlite:///:memory:", heartbeat_interval=5, grace_period=15)
    >>> type(storage).__name__, storage.get_heartbeat_interval()
    ('RDBStorage', 5)
    """
    if storage is None or isinstance(storage, BaseStorage):
        return storage
    if not isinstance(storage, str) or "://" not in storage:
        raise ValueError(
            "storage must be an Optuna RDB URL such as 'sqlite:///study.db' or "
            f"'postgresql://user:password@host/db', a storage object or None; got {storage!r}"
        )
    engine_kwargs = {}
    if storage.startswith("sqlite"):
        # several local workers write to one file: wait for its lock instead of failing
        engine_kwargs = {"connect_args": {"timeout": 120}}
        _check_sqlite_file(storage)
    with storage_errors(storage):
        if heartbeat_interval is None:
            return RDBStorage(storage, engine_kwargs=engine_kwargs)
        with warnings.catch_warnings():  # heartbeats are "experimental" since Optuna 2.9
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            return RDBStorage(
                storage, engine_kwargs=engine_kwargs,
                heartbeat_interval=int(heartbeat_interval),
                grace_period=None if grace_period is None else int(grace_period),
            )


def open_study(storage, study_name=None, *, directions=("maximize",), sampler=None,
               pruner=None):
    """Create the study, or load it if it exists, and read its trials once.

    What :func:`~skcontact.tuning.tune` does before it runs trials.

    Parameters
    ----------
    storage : str, optuna.storages.BaseStorage or None
        As for :func:`make_storage` (a URL gets the default heartbeats).
    study_name : str or None
    directions : sequence of {"maximize", "minimize"}
    sampler, pruner : optional
        Passed to :func:`optuna.create_study`.

    Returns
    -------
    optuna.Study

    Raises
    ------
    StudyStorageError
        (a ValueError) If the storage cannot be opened or read, e.g. a damaged SQLite file.
    ValueError
        If ``storage`` is neither a URL, a storage nor None.

    Examples
    --------
    >>> study = open_study("sqlite:///:memory:", "demo")
    >>> study.study_name, len(study.trials)
    ('demo', 0)
    """
    storage_object = make_storage(storage)
    with storage_errors(storage):
        study = optuna.create_study(
            storage=storage_object, study_name=study_name, load_if_exists=True,
            directions=list(directions), sampler=sampler, pruner=pruner,
        )
        study.get_trials(deepcopy=False)
    return study


def heartbeat_enabled(storage) -> bool:
    """Whether ``storage`` marks the trials of dead workers failed (RDB with heartbeat)."""
    return isinstance(storage, RDBStorage) and storage.get_heartbeat_interval() is not None


def fail_stale_trials(study) -> None:
    """Mark failed the running trials whose heartbeat stopped (no-op without heartbeats)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        optuna.storages.fail_stale_trials(study)


def _sqlite_path(url: str) -> str | None:
    database = sqlalchemy.engine.make_url(url).database
    return None if not database or database == ":memory:" else os.path.abspath(database)


class ClaimLock:
    """Mutual exclusion of the workers of one study while they count and create trials.

    ``acquire`` blocks until this worker holds the lock; ``release`` may be called more
    than once (the objective releases it as soon as its trial exists). Picklable: the
    lock itself is opened lazily in each process.

    Parameters
    ----------
    url : str or None
        The study's storage URL (None or a storage without a lock: no-op).
    study_name : str
    """

    def __init__(self, url, study_name):
        self.url = url
        self.study_name = study_name
        self._held = None

    def __getstate__(self):
        return {"url": self.url, "study_name": self.study_name, "_held": None}

    def acquire(self) -> None:
        if self._held is not None:
            return
        url = self.url or ""
        if url.startswith("sqlite") and _sqlite_path(url) is not None:
            import fcntl  # POSIX only; imported here so the module loads everywhere

            handle = open(f"{_sqlite_path(url)}.lock", "a")  # held until release()
            fcntl.flock(handle, fcntl.LOCK_EX)
            self._held = ("file", handle)
        elif url.startswith(("postgresql", "postgres")):
            engine = sqlalchemy.create_engine(url, poolclass=sqlalchemy.pool.NullPool)
            connection = engine.connect()
            key = zlib.crc32(f"skcontact-claim:{self.study_name}".encode())
            connection.execute(sqlalchemy.text("SELECT pg_advisory_lock(:key)"), {"key": key})
            self._held = ("postgresql", (engine, connection, key))
        else:
            self._held = ("none", None)

    def release(self) -> None:
        if self._held is None:
            return
        kind, handle = self._held
        self._held = None
        if kind == "file":
            import fcntl

            fcntl.flock(handle, fcntl.LOCK_UN)
            handle.close()
        elif kind == "postgresql":
            engine, connection, key = handle
            connection.execute(sqlalchemy.text("SELECT pg_advisory_unlock(:key)"), {"key": key})
            connection.close()
            engine.dispose()

    def __enter__(self):
        self.acquire()
        return self

    def __exit__(self, *exc_info):
        self.release()


def trial_counts(study) -> dict:
    """Number of the study's trials per state name (``COMPLETE``, ``PRUNED``, ``RUNNING`` ...)."""
    counts = {state.name: 0 for state in optuna.trial.TrialState}
    for trial in study.get_trials(deepcopy=False):
        counts[trial.state.name] += 1
    return counts


@contextlib.contextmanager
def quiet_optuna(quiet: bool = True):
    """Lower Optuna's logging to warnings inside the block (restored afterwards)."""
    previous = optuna.logging.get_verbosity()
    if quiet:
        optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        yield
    finally:
        optuna.logging.set_verbosity(previous)
