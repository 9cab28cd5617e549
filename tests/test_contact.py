"""ContactClassifier: composition, leakage-free validation, voting windows, joint search."""

import contextlib

import numpy as np
import pytest
import skorch.helper
import torch
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.linear_model import LogisticRegression, RidgeClassifier
from sklearn.model_selection import GridSearchCV, GroupKFold
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer
from skorch import NeuralNetClassifier
from skorch.dataset import ValidSplit

from skcontact import (
    ContactClassifier,
    ContactWindows,
    ConvTranClassifier,
    GRUClassifier,
    MajorityVote,
)
from skcontact.utils import validation_split
from synthetic_contacts import make_contacts
from tiny_models import sliding_pipeline, tiny_gru


def flatten(X):
    return X.reshape(len(X), -1)


class SpyEstimator(ClassifierMixin, BaseEstimator):
    """Records the windows it sees; predicts class 0 for every window."""

    def fit(self, X, y):
        self.fit_windows_ = np.array(X)
        self.classes_ = np.unique(y)
        return self

    def predict_proba(self, X):
        self.predict_windows_ = np.array(X)
        proba = np.zeros((len(X), len(self.classes_)))
        proba[:, 0] = 1.0
        return proba


def test_defaults_are_the_papers_best_pipeline():
    clf = ContactClassifier()
    params = clf.get_params()
    assert params["windows"] is None and params["estimator"] is None and params["vote"] is None
    # deep parameters of components that do not exist are not made up
    assert not [name for name in params if "__" in name]
    windows, vote, net = (clf.component(name) for name in ("windows", "vote", "estimator"))
    assert windows.mode == "sliding" and (windows.offset_ms, windows.step) == (15, 1)
    assert (vote.kind, vote.n_predictions, vote.stride) == ("hard", 15, 3)
    assert net.module__emb_size == 8 and net.lr == 3e-3
    assert clf.component("windows") is not windows  # a new default each time
    with pytest.raises(ValueError, match="name must be one of"):
        clf.component("scaler")
    assert ContactClassifier().decision_latency_ms() == 15 + 14 * 15
    assert ContactClassifier().decision_latency_ms(model_time_ms=0.5) == 225.5


def test_nested_set_params_materialises_only_this_instances_default():
    a = ContactClassifier().set_params(windows__offset_ms=50, estimator__module__emb_size=16)
    assert isinstance(a.windows, ContactWindows) and a.windows.offset_ms == 50
    assert isinstance(a.estimator, ConvTranClassifier)
    assert a.estimator.module__emb_size == 16
    b = ContactClassifier()
    assert b.windows is None and b.component("windows").offset_ms == 15
    # a direct and a nested parameter in one call: the nested one applies to the new value
    c = ContactClassifier().set_params(estimator=tiny_gru(), estimator__lr=0.5)
    assert isinstance(c.estimator, GRUClassifier) and c.estimator.lr == 0.5


def test_clone_keeps_nested_parameters():
    clf = sliding_pipeline(vote=MajorityVote(kind="soft", n_predictions=7))
    cloned = clone(clf)
    assert cloned.get_params()["vote__n_predictions"] == 7
    assert cloned.vote is not clf.vote


def test_fit_predict_on_contacts():
    X, y, groups = make_contacts()
    clf = sliding_pipeline().fit(X, y, groups=groups)
    assert clf.classes_.tolist() == ["aluminium", "human", "pvc"]
    assert clf.score(X, y) > 0.8
    proba = clf.predict_proba(X)
    assert proba.shape == (len(X), 3) and np.allclose(proba.sum(axis=1), 1)
    assert np.array_equal(clf.predict(X), clf.classes_[proba.argmax(axis=1)])
    window_proba = clf.predict_proba_windows(X)
    assert window_proba.shape == (len(X), 5, 3)
    labels = clf.predict_windows(X)
    assert labels.shape == (len(X), 5) and set(labels.ravel()) <= set(clf.classes_)
    # hard vote = fraction of window votes
    votes = (labels[:, :, None] == clf.classes_[None, None, :]).mean(axis=1)
    assert np.allclose(proba, votes)


