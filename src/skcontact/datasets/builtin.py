"""The built-in data set: simulated Panda contacts in the paper's proportions, and a benchmark.

85 training and 40 test recordings of the MuJoCo simulator (:mod:`skcontact.simulation`),
3 contacts each (255 and 120 kept by the paper's labelling rules), classes human /
aluminium / pvc, five motions with 4-6 object placements per motion (other placements in
the test split); and a benchmark split of 300 recordings (100 per class, 20 further
placements per motion, in neither of the others) for intervals narrow enough to rank
methods. The contact segments ship inside the package
(``skcontact/datasets/data/panda_contacts_<split>.npz``), so loading needs neither
MuJoCo nor a network connection;
:func:`~skcontact.datasets.simulated.build_panda_contacts` regenerates them bit-for-bit
from the simulator (``--split`` builds one split)::

    python -m skcontact.datasets.simulated --out src/skcontact/datasets/data
    python -m skcontact.datasets.simulated --split benchmark
"""

from __future__ import annotations

import contextlib
import json
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from ..utils import NPZ_READ_ERRORS, atomic_write
from .contacts import ContactSet
from .exceptions import ContactSetFileError

#: Version of the built-in data set; bumped whenever its content changes (2: recordings
#: numbered in a shuffled order, the MuJoCo version recorded; 3: the contacts' damping
#: ratios refer to the arm's effective mass at the contact, the aluminium profile's impact
#: is nearly inelastic and engages over 2-3 mm, so the arm no longer bounces off it on
#: the forearm motions; same plans, seeds and recording order).
DATASET_VERSION = 3
#: How far arrays regenerated on another platform than the one recorded in the files
#: (:func:`~skcontact.datasets.simulated.simulation_platform`) may differ from the shipped
#: ones, relative to each channel's largest magnitude (float rounding; the same platform
#: regenerates bit for bit).
REGENERATION_TOLERANCE = 1e-4
#: Under another MuJoCo minor version than the files record, the physics itself differs
#: (not only the rounding): the same plans give the same contacts (labels, onsets), whose
#: signals correlate, channel by channel, at least this much with the shipped ones. Seen
#: here (2026-12-21, MuJoCo 4.2.0 against the files' 4.1.0, 13 recordings): 0.911-0.9999,
#: deviations up to 0.85 of a channel's largest magnitude in the velocity errors.
OTHER_MUJOCO_MIN_CORRELATION = 0.9
#: Seed the shipped files were simulated with (the splits draw separate streams from it).
SEED = 0
#: The built-in splits: ``train`` to fit and tune, ``test`` the paper-sized held-out set,
#: ``benchmark`` a large held-out set for ranking methods.
SPLITS = ("train", "test", "benchmark")
_PREFIX = "panda_contacts"


def split_file_name(split: str) -> str:
    """The name of a split's data file, ``panda_contacts_<split>.npz``.

    Raises
    ------
    ValueError
        If ``split`` is not one of :data:`SPLITS`.

    Examples
    --------
    >>> split_file_name("test")
    'panda_contacts_test.npz'
    """
    if split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
    return f"{_PREFIX}_{split}.npz"


def load_panda_contacts(split: str = "train") -> ContactSet:
    """Load the built-in simulated contacts of one split.

    Parameters
    ----------
    split : {"train", "test", "benchmark"}, default="train"
        ``"train"``: the 85 training recordings (255 contacts), to fit and tune on;
        ``"test"``: the 40 test recordings (120 contacts) on other placements, the paper's
        held-out set; ``"benchmark"``: 300 recordings (100 per class, on 100 placements in
        neither of the others; 900 contacts), a held-out set large enough to rank methods
        (95 % intervals of an accuracy, resampling recordings with
        :func:`skcontact.evaluation.statistics.bootstrap_accuracy`, measured ±0.04-0.05 wide on it
        against ±0.12-0.13 on the test split, for a logistic regression and an ExtraTrees
        on one window per contact). 3 contacts per recording: each recording's 4 passes
        give 4 sensor contacts, and the paper's rules keep the first 3 (data set version
        2, whose arm bounced off the aluminium profile, lost some to the duration rule).

    Returns
    -------
    ContactSet
        ``X`` float32 (n_contacts, 21, 100): tau_J, e = q_d - q, de = dq_d - dq for joints
        1-7, 40 samples before the onset and 60 from it on (200 Hz); ``y`` the labels,
        ``groups`` the recording ids (unique within a split), ``meta`` per contact
        (recording, motion, setup, label, contact, onset time, duration, ...).

    Examples
    --------
    >>> train = load_panda_contacts("train")
    >>> train.X.shape, sorted(set(train.y))
    ((255, 21, 100), ['aluminium', 'human', 'pvc'])
    >>> len(set(train.groups)), train.onset_index
    (85, 40)
    >>> len(set(load_panda_contacts("benchmark").groups))
    300
    """
    with _shipped_file(split) as path:
        return read_contact_set(path)


