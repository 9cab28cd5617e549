"""The networks beside MiniRocket and sktime's ConvTran on sktime's UEA data sets.

BasicMotions and JapaneseVowels, each on its own train/test split: LSTMClassifier,
GRUClassifier and ConvTranClassifier, the fast MiniRocketClassifier and sktime's
RocketClassifier(minirocket), and sktime's ConvTranClassifierTorch with the same size and
training; accuracy (mean ± std over seeds), fit and predict times. Runs
``skcontact benchmark --part uea`` and writes ``benchmarks/results/uea.{csv,md}``:

    python benchmarks/bench_uea.py            # full run: 3 seeds, 50 epochs
    python benchmarks/bench_uea.py --quick    # BasicMotions, 1 seed, 2 epochs, temp folder

JapaneseVowels is variable-length (7-29 steps): series are zero-padded at the end to 29,
the longest *test* series (the training maximum is 26).
"""

from __future__ import annotations

import sys

from bench_paper import run

if __name__ == "__main__":
    sys.exit(run("uea", sys.argv[1:]))
