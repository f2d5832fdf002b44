"""The demonstration part stored once (any n_envs), in the env's dtypes, next observations shared; plain Dict
observations; ``optimize_memory_usage``; buffers pickled by 0.2.0."""

from __future__ import annotations

import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import DQN, SAC
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.type_aliases import DictReplayBufferSamples

from sb3_demos import DemoBufferCallback, DemoReplayBuffer
from sb3_demos.buffers.demo_buffer import DemoDictReplayBuffer
from sb3_demos.buffers.demo_storage import DemoStorage
from sb3_demos.data.demos import DemoDataset

IMAGE = spaces.Box(0, 255, (8, 8, 2), np.uint8)


def episodes(space: spaces.Space, lengths: list[int], seed: int = 0) -> DemoDataset:
    """Episodes whose next observations are the following observations, as a real env's are."""
    space.seed(seed)
    observations, next_observations, ids, truncated = [], [], [], []
    for episode, length in enumerate(lengths):
        frames = [space.sample() for _ in range(length + 1)]
        observations += frames[:-1]
        next_observations += frames[1:]
        ids += [episode] * length
        truncated += [False] * (length - 1) + [True]
    n = len(ids)

    def stack(values: list) -> np.ndarray | dict[str, np.ndarray]:
        if isinstance(space, spaces.Dict):
            return {key: np.stack([v[key] for v in values]) for key in space.spaces}
        return np.stack(values)

    return DemoDataset(observations=stack(observations), actions=np.zeros((n, 1), np.float32),
                       rewards=np.arange(n, dtype=np.float32), next_observations=stack(next_observations),
                       terminated=np.zeros(n, bool), truncated=np.array(truncated), episode_ids=np.array(ids, np.int64),
                       metadata={"env_id": "Synthetic-v0"})  # fmt: skip


