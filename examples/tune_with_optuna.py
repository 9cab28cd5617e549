"""Tune windowing, network and voting together with Optuna, on the built-in contact set.

Every trial draws Δoffset, Δstep, window mode, the LSTM's size, dropout and learning rate,
and the vote's kind and N_p from the default joint space (extended here by the batch
size), and is scored by cross-validation over whole recordings; the median pruner stops
trials whose per-epoch validation accuracy falls behind. The study lives in a SQLite file:
run the script again and it resumes. Then the best trial is compared with the paper's
LSTM configuration under the same folds, a two-objective study (accuracy vs decision
latency) prints its Pareto front, and the best pipeline is exported.

    python examples/tune_with_optuna.py [--quick] [--storage sqlite:///study.db]
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np
import torch
from optuna.distributions import CategoricalDistribution

from skcontact.datasets import load_panda_contacts
from skcontact.tuning import (
    Run,
    Scoring,
    StudyStorage,
    cv_score,
    default_space,
    export_best,
    paper_pipeline,
    tune,
)


def main(quick: bool = False, storage: str | None = None):
    train = load_panda_contacts("train")
    if quick:  # 3 recordings per class, 1 epoch, 2 trials: a smoke test
        train = train.sample_recordings(3, random_state=0)
    X, y, groups = train.X, train.y, train.groups
    if quick:
        torch.set_num_threads(1)  # tiny nets on a busy machine: one thread is much faster
    epochs, patience, n_trials, cv = (1, 1, 2, 2) if quick else (30, 6, 40, 3)
    workdir = Path(tempfile.mkdtemp(prefix="skcontact-tune-"))
    storage = storage or f"sqlite:///{workdir / 'study.db'}"
    print(f"{len(X)} contacts from {len(np.unique(groups))} recordings; study in {storage}")

    space = {**default_space("lstm"),
             "estimator__batch_size": CategoricalDistribution([64, 128, 256])}
    pipeline = paper_pipeline("lstm", max_epochs=epochs, patience=patience, verbose=0)
    run = Run(n_trials=n_trials, random_state=0, progress=False)
    result = tune(pipeline, X, y, groups, space=space, scoring=Scoring(cv=cv),
                  storage=StudyStorage(storage, study_name="lstm-joint"), run=run)
    print(result.summary())

    paper = cv_score(paper_pipeline("lstm", max_epochs=epochs, patience=patience, verbose=0,
                                    ).set_params(random_state=0), X, y, groups, cv=cv)
    print(f"paper's LSTM configuration, same folds: {paper.mean():.4f} "
          f"(best trial: {result.best_trial.value:.4f})")

    latency = tune(pipeline, X, y, groups, space=space,
                   scoring=Scoring(cv=cv, multi_objective=True),
                   storage=StudyStorage(storage, study_name="lstm-latency"), run=run,
                   refit=False)
    print("accuracy vs decision latency, Pareto front:")
    for trial in latency.pareto_front:
        print(f"  trial #{trial.number}: accuracy {trial.values[0]:.4f} at "
              f"{trial.values[1]:g} ms (Δoffset {trial.params['windows__offset_ms']} ms, "
              f"N_p {trial.params['vote__n_predictions']})")

    paths = export_best(result, workdir / "best")
    print(f"exported {paths['params']} and {paths['model']}")
    return result


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true", help="tiny subset, 1 epoch, 2 trials")
    parser.add_argument("--storage", default=None,
                        help="Optuna storage URL (default: a SQLite file in a temp dir)")
    args = parser.parse_args()
    main(quick=args.quick, storage=args.storage)
