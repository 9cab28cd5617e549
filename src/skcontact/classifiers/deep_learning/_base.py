"""The skorch base of the package's networks.

:class:`TimeSeriesNet` is the :class:`skorch.NeuralNetClassifier` subclass the networks
(:class:`~skcontact.classifiers.deep_learning.GRUClassifier`, ``LSTMClassifier``,
``ConvTranClassifier``) derive from: every skorch feature (callbacks, history,
``warm_start``, ``partial_fit``, ``device``, ``set_params(callbacks__...)``) works, and in
addition they

* take float arrays ``(n_samples, n_channels, n_timepoints)`` (2-D input is read as
  univariate series) and infer channels, length and classes at ``fit``;
* take labels of any type (strings included) and predict them back;
* list their module hyperparameters (``module__hidden_size``, ``module__emb_size``, ...)
  in ``get_params`` so that searches can tune them;
* stop early on the validation loss and restore the best weights (``patience``);
* train reproducibly for an integer ``random_state``;
* train and predict on whole batches of the window array (:mod:`._data`).

Their callbacks are in :mod:`._callbacks`, the device they resolve in :mod:`._device`.
"""

from __future__ import annotations

import contextlib
import copy
import inspect
import warnings

import numpy as np
import torch
from sklearn.utils.validation import check_is_fitted
from skorch import NeuralNet, NeuralNetClassifier
from skorch.callbacks import EpochScoring, GradientNormClipping
from skorch.dataset import Dataset, ValidSplit
from torch.utils.data import DataLoader

from ...utils import (
    MODEL_CODEC,
    WindowClassifierMixin,
    check_labels,
    check_like_fit,
    check_series,
    check_two_classes,
    seed_from,
    seeded,
    skorch_validation_split,
)
from ._callbacks import EpochLog, StopEarly, encoded_accuracy
from ._data import WindowDataset, as_tensor, batch_loader
from ._device import resolve_device
from ._pretrained import as_weights

#: Default early-stopping validation split of a standalone network: 10 % of the samples,
#: stratified. (ContactClassifier replaces it with a split by contact.)
DEFAULT_TRAIN_SPLIT = ValidSplit(0.1, stratified=True)
#: Fewest optimizer steps per epoch a fit goes without a warning: at the default batch
#: sizes (256, 128) a few hundred samples — one window per contact on the whole prefix —
#: made one or two, and the networks learned nothing.
MIN_STEPS_PER_EPOCH = 4
#: Windows per forward pass of a network's ``predict_proba``: the activations of one
#: chunk stay in the processor's caches (ConvTran's attention weights grow with the
#: window's length squared). On 21 x 60 windows, one thread, 128 took less CPU than 1024
#: for all three networks (ConvTran's module 1.3-1.7x less, its predict_proba of 900
#: windows 1.1x; GRU and LSTM 1.1x), the probabilities the same.
PREDICT_CHUNK = 128
#: The values of a network's ``trainable``: which weights a fit trains.
TRAINABLE = ("all", "head")


