"""The networks alone on sktime's shipped UEA data sets: BasicMotions and JapaneseVowels.

Trains LSTMClassifier, GRUClassifier and ConvTranClassifier on each data set's own train
split, scores them on its test split, and records accuracy and fit/predict wall times
(median over seeds), with sktime's MiniRocket as the reference when numba is available.

    python benchmarks/bench_uea.py            # full run, writes benchmarks/results/uea.{csv,md}
    python benchmarks/bench_uea.py --quick    # one seed, few epochs (smoke test)

JapaneseVowels is variable-length (7-29 steps): series are zero-padded at the end to 29,
the longest *test* series (the training maximum is 26).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

from skcontact import ConvTranClassifier, GRUClassifier, LSTMClassifier

RESULTS = Path(__file__).parent / "results"


def pad_end(nested: pd.DataFrame, length: int) -> np.ndarray:
    """sktime nested frame -> (n, C, length) float32, zero-padded at the end."""
    out = np.zeros((len(nested), nested.shape[1], length), dtype=np.float32)
    for i, row in enumerate(nested.itertuples(index=False)):
        for c, series in enumerate(row):
            values = np.asarray(series, dtype=np.float32)
            out[i, c, : len(values)] = values
    return out


def load(name: str):
    from sktime.datasets import load_basic_motions, load_japanese_vowels

    if name == "BasicMotions":
        X_train, y_train = load_basic_motions(split="train", return_type="numpy3D")
        X_test, y_test = load_basic_motions(split="test", return_type="numpy3D")
        return X_train.astype(np.float32), y_train, X_test.astype(np.float32), y_test
    X_train, y_train = load_japanese_vowels(split="train", return_type="nested_univ")
    X_test, y_test = load_japanese_vowels(split="test", return_type="nested_univ")
    length = int(X_test.iloc[:, 0].map(len).max())
    return pad_end(X_train, length), np.asarray(y_train), pad_end(X_test, length), np.asarray(
        y_test
    )


def networks(quick: bool, seed: int):
    """Settings for small UEA sets: fixed epochs (no validation split: 40 training series
    are too few to hold some out), larger learning rates and smaller batches than the
    paper's contact-data defaults."""
    epochs = 5 if quick else None
    common = {"train_split": None, "verbose": 0, "random_state": seed}
    return {
        "LSTM": LSTMClassifier(lr=5e-3, batch_size=16, max_epochs=epochs or 100, **common),
        "GRU": GRUClassifier(lr=5e-3, batch_size=16, max_epochs=epochs or 100, **common),
        "ConvTran": ConvTranClassifier(
            module__emb_size=16, module__num_heads=8, lr=1e-3, batch_size=16,
            max_epochs=epochs or 100, **common
        ),
    }


def minirocket(seed: int):
    try:
        from sktime.classification.kernel_based import RocketClassifier
    except ImportError:
        return None
    return RocketClassifier(rocket_transform="minirocket", random_state=seed)


def run(quick: bool, seeds: list[int]) -> pd.DataFrame:
    rows = []
    for dataset in ("BasicMotions", "JapaneseVowels"):
        X_train, y_train, X_test, y_test = load(dataset)
        for seed in seeds:
            models = networks(quick, seed)
            reference = minirocket(seed)
            if reference is not None:
                models["MiniRocket (sktime)"] = reference
            for name, model in models.items():
                start = time.perf_counter()
                model.fit(X_train, y_train)
                fit_s = time.perf_counter() - start
                start = time.perf_counter()
                accuracy = float(np.mean(model.predict(X_test) == y_test))
                predict_s = time.perf_counter() - start
                rows.append({"dataset": dataset, "model": name, "seed": seed,
                             "accuracy": accuracy, "fit_s": fit_s, "predict_s": predict_s})
                print(f"{dataset:15s} {name:20s} seed {seed}: accuracy {accuracy:.3f}  "
                      f"fit {fit_s:6.1f} s  predict {predict_s:5.2f} s", flush=True)
    return pd.DataFrame(rows)


def summarise(results: pd.DataFrame) -> pd.DataFrame:
    grouped = results.groupby(["dataset", "model"], sort=False)
    return pd.DataFrame({
        "accuracy mean": grouped.accuracy.mean(),
        "accuracy min": grouped.accuracy.min(),
        "accuracy max": grouped.accuracy.max(),
        "fit s (median)": grouped.fit_s.median(),
        "predict s (median)": grouped.predict_s.median(),
        "seeds": grouped.seed.count(),
    }).round(3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one seed, 5 epochs")
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args()
    seeds = [0] if args.quick else list(range(args.seeds))
    results = run(args.quick, seeds)
    summary = summarise(results)
    print(summary.to_string())
    if not args.quick:
        RESULTS.mkdir(exist_ok=True)
        results.to_csv(RESULTS / "uea.csv", index=False)
        (RESULTS / "uea.md").write_text(
            "# Networks on sktime's UEA data sets (train split -> test split)\n\n"
            "Command: `python benchmarks/bench_uea.py`; 2-core CPU, one process, times are "
            "wall-clock seconds (median over seeds).\n\n" + summary.to_markdown() + "\n"
        )


if __name__ == "__main__":
    main()
