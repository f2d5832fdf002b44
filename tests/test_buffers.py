from __future__ import annotations

import csv
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3 import SAC, TD3
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import sb3_demos_envs  # noqa: F401
from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.buffers.callbacks import DemoBufferCallback
from sb3_demos.data.demos import DemoDataset

OBS_SPACE = spaces.Box(-10, 10, (2,), np.float32)
ACT_SPACE = spaces.Box(-2, 2, (1,), np.float32)


def make_dataset(rewards: list[float], terminated_last: bool = False, obs_offset: float = 100.0) -> DemoDataset:
    """One episode; observation i is (obs_offset + i, 0), so samples reveal where they came from."""
    n = len(rewards)
    obs = np.stack([np.arange(n) + obs_offset, np.zeros(n)], axis=1).astype(np.float32)
    next_obs = obs + np.array([1.0, 0.0], dtype=np.float32)
    end = np.zeros(n, dtype=bool)
    end[-1] = True
    return DemoDataset(
        observations=obs,
        actions=np.linspace(-2, 2, n, dtype=np.float32)[:, None],
        rewards=np.asarray(rewards, dtype=np.float32),
        next_observations=next_obs,
        terminated=end & terminated_last,
        truncated=end & (not terminated_last),
        episode_ids=np.zeros(n, dtype=np.int64),
        metadata={"env_id": "Synthetic-v0"},
    )


def make_buffer(dataset: DemoDataset, n_envs: int = 1, **kwargs) -> DemoReplayBuffer:  # type: ignore[no-untyped-def]
    return DemoReplayBuffer(1000, OBS_SPACE, ACT_SPACE, device="cpu", n_envs=n_envs, demos=dataset, **kwargs)


def add_online(buffer: DemoReplayBuffer, n: int, reward: float = -1.0) -> None:
    for i in range(n):
        obs = np.full((buffer.n_envs, 2), -float(i), dtype=np.float32)
        buffer.add(
            obs,
            obs - 1,
            np.zeros((buffer.n_envs, 1)),
            np.full(buffer.n_envs, reward),
            np.zeros(buffer.n_envs),
            [{}] * buffer.n_envs,
        )


@pytest.mark.parametrize("ratio", [0.0, 0.2, 0.5, 0.8, 1.0])
@pytest.mark.parametrize("batch_size", [100, 256, 7])
def test_exact_demo_count_per_batch(ratio: float, batch_size: int) -> None:
    buffer = make_buffer(make_dataset([1.0] * 50), demo_ratio=ratio)
    add_online(buffer, 30)
    for _ in range(5):
        samples = buffer.sample(batch_size)
        assert samples.observations.shape == (batch_size, 2)
        n_demo = int((samples.observations[:, 0] >= 100).sum())
        assert n_demo == round(ratio * batch_size) == buffer.last_n_demo_samples


def test_empty_online_part_samples_only_demos() -> None:
    buffer = make_buffer(make_dataset([1.0] * 10), demo_ratio=0.5)
    samples = buffer.sample(32)
    assert (samples.observations[:, 0] >= 100).all()


def test_demo_actions_scaled_like_sb3_and_observations_raw() -> None:
    dataset = make_dataset([0.0] * 5)
    buffer = make_buffer(dataset)
    buffer.load_demos()
    model = TD3("MlpPolicy", gym.make("Pendulum-v1"), seed=0)  # Box(-2, 2) actions, like ACT_SPACE
    np.testing.assert_allclose(buffer.demo_part("actions"), model.policy.scale_action(dataset.actions), atol=1e-7)
    np.testing.assert_array_equal(buffer.demo_part("observations"), dataset.observations)
    np.testing.assert_array_equal(buffer.demo_part("next_observations"), dataset.next_observations)


def test_multi_dimensional_box_actions_are_scaled_with_their_own_bounds() -> None:
    """SB3's ``(10, 7)`` action case: per-element bounds, scaled before flattening (the bounds broadcast on the shape)."""
    action_space = spaces.Box(-np.arange(1, 71, dtype=np.float32).reshape(10, 7), np.full((10, 7), 3.0, np.float32))
    rng = np.random.default_rng(0)
    n = 6
    actions = rng.uniform(action_space.low, action_space.high, (n, 10, 7)).astype(np.float32)
    end = np.arange(n) == n - 1
    dataset = DemoDataset(
        observations=rng.normal(size=(n, 2)).astype(np.float32), actions=actions, rewards=np.zeros(n, np.float32),
        next_observations=rng.normal(size=(n, 2)).astype(np.float32), terminated=np.zeros(n, bool), truncated=end,
        episode_ids=np.zeros(n, np.int64), metadata={"env_id": "Synthetic-v0"},
    )  # fmt: skip
    buffer = DemoReplayBuffer(100, OBS_SPACE, action_space, device="cpu", demos=dataset)
    buffer.load_demos()
    expected = 2.0 * (actions - action_space.low) / (action_space.high - action_space.low) - 1.0
    np.testing.assert_allclose(buffer.demo_part("actions"), expected.reshape(n, 70), atol=1e-6)
    assert buffer.sample(8).actions.shape == (8, 70)  # as SB3's ReplayBuffer stores a (10, 7) action


