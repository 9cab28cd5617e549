"""The README's quick-start commands are exactly what CI runs."""

import re
from pathlib import Path

import pytest

pytestmark = pytest.mark.checkout(".ci/run")

ROOT = Path(__file__).resolve().parents[1]


def quick_start_commands():
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"## Quick start.*?```bash\n(.*?)```", readme, re.S).group(1)
    return [line.split("#")[0].strip() for line in block.splitlines() if line.strip()]


def test_ci_runs_the_readme_install_and_test_commands():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    install, test = quick_start_commands()[:2]
    assert install in ci and test in ci
    assert ci.index(install) < ci.index(test)
    assert "torch==2.13.0" in install.split("&&")[0]  # CPU wheel before the package
