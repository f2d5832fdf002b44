"""PPO/A2C with a noise base: ``std = noise_base + exp(log_std)`` (the report's sigma_0 under the learned std)."""

from __future__ import annotations

from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.distributions import DiagGaussianDistribution
from stable_baselines3.common.policies import ActorCriticPolicy
from torch.distributions import Normal


class NoiseBaseGaussianDistribution(DiagGaussianDistribution):
    """Diagonal Gaussian with ``std = noise_base + exp(log_std)``.

    :param action_dim: dimension of the action space
    :param noise_base: the std floor (>= 0), in action units
    """

    def __init__(self, action_dim: int, noise_base: float = 0.0) -> None:
        super().__init__(action_dim)
        self.noise_base = noise_base

    def proba_distribution(self, mean_actions: th.Tensor, log_std: th.Tensor) -> NoiseBaseGaussianDistribution:  # type: ignore[override]
        std = th.ones_like(mean_actions) * (self.noise_base + log_std.exp())
        self.distribution = Normal(mean_actions, std)
        return self


class NoiseBaseActorCriticPolicy(ActorCriticPolicy):
    """Actor-critic policy with a noise base ``noise_base`` (the report's sigma_0) under the learned std.

    The action std is ``noise_base + exp(log_std)`` (``sigma = sigma_0 + sigma_learned``), so
    exploration never collapses below ``noise_base`` however small the learned part becomes;
    the better the initial policy, the smaller the base it needs. ``noise_base`` is an ordinary
    policy keyword argument: it is saved and loaded with the model. Use it in an rl_zoo3 YAML as
    ``policy: sb3_demos.NoiseBaseActorCriticPolicy`` with
    ``policy_kwargs: "dict(noise_base=0.1)"``. Box action spaces only, without gSDE.

    :param observation_space: observation space
    :param action_space: action space (Box)
    :param lr_schedule: learning rate schedule
    :param noise_base: std floor (>= 0), in action units
    :param args: the other positional arguments of ``ActorCriticPolicy``
    :param kwargs: the other keyword arguments of ``ActorCriticPolicy``
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Any,
        *args: Any,
        noise_base: float = 0.0,
        **kwargs: Any,
    ) -> None:
        if not isinstance(action_space, spaces.Box):
            raise TypeError(f"NoiseBaseActorCriticPolicy needs a Box action space, got {action_space}")
        if kwargs.get("use_sde", False):
            raise ValueError("NoiseBaseActorCriticPolicy does not support use_sde=True")
        if isinstance(noise_base, bool) or not isinstance(noise_base, (int, float)) or not noise_base >= 0:
            raise ValueError(f"`noise_base` must be a number >= 0, got {noise_base!r}")
        self._noise_base = float(noise_base)
        super().__init__(observation_space, action_space, lr_schedule, *args, **kwargs)
        self.action_dist = NoiseBaseGaussianDistribution(int(action_space.shape[0]), self._noise_base)

    @property
    def noise_base(self) -> float:
        return self._noise_base

    @noise_base.setter
    def noise_base(self, value: float) -> None:
        self._noise_base = float(value)
        self.action_dist.noise_base = self._noise_base  # type: ignore[attr-defined]

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["noise_base"] = self._noise_base
        return data
