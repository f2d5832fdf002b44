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
the plain target actor's). Differences from the reference implementation: acting selects with
the online critics (the reference's with the target critics), the exploration and smoothing noise
are added after the selection (to the IL action too, when it wins), and the selection is hard (no
soft/Boltzmann variant).

:class:`IBRLCallback` makes the IL policy at training start: by behaviour cloning on the
demonstrations (:func:`~sb3_demos.behaviour_clone` fits the actor; its weights are copied to
the IL policy and the RL actor is put back to its initial weights), or from the actor of a
saved model with the same architecture. The IL policy is part of the policy's state dict, so a
saved model acts with it without the demo file, and a continued run (``rl_zoo3.train -i``) does
not clone again. Before ``learning_starts`` SB3 acts uniformly at random; with ``warmup="il"``
the callback makes the IL policy act instead (deterministic, without exploration noise: IBRL's
warm-up episodes), by giving the model, for the warm-up only, a subclass of its own algorithm
class whose ``_sample_action`` asks the IL policy (nothing saved with the model changes; the
class is put back at ``learning_starts``). Logs ``train/ibrl_act_il`` and
``train/ibrl_target_il``: the fractions of acting decisions (evaluation episodes included) and
target decisions the IL policy won since the last log.

Observation normalisation: the IL policy always sees observations normalised exactly as it was
trained on them. With ``VecNormalize(norm_obs=True)`` the RL networks get observations normalised
with the *running* statistics, which keep moving; the policy keeps two sets of statistics in its
state dict (so a saved model carries them): the IL policy's own, frozen when it is made (the
training env's right after the cloning, or the ``vecnormalize.pkl`` of an ``il_policy`` model;
none if that model had none), and the current ones, which :class:`IBRLCallback` copies from the
training env after every step. The IL policy's input is the observation mapped back to raw
units with the current statistics and normalised with its own (unchanged when both are the
same). Exact except where ``VecNormalize`` clipped an observation at ``clip_obs`` (raw units
beyond that are unknown).

