"""The package's seams, read from its source: modules talk through public names, no
function grows past a screen, and the tree keeps its promises (issue 19): a family of
classifiers does not import another, a private module is imported only inside its own
package, nothing imports a deprecated path, the deprecated modules stay thin shims, and a
benchmark or verification script imports no other script (only its folder's shared
module)."""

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


# -- the tree (issue 19) ----------------------------------------------------------------
FAMILIES = ("deep_learning", "convolution_based", "feature_based", "adapters")


def _module_name(path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path, module=None) -> list[tuple[int, str]]:
    """The skcontact modules ``path`` (module ``module``: by default read from the path)
    imports, relative imports resolved, with lines; ``from X import name`` counts as
    importing ``X`` and ``X.name``."""
    module = module or _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append((node.lineno, target))
            found += [(node.lineno, f"{target}.{alias.name}") for alias in node.names]
    return [(line, name) for line, name in found if name.split(".")[0] == "skcontact"]


def _family(module: str) -> str | None:
    parts = module.split(".")
    if len(parts) > 2 and parts[1] == "classifiers" and parts[2] in FAMILIES:
        return parts[2]
    return None


def _deprecated_modules() -> set[str]:
    from skcontact.utils import MOVED

    return set(MOVED)


SHIMS = sorted(PACKAGE / f"{name.split('.')[1]}.py" for name in _deprecated_modules())
NOT_SHIMS = [p for p in MODULES if p not in SHIMS]


@pytest.mark.parametrize("path", NOT_SHIMS, ids=[str(p.relative_to(PACKAGE)) for p in NOT_SHIMS])
def test_a_family_of_classifiers_does_not_import_another(path):
    own = _family(_module_name(path))
    if own is None:
        return
    assert [f"{path.name}:{line}: {name}" for line, name in imported_modules(path)
            if _family(name) not in (None, own)] == []


@pytest.mark.parametrize("path", NOT_SHIMS, ids=[str(p.relative_to(PACKAGE)) for p in NOT_SHIMS])
def test_modules_import_private_modules_of_their_own_package_only(path):
    """``skcontact.deployment`` reads estimators through public names (``skcontact``,
    ``skcontact.classifiers.deep_learning``), never ``..._base``; so does every module."""
    package = _module_name(path)
    if path.name != "__init__.py":
        package = package.rpartition(".")[0]
    bad = []
    for line, name in imported_modules(path):
        parts = name.split(".")
        for i, part in enumerate(parts[1:], start=1):
            if _is_private(part) and ".".join(parts[:i]) != package:
                bad.append(f"{path.name}:{line}: {name}")
                break
    assert bad == []


OUTSIDE = sorted(p for folder in ("benchmarks", "verification", "examples") for p in
                 (PACKAGE.parents[1] / folder).rglob("*.py"))
READERS = NOT_SHIMS + OUTSIDE


@pytest.mark.parametrize("path", READERS, ids=[str(p.relative_to(PACKAGE.parents[1]))
                                                for p in READERS])
def test_no_module_outside_a_shim_imports_a_deprecated_path(path):
    old = _deprecated_modules()
    found = []
    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.ImportFrom) and not node.level:
            names = [node.module or ""]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        else:
            continue
        found += [f"{path.name}:{node.lineno}: {n}" for n in names if n in old]
    if path.is_relative_to(PACKAGE):
        found += [f"{path.name}:{line}: {name}" for line, name in imported_modules(path)
                  if name in old]
    assert found == []


@pytest.mark.parametrize("path", SHIMS, ids=[p.name for p in SHIMS])
def test_a_deprecated_module_is_a_thin_shim(path):
    """Only a docstring, the import of ``moved_module`` and its two functions."""
    body = _tree(path).body
    assert isinstance(body[0], ast.Expr) and "Deprecated" in body[0].value.value
    assert [ast.unparse(node) for node in body[1:]] == [
        "from .utils import moved_module",
        "__getattr__, __dir__ = moved_module(__name__)",
    ]


def test_the_tree_checks_catch_what_they_are_for(tmp_path):
    """A family importing another, a private module of another package, an old path."""
    probe = tmp_path / "_probe.py"
    probe.write_text("from ..deep_learning._base import TimeSeriesNet\n"
                     "from skcontact.networks import GRUClassifier\n")
    names = [name for _, name in
             imported_modules(probe, "skcontact.classifiers.feature_based._probe")]
    assert "skcontact.classifiers.deep_learning._base" in names
    assert _family("skcontact.classifiers.deep_learning._base") == "deep_learning"
    assert _family("skcontact.classifiers.feature_based._probe") == "feature_based"
    assert "skcontact.networks" in names and "skcontact.networks" in _deprecated_modules()


#: The scripts' folders, and the shared modules a script of each may import.
SCRIPT_FOLDERS = {"benchmarks": {"protocol"}, "verification": set()}
SCRIPTS = sorted(p for folder in SCRIPT_FOLDERS for p in
                 (PACKAGE.parents[1] / folder).glob("*.py"))


def other_scripts_used(path, scripts: set[str]) -> list[str]:
    """Where ``path`` imports one of ``scripts`` (module names), or names its file
    (``"bench_x.py"``, as a load by path does)."""
    found = []
    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and not node.level:
            names = [node.module or ""]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            names = [node.value.removesuffix(".py")] if node.value.endswith(".py") else []
        else:
            continue
        found += [f"{path.name}:{node.lineno}: {n}" for n in names
                  if n.split(".")[0] in scripts - {path.stem}]
    return found


@pytest.mark.parametrize("path", SCRIPTS, ids=[f"{p.parent.name}/{p.name}" for p in SCRIPTS])
def test_a_script_imports_no_other_script(path):
    """Scripts share code through their folder's shared module (``benchmarks/protocol.py``)
    or the package, never by importing another script."""
    folders = [(PACKAGE.parents[1] / folder).glob("*.py") for folder in SCRIPT_FOLDERS]
    scripts = {p.stem for files in folders for p in files}
    assert other_scripts_used(path, scripts - SCRIPT_FOLDERS[path.parent.name]) == []


def test_the_script_check_catches_what_it_is_for(tmp_path):
    probe = tmp_path / "bench_probe.py"
    probe.write_text("import protocol\nimport bench_frontier\nfrom fuzz import targets\n"
                     "path = ROOT / 'bench_paper.py'\n")
    found = other_scripts_used(probe, {"bench_frontier", "fuzz", "bench_paper", "bench_probe"})
    assert found == ["bench_probe.py:2: bench_frontier", "bench_probe.py:3: fuzz",
                     "bench_probe.py:4: bench_paper"]
