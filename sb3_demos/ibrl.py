"""IBRL (Hu et al., 2024, "Imitation Bootstrapped Reinforcement Learning") as a TD3/DDPG policy and a callback.

A frozen policy cloned from the demonstrations (the *IL policy*) proposes an action beside the
RL actor. Acting and the TD target both take, per state, the proposal the critic values more
(the minimum over the critics, as TD3's target does):

* acting: ``a = argmax_{a in {pi(s), mu_IL(s)}} min_i Q_i(s, a)`` with the online critics (also when
  evaluating, as IBRL does); SB3 then adds its exploration noise to the chosen action;
* target: ``a' = argmax_{a in {pi'(s'), mu_IL(s')}} min_i Q'_i(s', a)`` with the target actor and
  critics; SB3 then adds its target-policy smoothing noise to the chosen action.

The RL actor trains as usual (``-Q(s, pi(s))``), so IBRL's policy is TD3's ``train`` unchanged: the
selection lives in the policy (``_predict``) and in the target actor's ``forward``
(:class:`IBRLTargetActor`, an ``Actor`` whose parameters, state-dict keys and Polyak update are
the plain target actor's). Differences from the reference implementation: the exploration and
smoothing noise are added after the selection (to the IL action too, when it wins), and the
selection is hard (no soft/Boltzmann variant).

:class:`IBRLCallback` makes the IL policy at training start: by behaviour cloning on the
demonstrations (:func:`~sb3_demos.bc.behaviour_clone` fits the actor; its weights are copied to
the IL policy and the RL actor is put back to its initial weights), or from the actor of a
saved model with the same architecture. The IL policy is part of the policy's state dict, so a
saved model acts with it without the demo file, and a continued run (``rl_zoo3.train -i``) does
not clone again. Logs ``train/ibrl_act_il`` and ``train/ibrl_target_il``: the fractions of
acting decisions (evaluation episodes included) and target decisions the IL policy won since the
last log.

In a YAML: ``policy: "sb3_demos.ibrl.IBRLTD3Policy"`` and the callback (see ``hyperparams/td3_ibrl.yml``).
"""

from __future__ import annotations

import copy
import weakref
from pathlib import Path
from typing import Any, cast

import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.type_aliases import PyTorchObs
from stable_baselines3.td3.policies import Actor, TD3Policy

from sb3_demos.demos import DemoDataset


