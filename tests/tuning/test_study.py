"""Optuna tuning: spaces, the clone-safe pruning callback, the driver, export, CLI, searches."""

import json
import pickle
from dataclasses import replace

import numpy as np
import pytest
import torch

optuna = pytest.importorskip("optuna")

import sklearn  # noqa: E402
from optuna.distributions import (  # noqa: E402
    CategoricalDistribution,
    FloatDistribution,
    IntDistribution,
)
from sklearn.base import clone  # noqa: E402
from sklearn.model_selection import GridSearchCV, GroupKFold, RandomizedSearchCV  # noqa: E402

import skcontact  # noqa: E402
from skcontact import GRUClassifier  # noqa: E402
from skcontact.cli import main  # noqa: E402
from skcontact.tuning import (  # noqa: E402
    MODELS,
    PAPER_PIPELINES,
    PruningCallback,
    Run,
    Scoring,
    StudyStorage,
    TrialObjective,
    cv_score,
    default_space,
    export_best,
    load_pipeline,
    paper_pipeline,
    param_distributions,
    param_grid,
    register_trial,
    suggest,
    tune,
)
from synthetic_contacts import make_contacts  # noqa: E402
from tiny_models import fixed_pipeline  # noqa: E402

optuna.logging.set_verbosity(optuna.logging.WARNING)

#: Settings most tests share: two grouped folds; no progress bar.
TWO_FOLDS = Scoring(cv=2)
QUIET = Run(progress=False)

#: A cheap joint space: window offset, voting and learning rate.
SMALL_SPACE = {
    "windows__offset_ms": IntDistribution(20, 60, step=10),
    "vote__kind": CategoricalDistribution(["hard", "soft"]),
    "vote__n_predictions": IntDistribution(3, 6),
    "estimator__lr": FloatDistribution(1e-3, 1e-1, log=True),
}


@pytest.fixture(scope="module")
def contacts():
    return make_contacts(n_recordings=12, per_recording=3, n_channels=3)


def in_space(value, distribution):
    if isinstance(distribution, CategoricalDistribution):
        return value in distribution.choices
    inside = distribution.low <= value <= distribution.high
    step = distribution.step
    return inside and (step is None or abs((value - distribution.low) / step % 1) < 1e-9)


# -- spaces -----------------------------------------------------------------------------------
@pytest.mark.parametrize("model", ["gru", "lstm"])
def test_rnn_space_covers_the_paper_ranges(model):
    space = default_space(model)
    hidden = space["estimator__module__hidden_size"]
    layers = space["estimator__module__num_layers"]
    lr, dropout = space["estimator__lr"], space["estimator__module__dropout"]
    assert (hidden.low, hidden.high, layers.low, layers.high) == (12, 48, 1, 4)
    assert (lr.low, lr.high, lr.log) == (1e-4, 1e-1, True)
    assert (dropout.low, dropout.high) == (0.1, 0.5)


def test_windows_and_vote_spaces_cover_the_paper_grid():
    space = default_space("convtran")
    assert set(space["windows__mode"].choices) == {"sliding", "fixed"}
    for offset in (5, 15, 25, 50, 75, 100):
        assert in_space(offset, space["windows__offset_ms"])
    assert in_space(1, space["windows__step"]) and in_space(4, space["windows__step"])
    assert set(space["vote__kind"].choices) == {"hard", "soft"}
    assert [n for n in range(20) if in_space(n, space["vote__n_predictions"])] == list(
        range(8, 16))
    for name in ("emb_size", "num_heads", "dim_ff", "dropout"):
        assert f"estimator__module__{name}" in space
    assert {"estimator__lr", "estimator__optimizer__weight_decay"} <= set(space)
    heads = space["estimator__module__num_heads"].choices
    emb = space["estimator__module__emb_size"]
    assert all(size % 2 == 0 and size % h == 0 for size in range(emb.low, emb.high + 1, emb.step)
               for h in heads)


@pytest.mark.parametrize("model", sorted(MODELS))
def test_paper_configuration_lies_in_the_default_space(model):
    space = default_space(model)
    params = paper_pipeline(model).get_params()
    for name in {*PAPER_PIPELINES[model], *space} & set(params):
        assert in_space(params[name], space[name]), name
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    drawn = suggest(study.ask(), space)
    clf = paper_pipeline(model).set_params(**drawn)
    assert {k: clf.get_params()[k] for k in drawn} == drawn


