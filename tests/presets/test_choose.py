"""skcontact.presets.choose: the frontier's grouped CV and the compute cap on your contacts,
the Recommendations file, and the package's stored choice checked against the function.

The stored choice (skcontact/presets/data/recommendations.json) is kept stable against timing
noise by its recorded compute: choosing again from its cross-validation table with its
recorded compute must give its rows, and a real cross-validation of some of its
candidates at the same seed must give its out-of-fold counts. The full cross-validation
(about half an hour) is ``python benchmarks/bench_deployable.py --step choose
--recorded-compute``, which exits 1 when its choice differs from the stored one.
"""

import json

import numpy as np
import pandas as pd
import pytest

from skcontact.presets import (
    AIMS,
    COMPUTE_CAP_MS,
    Recommendation,
    Recommendations,
    builtin_recommendations,
    choose_recommendations,
    choose_within_cap,
    cross_validate_candidates,
    default_candidates,
    recommended_classifier,
)

BUILTIN = builtin_recommendations()
CV = pd.DataFrame({
    "decision_ms": [25, 25, 25, 50, 50],
    "candidate": ["slow best", "fast", "fast worse", "slow best", "fast"],
    "cv_accuracy": [0.80, 0.70, 0.60, 0.90, 0.65],
})
COST_MS = {"slow best": 5.0, "fast": 0.5, "fast worse": 0.4}


def test_choose_within_cap_strikes_out_the_slow_candidates_in_cv_order():
    asked = []

    def compute(candidate, d):
        asked.append((candidate, int(d)))
        return COST_MS[candidate]

    best, struck = choose_within_cap(CV, 25, compute)
    assert (best.candidate, best.decides_at) == ("fast", 25)
    assert struck == [("slow best", 25, 5.0)] and asked == [("slow best", 25), ("fast", 25)]
    # at 50 ms a decision ready at 25 ms counts too: "fast" at 25 beats "fast" at 50
    best, struck = choose_within_cap(CV, 50, compute)
    assert (best.candidate, best.decides_at) == ("fast", 25)
    assert struck == [("slow best", 50, 5.0), ("slow best", 25, 5.0)]
    nothing, struck = choose_within_cap(CV, 50, lambda c, d: 9.0)
    assert nothing is None and len(struck) == len(CV)


def test_candidate_names_round_trip_and_bad_ones_are_named():
    for name in default_candidates():
        assert Recommendation.from_candidate(name, 75).candidate == name
    assert Recommendation.from_candidate("ConvTran", 150) == Recommendation(
        150, "ConvTran", False, None)
    with pytest.raises(ValueError, match="candidate 'LSTMish prefix': the classifier must"):
        Recommendation.from_candidate("LSTMish prefix", 50)
    with pytest.raises(ValueError, match="the option must be one of"):
        Recommendation.from_candidate("Hydra + dropout", 50)


def _compute(p99_ms, picks):
    return pd.DataFrame([{"candidate": c, "decides_at_ms": d, "p99_ms": p99_ms,
                          "p99_worst_ms": p99_ms, "median_ms": 0.3, "runs_on": "onnxruntime",
                          "predictions": 27} for c, d in picks])


def _hand_made():
    """Recommendations of two candidates at 50 and 100 ms, the compute of two recorded."""
    cv = pd.DataFrame({"decision_ms": [50, 50, 100, 100],
                       "candidate": ["Hydra", "Hydra prefix"] * 2, "correct": [5, 7, 8, 6],
                       "n": [10] * 4, "fit_s": [1.0] * 4, "cv_accuracy": [0.5, 0.7, 0.8, 0.6]})
    compute = pd.DataFrame({"candidate": ["Hydra prefix", "Hydra"], "decides_at_ms": [50, 100],
                            "p99_ms": [0.5, 2.0], "p99_worst_ms": [0.6, 2.2],
                            "median_ms": [0.3, 1.0], "runs_on": ["onnxruntime"] * 2,
                            "predictions": [10, 90]})
    row = Recommendation(50, "Hydra", True, None)
    return Recommendations({aim: {50: row} for aim in AIMS}, cv, compute, {},
                           {"compute_cap_ms": 1.0})


