"""Settings declared once by their owners; validation, typed options, forms and documents
derived from the declarations.

:mod:`.declare` holds :class:`Setting`, :func:`setting`, :class:`Options` and
:func:`declare`; :mod:`.registry` the named alternatives (engines, alignment methods,
formats); :mod:`.check` the value checks; :mod:`.reference` writes the run-file reference.
"""

from .declare import REQUIRED, Not, Options, Setting, Strs, Vec3, Windows, declare, setting
from .registry import Choice, Registry

__all__ = ["REQUIRED", "Choice", "Not", "Options", "Registry", "Setting", "Strs", "Vec3", "Windows",
           "declare", "setting"]
