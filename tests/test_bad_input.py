"""The bad-input matrix: every public estimator x every kind of bad input.

Each cell either raises a *specific* exception whose message names the argument and says
what was expected, or — for inputs that are merely unusual (float64, float16, integers,
non-contiguous, Fortran-ordered, negatively strided, read-only arrays, lists) — is
accepted and gives exactly the predictions of the same values as a C-contiguous float32
array. ``CASES`` is the matrix; ``test_matrix_size`` reports its size.

Expected exceptions are the documented ones: ``ValueError`` for bad values and shapes,
``TypeError`` for wrong types (strings, objects that are not numbers, None, sparse
matrices), scikit-learn's ``NotFittedError`` before fit.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass, field

import numpy as np
import pytest
import scipy.sparse
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from skcontact import (
    ContactClassifier,
    ContactWindows,
    ConvTranClassifier,
    GRUClassifier,
    LSTMClassifier,
    MajorityVote,
)

N, C, T = 12, 3, 16  # samples (contacts), channels, time points of the test data
ONSET = 8
HAS_SKTIME = importlib.util.find_spec("sktime") is not None


def data(n=N, channels=C, timepoints=T, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, channels, timepoints)).astype(np.float32)
    y = np.tile(np.array(["aluminium", "human", "pvc"]), n // 3 + 1)[:n]
    X[y == "human", 0] += 2.0
    return X, y


def small_windows():
    # windows of 4 samples ending at the onset and 2 samples later (1 kHz clock)
    return ContactWindows(length=4, offset_ms=0, step=2, horizon_ms=2, sampling_rate=1000,
                          onset_index=ONSET)


SMALL_NET = {"max_epochs": 1, "verbose": 0, "random_state": 0, "train_split": None}


@dataclass
class Subject:
    """An estimator of the matrix and how to call it."""

    name: str
    make: callable
    kind: str  # "classifier", "transformer" or "vote"
    length_matters: bool = True  # series of another length than at fit are refused
    windows: bool = False  # works on contact segments (too-short segments are refused)
    needs: str | None = None
    fitted: dict = field(default_factory=dict)


def _sktime_classifier():
    from sktime.classification.distance_based import KNeighborsTimeSeriesClassifier

    from skcontact.interop import SktimeClassifier

    return SktimeClassifier(KNeighborsTimeSeriesClassifier(distance="euclidean"), random_state=0)


def _minirocket():
    from skcontact.classifiers.convolution_based import MiniRocketClassifier

    return MiniRocketClassifier(n_kernels=84, random_state=0)


SUBJECTS = {
    s.name: s
    for s in [
        Subject("ContactWindows", lambda: small_windows(), "transformer", length_matters=False,
                windows=True),
        Subject("MajorityVote", lambda: MajorityVote(n_predictions=3), "vote"),
        Subject("GRUClassifier", lambda: GRUClassifier(
            module__hidden_size=4, module__num_layers=1, **SMALL_NET), "classifier"),
        Subject("LSTMClassifier", lambda: LSTMClassifier(
            module__hidden_size=4, module__num_layers=1, **SMALL_NET), "classifier"),
        Subject("ConvTranClassifier", lambda: ConvTranClassifier(
            module__emb_size=4, module__dim_ff=8, **SMALL_NET), "classifier"),
        Subject("ContactClassifier", lambda: ContactClassifier(
            windows=small_windows(),
            estimator=GRUClassifier(module__hidden_size=4, module__num_layers=1, max_epochs=1,
                                    verbose=0),
            vote=MajorityVote(kind="soft", n_predictions=2, stride=2),
            validation_fraction=None, random_state=0,
        ), "classifier", length_matters=False, windows=True),
        Subject("SktimeClassifier", _sktime_classifier, "classifier", needs="sktime"),
        Subject("MiniRocketClassifier", _minirocket, "classifier", needs="sktime"),
    ]
}

_FITTED = {}


def fitted(subject: Subject):
    """The subject fitted once on the base data (cached for the module)."""
    if subject.needs == "sktime" and not HAS_SKTIME:
        pytest.skip("needs the sktime extra")
    if subject.name not in _FITTED:
        X, y = data()
        estimator = subject.make()
        if subject.kind == "vote":
            estimator.fit()
        else:
            estimator.fit(X, y)
        _FITTED[subject.name] = estimator
    return _FITTED[subject.name]


def call(subject: Subject, estimator, X):
    """The subject's prediction-time method on ``X``."""
    if subject.kind == "transformer":
        return estimator.transform(X)
    if subject.kind == "vote":
        return estimator.aggregate(X)
    return estimator.predict_proba(X) if hasattr(estimator, "predict_proba") else (
        estimator.predict(X))


