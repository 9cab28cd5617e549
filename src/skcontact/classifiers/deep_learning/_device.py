"""The torch device a network trains on."""

from __future__ import annotations

import torch


def resolve_device(device):
    """The torch device a network trains on: ``"auto"`` is CUDA when available, else the
    CPU; anything else is returned as it is.

    Examples
    --------
    >>> resolve_device("cpu"), resolve_device("auto") in ("cpu", "cuda")
    ('cpu', True)
    """
    if isinstance(device, str) and device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    return device

