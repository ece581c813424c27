"""Test configuration: Qt offscreen before any QApplication, shared-data location."""

import os
from pathlib import Path

import pytest
from hypothesis import settings

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

# The property tests draw the same examples on every run, so a red suite is a change's and
# never the draw's; HYPOTHESIS_PROFILE=explore draws new ones (and keeps what fails in
# .hypothesis/) to look for bugs.
settings.register_profile("suite", derandomize=True, database=None)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "suite"))

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
SHARED_DATA = SHARED / "data"


def _require_shared() -> bool:
    return os.environ.get("GINO_REQUIRE_SHARED_DATA") == "1"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """The ../shared/data folder; skips (or fails under GINO_REQUIRE_SHARED_DATA=1)."""
    if not SHARED_DATA.is_dir():
        if _require_shared():
            pytest.fail(f"GINO_REQUIRE_SHARED_DATA=1 but {SHARED_DATA} is missing")
        pytest.skip(f"shared data folder {SHARED_DATA} not present")
    return SHARED_DATA


@pytest.fixture(scope="session")
def shared_bench() -> Path:
    path = SHARED / "bench"
    if not path.is_dir():
        if _require_shared():
            pytest.fail(f"GINO_REQUIRE_SHARED_DATA=1 but {path} is missing")
        pytest.skip(f"shared bench folder {path} not present")
    return path
