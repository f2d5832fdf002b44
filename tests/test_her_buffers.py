"""DemoHerReplayBuffer: exact demo share, SB3's HER relabelling of the online part, demo relabelling, save/load."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import HerReplayBuffer, TD3
from stable_baselines3.common.env_util import make_vec_env

import sb3_demos_envs  # noqa: F401
from sb3_demos.buffers.callbacks import DemoBufferCallback
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset
from sb3_demos.buffers.her_buffer import DemoHerReplayBuffer

ENV_ID = "ReacherPenaltyGoal-v0"


@pytest.fixture(scope="module")
def demos() -> DemoDataset:
    return collect_demos(ENV_ID, n_episodes=4, noise_std=0.1, seed=0, progress_bar=False, verbose=0)


def fill(buffers: list, venv, n_steps: int, seed: int = 0) -> None:  # type: ignore[no-untyped-def]
    """The same random-action transitions into every buffer."""
    venv.seed(seed)
    venv.action_space.seed(seed)
    obs = venv.reset()
    for _ in range(n_steps):
        action = np.stack([venv.action_space.sample() for _ in range(venv.num_envs)])
        next_obs, rewards, dones, infos = venv.step(action)
        real_next = {key: value.copy() for key, value in next_obs.items()}
        for i, done in enumerate(dones):
            if done:
                for key in real_next:
                    real_next[key][i] = infos[i]["terminal_observation"][key]
        for buffer in buffers:
            buffer.add(obs, real_next, action, rewards, dones, infos)
        obs = next_obs


def make(venv, demos: DemoDataset, **kwargs) -> DemoHerReplayBuffer:  # type: ignore[no-untyped-def]
    return DemoHerReplayBuffer(
        1000, venv.observation_space, venv.action_space, venv, device="cpu", n_envs=venv.num_envs, demos=demos, **kwargs
    )


@pytest.mark.parametrize("n_envs", [1, 2])
def test_online_part_is_sb3s_her_and_the_demo_share_is_exact(demos: DemoDataset, n_envs: int) -> None:
    venv = make_vec_env(ENV_ID, n_envs=n_envs)
    ours = make(venv, demos, demo_ratio=0.25)
    plain = HerReplayBuffer(1000, venv.observation_space, venv.action_space, venv, device="cpu", n_envs=n_envs)
    fill([ours, plain], venv, 100)
    np.random.seed(3)
    expected = plain.sample(75)
    np.random.seed(3)
    batch = ours.sample(100)
    assert ours.last_n_demo_samples == 25 and batch.actions.shape == (100, 3)
    for key in expected.observations:
        assert th.equal(batch.observations[key][:75], expected.observations[key])  # bitwise: relabelled goals included
        assert th.equal(batch.next_observations[key][:75], expected.next_observations[key])
    assert th.equal(batch.rewards[:75], expected.rewards) and th.equal(batch.dones[:75], expected.dones)
    demo_actions = {tuple(row) for row in demos.actions.round(5)}  # the expert's, unlike the online random ones
    assert all(tuple(row) in demo_actions for row in batch.actions[75:].numpy().round(5))  # the last 25 are demos
    assert not any(tuple(row) in demo_actions for row in batch.actions[:75].numpy().round(5))


def test_before_the_first_online_episode_every_sample_is_a_demo(demos: DemoDataset) -> None:
    venv = make_vec_env(ENV_ID)
    ours = make(venv, demos, demo_ratio=0.5)
    fill([ours], venv, 5)  # no episode has ended: SB3's HER could not sample
    batch = ours.sample(16)
    assert ours.last_n_demo_samples == 16 and batch.rewards.shape == (16, 1)


def test_demo_relabelling_uses_future_goals_of_the_same_episode(demos: DemoDataset) -> None:
    venv = make_vec_env(ENV_ID)
    ours = make(venv, demos, demo_ratio=1.0, relabel_demos=True, n_sampled_goal=4)
    fill([ours], venv, 30)
    np.random.seed(0)
    batch = ours.sample(200)
    n_virtual = int(0.8 * 200)
    achieved = demos.next_observations["achieved_goal"]  # type: ignore[index]
    goals = batch.observations["desired_goal"].numpy()
    originals = {tuple(g) for g in demos.observations["desired_goal"].round(5)}  # type: ignore[index]
    for i, goal in enumerate(goals[:n_virtual]):
        row = int(np.flatnonzero((demos.actions == batch.actions[i].numpy()).all(axis=1))[0])  # actions identify rows
        episode = demos.episode_ids == demos.episode_ids[row]
        future = np.flatnonzero(episode)[np.flatnonzero(episode) >= row]
        assert any(np.allclose(goal, achieved[j]) for j in future)
    assert all(tuple(g) in originals for g in goals[n_virtual:].round(5))  # the rest keep their goals
    env = gym.make(ENV_ID).unwrapped
    recomputed = env.compute_reward(batch.next_observations["achieved_goal"].numpy(), goals, [{}] * 200)  # type: ignore[attr-defined]
    np.testing.assert_allclose(batch.rewards.numpy().ravel()[:n_virtual], recomputed[:n_virtual])
    assert th.equal(batch.observations["desired_goal"], batch.next_observations["desired_goal"])


def test_demo_actions_scaled_and_time_limits_bootstrap(demos: DemoDataset) -> None:
    venv = make_vec_env(ENV_ID)
    ours = make(venv, demos)
    ours.load_demos()
    np.testing.assert_array_equal(ours.demo_actions, demos.actions)  # the Reacher box is [-1, 1]
    assert ours.demo_dones.sum() == 0  # every demo episode ends by the time limit: no terminal


def test_save_load_and_zoo_style_training_keep_the_demos(demos: DemoDataset, tmp_path: Path) -> None:
    path = demos.save(tmp_path / "goal.npz")
    model = TD3(
        "MultiInputPolicy", make_vec_env(ENV_ID), learning_starts=21, batch_size=32, seed=0,
        replay_buffer_class=DemoHerReplayBuffer, policy_kwargs={"net_arch": [32]},
        replay_buffer_kwargs={"demos": str(path), "demo_ratio": 0.5, "relabel_demos": True, "n_sampled_goal": 4},
    )  # fmt: skip
    model.learn(60, callback=DemoBufferCallback())
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    model.save(tmp_path / "model.zip")
    path.unlink()  # the pickled buffer carries the demos
    restored = TD3.load(tmp_path / "model.zip", env=make_vec_env(ENV_ID))
    restored.load_replay_buffer(tmp_path / "buffer.pkl")
    a, b = model.replay_buffer, restored.replay_buffer
    assert isinstance(b, DemoHerReplayBuffer) and b.n_demos == len(demos)
    for key in a.demo_observations:  # type: ignore[union-attr]
        np.testing.assert_array_equal(a.demo_observations[key], b.demo_observations[key])  # type: ignore[union-attr]
    np.testing.assert_array_equal(a.demo_actions, b.demo_actions)  # type: ignore[union-attr]
    restored.learn(30, reset_num_timesteps=False)
    loaded = TD3.load(tmp_path / "model.zip", env=make_vec_env(ENV_ID))  # HER needs the env; no demo file
    assert loaded.predict(make_vec_env(ENV_ID).reset())[0].shape == (1, 3)


def test_bad_input_names_the_problem(demos: DemoDataset) -> None:
    box = make_vec_env("ReacherPenaltySparse-v0")
    with pytest.raises(TypeError, match="needs a goal-conditioned env"):
        DemoHerReplayBuffer(100, box.observation_space, box.action_space, box, demos=demos)  # type: ignore[arg-type]
    venv = make_vec_env(ENV_ID)
    with pytest.raises(ValueError, match="demo_ratio"):
        make(venv, demos, demo_ratio=1.5)
    box_demos = collect_demos("ReacherPenaltySparse-v0", n_episodes=1, progress_bar=False, verbose=0)
    with pytest.raises(ValueError, match="Box observations, the env has Dict"):
        make(venv, box_demos).load_demos()


def test_vec_normalize_applies_to_the_demo_part(demos: DemoDataset) -> None:
    from stable_baselines3.common.vec_env import VecNormalize

    venv = make_vec_env(ENV_ID)
    normalize = VecNormalize(venv, norm_reward=False)
    ours = make(venv, demos, demo_ratio=1.0)
    fill([ours], venv, 30)
    normalize.obs_rms["observation"].mean[:] = 0.5  # statistics that visibly change the values
    normalize.obs_rms["observation"].var[:] = 4.0
    batch = ours.sample(64, env=normalize)
    rows = [int(np.flatnonzero((demos.actions == action).all(axis=1))[0]) for action in batch.actions.numpy()]
    raw = {key: value[rows] for key, value in demos.observations.items()}  # type: ignore[union-attr]
    expected = normalize.normalize_obs(raw)
    for key in raw:
        np.testing.assert_allclose(batch.observations[key].numpy(), expected[key], rtol=1e-6, atol=1e-6)  # type: ignore[index]
    assert not np.allclose(batch.observations["observation"].numpy(), raw["observation"])
