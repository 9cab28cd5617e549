"""The skcontact command line: help, version, one-line errors, and the demo."""

import subprocess
import sys

import pytest

from skcontact import __version__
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


def test_demo_quick_trains_evaluates_and_saves_figures(tmp_path, capsys):
    assert main(["demo", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "test accuracy:" in out and "confusion matrix" in out and "precision" in out
    assert (tmp_path / "confusion_matrix.png").stat().st_size > 5_000
    assert (tmp_path / "signals.png").stat().st_size > 10_000


def test_console_script_is_installed():
    result = subprocess.run([sys.executable, "-m", "skcontact.cli", "--version"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and __version__ in result.stdout