def test_recorded_compute_decides_without_measuring_and_the_file_round_trips(tmp_path):
    recorded = _hand_made()
    X = np.zeros((4, 3, 100), dtype="float32")  # never fitted: every pick is recorded
    chosen = choose_recommendations(X, ["a", "b"] * 2, [0, 1, 2, 3], budgets_ms=(50, 100),
                                    cv_results=recorded.cv, compute_from=recorded)
    assert chosen.rows["accuracy"] == {50: Recommendation(50, "Hydra", True, None),
                                       100: Recommendation(100, "Hydra", False, None)}
    # no false-alarm choice here: the human-recall rows are the accuracy rows
    assert chosen.rows["human_recall"] == chosen.rows["accuracy"]
    # Hydra at 100 ms (0.8) is over the cap (2.0 ms): the prefix at 50 ms (0.7) instead
    assert chosen.rows["deployable"][100] == Recommendation(50, "Hydra", True, None)
    assert chosen.struck_out == {100: (("Hydra", 100, 2.0),)}
    assert chosen.settings["compute_recorded"] == 2 == len(chosen.compute)
    back = Recommendations.load(chosen.save(tmp_path / "r.json"))
    assert back.same_choice(chosen) and back.struck_out == chosen.struck_out
    pd.testing.assert_frame_equal(back.cv, chosen.cv, check_dtype=False)
    assert back.compute_ms("Hydra", 100) == 2.0 and back.compute_ms("Hydra", 50) is None
    table = back.table()
    assert list(table.aim) == [*AIMS, *AIMS]
    assert table.struck_out.tolist()[3] == "Hydra at 100 ms (2.00 ms)"
    clf = recommended_classifier(120, recommendations=back, random_state=0)
    assert clf.decision_latency_ms() == 50.0 and clf.component("windows").length is None
    free = recommended_classifier(120, "accuracy", recommendations=back)
    assert free.decision_latency_ms() == 100.0 and free.component("windows").length == 40
    guarded = recommended_classifier(120, "human_recall", recommendations=back)
    assert guarded.decision_latency_ms() == 100.0 and guarded.component("vote").kind == "soft"
    with pytest.raises(ValueError, match="aim must be one of"):
        recommended_classifier(120, "capped", recommendations=back)
    with pytest.raises(ValueError, match="graded=False does not apply"):
        recommended_classifier(120, "human_recall", graded=False)


def test_a_budget_with_nothing_within_the_cap_has_no_deployable_row():
    recorded = _hand_made()
    recorded.compute = _compute(3.0, [("Hydra", 50), ("Hydra prefix", 50)])
    X = np.zeros((4, 3, 100), dtype="float32")
    with pytest.warns(UserWarning, match="no candidate decides within 50 ms"):
        chosen = choose_recommendations(X, ["a", "b"] * 2, [0, 1, 2, 3], budgets_ms=(50,),
                                        cv_results=recorded.cv[recorded.cv.decision_ms == 50],
                                        compute_from=recorded, compute_cap_ms=0.1)
    assert chosen.rows["deployable"] == {} and 50 in chosen.rows["accuracy"]
    with pytest.raises(ValueError, match="no row within the compute cap.*aim='accuracy'"):
        chosen.row(60)
    assert chosen.row(60, aim="accuracy").decides_at_ms == 50


@pytest.mark.parametrize(("edit", "message"), [
    (lambda d: d.update(format="x"), '"format" is \'x\''),
    (lambda d: d.update(version=99), '"version" 99'),
    (lambda d: d.pop("rows"), 'the field "rows" is missing'),
    (lambda d: d["rows"].pop("human_recall"), 'the field "rows" is missing'),
    (lambda d: d["rows"]["accuracy"][0].update(prefix_length=3), 'the field "rows"'),
])
def test_a_damaged_file_is_refused_naming_the_field(tmp_path, edit, message):
    document = json.loads(_hand_made().to_json())
    edit(document)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(document))
    with pytest.raises(ValueError, match=f"{path}.*{message}"):
        Recommendations.load(path)
    with pytest.raises(FileNotFoundError, match="no recommendations file"):
        Recommendations.load(tmp_path / "missing.json")


