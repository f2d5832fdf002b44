"""RLPD-style critics (Ball et al., 2023, "Efficient Online RL with Offline Data") as a TD3/DDPG policy option.

RLPD's critic changes, without touching TD3's ``train``:

* **LayerNorm** after every hidden layer of every Q-network (``critic_layer_norm``), which keeps
  the critic from extrapolating wildly on actions far from the data (RLPD's main fix when
  offline data sit in the buffer);
* a **critic ensemble** (``n_critics``, TD3's own option; RLPD uses 10), all trained on the same
  targets;
* the target is the minimum over a **random subset** of the target critics
  (``n_target_critics``; RLPD's 2 of 10), drawn anew for every target computation: the target
  critic returns only that subset, so TD3's ``min`` over "all" target critics is RLPD's min over
  the subset. The online critics always return every member (each is trained), and the actor's
  loss stays TD3's ``-Q_1(s, pi(s))``.

For SAC (:class:`RLPDSACPolicy`) the same critics, and the actor's loss takes the **mean** over the
ensemble, as RLPD's does, instead of SAC's minimum over every member (``actor_q_mean``): SAC's
``train`` calls the online critic with the actor's actions, which carry gradients, only for the
actor's loss, so the critic returns the ensemble mean as its one value for such a call (SAC's
``min`` over one value is that value); calls without action gradients (the critic's loss, the
target) get every member as before.

The rest of RLPD is configuration: symmetric sampling is the demo buffer with ``demo_ratio: 0.5``
and the update-to-data ratio is ``gradient_steps`` (see ``hyperparams/td3_rlpd.yml``).
In a YAML: ``policy: "sb3_demos.RLPDTD3Policy"`` (or ``RLPDSACPolicy`` with ``--algo sac``) with
``policy_kwargs: "dict(n_critics=10, critic_layer_norm=True, n_target_critics=2)"``.
"""

from __future__ import annotations

from typing import Any

import torch as th
from stable_baselines3.common.policies import ContinuousCritic
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.sac.policies import SACPolicy
from stable_baselines3.td3.policies import TD3Policy
from torch import nn


def mlp_with_layer_norm(input_dim: int, net_arch: list[int], activation_fn: type[nn.Module]) -> nn.Sequential:
    """``Linear -> LayerNorm -> activation`` per hidden layer, then a ``Linear`` to one Q-value.

    :param input_dim: features plus action dimensions
    :param net_arch: hidden layer sizes
    :param activation_fn: activation class
    :return: the Q-network
    """
    layers: list[nn.Module] = []
    size = input_dim
    for width in net_arch:
        layers += [nn.Linear(size, width), nn.LayerNorm(width), activation_fn()]
        size = width
    layers.append(nn.Linear(size, 1))
    return nn.Sequential(*layers)


class EnsembleCritic(ContinuousCritic):
    """``ContinuousCritic`` with optional LayerNorm and, for a target critic, a random subset in ``forward``.

    ``target_subset`` (set by the RLPD policies on their target critic; ``None`` otherwise) makes
    ``forward`` return that many randomly chosen members instead of all; ``actor_mean`` (set by
    :class:`RLPDSACPolicy` on its online critic) makes it return the members' mean alone when the
    actions carry gradients (SAC's actor loss).

    :param args: ``ContinuousCritic``'s arguments
    :param layer_norm: LayerNorm after every hidden layer
    :param kwargs: ``ContinuousCritic``'s keyword arguments (``net_arch``, ``features_dim``, ... by name)
    """

    def __init__(self, *args: Any, layer_norm: bool = False, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.target_subset: int | None = None
        self.actor_mean = False
        if layer_norm:
            input_dim = int(kwargs["features_dim"]) + get_action_dim(self.action_space)
            net_arch, activation_fn = kwargs["net_arch"], kwargs.get("activation_fn", nn.ReLU)
            self.q_networks = []
            for index in range(self.n_critics):
                q_net = mlp_with_layer_norm(input_dim, net_arch, activation_fn)
                self.add_module(f"qf{index}", q_net)  # replaces ContinuousCritic's plain MLP of that name
                self.q_networks.append(q_net)

    def forward(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, ...]:
        with th.set_grad_enabled(not self.share_features_extractor):
            features = self.extract_features(obs, self.features_extractor)
        qvalue_input = th.cat([features, actions], dim=1)
        networks = self.q_networks
        if self.target_subset is not None and self.target_subset < len(networks):
            chosen = th.randperm(len(networks))[: self.target_subset].tolist()
            networks = [networks[index] for index in chosen]
        values = tuple(q_net(qvalue_input) for q_net in networks)
        if self.actor_mean and actions.requires_grad and th.is_grad_enabled():
            return (th.cat(values, dim=1).mean(dim=1, keepdim=True),)
        return values


def check_rlpd_options(critic_layer_norm: Any, n_critics: Any, n_target_critics: Any) -> None:
    """Raise a clear error for invalid RLPD critic options.

    :param critic_layer_norm: must be a bool
    :param n_critics: the ensemble size, an integer >= 2
    :param n_target_critics: ``None`` or an integer in ``[1, n_critics]``
    """
    if not isinstance(critic_layer_norm, bool):
        raise TypeError(f"`critic_layer_norm` must be a bool, got {critic_layer_norm!r}")
    if isinstance(n_critics, bool) or not isinstance(n_critics, int) or n_critics < 2:
        raise ValueError(f"`n_critics` (the ensemble size) must be an integer >= 2, got {n_critics!r}")
    if n_target_critics is not None and (
        isinstance(n_target_critics, bool) or not isinstance(n_target_critics, int) or not 1 <= n_target_critics <= n_critics
    ):
        raise ValueError(
            f"`n_target_critics` must be an integer in [1, n_critics={n_critics}] or None, got {n_target_critics!r}"
        )


class RLPDCriticsMixin:
    """RLPD's critic options on a TD3/SAC policy: the critics, the target subset and what a saved model keeps.

    Shared by :class:`RLPDTD3Policy`, :class:`RLPDSACPolicy` (always an :class:`EnsembleCritic`) and,
    through :class:`OptionalRLPDCriticsMixin`, by policies whose critics stay SB3's unless an option is set.

    :param critic_layer_norm: LayerNorm after every hidden layer of the Q-networks
    :param n_target_critics: size of the random subset of target critics the TD target takes the
        minimum over, in ``[1, n_critics]``; ``None``: all of them, TD3's and SAC's rule
    :param args: the policy's arguments
    :param kwargs: the policy's keyword arguments
    """

    #: ``False``: SB3's own critics when neither option is used (the options are checked only when set)
    always_ensemble = True
    critic_kwargs: dict[str, Any]
    device: th.device

    def __init__(self, *args: Any, critic_layer_norm: bool, n_target_critics: int | None, **kwargs: Any) -> None:
        if self.always_ensemble or critic_layer_norm is not False or n_target_critics is not None:
            check_rlpd_options(critic_layer_norm, kwargs.get("n_critics", 2), n_target_critics)
        self.critic_layer_norm = critic_layer_norm
        self.n_target_critics = n_target_critics
        super().__init__(*args, **kwargs)

    def make_critic(self, features_extractor: Any = None) -> ContinuousCritic:
        if not self.always_ensemble and not self.critic_layer_norm and self.n_target_critics is None:
            return super().make_critic(features_extractor)  # type: ignore[misc]
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)  # type: ignore[attr-defined]
        return EnsembleCritic(**critic_kwargs, layer_norm=self.critic_layer_norm).to(self.device)

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)  # type: ignore[misc]
        target = getattr(self, "critic_target", None)
        if isinstance(target, EnsembleCritic):
            target.target_subset = self.n_target_critics

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data: dict[str, Any] = super()._get_constructor_parameters()  # type: ignore[misc]
        data.update(critic_layer_norm=self.critic_layer_norm, n_target_critics=self.n_target_critics)
        return data


