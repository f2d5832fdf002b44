"""rl_zoo3 runs of the BC + pre-heating YAMLs.

The TD3 run is the one that makes the session's shared recipe (conftest.py's ``shipped_demos``): it
starts from an empty working directory, and its BC callback collects the demos on the fly. The other
algorithms start from a copy of that recipe (``seeded_cwd``), which is what their runs would collect,
to keep the suite fast.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import DDPG, PPO, SAC, TD3
from test_zoo_integration import continue_with_rl_zoo3, run

import sb3_demos_envs  # noqa: F401
from sb3_demos.policies.noise_base import NoiseBaseActorCriticPolicy

pytestmark = pytest.mark.integration
ENV_ID = "ReacherPenaltySparse-v0"
ALGOS = {"td3": TD3, "ddpg": DDPG, "sac": SAC, "ppo": PPO}


def test_td3_bc_yaml_collects_its_demos_clones_then_preheats(repo: Path, shipped_run: list[str], shipped_demos: Path) -> None:
    # conftest.py ran `rl_zoo3.train` of td3_bc.yml for 100 steps in the empty `shipped_demos` (SHIPPED_RUN)
    conf_file = shipped_run[shipped_run.index("--conf-file") + 1]
    assert Path(conf_file) == repo / "hyperparams" / "td3_bc.yml" and shipped_run[:2] == ["--algo", "td3"]
    check_bc_run("td3", (shipped_demos / "train_stdout.txt").read_text(), shipped_demos, collected=True)


@pytest.mark.parametrize("algo", ["ddpg", "ppo", "sac"])
def test_bc_yaml_clones_then_preheats(algo: str, repo: Path, seeded_cwd: Path) -> None:
    """Train ``hyperparams/<algo>_bc.yml`` for 100 steps in a folder that has its demos."""
    result = run(
        ["-m", "rl_zoo3.train", "--algo", algo, "--env", ENV_ID, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / f"{algo}_bc.yml"), "-n", "100", "--seed", "1",
         "--eval-freq", "-1", "--log-folder", "logs"],
        seeded_cwd,
    )  # fmt: skip
    check_bc_run(algo, result.stdout, seeded_cwd, collected=False)


def check_bc_run(algo: str, stdout: str, cwd: Path, collected: bool) -> None:
    """What a 100-step run of ``hyperparams/<algo>_bc.yml`` in ``cwd`` printed (``stdout``) and saved."""
    assert "behaviour cloning:" in stdout
    assert ("saved demonstrations to" in stdout) == collected
    model = ALGOS[algo].load(cwd / "logs" / algo / f"{ENV_ID}_1" / f"{ENV_ID}.zip")
    assert model.num_timesteps == (600 if algo == "ppo" else 100)
    if algo == "ppo":
        assert isinstance(model.policy, NoiseBaseActorCriticPolicy) and model.policy.noise_base == 0.05
    # 100 steps are inside the 600 pre-heating steps (PPO's first rollout is 600 steps whatever -n is):
    # the saved actor is still the cloned one, which solves the fixed-target task deterministically
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=0)
    for _ in range(21):
        obs, _, _, _, info = env.step(model.predict(obs, deterministic=True)[0])
    assert info["is_success"], info["distance"]
    assert np.isfinite(info["distance"])


def test_cli_bc_model_continues_with_rl_zoo3(repo: Path, tmp_path: Path) -> None:
    run(
        ["-m", "sb3_demos.cli", "collect", "--env", ENV_ID, "--episodes", "30", "--noise-std", "0.1",
         "--output", "demos/d.npz", "--no-progress-bar"],
        tmp_path,
    )  # fmt: skip
    run(
        ["-m", "sb3_demos.cli", "bc", "--algo", "td3", "--env", ENV_ID, "--demos", "demos/d.npz",
         "--output", "bc_td3.zip", "--epochs", "60", "--no-progress-bar"],
        tmp_path,
    )  # fmt: skip
    cloned = TD3.load(tmp_path / "bc_td3.zip")
    assert cloned.batch_size == 640  # built from hyperparams/td3.yml
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=0)
    for _ in range(21):
        obs, _, _, _, info = env.step(cloned.predict(obs, deterministic=True)[0])
    assert info["is_success"]
    continued = TD3.load(continue_with_rl_zoo3(repo, tmp_path, "bc_td3.zip", ENV_ID))
    assert continued.num_timesteps == 50


def test_residual_yaml_train_then_enjoy(repo: Path, tmp_path: Path) -> None:
    run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / "td3_residual.yml"), "-n", "200", "--seed", "1",
         "--eval-freq", "100", "--eval-episodes", "1", "--log-folder", "logs"],
        tmp_path,
    )  # fmt: skip
    evaluations = np.load(tmp_path / "logs" / "td3" / f"{ENV_ID}_1" / "evaluations.npz")
    # the eval env carries the same wrapper and IK base: the zero residual scores what the expert does
    np.testing.assert_array_equal(evaluations["results"][:, 0], [252.0, 252.0])
    enjoy = run(
        ["-m", "rl_zoo3.enjoy", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "sb3_demos_envs", "-f", "logs",
         "-n", "42", "--no-render"],
        tmp_path,
    )  # fmt: skip
    assert "Mean reward: 252.00" in enjoy.stdout
