from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image
from test_zoo_integration import run

pytestmark = pytest.mark.integration


def test_quickstart_trains_evaluates_and_saves_figures(tmp_path: Path) -> None:
    result = run(["-m", "sb3_demos.quickstart", "--output", "qs", "--n-timesteps", "300", "--eval-episodes", "2"], tmp_path)
    assert "TD3 + demo buffer  success" in result.stdout and "IK expert          success 100.0%" in result.stdout
    assert Image.open(tmp_path / "qs" / "learning_curve.png").size[0] > 300
    gif = Image.open(tmp_path / "qs" / "arm.gif")
    assert gif.n_frames > 5  # PIL merges identical frames (the arm resting on target)
    assert (tmp_path / "qs" / "demos" / "ReacherPenaltySparse-v0_ik_1000.npz").exists()
