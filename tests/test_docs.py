"""The documentation's promises: every public object has a runnable example, and the code in
the pages is valid Python (the strict site build itself runs in .ci/run)."""

import ast
import importlib
import inspect
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: The public API: the names these modules export (``__all__``), or define.
PUBLIC_MODULES = (
    "skcontact", "skcontact.datasets", "skcontact.tuning", "skcontact.deployment",
    "skcontact.evaluation", "skcontact.evaluation.plotting", "skcontact.evaluation.statistics",
    "skcontact.classifiers", "skcontact.classifiers.deep_learning",
    "skcontact.classifiers.convolution_based", "skcontact.classifiers.feature_based",
    "skcontact.interop", "skcontact.architectures", "skcontact.registry",
    "skcontact.cli", "skcontact.simulation", "skcontact.windows", "skcontact.presets",
    "skcontact.choices", "skcontact.training", "skcontact.utils", "skcontact.evaluation.metrics",
    "skcontact.evaluation.latency", "skcontact.evaluation.model_selection",
    "skcontact.datasets.channels", "skcontact.evaluation.exits",
    "skcontact.datasets.rosbag",
    "skcontact.datasets.resample", "skcontact.datasets.labels", "skcontact.datasets.exceptions",
    "skcontact.datasets.raw", "skcontact.datasets.simulated", "skcontact.testing",
    "skcontact.safety", "skcontact.contact", "skcontact.cascade",
    "skcontact.evaluation.shift", "skcontact.simulation.robot", "skcontact.simulation.generated",
    "skcontact.exit_rule",
)  # fmt: skip


def public_objects():
    seen = {}
    for name in PUBLIC_MODULES:
        module = importlib.import_module(name)
        names = getattr(module, "__all__", None) or [
            n for n, v in vars(module).items()
            if not n.startswith("_") and getattr(v, "__module__", None) == name
        ]
        for attr in names:
            obj = getattr(module, attr)
            if (inspect.isclass(obj) or inspect.isfunction(obj)) and obj.__module__.startswith(
                    "skcontact"):  # not the re-exported names of other libraries
                seen.setdefault(f"{obj.__module__}.{obj.__qualname__}", obj)
    return sorted(seen.items())


@pytest.mark.parametrize(
    ("path", "obj"), [pytest.param(path, obj, id=path) for path, obj in public_objects()]
)
def test_every_public_object_has_a_runnable_example(path, obj):
    doc = inspect.getdoc(obj) or ""
    assert ">>>" in doc, f"{path}: the docstring needs an Examples section with >>> lines"


PAGES = sorted((ROOT / "docs").rglob("*.md"))


@pytest.mark.checkout("docs")
@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT / "docs")))
def test_python_blocks_of_the_pages_parse(page):
    text = page.read_text(encoding="utf-8")
    for block in re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M):
        ast.parse(block)  # SyntaxError names the line


@pytest.mark.checkout("docs", "mkdocs.yml")
def test_the_nav_names_existing_pages_only():
    nav = re.findall(r":\s+([\w/.-]+\.md)\s*$", (ROOT / "mkdocs.yml").read_text(), re.M)
    missing = [page for page in nav if not (ROOT / "docs" / page).is_file()]
    assert len(nav) > 20 and missing == []


@pytest.mark.checkout("docs")
def test_the_site_hooks_do_not_hide_a_missing_page():
    """A deleted page must fail the strict build: no hook may drop it from the nav."""
    hooks = (ROOT / "docs" / "hooks.py").read_text()
    assert "def on_config" not in hooks and "nav" not in re.findall(r"config\[\"(\w+)\"\]", hooks)
