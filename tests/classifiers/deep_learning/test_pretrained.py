"""Fine-tuning from pretrained weights: the networks' ``init_from``."""

import os

import numpy as np
import pytest
import torch
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, GroupKFold
from skorch.callbacks import Freezer

import skcontact
from skcontact import ContactClassifier, ContactWindows, ConvTranClassifier, MajorityVote
from skcontact.classifiers.deep_learning import (
    PRETRAINED_MODELS,
    PretrainedWeights,
    network_of,
    pretrained_path,
)
from synthetic_contacts import make_contacts

TINY = {"module__emb_size": 4, "module__dim_ff": 8, "verbose": 0}
#: No training at all: the weights a fit starts from.
NO_EPOCHS = {"max_epochs": 0, "patience": None, "train_split": None}


def tiny_convtran(**params):
    return ConvTranClassifier(**{**TINY, "max_epochs": 3, "random_state": 0, **params})


def weights(net) -> dict:
    return {k: v.detach().clone() for k, v in net.module_.named_parameters()}


def same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def window_pipeline(net, offset_ms=50):
    """One window per contact, from the segment's start to ``offset_ms`` after the onset."""
    return ContactClassifier(windows=ContactWindows(mode="fixed", offset_ms=offset_ms,
                                                    length=None),
                             estimator=net, vote=MajorityVote(n_predictions=1),
                             random_state=0)


@pytest.fixture(scope="module")
def contacts():
    return make_contacts(n_recordings=12, n_timepoints=60)


@pytest.fixture(scope="module")
def pipeline(contacts):
    """The pretrained contact classifier (a tiny ConvTran on (4, 50) windows)."""
    X, y, groups = contacts
    return window_pipeline(tiny_convtran()).fit(X, y, groups=groups)


@pytest.fixture(scope="module")
def pretrained(pipeline):
    return pipeline.estimator_


@pytest.fixture(scope="module")
def data(contacts, pipeline):
    """The windows and class indices the pretrained network was fitted on."""
    X, y, _ = contacts
    windows, contact = pipeline.windows_.transform_with_index(X)
    return np.array(windows), np.searchsorted(pipeline.classes_, y[contact]), None


@pytest.fixture(scope="module")
def pretrained_file(pipeline, tmp_path_factory):
    path = tmp_path_factory.mktemp("pretrained") / "pipeline.skc"
    skcontact.save(pipeline, path)
    return str(path)


def test_init_from_is_a_parameter_clone_keeps(pretrained, pretrained_file):
    held = PretrainedWeights.of(pretrained)
    for value in (pretrained_file, held):
        net = tiny_convtran(init_from=value)
        assert net.get_params()["init_from"] is value
        copied = clone(net).get_params()["init_from"]
        if isinstance(value, str):
            assert copied == value
        else:  # a plain holder: deep-copied, weights equal
            assert copied.module == "ConvTranModule" and copied.input_shape == (4, 50)
            assert all(np.array_equal(copied.arrays[k], held.arrays[k]) for k in held.arrays)
    assert tiny_convtran().init_from is None


@pytest.mark.parametrize("source", ["file", "holder"])
def test_a_fit_starts_from_the_pretrained_weights(data, pretrained, pretrained_file, source):
    X, y, _ = data
    value = pretrained_file if source == "file" else PretrainedWeights.of(pretrained)
    net = tiny_convtran(random_state=7, init_from=value, **NO_EPOCHS).fit(X, y)
    assert same(weights(net), weights(pretrained))
    scratch = tiny_convtran(random_state=7, **NO_EPOCHS).fit(X, y)
    assert not same(weights(scratch), weights(pretrained))
    np.testing.assert_allclose(net.predict_proba(X), pretrained.predict_proba(X), atol=1e-6)


def test_a_pathlike_init_from_is_read(data, pretrained, pretrained_file):
    from pathlib import Path

    X, y, _ = data
    net = tiny_convtran(init_from=Path(pretrained_file), **NO_EPOCHS).fit(X, y)
    assert same(weights(net), weights(pretrained))


def test_fine_tuning_trains_on_from_the_pretrained_weights(data, pretrained, pretrained_file):
    X, y, _ = data
    start = weights(pretrained)
    tuned = tiny_convtran(init_from=pretrained_file, max_epochs=2, train_split=None).fit(X, y)
    assert not same(weights(tuned), start)
    # a clone fits the same way: the parameter, not the fitted state, carries the weights
    again = clone(tuned).fit(X, y)
    assert same(weights(again), weights(tuned))


