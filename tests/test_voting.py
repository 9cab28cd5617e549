"""MajorityVote: hard = mode, soft = mean, the tie rule, and clear errors."""

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from sklearn.base import clone

from skcontact import MajorityVote


def test_hard_vote_counts_window_winners():
    proba = np.array([[[0.6, 0.3, 0.1], [0.1, 0.8, 0.1], [0.5, 0.4, 0.1], [0.2, 0.2, 0.6]]])
    vote = MajorityVote(kind="hard", n_predictions=4)
    assert np.allclose(vote.aggregate(proba), [[0.5, 0.25, 0.25]])
    assert vote.decide(proba).tolist() == [0]


def test_soft_vote_can_disagree_with_hard_vote():
    # two windows weakly for class 0, one window strongly for class 1
    proba = np.array([[[0.51, 0.49], [0.51, 0.49], [0.0, 1.0]]])
    assert MajorityVote(kind="hard").decide(proba).tolist() == [0]
    assert MajorityVote(kind="soft").decide(proba).tolist() == [1]
    assert np.allclose(MajorityVote(kind="soft").aggregate(proba), [[1.02 / 3, 1.98 / 3]])


def test_ties_go_to_the_lowest_class_index():
    hard_tie = np.array([[[0.1, 0.0, 0.9], [0.1, 0.9, 0.0]]])  # one vote each for 2 and 1
    assert MajorityVote(kind="hard").decide(hard_tie).tolist() == [1]
    soft_tie = np.array([[[0.0, 0.5, 0.5], [0.0, 0.5, 0.5]]])
    assert MajorityVote(kind="soft").decide(soft_tie).tolist() == [1]
    own_tie = np.array([[[0.5, 0.5]]])  # a window's own tie: its vote goes to class 0
    assert MajorityVote(kind="hard").aggregate(own_tie).tolist() == [[1.0, 0.0]]


def test_params_and_clone():
    vote = MajorityVote(kind="soft", n_predictions=8, stride=3)
    params = clone(vote).get_params()
    assert {k: params[k] for k in ("kind", "n_predictions", "stride")} == {
        "kind": "soft", "n_predictions": 8, "stride": 3}
    assert vote.fit() is vote


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"kind": "mean"}, "kind must be one of"),
        ({"n_predictions": 0}, "n_predictions must be >= 1"),
        ({"stride": 1.5}, "stride must be an integer"),
    ],
)
def test_bad_parameters(params, message):
    with pytest.raises(ValueError, match=message):
        MajorityVote(**params).aggregate(np.ones((1, 2, 2)) / 2)


@pytest.mark.parametrize("shape", [(3, 2), (1, 0, 3), (2, 2, 2, 2)])
def test_bad_proba_shape(shape):
    with pytest.raises(ValueError, match="proba must have shape"):
        MajorityVote().aggregate(np.ones(shape))


def test_nan_proba_is_rejected():
    with pytest.raises(ValueError, match="NaN"):
        MajorityVote().aggregate(np.full((1, 2, 2), np.nan))


proba_arrays = st.integers(1, 4).flatmap(
    lambda n_classes: arrays(
        np.float64,
        st.tuples(st.integers(1, 3), st.integers(1, 12), st.just(n_classes)),
        elements=st.floats(0, 1, allow_nan=False),
    )
)


@settings(max_examples=200, deadline=None)
@given(proba=proba_arrays, data=st.data())
def test_property_soft_vote_is_permutation_invariant(proba, data):
    order = data.draw(st.permutations(range(proba.shape[1])))
    vote = MajorityVote(kind="soft")
    assert np.allclose(vote.aggregate(proba), vote.aggregate(proba[:, list(order)]))
    assert np.allclose(vote.aggregate(proba), proba.mean(axis=1))


@settings(max_examples=200, deadline=None)
@given(proba=proba_arrays)
def test_property_hard_vote_is_the_mode_with_lowest_index_ties(proba):
    decisions = MajorityVote(kind="hard").decide(proba)
    fractions = MajorityVote(kind="hard").aggregate(proba)
    assert np.allclose(fractions.sum(axis=1), 1.0)
    for contact, decision in zip(proba, decisions, strict=True):
        counts = Counter(int(np.argmax(window)) for window in contact)
        best = max(counts.values())
        assert decision == min(k for k, c in counts.items() if c == best)
