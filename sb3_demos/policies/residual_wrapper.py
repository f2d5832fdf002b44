"""Residual policy learning: the agent corrects a frozen base controller."""

from __future__ import annotations

import dataclasses
from typing import Any, SupportsFloat, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from stable_baselines3.common.vec_env import VecEnv

from sb3_demos.arguments import check_number
from sb3_demos.data.demos import DemoDataset
from sb3_demos.data.env_layout import demos_for_wrappers
from sb3_demos.data.experts import Predictor, load_expert


class ResidualActionWrapper(gym.Wrapper):
    """Execute ``clip(base(obs) + residual_scale * a_res, low, high)``; the agent chooses ``a_res``.

    The agent's action space is ``Box(-1, 1)`` of the env's action shape, so SB3 stores the
    *residual* action in its buffers and the critic learns ``Q(s, a_res)``. The base is frozen:
    the env's IK expert (``"ik"``), any ``"module:attr"`` predictor, or a saved SB3 model file
    (for example a behaviour-cloned policy from ``sb3-demos bc``); it acts deterministically on
    the raw observation, since rl_zoo3 puts its ``env_wrapper`` inside ``VecNormalize``. Use it
    as an rl_zoo3 ``env_wrapper`` with kwargs; the eval env and ``rl_zoo3.enjoy`` rebuild it the
    same way. With a zero-initialised residual output (``sb3_demos.policies.residual.Residual*Policy``) and
    no noise, the agent reproduces the base exactly. ``info`` gets ``base_action`` and
    ``residual_action``.

    Dict observations work too (the base acts on the Dict; use the ``ResidualMultiInput*Policy``
    classes), but not with HER: relabelling a goal changes ``base(s)``, the action the stored
    residual is relative to, so the relabelled transitions would be wrong (this package's HER demo
    buffer refuses a residual env; SB3's ``HerReplayBuffer`` cannot tell).

    ``observe_base_action`` (default off) appends the base action to a Box observation. It is off
    because the base acts on the observation alone, so its action adds no information the policy
    could not compute, while it changes the observation space (a base-free model and its
    ``VecNormalize`` statistics no longer fit) and makes the input depend on the base's version.

    Out-of-range agent actions are clipped to [-1, 1] by design, and the sum to the env's bounds;
    non-finite ones raise ``ValueError``.

    Demonstrations hold absolute actions; on this wrapper they become residual actions
    ``a_res = clip((a - base(s)) / residual_scale, -1, 1)`` (:meth:`residual_actions`, applied by
    :func:`demos_for_env` wherever demonstrations meet a wrapped env: the demo buffer through
    :class:`sb3_demos.DemoBufferCallback`, behaviour cloning, the BC term). Demo actions
    further than ``residual_scale`` from the base's are clipped there, and counted.

    :param env: the env to wrap (Box action space)
    :param base: ``"ik"``, ``"module:attr"``, a model path, or an object with ``predict``
    :param residual_scale: largest correction, in env action units (0.2 of a Reacher action = 6 degrees)
    :param observe_base_action: append the base action to the observation (Box observations only)
    """

    def __init__(self, env: gym.Env, base: Any = "ik", residual_scale: float = 0.2, observe_base_action: bool = False) -> None:
        super().__init__(env)
        action_space = env.action_space
        if not isinstance(action_space, spaces.Box):
            raise TypeError(f"ResidualActionWrapper needs a Box action space, got {action_space}")
        check_number("residual_scale", residual_scale, strict=True)
        if observe_base_action and not isinstance(env.observation_space, spaces.Box):
            raise TypeError("`observe_base_action` needs a Box observation space")
        self.base: Predictor = load_expert(base, env)
        self.base_spec = str(base)
        self.residual_scale = float(residual_scale)
        self.observe_base_action = observe_base_action
        self._low = action_space.low.astype(np.float64)
        self._high = action_space.high.astype(np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=action_space.shape, dtype=np.float32)
        if observe_base_action:
            obs_space = cast(spaces.Box, env.observation_space)  # checked above
            self.observation_space = spaces.Box(
                np.concatenate((obs_space.low.ravel(), action_space.low)).astype(np.float32),
                np.concatenate((obs_space.high.ravel(), action_space.high)).astype(np.float32),
                dtype=np.float32,
            )
        self._base_action = np.zeros(action_space.shape)

    def residual_actions(self, observations: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, int]:
        """Absolute (env) actions expressed as this wrapper's residual actions.

        :param observations: raw observations, batched (an array or a dict of arrays; the base acts on them)
        :param actions: the absolute actions taken there, in env units
        :return: the residual actions ``clip((a - base(s)) / residual_scale, -1, 1)`` as float32,
            and the number of transitions where clipping changed the result
        """
        base_actions = np.asarray(self.base.predict(observations, deterministic=True)[0], dtype=np.float64)
        residual = (np.asarray(actions, dtype=np.float64) - base_actions.reshape(np.shape(actions))) / self.residual_scale
        clipped = np.abs(residual) > 1.0
        n_clipped = int(clipped.reshape(len(residual), -1).any(axis=1).sum())
        return np.clip(residual, -1.0, 1.0).astype(np.float32), n_clipped

    def _observe(self, observation: Any) -> Any:
        self._last_obs = observation
        self._base_action = np.asarray(self.base.predict(observation, deterministic=True)[0], dtype=np.float64)
        if self.observe_base_action:
            return np.concatenate((np.asarray(observation, dtype=np.float32).ravel(), self._base_action.astype(np.float32)))
        return observation

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        observation, info = self.env.reset(seed=seed, options=options)
        return self._observe(observation), info

    def step(self, action: np.ndarray) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        residual = np.asarray(action, dtype=np.float64)
        if residual.shape != self.action_space.shape:
            raise ValueError(f"residual action must have shape {self.action_space.shape}, got {residual.shape}")
        if not np.isfinite(residual).all():
            raise ValueError(f"residual action must be finite, got {residual}")
        residual = np.clip(residual, -1.0, 1.0)
        base_action = self._base_action
        executed = np.clip(base_action + self.residual_scale * residual, self._low, self._high)
        observation, reward, terminated, truncated, info = self.env.step(executed.astype(self.env.action_space.dtype))
        info["base_action"] = base_action
        info["residual_action"] = residual
        return self._observe(observation), reward, terminated, truncated, info


