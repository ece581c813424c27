"""Small editors of run files and data files for the bad-input tests."""

import re
import tomllib
from pathlib import Path

import tomli_w


def set_keys(run_path: Path, **tables) -> Path:
    """Update ``[table] key = value`` entries of a run file: ``set_keys(p, processing={...})``."""
    data = tomllib.loads(run_path.read_text())
    for table, values in tables.items():
        data.setdefault(table, {}).update(values)
    run_path.write_text(tomli_w.dumps(data))
    return run_path


def replace_line(path: Path, pattern: str, repl: str) -> None:
    """Replace the first line matching ``pattern`` (a regular expression, multiline)."""
    text = path.read_text()
    new = re.sub(pattern, repl, text, count=1, flags=re.M)
    assert new != text, f"{pattern!r} not found in {path.name}"
    path.write_text(new)


def edit_rows(path: Path, fn) -> None:
    """Rewrite the lines of a text file: ``fn(list of lines) -> list of lines``."""
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(fn(lines)))


def scale_columns(path: Path, columns, factor: float) -> None:
    """Multiply whitespace-separated numeric ``columns`` (0-based) of every row."""
    rows = []
    for line in path.read_text().splitlines():
        v = line.split()
        rows.append(" ".join(f"{float(x) * factor:.12e}" if i in columns else x
                             for i, x in enumerate(v)))
    path.write_text("\n".join(rows) + "\n")
