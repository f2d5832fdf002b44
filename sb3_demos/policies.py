"""Policies: PPO/A2C with a noise base (``std = noise_base + exp(log_std)``), and zero-initialised residual policies.

Residual policies exist for TD3/DDPG, SAC, TQC (sb3-contrib) and PPO/A2C, each also as a
``MultiInput`` version for Dict observations (CombinedExtractor, as SB3's ``MultiInputPolicy``).
"""

from __future__ import annotations

from typing import Any

import torch as th
from gymnasium import spaces
from sb3_contrib.tqc.policies import TQCPolicy
from stable_baselines3.common.distributions import DiagGaussianDistribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import CombinedExtractor
from stable_baselines3.sac.policies import SACPolicy
from stable_baselines3.td3.policies import TD3Policy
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
    ``policy: sb3_demos.policies.NoiseBaseActorCriticPolicy`` with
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


def _zero_last_linear(module: th.nn.Module) -> None:
    linears = [m for m in module.modules() if isinstance(m, th.nn.Linear)]
    if not linears:
        raise TypeError(f"no linear output layer in {module}")
    with th.no_grad():
        linears[-1].weight.zero_()
        if linears[-1].bias is not None:
            linears[-1].bias.zero_()


class ResidualTD3Policy(TD3Policy):
    """TD3/DDPG policy whose actor's output layer starts at zero (residual learning).

    With :class:`sb3_demos.wrappers.ResidualActionWrapper` the first deterministic actions are
    then exactly zero corrections, i.e. the base controller itself. Only the initialisation
    differs from ``TD3Policy``; a loaded model keeps its trained weights. Use
    ``policy: sb3_demos.policies.ResidualTD3Policy`` for ``td3`` and ``ddpg``.
    """

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        _zero_last_linear(self.actor.mu)
        self.actor_target.load_state_dict(self.actor.state_dict())


class ResidualSACPolicy(SACPolicy):
    """SAC policy whose Gaussian mean layer starts at zero (the log-std layer is unchanged).

    The deterministic action ``tanh(mean)`` is then exactly zero at first; see
    :class:`ResidualTD3Policy`.
    """

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        _zero_last_linear(self.actor.mu)


class ResidualActorCriticPolicy(NoiseBaseActorCriticPolicy):
    """PPO/A2C policy (with the noise base of its parent) whose action mean layer starts at zero."""

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        _zero_last_linear(self.action_net)


class ResidualTQCPolicy(TQCPolicy):
    """TQC policy whose Gaussian mean layer starts at zero (the log-std layer is unchanged); see :class:`ResidualTD3Policy`."""

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        _zero_last_linear(self.actor.mu)


def _multi_input(kwargs: dict[str, Any]) -> dict[str, Any]:
    return {"features_extractor_class": CombinedExtractor, **kwargs}


class ResidualMultiInputTD3Policy(ResidualTD3Policy):
    """:class:`ResidualTD3Policy` for Dict observations (SB3's ``MultiInputPolicy`` extractor)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **_multi_input(kwargs))


class ResidualMultiInputSACPolicy(ResidualSACPolicy):
    """:class:`ResidualSACPolicy` for Dict observations."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **_multi_input(kwargs))


class ResidualMultiInputTQCPolicy(ResidualTQCPolicy):
    """:class:`ResidualTQCPolicy` for Dict observations."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **_multi_input(kwargs))


class ResidualMultiInputActorCriticPolicy(ResidualActorCriticPolicy):
    """:class:`ResidualActorCriticPolicy` for Dict observations."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **_multi_input(kwargs))
