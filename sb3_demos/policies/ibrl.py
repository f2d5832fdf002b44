"""IBRL's policy (Hu et al., 2024, "Imitation Bootstrapped Reinforcement Learning"): an IL policy beside TD3's actor.

A frozen policy cloned from the demonstrations (the *IL policy*) proposes an action beside the
RL actor. Acting and the TD target both take, per state, the proposal the critic values more
(the minimum over the critics, as TD3's target does):

* acting: ``a = argmax_{a in {pi(s), mu_IL(s)}} min_i Q_i(s, a)`` with the online critics (the
  target ones with ``act_with_target_critics=True``, as the reference does; also when evaluating, as
  IBRL does); SB3 then adds its exploration noise to the chosen action, unless
  :class:`~sb3_demos.methods.ibrl.IBRLCallback` acts as the reference does (``il_noise=False``);
* target: ``a' = argmax_{a in {pi'(s'), mu_IL(s')}} min_i Q'_i(s', a)`` with the target actor and
  critics; SB3 then adds its target-policy smoothing noise to the chosen action (with
  ``target_proposal_noise`` and TD3's ``target_policy_noise: 0`` the noise goes on ``pi'(s')``
  before the selection instead, as in the reference).

The RL actor trains as usual (``-Q(s, pi(s))``), so IBRL's policy is TD3's ``train`` unchanged: the
selection lives in the policy (``_predict``) and in the target actor's ``forward``
(:class:`IBRLTargetActor`, an ``Actor`` whose parameters, state-dict keys and Polyak update are
the plain target actor's). Differences from the reference implementation, each with the option
that removes it: acting selects with the online critics (``act_with_target_critics=True``: the
target ones, the reference's), the smoothing noise is added after the selection, to the IL action
too when it wins (``target_proposal_noise``), so is the exploration noise
(``IBRLCallback(il_noise=False)``: on the RL proposal before the selection, a winning IL action
executed as it is). The defaults keep SB3's places (every Reacher result was measured with them).
The actors are SB3's unless ``actor_dropout`` adds the reference's state-based dropout. The
selection is hard (no soft/Boltzmann variant); acting can demand a margin from the RL proposal
(``act_margin``, not in IBRL: the critics barely tell the proposals apart where a step of delay
costs ``1 - gamma``, docs/benchmarks.md). The IL policy is made by
:class:`~sb3_demos.methods.ibrl.IBRLCallback`.

Observation normalisation: the IL policy always sees observations normalised exactly as it was
trained on them. With ``VecNormalize(norm_obs=True)`` the RL networks get observations normalised
with the *running* statistics, which keep moving; the policy keeps two sets of statistics in its
state dict (so a saved model carries them): the IL policy's own, frozen when it is made (the
training env's right after the cloning, or the ``vecnormalize.pkl`` of an ``il_policy`` model;
none if that model had none), and the current ones, which the callback copies from the
training env after every step. The IL policy's input is the observation mapped back to raw
units with the current statistics and normalised with its own (unchanged when both are the
same). Exact except where ``VecNormalize`` clipped an observation at ``clip_obs`` (raw units
beyond that are unknown).

In a YAML: ``policy: "sb3_demos.IBRLTD3Policy"`` and the callback (see ``hyperparams/td3_ibrl.yml``).
"""

from __future__ import annotations

import math
import weakref
from typing import Any, cast

import numpy as np
import torch as th
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.type_aliases import PyTorchObs
from stable_baselines3.common.vec_env import VecNormalize
from stable_baselines3.td3.policies import Actor, TD3Policy

from sb3_demos.arguments import check_number
from sb3_demos.policies.critics import OptionalRLPDCriticsMixin


def choose(
    critic: Any, observations: th.Tensor, rl_actions: th.Tensor, il_actions: th.Tensor, margin: float = 0.0
) -> tuple[th.Tensor, th.Tensor]:
    """Per state, the action of the two with the higher ``min_i Q_i(s, a)``; ties go to the RL actor.

    :param critic: a ``ContinuousCritic`` (returns one Q-value tensor per critic)
    :param observations: a batch of (preprocessed) observations, a tensor
    :param rl_actions: the RL actor's actions, in [-1, 1]
    :param il_actions: the IL policy's actions, in [-1, 1]
    :param margin: the RL action wins only where its value is at least this much above the IL action's
        (the IL action wins where ``Q_IL + margin > Q_RL``); 0: the plain comparison
    :return: the chosen actions, and a bool tensor (one per state) that is ``True`` where the IL action won
    """
    n_states = rl_actions.shape[0]
    with th.no_grad():  # one call: a target ensemble's random subset (n_target_critics) is the same for both proposals
        both = th.cat(critic(th.cat([observations, observations]), th.cat([rl_actions, il_actions])), dim=1)
        q_min = both.min(dim=1).values
    il_wins = q_min[n_states:] + margin > q_min[:n_states]
    return th.where(il_wins[:, None], il_actions, rl_actions), il_wins


