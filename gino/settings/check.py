"""Checking one run-file value against its declaration: the one validation system.

Every function raises :class:`gino.errors.RunFileError` whose message starts with the
dotted place of the value (``gnss[2].lever_arm_m[3]: expected a number, got 'x'``) and
returns the value in its typed form (tuples for lists, floats for numbers).
"""

from __future__ import annotations

import difflib
import math
from types import MappingProxyType

from ..errors import RunFileError


def fail(where: str, message: str):
    raise RunFileError(f"{where}: {message}")


def suggest(word: str, candidates) -> str:
    """`` (did you mean 'x'?)`` for the closest candidate, or ``""``."""
    close = difflib.get_close_matches(str(word), [str(c) for c in candidates], n=1, cutoff=0.5)
    return f" (did you mean {close[0]!r}?)" if close else ""


def is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _fmt(x: float) -> str:
    return f"{x:g}"


def range_text(lo, hi, lo_open=False, hi_open=False) -> str:
    """``> 0``, ``-90 to 90``, ``>= 0 and < 1``... or ``""`` when unbounded."""
    if lo is not None and hi is not None:
        if not lo_open and not hi_open:
            return f"{_fmt(lo)} to {_fmt(hi)}"
        return f"{'>' if lo_open else '>='} {_fmt(lo)} and {'<' if hi_open else '<='} {_fmt(hi)}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {_fmt(lo)}"
    if hi is not None:
        return f"{'<' if hi_open else '<='} {_fmt(hi)}"
    return ""


def number(where: str, v, lo=None, hi=None, lo_open=False, hi_open=False,
           integer=False) -> float | int:
    """A finite number (a whole one when ``integer``) inside the declared range."""
    if integer:
        if not isinstance(v, int) or isinstance(v, bool):
            fail(where, f"expected a whole number, got {v!r}")
    elif not is_number(v):
        fail(where, f"expected a number, got {v!r}")
    elif not math.isfinite(v):
        fail(where, f"expected a finite number, got {v!r}")
    bad = ((lo is not None and (v < lo or (lo_open and v == lo)))
           or (hi is not None and (v > hi or (hi_open and v == hi))))
    if bad:
        what = "a whole number" if integer else "a number"
        shown = f"{v:.6g}" if not integer else str(v)
        fail(where, f"expected {what} {range_text(lo, hi, lo_open, hi_open)}, got {shown}")
    return int(v) if integer else float(v)


def numbers(where: str, v, n: int, **rng) -> tuple[float, ...]:
    """Exactly ``n`` numbers, each checked by :func:`number`."""
    if not isinstance(v, (list, tuple)):
        fail(where, f"expected {n} numbers, got {v!r}")
    if len(v) != n:
        fail(where, f"expected {n} numbers, got {len(v)}")
    return tuple(number(f"{where}[{i + 1}]", x, **rng) for i, x in enumerate(v))


def choice(where: str, value, choices) -> None:
    if choices and value not in choices:
        shown = ", ".join(show_choice(c) for c in choices)
        fail(where, f"{value!r} is not allowed{suggest(value, choices)}; expected one of {shown}")


def show_choice(c) -> str:
    """A choice as the user types it: delimiters like ``,`` and tabs quoted."""
    if isinstance(c, str) and (not c.isprintable() or not c.strip(" -_") or c in ",;|"):
        return repr(c)
    return str(c)


def string(where: str, v) -> str:
    if not isinstance(v, str):
        fail(where, f"expected a string, got {v!r}")
    return v


def boolean(where: str, v) -> bool:
    if not isinstance(v, bool):
        fail(where, f"expected true or false, got {v!r}")
    return v


def path(where: str, v) -> str:
    v = string(where, v)
    if not v.strip():
        fail(where, "expected a file name, got an empty string")
    return v


def windows(where: str, v, **rng) -> tuple[tuple[float, float], ...]:
    """A list of ``[start, end]`` pairs, each start before its end."""
    if not isinstance(v, (list, tuple)):
        fail(where, f"expected a list of [start_s, end_s], got {v!r}")
    out = []
    for i, w in enumerate(v):
        a, b = numbers(f"{where}[{i + 1}]", w, 2, **rng)
        if not a < b:
            fail(f"{where}[{i + 1}]", f"start {a} must be before end {b}")
        out.append((a, b))
    return tuple(out)