def test_space_errors_name_the_parameter(contacts):
    X, y, groups = contacts
    with pytest.raises(ValueError, match="non-empty dict"):
        tune(fixed_pipeline(), X, y, groups, space={}, run=QUIET)
    with pytest.raises(ValueError, match=r"space\['vote__kind'\] must be an optuna"):
        tune(fixed_pipeline(), X, y, groups, space={"vote__kind": ["hard"]}, run=QUIET)
    with pytest.raises(ValueError, match="space is required"):
        tune(GRUClassifier(), X, y, groups, run=QUIET)


def test_grid_and_randomized_views_of_a_space():
    grid = param_grid(default_space("gru"), n_values=2)
    assert grid["windows__offset_ms"] == [5, 100]
    assert grid["estimator__module__hidden_size"] == [12, 48]
    assert grid["estimator__lr"] == [1e-4, 0.1]
    rng = np.random.default_rng(0)
    for name, dist in param_distributions(default_space("convtran")).items():
        value = rng.choice(dist) if isinstance(dist, list) else dist.rvs(random_state=0)
        assert in_space(value.item() if hasattr(value, "item") else value,
                        default_space("convtran")[name]), name


# -- pruning callback --------------------------------------------------------------------------
def test_pruning_callback_survives_clone_and_pickle_and_reaches_the_nested_net(contacts):
    X, y, groups = contacts
    study = optuna.create_study(direction="maximize",
                                pruner=optuna.pruners.ThresholdPruner(lower=2.0))
    trial = study.ask()
    with register_trial(trial) as key:
        clf = fixed_pipeline(max_epochs=3, validation_fraction=0.25, random_state=0).set_params(
            estimator__callbacks=[("prune", PruningCallback(key, step_offset=6))])
        cloned = clone(clf)
        (name, callback), = cloned.get_params()["estimator__callbacks"]
        assert (name, callback.get_params()) == (
            "prune", {"trial_key": key, "monitor": "valid_acc", "step_offset": 6,
                      "lower_is_better": None})
        assert pickle.loads(pickle.dumps(callback)).trial_key == key
        with pytest.raises(optuna.TrialPruned, match="valid_acc"):
            cloned.fit(X, y, groups=groups)  # the threshold prunes at the first report
    assert list(study.trials[0].intermediate_values) == [6]


def test_a_loss_is_reported_negated_for_a_maximised_study(contacts):
    X, y, groups = contacts
    study = optuna.create_study(direction="maximize", pruner=optuna.pruners.NopPruner())
    trial = study.ask()
    with register_trial(trial) as key:
        clf = fixed_pipeline(max_epochs=2, random_state=0).set_params(
            estimator__callbacks=[("prune", PruningCallback(key, monitor="valid_loss"))])
        clf.fit(X, y, groups=groups)
    losses = clf.estimator_.history[:, "valid_loss"]
    assert list(study.trials[0].intermediate_values.values()) == [-v for v in losses]


def test_pruning_callback_errors(contacts):
    X, y, _ = contacts
    net = dict(estimator__callbacks=[("prune", PruningCallback("nowhere#0"))])
    with pytest.raises(RuntimeError, match="no trial is registered under trial_key='nowhere#0'"):
        fixed_pipeline().set_params(**net).fit(X, y)
    trial = optuna.create_study(direction="maximize").ask()
    with register_trial(trial) as key:
        clf = fixed_pipeline(validation_fraction=None).set_params(
            estimator__callbacks=[("prune", PruningCallback(key))])
        with pytest.raises(ValueError, match="monitor='valid_acc' is not in the network"):
            clf.fit(X, y)


