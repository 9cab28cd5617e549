"""RecallGuarantee: the arithmetic against brute force, the refusal, the guarantee checked
by repeated calibration draws, the decision rule, the estimator contract and its errors."""

import math
import warnings

import numpy as np
import pytest
from scipy.stats import norm
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.frozen import FrozenEstimator
from sklearn.linear_model import LogisticRegression

from skcontact.safety import RecallGuarantee, recall_p_values, required_recordings


class ScoreColumn(ClassifierMixin, BaseEstimator):
    """A 'fitted' classifier whose probability of class 0 is the input's first column."""

    def __init__(self, classes=("human", "pvc", "aluminium")):
        self.classes = classes

    def fit(self, X, y=None):
        self.classes_ = np.asarray(self.classes)
        return self

    def predict(self, X):
        return self.classes_[self.predict_proba(X).argmax(axis=1)]

    def predict_proba(self, X):
        X = np.asarray(X, dtype=float)
        rest = X[:, 1:len(self.classes)] if X.shape[1] >= len(self.classes) else None
        if rest is None:
            rest = np.repeat((1 - X[:, :1]) / (len(self.classes) - 1), len(self.classes) - 1, 1)
        return np.column_stack([X[:, 0], rest])


def frozen(classes=("human", "pvc", "aluminium")):
    return FrozenEstimator(ScoreColumn(classes).fit(None))


def test_required_recordings_is_the_smallest_n_with_no_miss_certifying():
    for recall in (0.8, 0.9, 0.95, 0.98, 0.99):
        for confidence in (0.8, 0.9, 0.95):
            n = next(n for n in range(1, 10_000) if recall**n <= 1 - confidence)
            assert required_recordings(recall, confidence) == n
    assert (required_recordings(0.9, 0.9), required_recordings(0.99, 0.95)) == (22, 299)


@pytest.mark.parametrize("n", [5, 30, 100])
def test_binary_p_values_are_hoeffding_or_the_exact_binomial_tail_whichever_is_smaller(n):
    alpha = 0.1
    for k in range(n + 1):
        rate = k / n
        binomial = sum(math.comb(n, i) * alpha**i * (1 - alpha) ** (n - i)
                       for i in range(k + 1))
        kl = 0.0 if rate >= alpha else (
            (rate * math.log(rate / alpha) if rate else 0.0)
            + (1 - rate) * math.log((1 - rate) / (1 - alpha)))
        expected = min(math.exp(-n * kl), binomial)
        p = recall_p_values([rate], n, 1 - alpha, binary=True)[0]
        assert p == pytest.approx(expected, rel=1e-9, abs=1e-15), (k, n)


def test_too_few_target_recordings_are_refused_naming_the_number_needed():
    X = np.column_stack([np.ones(21), np.zeros((21, 2))])
    guard = RecallGuarantee(frozen(), recall=0.9, confidence=0.9)
    with pytest.raises(ValueError, match="21 recordings with 'human'.*needs at least 22"):
        guard.fit(X, np.full(21, "human"), groups=np.arange(21))
    X = np.column_stack([np.ones(22), np.zeros((22, 2))])
    with pytest.warns(UserWarning, match="at most two values"):  # one-hot probabilities
        assert guard.fit(X, np.full(22, "human"), groups=np.arange(22)).threshold_ == 1.0


def _recordings(rng, n_recordings, per_recording=3, mu=1.5):
    """Target contacts whose scores share a recording effect: score = sigmoid(r + e),
    r ~ N(mu, 1) per recording, e ~ N(0, 0.5^2) per contact."""
    r = np.repeat(rng.normal(mu, 1.0, n_recordings), per_recording)
    score = 1 / (1 + np.exp(-(r + rng.normal(0, 0.5, r.size))))
    X = np.column_stack([score, (1 - score) / 2, (1 - score) / 2])
    return X, np.full(r.size, "human"), np.repeat(np.arange(n_recordings), per_recording)


def _true_recall(threshold, mu=1.5):
    """P(human decided) for a new contact of a new recording under _recordings: its score
    reaches the threshold, or it is the argmax anyway (score > 1/3)."""
    threshold = min(threshold, 1 / 3)
    if threshold <= 0:
        return 1.0
    if threshold >= 1:
        return 0.0
    logit = math.log(threshold / (1 - threshold))
    return 1 - norm.cdf((logit - mu) / math.sqrt(1 + 0.25))


