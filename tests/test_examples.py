"""Every script in examples/ runs with --smoke from an empty directory, well under a minute."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))
EXPECTED = {
    "bc_finetune.py": "fine-tuning steps: return",
    "ddpgfd_td3.py": "demonstration transitions kept beside 200 online ones",
    "inspect_demos.py": "3 episodes, 63 transitions",
    "residual_ik.py": "before training (the IK expert itself): return 252.0",
}


def test_every_example_is_tested() -> None:
    assert sorted(path.name for path in EXAMPLES) == sorted(EXPECTED)


@pytest.mark.integration
@pytest.mark.parametrize("script", EXAMPLES, ids=lambda path: path.name)
def test_example_smoke_run(script: Path, tmp_path: Path) -> None:
    start = time.perf_counter()
    result = subprocess.run(
        [sys.executable, str(script), "--smoke"],
        cwd=tmp_path,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    seconds = time.perf_counter() - start
    assert result.returncode == 0, result.stderr[-3000:]
    assert EXPECTED[script.name] in result.stdout
    assert "Warning" not in result.stderr, result.stderr
    assert seconds < 60, f"{script.name} took {seconds:.0f} s with --smoke"
