"""The Meta-World ids: what the wrapper fixes (spaces, seeding, success, check_env) and Meta-World's own experts."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest

import sb3_demos_envs
from sb3_demos_envs.metaworld_tasks import METAWORLD_TASKS, MetaWorldTaskEnv, task_of

metaworld = pytest.importorskip("metaworld")

from sb3_demos_envs.metaworld_experts import MetaWorldExpert, make_metaworld_expert  # noqa: E402


def test_every_task_of_metaworld_has_an_id() -> None:
    from metaworld.env_dict import ALL_V3_ENVIRONMENTS

    assert METAWORLD_TASKS == tuple(ALL_V3_ENVIRONMENTS)
    assert sb3_demos_envs.METAWORLD_ENV_IDS[0] == "MetaWorld-assembly-v3"
    assert all(gym.spec(env_id).max_episode_steps == 100 for env_id in sb3_demos_envs.METAWORLD_ENV_IDS)
    assert task_of("sb3_demos_envs:MetaWorld-box-close-v3") == "box-close-v3"
    with pytest.raises(ValueError, match="not a Meta-World id"):
        task_of("FetchPush-v4")


def test_importing_the_env_package_does_not_import_metaworld() -> None:
    code = "import sys, sb3_demos_envs; print('metaworld' in sys.modules, 'mujoco' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.split() == ["False", "False"]


@pytest.mark.parametrize("task", ["assembly-v3", "stick-pull-v3"])
def test_sb3_check_env_passes_and_steps_warn_nothing(task: str) -> None:
    from stable_baselines3.common.env_checker import check_env

    env = gym.make(f"MetaWorld-{task}")
    assert not hasattr(env.unwrapped, "compute_reward")  # SB3 would take it for a goal env
    check_env(env.unwrapped)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        observation, _ = env.reset(seed=0)
        for _ in range(20):
            observation, *_ = env.step(env.action_space.sample())
    assert observation.dtype == np.float32 and observation.shape == (39,)


def test_observations_stay_in_the_space_and_observe_the_goal() -> None:
    env = gym.make("MetaWorld-pick-place-v3")
    expert = make_metaworld_expert("MetaWorld-pick-place-v3")
    for seed in range(3):
        observation, _ = env.reset(seed=seed)
        sim = env.unwrapped._sim
        np.testing.assert_allclose(observation[-3:], sim._target_pos, rtol=0, atol=1e-6)
        for _ in range(30):
            assert env.observation_space.contains(observation)
            observation, *_ = env.step(expert.predict(observation)[0])


def trajectory(env_id: str, seed: int, n_steps: int = 8) -> np.ndarray:
    env = gym.make(env_id)
    observations = [env.reset(seed=seed)[0]]
    for step in range(n_steps):
        observations.append(env.step(np.array([0.5, -0.3, 0.2, (-1) ** step], np.float32))[0])
    observations.append(env.reset()[0])  # the next placement continues the seeded generator
    return np.array(observations)


def test_reset_seed_fixes_the_placements_and_new_resets_draw_new_ones() -> None:
    first, again, other = (trajectory("MetaWorld-push-v3", seed) for seed in (3, 3, 4))
    assert np.array_equal(first, again)
    assert not np.array_equal(first[0, -3:], other[0, -3:])  # another goal
    assert not np.array_equal(first[0, 4:7], first[-1, 4:7])  # a new object position at the next reset
    assert not np.array_equal(first[0, -3:], first[-1, -3:])


def test_sparse_reward_is_success_and_ends_the_episode() -> None:
    env = gym.make("MetaWorld-reach-v3")
    expert = MetaWorldExpert("reach-v3")
    observation, info = env.reset(seed=1)
    assert info["is_success"] is False
    rewards = []
    for _ in range(100):
        observation, reward, terminated, truncated, info = env.step(expert.predict(observation)[0])
        rewards.append(reward)
        assert reward == float(info["is_success"]) == float(info["success"] > 0)
        if terminated or truncated:
            break
    assert terminated and not truncated and info["is_success"] is True
    assert rewards == [0.0] * (len(rewards) - 1) + [1.0]


def test_dense_reward_is_metaworld_s_summed_over_the_repeats() -> None:
    env = MetaWorldTaskEnv("push-v3", reward_type="dense", action_repeat=3, terminate_on_success=False)
    reference = MetaWorldTaskEnv("push-v3", reward_type="dense", action_repeat=1, terminate_on_success=False)
    env.reset(seed=5)
    reference.reset(seed=5)
    action = np.array([0.2, 0.4, -0.1, 0.5], np.float32)
    _, reward, *_ = env.step(action)
    expected = [reference.step(action)[1] for _ in range(3)]
    assert reward == pytest.approx(sum(expected))
    assert 0 < reward <= 30


def test_registered_ids_truncate_at_100_steps_without_success() -> None:
    env = gym.make("MetaWorld-door-open-v3")
    env.reset(seed=0)
    ends = []
    for _ in range(100):
        _, reward, terminated, truncated, info = env.step(np.zeros(4, np.float32))
        assert not terminated and reward == 0.0
        ends.append(truncated)
    assert ends == [False] * 99 + [True] and info["is_success"] is False


def test_bad_arguments_and_actions_are_errors() -> None:
    with pytest.raises(ValueError, match=r"unknown Meta-World task 'box-open-v3'.*did you mean .*'box-close-v3'"):
        MetaWorldTaskEnv("box-open-v3")
    with pytest.raises(ValueError, match="unknown Meta-World task 'pushh'"):
        MetaWorldExpert("pushh")
    with pytest.raises(ValueError, match="`reward_type`"):
        MetaWorldTaskEnv("reach-v3", reward_type="shaped")
    with pytest.raises(ValueError, match="`action_repeat`"):
        MetaWorldTaskEnv("reach-v3", action_repeat=0)
    with pytest.raises(TypeError, match="`terminate_on_success`"):
        MetaWorldTaskEnv("reach-v3", terminate_on_success=1)  # type: ignore[arg-type]
    env = MetaWorldTaskEnv("reach-v3")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(4,\), got \(3,\)"):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.array([0, np.nan, 0, 0], np.float32))


@pytest.mark.parametrize(("task", "at_least"), [("assembly-v3", 9), ("coffee-push-v3", 9), ("box-close-v3", 7)])
def test_metaworld_s_scripted_policy_solves_held_out_placements(task: str, at_least: int) -> None:
    """Measured rates on 20 held-out placements: assembly 1.00, coffee-push 1.00, box-close 0.90."""
    env = gym.make(f"MetaWorld-{task}")
    expert = MetaWorldExpert(task)
    successes = 0
    for seed in range(20_000, 20_010):
        observation, _ = env.reset(seed=seed)
        terminated = truncated = False
        while not (terminated or truncated):
            observation, _, terminated, truncated, info = env.step(expert.predict(observation)[0])
        successes += info["is_success"]
    assert successes >= at_least


def test_expert_batched_equals_one_by_one_and_clips() -> None:
    env = gym.make("MetaWorld-hammer-v3")
    expert = MetaWorldExpert("hammer-v3")
    observations = np.stack([env.reset(seed=seed)[0] for seed in range(4)])
    batched, state = expert.predict(observations)
    assert state is None and batched.shape == (4, 4) and batched.dtype == np.float32
    for row, action in zip(observations, batched, strict=True):
        np.testing.assert_array_equal(expert.predict(row)[0], action)
        raw = np.asarray(expert.policy.get_action(row.astype(np.float64)), dtype=np.float32)
        np.testing.assert_array_equal(action, np.clip(raw, -1, 1))
    assert np.abs(batched).max() <= 1.0
    with pytest.raises(ValueError, match=r"\(39,\) or \(n, 39\)"):
        expert.predict(np.zeros(10))


def test_the_metaworld_expert_spec_picks_the_env_s_task() -> None:
    from sb3_demos.data.experts import load_expert

    expert = load_expert("metaworld", gym.make("MetaWorld-drawer-open-v3"))
    assert isinstance(expert, MetaWorldExpert) and expert.task == "drawer-open-v3"
    with pytest.raises(ValueError, match="not a Meta-World id"):
        load_expert("metaworld", gym.make("ReacherPenaltySparse-v0"))


def test_dagger_labels_the_visited_states_with_the_scripted_policy() -> None:
    from stable_baselines3 import TD3

    from sb3_demos import dagger

    model = TD3("MlpPolicy", gym.make("MetaWorld-reach-v3"), policy_kwargs={"net_arch": [32, 32]}, seed=0)
    result = dagger(model, "metaworld", None, n_rounds=1, n_episodes_per_round=2, beta=0.0,
                    bc_kwargs={"n_epochs": 2}, seed=1, progress_bar=False, verbose=0)  # fmt: skip
    dataset = result.dataset
    assert dataset.n_episodes == 4 and result.expert_action_fractions[1] == 0.0  # round 1: the clone acts
    assert result.rollout_success[0] == 1.0  # round 0 is the scripted policy itself
    np.testing.assert_array_equal(dataset.actions, MetaWorldExpert("reach-v3").predict(dataset.observations)[0])


def test_a_zero_residual_on_the_scripted_policy_is_the_policy() -> None:
    from sb3_demos.policies.residual_wrapper import ResidualActionWrapper

    env = ResidualActionWrapper(gym.make("MetaWorld-coffee-push-v3"), base="metaworld")
    reference = gym.make("MetaWorld-coffee-push-v3")
    expert = MetaWorldExpert("coffee-push-v3")
    observation, _ = env.reset(seed=20_001)
    expected, _ = reference.reset(seed=20_001)
    terminated = truncated = False
    while not (terminated or truncated):
        np.testing.assert_array_equal(observation, expected)
        action = expert.predict(expected)[0]
        observation, _, terminated, truncated, info = env.step(np.zeros(4, np.float32))
        expected, *_ = reference.step(action)
        np.testing.assert_array_equal(info["base_action"], action)
    assert terminated and info["is_success"]


def test_collect_from_the_command_line_keeps_the_successful_episodes(tmp_path: object) -> None:
    from pathlib import Path

    from sb3_demos.cli import main as cli_main
    from sb3_demos.data.demos import DemoDataset

    output = Path(str(tmp_path)) / "stick_pull.npz"
    cli_main(["collect", "--env", "MetaWorld-stick-pull-v3", "--expert", "metaworld", "--episodes", "4", "--only-successful",
              "--seed", "20000", "--output", str(output), "--no-progress-bar"])  # fmt: skip
    demos = DemoDataset.load(output)
    assert demos.n_episodes == 4 and demos.terminated.sum() == 4 and demos.rewards.sum() == 4.0
    assert demos.metadata["expert"] == "metaworld" and demos.metadata["summary"]["success_rate"] == 1.0
    assert demos.actions.dtype == np.float32 and np.abs(demos.actions).max() <= 1.0
