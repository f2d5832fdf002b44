"""Handles on the actor and the critic of SB3 models, for BC, pre-heating and learning rates.

Supported: ``TD3`` and ``DDPG`` (a TD3 subclass), ``SAC`` and on-policy actor-critic models
(``PPO``, ``A2C``). For on-policy models the "actor" is the policy head (policy MLP,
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


def _check(model: BaseAlgorithm) -> None:
    if isinstance(model, (TD3, SAC)):
        return
    if isinstance(model, OnPolicyAlgorithm) and isinstance(model.policy, ActorCriticPolicy):
        return
    raise TypeError(f"supported models: DDPG, TD3, SAC and on-policy actor-critic (PPO, A2C); got {type(model).__name__}")


def actor_parameters(model: BaseAlgorithm) -> list[th.nn.Parameter]:
    """Parameters that define the model's policy.

    :param model: a DDPG, TD3, SAC, PPO or A2C model
    :return: the actor's parameters (on-policy: policy head, ``log_std`` and the features extractor it uses)
    """
    _check(model)
    if isinstance(model, (TD3, SAC)):
        return list(model.actor.parameters())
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
    if isinstance(model, (TD3, SAC)):
        return list(model.critic.parameters())
    policy = model.policy
    policy = cast(ActorCriticPolicy, policy)  # checked by _check
    modules: list[th.nn.Module] = [policy.mlp_extractor.value_net, policy.value_net]
    if not policy.share_features_extractor:
        modules.append(policy.vf_features_extractor)
    return [p for module in modules for p in module.parameters()]


def actor_optimizer(model: BaseAlgorithm) -> th.optim.Optimizer:
    """The optimiser that steps the actor (for on-policy models: the single policy optimiser)."""
    _check(model)
    if isinstance(model, (TD3, SAC)):
        return model.actor.optimizer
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
