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
        ({"kind": "mean"}, "The 'kind' parameter of MajorityVote must be a str among"),
        ({"n_predictions": 0}, r"The 'n_predictions' parameter of MajorityVote must be an int "
                               r"in the range \[1, inf\)"),
        ({"stride": 1.5}, "The 'stride' parameter of MajorityVote must be an int"),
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


# -- early decisions ----------------------------------------------------------------------
def full_vote_winner(votes, n_classes):
    """Hard-vote winner of a list of window votes (ties: lowest index)."""
    counts = np.bincount(votes, minlength=n_classes)
    return int(np.argmax(counts))


def brute_force_settled_at(votes, n_classes):
    """First n after which every completion of the votes gives the same hard-vote winner."""
    from itertools import product

    total = len(votes)
    for n in range(1, total + 1):
        winners = {
            full_vote_winner(list(votes[:n]) + list(rest), n_classes)
            for rest in product(range(n_classes), repeat=total - n)
        }
        if len(winners) == 1:
            return n
    raise AssertionError("unreachable")


@settings(max_examples=150, deadline=None)
@given(
    n_classes=st.integers(2, 3),
    votes=st.lists(st.integers(0, 2), min_size=1, max_size=6),
)
def test_property_exact_early_stop_is_exact_and_as_early_as_possible(n_classes, votes):
    votes = np.minimum(votes, n_classes - 1)
    proba = np.eye(n_classes)[votes][np.newaxis] * 0.8 + 0.2 / n_classes
    vote = MajorityVote(n_predictions=len(votes), early_stop=True)
    decision, n_used = vote.decide_sequential(proba)
    assert decision[0] == MajorityVote(kind="hard").decide(proba)[0]
    assert n_used[0] == brute_force_settled_at(votes, n_classes)


@settings(max_examples=200, deadline=None)
@given(proba=proba_arrays, kind=st.sampled_from(["hard", "soft"]))
def test_property_exact_early_stop_gives_the_full_votes_decisions(proba, kind):
    full = MajorityVote(kind=kind).decide(proba)
    decisions, n_used = MajorityVote(kind=kind, early_stop=True).decide_sequential(proba)
    assert decisions.tolist() == full.tolist()
    assert np.all((n_used >= 1) & (n_used <= proba.shape[1]))


def test_soft_early_stop_needs_a_lead_larger_than_the_remaining_windows():
    proba = np.array([[[0.95, 0.05]] * 10])
    _, n_used = MajorityVote(kind="soft", n_predictions=10, early_stop=True).decide_sequential(
        proba)
    # lead after n windows is 0.9 n, remaining 10 - n: 0.9 n > 10 - n first at n = 6
    assert n_used.tolist() == [6]


def test_confidence_exit_decides_on_the_running_posterior():
    proba = np.array([
        [[0.5, 0.5], [0.9, 0.1], [0.9, 0.1], [0.0, 1.0]],   # posterior of 0: .5 .7 .77 -> n=3
        [[0.2, 0.8], [0.2, 0.8], [0.2, 0.8], [0.2, 0.8]],   # 0.8 for class 1 at once
        [[0.6, 0.4], [0.4, 0.6], [0.6, 0.4], [0.4, 0.6]],   # never confident: full vote
    ])
    vote = MajorityVote(n_predictions=4, confidence=0.75)
    decisions, n_used = vote.decide_sequential(proba)
    assert decisions.tolist() == [0, 1, 0] and n_used.tolist() == [3, 1, 4]
    vote.set_params(min_predictions=2)
    assert vote.decide_sequential(proba)[1].tolist() == [3, 2, 4]


def sequential(vote, proba, classes=None):
    decisions, n_used = vote.decide_sequential(proba, classes=classes)
    return decisions.tolist(), n_used.tolist()


def test_priority_class_comes_first_and_takes_labels():
    proba = np.array([[[0.5, 0.45, 0.05], [0.6, 0.35, 0.05], [0.9, 0.05, 0.05]]])
    classes = np.array(["aluminium", "human", "pvc"])
    vote = MajorityVote(n_predictions=3, confidence=0.5, priority_class="human",
                        priority_threshold=0.4)
    assert sequential(vote, proba, classes) == ([1], [1])
    # without the priority rule the confident aluminium wins at once
    vote.set_params(priority_class=None)
    assert sequential(vote, proba, classes) == ([0], [1])
    # an index works when no labels are given
    vote.set_params(priority_class=1, confidence=None)
    assert sequential(vote, proba) == ([1], [1])


def test_default_rules_are_the_full_vote():
    rng = np.random.default_rng(0)
    proba = rng.dirichlet(np.ones(3), size=(50, 15))
    for kind in ("hard", "soft"):
        decisions, n_used = MajorityVote(kind=kind).decide_sequential(proba)
        assert decisions.tolist() == MajorityVote(kind=kind).decide(proba).tolist()
        assert set(n_used.tolist()) == {15}


def test_rules_that_all_fire_late_agree_with_the_full_vote_at_the_end():
    # the full vote at N_p goes through the same aggregate() as decide()
    rng = np.random.default_rng(1)
    proba = rng.dirichlet(np.ones(3), size=(200, 15))
    for kind in ("hard", "soft"):
        vote = MajorityVote(kind=kind, confidence=1.0)
        decisions, n_used = vote.decide_sequential(proba)
        assert np.all(n_used == 15)
        assert decisions.tolist() == MajorityVote(kind=kind).decide(proba).tolist()


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"early_stop": "yes"}, "The 'early_stop' parameter of MajorityVote must be an "
                                "instance of 'bool'"),
        ({"confidence": 0}, r"The 'confidence' parameter of MajorityVote must be a float in "
                            r"the range \(0.0, 1.0\] or None"),
        ({"confidence": 1.5}, r"'confidence' parameter .* \(0.0, 1.0\] or None. Got 1.5"),
        ({"priority_class": "human", "priority_threshold": 0}, "The 'priority_threshold' "
                                                               "parameter of MajorityVote"),
        ({"min_predictions": 0}, "The 'min_predictions' parameter of MajorityVote must be"),
        ({"min_predictions": 16}, "min_predictions=16 must be <= n_predictions=15"),
        ({"priority_class": "cat"}, "priority_class='cat' is not one of the classes"),
    ],
)
def test_bad_rule_parameters(params, message):
    vote = MajorityVote(**params)
    with pytest.raises(ValueError, match=message):
        vote.decide_sequential(np.ones((1, 15, 3)) / 3, classes=["aluminium", "human", "pvc"])


def test_priority_index_without_labels_must_be_in_range():
    with pytest.raises(ValueError, match=r"class index in \[0, 3\)"):
        MajorityVote(priority_class=3).decide_sequential(np.ones((1, 15, 3)) / 3)