def test_warm_start_continues_without_reloading(data, pretrained_file):
    X, y, _ = data
    net = tiny_convtran(init_from=pretrained_file, warm_start=True, max_epochs=2,
                        train_split=None, patience=None).fit(X, y)
    after_first = weights(net)
    net.set_params(max_epochs=0).fit(X, y)
    assert same(weights(net), after_first)


def test_frozen_layers_keep_the_pretrained_weights(data, pretrained, pretrained_file):
    X, y, _ = data
    frozen = ["temporal.*", "spatial.*", "attention.*", "norm_attention.*",
              "feed_forward.*", "norm_feed_forward.*"]
    net = tiny_convtran(init_from=pretrained_file, max_epochs=2, train_split=None,
                        lr=0.05, callbacks=[("freeze", Freezer(frozen))]).fit(X, y)
    start, tuned = weights(pretrained), weights(net)
    assert all(torch.equal(tuned[k], start[k]) for k in start if not k.startswith("head."))
    assert not torch.equal(tuned["head.weight"], start["head.weight"])
    assert clone(net).get_params()["callbacks"][0][1].patterns == frozen


def test_trainable_head_fine_tunes_the_head_alone_as_freezing_the_rest_does(
        data, pretrained, pretrained_file):
    X, y, _ = data
    frozen = ["temporal.*", "spatial.*", "attention.*", "norm_attention.*",
              "feed_forward.*", "norm_feed_forward.*"]
    settings = {"init_from": pretrained_file, "max_epochs": 2, "train_split": None,
                "lr": 0.05}
    head = tiny_convtran(trainable="head", **settings).fit(X, y)
    start, tuned = weights(pretrained), weights(head)
    assert all(torch.equal(tuned[k], start[k]) for k in start if not k.startswith("head."))
    assert not torch.equal(tuned["head.weight"], start["head.weight"])
    freezer = tiny_convtran(callbacks=[("freeze", Freezer(frozen))], **settings).fit(X, y)
    for name, value in weights(freezer).items():  # the same training, another spelling
        torch.testing.assert_close(tuned[name], value, rtol=1e-5, atol=1e-6)
    assert clone(head).get_params()["trainable"] == "head"
    everything = weights(tiny_convtran(**settings).fit(X, y))
    assert not torch.equal(everything["spatial.0.weight"], start["spatial.0.weight"])


def test_trainable_must_be_all_or_head(data):
    X, y, _ = data
    with pytest.raises(ValueError, match=r"trainable must be one of \('all', 'head'\), got "
                                         "'features'"):
        tiny_convtran(trainable="features").fit(X, y)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"X": "channels"}, r"init_from .*4 channels x 50 time points, this fit's are 3 x 50"),
        ({"X": "length"}, r"init_from .*4 channels x 50 time points, this fit's are 4 x 40"),
        ({"y": "two classes"}, r"init_from .*classes \[0, 1, 2\], this fit's are \[0, 1\]"),
        ({"module__dim_ff": 16}, r"init_from .*weight 'feed_forward.0.weight' is of shape "
                                 r"\(8, 4\).*\(16, 4\).*module__\*"),
    ],
)
def test_a_mismatch_is_refused_naming_init_from(data, pretrained_file, change, message):
    X, y, _ = data
    if change.get("X") == "channels":
        X = X[:, :3]
    elif change.get("X") == "length":
        X = X[:, :, :40]
    elif change.get("y"):
        keep = y != 2
        X, y = X[keep], y[keep]
    params = {k: v for k, v in change.items() if k.startswith("module__")}
    with pytest.raises(ValueError, match=message):
        tiny_convtran(init_from=pretrained_file, **params).fit(X, y)


def test_another_module_or_kind_of_value_is_refused(data, pretrained, pretrained_file):
    from skcontact import GRUClassifier

    X, y, _ = data
    gru = GRUClassifier(module__hidden_size=4, module__num_layers=1, verbose=0,
                        init_from=pretrained_file, max_epochs=1)
    with pytest.raises(ValueError, match="init_from .*ConvTranModule.*GRUModule"):
        gru.fit(X, y)
    with pytest.raises(TypeError, match="init_from is a ConvTranClassifier .*clone"):
        tiny_convtran(init_from=pretrained).fit(X, y)
    with pytest.raises(TypeError, match="init_from must be None, the path"):
        tiny_convtran(init_from=3).fit(X, y)
    with pytest.raises(FileNotFoundError, match="init_from: no model file"):
        tiny_convtran(init_from="no/such/model.skc").fit(X, y)
    with pytest.raises(TypeError, match="holds no fitted network"):
        PretrainedWeights.of(MajorityVote())


