"""Prioritised replay with a demonstration bonus: sampling in proportion, updates from TD errors, settings, pickling."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import TD3

import sb3_demos_envs  # noqa: F401
from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.buffers.callbacks import DemoBufferCallback
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset
from sb3_demos.buffers.priorities import Priorities, td_errors

ENV_ID = "ReacherPenaltyRandomSparse-v0"


@pytest.fixture(scope="module")
def demos() -> DemoDataset:
    return collect_demos(ENV_ID, n_episodes=4, noise_std=0.1, progress_bar=False, verbose=0)


def test_sampled_in_proportion_to_priority() -> None:
    priorities = Priorities(buffer_size=6, n_envs=2, n_demos=3, alpha=0.5, eps=1e-3, eps_demo=0.1)
    priorities.online[:] = np.arange(1, 13).reshape(6, 2)
    priorities.demo[:] = [4.0, 9.0, 16.0]
    weights = np.concatenate([np.arange(1, 13), [4.0, 9.0, 16.0]]) ** 0.5
    expected = weights / weights.sum()
    rng = np.random.default_rng(0)
    counts = np.zeros(15)
    n_draws = 200_000
    for _ in range(n_draws // 1000):
        rows, cols, n_online = priorities.sample(1000, online_size=6, n_demo=None, rng=rng)
        flat = np.where(np.arange(1000) < n_online, rows * 2 + cols, 12 + rows)
        counts += np.bincount(flat, minlength=15)
        assert (rows[n_online:] < 3).all() and (cols[n_online:] == 0).all()  # demos after the online rows
    np.testing.assert_allclose(counts / n_draws, expected, atol=0.004)
    # a fixed share: exactly that many demonstrations, each part by its own priorities
    rows, cols, n_online = priorities.sample(100, online_size=6, n_demo=25, rng=rng)
    assert n_online == 75 and len(rows) == 100
    # only the filled online rows are drawn
    rows, _, n_online = priorities.sample(500, online_size=2, n_demo=0, rng=rng)
    assert n_online == 500 and rows.max() <= 1


def test_priorities_follow_the_td_errors(demos: DemoDataset) -> None:
    env = gym.make(ENV_ID)
    model = TD3("MlpPolicy", env, seed=0, learning_starts=10, batch_size=32, policy_kwargs={"net_arch": [32]},
                replay_buffer_class=DemoReplayBuffer,
                replay_buffer_kwargs={"demos": demos, "demo_ratio": None, "prioritized": True})  # fmt: skip
    buffer = model.replay_buffer
    model.learn(40, callback=DemoBufferCallback())
    assert buffer.priorities is not None and buffer._priority_model is model
    top = buffer.priorities.max_priority
    first = buffer.sample(64)
    rows, cols, n_online, _, _ = buffer._last_batch
    errors = td_errors(model, first)
    buffer.sample(64)  # updates the previous batch's priorities
    np.testing.assert_allclose(buffer.priorities.online[rows[:n_online], cols[:n_online]], errors[:n_online] + 1e-3)
    # the maximum is the largest |delta| + eps measured, without the demonstration bonus
    assert buffer.priorities.max_priority == pytest.approx(max(top, float(errors.max()) + 1e-3))
    np.testing.assert_allclose(buffer.priorities.demo[rows[n_online:] - buffer.buffer_size], errors[n_online:] + 1e-3 + 0.1)
    assert 0 < buffer.last_n_demo_samples < 64 and buffer.current_demo_ratio() == buffer.last_n_demo_samples / 64
    # the TD error by hand: r + gamma (1 - done) min Q'(s', pi'(s')) - Q_1(s, a)
    with th.no_grad():
        next_q = th.min(*model.critic_target(first.next_observations, model.actor_target(first.next_observations)))
        by_hand = first.rewards + model.gamma * (1 - first.dones) * next_q - model.critic(first.observations, first.actions)[0]
    np.testing.assert_allclose(errors, by_hand.abs().squeeze(1).numpy(), rtol=1e-6)
    # a new transition enters at the largest priority so far
    before = buffer.priorities.max_priority
    assert before >= top
    model.learn(1, callback=DemoBufferCallback(), reset_num_timesteps=False)
    assert (buffer.priorities.online[(buffer.pos - 1) % buffer.buffer_size] == buffer.priorities.max_priority).all()


def test_rows_overwritten_after_the_draw_keep_their_new_priority(demos: DemoDataset) -> None:
    """Once the FIFO wraps, ``add()`` between two draws replaces rows of the drawn batch: their TD error is stale."""
    env = gym.make(ENV_ID)
    model = TD3("MlpPolicy", env, seed=0, learning_starts=10, batch_size=32, buffer_size=20, policy_kwargs={"net_arch": [32]},
                replay_buffer_class=DemoReplayBuffer,
                replay_buffer_kwargs={"demos": demos, "demo_ratio": 0.5, "prioritized": True})  # fmt: skip
    buffer = model.replay_buffer
    model.learn(45, callback=DemoBufferCallback())
    assert buffer.full
    first = buffer.sample(200)  # every one of the 20 online rows is in it, almost surely
    rows, _, n_online, _, _ = buffer._last_batch
    assert set(rows[:n_online]) == set(range(20))
    errors = td_errors(model, first)
    obs, _ = env.reset(seed=1)
    written = []
    for _ in range(3):  # the train_freq new transitions of the next rollout
        written.append(buffer.pos)
        buffer.add(obs[None], obs[None], np.zeros((1, 3), dtype=np.float32), np.zeros(1), np.zeros(1), [{}])
    entered = buffer.priorities.max_priority
    buffer.sample(200)  # writes the first batch's priorities back
    np.testing.assert_array_equal(buffer.priorities.online[written, 0], entered)
    kept = ~np.isin(rows[:n_online], written)
    np.testing.assert_allclose(buffer.priorities.online[rows[:n_online][kept], 0], errors[:n_online][kept] + 1e-3)
    assert buffer.priorities.max_priority == pytest.approx(max(entered, float(errors.max()) + 1e-3))


def test_pickled_with_the_buffer_without_the_model(demos: DemoDataset, tmp_path: Path) -> None:
    model = TD3("MlpPolicy", gym.make(ENV_ID), seed=0, learning_starts=10, batch_size=16, policy_kwargs={"net_arch": [16]},
                replay_buffer_class=DemoReplayBuffer, replay_buffer_kwargs={"demos": demos, "prioritized": True})  # fmt: skip
    model.learn(30, callback=DemoBufferCallback())
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    saved = model.replay_buffer.priorities
    model.load_replay_buffer(tmp_path / "buffer.pkl")
    loaded = model.replay_buffer
    assert loaded._priority_model is None and loaded._last_batch is None
    np.testing.assert_array_equal(loaded.priorities.online, saved.online)
    np.testing.assert_array_equal(loaded.priorities.demo, saved.demo)
    assert loaded.last_n_demo_samples == 8  # a fixed share: half of every batch of 16
    with pytest.raises(ValueError, match="needs the model's TD errors"):
        loaded.sample(16)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"prioritized": True, "priority_alpha": -1.0}, "priority_alpha"),
        ({"prioritized": True, "priority_eps": 0.0}, "priority_eps"),
        ({"prioritized": True, "priority_eps_demo": float("nan")}, "priority_eps_demo"),
        ({"prioritized": "yes"}, "prioritized"),
        ({"prioritized": True, "demo_ratio": None, "demo_ratio_end": 0.1, "demo_ratio_decay_steps": 10}, "demo_ratio_end"),
    ],
)
def test_invalid_settings(demos: DemoDataset, kwargs: dict[str, object], message: str) -> None:
    env = gym.make(ENV_ID)
    with pytest.raises((ValueError, TypeError), match=message):
        DemoReplayBuffer(100, env.observation_space, env.action_space, demos=demos, **kwargs)  # type: ignore[arg-type]


@pytest.mark.integration
@pytest.mark.parametrize("conf", ["td3_ddpgfd_per.yml", "td3_ddpgfd_qfilter.yml"])
def test_yaml_with_rl_zoo3(conf: str, repo: Path, seeded_cwd: Path) -> None:
    from test_zoo_integration import run

    env_id = "ReacherPenaltySparse-v0"
    result = run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", env_id, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / conf), "-n", "250", "--seed", "1",
         "--eval-freq", "-1", "--log-folder", "logs", "--save-replay-buffer"],
        seeded_cwd,
    )  # fmt: skip
    import pickle

    with open(seeded_cwd / "logs" / "td3" / f"{env_id}_1" / "replay_buffer.pkl", "rb") as file:
        buffer = pickle.load(file)
    assert isinstance(buffer, DemoReplayBuffer) and buffer.n_demos == 21_000
    if conf == "td3_ddpgfd_per.yml":
        assert buffer.prioritized and buffer.demo_ratio is None
        assert buffer.priorities.demo.min() < buffer.priorities.max_priority  # updated from TD errors
        assert "demo_ratio" in result.stdout
    else:
        assert "q_filter_kept" in result.stdout


def test_tqc_td_errors_use_the_kept_target_quantiles(demos: DemoDataset) -> None:
    from sb3_contrib import TQC

    model = TQC("MlpPolicy", gym.make(ENV_ID), seed=0, learning_starts=10, batch_size=16, top_quantiles_to_drop_per_net=2,
                policy_kwargs={"net_arch": [16], "n_quantiles": 5, "n_critics": 2}, replay_buffer_class=DemoReplayBuffer,
                replay_buffer_kwargs={"demos": demos, "prioritized": True})  # fmt: skip
    model.learn(30, callback=DemoBufferCallback())  # trains with priorities from TQC's quantile critics
    batch = model.replay_buffer.sample(16)
    errors = td_errors(model, batch)
    with th.no_grad():
        next_actions = model.actor(batch.next_observations, deterministic=True)
        quantiles = model.critic_target(batch.next_observations, next_actions).reshape(16, -1)  # 2 critics x 5
        kept = th.sort(quantiles, dim=1).values[:, :6].mean(dim=1, keepdim=True)  # 10 - 2 * 2 dropped
        current = model.critic(batch.observations, batch.actions).reshape(16, -1).mean(dim=1, keepdim=True)
        by_hand = (batch.rewards + model.gamma * (1 - batch.dones) * kept - current).abs().squeeze(1)
    np.testing.assert_allclose(errors, by_hand.numpy(), rtol=1e-5)
    assert errors.shape == (16,) and np.isfinite(errors).all()


def test_a_model_without_critics_is_refused_up_front(demos: DemoDataset) -> None:
    from stable_baselines3 import PPO

    env = gym.make(ENV_ID)
    buffer = DemoReplayBuffer(100, env.observation_space, env.action_space, demos=demos, prioritized=True)
    with pytest.raises(TypeError, match="prioritized replay computes TD errors with an actor and critics"):
        buffer.set_priority_model(PPO("MlpPolicy", env, n_steps=64, batch_size=64))
