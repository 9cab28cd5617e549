"""Confidence intervals and paired tests resampling whole recordings
(skcontact.evaluation.statistics)."""

from __future__ import annotations

import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skcontact.evaluation.statistics import (
    bootstrap_accuracy,
    bootstrap_recall,
    mcnemar,
    paired_bootstrap,
)


def recordings(n_groups, per_group=3, accuracy=0.75, seed=0):
    """Labels of ``n_groups`` recordings; the share ``accuracy`` of them right throughout."""
    rng = np.random.default_rng(seed)
    groups = np.repeat(np.arange(n_groups), per_group)
    y_true = np.repeat(rng.integers(0, 3, n_groups), per_group)
    wrong = np.repeat(rng.random(n_groups) >= accuracy, per_group)
    y_pred = np.where(wrong, (y_true + 1) % 3, y_true)
    return y_true, y_pred, groups


def width(result):
    return result.ci_high - result.ci_low


def test_interval_contains_the_estimate_and_has_the_counts():
    y_true, y_pred, groups = recordings(40)
    result = bootstrap_accuracy(y_true, y_pred, groups, random_state=0)
    assert result.estimate == pytest.approx(np.mean(y_true == y_pred))
    assert result.ci_low < result.estimate < result.ci_high
    assert (result.n_contacts, result.n_groups, result.n_resamples) == (120, 40, 2000)
    assert result.confidence == 0.95 and result.metric == "accuracy"
    assert str(result).startswith(f"accuracy {result.estimate:.3f} [")


def test_width_shrinks_with_more_recordings():
    widths = [
        width(bootstrap_accuracy(*recordings(n, seed=1), random_state=0)) for n in (40, 160, 640)
    ]
    assert widths[0] > widths[1] > widths[2]
    # the standard error falls as 1 / sqrt(n): four times the recordings, half the width
    assert widths[0] / widths[2] == pytest.approx(4, rel=0.35)


def test_higher_confidence_gives_a_wider_interval():
    data = recordings(60)
    narrow = bootstrap_accuracy(*data, confidence=0.5, random_state=0)
    wide = bootstrap_accuracy(*data, confidence=0.99, random_state=0)
    assert wide.ci_low <= narrow.ci_low and narrow.ci_high <= wide.ci_high
    assert width(wide) > width(narrow)


def test_a_perfect_classifier_gives_one_one():
    y_true, _, groups = recordings(30)
    result = bootstrap_accuracy(y_true, y_true, groups, random_state=0)
    assert (result.estimate, result.ci_low, result.ci_high) == (1.0, 1.0, 1.0)


def test_recordings_are_resampled_not_contacts():
    """All contacts of a recording share the outcome: resampling recordings sees 40 draws,
    treating the 120 contacts as independent (one group each) sees 120 and is too narrow."""
    y_true, y_pred, groups = recordings(40, per_group=3)
    by_recording = bootstrap_accuracy(y_true, y_pred, groups, random_state=0)
    by_contact = bootstrap_accuracy(y_true, y_pred, np.arange(y_true.size), random_state=0)
    assert by_recording.estimate == by_contact.estimate
    assert width(by_recording) > 1.4 * width(by_contact)  # about sqrt(3) wider


def test_group_ids_need_not_be_consecutive():
    y_true, y_pred, groups = recordings(20)
    shifted = bootstrap_accuracy(y_true, y_pred, groups * 7 + 100, random_state=3)
    assert shifted == bootstrap_accuracy(y_true, y_pred, groups, random_state=3)
    named = bootstrap_accuracy(
        y_true, y_pred, np.char.add("run-", groups.astype(str)), random_state=3
    )
    assert named.n_groups == 20


def test_same_seed_same_interval():
    data = recordings(50)
    first = bootstrap_accuracy(*data, random_state=42)
    assert bootstrap_accuracy(*data, random_state=42) == first
    other = bootstrap_accuracy(*data, random_state=43)
    assert (other.ci_low, other.ci_high) != (first.ci_low, first.ci_high)
    generator = bootstrap_accuracy(*data, random_state=np.random.default_rng(42))
    assert generator == first
    paired = [
        paired_bootstrap(data[0], data[1], data[0], data[2], random_state=5) for _ in range(2)
    ]
    assert paired[0] == paired[1]