def test_vec_normalize_applies_to_both_halves() -> None:
    buffer = make_buffer(make_dataset([1.0] * 20), demo_ratio=0.5)
    add_online(buffer, 20)
    vec_env = VecNormalize(DummyVecEnv([lambda: gym.make("ReacherPenaltySparse-v0")]), norm_reward=False, clip_obs=1e6)
    vec_env.obs_rms.mean = np.array([50.0, 0.0])
    vec_env.obs_rms.var = np.array([4.0, 1.0])
    vec_env.observation_space = OBS_SPACE
    np.random.seed(0)
    raw = buffer.sample(64).observations
    np.random.seed(0)
    normalised = buffer.sample(64, env=vec_env).observations
    np.testing.assert_allclose(normalised[:, 0], (raw[:, 0] - 50.0) / np.sqrt(4.0 + 1e-8), rtol=1e-5)
    assert (normalised[:32, 0] < 0).all() and (normalised[32:, 0] > 0).all()


@pytest.mark.parametrize("terminated_last", [False, True])
def test_timeouts_bootstrap_terminations_do_not(terminated_last: bool) -> None:
    buffer = make_buffer(make_dataset([1.0, 2.0, 3.0], terminated_last=terminated_last), demo_ratio=1.0)
    samples = buffer.sample(200)
    last = samples.observations[:, 0] == 102
    assert last.any()
    assert (samples.dones[last] == float(terminated_last)).all()
    assert (samples.dones[~last] == 0).all()
    assert samples.discounts is None  # one-step: the algorithm's gamma applies


def test_without_timeout_handling_time_limits_are_terminal() -> None:
    buffer = make_buffer(make_dataset([1.0, 2.0]), demo_ratio=1.0, handle_timeout_termination=False)
    samples = buffer.sample(100)
    last = samples.observations[:, 0] == 101
    assert (samples.dones[last] == 1).all()


def test_n_envs_greater_than_one() -> None:
    buffer = make_buffer(make_dataset([1.0] * 8), n_envs=3, demo_ratio=0.25)
    add_online(buffer, 10)
    assert buffer.size() == 10
    samples = buffer.sample(64)
    assert int((samples.observations[:, 0] >= 100).sum()) == 16


def test_n_step_returns_hand_computed_on_both_halves() -> None:
    gamma = 0.5
    buffer = make_buffer(make_dataset([1.0, 2.0, 3.0, 4.0], terminated_last=True), demo_ratio=0.5, n_steps=3, gamma=gamma)
    # online: 4 transitions with rewards 10, 20, 30, 40; the last one not done (newest, still running)
    for i, reward in enumerate((10.0, 20.0, 30.0, 40.0)):
        obs = np.array([[-float(i) - 1, 0.0]], dtype=np.float32)
        buffer.add(obs, obs - 0.5, np.zeros((1, 1)), np.array([reward]), np.array([0.0]), [{}])
    expected = {
        # demo starts: (return, discount, next_obs_x, done)
        100: (1 + 0.5 * 2 + 0.25 * 3, 0.125, 103, 0.0),
        101: (2 + 0.5 * 3 + 0.25 * 4, 0.125, 104, 1.0),
        102: (3 + 0.5 * 4, 0.25, 104, 1.0),
        103: (4, 0.5, 104, 1.0),
        # online starts (obs -1..-4); windows stop at the newest transition (index 3)
        -1: (10 + 5 * 2 + 0.25 * 30, 0.125, -3.5, 0.0),
        -2: (20 + 15 + 0.25 * 40, 0.125, -4.5, 0.0),
        -3: (30 + 20, 0.25, -4.5, 0.0),
        -4: (40, 0.5, -4.5, 0.0),
    }
    samples = buffer.sample(400)
    assert samples.discounts is not None
    seen = set()
    for obs, ret, disc, nxt, done in zip(
        samples.observations[:, 0].tolist(),
        samples.rewards[:, 0].tolist(),
        samples.discounts[:, 0].tolist(),
        samples.next_observations[:, 0].tolist(),
        samples.dones[:, 0].tolist(),
        strict=True,
    ):
        start = round(obs)
        assert (ret, disc, nxt, done) == pytest.approx(expected[start]), start
        seen.add(start)
    assert seen == set(expected)


