"""Window classifiers by name: the benchmark baselines and how to build them.

:data:`BASELINES` names the baselines the benchmarks compare the paper's networks with
(a :class:`~sklearn.dummy.DummyClassifier` floor, MiniRocket, MultiRocket, sktime's
classifiers, summary features); :func:`make_baseline` builds one. sktime is imported only
when a baseline that needs it is built.
"""

from __future__ import annotations

from .utils import require_sktime

#: Baselines by name: a one-line description of each (see :func:`make_baseline`).
BASELINES = {
    "dummy": "scikit-learn DummyClassifier(strategy='prior'): the class-prior floor",
    "minirocket": "MiniRocketClassifier: sktime's MiniRocket transform + ridge, fast path",
    "multirocket": "MultiRocketClassifier: sktime's MultiRocket transform + ridge",
    "minirocket-sktime": "sktime RocketClassifier(rocket_transform='minirocket') as is",
    "arsenal": "sktime Arsenal: an ensemble of ROCKET ridge classifiers (probabilities)",
    "knn-dtw": "sktime 1-NN with DTW (Sakoe-Chiba band of 10 %)",
    "summary": "SummaryFeatures + random forest (200 trees): sktime's SummaryClassifier, fast",
    "summary-sktime": "sktime SummaryClassifier as is (slow on many windows)",
    "convtran-sktime": "sktime ConvTranClassifierTorch, set up like ConvTranClassifier",
}


def make_baseline(name: str, *, random_state=None, **params):
    """Build one of the benchmark baselines for the window-level estimator slot.

    Parameters
    ----------
    name : str
        A key of :data:`BASELINES`.
    random_state : int, RandomState or None
        Seed of the baseline (every one of them takes it).
    **params
        Parameters set on the built estimator (``set_params``), e.g.
        ``estimator__num_epochs=50`` for ``"convtran-sktime"``.

    Returns
    -------
    estimator
        A scikit-learn classifier taking ``(n, n_channels, length)`` windows.

    Examples
    --------
    >>> from skcontact.registry import make_baseline
    >>> make_baseline("dummy")
    DummyClassifier()
    >>> make_baseline("dummy", random_state=0)
    DummyClassifier(random_state=0)
    >>> make_baseline("minirocket", random_state=0, n_kernels=840)
    MiniRocketClassifier(n_kernels=840, random_state=0)
    """
    from sklearn.dummy import DummyClassifier
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.pipeline import make_pipeline

    from .classifiers import (
        MiniRocketClassifier,
        MultiRocketClassifier,
        SktimeClassifier,
        SummaryFeatures,
    )

    if name not in BASELINES:
        raise ValueError(f"name must be one of {sorted(BASELINES)}, got {name!r}")
    if name == "dummy":
        estimator = DummyClassifier(strategy="prior", random_state=random_state)
    elif name == "minirocket":
        estimator = MiniRocketClassifier(random_state=random_state)
    elif name == "multirocket":
        estimator = MultiRocketClassifier(random_state=random_state)
    elif name == "summary":
        estimator = make_pipeline(
            SummaryFeatures(), RandomForestClassifier(n_estimators=200, random_state=random_state)
        )
    else:
        estimator = SktimeClassifier(_sktime_baseline(name), random_state=random_state,
                                     has_proba=True if name == "convtran-sktime" else None)
    return estimator.set_params(**params)


def _sktime_baseline(name: str):
    require_sktime(f"the {name!r} baseline")
    if name == "minirocket-sktime":
        from sktime.classification.kernel_based import RocketClassifier

        return RocketClassifier(rocket_transform="minirocket")
    if name == "arsenal":
        from sktime.classification.kernel_based import Arsenal

        return Arsenal(num_kernels=1000, n_estimators=10, rocket_transform="minirocket")
    if name == "knn-dtw":
        from sktime.classification.distance_based import KNeighborsTimeSeriesClassifier

        return KNeighborsTimeSeriesClassifier(
            n_neighbors=1, distance="dtw", distance_params={"window": 0.1}
        )
    if name == "summary-sktime":
        from sklearn.ensemble import RandomForestClassifier
        from sktime.classification.feature_based import SummaryClassifier

        return SummaryClassifier(estimator=RandomForestClassifier(n_estimators=200))
    from sktime.classification.deep_learning.convtran import ConvTranClassifierTorch

    # the paper's ConvTran set-up, as far as sktime's class can express it (no gradient
    # clipping, no early stopping: a fixed number of epochs, no learning-rate schedule)
    return ConvTranClassifierTorch(
        emb_size=8, num_heads=1, dim_ff=256, dropout=0.2, num_epochs=100, batch_size=512,
        optimizer="RAdam", optimizer_kwargs={"weight_decay": 0.2,
                                             "decoupled_weight_decay": True},
        callbacks=None, lr=1e-4, random_state=None,
    )
