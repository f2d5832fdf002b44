"""A small convolutional features extractor for image observations, sized for training on a CPU.

SB3's ``NatureCNN`` (three conv layers, 32-64-64 channels, a 512-unit linear layer) costs about
3.7 M multiply-adds per 64 x 64 image; :class:`SmallCNN` (two conv layers, 16-32 channels, a
64-unit linear layer) about 1.1 M, and a TD3 gradient step on a batch of images runs it on both
observations and next observations, for the actor, the critics and their targets. In a YAML:
``policy_kwargs: "dict(features_extractor_class=get_class_by_name('sb3_demos.SmallCNN'))"``.
"""

from __future__ import annotations

import torch as th
from gymnasium import spaces
from stable_baselines3.common.preprocessing import is_image_space
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn


class SmallCNN(BaseFeaturesExtractor):
    """Two strided conv layers and a linear layer, for channel-first uint8 images (SB3 transposes channel-last ones).

    :param observation_space: a channel-first image ``Box`` (as SB3's ``VecTransposeImage`` gives)
    :param features_dim: size of the output features
    :param channels: output channels of the two conv layers
    :param normalized_image: the images are already in [0, 1] floats (SB3's flag of the same name)
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        features_dim: int = 64,
        channels: tuple[int, int] = (16, 32),
        normalized_image: bool = False,
    ) -> None:
        if not isinstance(observation_space, spaces.Box) or not is_image_space(
            observation_space, check_channels=False, normalized_image=normalized_image
        ):
            raise ValueError(f"SmallCNN takes image observations (a uint8 Box of rank 3), got {observation_space}")
        if isinstance(features_dim, bool) or not isinstance(features_dim, int) or features_dim < 1:
            raise ValueError(f"`features_dim` must be an integer >= 1, got {features_dim!r}")
        if len(channels) != 2 or any(isinstance(c, bool) or not isinstance(c, int) or c < 1 for c in channels):
            raise ValueError(f"`channels` must be two integers >= 1, got {channels!r}")
        shape = observation_space.shape
        if min(shape[1:]) < 20:
            raise ValueError(f"SmallCNN needs channel-first images of at least 20 x 20, got shape {shape}")
        super().__init__(observation_space, features_dim)
        self.cnn = nn.Sequential(
            nn.Conv2d(shape[0], channels[0], kernel_size=8, stride=4),
            nn.ReLU(),
            nn.Conv2d(channels[0], channels[1], kernel_size=4, stride=2),
            nn.ReLU(),
            nn.Flatten(),
        )
        with th.no_grad():
            n_flatten = self.cnn(th.as_tensor(observation_space.sample()[None]).float()).shape[1]
        self.linear = nn.Sequential(nn.Linear(n_flatten, features_dim), nn.ReLU())

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return self.linear(self.cnn(observations))
