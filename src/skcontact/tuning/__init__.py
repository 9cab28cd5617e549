"""Joint tuning of windowing, network and voting with Optuna (the ``tune`` extra).

* :func:`tune` runs (or resumes) a study: each trial is scored by grouped cross-validation
  on recordings, unpromising trials are pruned from the networks' per-epoch validation
  scores, and the best pipeline is refitted. Studies live in any Optuna storage (a SQLite
  file by default on the command line) and may be shared by many worker processes. Its
  settings come in three groups: :class:`Scoring` (how a trial is scored),
  :class:`StudyStorage` (where the study lives) and :class:`Run` (how it runs).
* :func:`default_space` and the ``*_SPACE`` dicts are the default search spaces (at least
  the paper's ranges); :func:`paper_pipeline` is the paper's best configuration;
  :func:`param_grid` and :func:`param_distributions` turn a space into the input of
  scikit-learn's ``GridSearchCV`` and ``RandomizedSearchCV``.
* :class:`PruningCallback` is a skorch callback that survives :func:`sklearn.base.clone`,
  for use in your own objectives (with :func:`register_trial`).
* :func:`export_best` writes ``best_params.json`` (rebuilt by :func:`load_pipeline`) and
  the fitted model.

See ``docs/tuning.md``.
"""

try:
    import optuna  # noqa: F401
except ImportError:  # pragma: no cover - depends on the installation
    raise ImportError(
        "skcontact.tuning needs Optuna: pip install '.[tune]' in skcontact's source folder"
    ) from None

from ..presets import MODELS, PAPER_PIPELINES, paper_pipeline
from .export import export_best, load_pipeline, pipeline_config
from .pruning import PruningCallback, register_trial
from .settings import Run, Scoring, StudyStorage
from .spaces import (
    CONVTRAN_SPACE,
    RNN_SPACE,
    VOTE_SPACE,
    WINDOWS_SPACE,
    default_space,
    param_distributions,
    param_grid,
    suggest,
)
from .storage import make_storage
from .study import TrialObjective, TuningResult, cv_score, cv_splits, default_pruner, tune

__all__ = [
    "CONVTRAN_SPACE",
    "MODELS",
    "PAPER_PIPELINES",
    "RNN_SPACE",
    "VOTE_SPACE",
    "WINDOWS_SPACE",
    "PruningCallback",
    "Run",
    "Scoring",
    "StudyStorage",
    "TrialObjective",
    "TuningResult",
    "cv_score",
    "cv_splits",
    "default_pruner",
    "default_space",
    "export_best",
    "load_pipeline",
    "make_storage",
    "paper_pipeline",
    "param_distributions",
    "param_grid",
    "pipeline_config",
    "register_trial",
    "suggest",
    "tune",
]
