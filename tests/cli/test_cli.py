"""The skcontact command line: help, version, one-line errors, and the demo."""

import subprocess
import sys

import pytest

from skcontact import ContactClassifier, __version__
from skcontact.cli import main


def test_version_and_help(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert __version__ in capsys.readouterr().out
    assert main([]) == 2
    assert "demo" in capsys.readouterr().out


def test_user_errors_are_one_line_with_status_2(capsys):
    assert main(["demo", "--epochs", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "skcontact demo: error: --epochs must be >= 1, got 0"


def test_demo_quick_fits_the_recommendation_and_the_paper_pipeline(tmp_path, capsys):
    import numpy as np

    import skcontact
    from skcontact.datasets import load_panda_contacts

    assert main(["demo", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert ("== the recommendation for a 100 ms budget: Hydra on the whole prefix, deciding "
            "at 100 ms ==") in out
    assert "== the paper's best pipeline:" in out
    assert out.count("test accuracy ") == 2 and "confusion matrix" in out and "precision" in out
    # human first among the recalls, each with its counts
    recalls = [line for line in out.splitlines() if line.startswith("recall (measured")]
    assert len(recalls) == 2 and all(": human " in line for line in recalls)
    assert out.count("per-decision compute") == 2
    # streaming reproduces predict (a decision may flip only where an untrained --quick
    # network's window margin is at float rounding; tests/deployment/test_streaming.py
    # checks equality)
    agreement = [int(part.split("%")[0]) for part in out.split("streamed = offline for ")[1:]]
    assert len(agreement) == 2 and min(agreement) >= 90
    for name in ("recommended-100ms.skc", "paper-convtran.skc"):
        assert f"skcontact replay test --model {tmp_path / name}" in out
    assert (tmp_path / "confusion_matrix.png").stat().st_size > 5_000
    assert (tmp_path / "signals.png").stat().st_size > 10_000
    # the pipeline is ContactClassifier()'s default, only the epochs capped by --quick
    net = ContactClassifier().component("estimator")
    assert (f"lr {net.lr:g}, batch {net.batch_size}, at most 2 epochs, early stopping "
            f"after {net.patience} ") in out
    # the saved recommendation is the fitted one: it predicts the test contacts as printed
    test = load_panda_contacts("test")
    model = skcontact.load(tmp_path / "recommended-100ms.skc")
    assert model.decision_latency_ms() == 100.0
    assert np.isin(model.predict(test.X[:6]), model.classes_).all()


def test_demo_budget_picks_the_row_and_no_paper_skips_the_network(tmp_path, capsys):
    assert main(["demo", "--quick", "--no-paper", "--budget", "170", "--out",
                 str(tmp_path)]) == 0
    out = capsys.readouterr().out
    # budgets of 150-199 ms take the 150 ms row: Hydra voting over sliding windows
    assert ("a 170 ms budget: Hydra on sliding 40-sample windows, deciding at 150 ms"
            in out)
    assert "the paper's best pipeline" not in out
    # the exit cascade refuses the quick subset's 9 recordings, naming how many it needs
    assert "refused: calibration data hold 9 recordings" in out and "at least 45" in out
    assert not (tmp_path / "paper-convtran.skc").exists()
    assert (tmp_path / "recommended-150ms.skc").is_file()


def test_demo_budget_below_the_first_row_is_a_one_line_error(capsys):
    assert main(["demo", "--budget", "10"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("skcontact demo: error: --budget must be at least 25 ms (the first "
                   "budget of skcontact.presets.builtin_recommendations()), got 10")


def test_console_script_is_installed():
    result = subprocess.run([sys.executable, "-m", "skcontact.cli", "--version"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and __version__ in result.stdout


# -- bad files: one line on stderr, exit status 2, no traceback ----------------------------
PNG = b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    """A real .skc file of a tiny fitted ContactClassifier."""
    import numpy as np

    import skcontact
    from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote

    rng = np.random.default_rng(0)
    X = rng.normal(size=(12, 21, 100)).astype(np.float32)
    clf = ContactClassifier(
        windows=ContactWindows(step=10), vote=MajorityVote(n_predictions=2),
        estimator=GRUClassifier(module__hidden_size=4, max_epochs=1, verbose=0),
        random_state=0,
    ).fit(X, np.tile(["human", "pvc", "aluminium"], 4))
    return skcontact.save(clf, tmp_path_factory.mktemp("model") / "model.skc")


def bad_files(directory, good):
    """name -> path of a file that is not what a command expects: a PNG, random bytes, an
    empty file, a truncated copy of ``good`` (a real file of the expected kind)."""
    import numpy as np

    contents = {
        "some.png": PNG,
        "random.bin": np.random.default_rng(1).bytes(3000),
        "empty" + good.suffix: b"",
        "truncated" + good.suffix: good.read_bytes()[: good.stat().st_size // 2],
        "model.joblib": b"junk that is no pickle",
    }
    paths = {}
    for name, data in contents.items():
        paths[name] = directory / name
        paths[name].write_bytes(data)
    return paths


def assert_one_line_error(capsys, status, command):
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert status == 2, captured.err
    assert len(lines) == 1 and lines[0].startswith(f"skcontact {command}: error: "), lines
    assert "Traceback" not in captured.err + captured.out


@pytest.mark.parametrize("name", ["some.png", "random.bin", "empty.skc", "truncated.skc",
                                  "model.joblib"])
def test_replay_refuses_a_bad_model_file_in_one_line(tmp_path, model_file, capsys, name):
    path = bad_files(tmp_path, model_file)[name]
    status = main(["replay", "test", "--model", str(path), "--quick", "--quiet"])
    assert_one_line_error(capsys, status, "replay")


@pytest.mark.parametrize("name", ["some.png", "random.bin", "empty.npz", "truncated.npz"])
def test_tune_refuses_a_bad_data_file_in_one_line(tmp_path, capsys, name):
    import numpy as np

    good = tmp_path / "data.npz"
    np.savez_compressed(good, X=np.zeros((6, 21, 100)), y=np.arange(6) % 2, groups=np.arange(6))
    path = bad_files(tmp_path, good)[name]
    pytest.importorskip("optuna")
    status = main(["tune", "--quick", "--data", str(path), "--no-progress",
                   "--storage", f"sqlite:///{tmp_path / 'study.db'}"])
    assert_one_line_error(capsys, status, "tune")


def _long_options():
    """(command, option) for every long option of every command."""
    from skcontact.cli import COMMANDS, build_parser

    parser = build_parser()
    subparsers = next(a for a in parser._actions if a.dest == "command")
    for command in COMMANDS:
        for action in subparsers.choices[command]._actions:
            for option in action.option_strings:
                if option.startswith("--") and option != "--help":
                    yield command, option


@pytest.mark.parametrize(("command", "option"), list(_long_options()))
def test_abbreviated_options_are_refused(command, option, capsys):
    """argparse's prefix matching is off: ``demo --epoch 3`` must not run as ``--epochs 3``."""
    from skcontact.cli import build_parser

    abbreviation = option[:-1]
    positional = {"replay": ["test"],
                  "simulate": ["--plan", "training", "--recordings", "1"],
                  "recommend": ["--builtin", "--out", "chosen.json"]}.get(command, [])
    with pytest.raises(SystemExit) as exit_info:
        build_parser().parse_args([command, *positional, abbreviation, "1"])
    assert exit_info.value.code == 2
    assert f"unrecognized arguments: {abbreviation}" in capsys.readouterr().err


def test_every_argument_parser_refuses_abbreviations():
    """Examples, benchmarks and modules with a main build their parsers the same way."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    files = [p for folder in ("src", "examples", "benchmarks", "verification", "docs",
                              "tests")
             for p in (root / folder).rglob("*.py")]
    calls = 0
    for path in files:
        for call in re.findall(r"ArgumentParser\((.*?)\)\n", path.read_text(), flags=re.S):
            calls += 1
            assert "allow_abbrev=False" in call, path
    assert calls >= 15


@pytest.mark.parametrize("command", [[], ["demo"], ["tune"], ["replay"], ["benchmark"],
                                     ["simulate"], ["guarantee"], ["recommend"]])
def test_help_answers_without_importing_torch_or_scikit_learn(command):
    """``--help`` must answer at once (it used to take 2.6-4.4 s importing torch)."""
    code = ("import sys\nfrom skcontact.cli import main\n"
            f"try:\n    main({[*command, '--help']!r})\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('torch', 'sklearn', 'skorch', 'pandas') "
            "if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert "usage: skcontact" in result.stdout
    assert result.stdout.strip().splitlines()[-1] == "[]"


def test_help_shows_plain_text_not_markup(capsys):
    with pytest.raises(SystemExit):
        main(["demo", "--help"])
    out = capsys.readouterr().out
    assert "``" not in out and ":func:" not in out and "ContactClassifier()" in out
    assert "two figures" in out


def test_guarantee_quick_calibrates_reports_and_saves_a_streamable_guard(tmp_path, capsys):
    out_file = tmp_path / "guard.skc"
    assert main(["guarantee", "--quick", "--recall", "0.9", "--out", str(out_file)]) == 0
    out = capsys.readouterr().out
    assert "calibrated on 'benchmark': 100 recordings with 300 'human' contacts" in out
    assert "expected fraction of its human contacts missed is at most 0.1, with " \
           "probability at least 0.9" in out
    assert "argmax (no guarantee) on 'test': human recall" in out
    assert "guaranteed recall 0.9 on 'test': human recall" in out
    assert f"skcontact replay test --model {out_file}" in out
    assert main(["replay", "test", "--quick", "--quiet", "--model", str(out_file)]) == 0
    assert "model RecallGuarantee(ContactClassifier(HydraClassifier))" in \
        capsys.readouterr().out


@pytest.mark.parametrize(("argv", "message"), [
    (["--calibration", "test"], "--calibration and --test must be different splits"),
    (["--calibration", "train"], "must not be the training split"),
    (["--recall", "0.99", "--confidence", "0.95", "--quick"], "needs at least 299"),
    (["--simulated", "0"], "n_recordings must be an int from 1 to 1360"),
    (["--recall", "1.5"], "--recall must be strictly between 0 and 1, got 1.5"),
])
def test_guarantee_user_errors_are_one_line(argv, message, capsys):
    assert main(["guarantee", *argv]) == 2
    assert message in capsys.readouterr().err
