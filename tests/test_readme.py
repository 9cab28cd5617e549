"""The README: short, its install and test commands exactly what CI runs, its links to
files and headings that exist, its code runnable as printed."""

import re
from pathlib import Path

import numpy as np
import pytest

import skcontact

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
MAX_LINES = 120


def block_after(heading: str, language: str) -> str:
    """The first ``language`` code block under the ``## heading`` section."""
    section = re.search(rf"^## {re.escape(heading)}\n(.*?)(?=^## |\Z)", README, re.S | re.M)
    assert section, f"the README has no '## {heading}' section"
    block = re.search(rf"^```{language}\n(.*?)^```", section.group(1), re.S | re.M)
    assert block, f"the README's '{heading}' section has no {language} block"
    return block.group(1)


def commands(block: str) -> list[str]:
    """The block's command lines, comments and blank lines dropped."""
    lines = (line.split("#")[0].strip() for line in block.splitlines())
    return [line for line in lines if line]


def ci_line_after(marker: str) -> str:
    """The first command line of ``.ci/run`` after its section comment ``# --- marker``."""
    lines = (ROOT / ".ci" / "run").read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(f"# --- {marker}"))
    return next(line for line in lines[start + 1:] if line.strip() and not line.startswith("#"))


def test_the_readme_is_short():
    assert len(README.splitlines()) <= MAX_LINES


@pytest.mark.checkout(".ci/run")
def test_ci_runs_the_readme_install_and_test_commands_byte_for_byte():
    install = [c for c in commands(block_after("Install", "bash")) if c.startswith("pip ")]
    tests = [c for c in commands(block_after("Install", "bash")) if c.startswith("pytest")]
    assert install == [ci_line_after("the README's install command")]
    assert tests == [ci_line_after("the README's test command")]
    assert install[0].split("&&")[0].strip() == "pip install torch==2.13.0"  # CPU wheel first


def slug(heading: str) -> str:
    """The anchor mkdocs' toc extension gives a heading (its default slugify)."""
    text = re.sub(r"[^\w\s-]", "", heading.strip().lower())
    return re.sub(r"[-\s]+", "-", text).strip("-")


def anchors(page: Path) -> set[str]:
    text = re.sub(r"^```.*?^```", "", page.read_text(encoding="utf-8"), flags=re.S | re.M)
    return {slug(h) for h in re.findall(r"^#{1,6} (.+?)\s*$", text, re.M)}


LINKS = sorted(set(re.findall(r"\]\(([^)\s]+)\)", README)))


def test_the_readme_links_somewhere():
    assert len([link for link in LINKS if link.startswith("docs/")]) >= 10


@pytest.mark.checkout("docs", "CHANGELOG.md")
@pytest.mark.parametrize("link", [link for link in LINKS if "://" not in link])
def test_each_readme_link_names_a_file_and_heading_that_exist(link):
    path, _, anchor = link.partition("#")
    target = ROOT / path
    assert target.is_file(), f"README links to {path}, which does not exist"
    if anchor:
        assert anchor in anchors(target), f"{path} has no heading with the anchor #{anchor}"


def test_the_readme_code_runs_as_printed(tmp_path, monkeypatch, capsys):
    """The Python blocks run in order in one namespace, as a user's session would; the
    model they save loads back and predicts the same."""
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__readme__"}
    for code in re.findall(r"^```python\n(.*?)^```", README, re.S | re.M):
        exec(compile(code, "<README>", "exec"), namespace)
    printed = capsys.readouterr().out
    clf, test, skcontact = namespace["clf"], namespace["test"], namespace["skcontact"]
    score = float(printed.split()[-1])
    assert score == pytest.approx(clf.score(test.X, test.y)) and score > 0.8
    loaded = skcontact.load(tmp_path / "contact-model.skc")
    np.testing.assert_array_equal(loaded.predict(test.X), clf.predict(test.X))


@pytest.mark.checkout("CHANGELOG.md")
def test_the_changelog_starts_with_this_version():
    """The newest changelog entry, pyproject's version and ``skcontact.__version__`` agree."""
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    newest = re.search(r"^## \[([^\]]+)\]", changelog, re.M).group(1)
    project = re.search(r'^version = "([^"]+)"', (ROOT / "pyproject.toml").read_text(),
                        re.M).group(1)  # the only top-level version key: [project]'s
    assert newest == project == skcontact.__version__
