"""Progress and cancel callbacks shared by every long core routine.

A routine takes ``progress(fraction, message)`` (fraction in [0, 1]) and ``should_stop()``;
both may be None.  The GUI passes callbacks that talk to its worker thread; the CLI none.
"""

from __future__ import annotations

from typing import Callable, Optional

from .errors import Cancelled

ProgressFn = Optional[Callable[[float, str], None]]
StopFn = Optional[Callable[[], bool]]


def report(progress: ProgressFn, fraction: float, message: str = "") -> None:
    """Call ``progress`` if given, clipping the fraction to [0, 1]."""
    if progress is not None:
        progress(min(1.0, max(0.0, float(fraction))), message)


def check_stop(should_stop: StopFn) -> None:
    """Raise :class:`gino.errors.Cancelled` when the user asked to stop."""
    if should_stop is not None and should_stop():
        raise Cancelled("cancelled by the user")


def sub_progress(progress: ProgressFn, lo: float, hi: float) -> ProgressFn:
    """A progress callback mapping [0, 1] onto [lo, hi] of ``progress``."""
    if progress is None:
        return None
    return lambda f, msg="": progress(lo + (hi - lo) * min(1.0, max(0.0, f)), msg)
