"""Residual policies on Dict observations and with TQC; demonstrations converted on Dict observations; HER refused."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from sb3_contrib import TQC
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.env_util import make_vec_env

import sb3_demos_envs  # noqa: F401
from sb3_demos.data.collection import collect_demos
from sb3_demos.buffers.her_buffer import DemoHerReplayBuffer
from sb3_demos.policies.residual import (
    ResidualMultiInputActorCriticPolicy,
    ResidualMultiInputSACPolicy,
    ResidualMultiInputTD3Policy,
    ResidualMultiInputTQCPolicy,
    ResidualTQCPolicy,
)
from sb3_demos.policies.residual_wrapper import ResidualActionWrapper, demos_for_env
from sb3_demos_envs import IKExpert

GOAL_ID = "ReacherPenaltyGoal-v0"
POLICIES = {
    TD3: ResidualMultiInputTD3Policy,
    SAC: ResidualMultiInputSACPolicy,
    TQC: ResidualMultiInputTQCPolicy,
    PPO: ResidualMultiInputActorCriticPolicy,
}


@pytest.mark.parametrize("algo", list(POLICIES), ids=lambda a: a.__name__)
def test_zero_residual_reproduces_the_base_on_dict_observations(algo: type[BaseAlgorithm]) -> None:
    env = ResidualActionWrapper(gym.make(GOAL_ID), base="ik")
    model = algo(POLICIES[algo], env, seed=0, policy_kwargs={"net_arch": [32, 32]})
    reference = gym.make(GOAL_ID)
    expert = IKExpert(reference)
    obs, _ = env.reset(seed=3)
    ref_obs, _ = reference.reset(seed=3)
    for _ in range(21):
        action, _ = model.predict(obs, deterministic=True)
        assert not action.any()  # exactly zero correction
        obs, _, _, _, info = env.step(action)
        ref_action, _ = expert.predict(ref_obs)
        ref_obs, _, _, _, ref_info = reference.step(ref_action)
        np.testing.assert_array_equal(info["base_action"], ref_action)
        for key in obs:
            np.testing.assert_array_equal(obs[key], ref_obs[key])
    assert info["is_success"] == ref_info["is_success"]


def test_tqc_residual_on_box_observations() -> None:
    env = ResidualActionWrapper(gym.make("ReacherPenaltyRandomSparse-v0"), base="ik")
    model = TQC(ResidualTQCPolicy, env, seed=0, learning_starts=10, policy_kwargs={"net_arch": [32, 32]})
    obs, _ = env.reset(seed=0)
    assert not model.predict(obs, deterministic=True)[0].any()
    model.learn(60)  # trains (the residual moves off zero)
    assert model.predict(obs, deterministic=True)[0].any()


def test_dict_demonstrations_become_residual_actions() -> None:
    demos = collect_demos(GOAL_ID, n_episodes=2, noise_std=0.2, progress_bar=False, verbose=0)
    venv = make_vec_env(GOAL_ID, wrapper_class=ResidualActionWrapper, wrapper_kwargs={"base": "ik", "residual_scale": 0.5})
    converted = demos_for_env(demos, venv, verbose=0)
    base, _ = IKExpert(gym.make(GOAL_ID)).predict(demos.observations)
    expected = np.clip((demos.actions.astype(np.float64) - base) / 0.5, -1, 1).astype(np.float32)
    np.testing.assert_array_equal(converted.actions, expected)
    assert converted.metadata["residual"]["residual_scale"] == 0.5


def test_her_demo_buffer_refuses_a_residual_env() -> None:
    demos = collect_demos(GOAL_ID, n_episodes=1, progress_bar=False, verbose=0)
    venv = make_vec_env(GOAL_ID, wrapper_class=ResidualActionWrapper, wrapper_kwargs={"base": "ik"})
    buffer = DemoHerReplayBuffer(100, venv.observation_space, venv.action_space, venv, device="cpu", demos=demos)
    with pytest.raises(ValueError, match="HER relabels goals, which changes the base action"):
        buffer.load_demos()
