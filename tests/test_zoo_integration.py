"""Short real rl_zoo3 runs, each a process of its own (:mod:`launcher`), each from an empty working directory."""

from __future__ import annotations

import subprocess
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from launcher import run_env, run_module
from stable_baselines3 import TD3, HerReplayBuffer

import sb3_demos_envs  # noqa: F401  (registers the ids in this process)

pytestmark = pytest.mark.integration


def run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """``python -m <module> ...`` (``args``) in ``cwd`` via :func:`launcher.run_module`; the test fails unless it exits 0."""
    if args[0] != "-m":
        raise ValueError(f"run() takes python -m arguments, got {args[:2]}")
    result = run_module(args[1], args[2:], cwd, run_env())
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return result


def continue_with_rl_zoo3(repo: Path, cwd: Path, model_file: str, env_id: str, n_timesteps: int = 50) -> Path:
    """``rl_zoo3.train -i model_file`` (TD3, the shipped td3.yml) for ``n_timesteps``; the saved model's path."""
    run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", env_id, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / "td3.yml"), "-i", model_file, "-n", str(n_timesteps), "--seed", "1",
         "--eval-freq", "-1", "--log-folder", "logs"],
        cwd,
    )  # fmt: skip
    return cwd / "logs" / "td3" / f"{env_id}_1" / f"{env_id}.zip"


def train(repo: Path, cwd: Path, algo: str, env_id: str, conf: str, n_timesteps: int) -> Path:
    run(
        [
            "-m",
            "rl_zoo3.train",
            "--algo",
            algo,
            "--env",
            env_id,
            "--gym-packages",
            "sb3_demos_envs",
            "--conf-file",
            str(repo / "hyperparams" / conf),
            "-n",
            str(n_timesteps),
            "--seed",
            "1",
            "--eval-freq",
            "-1",
            "--log-folder",
            "logs",
        ],
        cwd,
    )
    return cwd / "logs" / algo / f"{env_id}_1"


def test_td3_train_enjoy_and_record_video(repo: Path, tmp_path: Path) -> None:
    run_dir = train(repo, tmp_path, "td3", "ReacherPenaltySparse-v0", "td3.yml", 300)
    model = TD3.load(run_dir / "ReacherPenaltySparse-v0.zip")
    assert model.num_timesteps == 300
    assert model.batch_size == 640 and model.tau == 0.01
    enjoy = run(
        [
            "-m",
            "rl_zoo3.enjoy",
            "--algo",
            "td3",
            "--env",
            "ReacherPenaltySparse-v0",
            "--gym-packages",
            "sb3_demos_envs",
            "-f",
            "logs",
            "-n",
            "42",
            "--no-render",
        ],
        tmp_path,
    )
    assert "Mean episode length: 21.00" in enjoy.stdout
    run(
        [
            "-m",
            "sb3_demos.cli.record_video",
            "--algo",
            "td3",
            "--env",
            "ReacherPenaltySparse-v0",
            "-f",
            "logs",
            "-n",
            "21",
            "-o",
            str(tmp_path / "videos"),
        ],
        tmp_path,
    )
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_her_on_the_goal_env(repo: Path, tmp_path: Path) -> None:
    run_dir = train(repo, tmp_path, "td3", "ReacherPenaltyGoal-v0", "td3_her.yml", 400)
    model = TD3.load(run_dir / "ReacherPenaltyGoal-v0.zip", env=gym.make("ReacherPenaltyGoal-v0"))
    assert model.replay_buffer_class is HerReplayBuffer
    assert model.replay_buffer_kwargs["n_sampled_goal"] == 4
    assert model.num_timesteps == 400
    assert set(model.observation_space.spaces) == {"observation", "achieved_goal", "desired_goal"}
    obs = {key: np.zeros(space.shape, dtype=np.float32) for key, space in model.observation_space.spaces.items()}
    assert model.predict(obs, deterministic=True)[0].shape == (3,)