def test_recall_of_one_class():
    y_true = np.array(["pvc"] * 6 + ["human"] * 6)
    y_pred = np.array(["pvc"] * 3 + ["human"] * 3 + ["human"] * 6)
    groups = np.repeat(np.arange(4), 3)
    result = bootstrap_recall(y_true, y_pred, groups, label="pvc", random_state=0)
    assert result.metric == "recall[pvc]" and result.estimate == 0.5
    assert (result.n_contacts, result.n_groups) == (6, 2)  # the pvc recordings only
    assert (result.ci_low, result.ci_high) == (0.0, 1.0)
    human = bootstrap_recall(y_true, y_pred, groups, label="human", random_state=0)
    assert (human.estimate, human.ci_low, human.ci_high) == (1.0, 1.0, 1.0)


def test_paired_bootstrap_of_identical_predictions():
    y_true, y_pred, groups = recordings(30)
    result = paired_bootstrap(y_true, y_pred, y_pred, groups, random_state=0)
    assert result.difference == 0 and result.ci_low == 0 and result.ci_high == 0
    assert result.p_value == 1.0 and result.share_b_at_least_a == 1.0


def test_paired_bootstrap_finds_a_real_difference():
    y_true, y_a, groups = recordings(150, accuracy=0.9, seed=2)
    wrong_b = np.repeat(np.random.default_rng(3).random(150) >= 0.6, 3)
    y_b = np.where(wrong_b, (y_true + 1) % 3, y_true)  # about 60 % right
    result = paired_bootstrap(y_true, y_a, y_b, groups, random_state=0)
    assert result.difference == pytest.approx(result.accuracy_a - result.accuracy_b)
    assert result.ci_low < result.difference < result.ci_high
    assert result.ci_low > 0 and result.p_value < 0.01 and result.share_b_at_least_a < 0.005
    # the p-value never reaches 0 with finite resamples
    assert result.p_value >= 2 / (1 + result.n_resamples)


def test_paired_bootstrap_resamples_both_jointly():
    """b is a with one more recording wrong: each resample's difference is >= 0."""
    y_true, y_a, groups = recordings(40, accuracy=1.0)
    y_b = np.where(groups == 0, (y_true + 1) % 3, y_a)
    result = paired_bootstrap(y_true, y_a, y_b, groups, random_state=0)
    assert result.ci_low >= 0 and result.difference == pytest.approx(3 / 120)


def test_mcnemar_of_identical_predictions():
    y_true, y_pred, _ = recordings(20)
    result = mcnemar(y_true, y_pred, y_pred)
    assert (result.a_only, result.b_only, result.p_value) == (0, 0, 1.0)


def test_mcnemar_by_hand():
    # a right and b wrong on 7 contacts, the reverse on 1, both right on 5, both wrong on 2
    y_true = np.zeros(15, dtype=int)
    y_a = np.array([0] * 7 + [1] + [0] * 5 + [1] * 2)
    y_b = np.array([1] * 7 + [0] + [0] * 5 + [1] * 2)
    result = mcnemar(y_true, y_a, y_b)
    assert (result.a_only, result.b_only, result.n_contacts) == (7, 1, 15)
    # P(X <= 1) for X ~ Binomial(8, 1/2) = (1 + 8) / 256; two-sided: 18 / 256
    assert result.p_value == pytest.approx(18 / 256)
    swapped = mcnemar(y_true, y_b, y_a)
    assert (swapped.a_only, swapped.b_only, swapped.p_value) == (1, 7, result.p_value)