def test_ratio_schedule_decays_linearly() -> None:
    buffer = make_buffer(make_dataset([1.0] * 10), demo_ratio=0.8, demo_ratio_end=0.2, demo_ratio_decay_steps=100)
    assert buffer.current_demo_ratio() == pytest.approx(0.8)
    add_online(buffer, 50)
    assert buffer.current_demo_ratio() == pytest.approx(0.5)
    buffer.sample(100)
    assert buffer.last_n_demo_samples == 50
    add_online(buffer, 100)
    assert buffer.current_demo_ratio() == pytest.approx(0.2)


def test_no_fixed_ratio_samples_one_uniform_pool() -> None:
    """``demo_ratio=None``: every stored transition equally likely, demonstrations at their natural share."""
    buffer = make_buffer(make_dataset([1.0] * 10), n_envs=2, demo_ratio=None)
    assert buffer.sample(20).observations.shape[0] == 20 and buffer.last_n_demo_samples == 20  # no online data yet
    add_online(buffer, 15)  # 15 rows x 2 envs = 30 online transitions beside 10 demonstrations
    np.random.seed(0)
    counts = []
    for _ in range(2000):
        buffer.sample(40)
        counts.append(buffer.last_n_demo_samples)
    assert len(set(counts)) > 5  # drawn per batch, not fixed
    assert np.mean(counts) / 40 == pytest.approx(10 / 40, abs=0.01)  # 10 of 40 stored transitions
    rows, _, n_online = buffer.last_batch_indices
    demo_rows = rows[n_online:] - buffer.buffer_size  # the demonstration part follows the online rows
    assert n_online == 40 - counts[-1] and (rows[:n_online] < 15).all() and ((0 <= demo_rows) & (demo_rows < 10)).all()
    assert buffer.current_demo_ratio() == counts[-1] / 40  # logged: the last batch's share
    with pytest.raises(ValueError, match="demo_ratio_end"):
        make_buffer(make_dataset([1.0] * 10), demo_ratio=None, demo_ratio_end=0.1, demo_ratio_decay_steps=10)


def test_demos_never_overwritten_by_fifo() -> None:
    dataset = make_dataset([1.0] * 6)
    buffer = DemoReplayBuffer(10, OBS_SPACE, ACT_SPACE, device="cpu", demos=dataset)
    add_online(buffer, 35)  # wraps the 10-slot FIFO three times
    assert buffer.full and buffer.size() == 10
    np.testing.assert_array_equal(buffer.demo_part("observations"), dataset.observations)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"demo_ratio": 1.5}, ValueError, "demo_ratio"),
        ({"demo_ratio_end": 0.1}, ValueError, "demo_ratio_decay_steps"),
        ({"n_steps": 3}, ValueError, "gamma"),
        ({"n_steps": 0}, ValueError, "n_steps"),
        ({"optimize_memory_usage": True}, ValueError, "optimize_memory_usage"),
        ({"demos": None}, ValueError, "needs `demos`"),
    ],
)
def test_invalid_arguments(kwargs: dict, error: type, match: str) -> None:
    arguments = {"demos": make_dataset([1.0, 2.0]), **kwargs}
    with pytest.raises(error, match=match):
        DemoReplayBuffer(100, OBS_SPACE, ACT_SPACE, device="cpu", **arguments)


def test_nested_dict_observations_are_rejected() -> None:
    space = spaces.Dict({"a": spaces.Dict({"b": OBS_SPACE})})
    with pytest.raises(TypeError, match=r"supports Dict observations of flat spaces; \['a'\] are not"):
        DemoReplayBuffer(100, space, ACT_SPACE, demos=make_dataset([1.0]))


def test_demos_for_other_spaces_raise_at_load(tmp_path: Path) -> None:
    path = make_dataset([1.0, 2.0]).save(tmp_path / "d.npz")
    wrong = spaces.Box(-1, 1, (5,), np.float32)
    buffer = DemoReplayBuffer(100, wrong, ACT_SPACE, device="cpu", demos=str(path))
    with pytest.raises(ValueError, match=r"observations have shape \(2,\), the env's \(5,\)"):
        buffer.sample(4)


def test_missing_file_only_matters_when_data_is_needed(tmp_path: Path) -> None:
    buffer = DemoReplayBuffer(100, OBS_SPACE, ACT_SPACE, device="cpu", demos=str(tmp_path / "absent.npz"))
    with pytest.raises(FileNotFoundError, match=r"absent\.npz"):
        add_online(buffer, 1)