@pytest.mark.parametrize("recall", [0.9, 0.95])
def test_over_300_calibration_draws_the_true_recall_falls_short_at_most_delta(recall):
    """The true recall is computed exactly (no held-out sampling noise); 300 draws give
    the failure frequency to about +-0.017 at delta = 0.1, so the bound is 0.1 + 3 sd."""
    rng = np.random.default_rng(0)
    guard = RecallGuarantee(frozen(), recall=recall, confidence=0.9)
    short, thresholds = 0, []
    for _ in range(300):
        X, y, groups = _recordings(rng, 60)
        guard.fit(X, y, groups=groups)
        short += _true_recall(guard.threshold_) < recall
        thresholds.append(guard.threshold_)
        assert guard.recall_bound_ >= recall
    assert short / 300 <= 0.1 + 3 * math.sqrt(0.1 * 0.9 / 300)
    assert np.median(thresholds) > 0.1  # informative, not "always call it human"


def test_the_decision_is_the_target_from_the_threshold_on_else_the_estimators_own():
    X, y, groups = _recordings(np.random.default_rng(1), 40)
    guard = RecallGuarantee(frozen(), recall=0.9, confidence=0.9).fit(X, y, groups=groups)
    t = guard.threshold_
    assert 0 < t < 1 / 3
    probe = np.array([[t, 0.7, 0.2], [t - 1e-3, 0.1, 0.3], [t - 1e-3, 0.3, 0.1],
                      [t - 1e-3, 0.01, 0.01]])  # the last: below t, the argmax anyway
    assert guard.predict(probe).tolist() == ["human", "aluminium", "pvc", "human"]
    np.testing.assert_array_equal(guard.predict_proba(probe), probe)
    assert guard.n_calibration_recordings_ == 40 and guard.n_calibration_contacts_ == 120


def test_clone_keeps_parameters_and_a_frozen_estimator_is_not_refitted():
    clf = LogisticRegression().fit(np.eye(4), ["human", "pvc"] * 2)
    coef = clf.coef_.copy()
    guard = RecallGuarantee(FrozenEstimator(clf), recall=0.8, confidence=0.8)
    twin = clone(guard)
    assert twin.get_params()["recall"] == 0.8 and twin.get_params()["confidence"] == 0.8
    assert twin.get_params()["estimator__estimator"] is not None
    rng = np.random.default_rng(2)
    X = rng.normal(size=(80, 4)) + np.r_[1, 0, 1, 0]
    guard.fit(X, ["human", "pvc"] * 40, groups=np.arange(80))
    np.testing.assert_array_equal(clf.coef_, coef)


def test_with_cv_it_fits_on_some_recordings_and_calibrates_on_the_others():
    rng = np.random.default_rng(3)
    groups = np.repeat(np.arange(200), 3)
    y = np.where(groups % 2, "human", "pvc")
    X = rng.normal(size=(600, 2)) + 2.0 * (y == "human")[:, None]
    guard = RecallGuarantee(LogisticRegression(), recall=0.9, confidence=0.9, cv=0.5,
                            random_state=0).fit(X, y, groups=groups)
    from sklearn.model_selection import GroupShuffleSplit

    train, calibration = next(GroupShuffleSplit(n_splits=1, test_size=0.5, random_state=0)
                              .split(X, y, groups))
    human_calibration = np.unique(groups[calibration][y[calibration] == "human"])
    assert guard.n_calibration_recordings_ == len(human_calibration) > 30
    assert guard.n_calibration_contacts_ == 3 * guard.n_calibration_recordings_
    np.testing.assert_allclose(  # fitted on the training recordings only
        guard.estimator_.coef_, clone(LogisticRegression()).fit(X[train], y[train]).coef_)
    again = clone(guard).fit(X, y, groups=groups)
    assert again.threshold_ == guard.threshold_  # seeded split