def test_two_thousand_resamples_of_nine_hundred_contacts_are_fast():
    y_true, y_pred, groups = recordings(300, seed=4)
    start = time.perf_counter()
    bootstrap_accuracy(y_true, y_pred, groups, random_state=0)
    paired_bootstrap(y_true, y_pred, y_true, groups, random_state=0)
    assert time.perf_counter() - start < 1.0


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: bootstrap_accuracy([0, 1], [0], [0, 1]), r"y_pred must hold one value per"),
        (lambda: bootstrap_accuracy([0, 1], [0, 1], [0, 1, 2]), r"groups must hold one value"),
        (lambda: bootstrap_accuracy([[0, 1]], [[0, 1]], [0, 1]), r"y_true must be 1-D"),
        (lambda: bootstrap_accuracy([], [], []), r"y_true must hold at least one contact"),
        (lambda: bootstrap_accuracy([0, 1], [0, 1], [5, 5]), r"at least 2 recordings"),
        (lambda: bootstrap_accuracy([0, 1], [0, 1], [0, 1], confidence=1.0), r"confidence must"),
        (lambda: bootstrap_accuracy([0, 1], [0, 1], [0, 1], confidence=95), r"in \(0, 1\)"),
        (lambda: bootstrap_accuracy([0, 1], [0, 1], [0, 1], n_resamples=0), r"n_resamples must"),
        (lambda: bootstrap_accuracy([0, 1], [0, 1], [0, 1], n_resamples=2.5), r"n_resamples"),
        (lambda: bootstrap_accuracy([0, 1], [0, 1], [0, 1], random_state="x"), r"random_state"),
        (lambda: bootstrap_recall([0, 1], [0, 1], [0, 1], label=2), r"label must be one of"),
        (
            lambda: bootstrap_recall([0, 0, 1], [0, 0, 1], [0, 0, 1], label=0),
            r"at least 2 recordings with contacts of label 0",
        ),
        (lambda: paired_bootstrap([0, 1], [0, 1], [0], [0, 1]), r"y_pred_b must hold one"),
        (lambda: mcnemar([0, 1], [0, 1, 1], [0, 1]), r"y_pred_a must hold one value"),
    ],
)
def test_bad_input_is_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# ------------------------------------------------------------------------ properties


@st.composite
def grouped_predictions(draw):
    n_groups = draw(st.integers(2, 12))
    sizes = draw(st.lists(st.integers(1, 4), min_size=n_groups, max_size=n_groups))
    groups = np.repeat(np.arange(n_groups), sizes)
    n = groups.size
    y_true = np.array(draw(st.lists(st.integers(0, 2), min_size=n, max_size=n)))
    y_a = np.array(draw(st.lists(st.integers(0, 2), min_size=n, max_size=n)))
    y_b = np.array(draw(st.lists(st.integers(0, 2), min_size=n, max_size=n)))
    return y_true, y_a, y_b, groups


@settings(max_examples=40, deadline=None)
@given(grouped_predictions(), st.integers(0, 2**32 - 1))
def test_interval_lies_within_the_recordings_accuracies(data, seed):
    """A pooled accuracy is a weighted mean of the recordings' accuracies."""
    y_true, y_a, _, groups = data
    result = bootstrap_accuracy(y_true, y_a, groups, n_resamples=200, random_state=seed)
    per_group = [np.mean(y_true[groups == g] == y_a[groups == g]) for g in np.unique(groups)]
    assert min(per_group) - 1e-12 <= result.ci_low <= result.ci_high
    assert result.ci_high <= max(per_group) + 1e-12
    assert min(per_group) - 1e-12 <= result.estimate <= max(per_group) + 1e-12


@settings(max_examples=40, deadline=None)
@given(grouped_predictions(), st.integers(0, 2**32 - 1))
def test_swapping_the_classifiers_mirrors_the_comparison(data, seed):
    y_true, y_a, y_b, groups = data
    ab = paired_bootstrap(y_true, y_a, y_b, groups, n_resamples=200, random_state=seed)
    ba = paired_bootstrap(y_true, y_b, y_a, groups, n_resamples=200, random_state=seed)
    assert ab.difference == pytest.approx(-ba.difference)
    assert ab.ci_low == pytest.approx(-ba.ci_high) and ab.ci_high == pytest.approx(-ba.ci_low)
    assert ab.p_value == pytest.approx(ba.p_value) and 0 < ab.p_value <= 1
    m_ab, m_ba = mcnemar(y_true, y_a, y_b), mcnemar(y_true, y_b, y_a)
    assert (m_ab.a_only, m_ab.b_only) == (m_ba.b_only, m_ba.a_only)
    assert m_ab.p_value == pytest.approx(m_ba.p_value) and 0 < m_ab.p_value <= 1
