"""The text-table scanner: line numbers across blank/comment lines and parallel chunks,
dates and times, separators."""

import numpy as np
import pytest

from gino.errors import FileFormatError
from gino.io import table as table_mod
from gino.io._scan import T_DATE, T_DATETIME, T_NUMBER, T_SKIP, T_TIME
from gino.io.checks import check_time
from gino.io.table import scan_table


def test_line_numbers_skip_blank_and_comment_lines(tmp_path):
    p = tmp_path / "t.txt"
    p.write_text("# head\n1 2\n\n# note\n3 4\n   \n5 6\n")
    tab = scan_table(p)
    assert tab.values.tolist() == [[1, 2], [3, 4], [5, 6]]
    assert tab.line_no.tolist() == [2, 5, 7]
    p.write_text("# head\n3 2\n\n# note\n1 4\n")
    tab = scan_table(p)
    with pytest.raises(FileFormatError, match=r"t\.txt:5: time goes backwards.*on line 2"):
        check_time(tab.values[:, 0], tab.path, tab.line_no)


@pytest.mark.parametrize("gapped", [False, True])
def test_parallel_chunks_keep_line_numbers(tmp_path, monkeypatch, gapped):
    monkeypatch.setattr(table_mod, "_PARALLEL_BYTES", 1000)
    rows = [f"{k} {k * 0.5}" for k in range(5000)]
    if gapped:
        rows.insert(100, "# a comment")
        rows.insert(4000, "")
    rows[4500] = rows[4500].replace(" ", " x", 1)
    p = tmp_path / "big.txt"
    p.write_text("\n".join(rows) + "\n")
    with pytest.raises(FileFormatError, match=r"big\.txt:4501:2:"):
        scan_table(p)
    rows[4500] = "4499.5 1"
    p.write_text("\n".join(rows) + "\n")
    tab = scan_table(p)
    assert len(tab) == 5000
    assert table_mod._chunks(p.read_bytes(), 0, p.stat().st_size)[1:-1]   # really split
    lines = tab.line_no
    assert lines[0] == 1 and lines[-1] == len(rows)
    expected = [i + 1 for i, r in enumerate(rows) if r and not r.startswith("#")]
    assert lines.tolist() == expected


def test_dates_times_and_skipped_text(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("2025-07-08T19:34:18.499Z;2025/07/08;19:34:18.5;ok fine;1.5\n")
    tab = scan_table(p, types=[T_DATETIME, T_DATE, T_TIME, T_SKIP, T_NUMBER], delimiter=";")
    day = (np.datetime64("2025-07-08") - np.datetime64("1980-01-06")).astype(int) * 86400.0
    assert tab.values[0, 0] == day + 70458.499
    assert tab.values[0, 1] == day and tab.values[0, 2] == 70458.5
    assert tab.values[0, 4] == 1.5


@pytest.mark.parametrize("text, message", [
    ("2025/02/30 1\n", r"expected a date yyyy/mm/dd in column 1, found '2025/02/30'"),
    ("2025/02/03 25:00:00\n", r"expected a time hh:mm:ss\.sss in column 2, found '25:00:00'"),
])
def test_bad_dates_and_times(tmp_path, text, message):
    p = tmp_path / "d.txt"
    p.write_text(text)
    with pytest.raises(FileFormatError, match=message):
        scan_table(p, types=[T_DATE, T_TIME] if ":" in text else [T_DATE, T_NUMBER])


@pytest.mark.parametrize("text, message", [
    ("1,2,3\n4,,6\n", r":2:2: empty field in column 2"),
    ("1,2,3\n4,5 6\n", r":2:2: expected a number in column 2"),
    ("1,2,3\n4,5,6,7\n", r":2: expected 3 fields, found 4"),
    ("1,2,3\n", None),
    ("1,2,3,\n4,5,6,\n", None),
])
def test_separator_problems(tmp_path, text, message):
    p = tmp_path / "c.csv"
    p.write_text(text)
    if message is None:
        assert scan_table(p).values.shape[1] == 3
    else:
        with pytest.raises(FileFormatError, match=message):
            scan_table(p)


def test_header_line_is_recognised(tmp_path):
    p = tmp_path / "h.csv"
    p.write_text("time,ax\n1,2\n3,4\n")
    tab = scan_table(p)
    assert tab.names == ("time", "ax") and tab.line_no.tolist() == [2, 3]


def test_binary_and_empty_files(tmp_path):
    p = tmp_path / "b"
    p.write_bytes(b"1 2\x00 3\n")
    with pytest.raises(FileFormatError, match="NUL bytes"):
        scan_table(p)
    p.write_bytes(b"  \n\n")
    with pytest.raises(FileFormatError, match="the file is empty"):
        scan_table(p)
