"""skcontact.save / skcontact.load: identical predictions, no code runs, clear errors."""

import hashlib
import io
import json
import zipfile

import numpy as np
import pytest
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer

import skcontact
from skcontact import (
    ContactClassifier,
    ContactWindows,
    ConvTranClassifier,
    GRUClassifier,
    MajorityVote,
)
from skcontact.deployment import ModelFileError
from synthetic_contacts import make_contacts


def fitted(estimator, **params):
    X, y, groups = make_contacts(n_recordings=9)
    clf = ContactClassifier(windows=ContactWindows(offset_ms=25, step=8), estimator=estimator,
                            vote=MajorityVote(kind="soft", n_predictions=6), random_state=0,
                            **params)
    return clf.fit(X, y, groups=groups), X


@pytest.fixture(scope="module")
def gru_model():
    return fitted(GRUClassifier(module__hidden_size=6, max_epochs=3, verbose=0))


@pytest.mark.parametrize(
    "estimator",
    [
        GRUClassifier(module__hidden_size=6, module__num_layers=2, max_epochs=2, verbose=0),
        ConvTranClassifier(module__emb_size=4, module__num_heads=2, lr=1e-3, max_epochs=2,
                           verbose=0),
    ],
    ids=["gru", "convtran"],
)
def test_round_trip_gives_identical_predictions(tmp_path, estimator):
    clf, X = fitted(estimator, validation_fraction=None)
    path = skcontact.save(clf, tmp_path / "model.skc")
    loaded = skcontact.load(path)
    assert np.array_equal(loaded.predict_proba_windows(X), clf.predict_proba_windows(X))
    assert np.array_equal(loaded.predict(X), clf.predict(X))
    assert loaded.get_params()["vote__kind"] == "soft"
    assert loaded.get_params()["windows__offset_ms"] == 25
    assert type(loaded.estimator_) is type(estimator)
    assert loaded.classes_.tolist() == clf.classes_.tolist()
    assert len(loaded.estimator_.history) == len(clf.estimator_.history)
    assert loaded.decision_schedule_ == clf.decision_schedule_
    assert loaded.decision_latency_ms() == clf.decision_latency_ms()


def test_the_fitted_windows_and_vote_are_stored_not_the_loading_versions_defaults(
        tmp_path, monkeypatch):
    """A model fitted with the default components keeps them, whatever the defaults of the
    skcontact that loads it."""
    from skcontact import contact

    X, y, groups = make_contacts(n_recordings=9)
    clf = ContactClassifier(
        estimator=GRUClassifier(module__hidden_size=4, max_epochs=1, verbose=0),
        random_state=0).fit(X, y, groups=groups)
    path = skcontact.save(clf, tmp_path / "defaults.skc")
    monkeypatch.setitem(contact.DEFAULT_COMPONENTS, "windows",
                        lambda: ContactWindows(offset_ms=50, step=4))
    monkeypatch.setitem(contact.DEFAULT_COMPONENTS, "vote",
                        lambda: MajorityVote(kind="soft", n_predictions=8))
    loaded = skcontact.load(path)
    assert loaded.windows is None and loaded.vote is None  # the configuration as given
    assert loaded.windows_.get_params() == clf.windows_.get_params()
    assert loaded.vote_.get_params() == clf.vote_.get_params()
    assert loaded.decision_latency_ms() == clf.decision_latency_ms() == 225.0
    assert np.array_equal(loaded.predict_proba(X), clf.predict_proba(X))


@pytest.mark.parametrize("version", [1, 2])
def test_a_file_of_an_older_format_is_refused_saying_what_to_do(tmp_path, gru_model, version):
    path = skcontact.save(gru_model[0], tmp_path / "m.skc")
    rewrite(path, config=lambda c: {**c, "format_version": version})
    with pytest.raises(ModelFileError, match=f"format version {version}; this skcontact reads "
                       "version 3 only .*save them again"):
        skcontact.load(path)


def test_loaded_model_keeps_training(tmp_path, gru_model):
    clf, X = gru_model
    loaded = skcontact.load(skcontact.save(clf, tmp_path / "m.skc"))
    loaded.estimator_.partial_fit(np.asarray(X[:, :, :40]), np.zeros(len(X), dtype=int))
    assert len(loaded.estimator_.history) == len(clf.estimator_.history) + 3


def rewrite(path, *, config=None, members=None):
    """Rewrite a model file: ``config`` maps the old configuration to the new one,
    ``members`` replaces archive members by name."""
    with zipfile.ZipFile(path) as z:
        old = {name: z.read(name) for name in z.namelist()}
    old_config = json.loads(old.pop("config.json"))
    new_config = config(old_config) if config else old_config
    old.update(members or {})
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("config.json", json.dumps(new_config))
        for name, data in old.items():
            z.writestr(name, data)


def test_the_file_holds_json_and_plain_arrays_only(tmp_path, gru_model):
    path = skcontact.save(gru_model[0], tmp_path / "m.skc")
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        config = json.loads(z.read("config.json"))
    assert config["format_version"] == skcontact.deployment.FORMAT_VERSION == 3
    assert names[0] == "config.json" and all(n.endswith(".npy") for n in names[1:])
    assert sorted(config["arrays"].values()) == sorted(names[1:])
    assert any(name.startswith("estimator_/") for name in config["arrays"])