def panda_contacts_info(split: str = "train") -> dict:
    """How the built-in contacts of one split were made: the attributes stored in its file.

    Parameters
    ----------
    split : {"train", "test", "benchmark"}, default="train"

    Returns
    -------
    dict
        ``version`` (:data:`DATASET_VERSION`), ``seed``, ``split``, ``mujoco_version`` (the
        MuJoCo that simulated the arrays:
        :func:`~skcontact.datasets.simulated.build_panda_contacts` reproduces them bit
        for bit under that version), ``features`` and ``before``.

    Examples
    --------
    >>> info = panda_contacts_info("test")
    >>> info["split"], info["version"], info["seed"]
    ('test', 3, 0)
    """
    with _shipped_file(split) as path, np.load(path, allow_pickle=False) as data:
        return json.loads(str(data["header"]))


@contextlib.contextmanager
def _shipped_file(split):
    resource = resources.files("skcontact.datasets") / "data" / split_file_name(split)
    with resources.as_file(resource) as path:
        if not path.exists():
            raise FileNotFoundError(
                f"the built-in data file {path} is missing; reinstall skcontact or rebuild it "
                "with `python -m skcontact.datasets.simulated`"
            )
        yield path


def write_contact_set(contacts: ContactSet, path, **attributes) -> Path:
    """Write a ContactSet as a compressed ``.npz`` readable without pickle.

    ``attributes`` (JSON-serialisable) are stored beside it, e.g. a version and a seed.
    Written to a temporary file of its own, then renamed, so a file is never half written,
    even when two processes write it at once.

    Parameters
    ----------
    contacts : ContactSet
        What to write (segments, meta, dropped contacts, features, onset index).
    path : str or path-like
        The ``.npz`` file to write.
    **attributes
        JSON-serialisable values stored in the file.

    Returns
    -------
    Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from skcontact.datasets import load_panda_contacts, read_contact_set
    >>> test = load_panda_contacts("test")
    >>> first = test.subset(test.groups < 2)                  # two recordings
    >>> path = write_contact_set(first, tempfile.mkdtemp() + "/c.npz", note="two recordings")
    >>> back = read_contact_set(path)
    >>> back.X.shape == first.X.shape, sorted(set(back.groups.tolist()))
    (True, [0, 1])
    """
    path = Path(path)
    arrays = {"X": contacts.X}
    for prefix, table in (("meta", contacts.meta), ("dropped", contacts.dropped)):
        for column in table.columns:
            values = table[column].to_numpy()
            if values.dtype == object:
                values = values.astype(str)
            arrays[f"{prefix}/{column}"] = values
    header = {"features": list(contacts.features), "before": contacts.before, **attributes}
    arrays["header"] = np.array(json.dumps(header, sort_keys=True))
    with atomic_write(path) as f:
        np.savez_compressed(f, **arrays)
    return path


def read_contact_set(path) -> ContactSet:
    """Read a ContactSet written by :func:`write_contact_set` (no pickle involved).

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ContactSetFileError
        (a ValueError) If the file is not a contact-set archive or is damaged: the message
        names the file and the member or field at fault.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from skcontact.datasets import load_panda_contacts
    >>> train = load_panda_contacts("train")
    >>> back = read_contact_set(write_contact_set(train, tempfile.mkdtemp() + "/train.npz"))
    >>> np.array_equal(back.X, train.X), back.y[:3].tolist() == train.y[:3].tolist()
    (True, True)
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no contact-set file {path}")
    field = "the archive"
    try:
        with np.load(path, allow_pickle=False) as data:
            if not hasattr(data, "files"):
                raise ValueError("a single .npy array, not a .npz archive")
            field = "header"
            header = json.loads(str(data["header"]))
            if not isinstance(header, dict):
                raise ValueError(f"expected a JSON object, got {type(header).__name__}")
            features, before = header["features"], header["before"]
            if not (isinstance(features, list) and all(isinstance(f, str) for f in features)):
                raise ValueError(f"'features' must be a list of names, got {features!r}")
            if isinstance(before, bool) or not isinstance(before, int):
                raise ValueError(f"'before' must be an integer, got {before!r}")
            tables = {"meta": {}, "dropped": {}}
            for key in data.files:
                prefix, _, column = key.partition("/")
                if prefix in tables:
                    field = key
                    tables[prefix][column] = data[key]
            field = "X"
            X = data["X"]
            field = "meta"
            meta = pd.DataFrame(tables["meta"])
            field = "dropped"
            dropped = pd.DataFrame(tables["dropped"])
            field = "the contact set"
            return ContactSet(
                X=X, meta=meta, dropped=dropped, features=tuple(features), before=before
            )
    except NPZ_READ_ERRORS as error:
        raise ContactSetFileError(
            f"{path} is not a readable contact-set file ({field}): "
            f"{type(error).__name__}: {error}"
        ) from None
