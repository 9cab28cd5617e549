"""Utilities the families share: input checks, seeding, groups, threads, files, extras.

Each name is imported on first use (``from skcontact.utils import check_series``), so that
a light module (the command line's ``--help``, the options registry) reading one of them
does not load torch.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._lazy import lazy_exports

#: public name -> private module of this package that defines it
_SOURCES = {
    **dict.fromkeys(("takes_groups", "fit_with_groups"), "._groups"),
    **dict.fromkeys(("seed_from", "seeded"), "._random"),
    **dict.fromkeys(("check_series", "check_int", "check_choice", "check_like_fit",
                     "check_labels", "check_two_classes", "known_label_accuracy",
                     "WindowClassifierMixin"),
                    "._validation"),
    **dict.fromkeys(("NPZ_READ_ERRORS", "atomic_write", "class_name", "import_class"),
                    "._io"),
    **dict.fromkeys(("check_threads", "threads_per_worker", "torch_threads"), "._threads"),
    **dict.fromkeys(("SKTIME_HINT", "EXTRA_MODULES", "require_extra", "require_sktime"),
                    "._extras"),
    **dict.fromkeys(("encode_labels", "check_predict_input", "head_has_proba", "fresh_head"),
                    "._heads"),
    **dict.fromkeys(("JsonCodec", "MODEL_CODEC", "estimator_state", "restore_estimator",
                     "nest_arrays", "arrays_under"), "._codec"),
    "lazy_exports": "._lazy",
    "progress_bar": "._progress",
    **dict.fromkeys(("uses_validation_split", "validation_split", "skorch_validation_split"),
                    "._capabilities"),
}

__all__ = [
    "EXTRA_MODULES",
    "MODEL_CODEC",
    "NPZ_READ_ERRORS",
    "SKTIME_HINT",
    "JsonCodec",
    "WindowClassifierMixin",
    "arrays_under",
    "atomic_write",
    "check_choice",
    "check_int",
    "check_labels",
    "check_like_fit",
    "check_predict_input",
    "check_series",
    "check_threads",
    "check_two_classes",
    "class_name",
    "encode_labels",
    "estimator_state",
    "fit_with_groups",
    "fresh_head",
    "head_has_proba",
    "import_class",
    "known_label_accuracy",
    "lazy_exports",
    "nest_arrays",
    "progress_bar",
    "require_extra",
    "require_sktime",
    "restore_estimator",
    "seed_from",
    "seeded",
    "skorch_validation_split",
    "takes_groups",
    "threads_per_worker",
    "torch_threads",
    "uses_validation_split",
    "validation_split",
]

if TYPE_CHECKING:  # static analysers and documentation tools see the plain imports
    from ._capabilities import skorch_validation_split, uses_validation_split, validation_split
    from ._codec import (
        MODEL_CODEC,
        JsonCodec,
        arrays_under,
        estimator_state,
        nest_arrays,
        restore_estimator,
    )
    from ._extras import EXTRA_MODULES, SKTIME_HINT, require_extra, require_sktime
    from ._groups import fit_with_groups, takes_groups
    from ._heads import check_predict_input, encode_labels, fresh_head, head_has_proba
    from ._io import NPZ_READ_ERRORS, atomic_write, class_name, import_class
    from ._progress import progress_bar
    from ._random import seed_from, seeded
    from ._threads import check_threads, threads_per_worker, torch_threads
    from ._validation import (
        WindowClassifierMixin,
        check_choice,
        check_int,
        check_labels,
        check_like_fit,
        check_series,
        check_two_classes,
        known_label_accuracy,
    )

__getattr__, __dir__ = lazy_exports(__name__, _SOURCES)
