"""Privileged experts: act from the simulator's state while the learner (and the demo file) sees images.

An env that hides its state behind another observation (the pixel Reacher ids) offers it as
``state_observation()`` on the unwrapped env. :class:`PrivilegedExpert` answers ``predict`` on the
env's observation (an image) with its expert's action on that state, read from the env at the
moment of the call, so it must be called with the observation the env has just returned (what
``collect``, DAgger and :class:`~sb3_demos.ResidualActionWrapper` do). The demonstrations then
record the images, the learner's input, beside the actions of an expert that could not read them.

:func:`~sb3_demos.load_expert` makes ``"ik"`` privileged by itself on such envs; any other
expert that acts on the state can be wrapped in Python (``PrivilegedExpert(expert, env)``, or a
``module:attr`` factory that returns one). On a VecEnv it reads every env's state
(``env_method("state_observation")``, DummyVecEnv and SubprocVecEnv alike) and answers the batch
of all envs.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv


def has_state(env: Any) -> bool:
    """Whether ``env`` (a gymnasium env or a VecEnv) offers ``state_observation()``."""
    if isinstance(env, VecEnv):
        return bool(env.has_attr("state_observation"))
    return callable(getattr(getattr(env, "unwrapped", env), "state_observation", None))


class PrivilegedExpert:
    """An expert acting on the simulator's state of ``env``, whatever observation it is given.

    :param expert: an object with SB3's ``predict`` that acts on ``state_observation()`` values
    :param env: the env (or VecEnv) whose state it reads; its unwrapped env(s) need ``state_observation()``
    """

    def __init__(self, expert: Any, env: gym.Env | VecEnv) -> None:
        if not hasattr(expert, "predict"):
            raise TypeError(f"a privileged expert wraps an object with `predict`, got {type(expert).__name__}")
        if not has_state(env):
            raise ValueError(
                f"{type(getattr(env, 'unwrapped', env)).__name__} offers no state_observation(): a privileged expert "
                "reads the simulator's state, which only envs that hide it behind images expose"
            )
        self.expert = expert
        self.env = env
        self.action_space = getattr(expert, "action_space", env.action_space)

    def reading(self, env: gym.Env | VecEnv) -> PrivilegedExpert:
        """The same expert reading the state of ``env`` instead (e.g. every env of a VecEnv)."""
        return PrivilegedExpert(self.expert, env)

    def states(self) -> np.ndarray:
        """The current state(s): ``(state_dim,)`` for an env, ``(n_envs, state_dim)`` for a VecEnv."""
        if isinstance(self.env, VecEnv):
            return np.stack(self.env.env_method("state_observation"))
        return np.asarray(self.env.unwrapped.state_observation())  # type: ignore[attr-defined]  # checked in __init__

    def predict(
        self,
        observation: Any,
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """The expert's action(s) on the env's current state(s).

        :param observation: the observation the env has just returned (one, or the VecEnv's batch):
            only its batch size is read
        :param state: unused
        :param episode_start: unused
        :param deterministic: passed to the wrapped expert
        :return: the action(s), batched like ``observation``, and ``None``
        """
        states = self.states()
        space_ndim = len(self.env.observation_space.shape or ())
        array = next(iter(observation.values())) if isinstance(observation, dict) else np.asarray(observation)
        if isinstance(self.env, VecEnv):
            if array.ndim != space_ndim + 1 or len(array) != self.env.num_envs:
                raise ValueError(
                    f"a privileged expert on a VecEnv answers the batch of its {self.env.num_envs} envs, "
                    f"got observations of shape {array.shape}"
                )
        elif array.ndim == space_ndim + 1:
            if len(array) != 1:
                raise ValueError(
                    f"a privileged expert reads the state of one env and got a batch of {len(array)} observations: "
                    "give it the VecEnv (PrivilegedExpert.reading(vec_env))"
                )
            states = states[None]
        elif array.ndim != space_ndim:
            raise ValueError(f"observation of shape {array.shape} for an env observing {self.env.observation_space}")
        actions, _ = self.expert.predict(states, deterministic=deterministic)
        return np.asarray(actions), None
