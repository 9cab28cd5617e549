"""The channel layout: which joint signals exist and how features become channels.

A Panda has 7 joints; a :class:`~skcontact.datasets.Recording` holds each joint signal
(:data:`SIGNALS`) as ``(n_samples, 7)``. A *feature* is one block of 7 channels: a signal,
or a tracking error — ``e = q_d - q`` and ``de = dq_d - dq`` (:data:`ERRORS`). Contact
segments, the streaming classifier and the plots lay channels out feature-major: joints
1..7 of the first feature, then of the second, and so on (:func:`channel_names`).

Examples
--------
>>> channel_names(("tau_J", "e"))[6:8]
('tau_J_7', 'e_1')
>>> feature_channels(("tau_J", "e", "de"), "de")
slice(14, 21, None)
"""

from __future__ import annotations

import numpy as np

#: Joints of the arm: every signal and feature has one channel per joint.
N_JOINTS = 7

#: Joint signals a recording holds, each of shape (n_samples, N_JOINTS).
SIGNALS = ("tau_J", "tau_J_d", "q", "q_d", "dq", "dq_d", "tau_ext")

#: Tracking errors: feature name -> (desired signal, measured signal), the feature being
#: their difference.
ERRORS = {"e": ("q_d", "q"), "de": ("dq_d", "dq")}

#: Feature blocks a contact segment can hold (7 channels each).
FEATURES = (*SIGNALS, *ERRORS)

#: The paper's features: measured torque and the two tracking errors (21 channels).
DEFAULT_FEATURES = ("tau_J", "e", "de")


def check_features(features) -> tuple[str, ...]:
    """``features`` as a tuple of known, distinct feature names, or ValueError.

    Examples
    --------
    >>> check_features("tau_J")
    ('tau_J',)
    """
    features = (features,) if isinstance(features, str) else tuple(features)
    unknown = [f for f in features if f not in FEATURES]
    if not features or unknown:
        raise ValueError(
            f"features must be a non-empty sequence of {FEATURES}; unknown: {unknown}"
        )
    if len(set(features)) != len(features):
        raise ValueError(f"features must not repeat a name, got {features}")
    return features


def channel_names(features) -> tuple[str, ...]:
    """Name of each channel of ``features``: ``"tau_J_1"`` … ``"de_7"``.

    Examples
    --------
    >>> channel_names(("e",))[:2], len(channel_names(DEFAULT_FEATURES))
    (('e_1', 'e_2'), 21)
    """
    return tuple(f"{f}_{j}" for f in check_features(features) for j in range(1, N_JOINTS + 1))


def feature_channels(features, name: str) -> slice:
    """The channels of feature ``name`` among the channels of ``features``.

    Examples
    --------
    >>> feature_channels(("tau_J", "e"), "e")
    slice(7, 14, None)
    """
    features = check_features(features)
    if name not in features:
        raise ValueError(f"feature {name!r} is not among the channels' features {features}")
    start = N_JOINTS * features.index(name)
    return slice(start, start + N_JOINTS)


def feature_block(signals, name: str):
    """Feature ``name`` of a mapping of signal arrays (n_samples, 7): the signal itself, or
    for a tracking error of :data:`ERRORS` its desired minus its measured signal, float64.

    Examples
    --------
    >>> import numpy as np
    >>> signals = {"q_d": np.ones((2, 7)), "q": np.zeros((2, 7))}
    >>> feature_block(signals, "e")[0, :3].tolist(), feature_block(signals, "q").shape
    ([1.0, 1.0, 1.0], (2, 7))
    """
    if name in ERRORS:
        desired, measured = ERRORS[name]
        return np.asarray(signals[desired], np.float64) - np.asarray(signals[measured], np.float64)
    return np.asarray(signals[name], np.float64)