def base_input(subject: Subject):
    """Valid prediction-time input: segments/series, or window probabilities for a vote."""
    if subject.kind == "vote":
        rng = np.random.default_rng(1)
        return rng.dirichlet(np.ones(3), size=(4, 3)).astype(np.float32)
    return data(n=6, seed=1)[0]


# -- the cases ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Case:
    """A bad (or unusual) input: how to make it, and what must happen."""

    name: str
    make: callable  # base input -> bad input
    error: type[BaseException] | None  # None: accepted and correct
    match: str = ""
    stage: str = "predict"  # "predict" (fitted estimator) or "fit" (fresh estimator)
    applies: callable = lambda subject: True


def with_value(value, at=(0, 0, 0)):
    def make(X):
        X = np.array(X, dtype=np.float64)
        X[at] = value
        return X
    return make


def ragged(X):
    return [list(x) for x in X[:-1]] + [list(X[-1][:, :-1])]


def _object_with_dict(X):
    X = np.asarray(X).astype(object)
    X[0, 0, 0] = {"not": "a number"}
    return X


def _non_contiguous(X):
    wide = np.repeat(np.asarray(X), 2, axis=-1)
    return wide[..., ::2]


def _read_only(X):
    X = np.array(X)
    X.flags.writeable = False
    return X


def _not_vote(s):
    return s.kind != "vote"


def _classifier(s):
    return s.kind == "classifier"


def _series(s):
    return s.kind != "vote" and s.length_matters


def _segments(s):
    return s.windows


PREDICT_CASES = [
    # values
    Case("nan", with_value(np.nan), ValueError, r"Input (X|proba) contains NaN"),
    Case("inf", with_value(np.inf), ValueError, r"Input (X|proba) contains infinity"),
    Case("-inf", with_value(-np.inf), ValueError, r"Input (X|proba) contains infinity"),
    # dimensions
    Case("1-D", lambda X: np.asarray(X)[0, 0], ValueError,
         r"(X must be a 3-D array .* got 1 dimension)|(proba must have shape)"),
    Case("4-D", lambda X: np.asarray(X)[np.newaxis], ValueError,
         r"(X must be a 3-D array .* got 4 dimension)|(proba must have shape)"),
    Case("scalar", lambda X: 3.0, TypeError, r"X must be an array .* got the scalar 3.0",
         applies=_not_vote),
    Case("2-D proba", lambda X: np.asarray(X)[:, 0], ValueError, r"proba must have shape",
         applies=lambda s: s.kind == "vote"),
    # emptiness
    Case("no samples", lambda X: np.asarray(X)[:0], ValueError,
         r"(X|proba) is empty: found array with 0 sample"),
    Case("no channels", lambda X: np.asarray(X)[:, :0], ValueError,
         r"(X has no channels)|(proba must have shape)"),
    Case("no time points", lambda X: np.asarray(X)[:, :, :0], ValueError,
         r"(X has no time points)|(proba must have shape)"),
    # shape against fit
    Case("fewer channels", lambda X: np.asarray(X)[:, :-1], ValueError,
         r"X has 2 features, but \w+ is expecting 3 features", applies=_not_vote),
    Case("more channels", lambda X: np.concatenate([X, X[:, :1]], axis=1), ValueError,
         r"X has 4 features, but \w+ is expecting 3 features", applies=_not_vote),
    Case("shorter series", lambda X: np.asarray(X)[:, :, :-2], ValueError,
         r"X has series of shape \(n_channels, n_timepoints\) = \(3, 14\), but \w+ was "
         r"fitted on \(3, 16\)", applies=_series),
    Case("longer series", lambda X: np.concatenate([X, X[:, :, :2]], axis=2), ValueError,
         r"= \(3, 18\), but \w+ was fitted on \(3, 16\)", applies=_series),
    Case("segments too short after the onset", lambda X: np.asarray(X)[:, :, :ONSET + 1],
         ValueError, r"segments are too short after the onset: the windows need 2 samples "
         r".* n_timepoints=9 hold 1", applies=_segments),
    # types
    Case("strings", lambda X: np.asarray(X).astype(str), TypeError,
         r"(X|proba) must hold numbers, got an array of dtype '<U"),
    Case("bytes", lambda X: np.asarray(X).astype("S8"), TypeError,
         r"(X|proba) must hold numbers, got an array of dtype '\|S8'"),
    Case("object holding a dict", _object_with_dict, TypeError,
         r"(X|proba) must hold numbers: float\(\) argument must be a string or a real number"),
    Case("complex", lambda X: np.asarray(X).astype(complex), ValueError,
         r"Complex data not supported"),
    Case("None", lambda X: None, TypeError, r"X must be an array .* got None",
         applies=_not_vote),
    Case("sparse matrix", lambda X: scipy.sparse.csr_matrix(np.asarray(X)[:, 0]), TypeError,
         r"Sparse data was passed for X", applies=_not_vote),
    Case("ragged lists", ragged, ValueError,
         r"(X cannot be read as an array of equal-length series)|(inhomogeneous)"),
    # unusual but valid: accepted, same result as C-contiguous float32
    Case("float64", lambda X: np.asarray(X, dtype=np.float64), None),
    Case("float16", lambda X: np.asarray(X, dtype=np.float16), None),
    Case("int64", lambda X: (np.asarray(X) * 10).astype(np.int64), None),
    Case("bool", lambda X: np.asarray(X) > 0, None),
    Case("object of numbers", lambda X: np.asarray(X).astype(object), None),
    Case("nested lists", lambda X: np.asarray(X).tolist(), None),
    Case("non-contiguous view", _non_contiguous, None),
    Case("Fortran order", lambda X: np.asfortranarray(X), None),
    Case("negative strides", lambda X: np.asarray(X)[::-1, ::-1], None),
    Case("read-only", _read_only, None),
    Case("longer segments", lambda X: np.concatenate([X, X[:, :, :5]], axis=2), None,
         applies=lambda s: s.windows),
]

