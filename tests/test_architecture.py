"""The package's seams, read from its source: modules talk through public names, and no
function grows past a screen."""

import ast
import functools
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "skcontact"
MODULES = sorted(PACKAGE.rglob("*.py"))
MAX_BODY_LINES = 80


def _tree(path):
    return ast.parse(path.read_text(), filename=str(path))


def _is_private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _names_defined_in(tree) -> set[str]:
    """Every name a module defines or assigns (its own privates may be used freely)."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
    return names


@functools.cache
def _package_names() -> frozenset[str]:
    """Every private name some module of the package defines."""
    names = set()
    for module in MODULES:
        names |= {n for n in _names_defined_in(_tree(module)) if _is_private(n)}
    return frozenset(names)


def private_uses(path, package_names=None) -> list[str]:
    """Uses in ``path`` of another module's private names: imported from a skcontact module,
    or read as an attribute that another module of the package defines and this one does
    not (``self``/``cls``/``super()`` attributes are the class's own; private names of
    other libraries are their business)."""
    tree = _tree(path)
    own = _names_defined_in(tree)
    package = _package_names() if package_names is None else package_names
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith(
                "skcontact")):
            found += [f"{path.name}:{node.lineno}: imports {alias.name}"
                      for alias in node.names if _is_private(alias.name)]
        elif isinstance(node, ast.Attribute) and _is_private(node.attr):
            value = node.value
            if isinstance(value, ast.Name) and value.id in ("self", "cls"):
                continue
            if isinstance(value, ast.Call) and getattr(value.func, "id", None) == "super":
                continue
            if node.attr in package and node.attr not in own:
                found.append(f"{path.name}:{node.lineno}: {ast.unparse(node)}")
    return found


def long_functions(path) -> list[str]:
    """Functions of ``path`` whose body (docstring excluded) exceeds MAX_BODY_LINES."""
    found = []
    for node in ast.walk(_tree(path)):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        body = node.body
        if isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
            body = body[1:]
        if body and node.end_lineno - body[0].lineno + 1 > MAX_BODY_LINES:
            found.append(f"{path.name}:{node.lineno}: {node.name} "
                         f"({node.end_lineno - body[0].lineno + 1} lines)")
    return found


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_modules_use_only_public_names_of_other_modules(path):
    assert private_uses(path) == []


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_no_function_body_is_longer_than_a_screen(path):
    assert long_functions(path) == []


def test_the_checks_catch_what_they_are_for(tmp_path):
    """The two readers find a private import, a private attribute of another module's
    object and an over-long function (so that the tests above can fail)."""
    bad = tmp_path / "bad.py"
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_BODY_LINES + 1))
    bad.write_text(
        "from .voting import _SOFT_SLACK\n"
        "def f(clf):\n    return clf._window_proba\n"
        f"def g():\n{body}\n"
    )
    uses = private_uses(bad, package_names={"_SOFT_SLACK", "_window_proba"})
    assert [use.split(": ", 1)[1] for use in uses] == ["imports _SOFT_SLACK", "clf._window_proba"]
    assert [entry.split(": ", 1)[1] for entry in long_functions(bad)] == [
        f"g ({MAX_BODY_LINES + 1} lines)"]
