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
    The order: one test that needs the shared 1000-demo recipe (its worker makes it,
    ``shipped_demos``, ~75 s, while the other has work), the integration tests that need nothing,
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


SHIPPED_RUN = ["--algo", "td3", "--env", "ReacherPenaltySparse-v0", "--gym-packages", "sb3_demos_envs",
               "--conf-file", str(REPO / "hyperparams" / "td3_bc.yml"), "-n", "100", "--seed", "1",
               "--eval-freq", "-1", "--log-folder", "logs"]  # fmt: skip
"""The ``rl_zoo3.train`` arguments of the run that makes :func:`shipped_demos` (test_zoo_bc checks it)."""


@pytest.fixture(scope="session")
def shipped_run() -> list[str]:
    """:data:`SHIPPED_RUN`, for the test that checks that run."""
    return SHIPPED_RUN


@pytest.fixture(scope="session")
def shipped_demos(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder whose ``demos/`` holds the shipped YAMLs' 1000-demo recipe for ReacherPenaltySparse-v0.

    Made once per test session and shared by the xdist workers (a file lock guards it) the way a user's
    first run makes it: ``rl_zoo3.train`` of ``hyperparams/td3_bc.yml`` for 100 steps (:data:`SHIPPED_RUN`)
    in this empty folder, which collects the recipe on the fly, clones it and pre-heats. The run's output is
    kept in ``train_stdout.txt`` and its model under ``logs/``: test_zoo_bc checks that run (its arguments
    from the fixture :func:`shipped_run`: a test cannot import this module, tests/sb3 has a ``conftest`` too), so the suite
    collects the 1000 episodes (~40 s) once instead of twice. Every ``*_ddpgfd``/``*_bc`` YAML names the
    same recipe (the file must be at ``hyperparams/td3_ddpgfd.yml``'s path), and the runs check a cached
    file against their own recipe.
    """
    import shutil

    import yaml
    from filelock import FileLock
    from launcher import run_env, run_module

    # per session: with xdist the workers' common parent folder, without it this session's own
    # (its parent, /tmp/pytest-of-<user>, outlives the session: a later session would reuse the run)
    base = tmp_path_factory.getbasetemp()
    root = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "shipped_demos"
    spec = yaml.safe_load((REPO / "hyperparams" / "td3_ddpgfd.yml").read_text())["ReacherPenaltySparse-v0"]
    recipe = root / spec["replay_buffer_kwargs"]["demos"]["path"]
    with FileLock(f"{root}.lock"):
        if not (root / "train_stdout.txt").exists():
            shutil.rmtree(root, ignore_errors=True)  # a run that failed in another worker starts over
            root.mkdir()
            result = run_module("rl_zoo3.train", SHIPPED_RUN, root, run_env())
            if result.returncode != 0 or not recipe.is_file():
                pytest.fail(f"the td3_bc.yml run made no {recipe}:\n{result.stdout[-3000:]}{result.stderr[-3000:]}")
            (root / "train_stdout.txt").write_text(result.stdout)
    return root


@pytest.fixture
def seeded_cwd(tmp_path: Path, shipped_demos: Path) -> Path:
    """An otherwise empty working directory with a copy of the shipped demo recipe in ``demos/``."""
    import shutil

    shutil.copytree(shipped_demos / "demos", tmp_path / "demos")
    return tmp_path
