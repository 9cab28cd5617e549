"""Choose the recommendation per decision-time budget on your own contacts.

Runs skcontact.presets.choose_recommendations: grouped cross-validation of the frontier's
candidates (skcontact.presets.default_candidates, or --candidates) at every budget, then
per budget the best pick (the "accuracy" row) and the best whose streamed compute per
decision stays within --cap ms (the "deployable" row), each pick fitted on all the
contacts and its compute measured. Writes the result as JSON to --out; fit its rows with
recommended_classifier(budget, aim, recommendations=Recommendations.load(FILE)).

--data is a contact-set file (.npz) of skcontact.datasets.write_contact_set: your
recordings cut into contacts (skcontact.datasets.extract_contacts, or any ContactSet)
and written with it. --builtin chooses on the built-in training split instead: what the
package's own skcontact.presets.builtin_recommendations() is (in a source checkout, copy
--out to src/skcontact/presets/data/recommendations.json to replace it); it keeps the
package's human-recall rows where the accuracy row is unchanged (they were chosen by
benchmarks/bench_safety.py, not here). A human-recall row chosen on --data is its
accuracy row.

Compute is timing, and timing is noisy: --compute-from FILE takes the compute of every
pick that FILE recorded instead of measuring it again, so that the cross-validation alone
(deterministic at --random-state) decides. The full run on the built-in split takes about
half an hour on two cores.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .quick import QUICK_NOTE, quick_subset

#: What --quick chooses among, at which budgets, with how many folds.
QUICK_CANDIDATES = ("Hydra", "Hydra prefix")
QUICK_BUDGETS = (50, 100)
QUICK_FOLDS = 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--data", type=Path, default=None,
                        help="contact-set file (.npz of skcontact.datasets.write_contact_set)")
    source.add_argument("--builtin", action="store_true",
                        help="the built-in training split (the package's own choice)")
    parser.add_argument("--out", type=Path, required=True,
                        help="JSON file to write (Recommendations.save)")
    parser.add_argument("--budgets", type=float, nargs="+", default=None,
                        help="budgets in ms, also the decision times cross-validated "
                             "(default: skcontact.presets.BUDGETS_MS)")
    parser.add_argument("--candidates", nargs="+", default=None,
                        help="candidate names such as 'Hydra prefix + augmented' (default: "
                             "skcontact.presets.default_candidates())")
    parser.add_argument("--cap", type=float, default=None,
                        help="per-decision compute cap of the deployable rows, ms "
                             "(default: skcontact.presets.COMPUTE_CAP_MS)")
    parser.add_argument("--cv", type=int, default=3, help="folds (default 3)")
    parser.add_argument("--random-state", type=int, default=0,
                        help="seed of the folds and fits (default 0)")
    parser.add_argument("--jobs", type=int, default=1,
                        help="cross-validation fits at once (default 1)")
    parser.add_argument("--compute-from", type=Path, default=None,
                        help="a recommendations file whose recorded compute is used for "
                             "the picks it measured")
    parser.add_argument("--quick", action="store_true",
                        help=f"a few recordings, candidates {', '.join(QUICK_CANDIDATES)} "
                             f"at {QUICK_BUDGETS} ms, {QUICK_FOLDS} folds: a smoke test")


def run(args) -> int:
    from ..datasets import load_panda_contacts, read_contact_set
    from ..presets import (
        BUDGETS_MS,
        COMPUTE_CAP_MS,
        Recommendations,
        builtin_recommendations,
        choose_recommendations,
    )

    for name in ("cv", "jobs"):
        if getattr(args, name) < 1:
            raise ValueError(f"--{name} must be >= 1, got {getattr(args, name)}")
    cap = COMPUTE_CAP_MS if args.cap is None else args.cap
    if not cap > 0:
        raise ValueError(f"--cap must be a positive number of ms, got {cap:g}")
    budgets = [int(b) if float(b).is_integer() else b
               for b in (BUDGETS_MS if args.budgets is None else args.budgets)]
    contacts = load_panda_contacts("train") if args.builtin else read_contact_set(args.data)
    options = {"budgets_ms": budgets, "candidates": args.candidates, "cv": args.cv}
    if args.quick:
        print(QUICK_NOTE)
        contacts = quick_subset(contacts, args.random_state)
        options = {"budgets_ms": QUICK_BUDGETS, "candidates": QUICK_CANDIDATES,
                   "cv": QUICK_FOLDS, "n_contacts": 20, "repeats": 2}
    recorded = None if args.compute_from is None else Recommendations.load(args.compute_from)
    print(f"choosing on {len(contacts)} contacts of {len(set(contacts.groups))} recordings",
          flush=True)
    start = time.perf_counter()
    chosen = choose_recommendations(
        contacts.X, contacts.y, contacts.groups, compute_cap_ms=cap,
        random_state=args.random_state, n_jobs=args.jobs, compute_from=recorded,
        human_recall_from=builtin_recommendations() if args.builtin else None,
        verbose=True, **options)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    chosen.save(args.out)
    print(chosen.table().to_string(index=False))
    print(f"wrote {args.out} ({time.perf_counter() - start:.0f} s)")
    return 0
