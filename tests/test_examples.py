"""Every example runs end to end in its quick mode and reports what it promises."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.checkout("examples")

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))

NUMBER = r"([01](?:\.\d+)?)"  # an accuracy in [0, 1]

#: What each example's quick run must print (regular expressions, every one must match).
PROMISES = {
    "baselines": [rf"class prior \(floor\)\s+accuracy {NUMBER}",
                  rf"MiniRocket \(fast path\)\s+accuracy {NUMBER}",
                  r"sktime evaluate, 3 folds by recording: accuracy per fold \[[\d., ]+\]"],
    "grid_search": [rf"GridSearchCV, routing off: 4 candidates, best {NUMBER} with",
                    rf"RandomizedSearchCV, routing on : 2 draws from the joint space, best "
                    rf"{NUMBER}"],
    "own_arrays": [rf"test accuracy over \d+ contacts: {NUMBER}",
                   r"decision latency: 120 ms after onset"],
    "quickstart": [rf"test accuracy: {NUMBER} over \d+ contacts",
                   r"loaded back: identical predictions"],
    "sim_to_real": [rf"pretrained on simulation only\s+{NUMBER}",
                    rf"pretrained \+ fine-tuned\s+{NUMBER}",
                    rf"trained from scratch on the small set\s+{NUMBER}"],
    "streaming": [r"online replay of the \d+ test contacts = offline predict: True",
                  r"exact early stop: same decisions True"],
    "tune_with_optuna": [r"paper's LSTM configuration, same folds: [\d.]+ \(best trial: [\d.]+\)",
                         r"exported \S+best_params\.json and \S+best_model\.skc"],
}


#: Examples that read an input they cannot make themselves, and the test that runs them.
NEEDS_INPUT = {
    "bundle_reader": "tests/deployment/test_bundle.py runs it on freshly exported bundles"}


def test_every_example_has_its_promises():
    assert sorted([*PROMISES, *NEEDS_INPUT]) == sorted(script.stem for script in EXAMPLES)


@pytest.mark.slow
@pytest.mark.parametrize("script", [s for s in EXAMPLES if s.stem not in NEEDS_INPUT],
                         ids=lambda p: p.stem)
def test_example_runs_in_quick_mode(script):
    result = subprocess.run(
        [sys.executable, str(script), "--quick"], capture_output=True, text=True, timeout=600
    )
    assert result.returncode == 0, result.stderr[-3000:]
    for promise in PROMISES[script.stem]:
        match = re.search(promise, result.stdout)
        assert match, f"{script.name} should print /{promise}/:\n{result.stdout[-2000:]}"
        assert all(0.0 <= float(value) <= 1.0 for value in match.groups())
    assert "\x1b[" not in result.stdout, "no terminal colour codes in a pipe"