# -- the driver -------------------------------------------------------------------------------
@pytest.mark.parametrize("routing", [False, True])
def test_tune_scores_by_grouped_cv_with_routing_on_and_off(contacts, routing):
    X, y, groups = contacts
    with sklearn.config_context(enable_metadata_routing=routing):
        result = tune(fixed_pipeline(), X, y, groups, space=SMALL_SPACE, scoring=TWO_FOLDS,
                      run=Run(n_trials=3, random_state=0, progress=False,
                              pruner=optuna.pruners.ThresholdPruner(lower=-1.0)))  # no prune
    trials = result.study.trials
    assert [t.state.name for t in trials] == ["COMPLETE"] * 3
    for trial in trials:
        scores = trial.user_attrs["cv_scores"]
        assert len(scores) == 2 and trial.value == pytest.approx(np.mean(scores))
        assert sorted(trial.intermediate_values) == [0, 1, 2, 3]  # fold * max_epochs + epoch
    # the same seeds, folds and parameters whatever the routing setting
    expected = cv_score(
        fixed_pipeline(random_state=0).set_params(**trials[0].params), X, y, groups, cv=2)
    assert trials[0].value == pytest.approx(expected.mean())
    best = result.best_estimator
    assert best.predict(X[:3]).shape == (3,)
    assert {k: best.get_params()[k] for k in result.best_params} == result.best_params
    assert "best trial #" in result.summary()


def test_trials_behind_are_pruned_and_infeasible_ones_never_train(contacts):
    X, y, groups = contacts
    with pytest.raises(RuntimeError, match="no complete trial"):
        tune(fixed_pipeline(), X, y, groups, space=SMALL_SPACE, scoring=TWO_FOLDS,
             run=Run(n_trials=2, pruner=optuna.pruners.ThresholdPruner(lower=2.0),
                     progress=False))
    # Δoffset 100 ms + 14 strides of 15 ms = 310 ms > the 300 ms after onset
    space = {"windows__offset_ms": IntDistribution(100, 100),
             "vote__n_predictions": IntDistribution(15, 15)}
    objective = TrialObjective(fixed_pipeline(), X, y, groups, space, scoring=TWO_FOLDS)
    study = optuna.create_study(direction="maximize")
    study.optimize(objective, n_trials=1)
    trial = study.trials[0]
    assert trial.state.name == "PRUNED" and "too short after the onset" in (
        trial.user_attrs["infeasible"])
    assert not trial.intermediate_values


def test_pruning_reports_every_fold_at_its_own_steps(contacts):
    X, y, groups = contacts

    class SecondFoldPruner(optuna.pruners.BasePruner):
        def prune(self, study, trial):
            return trial.last_step >= 3  # fold 1, epoch 0 (3 epochs per fold)

    objective = TrialObjective(fixed_pipeline(max_epochs=3, random_state=0), X, y, groups,
                               SMALL_SPACE, scoring=TWO_FOLDS)
    study = optuna.create_study(direction="maximize", pruner=SecondFoldPruner())
    study.optimize(objective, n_trials=1)
    trial = study.trials[0]
    assert trial.state.name == "PRUNED" and trial.user_attrs["pruned_in_fold"] == 1
    assert sorted(trial.intermediate_values) == [0, 1, 2, 3]
    assert len(trial.user_attrs["cv_scores"]) == 1  # fold 0 was scored before the pruning


def test_multi_objective_reports_the_pareto_front(contacts):
    X, y, groups = contacts
    space = {"windows__offset_ms": IntDistribution(20, 60, step=20),
             "vote__n_predictions": IntDistribution(2, 6)}
    before = torch.get_num_threads()
    result = tune(fixed_pipeline(), X, y, groups, space=space,
                  scoring=Scoring(cv=2, multi_objective=True),
                  run=Run(n_trials=4, random_state=0, progress=False, n_threads=2))
    assert torch.get_num_threads() == before  # n_threads applies inside tune only
    front = result.pareto_front
    assert front and [t.values[1] for t in front] == sorted(t.values[1] for t in front)
    for trial in result.study.trials:
        offset, n_p = trial.params["windows__offset_ms"], trial.params["vote__n_predictions"]
        assert trial.values[1] == offset + (n_p - 1) * 15  # decision latency, ms
    for a in front:  # nobody on the front is dominated
        assert not any(b.values[0] >= a.values[0] and b.values[1] < a.values[1]
                       for b in result.study.trials)
    assert result.best_trial.values[0] == max(t.values[0] for t in front)
    assert "Pareto front" in result.summary()
    with pytest.raises(ValueError, match="cannot prune"):
        tune(fixed_pipeline(), X, y, groups, space=space,
             scoring=Scoring(multi_objective=True),
             run=Run(pruner=optuna.pruners.MedianPruner(), progress=False))


