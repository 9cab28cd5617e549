"""The networks beside MiniRocket and sktime's ConvTran on sktime's UEA data sets.

BasicMotions and JapaneseVowels, each on its own train/test split: LSTMClassifier,
GRUClassifier and ConvTranClassifier, the fast MiniRocketClassifier and sktime's
RocketClassifier(minirocket), and sktime's ConvTranClassifierTorch with the same size and
training; accuracy (mean ± std over seeds), fit and predict times. Writes ``uea.csv`` and
``uea.md`` into ``--out``::

    python benchmarks/bench_uea.py                        # full run: 3 seeds, 50 epochs
    python benchmarks/bench_uea.py --quick --out /tmp/u   # BasicMotions, 1 seed, 2 epochs
    skcontact benchmark --part uea                        # the same, from the command line

The sets are small (40 training series for BasicMotions): the networks train a fixed
number of epochs without a validation split. JapaneseVowels is variable-length (7-29
steps): series are zero-padded at the end to 29, the longest *test* series (the training
maximum is 26).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import common

RESULTS = Path(__file__).resolve().parent / "results"


@dataclass
class Settings(common.Settings):
    """What one run does: the full run, or ``--quick``."""

    sets: tuple = ("BasicMotions", "JapaneseVowels")
    epochs: int = 50
    seeds: tuple = (0, 1, 2)
    minirocket: bool = True
    QUICK: ClassVar[dict] = {"sets": ("BasicMotions",), "epochs": 2, "seeds": (0,),
                             "minirocket": False}


def _pad_end(nested, length: int):
    """sktime nested frame -> (n, C, length) float32, zero-padded at the end."""
    import numpy as np

    out = np.zeros((len(nested), nested.shape[1], length), dtype=np.float32)
    for i, row in enumerate(nested.itertuples(index=False)):
        for c, series in enumerate(row):
            values = np.asarray(series, dtype=np.float32)
            out[i, c, : len(values)] = values
    return out


def load_uea(name: str):
    """BasicMotions or JapaneseVowels as float32 numpy3D train/test arrays.

    JapaneseVowels is variable-length (7-29 steps): zero-padded at the end to 29, the
    longest *test* series (the training maximum is 26).
    """
    import numpy as np
    from sktime.datasets import load_basic_motions, load_japanese_vowels

    if name == "BasicMotions":
        X_train, y_train = load_basic_motions(split="train", return_type="numpy3D")
        X_test, y_test = load_basic_motions(split="test", return_type="numpy3D")
        return X_train.astype(np.float32), y_train, X_test.astype(np.float32), y_test
    X_train, y_train = load_japanese_vowels(split="train", return_type="nested_univ")
    X_test, y_test = load_japanese_vowels(split="test", return_type="nested_univ")
    length = int(X_test.iloc[:, 0].map(len).max())
    return (_pad_end(X_train, length), np.asarray(y_train), _pad_end(X_test, length),
            np.asarray(y_test))


def uea_models(settings: Settings, seed: int) -> dict:
    """Settings for small UEA sets: fixed epochs (no validation split: 40 training series
    are too few to hold some out), larger learning rates and smaller batches than the
    contact defaults; sktime's ConvTran gets our ConvTran's size and training."""
    from sktime.classification.deep_learning.convtran import ConvTranClassifierTorch

    from skcontact import ConvTranClassifier, GRUClassifier, LSTMClassifier
    from skcontact.classifiers.convolution_based import MiniRocketClassifier
    from skcontact.interop import SktimeClassifier

    epochs = settings.epochs
    common = {"train_split": None, "verbose": 0, "random_state": seed, "batch_size": 16,
              "max_epochs": epochs}
    models = {
        "LSTM": LSTMClassifier(lr=5e-3, **common),
        "GRU": GRUClassifier(lr=5e-3, **common),
        "ConvTran": ConvTranClassifier(module__emb_size=16, module__num_heads=8, lr=1e-3,
                                       **common),
        "ConvTran (sktime)": SktimeClassifier(ConvTranClassifierTorch(
            emb_size=16, num_heads=8, dim_ff=256, dropout=0.2, num_epochs=epochs,
            batch_size=16, optimizer="RAdam",
            optimizer_kwargs={"weight_decay": 0.2, "decoupled_weight_decay": True},
            callbacks=None, lr=1e-3, random_state=None), has_proba=True, random_state=seed),
    }
    if settings.minirocket:
        from sktime.classification.kernel_based import RocketClassifier

        models["MiniRocket (fast path)"] = MiniRocketClassifier(random_state=seed)
        models["MiniRocket (sktime)"] = SktimeClassifier(
            RocketClassifier(rocket_transform="minirocket"), random_state=seed)
    return models


def run(settings: Settings, out: Path) -> list[Path]:
    import numpy as np
    import pandas as pd

    from skcontact.evaluation import median_call_ms
    from skcontact.utils import torch_threads

    run_start = time.perf_counter()
    rows = []
    for dataset in settings.sets:
        X_train, y_train, X_test, y_test = load_uea(dataset)
        for seed in settings.seeds:
            for name, model in uea_models(settings, seed).items():
                start = time.perf_counter()
                with torch_threads(settings.threads):
                    model.fit(X_train, y_train)
                fit_s = time.perf_counter() - start
                start = time.perf_counter()
                accuracy = float(np.mean(model.predict(X_test) == y_test))
                predict_s = time.perf_counter() - start
                one_ms = median_call_ms(model.predict, [X_test[:1]], n_repeats=5, warmup=0)
                rows.append({"dataset": dataset, "model": name, "seed": seed,
                             "accuracy": accuracy, "fit_s": fit_s, "predict_s": predict_s,
                             "predict_one_ms": one_ms})
                print(f"{dataset:15s} {name:24s} seed {seed}: accuracy {accuracy:.3f}  fit "
                      f"{fit_s:6.1f} s  predict {predict_s:5.2f} s", flush=True)
    results = pd.DataFrame(rows)
    grouped = results.groupby(["dataset", "model"], sort=False)
    summary = pd.DataFrame({
        "accuracy": grouped.accuracy.apply(common.mean_std),
        "fit s (median)": grouped.fit_s.median().round(2),
        "predict test s (median)": grouped.predict_s.median().round(3),
        "predict 1 series ms (median)": grouped.predict_one_ms.median().round(2),
        "seeds": grouped.seed.count(),
    }).reset_index()
    csv = out / "uea.csv"
    results.to_csv(csv, index=False)
    md = out / "uea.md"
    md.write_text("\n".join([
        "# Networks beside MiniRocket and sktime's ConvTran on sktime's UEA data sets",
        "",
        f"Command: `python benchmarks/bench_uea.py{' --quick' if settings.quick else ''}`. "
        f"{common.environment(settings.threads)}. Total "
        f"{(time.perf_counter() - run_start) / 60:.0f} min.",
        "",
        "Each data set's own train/test split; accuracy mean ± std over seeds "
        f"{', '.join(map(str, settings.seeds))}; networks trained for "
        f"{settings.epochs} epochs without validation split (batch 16; LSTM/GRU lr "
        "5e-3, ConvTran E=16, 8 heads, lr 1e-3), sktime's ConvTranClassifierTorch with the "
        "same size, optimiser, learning rate, batch and epochs (its data loader does not "
        "shuffle; SktimeClassifier shuffles once). JapaneseVowels is zero-padded to 29 "
        "steps. 'predict 1 series' is one call on one series: sktime's RocketClassifier "
        "pays its input checks on every call.",
        "",
        summary.to_markdown(index=False),
        "",
    ]))
    return [csv, md]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    parser.add_argument("--quick", action="store_true",
                        help="BasicMotions, one seed, 2 epochs: a smoke test")
    parser.add_argument("--out", type=Path, default=RESULTS,
                        help="folder for uea.csv and uea.md (default benchmarks/results)")
    parser.add_argument("--seeds", type=common.positive_int, default=None,
                        help="seeds per model (3)")
    common.add_run_options(parser, jobs=None, threads="torch threads")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    written = run(Settings.from_args(args), args.out)
    print(f"uea: {time.perf_counter() - start:.0f} s; wrote " + ", ".join(map(str, written)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
