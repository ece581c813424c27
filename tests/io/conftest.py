"""Make the IO tests' synthetic-data module (io_testdata) importable."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
