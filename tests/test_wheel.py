"""The package as a pip user gets it: a wheel installed into a scratch venv, run from an empty directory.

The wheel is built from the checkout and installed without dependencies into a fresh venv that
sees the test environment's site-packages through a ``.pth`` line (so no download). The project's
own editable install is not visible there: a ``.pth`` line adds a folder to ``sys.path`` without
running the ``.pth`` files inside it, and the editable install is one of those.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest
from PIL import Image

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def wheel_venv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    repo = Path(__file__).resolve().parents[1]
    root = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w", str(root / "dist"), str(repo)],
        check=True,
        cwd=root,
    )
    (wheel,) = (root / "dist").glob("sb3_demos-*.whl")
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(root / "venv")], check=True)
    python = root / "venv" / "bin" / "python"
    command = [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]
    purelib = subprocess.run(command, check=True, capture_output=True, text=True).stdout.strip()
    dependencies = {sysconfig.get_paths()["purelib"], *site.getsitepackages()}
    (Path(purelib) / "test_dependencies.pth").write_text("\n".join(sorted(dependencies)) + "\n")
    subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet", "--no-deps", str(wheel)], check=True
    )
    return root / "venv" / "bin"


def run_in(bin_dir: Path, args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    environment = {**os.environ, "OMP_NUM_THREADS": "1", "SDL_VIDEODRIVER": "dummy", "PYTHONPATH": ""}
    result = subprocess.run(args, cwd=cwd, env=environment, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return result


def test_installed_wheel_runs_quickstart_and_bc_from_an_empty_directory(
    wheel_venv: Path, tmp_path: Path, shipped_demos: Path
) -> None:
    python = str(wheel_venv / "python")
    where = run_in(wheel_venv, [python, "-c", "import sb3_demos, sb3_demos_envs; print(sb3_demos.__file__)"], tmp_path)
    assert where.stdout.strip().startswith(str(wheel_venv.parent))  # the wheel's copy, not the checkout

    shipped = run_in(wheel_venv, [str(wheel_venv / "sb3-demos"), "hyperparams", "td3_ddpgfd"], tmp_path).stdout.strip()
    assert shipped.startswith(str(wheel_venv.parent)) and Path(shipped).is_file()

    # the quickstart's demo file, as its YAML would collect it (test_zoo_bc shows a run collecting it)
    shutil.copytree(shipped_demos / "demos", tmp_path / "qs" / "demos")
    quickstart = [python, "-m", "sb3_demos.cli.quickstart", "--output", "qs", "--n-timesteps", "300", "--eval-episodes", "2"]
    result = run_in(wheel_venv, quickstart, tmp_path)
    assert "TD3 + demo buffer  success" in result.stdout and "IK expert          success 100.0%" in result.stdout
    assert Image.open(tmp_path / "qs" / "learning_curve.png").size[0] > 300
    assert Image.open(tmp_path / "qs" / "arm.gif").n_frames > 5  # PIL merges identical frames (the arm at rest)
    demos = tmp_path / "qs" / "demos" / "ReacherPenaltySparse-v0_ik_1000.npz"
    assert demos.read_bytes() == (shipped_demos / "demos" / demos.name).read_bytes()  # the cached recipe, used as is

    bc = run_in(
        wheel_venv,
        [str(wheel_venv / "sb3-demos"), "bc", "--algo", "td3", "--env", "ReacherPenaltySparse-v0", "--demos", str(demos),
         "--output", "bc_td3.zip", "--epochs", "2", "--no-progress-bar"],
        tmp_path,
    )  # fmt: skip
    assert f"hyperparameters of ReacherPenaltySparse-v0 from {Path(shipped).parent / 'td3.yml'}" in bc.stdout
    assert (tmp_path / "bc_td3.zip").is_file()