In a YAML: ``policy: "sb3_demos.IBRLTD3Policy"`` and the callback (see ``hyperparams/td3_ibrl.yml``).
"""

from __future__ import annotations

import copy
import functools
import math
import weakref
from pathlib import Path
from typing import Any, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.type_aliases import PyTorchObs
from stable_baselines3.common.vec_env import VecNormalize
from stable_baselines3.td3.policies import Actor, TD3Policy

from sb3_demos.data.demos import DemoDataset
from sb3_demos.policies.critics import OptionalRLPDCriticsMixin


def choose(critic: Any, observations: th.Tensor, rl_actions: th.Tensor, il_actions: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
    """Per state, the action of the two with the higher ``min_i Q_i(s, a)``; ties go to the RL actor.

    :param critic: a ``ContinuousCritic`` (returns one Q-value tensor per critic)
    :param observations: a batch of (preprocessed) observations, a tensor
    :param rl_actions: the RL actor's actions, in [-1, 1]
    :param il_actions: the IL policy's actions, in [-1, 1]
    :return: the chosen actions, and a bool tensor (one per state) that is ``True`` where the IL action won
    """
    n_states = rl_actions.shape[0]
    with th.no_grad():  # one call: a target ensemble's random subset (n_target_critics) is the same for both proposals
        both = th.cat(critic(th.cat([observations, observations]), th.cat([rl_actions, il_actions])), dim=1)
        q_min = both.min(dim=1).values
    il_wins = q_min[n_states:] > q_min[:n_states]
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
        chosen, il_wins = choose(self.critic, obs, actions, self.il_actions(obs))
        self.count("act", il_wins)
        return chosen

    def set_training_mode(self, mode: bool) -> None:
        super().set_training_mode(mode)
        self.il_actor.set_training_mode(False)  # frozen: always in eval mode


@functools.cache
def il_warmup_class(algorithm_class: type[OffPolicyAlgorithm]) -> type[OffPolicyAlgorithm]:
    """``algorithm_class`` acting with the IL policy of its :class:`IBRLTD3Policy` before ``learning_starts``.

    Same name, module and everything else; only the warm-up actions differ (see the module docstring).

    :param algorithm_class: TD3 or DDPG (or a subclass)
    :return: the subclass (one per algorithm class)
    """

    def _sample_action(
        self: OffPolicyAlgorithm, learning_starts: int, action_noise: ActionNoise | None = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        if self.num_timesteps >= learning_starts:
            return algorithm_class._sample_action(self, learning_starts, action_noise, n_envs)
        policy = cast(IBRLTD3Policy, self.policy)
        observations, _ = policy.obs_to_tensor(cast(np.ndarray, self._last_obs))
        with th.no_grad():
            scaled = policy.il_actions(cast(th.Tensor, observations)).cpu().numpy()
        scaled = scaled.reshape((n_envs, *(self.action_space.shape or ())))
        return policy.unscale_action(scaled), scaled

    namespace = {"_sample_action": _sample_action, "__module__": algorithm_class.__module__}
    return type(algorithm_class.__name__, (algorithm_class,), namespace)


class IBRLCallback(BaseCallback):
    """Make the IL policy of an :class:`IBRLTD3Policy` at training start, and log how often it wins.

    Nothing is cloned when the policy already has its IL policy (a loaded model, ``-i``).

    :param demos: demonstrations to clone it from (a ``.npz`` path, ``minari:<dataset_id>``, a recipe dict or a dataset)
    :param il_policy: instead, a saved SB3 model (``.zip``) whose actor has this policy's architecture
    :param warmup: how the model acts before ``learning_starts``: ``"random"`` (SB3's uniform actions)
        or ``"il"`` (the IL policy's actions, deterministic, no exploration noise: IBRL's warm-up)
    :param verbose: verbosity level
    :param bc_kwargs: any other argument of :func:`~sb3_demos.behaviour_clone`
    """

    def __init__(
        self,
        demos: str | Path | dict[str, Any] | DemoDataset | None = None,
        il_policy: str | Path | None = None,
        warmup: str = "random",
        verbose: int = 1,
        **bc_kwargs: Any,
    ) -> None:
        super().__init__(verbose)
        if warmup not in ("random", "il"):
            raise ValueError(f"IBRLCallback warmup must be 'random' or 'il', got {warmup!r}")
        if (demos is None) == (il_policy is None):
            raise ValueError("IBRLCallback needs exactly one of `demos` and `il_policy`")
        if il_policy is not None and bc_kwargs:
            raise ValueError(f"behaviour-cloning arguments {sorted(bc_kwargs)} given with `il_policy`, which is not cloned")
        self.demos = demos
        self.il_policy = il_policy
        self.warmup = warmup
        self.bc_kwargs = bc_kwargs
        self._algorithm_class: type[OffPolicyAlgorithm] | None = None  # set while the IL policy warms up

    def _policy(self) -> IBRLTD3Policy:
        policy = self.model.policy
        if not isinstance(policy, IBRLTD3Policy):
            raise TypeError(f"IBRLCallback needs policy: sb3_demos.IBRLTD3Policy, got {type(policy).__name__}")
        return policy

    def _on_training_start(self) -> None:
        self._make_il_policy()
        model = self.model
        if self.warmup == "il" and isinstance(model, OffPolicyAlgorithm) and model.num_timesteps < model.learning_starts:
            self._algorithm_class = type(model)
            model.__class__ = il_warmup_class(type(model))

    def _end_warmup(self) -> None:
        """Give the model its own class back (its warm-up actions were the IL policy's)."""
        if self._algorithm_class is not None:
            self.model.__class__ = self._algorithm_class
            self._algorithm_class = None

    def _make_il_policy(self) -> None:
        """Clone the IL policy, or load it from ``il_policy``, unless the policy already has one."""
        policy = self._policy()
        if not isinstance(policy.observation_space, spaces.Box):
            raise TypeError(f"IBRLTD3Policy supports Box observations, got {policy.observation_space}")
        if bool(policy.il_ready):
            self._sync_statistics()
            return
        if self.il_policy is not None:
            self._load_il_policy(policy)
            return
        from sb3_demos.methods.bc import behaviour_clone

        demos = cast(Any, self.demos)  # not None: one of the two, checked in __init__
        initial = copy.deepcopy(policy.actor.state_dict())
        behaviour_clone(self.model, demos, **{"verbose": self.verbose, **self.bc_kwargs})
        policy.set_il_actor(policy.actor.state_dict())
        policy.set_observation_statistics(self.model.get_vec_normalize_env(), il=True)  # what it was cloned on, frozen
        self._sync_statistics()
        policy.actor.load_state_dict(initial)  # the RL actor starts from scratch, as in IBRL
        policy.actor_target.load_state_dict(initial)
        if self.verbose:
            print("IBRL: IL policy cloned from the demonstrations; the RL actor starts from its initial weights")

    def _load_il_policy(self, policy: IBRLTD3Policy) -> None:
        """The IL policy from the actor of the ``il_policy`` model, with that model's own normalisation."""
        import gymnasium as gym

        from sb3_demos.data.experts import ModelExpert

        venv: Any = self.training_env.venv if isinstance(self.training_env, VecNormalize) else self.training_env
        env = venv.envs[0] if hasattr(venv, "envs") else gym.make(venv.get_attr("spec", [0])[0].id)
        expert = ModelExpert.load(cast(Any, self.il_policy), env)
        il_actor = getattr(expert.model, "actor", None)
        if not isinstance(il_actor, Actor):
            raise TypeError(f"{self.il_policy} is not a TD3/DDPG model (its policy has no deterministic Actor)")
        policy.set_il_actor(il_actor.state_dict())
        policy.set_observation_statistics(expert.vec_normalize, il=True)
        self._sync_statistics()
        if self.verbose:
            normalised = "with its VecNormalize statistics" if expert.vec_normalize is not None else "on raw observations"
            print(f"IBRL: IL policy from the actor of {self.il_policy} ({normalised})")

    def _sync_statistics(self) -> None:
        self._policy().set_observation_statistics(self.model.get_vec_normalize_env())

    def _sync_moving_statistics(self) -> None:
        """Copy the running statistics when there are any: without observation normalisation they never change."""
        vec_normalize = self.model.get_vec_normalize_env()
        if vec_normalize is not None and vec_normalize.norm_obs:
            self._policy().set_observation_statistics(vec_normalize)

    def _on_rollout_end(self) -> None:
        self._sync_moving_statistics()
        policy = self._policy()
        for kind, tally in policy.ibrl_counts.items():
            if tally[1]:
                self.logger.record(f"train/ibrl_{kind}_il", tally[0] / tally[1])
            tally[0] = tally[1] = 0

    def _on_step(self) -> bool:
        self._sync_moving_statistics()  # the running statistics moved with this step's observations
        if self._algorithm_class is not None and self.model.num_timesteps >= cast(Any, self.model).learning_starts:
            self._end_warmup()
        return True

    def _on_training_end(self) -> None:
        self._end_warmup()
