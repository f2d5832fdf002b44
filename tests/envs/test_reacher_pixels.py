"""The pixel Reacher ids: images of the simulator's state, deterministic, headless."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import sb3_demos_envs  # noqa: F401
from sb3_demos_envs import ReacherPenaltyPixelsEnv
from sb3_demos_envs.raster import END_EFFECTOR, TARGET, ZONE


def pixel_of(env: ReacherPenaltyPixelsEnv, point: np.ndarray) -> tuple[int, int]:
    size, arena = env.image_size, env.layout.arena_size
    return int((arena - point[1]) / arena * size), int(point[0] / arena * size)


@pytest.mark.parametrize("image_size", [64, 32])
def test_the_image_shows_the_state(image_size: int) -> None:
    env = gym.make("ReacherPenaltyRandomPixels-v0", image_size=image_size)
    unwrapped = env.unwrapped
    assert isinstance(unwrapped, ReacherPenaltyPixelsEnv)
    env.action_space.seed(0)  # unseeded, 23 runs in 3000 ended with the end effector on the zone's centre
    obs, info = env.reset(seed=3)
    assert obs.shape == (image_size, image_size, 3) and obs.dtype == np.uint8 and env.observation_space.contains(obs)
    for _ in range(5):
        obs, _, _, _, info = env.step(env.action_space.sample())
        row, col = pixel_of(unwrapped, info["end_effector"])
        assert tuple(obs[row, col]) == END_EFFECTOR
        if not np.allclose(np.hypot(*(info["end_effector"] - info["target"])), 0, atol=60):
            row, col = pixel_of(unwrapped, info["target"])
            assert tuple(obs[row, col]) == TARGET
    zone_x, zone_y, _ = unwrapped.layout.zones[1]
    row, col = pixel_of(unwrapped, np.array([zone_x, zone_y]))
    assert tuple(obs[row, col]) == ZONE
    np.testing.assert_allclose(unwrapped.state_observation()[-4:-2], (info["target"] - 500) / 500, atol=1e-6)


def test_same_seed_same_frames_and_no_display(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    frames = []
    for _ in range(2):
        env = gym.make("ReacherPenaltyRandomPixels-v0")
        env.action_space.seed(0)
        run = [env.reset(seed=7)[0]]
        run += [env.step(env.action_space.sample())[0] for _ in range(10)]
        frames.append(np.stack(run))
    np.testing.assert_array_equal(frames[0], frames[1])
    assert len({frame.tobytes() for frame in frames[0]}) > 5  # the arm moves in the image


def test_bad_image_size_is_refused() -> None:
    with pytest.raises(ValueError, match=r"`image_size` must be an integer >= 16, got 8"):
        gym.make("ReacherPenaltyPixels-v0", image_size=8)