def test_a_contact_classifier_fine_tunes_from_a_contact_classifier_file(
        contacts, pipeline, pretrained_file):
    from sklearn.pipeline import make_pipeline

    from skcontact.training import ChannelScaler

    X, y, groups = contacts
    assert network_of(skcontact.load(pretrained_file)).input_shape_ == (4, 50)
    assert network_of(make_pipeline(ChannelScaler(), pipeline)) is pipeline.estimator_
    tuned = window_pipeline(tiny_convtran(init_from=pretrained_file, **NO_EPOCHS))
    tuned.fit(X, y, groups=groups)
    assert same(weights(tuned.estimator_), weights(pipeline.estimator_))
    np.testing.assert_allclose(tuned.predict_proba(X), pipeline.predict_proba(X), atol=1e-6)
    # another decision time: windows of another length
    with pytest.raises(ValueError, match=r"init_from .* this fit's are 4 x 45: .*ContactWindows"):
        window_pipeline(tiny_convtran(init_from=pretrained_file), offset_ms=25).fit(
            X, y, groups=groups)


def test_a_grid_search_fine_tunes_every_candidate(contacts, pretrained_file):
    X, y, groups = contacts
    pipeline = window_pipeline(tiny_convtran(init_from=pretrained_file, max_epochs=1))
    search = GridSearchCV(pipeline, {"estimator__init_from": [None, pretrained_file],
                                     "estimator__lr": [1e-3, 1e-2]},
                          cv=GroupKFold(n_splits=2)).fit(X, y, groups=groups)
    assert len(search.cv_results_["params"]) == 4
    assert np.all(np.isfinite(search.cv_results_["mean_test_score"]))
    best = search.best_estimator_.estimator_
    assert best.init_from == search.best_params_["estimator__init_from"]


def test_a_fine_tuned_model_saves_and_loads_without_its_pretrained_file(contacts, pipeline,
                                                                         tmp_path):
    X, y, groups = contacts
    source = tmp_path / "pretrained.skc"
    skcontact.save(pipeline, source)
    tuned = window_pipeline(tiny_convtran(init_from=str(source), max_epochs=2))
    tuned.fit(X, y, groups=groups)
    path = skcontact.save(tuned, tmp_path / "tuned.skc")
    source.unlink()  # a fitted model never reads it again
    loaded = skcontact.load(path)
    assert loaded.estimator_.init_from == str(source)
    np.testing.assert_array_equal(loaded.predict_proba(X), tuned.predict_proba(X))
    # weights held in memory have no pickle-free file: the error names the parameter
    held = window_pipeline(tiny_convtran(init_from=PretrainedWeights.of(pipeline),
                                         max_epochs=1)).fit(X, y, groups=groups)
    with pytest.raises(TypeError, match="init_from: PretrainedWeights values are not"):
        skcontact.save(held, tmp_path / "held.skc")


def test_the_shipped_pretrained_convtran():
    path = pretrained_path()
    assert set(PRETRAINED_MODELS) == {"convtran-prefix100"}
    assert os.path.getsize(path) < 100_000
    model = skcontact.load(path)
    assert model.classes_.tolist() == ["aluminium", "human", "pvc"]
    assert model.decision_latency_ms() == 100.0
    held = PretrainedWeights.read(path)
    assert (held.module, held.input_shape, held.n_parameters) == ("ConvTranModule", (21, 60),
                                                                  10498)
    with pytest.raises(ValueError, match="name must be one of"):
        pretrained_path("gru")


@pytest.mark.slow
def test_the_shipped_network_fine_tunes_on_the_built_in_contacts():
    from skcontact.datasets import load_panda_contacts
    from skcontact.presets import decide_at

    train = load_panda_contacts("train").sample_recordings(2, random_state=0)
    net = ConvTranClassifier(init_from=pretrained_path(), verbose=0, random_state=0,
                             **NO_EPOCHS)
    clf = decide_at(100, net, prefix=True, random_state=0).fit(train.X, train.y,
                                                                groups=train.groups)
    shipped = skcontact.load(pretrained_path())
    np.testing.assert_allclose(clf.predict_proba(train.X), shipped.predict_proba(train.X),
                               atol=1e-5)
