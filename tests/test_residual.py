from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import torch as th
import pytest
from stable_baselines3 import DDPG, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from sb3_demos.policies.gated_residual import GatedResidualTD3Policy
from sb3_demos.policies.residual import ResidualActorCriticPolicy, ResidualSACPolicy, ResidualTD3Policy
from sb3_demos.policies.residual_wrapper import ResidualActionWrapper
from sb3_demos_envs import IKExpert

ENV_ID = "ReacherPenaltyRandomSparse-v0"
POLICIES = {TD3: ResidualTD3Policy, DDPG: ResidualTD3Policy, SAC: ResidualSACPolicy, PPO: ResidualActorCriticPolicy}


@pytest.mark.parametrize(
    ("algo", "policy"), [*POLICIES.items(), (TD3, GatedResidualTD3Policy), (DDPG, GatedResidualTD3Policy)]
)
def test_zero_residual_reproduces_the_base_exactly(algo: type[BaseAlgorithm], policy: type[BasePolicy]) -> None:
    env = ResidualActionWrapper(gym.make(ENV_ID), base="ik")
    model = algo(policy, env, seed=0, policy_kwargs={"net_arch": [64, 64]})
    reference = gym.make(ENV_ID)
    expert = IKExpert(reference)
    for episode in range(3):
        obs, _ = env.reset(seed=episode)
        ref_obs, _ = reference.reset(seed=episode)
        total = ref_total = 0.0
        for _ in range(21):
            action, _ = model.predict(obs, deterministic=True)
            assert not action.any()  # exactly zero correction
            obs, reward, _, _, info = env.step(action)
            ref_action, _ = expert.predict(ref_obs)
            ref_obs, ref_reward, _, _, _ = reference.step(ref_action)
            np.testing.assert_array_equal(info["base_action"], ref_action)
            np.testing.assert_array_equal(obs, ref_obs)
            total += float(reward)
            ref_total += float(ref_reward)
        assert total == ref_total


def test_the_buffer_stores_residual_actions() -> None:
    env = ResidualActionWrapper(gym.make(ENV_ID), base="ik")
    noise = NormalActionNoise(np.zeros(3), np.full(3, 0.3))
    model = TD3(ResidualTD3Policy, env, seed=0, learning_starts=0, action_noise=noise, batch_size=32)
    residuals: list[np.ndarray] = []

    class Record(BaseCallback):
        def _on_step(self) -> bool:
            residuals.append(self.locals["infos"][0]["residual_action"].copy())
            return True

    model.learn(40, callback=Record())
    stored = model.replay_buffer.actions[:40, 0]
    np.testing.assert_allclose(stored, np.stack(residuals), atol=1e-6)
    assert np.abs(stored).max() <= 1 and np.abs(stored).max() > 0.1


def test_executed_action_is_the_clipped_sum() -> None:
    env = ResidualActionWrapper(gym.make(ENV_ID), base="ik", residual_scale=0.5)
    env.reset(seed=0)
    base = env._base_action.copy()
    residual = np.array([1.0, -1.0, 0.4], dtype=np.float32)
    before = np.array(env.unwrapped.arm.angles())
    _, _, _, _, info = env.step(residual * 3)  # out of range: clipped to [-1, 1] first
    np.testing.assert_array_equal(info["residual_action"], np.clip(residual * 3, -1, 1))
    executed = np.clip(base + 0.5 * np.clip(residual * 3, -1, 1), -1, 1)
    realised = (np.array(env.unwrapped.arm.angles()) - before) / env.unwrapped.max_joint_step
    np.testing.assert_allclose(realised, executed, atol=0.02)


def test_base_sees_raw_observations_inside_vec_normalize() -> None:
    seen: list[np.ndarray] = []

    class Spy:
        def predict(self, observation, state=None, episode_start=None, deterministic=True):  # type: ignore[no-untyped-def]
            seen.append(np.array(observation))
            return np.zeros(3, dtype=np.float32), state

    venv = VecNormalize(DummyVecEnv([lambda: ResidualActionWrapper(gym.make(ENV_ID), base=Spy())]))
    venv.reset()
    for _ in range(5):
        venv.step(np.zeros((1, 3), dtype=np.float32))
    np.testing.assert_array_equal(seen[-1], venv.get_original_obs()[0])
    assert not np.allclose(venv.normalize_obs(venv.get_original_obs())[0], seen[-1])


def test_observe_base_action_appends_it() -> None:
    env = ResidualActionWrapper(gym.make(ENV_ID), base="ik", observe_base_action=True)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.shape == (19,) and obs.shape == (19,)
    assert env.observation_space.contains(obs)
    np.testing.assert_allclose(obs[16:], IKExpert(env).predict(obs[:16])[0], atol=1e-6)
    with pytest.raises(TypeError, match="Box observation"):
        ResidualActionWrapper(gym.make("ReacherPenaltyGoal-v0"), observe_base_action=True)


def test_model_file_as_base(tmp_path: Path) -> None:
    model = TD3("MlpPolicy", gym.make(ENV_ID), seed=3)
    model.save(tmp_path / "base.zip")
    env = ResidualActionWrapper(gym.make(ENV_ID), base=str(tmp_path / "base.zip"))
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(env._base_action, model.predict(obs, deterministic=True)[0], atol=1e-7)