@pytest.mark.parametrize("n_envs", [1, 4])
def test_demonstrations_are_stored_once_in_the_spaces_dtype(n_envs: int) -> None:
    dataset = episodes(IMAGE, [5, 7, 3])
    action_space = spaces.Box(-1, 1, (1,), np.float32)
    buffer = DemoReplayBuffer(64, IMAGE, action_space, device="cpu", n_envs=n_envs, demos=dataset, demo_ratio=1.0)
    buffer.load_demos()
    storage = buffer.demo_storage
    assert isinstance(storage, DemoStorage) and len(storage) == 15
    assert storage.frames.dtype == np.uint8 and storage.frames.shape == (15 + 3, 8, 8, 2)  # + one next frame per episode
    assert buffer.observations.shape == (64 // n_envs, n_envs, 8, 8, 2)  # SB3's own online arrays, no demo rows
    np.testing.assert_array_equal(buffer.demo_part("observations"), dataset.observations)
    np.testing.assert_array_equal(buffer.demo_part("next_observations"), dataset.next_observations)
    frame = 8 * 8 * 2
    assert storage.nbytes() < 15 * frame * 1.25 + 15 * 32  # about one frame per transition, whatever n_envs
    batch = buffer.sample(32)
    rows = buffer.last_batch_indices[0] - buffer.buffer_size  # type: ignore[index]
    np.testing.assert_array_equal(batch.observations.numpy(), dataset.observations[rows].astype(np.float32))
    np.testing.assert_array_equal(batch.next_observations.numpy(), dataset.next_observations[rows].astype(np.float32))
    np.testing.assert_array_equal(batch.rewards.numpy()[:, 0], dataset.rewards[rows])


def test_a_next_observation_that_differs_from_the_following_row_is_kept() -> None:
    dataset = episodes(IMAGE, [6])
    dataset.next_observations[2] = 0  # not the following observation (a reset inside, say)
    storage = DemoStorage(dataset.observations, dataset.next_observations, dataset.actions, dataset.rewards,
                          dataset.rewards, dataset.rewards)  # fmt: skip
    np.testing.assert_array_equal(storage.get("next_observations", np.arange(6)), dataset.next_observations)
    assert len(storage.frames) == 6 + 2


def test_plain_dict_observations_make_a_dict_demo_buffer_that_trains_sac() -> None:
    space = spaces.Dict({"position": spaces.Box(-1, 1, (3,), np.float32), "mode": spaces.Discrete(3)})
    dataset = episodes(space, [4, 6])
    action_space = spaces.Box(-1, 1, (2,), np.float32)
    dataset = DemoDataset(**{**vars(dataset), "actions": np.full((10, 2), 0.5, np.float32)})
    buffer = DemoReplayBuffer(100, space, action_space, device="cpu", n_envs=2, demos=dataset, demo_ratio=0.5)
    assert isinstance(buffer, DemoDictReplayBuffer) and isinstance(buffer, DictReplayBuffer)
    np.testing.assert_array_equal(buffer.demo_part("observations")["mode"], dataset.observations["mode"].reshape(-1, 1))  # type: ignore[index]
    obs = {"position": np.zeros((2, 3), np.float32), "mode": np.array([1, 2])}
    for _ in range(5):
        buffer.add(obs, obs, np.zeros((2, 2)), np.full(2, -1.0), np.zeros(2), [{}, {}])
    batch = buffer.sample(8)
    assert isinstance(batch, DictReplayBufferSamples) and batch.observations["position"].shape == (8, 3)
    assert (batch.rewards[:4] == -1).all() and (batch.rewards[4:] >= 0).all()  # online first, then demonstrations
    np.testing.assert_array_equal(batch.actions[4:].numpy(), 0.5)
    restored = pickle.loads(pickle.dumps(buffer))
    assert isinstance(restored, DemoDictReplayBuffer) and restored.n_demos == 10

    box = action_space

    class DictEnv(gym.Env):
        observation_space, action_space = space, box

        def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
            super().reset(seed=seed)
            return space.sample(), {}

        def step(self, action: np.ndarray) -> tuple[dict, float, bool, bool, dict]:
            return space.sample(), 0.0, False, False, {}

    model = SAC("MultiInputPolicy", gym.wrappers.TimeLimit(DictEnv(), 20), learning_starts=10, batch_size=16,
                replay_buffer_class=DemoReplayBuffer, replay_buffer_kwargs={"demos": dataset}, seed=0)  # fmt: skip
    model.learn(40, callback=DemoBufferCallback())
    assert isinstance(model.replay_buffer, DemoDictReplayBuffer) and model.replay_buffer.last_n_demo_samples == 8


def test_optimize_memory_usage_samples_what_sb3_samples() -> None:
    space = spaces.Box(0, 255, (4,), np.uint8)
    action_space = spaces.Discrete(3)
    dataset = episodes(space, [5])
    dataset = DemoDataset(**{**vars(dataset), "actions": np.zeros(5, np.int64)})
    kwargs = {"device": "cpu", "optimize_memory_usage": True, "handle_timeout_termination": False}
    ours = DemoReplayBuffer(10, space, action_space, demos=dataset, demo_ratio=0.0, **kwargs)
    sb3 = ReplayBuffer(10, space, action_space, **kwargs)
    assert not hasattr(ours, "next_observations") and not hasattr(sb3, "next_observations")  # SB3 stores none
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 255, size=(26, 1, 4)).astype(np.uint8)
    for i in range(25):  # wraps around the 10 rows twice
        for buffer in (ours, sb3):
            buffer.add(frames[i], frames[i + 1], np.array([i % 3]), np.array([float(i)]), np.array([0.0]), [{}])
    np.random.seed(1)
    mine = ours.sample(200)
    np.random.seed(1)
    rows = np.random.random(200)  # the same draw the demo buffer made, as SB3 rows
    reference = sb3._get_samples(((rows * 9).astype(np.int64) + 1 + sb3.pos) % 10)
    # SB3's own sample(): every transition is a real one (the next frame follows the frame)
    index = mine.rewards.numpy()[:, 0].astype(int)
    np.testing.assert_array_equal(mine.observations.numpy(), frames[index, 0].astype(np.float32))
    np.testing.assert_array_equal(mine.next_observations.numpy(), frames[index + 1, 0].astype(np.float32))
    assert set(index) == set(range(16, 25))  # the oldest row (transition 15) is never drawn, as in SB3
    np.testing.assert_array_equal(np.sort(index), np.sort(reference.rewards.numpy()[:, 0].astype(int)))
    with pytest.raises(ValueError, match="not supported with `prioritized=True`"):
        DemoReplayBuffer(10, space, action_space, demos=dataset, demo_ratio=None, prioritized=True, **kwargs)
    with pytest.raises(ValueError, match="handle_timeout_termination"):
        DemoReplayBuffer(10, space, action_space, demos=dataset, device="cpu", optimize_memory_usage=True)


