"""rl_zoo3 runs of the Meta-World YAMLs: the scripted policy's demonstrations collected, IBRL trained, saved, enjoyed."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
import torch as th
import yaml
from stable_baselines3 import TD3
from test_zoo_integration import run

from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.data.demos import DemoDataset

pytest.importorskip("metaworld")
pytestmark = pytest.mark.integration
ENV_ID = "MetaWorld-coffee-push-v3"


def test_the_demos_yaml_ibrl_collects_3_scripted_demos_trains_and_enjoys(repo: Path, tmp_path: Path) -> None:
    run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / "td3_metaworld_demos.yml"), "-n", "300", "--seed", "1",
         "--hyperparams", "learning_starts:100", "--eval-freq", "-1", "--save-replay-buffer", "--log-folder", "logs"],
        tmp_path,
    )  # fmt: skip
    demos = DemoDataset.load(tmp_path / "demos" / f"{ENV_ID}_metaworld_3.npz")
    assert demos.n_episodes == 3 and demos.metadata["expert"] == "metaworld"
    assert demos.metadata["summary"]["success_rate"] == 1.0 and demos.terminated.sum() == 3  # ended on success
    assert demos.observations.dtype == np.float32  # type: ignore[union-attr]
    with (tmp_path / "logs" / "td3" / f"{ENV_ID}_1" / "replay_buffer.pkl").open("rb") as file:
        buffer = pickle.load(file)
    assert isinstance(buffer, DemoReplayBuffer) and buffer.n_demos == len(demos) and buffer.n_steps == 3
    model = TD3.load(tmp_path / "logs" / "td3" / f"{ENV_ID}_1" / f"{ENV_ID}.zip")
    assert model.policy.critic_layer_norm and model.policy_delay == 1 and model.target_policy_noise == 0.1  # IBRL's
    with th.no_grad():
        il = model.policy.il_actor(th.as_tensor(buffer.observations[:100, 0])).numpy()
    np.testing.assert_allclose(buffer.actions[:100, 0], il, rtol=0, atol=1e-6)  # warmup: il, up to learning_starts
    with th.no_grad():
        il_later = model.policy.il_actor(th.as_tensor(buffer.observations[100:300, 0])).numpy()
    executed_as_is = np.all(np.abs(buffer.actions[100:300, 0] - il_later) < 1e-6, axis=1)
    # then IBRL's acting (il_noise: false): a winning IL action as it is, the RL actor's proposal with its noise
    assert 0 < executed_as_is.sum() < 200
    (tmp_path / "demos" / f"{ENV_ID}_metaworld_3.npz").unlink()  # the IL policy is saved with the model
    result = run(
        ["-m", "rl_zoo3.enjoy", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "sb3_demos_envs",
         "-f", "logs", "-n", "100", "--no-render"],
        tmp_path,
    )  # fmt: skip
    assert "Success rate" in result.stdout  # rl_zoo3 reads is_success


def test_the_demo_yamls_add_only_the_demonstrations_to_the_vanilla_one(repo: Path) -> None:
    vanilla = yaml.safe_load((repo / "hyperparams" / "td3_metaworld.yml").read_text())
    for name, extra_policy, margin in (
        ("td3_metaworld_ddpgfd.yml", "sb3_demos.RLPDTD3Policy", ""),
        ("td3_metaworld_demos.yml", "sb3_demos.IBRLTD3Policy", ", act_margin=0.02"),  # the best found: IBRL, with a margin
    ):
        with_demos = yaml.safe_load((repo / "hyperparams" / name).read_text())
        assert set(with_demos) == set(vanilla) and len(vanilla) == 12
        for env_id, settings in vanilla.items():
            other = dict(with_demos[env_id])
            assert other.pop("policy") == extra_policy
            assert settings["policy_kwargs"].endswith(")"), env_id
            assert other.pop("policy_kwargs") == settings["policy_kwargs"][:-1] + margin + ")", env_id
            kwargs = other.pop("replay_buffer_kwargs")
            assert other.pop("replay_buffer_class") == "get_class_by_name('sb3_demos.DemoReplayBuffer')"
            other.pop("callback")
            expected = {key: value for key, value in settings.items() if key not in ("policy", "policy_kwargs", "n_steps")}
            assert other == expected, env_id
            assert kwargs["n_steps"] == settings["n_steps"] and kwargs["gamma"] == settings["gamma"]
            n_demos = 3 if settings["n_timesteps"] == 40_000 else 10
            assert kwargs["demos"]["n_episodes"] == n_demos and kwargs["demos"]["env_id"] == env_id


def test_the_clone_start_yaml_is_the_demo_yaml_plus_the_clone_recipe(repo: Path) -> None:
    demos = yaml.safe_load((repo / "hyperparams" / "td3_metaworld_ddpgfd.yml").read_text())
    clone = yaml.safe_load((repo / "hyperparams" / "td3_metaworld_bc.yml").read_text())
    assert set(clone) == set(demos)
    for env_id, settings in demos.items():
        other = dict(clone[env_id])
        assert other.pop("learning_starts") == 0 and settings["learning_starts"] == 5000
        callbacks = other.pop("callback")
        assert callbacks[0] == "sb3_demos.DemoBufferCallback" and callbacks[0] == settings["callback"][0]
        recipe = other["replay_buffer_kwargs"]["demos"]
        bc, preheat, actor_lr, term = (next(iter(entry.items())) for entry in callbacks[1:])
        assert bc == (
            "sb3_demos.BCCallback",
            {"demos": recipe, "n_epochs": 1000, "validation_fraction": 0.0, "progress_bar": False},
        )
        assert preheat == ("sb3_demos.PreheatCallback", {"n_steps": 2000})
        assert actor_lr[0] == "sb3_demos.ActorLearningRateCallback" and actor_lr[1]["warmup_start"] == 2000
        assert term == ("sb3_demos.BCRegularizerCallback", {"demos": recipe, "alpha": 2.5, "q_filter": True})
        assert other == {key: value for key, value in settings.items() if key not in ("learning_starts", "callback")}


def test_the_clone_start_yaml_acts_as_the_clone_while_pre_heating(repo: Path, tmp_path: Path) -> None:
    env_id = "MetaWorld-assembly-v3"
    run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", env_id, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / "td3_metaworld_bc.yml"), "-n", "200", "--seed", "1",
         "--eval-freq", "-1", "--log-folder", "logs"],
        tmp_path,
    )  # fmt: skip
    demos = DemoDataset.load(tmp_path / "demos" / f"{env_id}_metaworld_3.npz")
    model = TD3.load(tmp_path / "logs" / "td3" / f"{env_id}_1" / f"{env_id}.zip", device="cpu")
    actions, _ = model.predict(demos.observations, deterministic=True)  # type: ignore[arg-type]
    import gymnasium as gym

    import sb3_demos_envs  # noqa: F401

    untrained = TD3("MlpPolicy", gym.make(env_id), seed=1, policy_kwargs={"net_arch": [256, 256]})
    fresh, _ = untrained.predict(demos.observations, deterministic=True)  # type: ignore[arg-type]
    error, fresh_error = np.abs(actions - demos.actions).mean(), np.abs(fresh - demos.actions).mean()
    assert error < 0.1 < fresh_error  # the actor is the clone (frozen for the first 2000 steps), not a random one


@pytest.mark.parametrize(
    ("conf", "buffer_class"), [("td3_metaworld.yml", "NStepReplayBuffer"), ("td3_metaworld_ddpgfd.yml", "DemoReplayBuffer")]
)
def test_vanilla_and_demo_yamls_train_with_3_step_returns(conf: str, buffer_class: str, repo: Path, tmp_path: Path) -> None:
    run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", "MetaWorld-reach-v3", "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / conf), "-n", "200", "--seed", "1",
         "--hyperparams", "learning_starts:100", "--eval-freq", "-1", "--save-replay-buffer", "--log-folder", "logs"],
        tmp_path,
    )  # fmt: skip
    with (tmp_path / "logs" / "td3" / "MetaWorld-reach-v3_1" / "replay_buffer.pkl").open("rb") as file:
        buffer = pickle.load(file)
    assert type(buffer).__name__ == buffer_class and buffer.n_steps == 3 and buffer.gamma == 0.99
    assert buffer.pos == 200


def test_the_residual_yaml_changes_only_what_the_residual_needs(repo: Path) -> None:
    vanilla = yaml.safe_load((repo / "hyperparams" / "td3_metaworld.yml").read_text())
    residual = yaml.safe_load((repo / "hyperparams" / "td3_metaworld_residual.yml").read_text())
    assert set(residual) == set(vanilla)
    for env_id, settings in vanilla.items():
        other = dict(residual[env_id])
        assert other.pop("policy") == "sb3_demos.ResidualTD3Policy"
        assert other.pop("env_wrapper") == [{"sb3_demos.ResidualActionWrapper": {"base": "metaworld", "residual_scale": 0.2}}]
        assert other.pop("callback") == [{"sb3_demos.PreheatCallback": {"n_steps": 1000, "noise_scale": 1.0}}]
        assert other.pop("learning_starts") == 0
        assert other.pop("noise_std") * 0.2 == pytest.approx(settings["noise_std"])  # the same noise in action units
        expected = {key: value for key, value in settings.items() if key not in ("policy", "learning_starts", "noise_std")}
        assert other == expected, env_id


def test_the_gated_residual_yaml_is_the_residual_yaml_with_the_gated_policy_and_its_margin(repo: Path) -> None:
    residual = yaml.safe_load((repo / "hyperparams" / "td3_metaworld_residual.yml").read_text())
    gated = yaml.safe_load((repo / "hyperparams" / "td3_metaworld_gated_residual.yml").read_text())
    assert set(gated) == set(residual)
    for env_id, settings in residual.items():
        kwargs = settings["policy_kwargs"]
        assert kwargs.endswith(")"), env_id
        margin = kwargs[:-1] + ", act_margin=0.02)"
        expected = {**settings, "policy": "sb3_demos.GatedResidualTD3Policy", "policy_kwargs": margin}
        assert gated[env_id] == expected, env_id


@pytest.mark.parametrize("conf", ["td3_metaworld_residual.yml", "td3_metaworld_gated_residual.yml"])
def test_the_residual_yamls_start_from_the_scripted_policy(repo: Path, tmp_path: Path, conf: str) -> None:
    run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", "MetaWorld-reach-v3", "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / conf), "-n", "200", "--seed", "1",
         "--eval-freq", "-1", "--log-folder", "logs"],
        tmp_path,
    )  # fmt: skip
    import gymnasium as gym
    from stable_baselines3 import TD3

    import sb3_demos_envs  # noqa: F401
    from sb3_demos import ResidualActionWrapper
    from sb3_demos_envs.metaworld_experts import MetaWorldExpert

    model = TD3.load(tmp_path / "logs" / "td3" / "MetaWorld-reach-v3_1" / "MetaWorld-reach-v3.zip", device="cpu")
    env = ResidualActionWrapper(gym.make("MetaWorld-reach-v3"), base="metaworld", residual_scale=0.2)
    obs, _ = env.reset(seed=3)
    residual, _ = model.predict(obs, deterministic=True)
    assert np.all(np.abs(residual) <= 1) and np.allclose(residual, 0)  # the actor is frozen for the first 1000 steps
    scripted, _ = MetaWorldExpert("reach-v3").predict(obs[None], deterministic=True)
    info = env.step(residual)[4]
    np.testing.assert_array_equal(info["base_action"], scripted[0])  # what was executed: the scripted action
