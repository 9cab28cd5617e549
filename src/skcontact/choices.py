"""Named choices of string parameters, importable without torch or scikit-learn.

The estimators check their parameters against these tuples and the command line offers
them as choices, so that ``skcontact <command> --help`` answers without loading the
numerical libraries.

Examples
--------
>>> from skcontact.choices import BACKENDS, ON_BAD_SAMPLE
>>> BACKENDS[-1], ON_BAD_SAMPLE
('onnxruntime', ('skip', 'hold', 'abstain'))
"""

from .registry import ESTIMATORS, names

#: Names of the inference backends of :func:`skcontact.deployment.make_backend`: "auto"
#: (the fastest installed for the model, see :func:`skcontact.deployment.fastest_backend`),
#: then the others, fastest last on this kind of machine.
BACKENDS = ("auto", "estimator", "torch", "torchscript", "onnxruntime")

#: What a :class:`~skcontact.deployment.StreamingClassifier` does with a bad sample (NaN/inf,
#: wrong shape, bad time stamp) or a time gap.
ON_BAD_SAMPLE = ("skip", "hold", "abstain")

#: The fast window classifiers :func:`skcontact.presets.fast_classifier` builds by name:
#: the ``"fast"`` role of :mod:`skcontact.registry`, as tables spell them.
FAST_CLASSIFIERS = tuple(ESTIMATORS[name].display for name in names("fast"))

#: Training options :func:`skcontact.presets.with_option` adds to a contact classifier.
TRAINING_OPTIONS = ("channel scaling", "augmented", "seed ensemble")
