"""Handles on the actor and the critic of SB3 models, for BC, pre-heating and learning rates.

Value-based models (DQN, sb3-contrib's QR-DQN): :func:`value_network` and :func:`discrete_q_values`.

Supported: ``TD3`` and ``DDPG`` (a TD3 subclass), ``SAC``, sb3-contrib's ``TQC`` (an actor and
an ensemble of quantile critics, like SAC's) and on-policy actor-critic models (``PPO``,
``A2C``), with Box or Dict observations (``MlpPolicy`` / ``MultiInputPolicy``). ``CrossQ`` is
refused: its critics' batch renormalisation needs joint batches of states and next states,
which the BC term and pre-heating do not build. For on-policy models the "actor" is the policy head (policy MLP,
``action_net``, ``log_std``) plus a features extractor it shares with the value head (frozen
with it, so the actor's function cannot change); the "critic" is the value head.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, cast

import torch as th
from stable_baselines3 import SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm
from stable_baselines3.common.policies import ActorCriticPolicy
from torch.utils.hooks import RemovableHandle


def off_policy_classes() -> tuple[type[BaseAlgorithm], ...]:
    """The off-policy algorithms with an ``actor`` and a ``critic`` these tools handle.

    :return: ``(TD3, SAC, TQC)`` (TQC when sb3-contrib is installed; DDPG is a TD3)
    """
    try:
        from sb3_contrib import TQC
    except ImportError:  # pragma: no cover - sb3-contrib comes with rl_zoo3
        return (TD3, SAC)
    return (TD3, SAC, TQC)


def is_off_policy(model: BaseAlgorithm) -> bool:
    """Whether ``model`` is one of :func:`off_policy_classes`.

    :param model: any SB3 model
    :return: ``True`` for DDPG, TD3, SAC and TQC
    """
    return isinstance(model, off_policy_classes())


def _qrdqn_class() -> type | None:
    try:
        from sb3_contrib import QRDQN
    except ImportError:  # pragma: no cover - sb3-contrib comes with rl_zoo3
        return None
    return QRDQN


def is_quantile_model(model: Any) -> bool:
    """Whether ``model`` is sb3-contrib's QR-DQN (quantile network) rather than DQN."""
    qrdqn = _qrdqn_class()
    return qrdqn is not None and isinstance(model, qrdqn)


def value_network(model: Any, target: bool = False) -> th.nn.Module:
    """DQN's ``q_net`` (``q_net_target``), QR-DQN's ``quantile_net`` (``quantile_net_target``)."""
    if is_quantile_model(model):
        return model.quantile_net_target if target else model.quantile_net
    return model.q_net_target if target else model.q_net


def discrete_q_values(model: Any, observations: Any, target: bool = False) -> th.Tensor:
    """``Q(s, .)`` of a DQN (its Q-network) or a QR-DQN (the mean of its quantiles), ``(batch, n_actions)``.

    :param model: DQN or QR-DQN
    :param observations: a tensor, or a dict of tensors for Dict observations
    :param target: use the target network
    :return: the Q-values
    """
    values = value_network(model, target)(observations)
    return values.mean(dim=1) if is_quantile_model(model) else values


def deterministic_actions(model: BaseAlgorithm, observations: Any) -> th.Tensor:
    """The deterministic action of the model's actor, differentiable, scaled to [-1, 1] for off-policy models.

    :param model: a supported model
    :param observations: a tensor, or a dict of tensors for Dict observations
    :return: the actions
    """
    if isinstance(model, TD3):
        return model.actor(observations)
    if is_off_policy(model):
        return model.actor(observations, deterministic=True)  # type: ignore[attr-defined]
    return model.policy.get_distribution(observations).mode()  # type: ignore[operator]


def q_value(model: BaseAlgorithm, observations: Any, actions: th.Tensor) -> th.Tensor:
    """``Q(s, a)`` of an off-policy model's first critic (TQC: the mean of its first critic's quantiles).

    :param model: DDPG, TD3, SAC or TQC
    :param observations: a tensor, or a dict of tensors
    :param actions: actions scaled to [-1, 1]
    :return: shape ``(batch, 1)``
    """
    values = model.critic(observations, actions)  # type: ignore[attr-defined]
    if isinstance(values, tuple):
        return values[0]
    return values[:, 0].mean(dim=1, keepdim=True)  # TQC: (batch, n_critics, n_quantiles)


def _check(model: BaseAlgorithm) -> None:
    if type(model).__name__ == "CrossQ":
        raise TypeError("CrossQ is not supported: its critics' batch renormalisation needs joint state/next-state batches")
    if is_off_policy(model):
        return
    if isinstance(model, OnPolicyAlgorithm) and isinstance(model.policy, ActorCriticPolicy):
        return
    raise TypeError(f"supported models: DDPG, TD3, SAC, TQC and on-policy actor-critic (PPO, A2C); got {type(model).__name__}")


def actor_parameters(model: BaseAlgorithm) -> list[th.nn.Parameter]:
    """Parameters that define the model's policy.

    :param model: a DDPG, TD3, SAC, PPO or A2C model
    :return: the actor's parameters (on-policy: policy head, ``log_std`` and the features extractor it uses)
    """
    _check(model)
    if is_off_policy(model):
        return list(model.actor.parameters())  # type: ignore[attr-defined]
    policy = model.policy
    policy = cast(ActorCriticPolicy, policy)  # checked by _check
    modules: list[th.nn.Module] = [policy.mlp_extractor.policy_net, policy.action_net]
    modules.append(policy.features_extractor if policy.share_features_extractor else policy.pi_features_extractor)
    params = [p for module in modules for p in module.parameters()]
    if isinstance(getattr(policy, "log_std", None), th.nn.Parameter):
        params.append(policy.log_std)
    return params


def critic_parameters(model: BaseAlgorithm) -> list[th.nn.Parameter]:
    """Parameters of the value function (Q critics, or the value head of on-policy models).

    :param model: a DDPG, TD3, SAC, PPO or A2C model
    :return: the critic's parameters
    """
    _check(model)
    if is_off_policy(model):
        return list(model.critic.parameters())  # type: ignore[attr-defined]
    policy = model.policy
    policy = cast(ActorCriticPolicy, policy)  # checked by _check
    modules: list[th.nn.Module] = [policy.mlp_extractor.value_net, policy.value_net]
    if not policy.share_features_extractor:
        modules.append(policy.vf_features_extractor)
    return [p for module in modules for p in module.parameters()]


def actor_optimizer(model: BaseAlgorithm) -> th.optim.Optimizer:
    """The optimiser that steps the actor (for on-policy models: the single policy optimiser)."""
    _check(model)
    if is_off_policy(model):
        return model.actor.optimizer  # type: ignore[attr-defined]
    return model.policy.optimizer


def drop_gradients_before_step(
    optimizer: th.optim.Optimizer, parameters: Iterable[th.Tensor], active: Callable[[], bool]
) -> RemovableHandle:
    """Register a step pre-hook that sets ``grad = None`` on ``parameters`` while ``active()``.

    Adam (and every torch optimiser) skips parameters without a gradient, so they stay bitwise
    unchanged and their optimiser state is not touched, whatever the learning rate is.
    """
    frozen = list(parameters)

    def hook(opt: th.optim.Optimizer, args: Any, kwargs: Any) -> None:
        if active():
            for parameter in frozen:
                parameter.grad = None

    return optimizer.register_step_pre_hook(hook)
