"""Study storage: RDB URLs with heartbeats, and exact trial claims across worker processes.

* ``sqlite:///study.db`` (the embedded default of ``skcontact tune``) and any other Optuna
  RDB URL (``postgresql://user:pw@host/db``, ``mysql+pymysql://...``) become an
  :class:`optuna.storages.RDBStorage` with a heartbeat: a worker killed mid-trial (even by
  SIGKILL) leaves a trial whose heartbeat stops, and the next worker to look marks it
  failed after ``grace_period`` seconds. Completed trials are committed as they finish.
* Several workers share one study through its storage (a SQLite file for workers on one
  machine, PostgreSQL or another server for workers on many); each stops once the study
  holds enough finished trials (Optuna's ``MaxTrialsCallback``), so concurrent workers may
  overshoot by at most ``n_workers - 1`` trials.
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


def _sqlite_path(url: str) -> str | None:
    database = sqlalchemy.engine.make_url(url).database
    return None if not database or database == ":memory:" else os.path.abspath(database)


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
