from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
# one torch thread per process: the suite runs on two xdist workers (or more processes) at once
os.environ.setdefault("OMP_NUM_THREADS", "1")

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session", autouse=True)
def sb3_log_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One folder for the logger folders SB3 makes on every ``learn`` without a log folder.

    SB3's ``configure(folder=None)`` creates ``$TMPDIR/SB3-<date>`` (empty unless logging to files)
    for each run; a test session made about 700 of them in /tmp. With ``SB3_LOGDIR`` they all go to
    this one, under pytest's own temporary folders (subprocesses inherit it).
    """
    folder = tmp_path_factory.getbasetemp() / "sb3_logs"
    folder.mkdir(exist_ok=True)
    os.environ.setdefault("SB3_LOGDIR", str(folder))
    return folder


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def shipped_demos(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder whose ``demos/`` holds the shipped YAMLs' 1000-demo recipe for ReacherPenaltySparse-v0.

    Collected once per test session and shared by the xdist workers (a file lock guards it): the
    recipe is read from ``hyperparams/td3_ddpgfd.yml``, the same one every ``*_ddpgfd``/``*_bc``
    YAML names, and the runs check a cached file against their own recipe. The integration tests
    that must show on-the-fly collection start from an empty directory instead.
    """
    import yaml
    from filelock import FileLock

    from sb3_demos.data.recipes import DemoRecipe

    root = tmp_path_factory.getbasetemp().parent / "shipped_demos"
    root.mkdir(exist_ok=True)
    spec = yaml.safe_load((REPO / "hyperparams" / "td3_ddpgfd.yml").read_text())["ReacherPenaltySparse-v0"]
    spec = dict(spec["replay_buffer_kwargs"]["demos"])
    with FileLock(str(root / ".lock")):
        if not (root / spec["path"]).exists():
            DemoRecipe.from_spec({**spec, "path": str(root / spec["path"])}).load_or_collect(progress_bar=False)
    return root


@pytest.fixture
def seeded_cwd(tmp_path: Path, shipped_demos: Path) -> Path:
    """An otherwise empty working directory with a copy of the shipped demo recipe in ``demos/``."""
    import shutil

    shutil.copytree(shipped_demos / "demos", tmp_path / "demos")
    return tmp_path
