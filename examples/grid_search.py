"""The joint space in scikit-learn's own searches: GridSearchCV and RandomizedSearchCV.

Window geometry, network and voting parameters are ordinary nested parameters of
ContactClassifier, so scikit-learn's searches tune them together. GroupKFold keeps the
contacts of a recording in one fold. With metadata routing on, ContactClassifier.fit
requests ``groups`` by default, so the networks' early-stopping split also holds out whole
recordings; with routing off (scikit-learn's default) only the folds see the groups. The
grid comes from the same default space that ``skcontact.tuning.tune`` samples.

    python examples/grid_search.py [--quick]
"""

import argparse
import time

import numpy as np
import sklearn
import torch
from optuna.distributions import IntDistribution
from sklearn.model_selection import GridSearchCV, GroupKFold, RandomizedSearchCV

from skcontact.datasets import load_panda_contacts
from skcontact.tuning import default_space, paper_pipeline, param_distributions, param_grid


def main(quick: bool = False):
    train = load_panda_contacts("train")
    if quick:
        train = train.sample_recordings(3, random_state=0)
    X, y, groups = train.X, train.y, train.groups
    if quick:
        torch.set_num_threads(1)  # tiny nets on a busy machine: one thread is much faster
    epochs, n_iter, folds = (1, 2, 2) if quick else (12, 10, 3)
    pipeline = paper_pipeline("lstm", max_epochs=epochs, patience=4, verbose=0,
                              ).set_params(random_state=0)
    # tune() prunes parameter sets whose voting windows do not fit the 300 ms after the
    # onset (Δoffset >= 95 ms with N_p = 15); scikit-learn's searches would fail on them
    # (or score them NaN with error_score=np.nan), so keep Δoffset <= 75 ms here
    space = {**default_space("lstm"), "windows__offset_ms": IntDistribution(5, 75, step=5)}
    # a grid over one parameter of each stage: Δoffset, learning rate, N_p (2 values each;
    # --quick: no learning rate)
    stages = ["windows__offset_ms", "vote__n_predictions"] + ["estimator__lr"] * (not quick)
    grid = param_grid({name: space[name] for name in stages}, n_values=2)
    print(f"{len(X)} contacts from {len(np.unique(groups))} recordings; grid {grid}")
    for routing in (False, True):
        with sklearn.config_context(enable_metadata_routing=routing):
            start = time.perf_counter()
            search = GridSearchCV(pipeline, grid, cv=GroupKFold(n_splits=folds),
                                  error_score="raise").fit(X, y, groups=groups)
            print(f"GridSearchCV, routing {'on ' if routing else 'off'}: "
                  f"{len(search.cv_results_['params'])} candidates, best "
                  f"{search.best_score_:.4f} with {search.best_params_} "
                  f"({time.perf_counter() - start:.0f} s)")
            start = time.perf_counter()
            randomized = RandomizedSearchCV(
                pipeline, param_distributions(space), n_iter=n_iter,
                cv=GroupKFold(n_splits=folds), random_state=0, error_score="raise",
            ).fit(X, y, groups=groups)
            print(f"RandomizedSearchCV, routing {'on ' if routing else 'off'}: {n_iter} "
                  f"draws from the joint space, best {randomized.best_score_:.4f} "
                  f"({time.perf_counter() - start:.0f} s)")
    return search, randomized


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true", help="tiny subset, 1 epoch")
    main(quick=parser.parse_args().quick)
