"""IBRL's callback (Hu et al., 2024, "Imitation Bootstrapped Reinforcement Learning"): the IL policy and IBRL's acting.

The policy, :class:`~sb3_demos.policies.ibrl.IBRLTD3Policy` (re-exported here), holds the IL
policy beside the RL actor and IBRL's selection (see its module). :class:`IBRLCallback` makes the
IL policy at training start: by behaviour cloning on the demonstrations
(:func:`~sb3_demos.behaviour_clone` fits the actor; its weights are copied to the IL policy and
the RL actor is put back to its initial weights), or from the actor of a saved model with the
same architecture. The IL policy is part of the policy's state dict, so a saved model acts with
it without the demo file, and a continued run (``rl_zoo3.train -i``) does not clone again.

Acting during training. Before ``learning_starts`` SB3 acts uniformly at random; with
``warmup="il"`` the IL policy acts instead (deterministic, without exploration noise: IBRL's
warm-up episodes). From ``learning_starts`` SB3 adds its exploration noise to the chosen action;
with ``il_noise=False`` it goes on the RL actor's proposal before the selection instead, so a
winning IL action is executed as it is (the reference's ``_act_ibrl``). Both are done by giving
the model a subclass of its own algorithm class whose ``_sample_action`` acts so
(:func:`ibrl_acting_class`; nothing saved with the model changes; the class is put back at
``learning_starts``, or at the end of training with ``il_noise=False``). Evaluation
(deterministic ``predict``) is the policy's selection without noise either way.

Logs ``train/ibrl_act_il`` and ``train/ibrl_target_il``: the fractions of acting decisions
(evaluation episodes included) and target decisions the IL policy won since the last log.

In a YAML: ``policy: "sb3_demos.IBRLTD3Policy"`` and the callback (see ``hyperparams/td3_ibrl.yml``).
"""

from __future__ import annotations

import copy
import functools
from pathlib import Path
from typing import Any, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecNormalize
from stable_baselines3.td3.policies import Actor

from sb3_demos.data.demos import DemoDataset
from sb3_demos.policies.ibrl import IBRLTD3Policy

__all__ = ["IBRLCallback", "IBRLTD3Policy", "ibrl_acting_class"]


@functools.cache
def ibrl_acting_class(algorithm_class: type[OffPolicyAlgorithm], il_warmup: bool, il_noise: bool) -> type[OffPolicyAlgorithm]:
    """``algorithm_class`` with IBRL's acting during training, where it differs from SB3's ``_sample_action``.

    Same name, module and everything else; only the training actions differ (see the module docstring):
    before ``learning_starts`` the IL policy's actions (``il_warmup``); from then on, with ``il_noise=False``,
    the exploration noise added to the RL actor's proposal before the selection, so that an IL action that
    wins is executed as it is (the reference's ``_act_ibrl``).

    :param algorithm_class: TD3 or DDPG (or a subclass)
    :param il_warmup: act with the IL policy (deterministic, no noise) before ``learning_starts``
    :param il_noise: add the exploration noise to the chosen action (SB3's place) rather than to the RL proposal
    :return: the subclass (one per algorithm class and options)
    """

    def _sample_action(
        self: OffPolicyAlgorithm, learning_starts: int, action_noise: ActionNoise | None = None, n_envs: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        warming_up = self.num_timesteps < learning_starts
        if (warming_up and not il_warmup) or (not warming_up and il_noise):
            return algorithm_class._sample_action(self, learning_starts, action_noise, n_envs)
        policy = cast(IBRLTD3Policy, self.policy)
        observations, _ = policy.obs_to_tensor(cast(np.ndarray, self._last_obs))
        obs = cast(th.Tensor, observations)
        shape = (n_envs, *(self.action_space.shape or ()))
        with th.no_grad():
            il_actions = policy.il_actions(obs)
            if warming_up:
                scaled = il_actions.cpu().numpy().reshape(shape)
                return policy.unscale_action(scaled), scaled
            rl_actions = policy.actor(obs).cpu().numpy().reshape(shape)
            if action_noise is not None:
                rl_actions = np.clip(rl_actions + action_noise(), -1, 1)
            proposal = th.as_tensor(rl_actions.reshape(il_actions.shape), dtype=il_actions.dtype, device=il_actions.device)
            chosen = policy.select(obs, proposal, il_actions)
        scaled = chosen.cpu().numpy().reshape(shape)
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
    :param il_noise: where the exploration noise goes once learning starts: ``True`` on the chosen
        action, the IL action too when it wins (SB3's place, the default); ``False`` on the RL actor's
        proposal only, before the selection, so a winning IL action is executed as it is (the
        reference's acting). The target's smoothing noise is on the chosen action either way
    :param verbose: verbosity level
    :param bc_kwargs: any other argument of :func:`~sb3_demos.behaviour_clone`
    """

    def __init__(
        self,
        demos: str | Path | dict[str, Any] | DemoDataset | None = None,
        il_policy: str | Path | None = None,
        warmup: str = "random",
        il_noise: bool = True,
        verbose: int = 1,
        **bc_kwargs: Any,
    ) -> None:
        super().__init__(verbose)
        if warmup not in ("random", "il"):
            raise ValueError(f"IBRLCallback warmup must be 'random' or 'il', got {warmup!r}")
        if not isinstance(il_noise, bool):
            raise TypeError(f"IBRLCallback il_noise must be a bool, got {il_noise!r}")
        if (demos is None) == (il_policy is None):
            raise ValueError("IBRLCallback needs exactly one of `demos` and `il_policy`")
        if il_policy is not None and bc_kwargs:
            raise ValueError(f"behaviour-cloning arguments {sorted(bc_kwargs)} given with `il_policy`, which is not cloned")
        self.demos = demos
        self.il_policy = il_policy
        self.warmup = warmup
        self.il_noise = il_noise
        self.bc_kwargs = bc_kwargs
        self._algorithm_class: type[OffPolicyAlgorithm] | None = None  # set while the model acts as IBRL's

    def _policy(self) -> IBRLTD3Policy:
        policy = self.model.policy
        if not isinstance(policy, IBRLTD3Policy):
            raise TypeError(f"IBRLCallback needs policy: sb3_demos.IBRLTD3Policy, got {type(policy).__name__}")
        return policy

    def _on_training_start(self) -> None:
        self._make_il_policy()
        model = self.model
        if not isinstance(model, OffPolicyAlgorithm):
            return
        il_warmup = self.warmup == "il" and model.num_timesteps < model.learning_starts
        if il_warmup or not self.il_noise:
            self._algorithm_class = type(model)
            model.__class__ = ibrl_acting_class(type(model), il_warmup, self.il_noise)

    def _end_ibrl_acting(self) -> None:
        """Give the model its own class back."""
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
        warmed_up = self.model.num_timesteps >= cast(Any, self.model).learning_starts
        if self.il_noise and self._algorithm_class is not None and warmed_up:
            self._end_ibrl_acting()  # the warm-up is over and SB3's acting is the rest (with il_noise=False: IBRL's)
        return True

    def _on_training_end(self) -> None:
        self._end_ibrl_acting()
