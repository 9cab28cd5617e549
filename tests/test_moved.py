"""Issue 19's promise: every public import path of the flat layout keeps working — the
old module resolves each name to the same object as the new place, with a
DeprecationWarning naming the new path — and ``import skcontact`` stays silent."""

import importlib
import subprocess
import sys
import warnings

import pytest

from skcontact.utils import CLASS_PATH_ALIASES, MOVED, current_path, import_class

CASES = [(old, name, new) for old, names in MOVED.items() for name, new in names.items()]


@pytest.mark.parametrize(("old", "name", "new"), CASES,
                         ids=[f"{old}.{name}" for old, name, _ in CASES])
def test_an_old_path_gives_the_same_object_with_a_deprecation_warning(old, name, new):
    if old == "skcontact.interop":
        pytest.importorskip("sktime")
    expected = getattr(importlib.import_module(new), name)
    module = importlib.import_module(old)
    with pytest.warns(DeprecationWarning, match=rf"{old}\.{name} moved to {new}\.{name}"):
        found = getattr(module, name)
    assert found is expected


def test_from_import_of_an_old_path_works_and_warns():
    with pytest.warns(DeprecationWarning, match="skcontact.classifiers.deep_learning"):
        from skcontact.networks import GRUClassifier
    from skcontact.classifiers.deep_learning import GRUClassifier as new

    assert GRUClassifier is new


def test_an_old_module_refuses_a_name_it_never_had():
    module = importlib.import_module("skcontact.networks")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(AttributeError, match="has no attribute 'nothing'"):
            module.nothing  # noqa: B018
        assert "GRUClassifier" not in dir(module)  # dir() walkers see no moved names


def test_import_skcontact_and_its_top_level_names_are_silent():
    code = ("import warnings; warnings.simplefilter('error'); import skcontact; "
            "[getattr(skcontact, n) for n in skcontact.__all__]; "
            "import skcontact.networks, skcontact.baselines, skcontact.persistence")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_model_files_naming_old_class_paths_read_them_at_the_new_place():
    from sklearn.base import BaseEstimator

    from skcontact.classifiers.convolution_based import MiniRocketClassifier

    assert CLASS_PATH_ALIASES["skcontact.modules.ConvTranModule"] == (
        "skcontact.architectures.ConvTranModule")
    assert current_path("skcontact.GRUClassifier") == "skcontact.GRUClassifier"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # read at the new place: no warning
        found = import_class("skcontact.baselines.MiniRocketClassifier",
                             packages=("skcontact",), bases=(BaseEstimator,))
    assert found is MiniRocketClassifier
    for old, new in CLASS_PATH_ALIASES.items():
        module, _, name = new.rpartition(".")
        if module.endswith("adapters") and name == "AsSktimeClassifier":
            continue
        assert getattr(importlib.import_module(module), name), old