class TimeSeriesNet(WindowClassifierMixin, NeuralNetClassifier):
    """The skorch base of the package's networks (see the module docstring): derive a
    network from it with its module's hyperparameters as ``module__*`` arguments.

    Parameters
    ----------
    module : type of torch.nn.Module
        Takes ``n_channels`` and ``n_classes`` (set at fit) and maps
        ``(batch, n_channels, n_timepoints)`` to logits ``(batch, n_classes)``.
    criterion, train_split, patience, gradient_clip, random_state, mixed_precision
        As for the networks (:data:`NETWORK_PARAMETERS_DOC`).
    init_from, trainable
        As for the networks (:data:`NETWORK_PARAMETERS_DOC`).

    Examples
    --------
    >>> import numpy as np
    >>> from skcontact.architectures import GRUModule
    >>> net = TimeSeriesNet(GRUModule, module__hidden_size=4, module__num_layers=1,
    ...                     max_epochs=2, verbose=0, random_state=0)
    >>> X = np.random.default_rng(0).normal(size=(20, 2, 10)).astype("float32")
    >>> net.fit(X, np.tile(["a", "b"], 10)).predict(X[:3]).shape
    (3,)
    """

    def __init__(
        self,
        module,
        *,
        criterion=torch.nn.CrossEntropyLoss,
        train_split=DEFAULT_TRAIN_SPLIT,
        patience=20,
        gradient_clip=None,
        random_state=None,
        mixed_precision=False,
        init_from=None,
        trainable="all",
        iterator_train__shuffle=True,
        **kwargs,
    ):
        super().__init__(
            module,
            criterion=criterion,
            train_split=train_split,
            iterator_train__shuffle=iterator_train__shuffle,
            **kwargs,
        )
        self.patience = patience
        self.gradient_clip = gradient_clip
        self.random_state = random_state
        self.mixed_precision = mixed_precision
        self.init_from = init_from
        self.trainable = trainable

    def uses_validation_split(self) -> bool:
        """True: the net stops early on a validation split and takes the full list of
        labels for it (see :func:`skcontact.utils.uses_validation_split`); give it both
        with :meth:`validation_split`.

        Examples
        --------
        >>> from skcontact import ConvTranClassifier
        >>> ConvTranClassifier().uses_validation_split()
        True
        """
        return True

    def validation_split(self, X_valid, y_valid, *, classes):
        """A context manager inside which fits take their labels from ``classes`` and stop
        early on the validation windows ``(X_valid, y_valid)`` instead of the net's own
        ``train_split`` (restored after the block); ``X_valid=None``: no validation,
        ``train_split=None`` (training for ``max_epochs``). ``classes`` (and a
        ``train_split=None``) stay set: they describe the fitted net.

        :class:`~skcontact.ContactClassifier` hands its held-out contacts over this way
        (:func:`skcontact.utils.validation_split`); a skorch net of another class gets
        the same from :func:`skcontact.utils.skorch_validation_split`.

        Parameters
        ----------
        X_valid : array-like of shape (n_valid, n_channels, n_timepoints) or None
        y_valid : array-like of shape (n_valid,) or None
            Labels among ``classes``.
        classes : sequence
            Every label a fit may see (also one that only the validation windows hold).

        Examples
        --------
        >>> import numpy as np
        >>> from skcontact import GRUClassifier
        >>> X = np.random.default_rng(0).normal(size=(20, 2, 8)).astype("float32")
        >>> net = GRUClassifier(module__hidden_size=4, max_epochs=2, batch_size=4, verbose=0)
        >>> with net.validation_split(X[:6], np.arange(6) % 2, classes=[0, 1]):
        ...     net = net.fit(X[6:], np.arange(14) % 2)
        >>> "valid_loss" in net.history[-1], net.train_split is DEFAULT_TRAIN_SPLIT
        (True, True)
        """
        return skorch_validation_split(self, X_valid, y_valid, classes=classes)

    # -- device -------------------------------------------------------------------------
    @contextlib.contextmanager
    def on_device(self):
        """Inside the block ``device="auto"`` is the device it resolves to
        (:func:`resolve_device`), for skorch's code that reads ``self.device``; the
        parameter itself stays ``"auto"`` (``get_params``, ``clone``, model files)."""
        requested = self.device
        resolved = resolve_device(requested)
        if resolved is requested:
            yield resolved
            return
        self.device = resolved
        try:
            yield resolved
        finally:
            self.device = requested

    def initialize(self):
        """skorch's ``initialize``, on the resolved device."""
        if not isinstance(self.mixed_precision, (bool, np.bool_)):
            raise ValueError(
                f"mixed_precision must be True or False, got {self.mixed_precision!r}")
        with self.on_device():
            return super().initialize()

    def initialize_for(self, input_shape, classes, n_features_in=None):
        """Initialise an untrained net for series of ``input_shape`` (n_channels,
        n_timepoints) and these ``classes``, as ``fit`` would before its first epoch —
        e.g. to load saved weights into it (:func:`skcontact.load`).

        Returns
        -------
        self

        Examples
        --------
        >>> from skcontact import GRUClassifier
        >>> net = GRUClassifier(module__hidden_size=4).initialize_for((3, 20), ["a", "b"])
        >>> net.module_.head.out_features, net.classes_.tolist()
        (2, ['a', 'b'])
        """
        self.input_shape_ = tuple(int(n) for n in input_shape)
        self.n_features_in_ = int(self.input_shape_[0] if n_features_in is None
                                  else n_features_in)
        self.classes_inferred_ = np.asarray(classes)
        check_two_classes(self.classes_inferred_)
        return self.initialize()

    def infer(self, x, **fit_params):
        """The module's forward pass; with ``mixed_precision`` on a CUDA device, under
        bfloat16 autocast (logits returned as float32). On the CPU it has no effect."""
        if not (self.mixed_precision and str(self.device).startswith("cuda")):
            return super().infer(x, **fit_params)
        with torch.autocast("cuda", dtype=torch.bfloat16):
            return super().infer(x, **fit_params).float()

    # -- callbacks ----------------------------------------------------------------------
    def get_params(self, deep=True, **kwargs):
        """skorch's parameters, with the callback settings that ``set_params`` made.

        skorch reports its default callbacks as new objects with default settings on every
        call, even after ``set_params(callbacks__print_log__floatfmt=...)`` or
        ``set_params(callbacks__valid_acc=obj)``: ``set_params(**get_params())`` then did
        not round trip (sktime's ``test_set_params``). The values set are reported (a
        callback set as an object: its own parameters too).
        """
        params = super().get_params(deep=deep, **kwargs)
        if not deep:
            return params
        configured = {key: value for key, value in vars(self).items()
                      if key.startswith("callbacks__")}
        for key, callback in configured.items():
            if key.count("__") == 1 and callback is not None:
                params.update({f"{key}__{name}": value
                               for name, value in callback.get_params().items()})
        params.update(configured)
        return params

    def _get_param_names(self):
        # skorch lists its private ``_params_to_validate``; parameters are public names
        return [name for name in super()._get_param_names() if not name.startswith("_")]

    @property
    def _default_callbacks(self):
        replacements = {
            "valid_acc": EpochScoring(encoded_accuracy, name="valid_acc",
                                      lower_is_better=False),
            "print_log": EpochLog(),
        }
        callbacks = [(name, replacements.get(name, callback))
                     for name, callback in super()._default_callbacks]
        if self.patience is not None and self.train_split is not None:
            callbacks.append(
                ("early_stopping", StopEarly(
                    monitor="valid_loss", patience=self.patience, load_best=True
                ))
            )
        if self.gradient_clip is not None:
            callbacks.append(
                ("gradient_clip", GradientNormClipping(gradient_clip_value=self.gradient_clip))
            )
        return callbacks

    # -- input handling -----------------------------------------------------------------
    def _check_X(self, X, *, reset: bool) -> np.ndarray:
        if reset:
            X3, n_features, _ = check_series(X)
            self.n_features_in_ = int(n_features)
            self.input_shape_ = tuple(X3.shape[1:])
        else:
            check_is_fitted(self, "input_shape_")
            X3, _, _ = check_like_fit(self, X, shape=True)
        # torch cannot wrap read-only arrays (e.g. zero-copy window views) nor arrays with
        # negative strides (e.g. X[:, :, ::-1]): copy those
        copy = not X3.flags.writeable or any(stride < 0 for stride in X3.strides)
        return X3.astype(np.float32, copy=copy)

    def _encode_y(self, y, n_samples: int, *, reset: bool) -> np.ndarray:
        y = check_labels(y, n_samples)
        if reset:
            classes = np.asarray(self.classes) if self.classes is not None else np.unique(y)
            if self.classes is None:
                check_two_classes(classes)
            self.classes_inferred_ = classes
        classes = self.classes_
        order = np.argsort(classes, kind="stable")
        position = np.searchsorted(classes, y, sorter=order)
        position = np.clip(position, 0, len(classes) - 1)
        codes = order[position]
        unknown = classes[codes] != y
        if np.any(unknown):
            raise ValueError(
                f"y contains labels {np.unique(y[unknown]).tolist()} not among the classes "
                f"{classes.tolist()} of {type(self).__name__}"
            )
        return codes.astype(np.int64)

    def _check_fit_params(self, fit_params):
        """Extra fit arrays reach the module's forward: refuse those it does not take."""
        if not fit_params:
            return
        module_class = (
            type(self.module) if isinstance(self.module, torch.nn.Module) else self.module
        )
        accepted = inspect.signature(module_class.forward).parameters
        takes_any = any(p.kind is p.VAR_KEYWORD for p in accepted.values())
        unknown = sorted(k for k in fit_params if not takes_any and k not in accepted)
        if unknown:
            raise TypeError(
                f"{type(self).__name__}.fit got fit parameters {unknown} that "
                f"{module_class.__name__}.forward does not take (sample_weight is not supported)"
            )

    def check_data(self, X, y):
        """Input was validated and labels were encoded by fit/partial_fit already."""

    def get_dataset(self, X, y=None):
        """A dataset of ``X`` (and ``y``) whose batches are gathered whole (see
        :meth:`get_iterator`); numpy arrays are shared with torch, not copied."""
        if (isinstance(X, np.ndarray) and (y is None or isinstance(y, np.ndarray))
                and self.dataset is Dataset and not self.get_params_for("dataset")):
            return WindowDataset(X, y)
        return super().get_dataset(X, y)

    def get_iterator(self, dataset, training=False):
        """skorch's iterator, but over whole batches: a shuffled batch is one gather of the
        window tensor, a sequential one a view.

        ``iterator_train__shuffle``/``drop_last``/``generator``, the other DataLoader
        parameters and the random stream (``random_state``) act as in skorch's own
        DataLoader, and the batches are the same ones. skorch's per-sample iteration is used
        instead for datasets of other kinds, another ``iterator_train``/``iterator_valid``
        class, or a user-set sampler, batch_sampler or collate_fn.
        """
        name = "iterator_train" if training else "iterator_valid"
        loader = None
        if getattr(self, name) is DataLoader:
            loader = batch_loader(dataset, self.batch_size, self.get_params_for(name))
        return loader if loader is not None else super().get_iterator(dataset, training=training)

    def initialize_module(self):
        """Build the module with the channels, length and classes seen at ``fit``."""
        kwargs = self.get_params_for("module")
        module_class = (
            type(self.module) if isinstance(self.module, torch.nn.Module) else self.module
        )
        accepted = inspect.signature(module_class).parameters
        n_channels, n_timepoints = self.input_shape_
        inferred = {
            "n_channels": n_channels,
            "n_timepoints": n_timepoints,
            "n_classes": len(self.classes_),
        }
        kwargs.update({k: v for k, v in inferred.items() if k in accepted})
        self.module_ = self.initialized_instance(self.module, kwargs)
        return self

    # -- training and prediction --------------------------------------------------------
    def fit(self, X, y, **fit_params):
        """Initialise (unless ``warm_start``) and train on series ``X`` with labels ``y``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_channels, n_timepoints)
        y : array-like of shape (n_samples,)
            Class labels of any type.
        **fit_params
            Passed to skorch (extra arrays reach the module's ``forward``).

        Returns
        -------
        self

        Raises
        ------
        ValueError
            If ``X`` is not a finite, non-empty 2-D/3-D numeric array (see
            :func:`~skcontact.utils.check_series`), ``y`` does not hold one label per
            sample or holds a single class, or (``warm_start``) the series differ in shape
            from the first fit's.
        TypeError
            If ``X`` holds non-numbers, or a fit parameter is not taken by the module.
        KeyboardInterrupt
            Re-raised after skorch's end-of-training callbacks when training is
            interrupted (skorch itself would swallow it). The net stays usable with the
            weights reached so far, the best epoch's under early stopping, and
            ``interrupted_`` is True.
        """
        self._check_fit_params(fit_params)
        reset = not self.warm_start or not self.initialized_
        X = self._check_X(X, reset=reset)
        y = self._encode_y(y, len(X), reset=reset)
        self._train(X, y, reset, **fit_params)
        return self

    def partial_fit(self, X, y=None, classes=None, **fit_params):
        """Train further for ``max_epochs`` on ``X``, ``y`` (initialising on first call)."""
        self._check_fit_params(fit_params)
        reset = not self.initialized_
        X = self._check_X(X, reset=reset)
        y = self._encode_y(y, len(X), reset=reset)
        self._train(X, y, reset, classes=classes, **fit_params)
        return self

    def fit_loop(self, X, y=None, **fit_params):
        """skorch's training loop; a KeyboardInterrupt is noted, then passed to skorch.

        skorch catches KeyboardInterrupt in ``partial_fit``, runs its ``on_train_end``
        callbacks (early stopping restores the best weights) and returns as if training
        had finished; :meth:`fit` and :meth:`partial_fit` raise it again, so that an
        interrupted fit never looks like a finished one. Early stopping
        (:class:`StopEarly`) stops training by raising KeyboardInterrupt too, and notes it
        on the net (``stopped_early_``): that one is a normal end of training.
        """
        try:
            return super().fit_loop(X, y, **fit_params)
        except KeyboardInterrupt:
            self.interrupted_ = not getattr(self, "stopped_early_", False)
            raise

    def _train(self, X, y, reset: bool, **fit_params) -> None:
        """Initialise if ``reset``, train, and re-raise an interrupt once skorch is done."""
        self._warn_few_steps(len(X))
        self.interrupted_ = False
        with seeded(seed_from(self.random_state, self._epochs_done(reset))), self.on_device():
            if reset:
                self._check_trainable()
                self.initialize()
                self._start_from_pretrained()
                self._freeze_all_but_trained()
            NeuralNet.partial_fit(self, X, y, **fit_params)
        if self.interrupted_:
            raise KeyboardInterrupt(
                f"{type(self).__name__} training interrupted after {len(self.history_)} "
                "epoch(s); the net is usable and holds the weights skorch's callbacks left "
                "(the best epoch's with early stopping), see interrupted_"
            )

    def _warn_few_steps(self, n_samples: int) -> None:
        """Warn when an epoch would be fewer than :data:`MIN_STEPS_PER_EPOCH` steps."""
        batch_size = self.batch_size
        if batch_size == -1 or batch_size is None:  # the whole set per step: deliberate
            return
        steps = -(-n_samples // max(int(batch_size), 1))
        limit = max(n_samples // MIN_STEPS_PER_EPOCH, 1)
        if steps < MIN_STEPS_PER_EPOCH:
            warnings.warn(
                f"{type(self).__name__}: {n_samples} training samples with batch_size="
                f"{batch_size} make {steps} optimizer step(s) per epoch, so the net learns "
                "little per epoch and early stopping may end a fit that learned nothing "
                "(on the whole prefix, one window per contact, this is the usual case); "
                f"pass a batch_size of at most {limit} (e.g. {min(32, limit)})",
                UserWarning, stacklevel=4,
            )

    def _start_from_pretrained(self) -> None:
        """Copy ``init_from``'s weights into the module just initialised (if set)."""
        if self.init_from is not None:
            as_weights(self.init_from).load_into(self)

    def _check_trainable(self) -> None:
        if self.trainable not in TRAINABLE:
            raise ValueError(f"trainable must be one of {TRAINABLE}, got {self.trainable!r}")

    def _freeze_all_but_trained(self) -> None:
        """With ``trainable="head"``, every weight outside the module's ``head`` stops
        taking gradients (the optimiser then leaves it as initialised or pretrained)."""
        if self.trainable == "all":
            return
        if not isinstance(getattr(self.module_, "head", None), torch.nn.Module):
            raise ValueError(
                f'trainable="head" needs a module with a head layer (module_.head), but '
                f"{type(self.module_).__name__} has none: train it with trainable=\"all\"")
        for name, weight in self.module_.named_parameters():
            weight.requires_grad_(name.startswith("head."))

    def _epochs_done(self, reset: bool) -> int:
        return 0 if reset or self.history_ is None else len(self.history_)

    def predict_proba(self, X):
        """Class probabilities, shape (n_samples, n_classes), columns in ``classes_`` order.

        The module in eval mode under :func:`torch.inference_mode`, on
        :data:`PREDICT_CHUNK` windows per forward pass (skorch's ``predict_proba`` takes
        ``batch_size`` ones, with autograd's bookkeeping; the two agree to float32
        rounding, within 1e-5 absolute: a batch's size may change the order of a sum).
        A torch ``Dataset`` (skorch's own validation data) goes through skorch's.
        """
        if isinstance(X, torch.utils.data.Dataset):
            with self.on_device():
                return super().predict_proba(X)
        x = as_tensor(self._check_X(X, reset=False))
        self.check_is_fitted()
        nonlinearity = self._get_predict_nonlinearity()
        with self.on_device() as device, torch.inference_mode():
            self._set_training(False)
            return np.concatenate([
                nonlinearity(self.infer(x[i : i + PREDICT_CHUNK].to(device))).cpu().numpy()
                for i in range(0, len(x), PREDICT_CHUNK)])

    def predict(self, X):
        """Most probable class label per sample (ties: first in ``classes_``)."""
        proba = self.predict_proba(X)
        return self.classes_[proba.argmax(axis=1)]

    # -- the deployment contract (docs/architecture.md) -------------------------------
    def inference_module(self) -> torch.nn.Module:
        """A copy of the fitted module followed by the softmax of :meth:`predict_proba`,
        in eval mode, on the CPU: float32 ``(batch, n_channels, n_timepoints)`` ->
        ``(batch, n_classes)`` probabilities in ``classes_`` order.

        Examples
        --------
        >>> import numpy as np, torch
        >>> from skcontact import GRUClassifier
        >>> X = np.random.default_rng(0).normal(size=(20, 2, 8)).astype("float32")
        >>> net = GRUClassifier(module__hidden_size=4, max_epochs=1, verbose=0).fit(
        ...     X, np.arange(20) % 2)
        >>> with torch.no_grad():
        ...     p = net.inference_module()(torch.from_numpy(X)).numpy()
        >>> bool(np.allclose(p, net.predict_proba(X), atol=1e-6))
        True
        """
        check_is_fitted(self, "module_")
        return _Probabilities(copy.deepcopy(self.module_)).to("cpu").eval()

    def fitted_state(self) -> tuple[dict, dict]:
        """The fitted net as JSON data (classes, input shape, channels, the per-epoch
        scalars of the history) and arrays (the module's ``state_dict``), no pickle.

        Examples
        --------
        >>> import numpy as np
        >>> from sklearn.base import clone
        >>> from skcontact import GRUClassifier
        >>> X = np.random.default_rng(0).normal(size=(20, 2, 8)).astype("float32")
        >>> net = GRUClassifier(module__hidden_size=4, max_epochs=2, verbose=0).fit(
        ...     X, np.arange(20) % 2)
        >>> meta, arrays = net.fitted_state()
        >>> meta["input_shape_"], len(meta["history"])
        ([2, 8], 2)
        >>> copy = clone(net).restore_fitted_state(meta, arrays)
        >>> bool(np.array_equal(copy.predict_proba(X), net.predict_proba(X)))
        True
        """
        check_is_fitted(self, "module_")
        meta = {
            "classes_": MODEL_CODEC.array(self.classes_),
            "input_shape_": [int(n) for n in self.input_shape_],
            "n_features_in_": int(self.n_features_in_),
            "history": [
                {k: v for k, v in epoch.items()
                 if k != "batches" and isinstance(v, (bool, int, float, str))}
                for epoch in self.history_ or []
            ],
        }
        arrays = {k: v.detach().cpu().numpy() for k, v in self.module_.state_dict().items()}
        return meta, arrays

    def restore_fitted_state(self, meta: dict, arrays: dict):
        """Make this (unfitted) net the one :meth:`fitted_state` described: initialised for
        its input shape and classes, the weights loaded, the history replayed. A net saved
        for a CUDA device loads on the CPU (with a warning) where there is none.

        Returns
        -------
        self
        """
        if str(resolve_device(self.device)).startswith("cuda") and not torch.cuda.is_available():
            warnings.warn(
                f"the model was saved for device={self.device!r}, which this machine does "
                "not have: loaded on the CPU (device='cpu')", UserWarning, stacklevel=2,
            )
            self.set_params(device="cpu")
        self.initialize_for(meta["input_shape_"], MODEL_CODEC.unarray(meta["classes_"]),
                            meta["n_features_in_"])
        device = resolve_device(self.device)
        self.module_.load_state_dict(
            {k: torch.as_tensor(np.asarray(v)).to(device) for k, v in arrays.items()})
        for epoch in meta["history"]:
            self.history_.new_epoch()
            for key, value in epoch.items():
                self.history_.record(key, value)
        return self


class _Probabilities(torch.nn.Module):
    """A network's module followed by the softmax that ``predict_proba`` applies."""

    def __init__(self, module):
        super().__init__()
        self.module = module

    def forward(self, x):
        return torch.softmax(self.module(x), dim=-1)


#: The parameters every network of the package documents (appended to their docstrings).
NETWORK_PARAMETERS_DOC = """
    batch_size
        Samples per optimizer step (-1: all). A fit whose epoch would be fewer than
        :data:`MIN_STEPS_PER_EPOCH` steps warns and names a batch size that is not (a few
        hundred contacts with one window each, at the default, are one step per epoch).
    patience : int or None
        Early stopping on the validation loss with the best weights restored at the end;
        None (or ``train_split=None``) trains for ``max_epochs``.
    gradient_clip : float or None
        Clip the gradient norm to this value.
    random_state : int, RandomState or None
        Seeds weight initialisation, shuffling, dropout and the validation split.
    **kwargs
        Any other parameter of skorch's :class:`skorch.NeuralNetClassifier`: ``module``,
        ``criterion`` (cross-entropy on logits), ``train_split`` (default: a stratified
        10 % validation split of the samples; :class:`~skcontact.ContactClassifier`
        replaces it by a split by contact), ``callbacks``, ``verbose`` (1, the default,
        prints a table of the losses per epoch, coloured on a terminal only; 0 prints
        nothing), ``device`` (``"cpu"``; ``"cuda"``, or ``"auto"``: CUDA when available),
        ``warm_start`` (keep training the fitted weights on the next ``fit``),
        ``classes``, ``iterator_train__shuffle`` (True) ...
    mixed_precision : bool, default=False
        On a CUDA device, run the forward passes under bfloat16 autocast (faster on
        recent GPUs; the weights stay float32). No effect on the CPU.
    init_from : str, path-like, PretrainedWeights or None, default=None
        Fine-tuning: every ``fit`` that initialises the net (not ``warm_start``'s later
        ones) starts from these weights instead of a random draw — the path of a model
        file (:func:`skcontact.save`: a contact classifier, or a ``Pipeline`` ending with
        one, on a fitted network of the same module, module hyperparameters, input shape
        and classes), e.g. :func:`~skcontact.classifiers.deep_learning.pretrained_path`,
        or :class:`~skcontact.classifiers.deep_learning.PretrainedWeights` ``.of(model)``
        (any fitted model holding one network); a ValueError naming ``init_from`` says
        what differs. ``clone`` and searches keep it; a model file stores a path as it
        is (and loads without reading it), while a model with a ``PretrainedWeights``
        value has no pickle-free file (``skcontact.save``'s TypeError names
        ``init_from``): pass a path to save the fine-tuned model.
    trainable : {"all", "head"}, default="all"
        Which weights a fit trains. ``"head"``: only the module's output layer
        (``module_.head``); every other weight stays as initialised — with ``init_from``,
        the pretrained features: fine-tuning the head on a few contacts, e.g.
        ``ConvTranClassifier(init_from=pretrained_path(), trainable="head")``. For other
        subsets, skorch's own ``callbacks=[skorch.callbacks.Freezer([...])]``.
"""
