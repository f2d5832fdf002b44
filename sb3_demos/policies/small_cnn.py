"""A small convolutional features extractor for image observations, sized for training on a CPU.

SB3's ``NatureCNN`` (three conv layers, 32-64-64 channels, a 512-unit linear layer) costs about
3.7 M multiply-adds per 64 x 64 image; :class:`SmallCNN` (two conv layers, 16-32 channels, a
64-unit linear layer) about 1.1 M, and a TD3 gradient step on a batch of images runs it on both
observations and next observations, for the actor, the critics and their targets. In a YAML:
``policy_kwargs: "dict(features_extractor_class=get_class_by_name('sb3_demos.SmallCNN'))"``.

``random_shift`` (DrQ's augmentation, Kostrikov et al. 2020) shifts each image of a batch by a
random number of pixels, up to ``random_shift`` in each direction (edge pixels repeated), while the
module is in training mode: SB3 puts the policy in training mode for its gradient steps only, so
acting, evaluation and the target networks (always in evaluation mode) see the images unchanged.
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
    :param random_shift: largest random shift in pixels applied in training mode (0: none)
    """

    def __init__(
        self,
        observation_space: spaces.Box,
        features_dim: int = 64,
        channels: tuple[int, int] = (16, 32),
        normalized_image: bool = False,
        random_shift: int = 0,
    ) -> None:
        if not isinstance(observation_space, spaces.Box) or not is_image_space(
            observation_space, check_channels=False, normalized_image=normalized_image
        ):
            raise ValueError(f"SmallCNN takes image observations (a uint8 Box of rank 3), got {observation_space}")
        if isinstance(features_dim, bool) or not isinstance(features_dim, int) or features_dim < 1:
            raise ValueError(f"`features_dim` must be an integer >= 1, got {features_dim!r}")
        if len(channels) != 2 or any(isinstance(c, bool) or not isinstance(c, int) or c < 1 for c in channels):
            raise ValueError(f"`channels` must be two integers >= 1, got {channels!r}")
        if isinstance(random_shift, bool) or not isinstance(random_shift, int) or random_shift < 0:
            raise ValueError(f"`random_shift` must be an integer >= 0, got {random_shift!r}")
        self.random_shift = random_shift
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
        if self.training and self.random_shift:
            observations = shift_images(observations, self.random_shift)
        return self.linear(self.cnn(observations))


def shift_images(images: th.Tensor, max_shift: int) -> th.Tensor:
    """Each image of a ``(n, c, h, w)`` batch moved by its own random offset in ``[-max_shift, max_shift]`` pixels
    along each axis, the border pixels repeated into the uncovered strip."""
    n, _, height, width = images.shape
    padded = nn.functional.pad(images, (max_shift,) * 4, mode="replicate")
    offsets = th.randint(0, 2 * max_shift + 1, (2, n, 1), device=images.device)
    rows = (offsets[0] + th.arange(height, device=images.device))[:, :, None]  # (n, h, 1)
    cols = (offsets[1] + th.arange(width, device=images.device))[:, None, :]  # (n, 1, w)
    batch = th.arange(n, device=images.device)[:, None, None]
    return padded.permute(0, 2, 3, 1)[batch, rows, cols].permute(0, 3, 1, 2)