def add_dropout(actor: Actor, p: float) -> None:
    """Put ``Dropout(p)`` after every hidden activation of ``actor.mu`` (in place; nothing with ``p == 0``).

    Each hidden activation becomes ``Sequential(activation, Dropout(p))``, a module without
    parameters at the same index, so the actor's state-dict keys (``mu.0.weight``, ``mu.2.weight``,
    ...) stay those of SB3's ``Actor``.

    :param actor: a TD3/DDPG actor
    :param p: the dropout probability, in [0, 1)
    """
    if p == 0:
        return
    layers = actor.mu
    for index in range(len(layers) - 1):
        if not isinstance(layers[index], th.nn.Linear) and isinstance(layers[index + 1], th.nn.Linear):
            layers[index] = th.nn.Sequential(layers[index], th.nn.Dropout(p))


class IBRLTargetActor(Actor):
    """TD3's target actor with IBRL's selection in ``forward`` (see the module docstring).

    Its parameters and state-dict keys are an ``Actor``'s, so SB3's Polyak update and
    ``load_state_dict(actor.state_dict())`` work unchanged; the policy is held by a weak reference,
    outside the module tree.
    """

    def attach(self, policy: IBRLTD3Policy) -> None:
        """Select against ``policy``'s IL policy and target critics from now on.

        :param policy: the owning policy
        """
        object.__setattr__(self, "_policy", weakref.ref(policy))

    def forward(self, obs: th.Tensor) -> th.Tensor:
        actions = super().forward(obs)
        reference = getattr(self, "_policy", None)
        policy = reference() if reference is not None else None
        if policy is None or not bool(policy.il_ready):
            return actions
        if policy.target_proposal_noise > 0:  # the reference's smoothing: on the RL proposal only
            noise = (th.randn_like(actions) * policy.target_proposal_noise).clamp(
                -policy.target_proposal_noise_clip, policy.target_proposal_noise_clip
            )
            actions = (actions + noise).clamp(-1, 1)
        chosen, il_wins = choose(policy.critic_target, obs, actions, policy.il_actions(obs))
        policy.count("target", il_wins)
        return chosen


