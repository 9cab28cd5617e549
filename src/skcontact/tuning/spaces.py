"""Default search spaces over windowing, network and voting, and the paper's configurations.

A search space is a plain ``dict`` mapping a :class:`~skcontact.ContactClassifier`
parameter name (``windows__offset_ms``, ``estimator__module__hidden_size``,
``vote__n_predictions`` ...) to an Optuna distribution. Extend or narrow one with ordinary
dict operations::

    space = {**default_space("gru"), "estimator__batch_size": CategoricalDistribution([64, 256])}
    del space["windows__mode"]          # keep the pipeline's own window mode

The default spaces cover at least the ranges the paper searched (hidden 12–48, layers 1–4,
lr 1e-4–1e-1, dropout 0.1–0.5 for the RNNs; Δoffset 5–100 ms, Δstep 1–4, fixed or sliding
windows; hard or soft voting with N_p 8–15).
"""

from __future__ import annotations

import numpy as np
from optuna.distributions import (
    BaseDistribution,
    CategoricalDistribution,
    FloatDistribution,
    IntDistribution,
)
from scipy import stats

from ..presets import check_model

#: The paper's grid for the recurrent networks (Table: GRU 3 x 40, LSTM 2 x 48 were best).
RNN_SPACE = {
    "estimator__module__hidden_size": IntDistribution(12, 48, step=4),
    "estimator__module__num_layers": IntDistribution(1, 4),
    "estimator__module__dropout": FloatDistribution(0.1, 0.5),
    "estimator__lr": FloatDistribution(1e-4, 1e-1, log=True),
}

#: ConvTran around the paper's best (E = 8, 1 head, FFN 256, dropout 0.2, lr 1e-4,
#: decoupled weight decay 0.2). Every embedding size is a multiple of every head count.
#: The spatial convolution costs ~ E^2: on CPU, E = 32 trains ~16x slower than E = 8
#: (E = 64 took ~50 s per epoch on 1,700 windows on one loaded core), hence E <= 32.
CONVTRAN_SPACE = {
    "estimator__module__emb_size": IntDistribution(8, 32, step=8),
    "estimator__module__num_heads": CategoricalDistribution([1, 2, 4, 8]),
    "estimator__module__dim_ff": CategoricalDistribution([64, 128, 256, 512]),
    "estimator__module__dropout": FloatDistribution(0.1, 0.5),
    "estimator__lr": FloatDistribution(1e-5, 1e-2, log=True),
    "estimator__optimizer__weight_decay": FloatDistribution(1e-3, 0.5, log=True),
}

#: Window geometry at 200 Hz: Δoffset on the 5 ms sample grid, Δstep in samples.
#: (``windows__step`` has no effect on fixed windows.)
WINDOWS_SPACE = {
    "windows__mode": CategoricalDistribution(["sliding", "fixed"]),
    "windows__offset_ms": IntDistribution(5, 100, step=5),
    "windows__step": IntDistribution(1, 4),
}

#: Voting: the paper's N_p range (8–15 predictions, one every 3rd sample).
VOTE_SPACE = {
    "vote__kind": CategoricalDistribution(["hard", "soft"]),
    "vote__n_predictions": IntDistribution(8, 15),
}

_NETWORK_SPACES = {"gru": RNN_SPACE, "lstm": RNN_SPACE, "convtran": CONVTRAN_SPACE}

def default_space(model: str, *, windows: bool = True, vote: bool = True) -> dict:
    """The default joint search space of ``model``: network, windowing and voting.

    Parameters
    ----------
    model : {"gru", "lstm", "convtran"}
        The window-level network.
    windows, vote : bool, default=True
        Include the windowing (:data:`WINDOWS_SPACE`) and voting (:data:`VOTE_SPACE`)
        parameters.

    Returns
    -------
    dict
        ``{parameter name: optuna distribution}``, a new dict the caller may modify.

    Examples
    --------
    >>> space = default_space("gru")
    >>> space["estimator__module__hidden_size"]
    IntDistribution(high=48, log=False, low=12, step=4)
    >>> sorted(default_space("convtran", windows=False, vote=False))[:2]
    ['estimator__lr', 'estimator__module__dim_ff']
    """
    space = dict(_NETWORK_SPACES[check_model(model)])
    if windows:
        space.update(WINDOWS_SPACE)
    if vote:
        space.update(VOTE_SPACE)
    return space


def check_space(space) -> dict:
    """Validate a search space: a non-empty mapping of names to Optuna distributions."""
    if not isinstance(space, dict) or not space:
        raise ValueError(
            "space must be a non-empty dict {parameter name: optuna distribution}, "
            f"got {space!r}"
        )
    for name, distribution in space.items():
        if not isinstance(distribution, BaseDistribution):
            raise ValueError(
                f"space[{name!r}] must be an optuna distribution (IntDistribution, "
                f"FloatDistribution, CategoricalDistribution), got {distribution!r}"
            )
    return space


