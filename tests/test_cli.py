"""The ``sb3-demos`` command on any registered env: --gym-packages, shipped YAML entries, SB3 defaults, clear errors."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from stable_baselines3 import TD3

from sb3_demos.cli import main as cli_main
from sb3_demos.collection import collect_demos
from sb3_demos.demos import DemoDataset
from sb3_demos.hyperparams import get_path
from sb3_demos.zoo import make_zoo_model


class PendulumExpert:
    """Energy-pumping swing-up for Pendulum-v1 (any expert with ``predict`` works)."""

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True) -> Any:
        cos, _sin, velocity = np.asarray(observation, dtype=np.float64).T
        return np.clip(2.0 * np.sign(velocity * cos + 1e-3), -2.0, 2.0)[..., None].astype(np.float32), None


def test_hyperparams_prints_the_installed_path(capsys: pytest.CaptureFixture[str]) -> None:
    cli_main(["hyperparams", "td3_ddpgfd"])
    path = Path(capsys.readouterr().out.strip())
    assert path == get_path("td3_ddpgfd") and path.is_file() and path.name == "td3_ddpgfd.yml"
    cli_main(["hyperparams"])
    listed = capsys.readouterr().out.split()
    assert {"td3", "td3_ddpgfd", "td3_bc", "ppo_bc"} <= set(listed)
    with pytest.raises(SystemExit) as error:
        cli_main(["hyperparams", "td3_nope"])
    assert error.value.code == 2 and "no shipped hyperparameter file 'td3_nope'" in capsys.readouterr().err


def test_collect_on_a_foreign_env_records_the_bare_id(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    dataset = collect_demos("Pendulum-v1", PendulumExpert(), n_episodes=2, progress_bar=False)
    assert "penalty" not in capsys.readouterr().out  # no penalty zones on this env
    assert "penalty_episodes" not in dataset.metadata["summary"]
    output = tmp_path / "reacher.npz"
    cli_main(
        ["collect", "--env", "sb3_demos_envs:ReacherPenaltySparse-v0", "--gym-packages", "sb3_demos_envs",
         "--episodes", "1", "--output", str(output), "--no-progress-bar"]
    )  # fmt: skip
    loaded = DemoDataset.load(output)
    assert loaded.metadata["env_id"] == "ReacherPenaltySparse-v0"
    loaded.check_env_id("sb3_demos_envs:ReacherPenaltySparse-v0")  # the same env named either way
    with pytest.raises(ValueError, match="collected on 'ReacherPenaltySparse-v0', not on 'sb3_demos_envs:ReacherPenalty-v0'"):
        loaded.check_env_id("sb3_demos_envs:ReacherPenalty-v0")
    with pytest.raises(SystemExit) as error:
        cli_main(["collect", "--env", "Pendulum-v1", "--gym-packages", "no_such_env_package", "--output", str(output)])
    assert error.value.code == 2 and "cannot import the env package 'no_such_env_package'" in capsys.readouterr().err


def test_bc_uses_the_shipped_entry_or_states_the_defaults(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    demos = collect_demos("Pendulum-v1", PendulumExpert(), n_episodes=4, progress_bar=False, verbose=0).save(
        tmp_path / "pendulum.npz"
    )
    output = tmp_path / "bc_td3.zip"
    cli_main(["bc", "--algo", "td3", "--env", "Pendulum-v1", "--demos", str(demos), "--output", str(output),
              "--epochs", "2", "--no-progress-bar"])  # fmt: skip
    out = capsys.readouterr().out
    assert f"no entry for Pendulum-v1 in {get_path('td3')}: TD3 with SB3's defaults and MlpPolicy" in out
    assert TD3.load(output).policy.net_arch == [400, 300]  # SB3's TD3 default

    shipped = make_zoo_model("td3", "ReacherPenaltySparse-v0", verbose=0)
    assert shipped.batch_size == 640 and shipped.policy.net_arch == [256, 256] and shipped.learning_starts == 100
    assert shipped.action_noise is not None  # noise_type / noise_std went through rl_zoo3's preprocessing

    goal = make_zoo_model("td3", "ReacherPenaltyGoal-v0")
    assert "TD3 with SB3's defaults and MultiInputPolicy" in capsys.readouterr().out
    assert type(goal.policy).__name__ == "MultiInputPolicy"

    with pytest.raises(SystemExit) as error:
        cli_main(["bc", "--algo", "td3", "--env", "Pendulum-v1", "--demos", str(demos), "--output", str(output),
                  "--conf-file", str(tmp_path / "missing.yml")])  # fmt: skip
    assert error.value.code == 2 and "missing.yml does not exist" in capsys.readouterr().err


def test_algorithms_without_a_shipped_yaml_state_the_defaults(capsys: pytest.CaptureFixture[str]) -> None:
    model = make_zoo_model("a2c", "Pendulum-v1")
    assert "no shipped a2c.yml: A2C with SB3's defaults and MlpPolicy" in capsys.readouterr().out
    assert model.n_steps == 5  # SB3's A2C default
    with pytest.raises(ValueError, match="unknown algorithm 'nope'"):
        make_zoo_model("nope", "Pendulum-v1")
