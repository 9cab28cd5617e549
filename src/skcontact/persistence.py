"""Deprecated: ``skcontact.persistence`` moved to ``skcontact.deployment`` (issue 19).

Its public names still resolve here, to the same objects, with a DeprecationWarning
naming the new path; import them from the new place.
"""

from .utils import moved_module

__getattr__, __dir__ = moved_module(__name__)
