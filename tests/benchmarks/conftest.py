"""The tests of the benchmark runners' own code (``benchmarks/``): settings, records, statistics, reports.

``benchmarks/`` is a folder of scripts, not a package: its modules are imported by name, as the
runners import each other.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
