"""Named alternatives that describe themselves: engines, alignment methods, file formats.

A :class:`Choice` is one alternative (its run-file name, a label and help for people, the
:class:`~gino.settings.Options` class of its keys, and facts of its own); a
:class:`Registry` is the ordered set of them behind one run-file key
(``processing.engine``, ``alignment.method``, ``imu.format``...), with its default.
Choice lists of the schema, GUI combo boxes and the reference document come from here.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

from .check import fail, suggest
from .declare import Options


@dataclass(frozen=True)
class Choice:
    """One alternative of a registry.

    Attributes
    ----------
    name : str
        Its run-file value.
    label : str
        A short title for people (combo boxes).
    help : str
        When to use it, in a sentence or two.
    options : type or None
        The :class:`Options` class of the keys it reads (None: no keys of its own).
    facts : Mapping
        Owner-specific, read-only facts (e.g. the antennas an engine needs, the names
        :func:`gino.io.detect.detect_format` gives a format).
    """

    name: str
    label: str
    help: str = ""
    options: type[Options] | None = None
    facts: Mapping = field(default_factory=lambda: MappingProxyType({}))

    def keys(self) -> tuple[str, ...]:
        return () if self.options is None else self.options.keys()


class Registry:
    """The choices of one run-file key, in the order people see them."""

    def __init__(self, key: str, choices: Sequence[Choice], default: str | None = None):
        self.key = key
        self._choices = {c.name: c for c in choices}
        if len(self._choices) != len(choices):  # pragma: no cover - a declaration typo
            raise ValueError(f"{key}: a choice is declared twice")
        self.default = default
        if default is not None and default not in self._choices:  # pragma: no cover
            raise ValueError(f"{key}: default {default!r} is not a choice")

    def names(self) -> tuple[str, ...]:
        return tuple(self._choices)

    def __iter__(self) -> Iterator[Choice]:
        return iter(self._choices.values())

    def __contains__(self, name) -> bool:
        return name in self._choices

    def __len__(self) -> int:
        return len(self._choices)

    def get(self, name, where: str | None = None) -> Choice:
        """The choice ``name``; RunFileError naming ``where`` (default: the key) if none."""
        if isinstance(name, str) and name in self._choices:
            return self._choices[name]
        fail(where or self.key, f"{name!r} is not allowed{suggest(name, self._choices)}; "
                                f"expected one of {', '.join(self._choices)}")

    def owners(self, key: str) -> tuple[str, ...]:
        """Names of the choices that read ``key``."""
        return tuple(c.name for c in self if key in c.keys())
