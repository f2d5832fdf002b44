from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from sb3_demos_envs import IKExpert, ReacherPenaltyGoalEnv


def test_step_rewards_equal_compute_reward() -> None:
    env = gym.make("ReacherPenaltyGoal-v0")
    expert = IKExpert(env)
    rng = np.random.default_rng(0)
    seen = set()
    for episode in range(10):
        obs, _ = env.reset(seed=episode)
        for _ in range(21):
            action = expert.predict(obs)[0] if episode % 2 else rng.uniform(-1, 1, 3).astype(np.float32)
            obs, reward, _, _, info = env.step(action)
            recomputed = env.unwrapped.compute_reward(obs["achieved_goal"], obs["desired_goal"], info)
            assert recomputed == pytest.approx(reward, abs=1e-4)
            seen.add(reward)
    assert {20.0, -1.0} <= seen


def test_compute_reward_is_vectorised_with_penalty_and_empty_infos() -> None:
    env = ReacherPenaltyGoalEnv()
    zone = np.array([365.0, 595.0])
    to_obs = lambda p: (np.asarray(p) - 500.0) / 500.0  # noqa: E731
    achieved = np.stack([to_obs(zone), to_obs((250.0, 250.0)), to_obs((600.0, 600.0))])
    desired = np.stack([to_obs((250.0, 250.0))] * 3)
    rewards = env.compute_reward(achieved, desired, [{}] * 3)
    assert rewards.shape == (3,)
    np.testing.assert_array_equal(rewards, [-5.0, 20.0, -1.0])
    assert env.compute_reward(achieved[1], desired[1], {}) == 20.0
    dense = ReacherPenaltyGoalEnv(reward_type="dense")
    np.testing.assert_allclose(dense.compute_reward(achieved, desired, None)[1], 100.0)
    with pytest.raises(ValueError, match="shape"):
        env.compute_reward(achieved, desired[:2], None)


def test_observation_excludes_the_target() -> None:
    env = ReacherPenaltyGoalEnv()
    a, _ = env.reset(seed=0, options={"target": (300.0, 300.0)})
    b, _ = env.reset(seed=0, options={"target": (700.0, 300.0)})
    np.testing.assert_array_equal(a["observation"], b["observation"])
    assert not np.array_equal(a["desired_goal"], b["desired_goal"])
    np.testing.assert_allclose(a["desired_goal"], [-0.4, -0.4])


def test_penalty_on_arm_is_rejected() -> None:
    with pytest.raises(ValueError, match="penalty_on"):
        ReacherPenaltyGoalEnv(penalty_on="arm")
