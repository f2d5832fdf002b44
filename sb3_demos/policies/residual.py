"""Zero-initialised residual policies: at first the residual adds nothing to its base's action.

Residual policies exist for TD3/DDPG, SAC, TQC (sb3-contrib) and PPO/A2C, each also as a
``MultiInput`` version for Dict observations (CombinedExtractor, as SB3's ``MultiInputPolicy``).
"""

from __future__ import annotations

from typing import Any

import torch as th
from sb3_contrib.tqc.policies import TQCPolicy
from stable_baselines3.common.torch_layers import CombinedExtractor
from stable_baselines3.sac.policies import SACPolicy
from stable_baselines3.td3.policies import TD3Policy

from sb3_demos.policies.critics import OptionalRLPDCriticsMixin
from sb3_demos.policies.noise_base import NoiseBaseActorCriticPolicy


def _zero_last_linear(module: th.nn.Module) -> None:
    linears = [m for m in module.modules() if isinstance(m, th.nn.Linear)]
    if not linears:
        raise TypeError(f"no linear output layer in {module}")
    with th.no_grad():
        linears[-1].weight.zero_()
        if linears[-1].bias is not None:
            linears[-1].bias.zero_()


class ResidualTD3Policy(OptionalRLPDCriticsMixin, TD3Policy):
    """TD3/DDPG policy whose actor's output layer starts at zero (residual learning).

    With :class:`sb3_demos.ResidualActionWrapper` the first deterministic actions are
    then exactly zero corrections, i.e. the base controller itself. Only the initialisation
    differs from ``TD3Policy``; a loaded model keeps its trained weights. Use
    ``policy: sb3_demos.ResidualTD3Policy`` for ``td3`` and ``ddpg``. The critics can be RLPD's
    (:class:`~sb3_demos.policies.critics.OptionalRLPDCriticsMixin`; default: TD3's).

    :param critic_layer_norm: LayerNorm after every hidden layer of the Q-networks
    :param n_target_critics: size of the random subset of target critics the TD target takes the
        minimum over; ``None``: all of them, TD3's rule
    :param args: ``TD3Policy``'s arguments
    :param kwargs: ``TD3Policy``'s keyword arguments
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