@pytest.mark.parametrize(("params", "fit_kwargs", "match"), [
    ({"recall": 1.0}, {}, "recall must be a number strictly between 0 and 1"),
    ({"confidence": 0}, {}, "confidence must be a number strictly between 0 and 1"),
    ({"target_class": "cat"}, {}, "target_class='cat' is not among"),
    ({"thresholds": [0.5, 1.0]}, {}, "thresholds must be a 1-D ascending sequence"),
    ({"cv": 0.5}, {}, "cv must be None for a FrozenEstimator"),
    ({}, {"groups": np.arange(3)}, "groups has 3 entries for 90 contacts"),
])
def test_user_errors_name_the_parameter(params, fit_kwargs, match):
    X, y, groups = _recordings(np.random.default_rng(4), 30)
    guard = RecallGuarantee(frozen(), **params)
    with pytest.raises(ValueError, match=match):
        guard.fit(X, y, **{"groups": groups, **fit_kwargs})


def test_an_unfitted_estimator_without_cv_is_refused():
    X, y, groups = _recordings(np.random.default_rng(5), 30)
    with pytest.raises(ValueError, match="FrozenEstimator, or give cv"):
        RecallGuarantee(LogisticRegression()).fit(X, y, groups=groups)


def test_without_groups_it_warns_that_contacts_are_taken_as_independent():
    X, y, _ = _recordings(np.random.default_rng(6), 30)
    with pytest.warns(UserWarning, match="assumes independent contacts"):
        RecallGuarantee(frozen(), recall=0.9).fit(X, y)


@pytest.fixture(scope="module")
def guarded_builtin():
    """A soft-vote GRU pipeline fitted on 10 built-in training recordings, guaranteed on
    the benchmark split's first 150 recordings."""
    from skcontact import ContactClassifier, ContactWindows, GRUClassifier, MajorityVote
    from skcontact.datasets import load_panda_contacts

    train, calibration = load_panda_contacts("train"), load_panda_contacts("benchmark")
    train = train.subset(np.isin(train.groups, np.unique(train.groups)[::8]))
    calibration = calibration.subset(np.isin(calibration.groups,
                                             np.unique(calibration.groups)[:150]))
    clf = ContactClassifier(
        windows=ContactWindows(offset_ms=15, step=4), vote=MajorityVote(kind="soft"),
        estimator=GRUClassifier(module__hidden_size=8, module__num_layers=1, max_epochs=8,
                                verbose=0),
        random_state=0,
    ).fit(train.X, train.y, groups=train.groups)
    guard = RecallGuarantee(FrozenEstimator(clf), recall=0.9, confidence=0.8)
    return guard.fit(calibration.X, calibration.y, groups=calibration.groups)


def test_offline_online_and_saved_decisions_are_the_guarded_ones(guarded_builtin, tmp_path):
    from skcontact import load, save
    from skcontact.datasets import load_panda_contacts
    from skcontact.deployment import StreamingClassifier

    test = load_panda_contacts("test")
    guard = guarded_builtin
    expected = guard.predict(test.X)
    assert 0 < guard.threshold_ < 1 and (expected == "human").mean() > (
        guard.estimator_.predict(test.X) == "human").mean()  # the threshold adds humans
    streamed = StreamingClassifier(guard).replay_contacts(test.X)
    assert [d.label for d in streamed] == expected.tolist()
    save(guard, tmp_path / "guarded.skc")
    np.testing.assert_array_equal(load(tmp_path / "guarded.skc").predict(test.X), expected)