def strings(where: str, v, choices) -> tuple[str, ...]:
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, (list, tuple)) or not all(isinstance(s, str) for s in v):
        fail(where, f"expected a list of strings, got {v!r}")
    for s in v:
        choice(where, s, choices)
    return tuple(v)


def vectors3(where: str, v, **rng) -> tuple[tuple[float, float, float], ...]:
    if not isinstance(v, (list, tuple)) or not v:
        fail(where, f"expected a list of [x, y, z], got {v!r}")
    return tuple(numbers(f"{where}[{i + 1}]", x, 3, **rng) for i, x in enumerate(v))


def matrix3(where: str, v) -> tuple[tuple[float, float, float], ...]:
    """A finite, invertible 3x3 matrix ``[[..], [..], [..]]``."""
    ok = (isinstance(v, (list, tuple)) and len(v) == 3
          and all(isinstance(r, (list, tuple)) and len(r) == 3 and all(is_number(x) for x in r)
                  for r in v))
    if not ok:
        fail(where, f"expected a 3x3 matrix [[..], [..], [..]], got {v!r}")
    rows = tuple(tuple(float(x) for x in r) for r in v)
    if not all(math.isfinite(x) for r in rows for x in r):
        fail(where, "the matrix must be finite and invertible")
    (a, b, c), (d, e, f), (g, h, i) = rows
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if abs(det) < 1e-300:
        fail(where, "the matrix must be finite and invertible")
    return rows


def number_lists(where: str, v, n_lists: int, **rng) -> tuple[tuple[float, ...], ...]:
    """``n_lists`` non-empty lists of numbers (e.g. polynomial coefficients per axis)."""
    if not isinstance(v, (list, tuple)) or len(v) != n_lists:
        fail(where, f"expected {n_lists} lists of numbers, got {v!r}")
    out = []
    for i, row in enumerate(v):
        if not isinstance(row, (list, tuple)) or not row:
            fail(f"{where}[{i + 1}]", f"expected a non-empty list of numbers, got {row!r}")
        out.append(tuple(number(f"{where}[{i + 1}][{j + 1}]", x, **rng)
                         for j, x in enumerate(row)))
    return tuple(out)


def number_table(where: str, v, names, what: str, **rng) -> MappingProxyType:
    """A table ``name = number`` whose names come from ``names``."""
    if not isinstance(v, dict):
        fail(where, f"expected a table {what} = number, got {v!r}")
    for k in v:
        if k not in names:
            fail(f"{where}.{k}", f"unknown {what}{suggest(k, names)}; expected one of "
                                 f"{', '.join(names)}")
    return MappingProxyType({k: number(f"{where}.{k}", x, **rng) for k, x in v.items()})


def columns(where: str, v, fields) -> tuple | MappingProxyType:
    """A column map: field names in column order (``''`` or ``'-'`` skips a column), or a
    table field -> 1-based column number or header name."""
    if isinstance(v, (list, tuple)):
        names = [c for c in v if c not in ("", "-")]
        for i, c in enumerate(v):
            if not isinstance(c, str):
                fail(f"{where}[{i + 1}]", f"expected a field name, got {c!r}")
            if c not in ("", "-") and c not in fields:
                fail(f"{where}[{i + 1}]", f"unknown field {c!r}{suggest(c, fields)}; "
                                          f"expected one of {', '.join(fields)}")
        dup = {c for c in names if names.count(c) > 1}
        if dup:
            fail(where, f"field {sorted(dup)[0]!r} named twice")
        return tuple(v)
    if isinstance(v, dict):
        for name, col in v.items():
            if name not in fields:
                fail(f"{where}.{name}", f"unknown field{suggest(name, fields)}; "
                                        f"expected one of {', '.join(fields)}")
            if isinstance(col, bool) or not (isinstance(col, str) or
                                             (isinstance(col, int) and col >= 1)):
                fail(f"{where}.{name}",
                     f"expected a column number >= 1 or a header name, got {col!r}")
        return MappingProxyType(dict(v))
    fail(where, f"expected a list of field names or a table field -> column, got {v!r}")