def test_validation_split_is_by_contact_never_by_window(monkeypatch):
    X, y, _ = make_contacts(n_channels=3)
    X[:, 2, :] = np.arange(len(X))[:, None]  # channel 2 names the contact
    captured = {}

    def spy_split(dataset):
        captured["valid"] = dataset
        return original(dataset)

    original = skorch.helper.predefined_split
    monkeypatch.setattr(skorch.helper, "predefined_split", spy_split)
    clf = sliding_pipeline(validation_fraction=0.25).fit(X, y)
    held_out = clf.validation_contacts_
    assert len(held_out) == 9
    valid_contacts = np.unique(captured["valid"].X[:, 2, :])
    assert set(valid_contacts.astype(int)) == set(held_out.tolist())
    n_windows = ContactWindows(offset_ms=15, step=4).n_windows()
    assert clf.n_training_windows_ == (len(X) - len(held_out)) * n_windows
    # stratified over classes, and the user's train_split is restored after fit
    assert len(np.unique(y[held_out])) == 3
    assert isinstance(clf.estimator_.train_split, ValidSplit)
    assert "valid_loss" in clf.estimator_.history[-1]


def test_validation_split_holds_out_whole_recordings():
    X, y, groups = make_contacts()
    clf = sliding_pipeline(validation_fraction=0.25).fit(X, y, groups=groups)
    held_out = np.zeros(len(X), dtype=bool)
    held_out[clf.validation_contacts_] = True
    assert held_out.any()
    assert not set(groups[held_out]) & set(groups[~held_out])


def test_no_validation_trains_without_early_stopping():
    X, y, _ = make_contacts()
    clf = sliding_pipeline(validation_fraction=None).fit(X, y)
    assert clf.validation_contacts_.size == 0
    assert clf.estimator_.train_split is None
    assert len(clf.estimator_.history) == 8
    assert "valid_loss" not in clf.estimator_.history[-1]


class ValidatingSpy(SpyEstimator):
    """A window classifier (no skorch) that uses a validation split: records what the
    contact classifier hands it."""

    def uses_validation_split(self):
        return True

    @contextlib.contextmanager
    def validation_split(self, X_valid, y_valid, *, classes):
        self.handed_ = (None if X_valid is None else X_valid.shape, list(classes))
        yield self


def test_the_validation_split_is_asked_of_the_estimator():
    X, y, _ = make_contacts(n_channels=3)
    clf = ContactClassifier(windows=ContactWindows(offset_ms=15, step=4),
                            estimator=ValidatingSpy(), validation_fraction=0.25,
                            random_state=0).fit(X, y)
    n_windows = ContactWindows(offset_ms=15, step=4).n_windows()
    assert clf.estimator_.handed_ == ((9 * n_windows, 3, 40), [0, 1, 2])
    unvalidated = clone(clf).set_params(validation_fraction=None).fit(X, y)
    assert unvalidated.estimator_.handed_ == (None, [0, 1, 2])


class FlatModule(torch.nn.Module):
    def __init__(self, n_inputs=3 * 40, n_classes=3):
        super().__init__()
        self.linear = torch.nn.Linear(n_inputs, n_classes)

    def forward(self, x):
        return self.linear(x.reshape(len(x), -1))


def test_a_skorch_net_of_another_class_gets_the_split_by_contact():
    X, y, _ = make_contacts(n_channels=3)
    net = NeuralNetClassifier(FlatModule, criterion=torch.nn.CrossEntropyLoss, max_epochs=2,
                              batch_size=32, verbose=0)
    clf = sliding_pipeline(estimator=net, validation_fraction=0.25).fit(X.astype("float32"), y)
    assert clf.validation_contacts_.size == 9
    assert "valid_loss" in clf.estimator_.history[-1]
    assert clf.estimator_.classes == [0, 1, 2]
    assert isinstance(clf.estimator_.train_split, ValidSplit)  # its own, restored


def test_a_validation_split_needs_a_method_or_a_skorch_net():
    with pytest.raises(TypeError, match="has no validation_split"):
        with validation_split(SpyEstimator(), None, None, classes=[0, 1]):
            pass