def _demo_model(tmp_path: Path, algo: type = TD3) -> TD3:
    from sb3_demos.data.collection import collect_demos

    path = collect_demos("ReacherPenaltySparse-v0", n_episodes=3, noise_std=0.1, progress_bar=False, verbose=0).save(
        tmp_path / "demos.npz"
    )
    env = gym.make("ReacherPenaltySparse-v0")
    return algo(
        "MlpPolicy",
        env,
        seed=0,
        learning_starts=20,
        batch_size=32,
        policy_kwargs={"net_arch": [32, 32]},
        replay_buffer_class=DemoReplayBuffer,
        replay_buffer_kwargs={"demos": str(path), "demo_ratio": 0.5},
    )


def test_save_and_load_replay_buffer_keep_the_demos(tmp_path: Path) -> None:
    model = _demo_model(tmp_path)
    model.learn(60)
    model.save(tmp_path / "model.zip")
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    restored = TD3.load(tmp_path / "model.zip", env=gym.make("ReacherPenaltySparse-v0"))
    restored.load_replay_buffer(tmp_path / "buffer.pkl")
    a, b = model.replay_buffer, restored.replay_buffer
    assert isinstance(b, DemoReplayBuffer) and b.n_demos == 63 and b.pos == a.pos
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(b.demo_part("observations"), DemoDataset.load(tmp_path / "demos.npz").observations)
    restored.learn(20, reset_num_timesteps=False)  # keeps training with the demo part


def test_model_loads_for_inference_without_the_demo_file(tmp_path: Path) -> None:
    model = _demo_model(tmp_path)
    model.save(tmp_path / "model.zip")
    (tmp_path / "demos.npz").unlink()
    loaded = TD3.load(tmp_path / "model.zip", buffer_size=1)  # what rl_zoo3.enjoy does
    obs, _ = gym.make("ReacherPenaltySparse-v0").reset(seed=0)
    assert loaded.predict(obs)[0].shape == (3,)


def test_callback_logs_ratio_and_checks_env_id(tmp_path: Path) -> None:
    model = _demo_model(tmp_path, SAC)
    model.set_logger(configure(str(tmp_path / "log"), ["csv"]))
    model.learn(63, callback=DemoBufferCallback(), log_interval=1)
    rows = list(csv.DictReader((tmp_path / "log" / "progress.csv").open()))
    assert len(rows) == 3  # one dump per episode
    assert [float(row["train/demo_ratio"]) for row in rows[1:]] == [0.5, 0.5]
    assert [float(row["train/demo_samples"]) for row in rows[1:]] == [16.0, 16.0]
    other = _demo_model(tmp_path)
    other.set_env(gym.make("ReacherPenalty-v0"))
    with pytest.raises(ValueError, match=r"collected on 'ReacherPenaltySparse-v0', the model trains on 'ReacherPenalty-v0'"):
        other.learn(10, callback=DemoBufferCallback())
    with pytest.raises(TypeError, match="DemoReplayBuffer"):
        TD3("MlpPolicy", gym.make("ReacherPenaltySparse-v0")).learn(10, callback=DemoBufferCallback())


def test_callback_refuses_algorithm_n_steps_or_gamma_the_buffer_ignores(tmp_path: Path) -> None:
    from sb3_demos.data.collection import collect_demos

    path = collect_demos("ReacherPenaltySparse-v0", n_episodes=1, progress_bar=False, verbose=0).save(tmp_path / "d.npz")
    env = gym.make("ReacherPenaltySparse-v0")

    def model(n_steps: int, buffer_kwargs: dict) -> TD3:
        kwargs = {"demos": str(path), **buffer_kwargs}
        return TD3("MlpPolicy", env, n_steps=n_steps, gamma=0.9, learning_starts=0, batch_size=8,
                   replay_buffer_class=DemoReplayBuffer, replay_buffer_kwargs=kwargs)  # fmt: skip

    with pytest.raises(ValueError, match=r"the algorithm has n_steps=3 but its DemoReplayBuffer n_steps=1"):
        model(3, {}).learn(2, callback=DemoBufferCallback())
    with pytest.raises(ValueError, match=r"the algorithm has gamma=0\.9 but its DemoReplayBuffer gamma=0\.99"):
        model(1, {"n_steps": 3, "gamma": 0.99}).learn(2, callback=DemoBufferCallback())
    model(3, {"n_steps": 3, "gamma": 0.9}).learn(2, callback=DemoBufferCallback())  # consistent: trains


def test_sb3_models_outside_tests_sb3_keep_sb3s_own_buffer() -> None:
    from stable_baselines3.common.buffers import ReplayBuffer

    assert type(SAC("MlpPolicy", "Pendulum-v1", buffer_size=100).replay_buffer) is ReplayBuffer  # tests/sb3's patch is local