def test_tune_argument_errors(contacts):
    X, y, groups = contacts
    with pytest.raises(ValueError, match="groups .* is required"):
        tune(fixed_pipeline(), X, y, space=SMALL_SPACE, run=QUIET)
    with pytest.raises(ValueError, match=r"Run\(n_workers > 1\) needs a storage"):
        tune(fixed_pipeline(), X, y, groups, space=SMALL_SPACE,
             run=Run(n_workers=2, progress=False))
    with pytest.raises(ValueError, match="storage must be an Optuna RDB URL"):
        tune(fixed_pipeline(), X, y, groups, space=SMALL_SPACE,
             storage=StudyStorage("study.db"), run=QUIET)
    with pytest.raises(TypeError, match=r"storage must be StudyStorage\(...\) or None, got "
                                        r"'sqlite:///s.db': try storage=StudyStorage\("):
        tune(fixed_pipeline(), X, y, groups, space=SMALL_SPACE, storage="sqlite:///s.db")
    with pytest.raises(TypeError, match="scoring must be Scoring"):
        tune(fixed_pipeline(), X, y, groups, space=SMALL_SPACE, scoring="accuracy")


@pytest.mark.parametrize("settings, message", [
    (lambda: Run(n_trials=0), r"Run\(n_trials=\) must be a positive int, got 0"),
    (lambda: Run(n_workers=1.5), r"Run\(n_workers=\) must be a positive int, got 1.5"),
    (lambda: Run(n_threads=0), r"Run\(n_threads=\) must be >= 1, got 0"),
    (lambda: Run(timeout="soon"), r"Run\(timeout=\) must be a number of seconds"),
    (lambda: Scoring(monitor=None), r"Scoring\(monitor=\) must be a history column"),
    (lambda: Scoring(multi_objective="yes"), r"Scoring\(multi_objective=\) must be True"),
    (lambda: StudyStorage(study_name=3), r"StudyStorage\(study_name=\) must be a str"),
    (lambda: StudyStorage(grace_period=0), r"StudyStorage\(grace_period=\) must be >= 1"),
])
def test_settings_name_the_wrong_value_when_made(settings, message):
    with pytest.raises(ValueError, match=message):
        settings()


def test_settings_are_frozen_and_none_means_the_defaults(contacts):
    with pytest.raises(AttributeError):
        Run().n_trials = 3
    assert Scoring().directions == ["maximize"]
    assert Scoring(multi_objective=True).directions == ["maximize", "minimize"]
    X, y, groups = contacts
    space = {"vote__n_predictions": IntDistribution(3, 6)}
    run = Run(n_trials=1, progress=False, random_state=0)  # the same sampled trial in both
    given = tune(fixed_pipeline(random_state=0), X, y, groups, space=space, scoring=Scoring(),
                 storage=StudyStorage(), run=run, refit=False)
    defaults = tune(fixed_pipeline(random_state=0), X, y, groups, space=space, run=run,
                    refit=False)
    assert given.best_trial.params == defaults.best_trial.params
    assert given.best_trial.value == defaults.best_trial.value
    assert len(given.best_trial.user_attrs["cv_scores"]) == 5


def test_a_stored_study_resumes_with_only_the_missing_trials(contacts, tmp_path):
    X, y, groups = contacts
    settings = dict(space=SMALL_SPACE, scoring=TWO_FOLDS, refit=False,
                    storage=StudyStorage(f"sqlite:///{tmp_path / 's.db'}", study_name="resume"))
    run = Run(pruner=optuna.pruners.NopPruner(), random_state=0, progress=False)
    first = tune(fixed_pipeline(), X, y, groups, run=replace(run, n_trials=2),
                 **settings).study.trials
    second = tune(fixed_pipeline(), X, y, groups, run=replace(run, n_trials=3),
                  **settings).study.trials
    assert len(second) == 3
    assert [(t.params, t.value) for t in second[:2]] == [(t.params, t.value) for t in first]
    assert second[2].params not in [t.params for t in first]
    with pytest.raises(ValueError, match="exists with directions"):
        tune(fixed_pipeline(), X, y, groups, run=replace(run, n_trials=1, pruner=None),
             **{**settings, "scoring": Scoring(cv=2, multi_objective=True)})