FIT_CASES = [
    Case("single class", lambda y: np.full(len(y), y[0]), ValueError,
         r"y holds only 1 class \['aluminium'\]: classification needs at least 2 classes",
         stage="fit", applies=_classifier),
    Case("y shorter than X", lambda y: y[:-1], ValueError,
         r"X holds 12 (samples|contacts) but y holds 11 labels", stage="fit",
         applies=_classifier),
    Case("y 2-D", lambda y: np.c_[y, y], ValueError, r"y should be a 1d array", stage="fit",
         applies=_classifier),
    Case("y continuous", lambda y: np.linspace(0, 1, len(y)), ValueError,
         r"Unknown label type: continuous", stage="fit", applies=_classifier),
    Case("y with NaN", lambda y: np.where(y == "pvc", np.nan, 1.0), ValueError,
         r"Input y contains NaN", stage="fit", applies=_classifier),
]

SCORE_CASES = [
    Case("y longer than X", lambda y: np.concatenate([y, y[:1]]), ValueError,
         r"X holds 12 (samples|contacts) but y holds 13 labels", stage="score",
         applies=_classifier),
]

CASES = [
    (subject, case)
    for subject in SUBJECTS.values()
    for case in PREDICT_CASES + FIT_CASES + SCORE_CASES
    if case.applies(subject)
]


def test_matrix_size():
    """The matrix holds this many (estimator, input) cells (the reliability report counts)."""
    by_subject = {name: sum(s.name == name for s, _ in CASES) for name in SUBJECTS}
    assert len(CASES) == sum(by_subject.values()) >= 200
    assert min(by_subject.values()) >= 20


@pytest.mark.filterwarnings("ignore:invalid value encountered in cast:RuntimeWarning")
@pytest.mark.parametrize(
    ("subject", "case"), CASES, ids=[f"{s.name}-{c.name}" for s, c in CASES]
)
def test_bad_input(subject, case):
    estimator = fitted(subject)
    if case.stage == "fit":
        X, y = data()
        with pytest.raises(case.error, match=case.match):
            clone(estimator).fit(X, case.make(y))
        return
    if case.stage == "score":
        X, y = data()
        with pytest.raises(case.error, match=case.match):
            estimator.score(X, case.make(y))
        return
    good = base_input(subject)
    bad = case.make(good)
    if case.error is not None:
        with pytest.raises(case.error, match=case.match):
            call(subject, estimator, bad)
        return
    # accepted, and the result is that of the same values as C-contiguous float32
    expected_input = np.ascontiguousarray(np.asarray(bad, dtype=np.float64), dtype=np.float32)
    result = call(subject, estimator, bad)
    expected = call(subject, estimator, expected_input)
    if subject.kind == "transformer":  # windows keep the input's dtype: compare values
        np.testing.assert_array_equal(np.asarray(result, dtype=np.float32), expected)
    else:  # probabilities (labels for a classifier without predict_proba): identical
        np.testing.assert_array_equal(result, expected)


# -- before fit, vote and window parameters against the data -------------------------------
@pytest.mark.parametrize("name", [n for n, s in SUBJECTS.items() if s.kind == "classifier"])
def test_predict_before_fit_raises_not_fitted(name):
    subject = SUBJECTS[name]
    if subject.needs == "sktime" and not HAS_SKTIME:
        pytest.skip("needs the sktime extra")
    with pytest.raises(NotFittedError):
        subject.make().predict(data()[0])


