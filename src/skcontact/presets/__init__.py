"""What to fit: the paper's pipelines, and the recommended classifier per decision-time budget.

* :mod:`~skcontact.presets.paper` — the paper's best pipelines (:func:`paper_pipeline`),
  its preprocessing grid (:func:`paper_grid`) and its constants;
* :mod:`~skcontact.presets.recommend` — the recommended classifier for a budget and aim
  (:func:`recommended_classifier`), built from a row (:class:`Recommendation`) of a table
  (:class:`Recommendations`, the package's own: :func:`builtin_recommendations`) by
  :func:`decide_at`, :func:`fast_classifier` and :func:`with_option`;
* :mod:`~skcontact.presets.choose` — choosing such a table on any contacts
  (:func:`choose_recommendations`).

Examples
--------
>>> from skcontact.presets import builtin_recommendations, recommended_classifier
>>> builtin_recommendations().row(100).describe()
'Hydra on the whole prefix, deciding at 100 ms'
>>> recommended_classifier(100, random_state=0).decision_latency_ms()
100.0
"""

from .choose import (
    BUDGETS_MS,
    choose_recommendations,
    choose_within_cap,
    cross_validate_candidates,
    default_candidates,
    measure_compute,
)
from .paper import (
    MODELS,
    PAPER_CONVTRAN_TRAINING,
    PAPER_MODEL_TIME_MS,
    PAPER_N_PREDICTIONS,
    PAPER_OFFSETS_MS,
    PAPER_ONLINE_MAX_MS,
    PAPER_ONLINE_MEAN_MS,
    PAPER_PIPELINES,
    PAPER_STEPS,
    check_model,
    paper_grid,
    paper_pipeline,
)
from .recommend import (
    AIMS,
    AUGMENTATION,
    COMPUTE_CAP_MS,
    ENSEMBLE_MEMBERS,
    OPTION_SEP,
    PREFIX,
    SPAN_MS,
    WINDOW_LENGTH,
    Recommendation,
    Recommendations,
    builtin_recommendations,
    decide_at,
    fast_classifier,
    recommended_classifier,
    with_option,
)

__all__ = [
    "AIMS",
    "AUGMENTATION",
    "BUDGETS_MS",
    "COMPUTE_CAP_MS",
    "ENSEMBLE_MEMBERS",
    "MODELS",
    "OPTION_SEP",
    "PAPER_CONVTRAN_TRAINING",
    "PAPER_MODEL_TIME_MS",
    "PAPER_N_PREDICTIONS",
    "PAPER_OFFSETS_MS",
    "PAPER_ONLINE_MAX_MS",
    "PAPER_ONLINE_MEAN_MS",
    "PAPER_PIPELINES",
    "PAPER_STEPS",
    "PREFIX",
    "SPAN_MS",
    "WINDOW_LENGTH",
    "Recommendation",
    "Recommendations",
    "builtin_recommendations",
    "check_model",
    "choose_recommendations",
    "choose_within_cap",
    "cross_validate_candidates",
    "decide_at",
    "default_candidates",
    "fast_classifier",
    "measure_compute",
    "paper_grid",
    "paper_pipeline",
    "recommended_classifier",
    "with_option",
]
