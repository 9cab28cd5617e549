"""The package's seams, read from its source: modules talk through public names, no
function grows past a screen, and the tree keeps its promises (docs/architecture.md):
imports go one way down the layers, a family of classifiers does not import another, a
private module is imported only inside its own package, no file outgrows one concern, the
light modules load no heavy library, no public name is a private one of scikit-learn, and
a benchmark or verification script imports no other script (only its folder's shared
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


# -- the tree ---------------------------------------------------------------------------
FAMILIES = ("deep_learning", "convolution_based", "feature_based")

#: The package's layers, top first: a module imports (at module level or inside a function)
#: only modules of its own layer or of the layers below (docs/architecture.md).
LAYERS = (
    ("cli", "testing"),
    ("tuning",),
    ("cascade",),
    ("presets",),
    ("safety",),
    ("interop",),
    ("training",),
    ("contact",),
    ("evaluation",),
    ("classifiers", "architectures"),
    ("deployment",),
    ("voting", "windows", "exit_rule"),
    ("simulation",),
    ("datasets",),
    ("registry", "choices"),
    ("utils",),
)
#: Imports across layers upward that the tree allows: the simulated data sets are the one
#: module of ``datasets`` that asks ``simulation`` for recordings.
UPWARD_ALLOWED = {("skcontact.datasets.simulated", "simulation")}
#: Scripts under the package tree that are not modules of it (the C++ tests' bundle maker).
NOT_MODULES = ("deployment/cpp/",)
PACKAGE_MODULES = [p for p in MODULES
                   if not str(p.relative_to(PACKAGE)).startswith(NOT_MODULES)]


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


def layer_of(module: str) -> int | None:
    """The index in :data:`LAYERS` of ``module``'s top-level part (None: the root package
    or a name imported from it, such as ``skcontact.__version__``)."""
    parts = module.split(".")
    if len(parts) < 2:
        return None
    for index, layer in enumerate(LAYERS):
        if parts[1] in layer:
            return index
    return None


def upward_imports(path, module=None) -> list[str]:
    """Imports of ``path`` into a layer above its own (and into the top-level package's
    lazy names, which would hide a cycle), but the allowed ones."""
    module = module or _module_name(path)
    own = layer_of(module)
    found = []
    for line, name in imported_modules(path, module):
        target = layer_of(name)
        if own is None or target is None or target >= own:
            continue
        if (module, name.split(".")[1]) in UPWARD_ALLOWED:
            continue
        found.append(f"{path.name}:{line}: {name}")
    return found


def test_every_top_level_module_and_package_has_a_layer():
    tops = {p.relative_to(PACKAGE).parts[0].removesuffix(".py") for p in PACKAGE_MODULES}
    tops -= {"__init__", "data"}
    assert sorted(t for t in tops if layer_of(f"skcontact.{t}") is None) == []


@pytest.mark.parametrize("path", PACKAGE_MODULES,
                         ids=[str(p.relative_to(PACKAGE)) for p in PACKAGE_MODULES])
def test_imports_go_one_way_down_the_layers(path):
    assert upward_imports(path) == []


@pytest.mark.parametrize("path", PACKAGE_MODULES,
                         ids=[str(p.relative_to(PACKAGE)) for p in PACKAGE_MODULES])
def test_a_family_of_classifiers_does_not_import_another(path):
    own = _family(_module_name(path))
    if own is None:
        return
    assert [f"{path.name}:{line}: {name}" for line, name in imported_modules(path)
            if _family(name) not in (None, own)] == []


@pytest.mark.parametrize("path", PACKAGE_MODULES,
                         ids=[str(p.relative_to(PACKAGE)) for p in PACKAGE_MODULES])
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


MAX_FILE_LINES = 700


@pytest.mark.parametrize("path", PACKAGE_MODULES,
                         ids=[str(p.relative_to(PACKAGE)) for p in PACKAGE_MODULES])
def test_no_source_file_holds_more_than_one_concern_s_length(path):
    n_lines = len(path.read_text().splitlines())
    assert n_lines <= MAX_FILE_LINES, f"{path.name}: {n_lines} lines, split it by concern"


@pytest.mark.parametrize("module, absent", [
    ("skcontact.evaluation.statistics", ("torch", "skorch")),
    ("skcontact.datasets", ("torch", "skorch")),
    ("skcontact.registry", ("torch", "skorch", "sklearn")),
    ("skcontact.choices", ("torch", "skorch", "sklearn")),
    ("skcontact.cli", ("torch", "skorch", "sklearn")),
])
def test_light_modules_import_without_the_heavy_libraries(module, absent):
    import subprocess
    import sys

    code = (f"import sys, {module}; "
            f"print(','.join(m for m in {absent!r} if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True).stdout.strip()
    assert loaded == "", f"import {module} loads {loaded}"


def _public_names(module: str) -> list[str]:
    import importlib

    mod = importlib.import_module(module)
    return list(getattr(mod, "__all__", []))


#: The packages whose ``__all__`` is skcontact's public API (the plain modules' public
#: names are re-exported by these).
PUBLIC_PACKAGES = ("skcontact", "skcontact.utils", "skcontact.training", "skcontact.safety",
                   "skcontact.evaluation", "skcontact.deployment", "skcontact.presets",
                   "skcontact.cascade", "skcontact.interop", "skcontact.datasets",
                   "skcontact.tuning", "skcontact.classifiers")


@pytest.mark.parametrize("module", PUBLIC_PACKAGES)
def test_no_public_name_is_a_private_name_of_scikit_learn(module):
    import importlib

    mod = importlib.import_module(module)
    assert getattr(mod, "__all__", None), f"{module} declares no __all__ to check"
    leaked = [name for name in _public_names(module)
              if "._" in getattr(getattr(mod, name), "__module__", "") and
              getattr(getattr(mod, name), "__module__", "").startswith("sklearn")]
    assert leaked == []


def test_the_tree_checks_catch_what_they_are_for(tmp_path):
    """A family importing another, a private module of another package, an upward import."""
    probe = tmp_path / "_probe.py"
    probe.write_text("from ..deep_learning._base import TimeSeriesNet\n"
                     "def f():\n    from ...contact import ContactClassifier\n")
    module = "skcontact.classifiers.feature_based._probe"
    names = [name for _, name in imported_modules(probe, module)]
    assert "skcontact.classifiers.deep_learning._base" in names
    assert _family("skcontact.classifiers.deep_learning._base") == "deep_learning"
    assert _family("skcontact.classifiers.feature_based._probe") == "feature_based"
    assert upward_imports(probe, module) == ["_probe.py:3: skcontact.contact",
                                             "_probe.py:3: skcontact.contact.ContactClassifier"]
    assert upward_imports(probe, "skcontact.cli._probe") == []


#: The scripts' folders, and the shared modules a script of each may import.
SCRIPT_FOLDERS = {"benchmarks": {"common"}, "verification": set()}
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
    """Scripts share code through their folder's shared module (``benchmarks/common.py``)
    or the package, never by importing another script."""
    folders = [(PACKAGE.parents[1] / folder).glob("*.py") for folder in SCRIPT_FOLDERS]
    scripts = {p.stem for files in folders for p in files}
    assert other_scripts_used(path, scripts - SCRIPT_FOLDERS[path.parent.name]) == []


def test_the_script_check_catches_what_it_is_for(tmp_path):
    probe = tmp_path / "bench_probe.py"
    probe.write_text("import common\nimport bench_frontier\nfrom fuzz import targets\n"
                     "path = ROOT / 'bench_paper.py'\n")
    found = other_scripts_used(probe, {"bench_frontier", "fuzz", "bench_paper", "bench_probe"})
    assert found == ["bench_probe.py:2: bench_frontier", "bench_probe.py:3: fuzz",
                     "bench_probe.py:4: bench_paper"]


def test_the_tests_mirror_the_package_tree():
    """Each folder of tests/ is a subpackage of skcontact (or the benchmarks' scripts), so a
    module's tests are found where the module is."""
    tests = Path(__file__).resolve().parent
    folders = {p.relative_to(tests) for p in tests.rglob("*") if p.is_dir()
               and p.name not in ("data", "__pycache__") and "data" not in p.parts}
    packages = {p.relative_to(PACKAGE) for p in PACKAGE.rglob("__init__.py")}
    subpackages = {p.parent for p in packages} | {Path("benchmarks")}
    assert sorted(str(f) for f in folders if f not in subpackages) == []
