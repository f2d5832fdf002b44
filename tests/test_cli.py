"""The ``sb3-demos`` command on any registered env: --gym-packages, shipped YAML entries, SB3 defaults, clear errors."""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from stable_baselines3 import TD3

from sb3_demos.cli import main as cli_main
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset
from sb3_demos.hyperparams import get_path
from sb3_demos.cli.zoo import make_zoo_model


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
        cli_main(["collect", "--env", "Pendulum-v1", "--gym-packages", "no_such_env_package",
                  "--output", str(tmp_path / "other.npz")])  # fmt: skip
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

    pixels = collect_demos("ReacherPenaltyPixels-v0", n_episodes=3, progress_bar=False, verbose=0).save(tmp_path / "px.npz")
    cloned = tmp_path / "bc_pixels.zip"
    cli_main(["bc", "--algo", "td3", "--env", "ReacherPenaltyPixels-v0", "--demos", str(pixels), "--output", str(cloned),
              "--epochs", "1", "--no-progress-bar"])  # fmt: skip
    assert "TD3 with SB3's defaults and CnnPolicy" in capsys.readouterr().out
    model = TD3.load(cloned)
    assert type(model.policy).__name__ == "CnnPolicy" and model.observation_space.shape == (3, 64, 64)  # transposed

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


@pytest.mark.parametrize("arguments", [["--help"], ["--version"], ["collect", "--help"], ["bc", "--help"],
                                       ["dagger", "--help"], ["tune", "--help"], ["quickstart", "--help"]])  # fmt: skip
def test_help_imports_neither_torch_nor_sb3_nor_rl_zoo3(arguments: list[str]) -> None:
    import subprocess
    import sys

    probe = (
        "import sys\nfrom sb3_demos.cli import main\ntry:\n    main(sys.argv[1:])\nexcept SystemExit as exit:\n"
        "    assert exit.code in (0, None), exit.code\n"
        "print('heavy:' + ','.join(m for m in ('torch', 'stable_baselines3', 'rl_zoo3') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", probe, *arguments], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "heavy:"
    if arguments == ["--version"]:
        import sb3_demos

        assert done.stdout.splitlines()[0] == f"sb3-demos {sb3_demos.__version__}"
    elif arguments[0] in ("collect", "bc"):
        assert "(default: 200)" in done.stdout or "(default: 50)" in done.stdout  # defaults are shown
        assert arguments[0] != "collect" or "'fetch'" in done.stdout


def test_public_names_resolve_lazily_and_as_rl_zoo3_names_them() -> None:
    from rl_zoo3.utils import get_class_by_name

    import sb3_demos

    assert sorted(sb3_demos.__all__) == sorted([*sb3_demos._PUBLIC, "__version__"])
    for name in sb3_demos._PUBLIC:
        value = getattr(sb3_demos, name)
        assert getattr(importlib.import_module(sb3_demos._PUBLIC[name]), name) is value
        if isinstance(value, type):
            assert get_class_by_name(f"sb3_demos.{name}") is value
    with pytest.raises(AttributeError, match="no attribute 'DemoBuffer'"):
        _ = sb3_demos.DemoBuffer  # type: ignore[attr-defined]


def test_env_kwargs_take_json_or_rl_zoo3_key_value_pairs(tmp_path: Path) -> None:
    from sb3_demos.cli import build_parser

    parser = build_parser()
    common = ["collect", "--env", "ReacherPenaltySparse-v0", "--output", "x.npz", "--env-kwargs"]
    assert parser.parse_args([*common, '{"n_substeps": 4, "target": null}']).env_kwargs == {"n_substeps": 4, "target": None}
    parsed = parser.parse_args([*common, "n_substeps:4", "target:None", "link_lengths:(200, 140)", 'penalty_on:"arm"'])
    assert parsed.env_kwargs == {"n_substeps": 4, "target": None, "link_lengths": (200, 140), "penalty_on": "arm"}
    output = tmp_path / "small.npz"
    cli_main(["collect", "--env", "ReacherPenaltySparse-v0", "--episodes", "1", "--output", str(output),
              "--env-kwargs", "link_lengths:[200, 140]", "--no-progress-bar"])  # fmt: skip
    assert DemoDataset.load(output).metadata["env_kwargs"] == {"link_lengths": [200, 140]}
    with pytest.raises(SystemExit):
        cli_main(["collect", "--env", "ReacherPenaltySparse-v0", "--episodes", "1", "--output", str(output)])  # exists
    cli_main(["collect", "--env", "ReacherPenaltySparse-v0", "--episodes", "1", "--output", str(output), "--force",
              "--no-progress-bar"])  # fmt: skip
    assert DemoDataset.load(output).metadata["env_kwargs"] == {}


def test_a_function_of_env_and_observation_is_an_expert(tmp_path: Path) -> None:
    """Gymnasium's LunarLander heuristic, an expert nobody here wrote, through ``--expert module:function``."""
    import gymnasium as gym
    from gymnasium.envs.box2d.lunar_lander import heuristic

    from sb3_demos.data.experts import FunctionExpert, load_expert

    spec = "gymnasium.envs.box2d.lunar_lander:heuristic"
    env = gym.make("LunarLanderContinuous-v3")
    expert = load_expert(spec, env)
    assert isinstance(expert, FunctionExpert)
    observations = np.stack([env.reset(seed=seed)[0] for seed in range(4)])
    batch, _ = expert.predict(observations)
    assert batch.shape == (4, 2)
    for row, action in zip(observations, batch, strict=True):
        np.testing.assert_array_equal(action, heuristic(env.unwrapped, row))
        np.testing.assert_array_equal(expert.predict(row)[0], action)
    output = tmp_path / "lander.npz"
    cli_main(["collect", "--env", "LunarLanderContinuous-v3", "--expert", spec, "--episodes", "3", "--output", str(output),
              "--no-progress-bar"])  # fmt: skip
    dataset = DemoDataset.load(output)
    assert dataset.n_episodes == 3 and dataset.metadata["expert"] == spec
    assert (dataset.episode_returns() >= 200).all()  # the heuristic lands (100% of 30 episodes >= 200 here)
