"""Weights a network's training starts from: fine-tuning through ``init_from``.

A network of the package (:class:`~skcontact.classifiers.deep_learning.TimeSeriesNet`)
given ``init_from`` starts each fit that initialises it from those weights instead of a
random draw. ``init_from`` is a path to a model file (:func:`skcontact.save`) or a
:class:`PretrainedWeights` — never the fitted network itself: scikit-learn's ``clone``
(which ``Pipeline``, ``GridSearchCV`` and :class:`~skcontact.ContactClassifier` call)
re-creates an estimator-valued parameter unfitted, while a path or this plain holder is
copied as it is.

The package ships one pretrained model (:func:`pretrained_path`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ...deployment import load

#: The pretrained models shipped in the package: name -> (file, what it is).
PRETRAINED_MODELS = {
    "convtran-prefix100": (
        "convtran_prefix100_generated680.skc",
        "ConvTranClassifier (10,498 parameters) on the whole prefix, deciding 100 ms after "
        "the onset (skcontact.presets.decide_at(100, ..., prefix=True): one window of 21 "
        "channels x 60 samples, classes aluminium / human / pvc), pretrained on the 680 "
        "recordings (2,031 contacts) of the generated 'scaling' plan (nominal simulated "
        "Panda), under the benchmarks' training protocol (early stopping, patience 20)",
    ),
}


def pretrained_path(name: str = "convtran-prefix100") -> str:
    """The path of a pretrained model shipped with the package, for ``init_from`` or
    :func:`skcontact.load`.

    Parameters
    ----------
    name : str, default="convtran-prefix100"
        A key of :data:`PRETRAINED_MODELS`.

    Returns
    -------
    str
        The file's path (a string, so that a model file saved after fine-tuning can
        store it as ``init_from``).

    Raises
    ------
    ValueError
        If ``name`` is not a shipped model.

    Examples
    --------
    >>> import skcontact
    >>> model = skcontact.load(pretrained_path())
    >>> model.classes_.tolist(), model.estimator_.input_shape_
    (['aluminium', 'human', 'pvc'], (21, 60))
    """
    if name not in PRETRAINED_MODELS:
        raise ValueError(f"name must be one of {sorted(PRETRAINED_MODELS)}, got {name!r}")
    data = resources.files("skcontact.classifiers.deep_learning") / "data"
    return str(data / PRETRAINED_MODELS[name][0])


def network_of(model):
    """The one fitted network inside ``model``: the network itself, a contact classifier's
    ``estimator_``, an ``AugmentedClassifier``'s ``classifier_`` or a ``Pipeline``'s last
    step, followed down.

    Raises
    ------
    TypeError
        If ``model`` holds no fitted network (or several, as a seed ensemble does).

    Examples
    --------
    >>> import skcontact
    >>> network_of(skcontact.load(pretrained_path())).module_.head.out_features
    3
    """
    if hasattr(model, "module_") and hasattr(model, "input_shape_"):
        return model
    inner = model.steps[-1][1] if hasattr(model, "steps") else None
    for name in ("estimator_", "classifier_"):
        inner = getattr(model, name, None) if inner is None else inner
    if inner is None:
        raise TypeError(
            f"init_from: a {type(model).__name__} holds no fitted network of skcontact "
            "(expected a fitted network, or a contact classifier or Pipeline ending with one)"
        )
    return network_of(inner)


@dataclass(frozen=True, eq=False, slots=True)
class PretrainedWeights:
    """A fitted network's weights (its module's ``state_dict`` as arrays), its module
    class, input shape and classes: a value for ``init_from`` that ``clone`` copies.

    For weights held in memory (e.g. a network just fitted); a model fine-tuned from them
    has no pickle-free file (:func:`skcontact.save` refuses it, naming ``init_from``):
    pass the path of a model file where the fine-tuned model is to be saved.

    Parameters
    ----------
    arrays : dict of str to ndarray
        The module's ``state_dict``.
    module : str
        The module's class name (e.g. ``"ConvTranModule"``).
    input_shape : tuple of int
        ``(n_channels, n_timepoints)`` the network was fitted on.
    classes : ndarray
        The network's classes (inside a contact classifier: the class indices).
    source : str, default=""
        Where the weights came from (for messages).
    n_parameters : int or None, default=None
        Trainable values in the weights (buffers such as batch-norm statistics
        excluded), where known.

    Examples
    --------
    >>> import skcontact
    >>> weights = PretrainedWeights.read(pretrained_path())
    >>> weights.module, weights.input_shape, weights.n_parameters
    ('ConvTranModule', (21, 60), 10498)
    """

    arrays: dict
    module: str
    input_shape: tuple
    classes: np.ndarray
    source: str = ""
    n_parameters: int | None = None

    @classmethod
    def of(cls, model, source: str = "") -> PretrainedWeights:
        """The weights of the fitted network in ``model`` (see :func:`network_of`)."""
        net = network_of(model)
        arrays = {k: v.detach().cpu().numpy().copy() for k, v in net.module_.state_dict().items()}
        return cls(arrays, type(net.module_).__name__,
                   tuple(int(n) for n in net.input_shape_), np.asarray(net.classes_),
                   source or f"a fitted {type(model).__name__}",
                   int(sum(p.numel() for p in net.module_.parameters())))

    @classmethod
    def read(cls, path) -> PretrainedWeights:
        """The weights of the network in the model file ``path`` (:func:`skcontact.load`)."""
        return cls.of(load(path), source=str(path))

    def check_fits(self, net) -> None:
        """Raise ValueError, naming ``init_from``, unless ``net`` (initialised for this fit)
        has the same module class, input shape, classes and weight shapes."""
        where = f"init_from ({self.source})"
        module = type(net.module_).__name__
        if module != self.module:
            raise ValueError(f"{where} holds the weights of a {self.module}, but this "
                             f"{type(net).__name__}'s module is a {module}")
        shape = tuple(int(n) for n in net.input_shape_)
        if shape != self.input_shape:
            raise ValueError(
                f"{where} was fitted on series of {self.input_shape[0]} channels x "
                f"{self.input_shape[1]} time points, this fit's are {shape[0]} x {shape[1]}: "
                "fine-tune on the same channels and window length (the same ContactWindows)")
        classes = np.asarray(net.classes_)
        if classes.tolist() != self.classes.tolist():
            raise ValueError(
                f"{where} was fitted on the classes {self.classes.tolist()}, this fit's are "
                f"{classes.tolist()}: fine-tune on contacts of every pretrained class (or "
                "pass classes=)")
        own = net.module_.state_dict()
        for key, value in own.items():
            theirs = self.arrays.get(key)
            if theirs is None or tuple(theirs.shape) != tuple(value.shape):
                got = "absent" if theirs is None else f"of shape {tuple(theirs.shape)}"
                raise ValueError(
                    f"{where}: weight {key!r} is {got}, this network's is of shape "
                    f"{tuple(value.shape)}: its module__* hyperparameters differ from the "
                    "pretrained network's")

    def load_into(self, net) -> None:
        """Check (:meth:`check_fits`) and copy the weights into ``net.module_``."""
        import torch

        self.check_fits(net)
        device = next(net.module_.parameters()).device
        net.module_.load_state_dict(
            {k: torch.as_tensor(np.asarray(v)).to(device) for k, v in self.arrays.items()})


def as_weights(init_from) -> PretrainedWeights:
    """``init_from`` as :class:`PretrainedWeights`: read from the model file a path names,
    or the holder itself.

    Raises
    ------
    TypeError
        For an estimator (which ``clone`` would re-create unfitted) or another kind of
        value, saying what to pass instead.
    FileNotFoundError
        If the path names no file.

    Examples
    --------
    >>> as_weights(pretrained_path()).input_shape
    (21, 60)
    """
    if isinstance(init_from, PretrainedWeights):
        return init_from
    if isinstance(init_from, (str, os.PathLike)):
        if not Path(init_from).is_file():
            raise FileNotFoundError(f"init_from: no model file at {str(init_from)!r}")
        return PretrainedWeights.read(init_from)
    if hasattr(init_from, "get_params"):
        raise TypeError(
            f"init_from is a {type(init_from).__name__} (an estimator): scikit-learn's clone "
            "re-creates estimator parameters unfitted, so pass the path of its model file "
            "(skcontact.save) or PretrainedWeights.of(fitted_model) instead")
    raise TypeError(
        "init_from must be None, the path of a model file or a PretrainedWeights, got a "
        f"{type(init_from).__name__}")
