"""ExitRule: the cascade's stopping rule, offline (all exits at once) and online (one exit
at a time) the same arithmetic."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from skcontact.exit_rule import ExitRule


def probabilities(n_exits=3, n_contacts=20, n_classes=3):
    """Rows of probabilities (each sums to 1), any shape of cascade."""
    raw = arrays(np.float64, (n_exits, n_contacts, n_classes),
                 elements=st.floats(0.01, 1.0, allow_nan=False))
    return raw.map(lambda a: a / a.sum(axis=2, keepdims=True))


@settings(max_examples=60, deadline=None)
@given(probabilities(), st.floats(0.34, 1.0))
def test_lower_threshold_decides_no_later_and_never_is_the_last_exit(proba, threshold):
    exits, labels = ExitRule(threshold).decide(proba)
    stricter, _ = ExitRule(min(1.0, threshold + 0.1)).decide(proba)
    assert np.all(exits <= stricter)
    never_exits, never_labels = ExitRule().decide(proba)
    assert np.all(never_exits == len(proba) - 1)
    assert np.array_equal(never_labels, proba[-1].argmax(axis=1))
    top = proba.max(axis=2)
    contacts = np.arange(proba.shape[1])
    early = exits < len(proba) - 1
    assert np.all(top[exits, contacts][early] >= threshold)  # stopped where it may
    for k in range(len(proba) - 1):                           # and not before
        assert np.all(top[k][exits > k] < threshold)
    assert np.array_equal(labels, proba[exits, contacts].argmax(axis=1))


@settings(max_examples=60, deadline=None)
@given(probabilities(), st.floats(0.34, 1.0), st.floats(0.01, 0.99))
def test_guard_only_delays_other_classes_and_adds_the_target_at_the_last_exit(
        proba, threshold, guard):
    exits, labels = ExitRule(threshold, guard, 1).decide(proba)
    contacts = np.arange(proba.shape[1])
    early = exits < len(proba) - 1
    decided = proba[exits, contacts]
    # an early decision of another class comes only while P(target) < guard
    assert np.all(decided[early & (labels != 1), 1] < guard)
    last = ~early
    assert np.all(labels[last & (proba[-1, :, 1] >= guard)] == 1)
    unguarded_exits, _ = ExitRule(threshold).decide(proba)
    assert np.all(exits >= unguarded_exits)



@settings(max_examples=60, deadline=None)
@given(probabilities(), st.floats(0.34, 1.0), st.one_of(st.none(), st.floats(0.01, 0.99)))
def test_one_exit_at_a_time_decides_as_all_at_once(proba, threshold, guard):
    rule = ExitRule(threshold, guard, None if guard is None else 2)
    exits, labels = rule.decide(proba)
    n_exits = len(proba)
    for contact in range(proba.shape[1]):
        for k in range(n_exits):
            label = rule.resolve(proba[k, contact], k, n_exits)
            if label >= 0:
                break
        assert (k, label) == (exits[contact], labels[contact])


@pytest.mark.parametrize("params, match", [
    ({"threshold": 0}, "threshold must be"), ({"threshold": True}, "threshold must be"),
    ({"guard_threshold": 1.0, "target_index": 0}, "guard_threshold must be"),
    ({"guard_threshold": 0.1}, "target_index must be"),
    ({"target_index": 1}, "target_index must be"),
    ({"guard_threshold": 0.1, "target_index": -1}, "target_index must be"),
])
def test_rule_checks_its_parameters(params, match):
    with pytest.raises(ValueError, match=match):
        ExitRule(**params)
