"""The optional extras: what to install for a feature that needs one."""

from __future__ import annotations

import importlib

SKTIME_HINT = "install the optional extra: pip install '.[sktime]' in skcontact's source folder"

#: extra -> the module it brings (see ``[project.optional-dependencies]``)
EXTRA_MODULES = {"sktime": "sktime", "export": "onnxruntime", "tune": "optuna",
                 "plot": "matplotlib", "sim": "mujoco", "ros": "rosbags"}


def require_sktime(what: str):
    """sktime, or an ImportError naming ``what`` needs it and how to install it.

    Examples
    --------
    >>> require_sktime("this example").__name__
    'sktime'
    """
    return require_extra("sktime", what)


def require_extra(extra: str, what: str):
    """The module an optional extra brings, or an ImportError naming ``what`` needs it.

    Examples
    --------
    >>> require_extra("sktime", "MiniRocket").__name__
    'sktime'
    >>> require_extra("nothing", "x")
    Traceback (most recent call last):
    ...
    ValueError: unknown extra 'nothing'; known: export, plot, ros, sim, sktime, tune
    """
    if extra not in EXTRA_MODULES:
        raise ValueError(f"unknown extra {extra!r}; known: {', '.join(sorted(EXTRA_MODULES))}")
    try:
        return importlib.import_module(EXTRA_MODULES[extra])
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError(
            f"{what} needs {EXTRA_MODULES[extra]}; install the optional extra: "
            f"pip install '.[{extra}]' in skcontact's source folder") from error