def choose(critic: Any, observations: PyTorchObs, rl_actions: th.Tensor, il_actions: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
    """Per state, the action of the two with the higher ``min_i Q_i(s, a)``; ties go to the RL actor.

    :param critic: a ``ContinuousCritic`` (returns one Q-value tensor per critic)
    :param observations: a batch of (preprocessed) observations
    :param rl_actions: the RL actor's actions, in [-1, 1]
    :param il_actions: the IL policy's actions, in [-1, 1]
    :return: the chosen actions, and a bool tensor (one per state) that is ``True`` where the IL action won
    """
    with th.no_grad():
        q_rl = th.cat(critic(observations, rl_actions), dim=1).min(dim=1).values
        q_il = th.cat(critic(observations, il_actions), dim=1).min(dim=1).values
    il_wins = q_il > q_rl
    return th.where(il_wins[:, None], il_actions, rl_actions), il_wins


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
        chosen, il_wins = choose(policy.critic_target, obs, actions, policy.il_actor(obs))
        policy.count("target", il_wins)
        return chosen


class IBRLTD3Policy(TD3Policy):
    """TD3/DDPG policy with IBRL's IL policy beside the actor (see the module docstring).

    Takes TD3Policy's arguments (``net_arch``, ``n_critics``, ...). Until the IL policy is set
    (``il_ready``, by :class:`IBRLCallback` or :meth:`set_il_actor`) it is exactly ``TD3Policy``.
    """

    actor_target: IBRLTargetActor
    il_ready: th.Tensor

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        shared = self.actor_target.features_extractor  # the critic target's too if share_features_extractor
        target = IBRLTargetActor(**self._update_features_extractor(self.actor_kwargs, shared)).to(self.device)
        target.load_state_dict(self.actor_target.state_dict())
        target.set_training_mode(False)
        target.attach(self)
        self.actor_target = target
        self.il_actor = self.make_actor(features_extractor=None)
        self.il_actor.requires_grad_(False)
        self.il_actor.set_training_mode(False)
        self.register_buffer("il_ready", th.zeros((), dtype=th.bool))
        self.ibrl_counts: dict[str, list[int]] = {"act": [0, 0], "target": [0, 0]}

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
        chosen, il_wins = choose(self.critic, observation, actions, self.il_actor(observation))
        self.count("act", il_wins)
        return chosen

    def set_training_mode(self, mode: bool) -> None:
        super().set_training_mode(mode)
        self.il_actor.set_training_mode(False)  # frozen: always in eval mode


class IBRLCallback(BaseCallback):
    """Make the IL policy of an :class:`IBRLTD3Policy` at training start, and log how often it wins.

    Nothing is cloned when the policy already has its IL policy (a loaded model, ``-i``).

    :param demos: demonstrations to clone it from (a ``.npz`` path, ``minari:<dataset_id>``, a recipe dict or a dataset)
    :param il_policy: instead, a saved SB3 model (``.zip``) whose actor has this policy's architecture
    :param verbose: verbosity level
    :param bc_kwargs: any other argument of :func:`~sb3_demos.bc.behaviour_clone`
    """

    def __init__(
        self,
        demos: str | Path | dict[str, Any] | DemoDataset | None = None,
        il_policy: str | Path | None = None,
        verbose: int = 1,
        **bc_kwargs: Any,
    ) -> None:
        super().__init__(verbose)
        if (demos is None) == (il_policy is None):
            raise ValueError("IBRLCallback needs exactly one of `demos` and `il_policy`")
        if il_policy is not None and bc_kwargs:
            raise ValueError(f"behaviour-cloning arguments {sorted(bc_kwargs)} given with `il_policy`, which is not cloned")
        self.demos = demos
        self.il_policy = il_policy
        self.bc_kwargs = bc_kwargs

    def _policy(self) -> IBRLTD3Policy:
        policy = self.model.policy
        if not isinstance(policy, IBRLTD3Policy):
            raise TypeError(f"IBRLCallback needs policy: sb3_demos.ibrl.IBRLTD3Policy, got {type(policy).__name__}")
        return policy

    def _on_training_start(self) -> None:
        policy = self._policy()
        if bool(policy.il_ready):
            return
        if self.il_policy is not None:
            from sb3_demos.experts import ModelExpert

            il_actor = getattr(ModelExpert.load(self.il_policy).model, "actor", None)
            if not isinstance(il_actor, Actor):
                raise TypeError(f"{self.il_policy} is not a TD3/DDPG model (its policy has no deterministic Actor)")
            policy.set_il_actor(il_actor.state_dict())
            if self.verbose:
                print(f"IBRL: IL policy from the actor of {self.il_policy}")
            return
        from sb3_demos.bc import behaviour_clone

        demos = cast(Any, self.demos)  # not None: one of the two, checked in __init__
        initial = copy.deepcopy(policy.actor.state_dict())
        behaviour_clone(self.model, demos, **{"verbose": self.verbose, **self.bc_kwargs})
        policy.set_il_actor(policy.actor.state_dict())
        policy.actor.load_state_dict(initial)  # the RL actor starts from scratch, as in IBRL
        policy.actor_target.load_state_dict(initial)
        if self.verbose:
            print("IBRL: IL policy cloned from the demonstrations; the RL actor starts from its initial weights")

    def _on_rollout_end(self) -> None:
        policy = self._policy()
        for kind, tally in policy.ibrl_counts.items():
            if tally[1]:
                self.logger.record(f"train/ibrl_{kind}_il", tally[0] / tally[1])
            tally[0] = tally[1] = 0

    def _on_step(self) -> bool:
        return True
