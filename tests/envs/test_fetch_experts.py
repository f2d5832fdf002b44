"""The scripted Fetch experts: quality on seeded episodes, SB3's predict protocol, batched = one by one."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

from sb3_demos_envs.fetch_experts import FetchPushExpert, make_fetch_expert

gymnasium_robotics = pytest.importorskip("gymnasium_robotics")
gym.register_envs(gymnasium_robotics)

FETCH_IDS = ["FetchReach-v4", "FetchPush-v4", "FetchPickAndPlace-v4"]


def run_episode(env: gym.Env, expert: object, seed: int) -> bool:
    observation, _ = env.reset(seed=seed)
    for _ in range(50):
        observation, _, _, _, info = env.step(expert.predict(observation)[0])  # type: ignore[attr-defined]
    return bool(info["is_success"])


@pytest.mark.parametrize("env_id", FETCH_IDS)
def test_expert_solves_seeded_episodes(env_id: str) -> None:
    env = gym.make(env_id)
    expert = make_fetch_expert(env_id)
    assert [run_episode(env, expert, seed) for seed in range(10)] == [True] * 10


def test_a_naive_pusher_fails_where_the_expert_succeeds() -> None:
    """Pushing straight at the goal from wherever the gripper is: the expert's approach matters."""
    env = gym.make("FetchPush-v4")

    class Naive:
        def predict(self, observation: dict, **kwargs: object) -> tuple[np.ndarray, None]:
            grip, obj = observation["observation"][:3], observation["observation"][3:6]
            target = obj if np.linalg.norm(obj - grip) > 0.03 else observation["desired_goal"]
            return np.append(np.clip(10 * (target - grip), -1, 1), -1.0).astype(np.float32), None

    naive = [run_episode(env, Naive(), seed) for seed in range(10)]
    assert sum(naive) < 8 and all(run_episode(env, FetchPushExpert(), seed) for seed in range(10))


@pytest.mark.parametrize("env_id", FETCH_IDS)
def test_predict_protocol_batched_equals_one_by_one(env_id: str) -> None:
    env = gym.make(env_id)
    expert = make_fetch_expert(env_id)
    observations = []
    for seed in range(6):
        observation, _ = env.reset(seed=seed)
        for _ in range(seed * 3):  # different phases of the task
            observation, *_ = env.step(expert.predict(observation)[0])
        observations.append(observation)
    batch = {key: np.stack([o[key] for o in observations]) for key in observations[0]}
    actions, state = expert.predict(batch, state=None, episode_start=np.ones(6, dtype=bool), deterministic=True)
    assert state is None and actions.shape == (6, 4) and actions.dtype == np.float32
    assert np.abs(actions).max() <= 1.0
    np.testing.assert_array_equal(actions, np.stack([expert.predict(o)[0] for o in observations]))


def test_resolution_and_bad_input() -> None:
    from sb3_demos.data.experts import load_expert

    assert type(load_expert("fetch", gym.make("FetchPush-v4"))).__name__ == "FetchPushExpert"
    assert type(make_fetch_expert("gymnasium_robotics:FetchPickAndPlace-v4")).__name__ == "FetchPickAndPlaceExpert"
    with pytest.raises(ValueError, match="no scripted Fetch expert for 'FetchSlide-v4'"):
        make_fetch_expert("FetchSlide-v4")
    with pytest.raises(ValueError, match="no scripted Fetch expert"):
        load_expert("fetch", gym.make("Pendulum-v1"))
    with pytest.raises(TypeError, match="Dict observation"):
        make_fetch_expert("FetchReach-v4").predict(np.zeros(10))


def test_importing_the_env_package_needs_neither_robotics_nor_sb3() -> None:
    heavy = "('gymnasium_robotics', 'mujoco', 'torch', 'stable_baselines3')"
    code = f"import sys, sb3_demos_envs; print(sorted(m for m in {heavy} if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


def test_collect_fetch_demos_from_the_cli(tmp_path: object) -> None:
    from pathlib import Path

    from sb3_demos.cli import main as cli_main
    from sb3_demos.data.demos import DemoDataset

    output = Path(str(tmp_path)) / "push.npz"
    cli_main(["collect", "--env", "FetchPush-v4", "--gym-packages", "gymnasium_robotics", "--expert", "fetch",
              "--episodes", "2", "--output", str(output), "--no-progress-bar"])  # fmt: skip
    demos = DemoDataset.load(output)
    assert isinstance(demos.observations, dict) and demos.observations["observation"].shape == (100, 25)
    assert demos.metadata["env_id"] == "FetchPush-v4" and demos.metadata["summary"]["success_rate"] == 1.0
    assert demos.truncated.sum() == 2 and not demos.terminated.any()
