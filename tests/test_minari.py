"""Minari datasets (``minari:<dataset_id>``): exact conversion both ways, Minari's own files, recipes, the CLI, errors."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from launcher import run_module

import sb3_demos_envs  # noqa: F401
from sb3_demos.data import minari_datasets
from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset
from sb3_demos.data.recipes import DemoRecipe, load_demos, save_demos

minari = pytest.importorskip("minari")
from minari.data_collector import EpisodeBuffer  # noqa: E402

FIELDS = ("actions", "rewards", "terminated", "truncated", "episode_ids")


@pytest.fixture(autouse=True)
def datasets_root(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    root = tmp_path / "minari"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(root))
    return root


def assert_same_data(a: DemoDataset, b: DemoDataset) -> None:
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and np.array_equal(x, y), name
    for name in ("observations", "next_observations"):
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, dict):
            assert isinstance(y, dict) and set(x) == set(y)  # Minari stores Dict keys sorted: order carries no meaning
            for key in x:
                assert x[key].dtype == y[key].dtype and np.array_equal(x[key], y[key]), (name, key)
        else:
            assert x.dtype == y.dtype and np.array_equal(x, y), name


@pytest.mark.parametrize("env_id", ["ReacherPenaltyRandomSparse-v0", "ReacherPenaltyGoal-v0"])
def test_npz_to_minari_and_back_is_exact(env_id: str, tmp_path: Path) -> None:
    dataset = collect_demos(env_id, n_episodes=4, noise_std=0.1, seed=2, progress_bar=False, verbose=0)
    dataset.save(tmp_path / "d.npz")
    original = DemoDataset.load(tmp_path / "d.npz")
    assert save_demos(original, "minari:reacher/test-v0") == "minari:reacher/test-v0"
    loaded = load_demos("minari:reacher/test-v0")
    assert_same_data(original, loaded)
    # the collection metadata travels; the Minari provenance is added
    assert {k: v for k, v in loaded.metadata.items() if k != "minari"} == original.metadata
    assert loaded.metadata["minari"]["dataset_id"] == "reacher/test-v0"
    # Minari's own view: N + 1 observations per episode, the env recoverable from the spec
    raw = minari.load_dataset("reacher/test-v0")
    assert raw.total_episodes == 4 and raw.total_steps == len(original)
    env = raw.recover_environment()
    assert env.spec is not None and env.spec.id == env_id
    first = next(iter(raw.iterate_episodes()))
    n = int((original.episode_ids == 0).sum())
    obs = first.observations["observation"] if isinstance(first.observations, dict) else first.observations
    assert len(obs) == n + 1
    # and back to a .npz through the CLI's code path
    save_demos(loaded, tmp_path / "back.npz")
    assert_same_data(original, DemoDataset.load(tmp_path / "back.npz"))


def test_dataset_written_by_minari_itself_loads(tmp_path: Path) -> None:
    """No project code writes it: termination and truncation kept apart, spaces checked against the env."""
    env = gym.make("ReacherPenaltyRandomSparse-v0")
    rng = np.random.default_rng(0)
    buffers = []
    for index, (length, terminated) in enumerate([(5, True), (7, False)]):
        obs = rng.uniform(-0.5, 0.5, size=(length + 1, *env.observation_space.shape)).astype(np.float32)
        actions = rng.uniform(-1, 1, size=(length, *env.action_space.shape)).astype(np.float32)
        ends = np.zeros(length, dtype=bool)
        ends[-1] = True
        buffers.append(
            EpisodeBuffer(
                id=index, observations=obs, actions=actions, rewards=rng.normal(size=length),
                terminations=ends if terminated else np.zeros(length, bool),
                truncations=np.zeros(length, bool) if terminated else ends,
            )
        )  # fmt: skip
    with pytest.warns(UserWarning):  # Minari asks for an author and a permalink
        minari.create_dataset_from_buffers("external/reacher-v1", buffers, env=env, algorithm_name="random")
    dataset = load_demos("minari:external/reacher-v1")
    assert len(dataset) == 12 and dataset.n_episodes == 2
    assert dataset.terminated.tolist() == [False] * 4 + [True] + [False] * 7
    assert dataset.truncated.tolist() == [False] * 11 + [True]
    np.testing.assert_array_equal(dataset.observations[:5], buffers[0].observations[:5])
    np.testing.assert_array_equal(dataset.next_observations[:5], buffers[0].observations[1:])
    assert dataset.rewards.dtype == np.float64  # kept as Minari stored it
    assert dataset.metadata["env_id"] == "ReacherPenaltyRandomSparse-v0" and dataset.metadata["expert"] == "random"
    dataset.check_env_id("ReacherPenaltyRandomSparse-v0")
    with pytest.raises(ValueError, match="collected on 'ReacherPenaltyRandomSparse-v0', not on 'ReacherPenaltyGoal-v0'"):
        dataset.check_env_id("ReacherPenaltyGoal-v0")
    goal_env = gym.make("ReacherPenaltyGoal-v0")
    with pytest.raises(ValueError, match="Box observations, the env has Dict"):
        dataset.check_spaces(goal_env.observation_space, goal_env.action_space)
    # usable wherever demonstrations are: the Box demo buffer takes it
    buffer = DemoReplayBuffer(100, env.observation_space, env.action_space, demos="minari:external/reacher-v1", demo_ratio=0.5)
    buffer.load_demos()
    assert buffer.n_demos == 12


def test_incomplete_minari_episode_is_refused() -> None:
    env = gym.make("ReacherPenaltyRandomSparse-v0")
    obs = np.zeros((4, *env.observation_space.shape), np.float32)
    buffer = EpisodeBuffer(id=0, observations=obs, actions=np.zeros((3, 3), np.float32), rewards=[0.0] * 3,
                           terminations=[False] * 3, truncations=[False] * 3)  # fmt: skip
    with pytest.warns(UserWarning):
        minari.create_dataset_from_buffers("external/cut-v0", [buffer], env=env)
    with pytest.raises(ValueError, match="episode 0 ends with neither a termination nor a truncation"):
        load_demos("minari:external/cut-v0")


def test_errors_name_the_problem_and_write_nothing(tmp_path: Path, datasets_root: Path) -> None:
    with pytest.raises(FileNotFoundError, match="no local Minari dataset 'nothing/here-v0'"):
        load_demos("minari:nothing/here-v0")
    with pytest.raises(ValueError, match="'minari:<dataset_id>'"):
        minari_datasets.dataset_id_of("minari:")
    dataset = collect_demos("ReacherPenaltyRandomSparse-v0", n_episodes=2, progress_bar=False, verbose=0)
    with pytest.raises(ValueError, match="Malformed dataset ID"):
        save_demos(dataset, "minari:no version")
    # not contiguous: a next observation that is not the following observation
    broken = DemoDataset(**{**dataset.__dict__, "next_observations": dataset.next_observations + 1.0})
    with pytest.raises(ValueError, match=r"episode 0: next_observations\[0\] differs from observations\[1\]"):
        save_demos(broken, "minari:reacher/broken-v0")
    # an env that cannot be made: refused before anything is written
    other = DemoDataset(**{**dataset.__dict__, "metadata": {**dataset.metadata, "env_id": "NoSuchEnv-v0"}})
    with pytest.raises(ValueError, match="cannot make 'NoSuchEnv-v0'"):
        save_demos(other, "minari:reacher/other-v0")
    assert not minari_datasets.exists("reacher/broken-v0") and not minari_datasets.exists("reacher/other-v0")
    assert [p.name for p in datasets_root.iterdir() if p.name.startswith(".")] == []  # no staging folder left
    save_demos(dataset, "minari:reacher/once-v0")
    with pytest.raises(ValueError, match="already exists"):
        save_demos(dataset, "minari:reacher/once-v0")


def test_recipe_collects_into_minari_once_and_checks_it() -> None:
    spec = {"path": "minari:reacher/recipe-v0", "env_id": "ReacherPenaltyRandomSparse-v0", "n_episodes": 3, "seed": 4}
    first = DemoRecipe.from_spec(spec).load_or_collect(progress_bar=False)
    assert minari_datasets.exists("reacher/recipe-v0")
    second = load_demos(spec)  # cached: loaded, not collected again
    assert_same_data(first, second)
    with pytest.raises(ValueError, match="collected with n_episodes=3, the recipe asks for n_episodes=5"):
        load_demos({**spec, "n_episodes": 5})


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return run_module("sb3_demos.cli", list(args), cwd, dict(os.environ))


def test_cli_collect_convert_info(tmp_path: Path) -> None:
    env_id = "ReacherPenaltyRandomSparse-v0"
    done = run_cli("collect", "--env", env_id, "--episodes", "3", "--noise-std", "0.1", "--output", "minari:cli/ik-3-v0",
                   "--no-progress-bar", cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "saved 63 transitions to minari:cli/ik-3-v0" in done.stdout
    done = run_cli("convert", "minari:cli/ik-3-v0", "ik3.npz", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    done = run_cli("convert", "ik3.npz", "minari:cli/ik-3-copy-v0", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert_same_data(load_demos("minari:cli/ik-3-v0"), load_demos("minari:cli/ik-3-copy-v0"))
    reference = collect_demos(env_id, n_episodes=3, noise_std=0.1, progress_bar=False, verbose=0)
    assert_same_data(reference, DemoDataset.load(tmp_path / "ik3.npz"))
    info = run_cli("info", "minari:cli/ik-3-v0", cwd=tmp_path)
    assert info.returncode == 0, info.stderr
    lines = dict(line.strip().split(":", 1) for line in info.stdout.splitlines()[1:] if ":" in line and "  " in line[:4])
    assert lines["env id"].strip() == env_id
    assert lines["episodes"].strip() == "3 (0 terminated, 3 truncated)"
    assert lines["transitions"].strip().startswith("63 ")
    returns = reference.episode_returns()
    assert f"mean {returns.mean():.2f}" in lines["return"]
    assert lines["success rate"].strip() == f"{reference.metadata['summary']['success_rate']:.1%}"
    assert json.loads(next(line for line in info.stdout.splitlines() if "minari:" in line and "{" in line).split(": ", 1)[1])
    # a destination that exists, or an unknown id: exit 2 with one line, nothing half-written
    for args in (("convert", "ik3.npz", "minari:cli/ik-3-v0"), ("info", "minari:cli/unknown-v0")):
        failed = run_cli(*args, cwd=tmp_path)
        assert failed.returncode == 2 and "error:" in failed.stderr and "Traceback" not in failed.stderr, failed.stderr


def test_her_demo_buffer_and_bc_take_a_minari_dataset() -> None:
    """Dict observations from Minari, in the goal-conditioned demo buffer and in behaviour cloning."""
    from stable_baselines3 import TD3
    from stable_baselines3.common.env_util import make_vec_env

    from sb3_demos.methods.bc import behaviour_clone
    from sb3_demos.buffers.her_buffer import DemoHerReplayBuffer

    env_id = "ReacherPenaltyGoal-v0"
    dataset = collect_demos(env_id, n_episodes=3, noise_std=0.1, progress_bar=False, verbose=0)
    save_demos(dataset, "minari:goal/ik-3-v0")
    venv = make_vec_env(env_id)
    buffer = DemoHerReplayBuffer(
        100, venv.observation_space, venv.action_space, venv, device="cpu", demos="minari:goal/ik-3-v0", demo_ratio=0.5
    )
    buffer.load_demos()
    assert buffer.n_demos == len(dataset)
    for key, value in dataset.observations.items():
        np.testing.assert_array_equal(buffer.demo_observations[key], value)
    model = TD3("MultiInputPolicy", venv, seed=0, policy_kwargs={"net_arch": [32]})
    result = behaviour_clone(model, "minari:goal/ik-3-v0", n_epochs=3, progress_bar=False, verbose=0)
    assert result.n_train + result.n_validation == len(dataset)