def time_coded_contacts(n=6, n_timepoints=100):
    X = np.tile(np.arange(n_timepoints, dtype=np.float64), (n, 1, 1))
    return X + 1000.0 * np.arange(n)[:, None, None], np.array(["a", "b"] * (n // 2))


@pytest.mark.parametrize(("offset_ms", "n_predictions", "stride"), [(15, 15, 3), (50, 8, 3),
                                                                   (5, 4, 7)])
def test_voting_windows_end_offset_plus_k_strides_after_onset(offset_ms, n_predictions,
                                                               stride):
    X, y = time_coded_contacts()
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=offset_ms, step=2),
        estimator=SpyEstimator(),
        vote=MajorityVote(n_predictions=n_predictions, stride=stride),
    ).fit(X, y)
    clf.predict(X)
    seen = clf.estimator_.predict_windows_.reshape(len(X), n_predictions, 1, 40)
    o = offset_ms // 5
    for contact in range(len(X)):
        for k in range(n_predictions):
            last = seen[contact, k, 0, -1] - 1000 * contact
            assert last == 40 + o + k * stride - 1
    # training windows follow the windows' own geometry (step 2 up to the horizon)
    fit_last = clf.estimator_.fit_windows_[:, 0, -1] % 1000
    assert fit_last[0] == 40 + o - 1 and np.all(np.diff(fit_last[: (60 - o) // 2 + 1]) == 2)


def test_estimators_without_predict_proba_vote_hard_only():
    X, y, _ = make_contacts()
    estimator = make_pipeline(FunctionTransformer(flatten), RidgeClassifier())
    clf = sliding_pipeline(estimator=estimator).fit(X, y)
    assert clf.score(X, y) > 0.8
    assert np.allclose(clf.predict_proba(X).sum(axis=1), 1)
    with pytest.raises(ValueError, match="vote.kind='soft' needs an estimator with predict_proba"):
        sliding_pipeline(estimator=estimator, vote=MajorityVote(kind="soft")).fit(X, y)


def test_sklearn_estimator_in_the_slot_with_soft_vote():
    X, y, _ = make_contacts()
    estimator = make_pipeline(FunctionTransformer(flatten), LogisticRegression(max_iter=500))
    clf = sliding_pipeline(estimator=estimator, vote=MajorityVote(kind="soft", n_predictions=8))
    assert clf.fit(X, y).score(X, y) > 0.8


def test_random_state_seeds_the_estimator_and_gives_identical_predictions():
    X, y, groups = make_contacts()
    a = sliding_pipeline(random_state=7).fit(X, y, groups=groups)
    b = sliding_pipeline(random_state=7).fit(X, y, groups=groups)
    assert a.estimator_.random_state == 7
    assert np.array_equal(a.predict_proba_windows(X), b.predict_proba_windows(X))
    assert np.array_equal(a.validation_contacts_, b.validation_contacts_)


def test_joint_grid_search_over_windows_model_and_vote_with_group_kfold():
    X, y, groups = make_contacts(n_recordings=12)
    grid = {
        "windows__offset_ms": [15, 50],
        "windows__step": [4, 8],
        "estimator__module__hidden_size": [4, 8],
        "vote__n_predictions": [3, 5],
    }
    search = GridSearchCV(
        sliding_pipeline(estimator=tiny_gru(max_epochs=3)), grid, cv=GroupKFold(n_splits=2),
        error_score="raise",
    )
    search.fit(X, y, groups=groups)
    assert len(search.cv_results_["params"]) == 16
    assert set(search.best_params_) == set(grid)
    assert np.all(np.isfinite(search.cv_results_["mean_test_score"]))
    best = search.best_estimator_
    assert best.windows_.offset_ms == search.best_params_["windows__offset_ms"]
    assert best.predict(X).shape == (len(X),)


def test_vote_needing_more_windows_than_segments_hold_fails_before_training():
    X, y, _ = make_contacts()
    clf = sliding_pipeline(vote=MajorityVote(n_predictions=30))  # 15 + 29 * 15 ms > 300 ms
    with pytest.raises(ValueError, match=r"too short after the onset.*vote.n_predictions=30"):
        clf.fit(X, y)
    assert not hasattr(clf, "estimator_")


def test_input_errors():
    X, y, groups = make_contacts()
    clf = sliding_pipeline()
    with pytest.raises(ValueError, match="holds 36 contacts but y holds 35"):
        clf.fit(X, y[:-1])
    with pytest.raises(ValueError, match="groups holds 35 entries but X holds 36"):
        clf.fit(X, y, groups=groups[:-1])
    with pytest.raises(ValueError, match="only 1 class"):
        clf.fit(X, np.full(len(X), "human"))
    with pytest.raises(ValueError, match=r"'validation_fraction' parameter of ContactClassifier "
                                         r"must be a float in the range \[0.0, 1.0\) or None"):
        sliding_pipeline(validation_fraction=1.5).fit(X, y)
    with pytest.raises(ValueError, match="single recording"):
        clf.fit(X, y, groups=np.zeros(len(X)))
    bad = X.copy()
    bad[3, 1, 50] = np.inf
    with pytest.raises(ValueError, match="infinity"):
        clf.fit(bad, y)
    clf.fit(X, y)
    with pytest.raises(ValueError, match="X has 3 features, but ContactClassifier is expecting 4"):
        clf.predict(X[:, :3])
    with pytest.warns(UserWarning, match=r"labels \['steel'\] that were not seen at fit"):
        assert clf.score(X, np.where(y == "pvc", "steel", y)) <= np.mean(y != "pvc")
