"""Critic pre-heating: the actor stays frozen while the critic learns the initialised policy's values."""

from __future__ import annotations

from collections import deque

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise, VectorizedActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from torch.utils.hooks import RemovableHandle

from sb3_demos.arguments import check_number
from sb3_demos.methods.actor_critic import actor_optimizer, actor_parameters, drop_gradients_before_step


def _noises(noise: object) -> list[NormalActionNoise | OrnsteinUhlenbeckActionNoise]:
    if isinstance(noise, VectorizedActionNoise):
        return [n for base in noise.noises for n in _noises(base)]
    if isinstance(noise, (NormalActionNoise, OrnsteinUhlenbeckActionNoise)):
        return [noise]
    return []


class PreheatCallback(BaseCallback):
    """Freeze the actor for the first ``n_steps`` env steps while the critic trains (an rl_zoo3 ``callback:``).

    During pre-heating every gradient step still runs, but a step pre-hook on the actor's
    optimiser drops the actor's gradients, so its parameters stay bitwise unchanged (and so does
    its optimiser state) whatever SB3 does to the learning rates. For ``SAC`` and ``TQC`` the entropy
    coefficient is frozen the same way; for ``PPO``/``A2C`` the policy head is frozen and the value
    head trains. The data come from the initialised actor with its exploration noise multiplied
    by ``noise_scale`` (TD3/DDPG ``action_noise``; the ``noise_base`` of
    :class:`sb3_demos.NoiseBaseActorCriticPolicy`). Off-policy models must have
    ``learning_starts: 0``: before ``learning_starts`` SB3 acts uniformly at random, which would
    replace the initialised actor (a ``ValueError`` says so).

    Pre-heating ends after ``n_steps`` env steps or, with ``stop_on_plateau``, earlier once the
    critic's loss has stopped falling: the mean of ``train/critic_loss`` (PPO:
    ``train/value_loss``) over the last ``plateau_window`` logged values is compared with the
    mean of the window before; when it fell by less than ``plateau_tolerance`` (relative), the
    actor is released. "Pre-heating for N steps" means: the actor acts in env steps 1..N
    (scaled noise), the gradient steps after those N steps are critic-only, and the actor's first
    update follows env step N + 1. Logs ``preheat/active`` (1 while frozen) and
    ``preheat/end_step`` (the last pre-heated step).

    On-policy models (PPO, A2C) pre-heat in whole rollouts: pre-heating ends at the first rollout
    boundary at or after ``n_steps`` (``n_steps=600`` with 512-step rollouts: 1024 steps), so every
    rollout is collected and trained on with one noise level (PPO's probability ratios compare
    like with like) and one frozen or free actor. While frozen, the policy's parameters are taken
    out of autograd (``requires_grad=False``), so PPO's gradient clipping measures the value head's
    gradients alone and the value head's steps are exactly those of a value-only loss.

    :param n_steps: env steps of pre-heating (the report: 600)
    :param noise_scale: factor on the exploration noise while pre-heating (the residual recipe: 5)
    :param stop_on_plateau: also stop when the critic loss plateaus
    :param plateau_window: logged critic losses per window
    :param plateau_tolerance: relative decrease below which the loss counts as flat
    :param verbose: verbosity level
    """

    def __init__(
        self,
        n_steps: int = 600,
        noise_scale: float = 1.0,
        stop_on_plateau: bool = False,
        plateau_window: int = 50,
        plateau_tolerance: float = 0.01,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        if not isinstance(n_steps, int) or n_steps < 0:
            raise ValueError(f"`n_steps` must be an integer >= 0, got {n_steps!r}")
        noise_scale = check_number("noise_scale", noise_scale)
        if not isinstance(plateau_window, int) or plateau_window < 1:
            raise ValueError(f"`plateau_window` must be an integer >= 1, got {plateau_window!r}")
        self.n_steps = n_steps
        self.noise_scale = noise_scale
        self.stop_on_plateau = stop_on_plateau
        self.plateau_window = plateau_window
        self.plateau_tolerance = plateau_tolerance
        self.active = False
        self.end_step: int | None = None  # last pre-heated env step
        self._noise_scaled = False
        self._hooks: list[RemovableHandle] = []
        self._frozen: list[th.nn.Parameter] = []
        self._losses: deque[float] = deque(maxlen=2 * plateau_window)
        self._original_scale: dict[int, np.ndarray] = {}

    # -- phase control -----------------------------------------------------------------------
    def _scale_noise(self, factor: float) -> None:
        for noise in _noises(getattr(self.model, "action_noise", None)):
            noise._sigma = self._original_scale[id(noise)] * factor
        policy = self.model.policy
        if hasattr(policy, "noise_base"):
            policy.noise_base = float(self._original_scale[id(policy)]) * factor  # type: ignore[assignment]

    def _on_training_start(self) -> None:
        model = self.model
        if isinstance(model, OffPolicyAlgorithm) and model.learning_starts > 0 and self.n_steps > 0:
            raise ValueError(
                f"pre-heating needs learning_starts=0 (got {model.learning_starts}): before learning_starts SB3 acts "
                "uniformly at random instead of with the initialised actor"
            )
        scalable = bool(_noises(getattr(model, "action_noise", None))) or hasattr(model.policy, "noise_base")
        if self.noise_scale != 1.0 and not scalable:
            raise ValueError(
                "`noise_scale` needs Gaussian/OU `action_noise` (TD3, DDPG) or a policy with `noise_base`; "
                f"{type(model).__name__} with {type(model.policy).__name__} has neither"
            )
        for noise in _noises(getattr(model, "action_noise", None)):
            self._original_scale[id(noise)] = np.array(noise._sigma, copy=True)
        if hasattr(model.policy, "noise_base"):
            self._original_scale[id(model.policy)] = np.array(model.policy.noise_base, copy=True)
        if self.n_steps == 0 or model.num_timesteps >= self.n_steps:  # nothing (left) to pre-heat
            if self.active:
                self.end_step = self._last_step()
            self.active = False
            return
        is_active = lambda: self.active  # noqa: E731
        if isinstance(model, OffPolicyAlgorithm):
            self._hooks.append(drop_gradients_before_step(actor_optimizer(model), actor_parameters(model), is_active))
        else:
            # outside autograd, so PPO's gradient clipping sees the value head's gradients only
            self._frozen = actor_parameters(model)
            for parameter in self._frozen:
                parameter.requires_grad_(False)
        ent_coef_optimizer, log_ent_coef = getattr(model, "ent_coef_optimizer", None), getattr(model, "log_ent_coef", None)
        if ent_coef_optimizer is not None and log_ent_coef is not None:  # SAC, TQC: entropy tuning frozen too
            self._hooks.append(drop_gradients_before_step(ent_coef_optimizer, [log_ent_coef], is_active))
        self.active = True
        self.end_step = None
        self._scale_noise(self.noise_scale)
        self._noise_scaled = True
        self.logger.record("preheat/active", 1)
        if self.verbose:
            print(f"pre-heating the critic for {self.n_steps} env steps, actor frozen, noise x{self.noise_scale}")

    def _unfreeze(self) -> None:
        for hook in self._hooks:
            hook.remove()
        self._hooks.clear()
        for parameter in self._frozen:
            parameter.requires_grad_(True)
        self._frozen = []

    def _release(self) -> None:
        self.active = False
        self._unfreeze()
        self.logger.record("preheat/active", 0)
        self.logger.record("preheat/end_step", self.end_step)
        if self.verbose:
            print(f"pre-heating done at step {self.end_step}: the actor trains from now on")

    def _plateaued(self) -> bool:
        key = "train/critic_loss" if isinstance(self.model, OffPolicyAlgorithm) else "train/value_loss"
        loss = self.logger.name_to_value.get(key)
        if loss is None:
            return False
        self._losses.append(float(loss))
        if len(self._losses) < 2 * self.plateau_window:
            return False
        values = list(self._losses)
        before, recent = np.mean(values[: self.plateau_window]), np.mean(values[self.plateau_window :])
        return bool(recent > before * (1.0 - self.plateau_tolerance))

    def _restore_noise(self) -> None:
        if self._noise_scaled:
            self._scale_noise(1.0)
            self._noise_scaled = False

    def _last_step(self) -> int:
        return self.n_steps if self.end_step is None else self.end_step

    def _on_step(self) -> bool:
        # the action of the next env step is sampled after this: normal noise from step n_steps + 1
        # (on-policy models keep one noise level per rollout: restored at the next rollout start)
        if self.num_timesteps >= self._last_step() and isinstance(self.model, OffPolicyAlgorithm):
            self._restore_noise()
        return True

    def _on_rollout_start(self) -> None:
        # on-policy: pre-heating ends at the first rollout boundary at or after n_steps, so each
        # rollout is collected and trained on with one noise level and one frozen/free state
        if self.active and not isinstance(self.model, OffPolicyAlgorithm) and self.num_timesteps >= self._last_step():
            self.end_step = self.num_timesteps
            self._restore_noise()
            self._release()

    def _on_rollout_end(self) -> None:
        # the gradient steps right after this call see `self.active`: those after env steps
        # 1..n_steps are critic-only, the actor's first update follows env step n_steps + 1
        if not self.active:
            return
        if not isinstance(self.model, OffPolicyAlgorithm):
            if self.end_step is None and self.stop_on_plateau and self._plateaued():
                self.end_step = self.num_timesteps  # released at the next rollout start
            return
        if self.num_timesteps > self._last_step():
            self.end_step = self._last_step()
            self._release()
        elif self.end_step is None and self.stop_on_plateau and self._plateaued():
            self.end_step = self.num_timesteps  # this rollout's gradient steps are the last frozen ones
            self._restore_noise()

    def _on_training_end(self) -> None:
        # rl_zoo3 may call this twice on the first listed callback: idempotent
        self._unfreeze()