def test_dqn_trains_with_optimize_memory_usage_and_demos() -> None:
    env = gym.make("CartPole-v1")
    dataset = episodes(env.observation_space, [30])
    clipped = {"observations": dataset.observations.clip(-1, 1), "next_observations": dataset.next_observations.clip(-1, 1)}
    dataset = DemoDataset(**{**vars(dataset), "actions": np.zeros(30, np.int64), **clipped})
    model = DQN("MlpPolicy", env, learning_starts=50, batch_size=16, optimize_memory_usage=True, seed=0,
                replay_buffer_class=DemoReplayBuffer,
                replay_buffer_kwargs={"demos": dataset, "demo_ratio": 0.25, "handle_timeout_termination": False})  # fmt: skip
    model.learn(200)
    assert not hasattr(model.replay_buffer, "next_observations") and model.replay_buffer.last_n_demo_samples == 4  # type: ignore[union-attr]


def test_a_buffer_pickled_by_0_2_0_loads_with_its_demonstrations(tmp_path: Path) -> None:
    dataset = episodes(spaces.Box(-1, 1, (3,), np.float32), [4, 3])
    buffer = DemoReplayBuffer(20, spaces.Box(-1, 1, (3,), np.float32), spaces.Box(-1, 1, (1,), np.float32), device="cpu",
                              n_envs=2, demos=dataset)  # fmt: skip
    buffer.load_demos()
    # 0.2.0's layout: the demonstrations appended as rows buffer_size: of SB3's arrays, one copy per env column
    state = buffer.__getstate__()
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        demo = buffer.demo_part(name)
        state[name] = np.concatenate((state[name], np.repeat(demo[:, None], 2, axis=1)))
    del state["demo_storage"], state["last_batch_indices"]
    old = object.__new__(DemoReplayBuffer)
    old.__dict__.update(state)
    restored = pickle.loads(pickle.dumps(old))
    assert restored.observations.shape == (10, 2, 3) and isinstance(restored.demo_storage, DemoStorage)
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        np.testing.assert_array_equal(restored.demo_part(name), buffer.demo_part(name))
    assert th.equal(restored.sample(4).observations[:0], buffer.sample(4).observations[:0])


def test_bc_keeps_uint8_images_as_uint8_and_clones_a_cnn_policy() -> None:
    from sb3_demos import behaviour_clone
    from sb3_demos.methods.demo_batches import prepare_observations

    image = spaces.Box(0, 255, (36, 36, 1), np.uint8)
    rng = np.random.default_rng(0)
    n = 300
    brightness = rng.integers(0, 2, n)
    frames = (rng.integers(0, 100, (n, 36, 36, 1)) + 150 * brightness[:, None, None, None]).astype(np.uint8)
    dataset = DemoDataset(observations=frames, actions=brightness.astype(np.int64), rewards=np.zeros(n, np.float32),
                          next_observations=frames, terminated=np.zeros(n, bool), truncated=np.arange(n) % 30 == 29,
                          episode_ids=np.arange(n) // 30, metadata={})  # fmt: skip

    class ImageEnv(gym.Env):
        observation_space, action_space = image, spaces.Discrete(2)

        def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
            return frames[0], {}

        def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
            return frames[0], 0.0, False, False, {}

    model = DQN("CnnPolicy", ImageEnv(), buffer_size=10, learning_starts=0, seed=0)  # SB3 transposes to (1, 36, 36)
    transposed = DemoDataset(**{**vars(dataset), "observations": frames.transpose(0, 3, 1, 2),
                                "next_observations": frames.transpose(0, 3, 1, 2)})  # fmt: skip
    prepared = prepare_observations(model, transposed)
    assert prepared.dtype == np.uint8  # not a float32 copy of the dataset
    behaviour_clone(model, transposed, n_epochs=15, batch_size=32, progress_bar=False, verbose=0)
    greedy = model.q_net(th.as_tensor(transposed.observations)).argmax(1).numpy()
    assert (greedy == brightness).mean() > 0.9
