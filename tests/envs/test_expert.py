from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

from sb3_demos_envs import IKExpert, ReacherPenaltyEnv
from sb3_demos_envs.kinematics import forward_kinematics, jacobian


def run_episodes(env: gym.Env, expert: IKExpert, n_episodes: int) -> tuple[float, float]:
    """Success rate at episode end and fraction of episodes that touched a zone."""
    successes, entries = 0, 0
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=episode)
        done, entered = False, False
        while not done:
            action, _ = expert.predict(obs)
            obs, _, terminated, truncated, info = env.step(action)
            entered |= info["in_penalty_zone"]
            done = terminated or truncated
        successes += info["is_success"]
        entries += entered
    return successes / n_episodes, entries / n_episodes


@pytest.mark.parametrize("env_id", ["ReacherPenalty-v0", "ReacherPenaltySparse-v0"])
def test_fixed_target_solved_without_zone_entries(env_id: str) -> None:
    env = gym.make(env_id)
    # deterministic env and expert: every episode is the same, two show it
    assert run_episodes(env, IKExpert(env), 2) == (1.0, 0.0)


@pytest.mark.parametrize("env_id", ["ReacherPenaltyRandomSparse-v0", "ReacherPenaltyGoal-v0"])
def test_random_targets_quality(env_id: str) -> None:
    env = gym.make(env_id)
    success, entries = run_episodes(env, IKExpert(env), 100)
    assert success >= 0.97 and entries <= 0.01


@pytest.mark.parametrize("link_lengths", [(200.0, 140.0), (200.0, 140.0, 100.0, 80.0, 60.0)])
def test_other_arm_lengths(link_lengths: tuple[float, ...]) -> None:
    env = gym.make("ReacherPenaltyRandomSparse-v0", link_lengths=link_lengths)
    success, entries = run_episodes(env, IKExpert(env), 40)
    assert success >= 0.95 and entries <= 0.025


def test_straight_route_through_a_zone_is_avoided() -> None:
    """A zone placed on the straight line start -> target, in a layout of its own."""
    zones = ((500.0, 700.0, 60.0),)
    env = gym.make("ReacherPenaltySparse-v0", zones=zones, target=(500.0, 560.0))
    expert = IKExpert(env)
    obs, _ = env.reset(seed=0)
    end_effector = obs[4:6] * 500 + 500
    target = obs[12:14] * 500 + 500
    waypoint = expert.waypoint(end_effector, target)
    assert not np.allclose(waypoint, target)  # a detour around the zone
    assert run_episodes(env, expert, 1) == (1.0, 0.0)


def test_without_zones_heads_straight_for_the_target() -> None:
    env = gym.make("ReacherPenaltySparse-v0", zones=())
    expert = IKExpert(env)
    target = np.array([250.0, 250.0])
    np.testing.assert_array_equal(expert.waypoint(np.array([500.0, 940.0]), target), target)
    assert run_episodes(env, expert, 1) == (1.0, 0.0)


def test_batched_equals_unbatched_and_state_passes_through() -> None:
    env = gym.make("ReacherPenaltyRandomSparse-v0")
    expert = IKExpert(env)
    observations = np.stack([env.reset(seed=i)[0] for i in range(5)])
    batched, state = expert.predict(observations, state=None, episode_start=np.ones(5, dtype=bool))
    assert batched.shape == (5, 3) and batched.dtype == np.float32 and state is None
    for obs, action in zip(observations, batched, strict=True):
        single, _ = expert.predict(obs)
        assert single.shape == (3,)
        np.testing.assert_array_equal(single, action)
    assert (np.abs(batched) <= 1).all()


def test_goal_env_dict_observations() -> None:
    env = gym.make("ReacherPenaltyGoal-v0")
    expert = IKExpert(env)
    obs, _ = env.reset(seed=0)
    action, _ = expert.predict(obs)
    assert action.shape == (3,)
    batch = {key: np.stack([value, value]) for key, value in obs.items()}
    np.testing.assert_array_equal(expert.predict(batch)[0], np.stack([action, action]))
    with pytest.raises(ValueError, match="dict observations"):
        expert.predict(np.zeros(16, dtype=np.float32))


def test_evaluate_policy_accepts_the_expert_and_vec_envs() -> None:
    vec_env = DummyVecEnv([lambda: Monitor(gym.make("ReacherPenaltySparse-v0"))])
    expert = IKExpert(vec_env)
    mean_reward, _ = evaluate_policy(expert, vec_env, n_eval_episodes=2)  # type: ignore[arg-type]
    # 20 per step on target: reaching it after 9 of 21 steps gives 12 * 20 - 9 = 231 at least
    assert mean_reward >= 200


def test_bad_inputs() -> None:
    env = gym.make("ReacherPenaltySparse-v0")
    expert = IKExpert(env)
    with pytest.raises(ValueError, match="size 16"):
        expert.predict(np.zeros(10, dtype=np.float32))
    with pytest.raises(TypeError, match="Reacher penalty env"):
        IKExpert(gym.make("Pendulum-v1"))
    with pytest.raises(ValueError, match="zone_margin"):
        IKExpert(env, zone_margin=-1.0)
    with pytest.raises(ValueError, match="n_ring_nodes"):
        IKExpert(env, n_ring_nodes=3)


def test_reads_geometry_from_the_env() -> None:
    env = ReacherPenaltyEnv(link_lengths=(150.0, 150.0, 150.0), max_joint_step_deg=10.0)
    expert = IKExpert(env)
    assert expert.layout is env.layout
    assert np.isclose(expert.max_joint_step, np.radians(10.0))


@pytest.mark.parametrize("env_id", ["ReacherPenaltySparse-v0", "ReacherPenaltyRandomSparse-v0"])
def test_the_inlined_ik_step_is_bitwise_the_kinematics_modules(env_id: str) -> None:
    expert = IKExpert(gym.make(env_id))
    rng = np.random.default_rng(0)
    lengths, base = np.asarray(expert.layout.link_lengths), np.asarray(expert.layout.base)
    for _ in range(500):
        angles = rng.uniform(-np.pi, np.pi, len(lengths))
        goal = base + rng.uniform(-400, 400, 2)
        q = angles.copy()  # damped least squares written with the module's functions
        for _ in range(expert.ik_iterations):
            error = goal - forward_kinematics(q, lengths, base)[-1]
            if error @ error < 1e-4:
                break
            jac = jacobian(q, lengths)
            q = q + jac.T @ np.linalg.solve(jac @ jac.T + expert.damping**2 * np.eye(2), error)
        np.testing.assert_array_equal(expert._solve(angles, goal), q - angles)
