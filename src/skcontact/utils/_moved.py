"""Where the modules of skcontact 0.1's flat layout went (issue 19), for the deprecated
modules left at the old paths and for model files that name classes by their old path."""

from __future__ import annotations

import importlib
import warnings

_DEEP = "skcontact.classifiers.deep_learning"
_CONV = "skcontact.classifiers.convolution_based"
_ADAPTERS = "skcontact.classifiers.adapters"


def _all(new: str, *names: str) -> dict[str, str]:
    return dict.fromkeys(names, new)


#: old module -> {public name: the module that now exports it}
MOVED = {
    "skcontact.networks": _all(_DEEP, "DEFAULT_TRAIN_SPLIT", "StopEarly", "EpochLog",
                               "resolve_device", "GRUClassifier", "LSTMClassifier",
                               "ConvTranClassifier"),
    "skcontact.modules": _all("skcontact.architectures", "GRUModule", "LSTMModule",
                              "tape_encoding", "RelativeAttention", "ConvTranModule"),
    "skcontact.baselines": {
        "SKTIME_HINT": "skcontact.utils",
        "SktimeClassifier": _ADAPTERS,
        **_all(_CONV, "default_minirocket_head", "FEATURE_CHUNK", "MiniRocketClassifier",
               "MultiRocketClassifier"),
        "SummaryFeatures": "skcontact.classifiers.feature_based",
        **_all("skcontact.registry", "BASELINES", "make_baseline"),
    },
    "skcontact.hydra": _all(_CONV, "KERNEL_LENGTH", "MAX_CHANNELS_PER_GROUP",
                            "hydra_dilations", "default_hydra_head", "HydraClassifier"),
    "skcontact.interop": _all(_ADAPTERS, "AsSktimeClassifier"),
    "skcontact.preprocessing": _all("skcontact.options", "ChannelScaler"),
    "skcontact.augmentation": _all("skcontact.options", "augment_contacts",
                                   "AugmentedClassifier"),
    "skcontact.ensemble": _all("skcontact.options", "SeedEnsemble"),
    "skcontact.persistence": _all("skcontact.deployment", "FORMAT", "FORMAT_VERSION",
                                  "READABLE_VERSIONS", "ModelFileError", "save", "load"),
    "skcontact.export": _all("skcontact.deployment", "probability_module",
                             "export_torchscript", "export_onnx", "TorchBackend",
                             "TorchScriptBackend", "OnnxRuntimeBackend", "EstimatorBackend",
                             "make_backend"),
    "skcontact.streaming": _all("skcontact.deployment", "FLAGS", "COMPUTE_LOG", "Decision",
                                "StreamingClassifier"),
    "skcontact.threads": _all("skcontact.utils", "check_threads", "threads_per_worker",
                              "torch_threads"),
    "skcontact.statistics": _all("skcontact.evaluation.statistics", "BootstrapInterval",
                                 "PairedComparison", "McNemarResult", "bootstrap_accuracy",
                                 "bootstrap_recall", "paired_bootstrap", "mcnemar"),
    "skcontact.plotting": _all("skcontact.evaluation.plotting", "CLASS_COLOURS",
                               "plot_contacts", "plot_confusion_matrix", "plot_preprocessing",
                               "plot_voting"),
}

#: a class's dotted path in files written before the move -> its path now (model files,
#: tuning exports: read by :func:`~skcontact.utils.import_class`)
CLASS_PATH_ALIASES = {
    f"{old}.{name}": f"{new}.{name}"
    for old, names in MOVED.items() for name, new in names.items() if name[0].isupper()
    and not name.isupper()
}


def current_path(path: str) -> str:
    """The path a class has now, for a dotted path a file may hold from before the move.

    Examples
    --------
    >>> current_path("skcontact.modules.ConvTranModule")
    'skcontact.architectures.ConvTranModule'
    >>> current_path("sklearn.dummy.DummyClassifier")
    'sklearn.dummy.DummyClassifier'
    """
    return CLASS_PATH_ALIASES.get(path, path)


def moved_module(old: str):
    """The ``__getattr__`` and ``__dir__`` of a deprecated module left at ``old``: each
    public name it had still resolves, to the same object as at its new place, with a
    DeprecationWarning naming the new path (``import skcontact`` itself stays silent; the
    moved names are not listed by ``dir()``, which tools walk).

    Examples
    --------
    >>> import warnings
    >>> getattr_, _ = moved_module("skcontact.threads")
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     getattr_("torch_threads").__module__
    'skcontact.utils._threads'
    >>> str(caught[0].message).split(";")[0]
    'skcontact.threads.torch_threads moved to skcontact.utils.torch_threads'
    """
    names = MOVED[old]

    def __getattr__(name: str):
        if name not in names:
            raise AttributeError(f"module {old!r} has no attribute {name!r}")
        new = names[name]
        warnings.warn(f"{old}.{name} moved to {new}.{name}; import it from {new} "
                      f"({old} is deprecated and will be removed)",
                      DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(new), name)

    def __dir__() -> list[str]:
        # the module's own names only: tools that walk dir() (doctest collection) must not
        # trigger the warnings
        return sorted(vars(importlib.import_module(old)))

    return __getattr__, __dir__