def test_the_stored_choice_is_the_functions_output_on_its_own_table():
    """Choosing again from the stored cross-validation with the stored compute gives the
    stored rows; no pick lacks a recorded figure (nothing is measured)."""
    from skcontact.datasets import load_panda_contacts

    settings = BUILTIN.settings
    assert settings["candidates"] == list(default_candidates())
    assert settings["compute_cap_ms"] == COMPUTE_CAP_MS
    train = load_panda_contacts("train")
    assert (settings["n_contacts"], settings["n_recordings"]) == (
        len(train), len(set(train.groups)))
    again = choose_recommendations(train.X, train.y, train.groups,
                                   budgets_ms=settings["budgets_ms"],
                                   cv_results=BUILTIN.cv, compute_from=BUILTIN,
                                   human_recall_from=BUILTIN)
    assert again.same_choice(BUILTIN)
    assert again.settings["human_recall"] == settings["human_recall"]
    assert again.struck_out == BUILTIN.struck_out
    assert again.settings["compute_recorded"] == len(again.compute)
    for budget, row in BUILTIN.rows["deployable"].items():
        assert BUILTIN.compute_ms(row.candidate, row.decides_at_ms) <= COMPUTE_CAP_MS
        assert all(p99 > COMPUTE_CAP_MS for _, _, p99 in BUILTIN.struck_out.get(budget, ()))
    # without the earlier false-alarm choice, the human-recall rows are the accuracy rows
    plain = choose_recommendations(train.X, train.y, train.groups,
                                   budgets_ms=settings["budgets_ms"],
                                   cv_results=BUILTIN.cv, compute_from=BUILTIN)
    assert plain.rows["human_recall"] == plain.rows["accuracy"] == BUILTIN.rows["accuracy"]
    assert "no false-alarm choice" in plain.settings["human_recall"]


def test_the_stored_cross_validation_is_what_the_function_computes_at_its_seed():
    """A reduced but real path: the stored out-of-fold counts of Hydra on the prefix at
    two decision times, cross-validated again on the built-in training split (the same
    folds and seed). One contact's difference is allowed for another CPU's rounding."""
    from skcontact.datasets import load_panda_contacts

    train = load_panda_contacts("train")
    table = cross_validate_candidates(train.X, train.y, train.groups, decision_ms=(50, 100),
                                      candidates=("Hydra prefix",),
                                      cv=BUILTIN.settings["cv"],
                                      random_state=BUILTIN.settings["random_state"])
    for row in table.itertuples():
        stored = BUILTIN.cv[(BUILTIN.cv.candidate == row.candidate)
                            & (BUILTIN.cv.decision_ms == row.decision_ms)]
        assert row.n == int(stored.n.iloc[0]) == len(train)
        assert abs(row.correct - int(stored.correct.iloc[0])) <= 1, row


def test_the_recommend_command_writes_a_file_recommended_classifier_builds_from(tmp_path):
    from skcontact.cli import main
    from skcontact.datasets import load_panda_contacts, write_contact_set

    data = write_contact_set(load_panda_contacts("train").sample_recordings(3, random_state=0),
                             tmp_path / "mine.npz")
    recorded = _hand_made()  # the quick run's picks' compute, recorded: nothing measured
    recorded.compute = _compute(0.5, [(c, d) for c in ("Hydra", "Hydra prefix")
                                      for d in (50, 100)])
    recorded = recorded.save(tmp_path / "compute.json")
    out = tmp_path / "chosen" / "mine.json"
    assert main(["recommend", "--data", str(data), "--out", str(out), "--quick",
                 "--compute-from", str(recorded)]) == 0
    chosen = Recommendations.load(out)
    assert sorted(chosen.rows["deployable"]) == [50, 100]
    assert chosen.settings["n_contacts"] == 27
    assert set(chosen.cv.candidate) == {"Hydra", "Hydra prefix"}
    row = chosen.row(100)
    clf = recommended_classifier(100, recommendations=chosen)
    inner = clf if row.option is None else clf.classifier
    assert inner.decision_latency_ms() == row.decides_at_ms
    assert main(["recommend", "--data", str(tmp_path / "none.npz"), "--out", str(out)]) == 2


def test_the_contacts_are_checked_before_any_fit():
    X = np.zeros((4, 3, 100), dtype="float32")
    with pytest.raises(ValueError, match="groups must give each contact's recording"):
        choose_recommendations(X, ["a", "b"] * 2, None)
    with pytest.raises(ValueError, match="X holds 4 contacts but y holds 3 labels"):
        cross_validate_candidates(X, ["a", "b", "a"], [0, 1, 2])
    with pytest.raises(ValueError, match="no decision time within the budget 25 ms .*50 ms"):
        choose_recommendations(X, ["a", "b"] * 2, [0, 1, 2, 3], budgets_ms=(25, 50),
                               cv_results=_hand_made().cv)
    with pytest.raises(ValueError, match="candidate 'Hydra prefix \\+ dropout'"):
        cross_validate_candidates(X, ["a", "b"] * 2, [0, 1, 2, 3],
                                  candidates=("Hydra prefix + dropout",))