def test_other_version_warns(tmp_path, gru_model):
    path = skcontact.save(gru_model[0], tmp_path / "m.skc")
    rewrite(path, config=lambda c: {**c, "skcontact_version": "0.0.1"})
    with pytest.warns(UserWarning, match="written with skcontact 0.0.1"):
        skcontact.load(path)


def test_truncated_and_altered_files_fail_clearly(tmp_path, gru_model):
    path = skcontact.save(gru_model[0], tmp_path / "m.skc")
    data = path.read_bytes()
    (tmp_path / "cut.skc").write_bytes(data[: len(data) // 2])
    with pytest.raises(ModelFileError, match="cut.skc is not a readable skcontact model"):
        skcontact.load(tmp_path / "cut.skc")
    rewrite(path, members={"arrays/0.npy": b"x" * 100})
    with pytest.raises(ModelFileError, match="do not match their checksum"):
        skcontact.load(path)
    with pytest.raises(FileNotFoundError):
        skcontact.load(tmp_path / "missing.skc")


class Payload:
    """A pickle that would create a file when unpickled."""

    def __init__(self, target):
        self.target = target

    def __reduce__(self):
        return (open, (str(self.target), "w"))


def test_an_array_that_would_run_code_is_refused(tmp_path, gru_model):
    path = skcontact.save(gru_model[0], tmp_path / "m.skc")
    target = tmp_path / "pwned"
    buffer = io.BytesIO()
    np.save(buffer, np.array([Payload(target)], dtype=object), allow_pickle=True)
    evil = buffer.getvalue()

    def swap(config):
        config["arrays_sha256"] = _digest(path, {"arrays/0.npy": evil})
        return config

    rewrite(path, config=swap, members={"arrays/0.npy": evil})
    with pytest.raises(ModelFileError, match="not a plain array and was refused"):
        skcontact.load(path)
    assert not target.exists()


def _digest(path, replaced):
    """The arrays checksum of ``path`` once ``replaced`` members are swapped in."""
    with zipfile.ZipFile(path) as z:
        members = {n: z.read(n) for n in z.namelist() if n != "config.json"}
    members.update(replaced)
    digest = hashlib.sha256()
    for name in sorted(members):
        digest.update(name.encode() + b"\0" + hashlib.sha256(members[name]).digest())
    return digest.hexdigest()


def test_configuration_may_only_name_known_packages(tmp_path, gru_model):
    path = skcontact.save(gru_model[0], tmp_path / "m.skc")

    def hijack(config):
        config["model"]["estimator"]["params"]["vote"] = {"object": "os.system", "params": {}}
        return config

    rewrite(path, config=hijack)
    with pytest.raises(ModelFileError, match="refusing to import 'os.system'"):
        skcontact.load(path)


def test_what_cannot_be_saved(tmp_path):
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError):
        skcontact.save(ContactClassifier(), tmp_path / "m.skc")
    with pytest.raises(TypeError, match="LogisticRegression has no deployment spec"):
        skcontact.save(LogisticRegression(), tmp_path / "m.skc")
    flatten = FunctionTransformer(lambda X: X.reshape(len(X), -1))
    clf, _ = fitted(make_pipeline(flatten, LogisticRegression()))
    with pytest.raises(TypeError, match="cannot save ContactClassifier without pickle: "
                                        "estimator_ is a Pipeline, which has no fitted_state"):
        skcontact.save(clf, tmp_path / "m.skc")
    assert list(tmp_path.iterdir()) == []


def flat(X):
    """Windows as rows (a module-level function: joblib pickles it by name)."""
    return X.reshape(len(X), -1)


def test_what_has_no_pickle_free_format_loads_from_a_trusted_joblib_file(tmp_path):
    import joblib

    clf, X = fitted(make_pipeline(FunctionTransformer(flat), LogisticRegression()))
    joblib.dump(clf, tmp_path / "m.joblib")
    with pytest.raises(ModelFileError, match="not a readable skcontact model"):
        skcontact.load(tmp_path / "m.joblib")
    loaded = skcontact.load(tmp_path / "m.joblib", allow_pickle=True)
    assert np.array_equal(loaded.predict(X), clf.predict(X))
    joblib.dump(LogisticRegression(), tmp_path / "other.joblib")
    with pytest.raises(ModelFileError, match="holds a LogisticRegression, not a contact"):
        skcontact.load(tmp_path / "other.joblib", allow_pickle=True)


def test_an_interrupted_save_leaves_no_file(tmp_path, gru_model, monkeypatch):
    target = tmp_path / "m.skc"
    skcontact.save(gru_model[0], target)
    before = target.read_bytes()

    def fail(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(zipfile.ZipFile, "writestr", fail)
    with pytest.raises(KeyboardInterrupt):
        skcontact.save(gru_model[0], target)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["m.skc"]