# -- export and CLI ---------------------------------------------------------------------------
def test_export_writes_params_that_rebuild_the_pipeline(contacts, tmp_path):
    X, y, groups = contacts
    result = tune(fixed_pipeline(), X, y, groups, space=SMALL_SPACE, scoring=TWO_FOLDS,
                  run=Run(n_trials=1, random_state=0, progress=False))
    paths = export_best(result, tmp_path / "best")
    document = json.loads(paths["params"].read_text())
    assert document["tuned_params"] == result.best_params
    assert document["components"]["estimator"] == "skcontact.GRUClassifier"
    rebuilt = load_pipeline(paths["params"])
    assert rebuilt.get_params()["estimator__module__hidden_size"] == 4
    expected = result.best_estimator.get_params()
    for name in {**document["params"], **result.best_params}:
        assert rebuilt.get_params()[name] == expected[name], name
    assert paths["model"].name == "best_model.skc"
    fitted = skcontact.load(paths["model"])
    np.testing.assert_array_equal(fitted.predict(X), result.best_estimator.predict(X))
    refit = rebuilt.fit(X, y, groups=groups)
    np.testing.assert_array_equal(refit.predict(X), result.best_estimator.predict(X))
    with pytest.raises(ValueError, match="refusing to import .os.system.: files may name "
                                         "classes of skcontact, sklearn only"):
        load_pipeline({**document, "estimator": "os.system"})


def test_export_of_other_estimators_falls_back_to_joblib(contacts, tmp_path):
    from sklearn.linear_model import LogisticRegression

    X, y, groups = contacts
    flat = X[:, :, 40:60].reshape(len(X), -1)
    result = tune(LogisticRegression(max_iter=200), flat, y, groups,
                  space={"C": FloatDistribution(0.01, 10, log=True)}, scoring=TWO_FOLDS,
                  run=Run(n_trials=2, random_state=0, progress=False))
    paths = export_best(result, tmp_path)
    assert paths["model"].name == "best_model.joblib"
    rebuilt = load_pipeline(paths["params"])
    assert isinstance(rebuilt, LogisticRegression) and rebuilt.C == result.best_params["C"]
    assert rebuilt.max_iter == 200


def test_cli_tune_quick_runs_and_exports(contacts, tmp_path, capsys):
    X, y, groups = contacts
    np.savez(tmp_path / "contacts.npz", X=X, y=y, groups=groups)
    argv = ["tune", "--model", "gru", "--quick", "--n-trials", "2", "--max-epochs", "1", "--data",
            str(tmp_path / "contacts.npz"), "--storage", f"sqlite:///{tmp_path / 'cli.db'}",
            "--output", str(tmp_path / "out"), "--no-progress"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "study 'skcontact-gru-quick': " in out
    assert "best trial #" in out and "optuna-dashboard sqlite:///" in out
    assert (tmp_path / "out" / "best_params.json").exists()
    assert (tmp_path / "out" / "best_model.skc").exists()
    stored = optuna.load_study(study_name="skcontact-gru-quick",
                               storage=f"sqlite:///{tmp_path / 'cli.db'}")
    assert len(stored.trials) == 2
    np.savez(tmp_path / "bad.npz", X=X, y=y)
    assert main(["tune", "--quick", "--data", str(tmp_path / "bad.npz")]) == 2
    assert "missing arrays ['groups']" in capsys.readouterr().err


# -- the same joint space in scikit-learn's searches --------------------------------------------
@pytest.mark.parametrize("routing", [False, True])
def test_grid_and_randomized_search_over_the_joint_space(contacts, routing):
    X, y, groups = contacts
    grid = {"windows__offset_ms": [20, 50], "vote__kind": ["hard", "soft"]}
    with sklearn.config_context(enable_metadata_routing=routing):
        search = GridSearchCV(fixed_pipeline(random_state=0), grid, cv=GroupKFold(n_splits=2),
                              error_score="raise").fit(X, y, groups=groups)
        randomized = RandomizedSearchCV(
            fixed_pipeline(random_state=0), param_distributions(SMALL_SPACE), n_iter=2,
            cv=GroupKFold(n_splits=2), random_state=0, error_score="raise",
        ).fit(X, y, groups=groups)
    for result in (search, randomized):
        assert np.all(np.isfinite(result.cv_results_["mean_test_score"]))
    # with routing on, groups also reach ContactClassifier.fit: validation by recording
    best = search.best_estimator_
    held_out = np.zeros(len(X), dtype=bool)
    held_out[best.validation_contacts_] = True
    shared = np.intersect1d(groups[held_out], groups[~held_out])
    assert (shared.size == 0) if routing else (shared.size > 0)
