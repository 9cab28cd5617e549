"""The frozen catalogue of setups: each motion's named training, test, benchmark placements.

Each motion has a catalogue of training setups (``"s1"``, ``"s2"``, ...), of test setups
(``"t1"``, ...) and of benchmark setups (``"bm1"``, ...) drawn independently, so that test
and benchmark placements differ from training placements (and from each other) while the
motions are the same. The numbers were drawn once and frozen, so that a setup name always
means the same placement; they ship as package data (``simulation/data/catalogue.json``),
read by :func:`read_catalogue` into :data:`CATALOGUE`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .motions import check_motion
from .placement import Setup, draw_setups

#: The file of the frozen catalogue (package data, read by :func:`read_catalogue`).
CATALOGUE_FILE = Path(__file__).parent / "data" / "catalogue.json"


def read_catalogue(path=CATALOGUE_FILE) -> dict[str, dict[str, tuple[tuple, ...]]]:
    """The setup catalogues of a JSON file: split -> motion -> rows of :class:`Setup` fields.

    The file holds, per split (``"train"``, ``"test"``, ``"benchmark"``) and motion, a list
    of rows ``[geom, along, phase, tilt, cross, roll]``; each row becomes a tuple (the
    arguments of :class:`Setup`), each motion's rows a tuple of them. JSON writes a float
    as its shortest repr, so the values read back are the very floats written.

    Parameters
    ----------
    path : str or path-like, default=CATALOGUE_FILE
        The file; by default the package's own (:data:`CATALOGUE`).

    Returns
    -------
    dict

    Examples
    --------
    >>> catalogue = read_catalogue()
    >>> list(catalogue), sorted(catalogue["train"])
    (['train', 'test', 'benchmark'], ['a2', 'a4', 'b11', 'c3', 'c4'])
    >>> catalogue["train"]["a2"][0]
    ('link5_c0', 0.84, 0.685, -0.075, -0.174, 0.124)
    """
    with open(path, encoding="utf-8") as f:
        splits = json.load(f)
    return {split: {motion: tuple(tuple(row) for row in rows)
                    for motion, rows in motions.items()}
            for split, motions in splits.items()}


#: Setup catalogues: split -> motion -> rows of :class:`Setup` fields. Drawn once with
#: ``draw_setups(motion, n, [20250605, k, split], accept=screen_setup)`` (k: motion index,
#: split: 0 train / 1 test / 2 benchmark; ``screen_setup`` of the rigid-joint simulator of
#: commit f8fc86c, which screened all three, see :func:`catalogue`) and frozen, so that a
#: setup name always means the same placement (:data:`CATALOGUE_FILE`).
CATALOGUE = read_catalogue()

#: Prefix of the setup names of each catalogue (``"s1"``, ``"t1"``, ``"bm1"``): "b" alone
#: would give a setup ``"b11"``, the name of a motion.
SETUP_PREFIXES = {"train": "s", "test": "t", "benchmark": "bm"}


def catalogue(motion, split: str = "train") -> dict[str, Setup]:
    """The named setups of a motion: ``"s1"``... training, ``"t1"``... test, ``"bm1"``...
    benchmark.

    The three catalogues were drawn independently (:data:`CATALOGUE`), so no placement is in
    two of them: 4-6 training setups per motion (25 in all, the paper's proportions), 4 test
    setups (20) and 20 benchmark setups (100), the latter for a test set large enough to
    rank methods (``plan_split("benchmark")``).

    Parameters
    ----------
    motion : str or Motion
        Motion name.
    split : {"train", "test", "benchmark"}
        Which catalogue.

    Returns
    -------
    dict of str to Setup

    Examples
    --------
    >>> sorted(catalogue("a2", "test"))
    ['t1', 't2', 't3', 't4']
    >>> len(catalogue("a2", "benchmark")), list(catalogue("a2", "benchmark"))[:2]
    (20, ['bm1', 'bm2'])
    """
    m = check_motion(motion)
    if split not in CATALOGUE:
        raise ValueError(f"split must be one of {tuple(CATALOGUE)}, got {split!r}")
    prefix = SETUP_PREFIXES[split]
    return {f"{prefix}{j + 1}": Setup(*row) for j, row in enumerate(CATALOGUE[split][m.name])}


def catalogued_setups() -> set[Setup]:
    """Every placement of the named catalogues (train, test and benchmark, all motions).

    Examples
    --------
    >>> len(catalogued_setups())                    # 25 train + 20 test + 100 benchmark
    145
    """
    return {Setup(*row) for split in CATALOGUE.values() for rows in split.values()
            for row in rows}


def disjoint_setups(motion, n: int, random_state=None, *, exclude=()) -> list[Setup]:
    """Draw ``n`` setups of a motion that are none of the catalogues' nor of ``exclude``.

    The setups of :func:`draw_setups` (each usable with every object class), minus any
    equal to a catalogued placement (:func:`catalogued_setups`) or to one in ``exclude``;
    such a draw is replaced by the next one of the same stream. Fields are continuous
    draws rounded to 3 decimals, so an exact repeat is rare; this makes it impossible.
    Setup ``j`` depends only on the draws before it, so more setups extend fewer.

    Parameters
    ----------
    motion : str or Motion
    n : int
        Number of setups (>= 1).
    random_state : int, sequence of int, numpy.random.Generator or None
    exclude : iterable of Setup
        Further placements to avoid (another generated set's).

    Returns
    -------
    list of Setup

    Examples
    --------
    >>> setups = disjoint_setups("a2", 2, random_state=[7, 0])  # doctest: +SKIP
    >>> set(setups) & catalogued_setups()  # doctest: +SKIP
    set()
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be an int >= 1, got {n!r}")
    taken = catalogued_setups() | set(exclude)
    rng = np.random.default_rng(random_state)
    out = []
    while len(out) < n:
        for setup in draw_setups(motion, n - len(out), rng):
            if setup not in taken:
                taken.add(setup)
                out.append(setup)
    return out


def resolve_setup(motion, setup) -> tuple[str, Setup]:
    """Name and :class:`Setup` for a catalogue name, a :class:`Setup` or a dict of its fields.

    Examples
    --------
    >>> name, setup = resolve_setup("c4", "bm3")
    >>> name, setup == catalogue("c4", "benchmark")["bm3"]
    ('bm3', True)
    >>> resolve_setup("c4", setup.to_dict())[0]
    'custom'
    """
    m = check_motion(motion)
    if isinstance(setup, Setup):
        return "custom", setup
    if isinstance(setup, dict):
        try:
            return "custom", Setup(**setup)
        except TypeError as exc:
            raise ValueError(f"setup dict must hold the fields of Setup: {exc}") from None
    for split in CATALOGUE:
        named = catalogue(m, split)
        if setup in named:
            return setup, named[setup]
    names = ", ".join(
        f"{SETUP_PREFIXES[split]}1-{SETUP_PREFIXES[split]}{len(CATALOGUE[split][m.name])}"
        for split in CATALOGUE
    )
    raise ValueError(
        f"setup must be a Setup, a dict of its fields or one of motion {m.name!r}'s setups "
        f"({names}), got {setup!r}"
    )