class IBRLTD3Policy(OptionalRLPDCriticsMixin, TD3Policy):
    """TD3/DDPG policy with IBRL's IL policy beside the actor (see the module docstring).

    Until the IL policy is set (``il_ready``, by :class:`IBRLCallback` or :meth:`set_il_actor`) it
    is exactly ``TD3Policy`` (with the default critics). The critics can be RLPD's
    (:class:`~sb3_demos.policies.critics.OptionalRLPDCriticsMixin`), as in IBRL's own networks:
    LayerNorm in its Meta-World critics, an ensemble with a random pair in the target in its
    state-based ones; the target's selection compares both proposals on the same random subset.

    :param critic_layer_norm: LayerNorm after every hidden layer of the Q-networks
    :param n_target_critics: size of the random subset of target critics the TD target (and the
        target's selection) takes the minimum over; ``None``: all of them, TD3's rule
    :param act_with_target_critics: acting (and evaluating) selects with the target critics, as
        the reference does; ``False``: with the online critics, which the RL actor is trained to
        maximise
    :param act_margin: acting (and evaluating) takes the RL actor's proposal only where the critics
        value it at least this much above the IL policy's (``Q_IL + act_margin > Q_RL``: the IL
        action); 0: the plain comparison, IBRL's. The TD target's selection is always the plain one.
        In units of the value: with a 0/1 reward, ``1 - gamma`` is what one step of delay costs
    :param target_proposal_noise: std of the Gaussian smoothing noise added to the target actor's
        proposal *before* the TD target's selection (the reference's rule: a winning IL action is
        bootstrapped as it is); 0: none. Use it with TD3's ``target_policy_noise: 0``, or the
        chosen action gets TD3's noise as well
    :param target_proposal_noise_clip: that noise is clipped to ``[-clip, clip]``
    :param actor_dropout: dropout probability after every hidden layer of the actors (the RL actor,
        the cloned IL policy while it is cloned, and their targets, which always run in eval mode),
        as in the reference's state-based actor (0.5); 0: none, SB3's actor. Parameter names stay
        an ``Actor``'s, so an ``il_policy`` model without dropout still loads
    :param args: ``TD3Policy``'s arguments (``net_arch``, ``n_critics``, ...)
    :param kwargs: ``TD3Policy``'s keyword arguments
    """

    actor_target: IBRLTargetActor
    il_ready: th.Tensor
    obs_stats: th.Tensor
    il_obs_stats: th.Tensor
    obs_norm: th.Tensor
    il_obs_norm: th.Tensor

    #: normalisation buffers (``[mean, var]``, ``[epsilon, clip_obs]``) absent from models saved by sb3-demos 0.1.0
    NORMALISATION_KEYS = ("obs_stats", "il_obs_stats", "obs_norm", "il_obs_norm")

    def __init__(
        self,
        *args: Any,
        act_with_target_critics: bool = False,
        act_margin: float = 0.0,
        target_proposal_noise: float = 0.0,
        target_proposal_noise_clip: float = 0.5,
        actor_dropout: float = 0.0,
        **kwargs: Any,
    ) -> None:
        if not isinstance(act_with_target_critics, bool):
            raise TypeError(f"act_with_target_critics must be a bool, got {act_with_target_critics!r}")
        self.act_with_target_critics = act_with_target_critics
        self.act_margin = check_number("act_margin", act_margin)
        self.target_proposal_noise = check_number("target_proposal_noise", target_proposal_noise)
        self.target_proposal_noise_clip = check_number("target_proposal_noise_clip", target_proposal_noise_clip)
        self.actor_dropout = check_number("actor_dropout", actor_dropout)
        if self.actor_dropout >= 1:
            raise ValueError(f"`actor_dropout` must be < 1 (a probability), got {actor_dropout!r}")
        super().__init__(*args, **kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            act_with_target_critics=self.act_with_target_critics,
            act_margin=self.act_margin,
            target_proposal_noise=self.target_proposal_noise,
            target_proposal_noise_clip=self.target_proposal_noise_clip,
            actor_dropout=self.actor_dropout,
        )
        return data

    def make_actor(self, features_extractor: BaseFeaturesExtractor | None = None) -> Actor:
        actor = super().make_actor(features_extractor)
        add_dropout(actor, self.actor_dropout)
        return actor

    @property
    def acting_critic(self) -> Any:
        """The critics acting selects with: the target ones with ``act_with_target_critics``, else the online ones."""
        return self.critic_target if self.act_with_target_critics else self.critic

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        shared = self.actor_target.features_extractor  # the critic target's too if share_features_extractor
        target = IBRLTargetActor(**self._update_features_extractor(self.actor_kwargs, shared)).to(self.device)
        add_dropout(target, self.actor_dropout)
        target.load_state_dict(self.actor_target.state_dict())
        target.set_training_mode(False)
        target.attach(self)
        self.actor_target = target
        self.il_actor = self.make_actor(features_extractor=None)
        self.il_actor.requires_grad_(False)
        self.il_actor.set_training_mode(False)
        self.register_buffer("il_ready", th.zeros((), dtype=th.bool))
        for name, value in self._identity_normalisation().items():
            self.register_buffer(name, value.to(self.device))
        self.ibrl_counts: dict[str, list[int]] = {"act": [0, 0], "target": [0, 0]}

    def _identity_normalisation(self) -> dict[str, th.Tensor]:
        """No normalisation: mean 0, var 1, epsilon 0 and clip inf (``[epsilon, clip] = [0, inf]``, ``obs_norm[1] = inf``)."""
        shape = self.observation_space.shape or ()
        stats = th.stack([th.zeros(shape), th.ones(shape)])
        identity = th.tensor([0.0, math.inf])
        return {"obs_stats": stats, "il_obs_stats": stats.clone(), "obs_norm": identity, "il_obs_norm": identity.clone()}

    def load_state_dict(self, state_dict: Any, strict: bool = True, assign: bool = False) -> Any:
        missing = {key: value for key, value in self._identity_normalisation().items() if key not in state_dict}
        return super().load_state_dict({**state_dict, **missing}, strict=strict, assign=assign)

    def set_observation_statistics(self, vec_normalize: VecNormalize | None, il: bool = False) -> None:
        """Copy a ``VecNormalize``'s observation statistics into the current (or, ``il=True``, the IL policy's) set.

        :param vec_normalize: the statistics' env; ``None`` or ``norm_obs=False``: no normalisation
        :param il: set the IL policy's frozen statistics instead of the current ones
        """
        prefix = "il_obs" if il else "obs"
        stats, norm = getattr(self, f"{prefix}_stats"), getattr(self, f"{prefix}_norm")
        if vec_normalize is None or not vec_normalize.norm_obs:
            identity = self._identity_normalisation()
            stats.copy_(identity["obs_stats"])
            norm.copy_(identity["obs_norm"])
            return
        rms = vec_normalize.obs_rms
        if isinstance(rms, dict):
            raise TypeError("IBRLTD3Policy supports Box observations; VecNormalize holds Dict statistics")
        stats.copy_(th.as_tensor(np.stack([rms.mean, rms.var]), dtype=stats.dtype))
        norm.copy_(th.tensor([vec_normalize.epsilon, vec_normalize.clip_obs], dtype=norm.dtype))

    def il_observations(self, obs: th.Tensor) -> th.Tensor:
        """Observations as the policy gets them, normalised as the IL policy was trained (see the module docstring).

        :param obs: a batch, normalised with the current statistics (if any)
        :return: the batch, normalised with the IL policy's statistics (if any)
        """
        if th.equal(self.obs_stats, self.il_obs_stats) and th.equal(self.obs_norm, self.il_obs_norm):
            return obs
        raw = obs
        if math.isfinite(float(self.obs_norm[1])):
            raw = obs * th.sqrt(self.obs_stats[1] + self.obs_norm[0]) + self.obs_stats[0]
        if not math.isfinite(float(self.il_obs_norm[1])):
            return raw
        clip = float(self.il_obs_norm[1])
        return th.clamp((raw - self.il_obs_stats[0]) / th.sqrt(self.il_obs_stats[1] + self.il_obs_norm[0]), -clip, clip)

    def il_actions(self, obs: th.Tensor) -> th.Tensor:
        """The IL policy's actions for a batch the policy was given.

        :param obs: observations as the RL actor sees them
        :return: actions in [-1, 1]
        """
        return self.il_actor(self.il_observations(obs))

    def set_il_actor(self, state_dict: dict[str, th.Tensor]) -> None:
        """Install the IL policy's weights (an ``Actor`` state dict of this policy's architecture) and switch IBRL on.

        :param state_dict: the weights
        """
        try:
            self.il_actor.load_state_dict(state_dict)
        except RuntimeError as error:
            raise ValueError(f"the IL policy's weights do not fit this policy's actor: {error}") from error
        self.il_ready.fill_(True)

    def count(self, kind: str, il_wins: th.Tensor) -> None:
        """Add a batch of selections to the ``act`` or ``target`` tally (read and reset by :class:`IBRLCallback`).

        :param kind: ``"act"`` or ``"target"``
        :param il_wins: one bool per state
        """
        tally = self.ibrl_counts[kind]
        tally[0] += int(il_wins.sum())
        tally[1] += il_wins.numel()

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        actions = self.actor(observation)
        if not bool(self.il_ready):
            return actions
        obs = cast(th.Tensor, observation)  # Box observations (see set_observation_statistics)
        return self.select(obs, actions, self.il_actions(obs))

    def select(self, obs: th.Tensor, rl_actions: th.Tensor, il_actions: th.Tensor) -> th.Tensor:
        """Acting's choice between the two proposals (``acting_critic``, ``act_margin``), counted in the ``act`` tally.

        :param obs: observations as the RL actor sees them
        :param rl_actions: the RL actor's proposals (with exploration noise, if any), in [-1, 1]
        :param il_actions: the IL policy's, in [-1, 1]
        :return: the chosen actions
        """
        chosen, il_wins = choose(self.acting_critic, obs, rl_actions, il_actions, self.act_margin)
        self.count("act", il_wins)
        return chosen

    def set_training_mode(self, mode: bool) -> None:
        super().set_training_mode(mode)
        self.il_actor.set_training_mode(False)  # frozen: always in eval mode
