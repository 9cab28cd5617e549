"""The training options of the frontier: per-channel scaling, augmentation, seed ensembles."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.base import BaseEstimator, ClassifierMixin, clone
from sklearn.model_selection import GridSearchCV, StratifiedGroupKFold
from sklearn.pipeline import make_pipeline

from skcontact.training import AugmentedClassifier, ChannelScaler, SeedEnsemble, augment_contacts
from synthetic_contacts import make_contacts
from tiny_models import fixed_pipeline


class RecordingClassifier(ClassifierMixin, BaseEstimator):
    """Predicts the majority class; remembers what fit saw; probabilities depend on the seed."""

    def __init__(self, random_state=None):
        self.random_state = random_state

    def fit(self, X, y, groups=None):
        self.classes_ = np.unique(y)
        self.seen_X_, self.seen_y_, self.seen_groups_ = np.asarray(X), np.asarray(y), groups
        return self

    def predict_proba(self, X):
        rng = np.random.default_rng(self.random_state)
        p = rng.dirichlet(np.ones(len(self.classes_)))
        return np.tile(p, (len(X), 1))

    def predict(self, X):
        return self.classes_[np.argmax(self.predict_proba(X), axis=1)]


class NoSeedClassifier(RecordingClassifier):
    def __init__(self):
        pass


# -- ChannelScaler ------------------------------------------------------------------------
def test_channel_scaler_standardises_each_channel_over_series_and_time():
    rng = np.random.default_rng(0)
    X = rng.normal(loc=[[5.0], [-2.0], [0.0]], scale=[[30.0], [0.01], [1.0]],
                   size=(20, 3, 50))
    scaled = ChannelScaler().fit_transform(X)
    np.testing.assert_allclose(scaled.mean(axis=(0, 2)), 0, atol=1e-10)
    np.testing.assert_allclose(scaled.std(axis=(0, 2)), 1, rtol=1e-10)
    np.testing.assert_allclose(ChannelScaler().fit(X).inverse_transform(scaled), X,
                               rtol=1e-10)


def test_channel_scaler_uses_the_training_statistics_on_new_data():
    X = np.zeros((4, 2, 10))
    X[:, 0] = 1.0
    X[:2, 1] = 4.0  # channel 1: mean 2, std 2
    scaler = ChannelScaler().fit(X)
    np.testing.assert_allclose(scaler.mean_, [1.0, 2.0])
    np.testing.assert_allclose(scaler.scale_, [1.0, 2.0])           # channel 0 constant: 1
    new = np.full((1, 2, 3), 6.0)
    np.testing.assert_allclose(scaler.transform(new)[0, :, 0], [5.0, 2.0])


@pytest.mark.parametrize(("with_mean", "with_std"), [(False, True), (True, False)])
def test_channel_scaler_can_leave_the_mean_or_the_spread(with_mean, with_std):
    X = np.stack([np.full((2, 5), 10.0), np.full((2, 5), 30.0)])
    scaler = ChannelScaler(with_mean=with_mean, with_std=with_std).fit(X)
    assert scaler.mean_.tolist() == ([20.0, 20.0] if with_mean else [0.0, 0.0])
    assert scaler.scale_.tolist() == ([10.0, 10.0] if with_std else [1.0, 1.0])


def test_channel_scaler_keeps_float32_and_univariate_shape():
    X, _, _ = make_contacts(n_recordings=3, per_recording=1)
    assert ChannelScaler().fit_transform(X).dtype == np.float32
    assert ChannelScaler().fit_transform(X[:, 0]).shape == X[:, 0].shape


def test_channel_scaler_names_wrong_channels_and_nan():
    X, _, _ = make_contacts(n_recordings=3, per_recording=1, n_channels=4)
    scaler = ChannelScaler().fit(X)
    with pytest.raises(ValueError, match="4"):
        scaler.transform(X[:, :3])
    bad = X.copy()
    bad[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        ChannelScaler().fit(bad)


def test_channel_scaler_in_a_pipeline_routes_groups_and_is_searchable():
    X, y, groups = make_contacts(n_recordings=9, per_recording=2)
    pipeline = make_pipeline(ChannelScaler(), fixed_pipeline(random_state=0))
    pipeline.fit(X, y, contactclassifier__groups=groups)
    assert pipeline.predict(X).shape == y.shape
    search = GridSearchCV(pipeline, {"channelscaler__with_std": [True, False]},
                          cv=StratifiedGroupKFold(3)).fit(X, y, groups=groups)
    assert set(search.cv_results_["param_channelscaler__with_std"]) == {True, False}


# -- augment_contacts ---------------------------------------------------------------------
segments = st.integers(2, 5).flatmap(lambda n: st.tuples(
    st.just(n), st.integers(1, 3), st.integers(4, 12), st.integers(0, 2**16)))


@settings(max_examples=40, deadline=None)
@given(segments, st.integers(0, 3), st.integers(0, 3))
def test_shifted_copies_are_the_contacts_moved_by_at_most_shift_samples(shape, n_copies,
                                                                       shift):
    n, n_channels, n_timepoints, seed = shape
    shift = min(shift, n_timepoints - 1)
    X = np.random.default_rng(seed).normal(size=(n, n_channels, n_timepoints))
    y = np.arange(n) % 2
    Xa, ya, ga = augment_contacts(X, y, onset_index=1, n_copies=n_copies, shift=shift,
                                  random_state=seed)
    assert Xa.shape == (n * (1 + n_copies), n_channels, n_timepoints)
    np.testing.assert_array_equal(Xa[:n], X)
    np.testing.assert_array_equal(ya, np.tile(y, 1 + n_copies))
    np.testing.assert_array_equal(ga, np.tile(np.arange(n), 1 + n_copies))
    index = np.arange(n_timepoints)
    for k in range(n, len(Xa)):
        original = X[k % n]
        moved = [np.take(original, np.clip(index - s, 0, n_timepoints - 1), axis=1)
                 for s in range(-shift, shift + 1)]
        assert any(np.array_equal(Xa[k], m) for m in moved)


@settings(max_examples=30, deadline=None)
@given(segments, st.floats(0.01, 0.9), st.integers(1, 3))
def test_amplitude_scaling_keeps_the_pre_onset_level(shape, amplitude, onset_index):
    n, n_channels, n_timepoints, seed = shape
    onset_index = min(onset_index, n_timepoints - 1)
    X = np.random.default_rng(seed).normal(size=(n, n_channels, n_timepoints)) + 3.0
    Xa, _, _ = augment_contacts(X, np.zeros(n), onset_index=onset_index, n_copies=2,
                                amplitude=amplitude, random_state=seed)
    level = X[:, :, :onset_index].mean(axis=2)
    for copy in (Xa[n:2 * n], Xa[2 * n:]):
        np.testing.assert_allclose(copy[:, :, :onset_index].mean(axis=2), level, atol=1e-9)
        away = np.abs(X - level[..., None]) > 1e-6
        ratio = (copy - level[..., None])[away] / (X - level[..., None])[away]
        assert np.all((ratio > 1 - amplitude - 1e-6) & (ratio < 1 + amplitude + 1e-6))


def test_noise_is_relative_to_each_channels_spread():
    rng = np.random.default_rng(0)
    X = rng.normal(scale=[[100.0], [0.01]], size=(200, 2, 100))
    Xa, _, _ = augment_contacts(X, np.zeros(200), onset_index=10, noise=0.1, random_state=0)
    added = (Xa[200:] - X).std(axis=(0, 2))
    np.testing.assert_allclose(added, 0.1 * X.std(axis=(0, 2)), rtol=0.02)


def test_bias_offsets_each_channel_by_a_constant_within_its_spread():
    rng = np.random.default_rng(0)
    X = rng.normal(scale=[[100.0], [0.01]], size=(300, 2, 50))
    Xa, _, _ = augment_contacts(X, np.zeros(300), onset_index=10, bias=0.5, random_state=0)
    offset = Xa[300:] - X
    np.testing.assert_allclose(offset, offset[:, :, :1] * np.ones((1, 1, 50)), atol=1e-9)
    reach = np.abs(offset[:, :, 0]).max(axis=0) / X.std(axis=(0, 2))
    assert np.all(reach <= 0.5) and np.all(reach > 0.45)   # uniform in [-0.5, 0.5] sd
    # bias=0 draws nothing: the noise is the stream's next draw after the (zero) shifts
    plain = augment_contacts(X, np.zeros(300), onset_index=10, noise=0.1, random_state=0)[0]
    rng = np.random.RandomState(0)
    rng.randint(0, 1, size=300)
    expected = X + 0.1 * X.std(axis=(0, 2))[None, :, None] * rng.standard_normal(X.shape)
    np.testing.assert_allclose(plain[300:], expected, rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="bias must be a float >= 0"):
        augment_contacts(X, np.zeros(300), onset_index=10, bias=-1.0)


def test_augmentation_is_seeded_and_keeps_dtype_groups_and_2d_input():
    X, y, groups = make_contacts(n_recordings=4, per_recording=2)
    options = {"onset_index": 40, "n_copies": 2, "noise": 0.1, "amplitude": 0.2, "shift": 3}
    first = augment_contacts(X, y, groups, random_state=1, **options)
    again = augment_contacts(X, y, groups, random_state=1, **options)
    other = augment_contacts(X, y, groups, random_state=2, **options)
    np.testing.assert_array_equal(first[0], again[0])
    assert not np.array_equal(first[0], other[0])
    assert first[0].dtype == np.float32
    np.testing.assert_array_equal(first[2], np.tile(groups, 3))
    assert augment_contacts(X[:, 0], y, onset_index=40, shift=2)[0].shape == (16, 100)
    unchanged = augment_contacts(X, y, onset_index=40, n_copies=0)[0]
    np.testing.assert_array_equal(unchanged, X)


@pytest.mark.parametrize(("options", "message"), [
    ({"onset_index": 0}, "onset_index must be an int in \\[1, 99\\]"),
    ({"onset_index": 100}, "onset_index"),
    ({"onset_index": 5, "amplitude": 1.0}, "amplitude must be a float in \\[0, 1\\)"),
    ({"onset_index": 5, "shift": -1}, "shift must be an int"),
    ({"onset_index": 5, "n_copies": True}, "n_copies must be an int >= 0"),
    ({"onset_index": 5, "noise": -0.1}, "noise must be a float >= 0"),
])
def test_augmentation_names_the_bad_parameter(options, message):
    X, y, _ = make_contacts(n_recordings=3, per_recording=1)
    with pytest.raises(ValueError, match=message):
        augment_contacts(X, y, **options)


def test_augmentation_names_bad_inputs():
    X, y, _ = make_contacts(n_recordings=3, per_recording=1)
    with pytest.raises(ValueError, match="groups holds 2 entries but X holds 3 contacts"):
        augment_contacts(X, y, [0, 1], onset_index=40)
    with pytest.raises(ValueError, match="1 time point"):
        augment_contacts(X[:, :, :1], y, onset_index=1)
    with pytest.raises(ValueError, match="y"):
        augment_contacts(X, y[:2], onset_index=40)


# -- AugmentedClassifier ------------------------------------------------------------------
def test_augmented_classifier_fits_on_the_copies_in_their_contacts_recordings():
    X, y, groups = make_contacts(n_recordings=4, per_recording=2)
    clf = AugmentedClassifier(RecordingClassifier(), n_copies=3, noise=0.1, onset_index=40,
                              random_state=0).fit(X, y, groups=groups)
    assert clf.n_training_contacts_ == 4 * len(X) == len(clf.classifier_.seen_X_)
    np.testing.assert_array_equal(clf.classifier_.seen_groups_, np.tile(groups, 4))
    np.testing.assert_array_equal(clf.classifier_.seen_y_, np.tile(y, 4))
    alone = AugmentedClassifier(RecordingClassifier(), onset_index=40).fit(X, y)
    np.testing.assert_array_equal(alone.classifier_.seen_groups_,
                                  np.tile(np.arange(len(X)), 2))


def test_augmented_classifier_reads_the_onset_from_the_contact_windows():
    X, y, groups = make_contacts(n_recordings=6, per_recording=2)
    pipeline = fixed_pipeline(random_state=0)
    clf = AugmentedClassifier(pipeline, n_copies=1, shift=2, random_state=0)
    assert clf.fit(X, y, groups=groups).predict(X).shape == y.shape
    assert clf.predict_proba(X).shape == (len(X), 3)
    with pytest.raises(ValueError, match="set onset_index"):
        AugmentedClassifier(RecordingClassifier()).fit(X, y)


def test_augmented_classifier_hides_predict_proba_its_classifier_lacks():
    from sklearn.linear_model import RidgeClassifier

    assert not hasattr(AugmentedClassifier(RidgeClassifier(), onset_index=1), "predict_proba")


def test_augmented_classifier_parameters_are_searchable_with_groups():
    X, y, groups = make_contacts(n_recordings=9, per_recording=2)
    clf = AugmentedClassifier(fixed_pipeline(random_state=0), noise=0.05, random_state=0)
    search = GridSearchCV(clf, {"noise": [0.0, 0.1], "classifier__windows__offset_ms": [30]},
                          cv=StratifiedGroupKFold(3)).fit(X, y, groups=groups)
    assert search.best_estimator_.classifier_.component("windows").offset_ms == 30
    assert clone(clf).get_params()["classifier__vote__n_predictions"] == 4


def test_a_bias_augmented_classifier_saves_loads_and_streams_as_fitted(tmp_path):
    import skcontact
    from skcontact.deployment import StreamingClassifier

    X, y, groups = make_contacts(n_recordings=6, per_recording=2)
    clf = AugmentedClassifier(fixed_pipeline(random_state=0), bias=0.5, random_state=0)
    clf.fit(X, y, groups=groups)
    skcontact.save(clf, tmp_path / "m.skc")
    loaded = skcontact.load(tmp_path / "m.skc")
    assert loaded.get_params()["bias"] == 0.5
    np.testing.assert_array_equal(loaded.predict(X), clf.predict(X))
    streamed = StreamingClassifier(loaded, backend="torch").replay_contacts(X)
    assert [d.label for d in streamed] == list(clf.predict(X))


# -- SeedEnsemble -------------------------------------------------------------------------
def test_seed_ensemble_averages_members_seeded_in_turn():
    X, y, groups = make_contacts(n_recordings=3, per_recording=2)
    ensemble = SeedEnsemble(RecordingClassifier(), n_members=4, random_state=10)
    ensemble.fit(X, y, groups=groups)
    assert [m.random_state for m in ensemble.members_] == [10, 11, 12, 13]
    assert all(m.seen_groups_ is groups for m in ensemble.members_)
    expected = np.mean([RecordingClassifier(s).fit(X, y).predict_proba(X)
                        for s in (10, 11, 12, 13)], axis=0)
    np.testing.assert_allclose(ensemble.predict_proba(X), expected)
    np.testing.assert_array_equal(ensemble.predict(X),
                                  ensemble.classes_[expected.argmax(axis=1)])


def test_seed_ensemble_reseeds_nested_estimators_with_seeds_of_their_own():
    pytest.importorskip("sktime")
    from skcontact import ContactClassifier, ContactWindows, MajorityVote
    from skcontact.classifiers.convolution_based import MiniRocketClassifier

    X, y, groups = make_contacts(n_recordings=6, per_recording=2)
    pipeline = ContactClassifier(
        windows=ContactWindows(mode="fixed", offset_ms=50, length=None),
        estimator=MiniRocketClassifier(n_kernels=84, random_state=7),
        vote=MajorityVote(kind="hard", n_predictions=1), random_state=7)
    ensemble = SeedEnsemble(pipeline, n_members=2, random_state=0).fit(X, y, groups=groups)
    first, second = (m.estimator_.features(X[:, :, :50]) for m in ensemble.members_)
    assert [m.estimator.random_state for m in ensemble.members_] == [0, 1]
    assert [m.random_state for m in ensemble.members_] == [0, 1]
    assert not np.array_equal(first, second)  # other kernels' biases


def test_seed_ensemble_of_one_is_the_classifier_with_that_seed():
    X, y, groups = make_contacts(n_recordings=6, per_recording=2)
    single = fixed_pipeline(random_state=3).fit(X, y, groups=groups)
    ensemble = SeedEnsemble(fixed_pipeline(), n_members=1, random_state=3)
    np.testing.assert_allclose(ensemble.fit(X, y, groups=groups).predict_proba(X),
                               single.predict_proba(X), rtol=1e-6)


def test_seed_ensemble_decides_when_its_contact_classifier_does():
    X, y, groups = make_contacts(n_recordings=6, per_recording=2)
    expected = fixed_pipeline().decision_latency_ms()
    ensemble = SeedEnsemble(fixed_pipeline(), n_members=2, random_state=0)
    assert ensemble.decision_latency_ms() == expected                 # before fit
    assert ensemble.fit(X, y, groups=groups).decision_latency_ms(2.5) == expected + 2.5
    with pytest.raises(AttributeError, match="RecordingClassifier has no decision_latency"):
        SeedEnsemble(RecordingClassifier()).decision_latency_ms()


def test_seed_ensemble_needs_a_seedable_classifier():
    X, y, _ = make_contacts(n_recordings=3, per_recording=1)
    with pytest.raises(ValueError, match="NoSeedClassifier has no random_state parameter"):
        SeedEnsemble(NoSeedClassifier(), n_members=2).fit(X, y)
    nested = make_pipeline(ChannelScaler(), RecordingClassifier())  # the seed is nested
    fitted = SeedEnsemble(nested, n_members=2, random_state=5).fit(X, y)
    assert [m[-1].random_state for m in fitted.members_] == [5, 6]
    unseeded = SeedEnsemble(RecordingClassifier(), n_members=2).fit(X, y)
    assert [m.random_state for m in unseeded.members_] == [None, None]


def test_fit_with_groups_routes_recordings_to_a_pipelines_last_step():
    from sklearn.base import BaseEstimator, ClassifierMixin
    from sklearn.pipeline import make_pipeline

    from skcontact.training import ChannelScaler
    from skcontact.utils import fit_with_groups

    class Seen(ClassifierMixin, BaseEstimator):
        def fit(self, X, y, groups=None):
            self.groups_ = groups
            return self

    X = np.random.default_rng(0).normal(size=(6, 2, 5))
    y, groups = np.array([0, 1] * 3), np.array([0, 0, 1, 1, 2, 2])
    pipe = fit_with_groups(make_pipeline(ChannelScaler(), Seen()), X, y, groups)
    np.testing.assert_array_equal(pipe[-1].groups_, groups)
    assert fit_with_groups(make_pipeline(ChannelScaler(), Seen()), X, y)[-1].groups_ is None
