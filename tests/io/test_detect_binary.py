"""Detection of headerless binaries (SBET, smrmsg) and IMR: content, not only size."""

import numpy as np
import pytest

from gino.errors import FileFormatError
from gino.io import imr, sbet
from gino.io.detect import detect_format

from io_testdata import static_imu, trajectory


def _detected(path):
    try:
        return detect_format(path)
    except FileFormatError:
        return None


@pytest.mark.parametrize("seed", range(40))
def test_random_binaries_of_record_sizes_are_neither_sbet_nor_smrmsg(tmp_path, seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 3000))
    samples = {
        "bytes80": rng.bytes(80 * n),
        "bytes136": rng.bytes(136 * n),
        "bytes1360": rng.bytes(1360 * (n // 10 + 1)),
        # non-negative finite doubles: the old size-and-first-record test took these
        "uniform80": rng.random(10 * n).tobytes(),
        "uniform136": (rng.random(17 * n) * 1e-3).tobytes(),
        # sorted time column, but a negative RMS somewhere
        "signed80": np.column_stack([np.arange(n) + 1e5, rng.normal(0, 1, (n, 9))]).tobytes(),
    }
    for name, data in samples.items():
        (tmp_path / name).write_bytes(data)
        assert _detected(tmp_path / name) not in ("sbet", "smrmsg"), (name, n)


def test_smrmsg_needs_advancing_times_and_sensible_rms(tmp_path):
    tr = trajectory(n=1500)
    sbet.write_sbet(tmp_path / "sbet.out", tr, tmp_path / "smrmsg.out")
    assert detect_format(tmp_path / "sbet.out") == "sbet"
    assert detect_format(tmp_path / "smrmsg.out") == "smrmsg"
    msg = np.fromfile(tmp_path / "smrmsg.out", "<f8").reshape(-1, 10)
    cases = {"back": (1400, 0, msg[1400, 0] - 10.0),   # time goes back (in the tail probe)
             "flat": (slice(None), 0, 5e5),            # time never advances
             "neg": (3, 4, -0.01), "nan": (2, 9, np.nan), "huge": (1, 2, 1e9)}
    for name, (row, col, value) in cases.items():
        bad = msg.copy()
        bad[row, col] = value
        bad.tofile(tmp_path / name)
        assert _detected(tmp_path / name) != "smrmsg", name


def test_sbet_needs_angles_in_range(tmp_path):
    sbet.write_sbet(tmp_path / "sbet.out", trajectory(n=50))
    rec = np.fromfile(tmp_path / "sbet.out", "<f8").reshape(-1, 17)
    rec[10, 1] = 2.0                                    # latitude above pi/2
    rec.tofile(tmp_path / "bad.out")
    assert _detected(tmp_path / "bad.out") != "sbet"


def test_imr_with_a_broken_header_is_named_at_detection(tmp_path):
    imr.write_imr(tmp_path / "a.imr", static_imu(n=20))
    data = bytearray((tmp_path / "a.imr").read_bytes())
    data[8] = 7                                         # byte-order flag
    (tmp_path / "b.imr").write_bytes(bytes(data))
    assert detect_format(tmp_path / "a.imr") == "imr"
    with pytest.raises(FileFormatError, match="byte-order flag 7"):
        detect_format(tmp_path / "b.imr")