def demos_for_env(dataset: DemoDataset, env: VecEnv | None, verbose: int = 1) -> DemoDataset:
    """The demonstrations as the agent of ``env`` acts and sees: residual actions on a :class:`ResidualActionWrapper`
    env; observations laid out as ``VecFrameStack`` / ``VecTransposeImage`` show them (:mod:`sb3_demos.data.env_layout`).

    Unchanged when ``env`` is ``None``, is not wrapped, or the dataset already holds residual
    actions (its metadata has ``residual``). Otherwise a copy whose actions are converted by the
    wrapper of the first sub-env (every sub-env has the same base), with ``residual`` metadata:
    the base, the scale and the number of clipped transitions. ``observe_base_action`` wrappers
    change the observation too: demonstrations cannot be converted for them (``ValueError``).

    :param dataset: demonstrations in env units
    :param env: the training env (a ``VecEnv``, possibly normalised)
    :param verbose: 1 prints how many transitions were clipped
    :return: the dataset to use
    """
    if env is None or "residual" in dataset.metadata or not env.env_is_wrapped(ResidualActionWrapper)[0]:
        return demos_for_wrappers(dataset, env)
    if env.get_attr("observe_base_action", [0])[0]:
        raise ValueError(
            "demonstrations cannot be used on a ResidualActionWrapper with observe_base_action=True (the observation changes)"
        )
    actions, n_clipped = env.env_method("residual_actions", dataset.observations, dataset.actions, indices=[0])[0]
    base, scale = env.get_attr("base_spec", [0])[0], env.get_attr("residual_scale", [0])[0]
    if verbose:
        print(
            f"demonstrations converted to residual actions of base {base!r} (scale {scale}): "
            f"{n_clipped} of {len(dataset)} transitions clipped to the residual range"
        )
    metadata = {**dataset.metadata, "residual": {"base": base, "residual_scale": scale, "n_clipped": n_clipped}}
    return demos_for_wrappers(dataclasses.replace(dataset, actions=actions, metadata=metadata), env)