def test_deploying_refuses_a_hard_vote_or_an_estimator_without_a_plan(guarded_builtin):
    import copy

    from skcontact.datasets import load_panda_contacts

    hard = copy.deepcopy(guarded_builtin.estimator_.estimator)
    hard.vote_.set_params(kind="hard")
    test = load_panda_contacts("test")
    guard = RecallGuarantee(FrozenEstimator(hard), recall=0.8, confidence=0.8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # few distinct hard-vote fractions
        guard.fit(test.X, test.y, groups=test.groups)
    with pytest.raises(ValueError, match="soft vote without early-decision rules"):
        guard.deployment_spec()
    X, y, groups = _recordings(np.random.default_rng(7), 30)
    stub = RecallGuarantee(frozen(), recall=0.9).fit(X, y, groups=groups)
    with pytest.raises(TypeError, match="ScoreColumn has no deployment spec"):
        stub.deployment_spec()


def test_calibrate_threshold_from_scores_is_what_the_guarantee_fits():
    """The public calibration on precomputed scores (used for repeated draws) gives the
    fitted guarantee's threshold and bound, and checks its inputs."""
    from skcontact.safety import calibrate_threshold

    rng = np.random.default_rng(3)
    score = rng.beta(4, 1, size=180)
    X = np.column_stack([score, 1 - score])
    y = np.repeat(["human", "pvc"], 90)
    groups = np.repeat(np.arange(60), 3)
    guard = RecallGuarantee(frozen(("human", "pvc")), recall=0.9, confidence=0.9).fit(
        X, y, groups=groups)
    human = y == "human"
    result = calibrate_threshold(score[human], score[human] >= 0.5, groups[human],
                                 recall=0.9, confidence=0.9)
    assert (result.threshold, result.recall_bound, result.n_recordings) == (
        guard.threshold_, guard.recall_bound_, guard.n_calibration_recordings_)
    assert result.n_contacts == 90 and result.calibration_recall == guard.calibration_recall_
    with pytest.raises(ValueError, match="1-D of one length"):
        calibrate_threshold(score[:5], score[:4] > 0.5, np.arange(5), recall=0.9)
    with pytest.raises(ValueError, match="finite"):
        calibrate_threshold(np.full(30, np.nan), np.zeros(30, bool), np.arange(30), recall=0.9)
    with pytest.raises(ValueError, match="needs at least 22"):
        calibrate_threshold(score[:21], score[:21] > 0.5, np.arange(21), recall=0.9,
                            confidence=0.9)


def test_the_guarantee_itself_saves_streams_and_exports(guarded_builtin, tmp_path):
    """Save, load, stream and ONNX export take the RecallGuarantee itself (its
    deployment spec): the guarded decisions on every path."""
    import onnxruntime  # noqa: F401  (the export extra; installed with the test extra)

    from skcontact import load, save
    from skcontact.datasets import load_panda_contacts
    from skcontact.deployment import StreamingClassifier

    test = load_panda_contacts("test")
    guard = guarded_builtin
    expected = guard.predict(test.X)
    loaded = load(save(guard, tmp_path / "guard.skc"))
    assert isinstance(loaded, RecallGuarantee) and loaded.threshold_ == guard.threshold_
    assert loaded.recall_bound_ == guard.recall_bound_
    np.testing.assert_array_equal(loaded.predict(test.X), expected)
    for backend in ("estimator", "onnxruntime"):
        streamed = StreamingClassifier(loaded, backend=backend).replay_contacts(test.X[:30])
        assert [d.label for d in streamed] == expected[:30].tolist()
    spec = guard.deployment_spec()
    assert spec.vote.priority_class == "human" and spec.vote.priority_threshold == \
        guard.threshold_ and spec.owner.startswith("RecallGuarantee(")


def test_a_guarded_graded_seed_ensemble_streams_its_guarded_decisions():
    """The guarantee over a SeedEnsemble of graded Hydra pipelines (no ContactClassifier
    inside): streaming decides as predict."""
    from skcontact.classifiers.convolution_based import HydraClassifier
    from skcontact.datasets import load_panda_contacts
    from skcontact.deployment import StreamingClassifier
    from skcontact.presets import decide_at, with_option

    train, calibration = load_panda_contacts("train"), load_panda_contacts("benchmark")
    hydra = HydraClassifier(n_kernels=4, n_groups=8, random_state=0).graded()
    ensemble = with_option(decide_at(100, hydra, prefix=True, random_state=0),
                           "seed ensemble", random_state=0, n_members=2)
    ensemble.fit(train.X, train.y, groups=train.groups)
    guard = RecallGuarantee(FrozenEstimator(ensemble), recall=0.9, confidence=0.8).fit(
        calibration.X, calibration.y, groups=calibration.groups)
    assert guard.threshold_ > 0
    X = calibration.X[:40]
    streamed = StreamingClassifier(guard, backend="torch").replay_contacts(X)
    assert [d.label for d in streamed] == guard.predict(X).tolist()
