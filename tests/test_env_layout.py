"""Channel-last demonstrations of the raw env, used behind VecFrameStack and VecTransposeImage."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3 import DQN
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecFrameStack, VecTransposeImage

from sb3_demos import DemoBufferCallback, DemoReplayBuffer, collect_demos
from sb3_demos.data.env_layout import demos_for_wrappers

IMAGE = spaces.Box(0, 255, (36, 36, 2), np.uint8)


class Frames(gym.Env):
    """Each step's image is filled with the step count (channel 0) and the action (channel 1); 6 steps per episode."""

    observation_space, action_space = IMAGE, spaces.Discrete(3)

    def _frame(self, action: int = 0) -> np.ndarray:
        frame = np.zeros(IMAGE.shape, np.uint8)
        frame[..., 0], frame[..., 1] = 10 * (self.t + 1), action
        return frame

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.t = 0
        return self._frame(), {}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict]:
        self.t += 1
        return self._frame(int(action)), 1.0, self.t == 6, False, {}


class Expert:
    def predict(self, observation: np.ndarray, state: object = None, episode_start: object = None, deterministic: bool = True):  # type: ignore[no-untyped-def]
        observation = np.asarray(observation)
        return (observation[..., 0, 0, 0] // 10 % 3).astype(np.int64), state


gym.register("FramesTest-v0", entry_point=Frames)


def rollout(env: VecFrameStack | VecTransposeImage, steps: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(observation, next observation) pairs the wrapped env shows, acting like the expert."""
    pairs = []
    obs = env.reset()
    for _ in range(steps):
        action = Expert().predict(_last_frame(obs))[0]
        next_obs, _, dones, infos = env.step(action)
        final = infos[0]["terminal_observation"] if dones[0] else next_obs[0]
        pairs.append((obs[0], final))
        obs = next_obs
    return pairs


def _last_frame(obs: np.ndarray) -> np.ndarray:
    """The newest channel-last frame of a transposed stack (n, 2k, H, W)."""
    return np.moveaxis(obs[:, -2:], 1, -1)


@pytest.mark.parametrize("n_stack", [1, 3])
def test_raw_demos_match_what_the_wrapped_env_shows(n_stack: int) -> None:
    demos = collect_demos("FramesTest-v0", Expert(), n_episodes=2, progress_bar=False, verbose=0)
    assert demos.observations.shape == (12, 36, 36, 2)  # channel-last, one frame per step
    venv = make_vec_env("FramesTest-v0", n_envs=1)
    env = VecTransposeImage(VecFrameStack(venv, n_stack)) if n_stack > 1 else VecTransposeImage(venv)
    laid_out = demos_for_wrappers(demos, env)
    assert laid_out.observations.shape == (12, 2 * n_stack, 36, 36) == (12, *env.observation_space.shape)
    for i, (obs, next_obs) in enumerate(rollout(env, 12)):
        np.testing.assert_array_equal(laid_out.observations[i], obs, err_msg=f"observation {i}")
        np.testing.assert_array_equal(laid_out.next_observations[i], next_obs, err_msg=f"next observation {i}")
    assert demos_for_wrappers(laid_out, env) is laid_out  # already in the env's layout


def test_dqn_behind_the_wrappers_trains_with_raw_demos() -> None:
    demos = collect_demos("FramesTest-v0", Expert(), n_episodes=3, progress_bar=False, verbose=0)
    env = VecFrameStack(make_vec_env("FramesTest-v0", n_envs=2), 2)
    model = DQN("CnnPolicy", env, buffer_size=200, learning_starts=20, batch_size=8, seed=0,
                replay_buffer_class=DemoReplayBuffer, replay_buffer_kwargs={"demos": demos, "demo_ratio": 0.5})  # fmt: skip
    assert isinstance(model.get_env(), VecTransposeImage)  # added by SB3
    model.learn(40, callback=DemoBufferCallback())
    buffer = model.replay_buffer
    assert isinstance(buffer, DemoReplayBuffer) and buffer.demo_part("observations").shape == (18, 4, 36, 36)
    assert buffer.demo_part("observations").dtype == np.uint8


def test_without_the_env_the_buffer_transposes_and_names_the_callback_for_stacks() -> None:
    demos = collect_demos("FramesTest-v0", Expert(), n_episodes=1, progress_bar=False, verbose=0)
    channel_first = spaces.Box(0, 255, (2, 36, 36), np.uint8)
    buffer = DemoReplayBuffer(20, channel_first, spaces.Discrete(3), device="cpu", demos=demos, demo_ratio=1.0)
    batch = buffer.sample(4)  # no env seen: the transposition is read off the spaces
    assert batch.observations.shape == (4, 2, 36, 36)
    np.testing.assert_array_equal(buffer.demo_part("observations"), demos.observations.transpose(0, 3, 1, 2))
    stacked = spaces.Box(0, 255, (4, 36, 36), np.uint8)
    buffer = DemoReplayBuffer(20, stacked, spaces.Discrete(3), device="cpu", demos=demos, demo_ratio=1.0)
    with pytest.raises(ValueError, match=r"the env's \(4, 36, 36\).*add sb3_demos\.DemoBufferCallback"):
        buffer.sample(4)
