"""The paper's configurations and constants, in one place.

Hehli et al. (IEEE CASE 2025) searched a preprocessing grid (Δoffset × Δstep, fixed or
sliding windows), voted over N_p predictions and reported one best pipeline per network.
Everything that reproduces it — the benchmark protocols, the tuning spaces, the commands —
reads these names instead of repeating the numbers.

Examples
--------
>>> paper_pipeline("gru", max_epochs=30).windows.offset_ms
50
>>> len(paper_grid()), PAPER_N_PREDICTIONS
(18, (8, 10, 12, 15))
"""

from __future__ import annotations

from .. import registry
from ..contact import ContactClassifier
from ..voting import PAPER_N_PREDICTIONS, MajorityVote
from ..windows import ContactWindows

__all__ = [
    "MODELS", "PAPER_CONVTRAN_TRAINING", "PAPER_MODEL_TIME_MS", "PAPER_N_PREDICTIONS",
    "PAPER_OFFSETS_MS", "PAPER_ONLINE_MAX_MS", "PAPER_ONLINE_MEAN_MS", "PAPER_PIPELINES",
    "PAPER_STEPS", "check_model", "paper_grid", "paper_pipeline",
]

#: Model name (as the command line's ``--model`` spells it) -> window-level network class:
#: the ``"paper"`` role of :mod:`skcontact.registry`.
MODELS = {name: registry.spec(name).estimator_class() for name in registry.names("paper")}

#: The paper's best pre-processing and voting per model (its table of best models).
PAPER_PIPELINES = {
    "gru": {"windows__offset_ms": 50, "windows__step": 4, "vote__n_predictions": 15},
    "lstm": {"windows__offset_ms": 5, "windows__step": 4, "vote__n_predictions": 8},
    "convtran": {"windows__offset_ms": 15, "windows__step": 1, "vote__n_predictions": 15},
}

#: The paper's ConvTran training settings (the package's default is lr 3e-3, batch 256:
#: the same accuracy, converged 2.4x faster; see ConvTranClassifier):
#: ``ConvTranClassifier(**PAPER_CONVTRAN_TRAINING)``.
PAPER_CONVTRAN_TRAINING = {"lr": 1e-4, "batch_size": 512}

#: The paper's preprocessing grid: Δoffset (ms) and Δstep (samples).
PAPER_OFFSETS_MS = (5, 15, 25, 50, 75, 100)
PAPER_STEPS = (1, 4)
#: The paper's model time per prediction (ms): its estimate Δ_model, and the mean and
#: worst compute time of its published online log.
PAPER_MODEL_TIME_MS = 7.09
PAPER_ONLINE_MEAN_MS, PAPER_ONLINE_MAX_MS = 9.91, 28.34


def check_model(model: str) -> str:
    """The canonical name of a network of :data:`MODELS` (any case, or an alias such as
    ``"GRUClassifier"``: :func:`skcontact.registry.spec`), else ValueError.

    Examples
    --------
    >>> check_model("gru"), check_model("ConvTran")
    ('gru', 'convtran')
    """
    try:
        return registry.spec(model, role="paper").name
    except ValueError:
        raise ValueError(
            f"model must be one of {sorted(MODELS)} (any case), got {model!r}") from None


def paper_pipeline(model: str, **estimator_params) -> ContactClassifier:
    """The paper's best pipeline for ``model``: its network, window geometry and vote.

    Parameters
    ----------
    model : {"gru", "lstm", "convtran"}
        The window-level network (with the paper's best hyperparameters, the network
        classes' defaults).
    **estimator_params
        Set on the network, e.g. ``max_epochs=30, verbose=0``.

    Returns
    -------
    ContactClassifier
        Unfitted; sliding windows and hard voting, as in the paper's best models.
        ``paper_pipeline("convtran")`` is ``ContactClassifier()``'s configuration.

    Examples
    --------
    >>> clf = paper_pipeline("gru", max_epochs=30)
    >>> clf.windows.offset_ms, clf.windows.step, clf.vote.n_predictions
    (50, 4, 15)
    >>> clf.get_params()["estimator__module__hidden_size"]
    40
    """
    model = check_model(model)
    pipeline = ContactClassifier(
        windows=ContactWindows(mode="sliding"),
        estimator=MODELS[model](**estimator_params),
        vote=MajorityVote(kind="hard"),
    )
    return pipeline.set_params(**PAPER_PIPELINES[model])


def paper_grid(offsets_ms=PAPER_OFFSETS_MS, steps=PAPER_STEPS, fixed=True) -> list[dict]:
    """The paper's preprocessing grid as ``ContactClassifier.set_params`` dictionaries.

    Fixed windows at every Δoffset (Δstep does not apply to them), then sliding windows at
    every Δoffset × Δstep: 6 + 12 = 18 configurations for the paper's values.

    Examples
    --------
    >>> grid = paper_grid(offsets_ms=(15,), steps=(1, 4))
    >>> [sorted(p.items()) for p in grid][0]
    [('windows__mode', 'fixed'), ('windows__offset_ms', 15)]
    >>> len(paper_grid())
    18
    """
    grid = []
    if fixed:
        grid += [{"windows__mode": "fixed", "windows__offset_ms": o} for o in offsets_ms]
    grid += [
        {"windows__mode": "sliding", "windows__offset_ms": o, "windows__step": s}
        for s in steps
        for o in offsets_ms
    ]
    return grid
