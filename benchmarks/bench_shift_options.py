"""Options aimed at shift, kept or not by cross-validation on the training split only.

Each option of ``common.window_pipeline`` aimed at shift (``"<method> centred"``: each
contact's channels minus their pre-onset mean; ``"<method> shift-augmented"``: perturbed
copies sized on the measured shifts; ``"<method> tau_J only"``: the joint torques alone)
against its plain method, at 50 / 100 / 200 ms, by leave-one-motion-out cross-validation
on the built-in training split (``skcontact.evaluation.LeaveOneMotionOut``; never the
contacts ``bench_generalisation.py`` scores). An option is kept at a decision time only
where it gains at least ``SELECT_MARGIN`` over the plain method; its scores under every
shift, for the record, are in ``generalisation.md``.

Writes ``shift_options.md`` into ``--out`` (default ``benchmarks/results``), e.g.::

    python benchmarks/bench_shift_options.py --methods Hydra "Hydra centred" \\
        "Hydra shift-augmented" "Hydra tau_J only"

The cross-validated accuracies are cached in ``benchmarks/.cache/shift_options/`` and not
computed again (delete the folder to rerun).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import common
import numpy as np
import pandas as pd

CACHE = common.ExperimentCache("shift_options")
#: Smallest leave-one-motion-out CV gain that keeps an option (a fold's noise is ~0.01).
SELECT_MARGIN = 0.01


def cross_validated(methods) -> pd.DataFrame:
    """Leave-one-motion-out cross-validation on the built-in training split (never the
    scored contacts): the accuracy that may choose between a method and its variant."""
    from sklearn.model_selection import cross_val_predict

    from skcontact.datasets import load_panda_contacts
    from skcontact.evaluation import LeaveOneMotionOut
    from skcontact.utils import torch_threads

    train = load_panda_contacts("train")
    path = CACHE.rows_folder / "select.csv"
    done = pd.read_csv(path) if path.exists() else pd.DataFrame(
        columns=["method", "decision_ms", "lomo_cv_accuracy"])
    rows = done.to_dict("records")
    for method in methods:
        if common.window_pipeline(method, common.DECISIONS[0])[0] in set(done.method):
            continue
        for d in common.DECISIONS:
            name, _, clf = common.window_pipeline(method, d)
            route = "contactclassifier__groups" if hasattr(clf, "steps") else "groups"
            with torch_threads(1):
                pred = cross_val_predict(clf, train.X, train.y,
                                         cv=LeaveOneMotionOut(train.meta["motion"]),
                                         params={route: train.groups})
            rows.append({"method": name, "decision_ms": d,
                         "lomo_cv_accuracy": float(np.mean(pred == train.y))})
            print(f"select {name} {d} ms: {rows[-1]['lomo_cv_accuracy']:.3f}", flush=True)
    frame = pd.DataFrame(rows)
    CACHE.rows_folder.mkdir(parents=True, exist_ok=True)
    frame.to_csv(path, index=False)
    return frame


def page(frame: pd.DataFrame) -> str:
    """The markdown page: every score and each option's verdict."""
    wide = frame.pivot(index="decision_ms", columns="method", values="lomo_cv_accuracy")
    plain = min(wide.columns, key=len)  # the method without an option
    verdicts = []
    for option in (c for c in wide.columns if c != plain):
        change = wide[option] - wide[plain]
        kept = [f"{d:.0f} ms" for d in wide.index if change[d] >= SELECT_MARGIN]
        verdicts.append(f"- {option.removeprefix(plain + ', ')}: "
                        + ", ".join(f"{d:.0f} ms {change[d]:+.3f}" for d in wide.index)
                        + (f" — kept at {', '.join(kept)}" if kept else " — not kept"))
    return "\n".join([
        "# Options aimed at shift, chosen on the training split only", "",
        "Command: `python benchmarks/bench_shift_options.py`. " + common.environment(1), "",
        "Each option is kept at a decision time only where leave-one-motion-out "
        "cross-validation on the built-in training split (never the scored "
        f"contacts) gains at least {SELECT_MARGIN} over the plain method (`{plain}`); "
        "`generalisation.md` shows every option's scores under every shift for the record, "
        "not as a choice.", "", common.markdown_table(frame.round(3)), "",
        "Cross-validated change (option minus plain):", "", *verdicts, ""])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--methods", nargs="+",
                        default=["Hydra", f"Hydra{common.CENTRED}",
                                 f"Hydra{common.SHIFT_AUGMENTED}", f"Hydra{common.TAU_ONLY}"],
                        help="the plain method first, then its variants "
                             "(common.window_pipeline names; default: %(default)s)")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = parser.parse_args(argv)
    frame = cross_validated(args.methods)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "shift_options.md").write_text(page(frame))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
