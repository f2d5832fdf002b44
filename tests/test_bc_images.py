"""Behaviour cloning of image policies: ``CnnPolicy`` and ``MultiInputPolicy`` for TD3, SAC, PPO and DQN, from
channel-last uint8 demonstrations behind SB3's ``VecTransposeImage``, with ``VecNormalize`` on the vector part only."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3 import DQN, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize, VecTransposeImage

from sb3_demos import behaviour_clone
from sb3_demos.data.demos import DemoDataset
from sb3_demos.methods.demo_batches import prepare_observations

SIDE, N, LENGTH = 36, 240, 12
IMAGE = spaces.Box(0, 255, (SIDE, SIDE, 1), np.uint8)  # channel-last, as an env renders it
VECTOR = spaces.Box(-10, 10, (2,), np.float32)
ACTION = spaces.Box(-1, 1, (1,), np.float32)
CHOICE = spaces.Discrete(2)  # DQN's: 1 on bright images, 0 on dark


def frames(brightness: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Noisy images, bright where ``brightness`` is 1: the action to clone is readable from the image only."""
    noise = rng.integers(0, 80, (len(brightness), SIDE, SIDE, 1))
    return (noise + 160 * brightness[:, None, None, None]).astype(np.uint8)


class BrightnessEnv(gym.Env):
    """An image (and, with ``with_vector``, a vector of offset noise): the expert acts +0.8 on bright images, -0.8 on dark
    (with ``discrete``: 1 and 0)."""

    def __init__(self, with_vector: bool, discrete: bool = False) -> None:
        self.with_vector = with_vector
        self.observation_space = spaces.Dict({"image": IMAGE, "vector": VECTOR}) if with_vector else IMAGE
        self.action_space: spaces.Space = CHOICE if discrete else ACTION
        self._rng = np.random.default_rng(0)

    def _obs(self) -> Any:
        image = frames(self._rng.integers(0, 2, 1), self._rng)[0]
        return {"image": image, "vector": (5 + self._rng.normal(size=2)).astype(np.float32)} if self.with_vector else image

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        super().reset(seed=seed)
        return self._obs(), {}

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict]:
        return self._obs(), 0.0, False, False, {}


def demonstrations(with_vector: bool, discrete: bool = False) -> tuple[DemoDataset, np.ndarray]:
    rng = np.random.default_rng(1)
    brightness = rng.integers(0, 2, N + 1)
    images = frames(brightness, rng)
    observations: Any = images
    if with_vector:
        observations = {"image": images, "vector": (5 + rng.normal(size=(N + 1, 2))).astype(np.float32)}

    def rows(part: slice) -> Any:
        return {k: v[part] for k, v in observations.items()} if with_vector else observations[part]

    actions = (
        brightness[:N].astype(np.int64) if discrete else np.where(brightness[:N, None] == 1, 0.8, -0.8).astype(np.float32)
    )
    dataset = DemoDataset(observations=rows(slice(0, N)), actions=actions, rewards=np.zeros(N, np.float32),
                          next_observations=rows(slice(1, N + 1)), terminated=np.zeros(N, bool),
                          truncated=np.arange(N) % LENGTH == LENGTH - 1, episode_ids=np.arange(N) // LENGTH,
                          metadata={})  # fmt: skip
    return dataset, brightness[:N]


def model_of(algo: type[BaseAlgorithm], with_vector: bool) -> BaseAlgorithm:
    discrete = algo is DQN
    venv: Any = VecTransposeImage(DummyVecEnv([lambda: BrightnessEnv(with_vector, discrete)]))  # as SB3 would wrap it
    if with_vector:
        venv = VecNormalize(venv, norm_obs_keys=["vector"], norm_reward=False)
    policy = "MultiInputPolicy" if with_vector else "CnnPolicy"
    kwargs: dict[str, Any] = {"policy_kwargs": {"net_arch": [32], "features_extractor_kwargs": {"features_dim": 32}}}
    if with_vector:
        kwargs["policy_kwargs"] = {"net_arch": [32], "features_extractor_kwargs": {"cnn_output_dim": 32}}
    if algo is not PPO:
        kwargs["buffer_size"] = 10
    else:
        kwargs.update(n_steps=16, batch_size=16)
    return algo(policy, venv, seed=0, **kwargs)


@pytest.mark.parametrize("with_vector", [False, True], ids=["CnnPolicy", "MultiInputPolicy"])
@pytest.mark.parametrize("algo", [TD3, SAC, PPO, DQN])
def test_image_policies_clone_channel_last_uint8_demos(algo: type[BaseAlgorithm], with_vector: bool) -> None:
    dataset, brightness = demonstrations(with_vector, discrete=algo is DQN)
    model = model_of(algo, with_vector)
    result = behaviour_clone(model, dataset, n_epochs=25, batch_size=32, validation_fraction=0.0, progress_bar=False,
                             verbose=0)  # fmt: skip
    assert result.train_losses[-1] < 0.5 * result.train_losses[0]
    obs: Any = dataset.observations
    if with_vector:
        obs = {"image": obs["image"], "vector": model.get_vec_normalize_env().normalize_obs(obs)["vector"]}  # type: ignore[union-attr]
    actions, _ = model.predict(obs, deterministic=True)  # channel-last, as the env gives it: SB3 transposes
    if algo is DQN:
        assert actions.shape == (N,) and actions.dtype == np.int64
        assert (actions == brightness).mean() > 0.9
        return
    assert actions.shape == (N, 1)
    assert (np.sign(actions[:, 0]) == np.where(brightness == 1, 1, -1)).mean() > 0.9


def test_vec_normalize_is_left_off_the_images() -> None:
    dataset, _ = demonstrations(with_vector=True)
    model = model_of(SAC, with_vector=True)
    vec_normalize = model.get_vec_normalize_env()
    assert vec_normalize is not None and vec_normalize.norm_obs_keys == ["vector"]
    transposed = DemoDataset(**{**vars(dataset), "observations": {"image": dataset.observations["image"].transpose(0, 3, 1, 2),  # type: ignore[index]
                                                                   "vector": dataset.observations["vector"]}})  # type: ignore[index]  # fmt: skip
    before = vec_normalize.obs_rms["vector"].count  # type: ignore[index]
    prepared = prepare_observations(model, transposed)
    assert isinstance(prepared, dict)
    assert prepared["image"].dtype == np.uint8  # raw pixels, never a float copy: SB3's policy scales them per batch
    np.testing.assert_array_equal(prepared["image"], transposed.observations["image"])  # type: ignore[index]
    assert prepared["vector"].dtype == np.float32
    assert vec_normalize.obs_rms["vector"].count == pytest.approx(before + N)  # type: ignore[index]
    assert abs(float(prepared["vector"].mean())) < 0.2  # the vector part is normalised (its raw mean is 5)
    assert "image" not in vec_normalize.obs_rms  # type: ignore[operator]
