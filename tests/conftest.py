from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
# one torch thread per process: the suite runs on two xdist workers (or more processes) at once
os.environ.setdefault("OMP_NUM_THREADS", "1")

REPO = Path(__file__).resolve().parents[1]
# tests/benchmarks/ imports the benchmark scripts by name, as they import each other (benchmarks/ is a
# folder of scripts, not a package); appended, so it shadows nothing (a second conftest.py there would clash
# with this one: pytest imports both as the module ``conftest``)
sys.path.append(str(REPO / "benchmarks"))


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Run the long tests first, so that the two xdist workers end together.

    With ``-n``, xdist hands the tests to the workers one at a time in this order
    (``--maxschedchunk=1`` in pyproject.toml's ``addopts``). In file order the rl_zoo3 runs
    (``integration``, 10-60 s each) came last and one worker could end a minute before the other.
    The order: one test that needs the shared 1000-demo recipe (its worker collects it,
    ``shipped_demos``, ~40 s, while the other has work), the integration tests that need nothing,
    those that use the recipe, then everything else. The sort is stable and the same on every
    worker, as xdist requires.
    """

    def group(item: pytest.Item) -> int:
        if item.get_closest_marker("integration") is None:
            return 2
        return 1 if "shipped_demos" in getattr(item, "fixturenames", ()) else 0

    items.sort(key=group)
    first_with_recipe = next((index for index, item in enumerate(items) if group(item) == 1), None)
    if first_with_recipe is not None:
        items.insert(0, items.pop(first_with_recipe))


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