def test_bad_inputs() -> None:
    env = ResidualActionWrapper(gym.make(ENV_ID))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0, 0]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(2))
    for scale in (0.0, -0.1, float("nan"), float("inf"), True, "0.2"):
        with pytest.raises(ValueError, match=r"`residual_scale` must be a finite number > 0, got"):
            ResidualActionWrapper(gym.make(ENV_ID), residual_scale=scale)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="Box action space"):
        ResidualActionWrapper(gym.make("CartPole-v1"))
    with pytest.raises(ValueError, match="unknown expert"):
        ResidualActionWrapper(gym.make(ENV_ID), base="nonsense")


def test_demos_on_a_residual_env_become_residual_actions(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from stable_baselines3.common.env_util import make_vec_env

    from sb3_demos.methods.bc import BCRegularizerCallback, behaviour_clone
    from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
    from sb3_demos.buffers.callbacks import DemoBufferCallback
    from sb3_demos.data.collection import collect_demos
    from sb3_demos.policies.residual_wrapper import demos_for_env

    dataset = collect_demos(ENV_ID, n_episodes=3, noise_std=0.3, seed=0, progress_bar=False, verbose=0)
    path = dataset.save(tmp_path / "demos.npz")
    wrapper_kwargs = {"base": "ik", "residual_scale": 0.2}
    venv = make_vec_env(ENV_ID, n_envs=1, wrapper_class=ResidualActionWrapper, wrapper_kwargs=wrapper_kwargs)
    converted = demos_for_env(dataset, venv, verbose=0)
    ik = IKExpert(gym.make(ENV_ID))
    expected = (dataset.actions - ik.predict(dataset.observations)[0]) / 0.2
    np.testing.assert_allclose(converted.actions, np.clip(expected, -1, 1), atol=1e-6)
    n_clipped = int((np.abs(expected) > 1).any(axis=1).sum())
    assert converted.metadata["residual"] == {"base": "ik", "residual_scale": 0.2, "n_clipped": n_clipped} and n_clipped > 0
    assert demos_for_env(converted, venv) is converted  # already residual: unchanged
    assert demos_for_env(dataset, make_vec_env(ENV_ID, n_envs=1)) is dataset  # plain env: unchanged

    def model() -> TD3:
        return TD3(
            ResidualTD3Policy, make_vec_env(ENV_ID, wrapper_class=ResidualActionWrapper, wrapper_kwargs=wrapper_kwargs),
            learning_starts=0, batch_size=16, replay_buffer_class=DemoReplayBuffer,
            replay_buffer_kwargs={"demos": str(path)}, policy_kwargs={"net_arch": [32]},
        )  # fmt: skip

    with pytest.raises(ValueError, match="wrapped in ResidualActionWrapper, but the demonstrations hold absolute actions"):
        model().learn(5)  # the buffer alone cannot convert: refused
    converting = model()
    converting.learn(5, callback=[DemoBufferCallback(), BCRegularizerCallback(str(path), batch_size=8)])
    buffer = converting.replay_buffer
    np.testing.assert_allclose(buffer.demo_part("actions"), converted.actions, atol=1e-6)  # type: ignore[attr-defined]
    targets: list[np.ndarray] = []
    mse = th.nn.functional.mse_loss

    def spy(prediction: th.Tensor, target: th.Tensor) -> th.Tensor:
        if th.is_grad_enabled():  # the training steps' targets (the epoch's scoring pass runs without gradients)
            targets.append(target.detach().numpy().copy())
        return mse(prediction, target)

    monkeypatch.setattr(th.nn.functional, "mse_loss", spy)
    behaviour_clone(model(), str(path), n_epochs=1, validation_fraction=0.0, progress_bar=False, verbose=0)  # converts too
    fitted = np.concatenate(targets)
    np.testing.assert_allclose(np.sort(fitted, axis=0), np.sort(converted.actions, axis=0), atol=1e-6)


def test_residual_td3_with_layer_norm_critics_starts_at_zero_and_saves(tmp_path: Path) -> None:
    env = ResidualActionWrapper(gym.make(ENV_ID), base="ik")
    kwargs = {"net_arch": [32, 32], "critic_layer_norm": True, "n_target_critics": None}
    model = TD3(ResidualTD3Policy, env, seed=0, learning_starts=20, policy_kwargs=kwargs)
    policy = model.policy
    assert all(sum(isinstance(layer, th.nn.LayerNorm) for layer in q_net) == 2 for q_net in policy.critic.q_networks)
    assert len(policy.critic_target.q_networks) == 2 and policy.critic_target.target_subset is None
    obs, _ = env.reset(seed=0)
    assert not model.predict(obs, deterministic=True)[0].any()  # the output layer still starts at zero
    plain = TD3(ResidualTD3Policy, env, seed=0, policy_kwargs={"net_arch": [32, 32]}).policy
    assert type(plain.critic).__name__ == "ContinuousCritic"  # default: TD3's critics
    model.learn(60)
    model.save(tmp_path / "residual_ln.zip")
    loaded = TD3.load(tmp_path / "residual_ln.zip")
    assert loaded.policy.critic_layer_norm
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    with pytest.raises(TypeError, match="critic_layer_norm"):
        TD3(ResidualTD3Policy, env, policy_kwargs={"critic_layer_norm": "yes"})