class OptionalRLPDCriticsMixin(RLPDCriticsMixin):
    """RLPD's critic options on a TD3 policy whose defaults stay TD3's (:class:`~sb3_demos.IBRLTD3Policy`, ...).

    With ``critic_layer_norm=False`` and ``n_target_critics=None`` (the defaults) the critics are
    TD3's own ``ContinuousCritic``; otherwise :class:`EnsembleCritic`, as in :class:`RLPDTD3Policy`.

    :param critic_layer_norm: LayerNorm after every hidden layer of the Q-networks
    :param n_target_critics: size of the random subset of target critics the TD target takes the
        minimum over, in ``[1, n_critics]``; ``None``: all of them, TD3's rule
    :param args: the policy's arguments
    :param kwargs: the policy's keyword arguments
    """

    always_ensemble = False

    def __init__(
        self, *args: Any, critic_layer_norm: bool = False, n_target_critics: int | None = None, **kwargs: Any
    ) -> None:
        super().__init__(*args, critic_layer_norm=critic_layer_norm, n_target_critics=n_target_critics, **kwargs)


class RLPDTD3Policy(RLPDCriticsMixin, TD3Policy):
    """TD3/DDPG policy with RLPD's critics (see the module docstring).

    :param critic_layer_norm: LayerNorm after every hidden layer of the Q-networks
    :param n_target_critics: size of the random subset of target critics the TD target takes the
        minimum over, in ``[1, n_critics]`` (``None``: all of them, TD3's rule)
    :param args: ``TD3Policy``'s arguments (``n_critics`` is the ensemble size)
    :param kwargs: ``TD3Policy``'s keyword arguments
    """

    def __init__(self, *args: Any, critic_layer_norm: bool = True, n_target_critics: int | None = 2, **kwargs: Any) -> None:
        super().__init__(*args, critic_layer_norm=critic_layer_norm, n_target_critics=n_target_critics, **kwargs)


class RLPDSACPolicy(RLPDCriticsMixin, SACPolicy):
    """SAC policy with RLPD's critics and, by default, RLPD's ensemble-mean actor loss (see the module docstring).

    :param critic_layer_norm: LayerNorm after every hidden layer of the Q-networks
    :param n_target_critics: size of the random subset of target critics the TD target takes the
        minimum over, in ``[1, n_critics]`` (``None``: all of them, SAC's rule)
    :param actor_q_mean: the actor's loss takes the mean Q over the ensemble (RLPD) instead of the minimum (SAC)
    :param args: ``SACPolicy``'s arguments (``n_critics`` is the ensemble size)
    :param kwargs: ``SACPolicy``'s keyword arguments
    """

    def __init__(
        self,
        *args: Any,
        critic_layer_norm: bool = True,
        n_target_critics: int | None = 2,
        actor_q_mean: bool = True,
        **kwargs: Any,
    ) -> None:
        if not isinstance(actor_q_mean, bool):
            raise TypeError(f"`actor_q_mean` must be a bool, got {actor_q_mean!r}")
        self.actor_q_mean = actor_q_mean
        super().__init__(*args, critic_layer_norm=critic_layer_norm, n_target_critics=n_target_critics, **kwargs)

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        if isinstance(self.critic, EnsembleCritic):
            self.critic.actor_mean = self.actor_q_mean

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(actor_q_mean=self.actor_q_mean)
        return data