def suggest(trial, space: dict) -> dict:
    """Draw one value per parameter of ``space`` from an Optuna trial.

    Uses the trial's public ``suggest_*`` methods, so samplers see the ordinary Optuna
    parameters (named as the estimator parameters).

    Parameters
    ----------
    trial : optuna.trial.BaseTrial
    space : dict
        ``{parameter name: optuna distribution}``.

    Returns
    -------
    dict
        ``{parameter name: value}``, ready for ``estimator.set_params(**params)``.

    Examples
    --------
    >>> import optuna
    >>> trial = optuna.trial.FixedTrial({"vote__kind": "soft", "vote__n_predictions": 9})
    >>> suggest(trial, VOTE_SPACE)
    {'vote__kind': 'soft', 'vote__n_predictions': 9}
    """
    params = {}
    for name, distribution in check_space(space).items():
        if isinstance(distribution, CategoricalDistribution):
            params[name] = trial.suggest_categorical(name, distribution.choices)
        elif isinstance(distribution, IntDistribution):
            params[name] = trial.suggest_int(
                name, distribution.low, distribution.high, step=distribution.step,
                log=distribution.log,
            )
        elif isinstance(distribution, FloatDistribution):
            params[name] = trial.suggest_float(
                name, distribution.low, distribution.high, step=distribution.step,
                log=distribution.log,
            )
        else:
            raise ValueError(
                f"space[{name!r}]: unsupported distribution {type(distribution).__name__}"
            )
    return params


def param_grid(space: dict, n_values: int = 3) -> dict:
    """A :class:`~sklearn.model_selection.GridSearchCV` grid over the same space.

    Categorical parameters keep all their choices; numeric ones get ``n_values`` values
    spread over their range (geometrically for log-scaled ones, on the ``step`` grid).

    Parameters
    ----------
    space : dict
        ``{parameter name: optuna distribution}``.
    n_values : int, default=3
        Values per numeric parameter.

    Returns
    -------
    dict
        ``{parameter name: list of values}``.

    Examples
    --------
    >>> param_grid(VOTE_SPACE)
    {'vote__kind': ['hard', 'soft'], 'vote__n_predictions': [8, 12, 15]}
    >>> param_grid({"estimator__lr": RNN_SPACE["estimator__lr"]})
    {'estimator__lr': [0.0001, 0.003162, 0.1]}
    """
    if not isinstance(n_values, int) or n_values < 1:
        raise ValueError(f"n_values must be a positive int, got {n_values!r}")
    grid = {}
    for name, distribution in check_space(space).items():
        if isinstance(distribution, CategoricalDistribution):
            grid[name] = list(distribution.choices)
            continue
        low, high = distribution.low, distribution.high
        spread = np.geomspace if distribution.log else np.linspace
        values = spread(low, high, n_values) if n_values > 1 else np.array([low])
        if distribution.step is not None:
            values = low + np.round((values - low) / distribution.step) * distribution.step
        if isinstance(distribution, IntDistribution):
            grid[name] = sorted({round(float(v)) for v in values})
        else:
            grid[name] = sorted({float(f"{v:.4g}") for v in values})
    return grid


def param_distributions(space: dict) -> dict:
    """:class:`~sklearn.model_selection.RandomizedSearchCV` distributions of the same space.

    Categorical -> list of choices; integers -> the list of their values (drawn uniformly,
    also when log-scaled); floats -> :data:`scipy.stats.uniform` or
    :data:`scipy.stats.loguniform` (stepped floats -> the list of grid values).

    Examples
    --------
    >>> dists = param_distributions(default_space("gru", windows=False))
    >>> dists["vote__kind"], dists["estimator__module__hidden_size"][:3]
    (['hard', 'soft'], [12, 16, 20])
    >>> bool(1e-4 <= dists["estimator__lr"].rvs(random_state=0) <= 1e-1)
    True
    """
    distributions = {}
    for name, distribution in check_space(space).items():
        if isinstance(distribution, CategoricalDistribution):
            distributions[name] = list(distribution.choices)
            continue
        low, high, step = distribution.low, distribution.high, distribution.step
        if isinstance(distribution, IntDistribution):
            distributions[name] = list(range(low, high + 1, step))
        elif step is not None:
            distributions[name] = [float(v) for v in np.arange(low, high + step / 2, step)]
        elif distribution.log:
            distributions[name] = stats.loguniform(low, high)
        else:
            distributions[name] = stats.uniform(low, high - low)
    return distributions