def test_more_votes_than_the_segments_hold_fails_before_training():
    X, y = data()
    clf = SUBJECTS["ContactClassifier"].make().set_params(vote__n_predictions=1000)
    with pytest.raises(ValueError, match=r"too short after the onset: the windows need 1998 "
                       r"samples .*\(vote.n_predictions=1000, vote.stride=2\)"):
        clf.fit(X, y)
    assert not hasattr(clf, "estimator_")


def test_more_votes_than_fitted_segments_hold_at_predict():
    clf = fitted(SUBJECTS["ContactClassifier"])
    X = data(timepoints=ONSET + 1)[0]  # holds the first window only
    with pytest.raises(ValueError, match=r"too short after the onset.*vote.n_predictions=2"):
        clf.predict(X)


def test_min_predictions_beyond_n_predictions():
    vote = MajorityVote(n_predictions=3, min_predictions=4, confidence=0.9)
    with pytest.raises(ValueError, match="min_predictions=4 must be <= n_predictions=3"):
        vote.decide_sequential(np.full((1, 3, 2), 0.5))


@pytest.mark.parametrize(
    ("groups", "match"),
    [
        (np.arange(11), "groups holds 11 entries but X holds 12 contacts"),
        (np.arange(13), "groups holds 13 entries but X holds 12 contacts"),
        (np.zeros(12), "groups holds a single recording"),
    ],
)
def test_inconsistent_groups(groups, match):
    X, y = data()
    clf = SUBJECTS["ContactClassifier"].make().set_params(validation_fraction=0.25)
    with pytest.raises(ValueError, match=match):
        clf.fit(X, y, groups=groups)


def test_inconsistent_groups_in_tuning_cross_validation():
    pytest.importorskip("optuna")
    from skcontact.tuning import cv_splits

    X, y = data()
    with pytest.raises(ValueError, match="groups holds 11 entries but X holds 12 contacts"):
        cv_splits(X, y, np.arange(11), cv=2)
    with pytest.raises(ValueError, match="groups .* is required for the grouped"):
        cv_splits(X, y, None, cv=2)


CLASSIFIERS = [name for name, subject in SUBJECTS.items() if subject.kind == "classifier"]


@pytest.mark.parametrize("name", CLASSIFIERS)
def test_score_counts_labels_unseen_at_fit_as_wrong(name):
    """As scikit-learn's score: a number (unseen labels are errors) and a warning naming them."""
    estimator = fitted(SUBJECTS[name])
    X, y = data()
    y_unseen = np.where(y == "pvc", "steel", y)
    expected = np.mean(estimator.predict(X) == y_unseen)
    with pytest.warns(UserWarning, match=(
        r"y contains labels \['steel'\] that were not seen at fit \(\w+\.classes_ = "
        r"\['aluminium', 'human', 'pvc'\]\): their 4 (samples|contacts) count as wrong"
    )):
        score = estimator.score(X, y_unseen)
    assert score == pytest.approx(expected) and score <= 8 / 12


def test_cross_validation_scores_a_fold_whose_test_labels_training_never_saw():
    """A class only in the test fold gives a score, not NaN (the search keeps working)."""
    from sklearn.model_selection import PredefinedSplit, cross_validate

    estimator = clone(fitted(SUBJECTS["ContactClassifier"]))
    X, y = data(n=18)
    fold = np.where(y == "pvc", 0, -1)  # pvc contacts: test only
    fold[:2] = 0
    with pytest.warns(UserWarning, match="not seen at fit"):
        result = cross_validate(estimator, X, y, cv=PredefinedSplit(fold), error_score="raise")
    assert np.isfinite(result["test_score"]).all()


def test_window_parameters_that_do_not_fit_the_segments():
    X = data()[0]
    with pytest.raises(ValueError, match=r"too short before the onset.*onset_index=2"):
        small_windows().set_params(onset_index=2).fit(X)
    with pytest.raises(ValueError, match=r"offset_ms=0.5 ms is not on the sample grid"):
        small_windows().set_params(offset_ms=0.5).fit(X)


# -- any array: a result or a documented exception, never anything else -------------------
_dtypes = st.sampled_from([np.float16, np.float32, np.float64, np.int8, np.int64, np.uint8,
                           np.bool_, np.complex64, "U3", "S2", object])
_any_array = _dtypes.flatmap(lambda dtype: hnp.arrays(
    dtype, hnp.array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=5),
    elements=None if dtype not in (np.float32, np.float64) else st.floats(
        allow_nan=True, allow_infinity=True, width=32)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(X=_any_array, name=st.sampled_from(["ContactWindows", "GRUClassifier",
                                           "ContactClassifier", "MajorityVote"]))
def test_property_any_array_gives_a_result_or_a_documented_exception(X, name):
    subject = SUBJECTS[name]
    estimator = fitted(subject)
    try:
        call(subject, estimator, X)
    except (ValueError, TypeError) as error:
        assert str(error)  # every message says something
