"""One registry of window classifiers by name: names and aliases in any case,
the extra each needs, its family, and the package, the command line and tuning reading it."""

import subprocess
import sys

import pytest
from sklearn.base import clone
from sklearn.dummy import DummyClassifier

from skcontact import ContactClassifier, GRUClassifier
from skcontact.choices import FAST_CLASSIFIERS
from skcontact.presets import fast_classifier, paper
from skcontact.registry import BASELINES, ESTIMATORS, make, make_baseline, names, spec
from skcontact.utils import EXTRA_MODULES, uses_validation_split


@pytest.mark.parametrize("text", ["gru", "GRU", "Gru", "GRUClassifier", "gruclassifier"])
def test_a_name_or_alias_in_any_case_finds_the_same_spec(text):
    assert spec(text) is ESTIMATORS["gru"]


def test_every_spec_is_consistent():
    families = {"deep_learning", "convolution_based", "feature_based", "interop", "dummy"}
    keys = [k for s in ESTIMATORS.values()
            for k in {s.name, s.display.lower(), *(a.lower() for a in s.aliases)}]
    assert len(keys) == len(set(keys)), "a name or alias names two estimators"
    for name, entry in ESTIMATORS.items():
        assert entry.name == name == name.lower()
        assert entry.family in families
        assert entry.extra is None or entry.extra in EXTRA_MODULES
        assert entry.roles and entry.roles <= {"paper", "fast", "baseline"}
        assert ":" in entry.factory and entry.description


@pytest.mark.parametrize("name", [n for n, s in ESTIMATORS.items() if s.extra is None])
def test_every_estimator_without_an_extra_builds_and_clones(name):
    estimator = make(name, random_state=0)
    assert clone(estimator).get_params(deep=False).keys() == \
        estimator.get_params(deep=False).keys()


@pytest.mark.parametrize("name", [n for n, s in ESTIMATORS.items() if s.extra == "sktime"])
def test_every_sktime_estimator_builds(name):
    pytest.importorskip("sktime")
    assert hasattr(make(name, random_state=0), "fit")


def test_the_package_reads_its_names_from_the_registry():
    assert list(paper.MODELS) == list(names("paper")) == ["gru", "lstm", "convtran"]
    assert paper.MODELS["gru"] is GRUClassifier is spec("gru").estimator_class()
    assert FAST_CLASSIFIERS == ("MiniRocket", "MultiRocket", "Hydra")
    assert list(BASELINES) == list(names("baseline"))
    assert paper.check_model("ConvTran") == "convtran"
    assert type(paper.paper_pipeline("LSTM").estimator).__name__ == "LSTMClassifier"
    assert type(fast_classifier("hydra", random_state=0)).__name__ == "HydraClassifier"
    assert make_baseline("DUMMY").get_params() == DummyClassifier(strategy="prior").get_params()


def test_unknown_names_and_roles_are_refused_naming_the_choices():
    with pytest.raises(ValueError, match=r"one of \['convtran', 'gru', 'lstm'\].*'hydra'"):
        spec("hydra", role="paper")
    with pytest.raises(ValueError, match="model must be one of"):
        paper.check_model("transformer")
    with pytest.raises(ValueError, match="name must be one of"):
        make_baseline("gru")
    with pytest.raises(TypeError, match="built by a function"):
        spec("dummy").estimator_class()


def test_the_command_line_takes_a_model_in_any_case_and_lists_the_registry_names():
    from skcontact.cli import build_parser

    args = build_parser().parse_args(["tune", "--model", "GRU"])
    assert args.model == "gru"
    with pytest.raises(SystemExit):
        build_parser().parse_args(["tune", "--model", "hydra"])


def test_the_registry_imports_nothing_heavy():
    code = ("import sys, skcontact.registry as r; r.names(); r.spec('gru'); "
            "assert not {'torch', 'sklearn', 'sktime'} & set(sys.modules), sys.modules.keys()")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_validation_split_capability_is_asked_of_the_estimator():
    class Custom(DummyClassifier):
        def uses_validation_split(self):
            return True

    assert uses_validation_split(GRUClassifier()) and uses_validation_split(Custom())
    assert not uses_validation_split(DummyClassifier())
    assert not uses_validation_split(ContactClassifier(estimator=GRUClassifier()))
