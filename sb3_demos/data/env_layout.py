"""Demonstrations recorded from the raw env, laid out as the training ``VecEnv`` shows observations.

``sb3-demos collect`` records what the env returns: images channel-last (``H x W x C``), one
frame per step. SB3 trains on image observations behind ``VecTransposeImage`` (channel-first,
added by SB3 itself) and rl_zoo3's ``frame_stack`` adds ``VecFrameStack``. :func:`demos_for_wrappers`
applies the same two transformations to the demonstrations, innermost wrapper first, so a file
recorded from the raw env trains any model on the wrapped one:

* ``VecFrameStack(n_stack)``: every observation becomes the stack of its episode's last
  ``n_stack`` frames (zeros before the episode's first, as ``VecFrameStack`` resets), on the axis
  the wrapper stacks on; a next observation is the stack that ends with it;
* ``VecTransposeImage``: image observations (and image keys of Dict observations) become
  channel-first.

A dataset already in the env's layout (its observation shape is the env's) is returned as it is.
"""

from __future__ import annotations

import dataclasses
from typing import Any, cast

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecFrameStack, VecTransposeImage

from sb3_demos.data.demos import DemoDataset


def _shape(observations: Any) -> Any:
    if isinstance(observations, dict):
        return {key: value.shape[1:] for key, value in observations.items()}
    return observations.shape[1:]


def _space_shape(space: spaces.Space) -> Any:
    if isinstance(space, spaces.Dict):
        return {key: sub.shape for key, sub in space.spaces.items()}
    return space.shape


def _wrappers(env: VecEnv) -> list[VecEnvWrapper]:
    """The env's VecEnv wrappers, innermost first."""
    chain = []
    while isinstance(env, VecEnvWrapper):
        chain.append(env)
        env = env.venv
    return chain[::-1]


def stack_frames(observations: np.ndarray, next_observations: np.ndarray, episode_ids: np.ndarray, n_stack: int,
                 channels_first: bool) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Observations and next observations as ``VecFrameStack(n_stack)`` shows them.

    :param observations: ``(n, *shape)``, one frame per transition, episodes contiguous
    :param next_observations: the same for the next frames
    :param episode_ids: episode of each transition
    :param n_stack: frames per stack
    :param channels_first: stack on the first axis of an observation (else the last)
    :return: the stacked observations and next observations
    """
    n = len(episode_ids)
    starts = np.r_[0, np.flatnonzero(np.diff(episode_ids)) + 1]
    position = np.arange(n) - np.repeat(starts, np.diff(np.r_[starts, n]))  # step within the episode
    axis = 1 if channels_first else -1
    blank = np.zeros_like(observations)

    def frames(lag: int, source: np.ndarray, older: np.ndarray) -> np.ndarray:
        """Frame ``lag`` steps before ``source``'s (``older`` holds the frames before it), zero before the episode."""
        if lag == 0:
            return source
        index = np.arange(n) - lag
        return np.where((position >= lag).reshape(-1, *[1] * (observations.ndim - 1)), older[np.maximum(index, 0)], blank)

    stacked = np.concatenate([frames(lag, observations, observations) for lag in range(n_stack - 1, -1, -1)], axis=axis)
    # the next stack: the next frame last, then this transition's frame and those before it
    next_parts = [frames(lag - 1, observations, observations) for lag in range(n_stack - 1, 0, -1)] + [next_observations]
    next_stacked = np.concatenate(next_parts, axis=axis)
    return stacked, next_stacked


def demos_for_wrappers(dataset: DemoDataset, env: VecEnv | None) -> DemoDataset:
    """``dataset`` with the observation layout of ``env`` (see the module docstring).

    :param dataset: demonstrations recorded from the raw env
    :param env: the training env (``None``: unchanged)
    :return: the dataset to use (the same object when nothing changes)
    """
    if env is None or _shape(dataset.observations) == _space_shape(env.observation_space):
        return dataset
    wrappers = [w for w in _wrappers(env) if isinstance(w, (VecFrameStack, VecTransposeImage))]
    if not wrappers:
        return dataset
    observations: Any = _copy(dataset.observations)
    next_observations: Any = _copy(dataset.next_observations)
    for wrapper in wrappers:
        if isinstance(wrapper, VecFrameStack):
            stacker = wrapper.stacked_obs
            if isinstance(observations, dict):
                for key in list(observations):
                    channels_first = stacker.sub_stacked_observations[key].channels_first
                    observations[key], next_observations[key] = stack_frames(
                        observations[key], next_observations[key], dataset.episode_ids, stacker.n_stack, channels_first
                    )
            else:
                observations, next_observations = stack_frames(
                    observations, next_observations, dataset.episode_ids, stacker.n_stack, stacker.channels_first
                )
        else:
            observations = wrapper.transpose_observations(_copy(observations))
            next_observations = wrapper.transpose_observations(_copy(next_observations))
    return dataclasses.replace(dataset, observations=observations, next_observations=next_observations)


def demos_for_space(dataset: DemoDataset, observation_space: spaces.Space) -> DemoDataset:
    """Without the env: channel-last images transposed where the space is their channel-first layout.

    For a buffer that has not seen the training env (SB3 gives replay buffers none): only the
    transposition can be read off the spaces; frame stacks need the env (:func:`demos_for_wrappers`).

    :param dataset: the demonstrations
    :param observation_space: the space the model trains on
    :return: the dataset to use (the same object when nothing changes)
    """

    def transposed(values: np.ndarray, space: spaces.Space) -> np.ndarray:
        shape = values.shape[1:]
        if (
            isinstance(space, spaces.Box)
            and len(shape) == 3
            and shape != space.shape
            and (shape[2], *shape[:2]) == space.shape
        ):
            return np.ascontiguousarray(np.transpose(values, (0, 3, 1, 2)))
        return values

    observations: Any
    next_observations: Any
    if isinstance(observation_space, spaces.Dict) and isinstance(dataset.observations, dict):
        sub = observation_space.spaces
        observations = {key: transposed(value, sub[key]) for key, value in dataset.observations.items()}
        next_observations = {key: transposed(value, sub[key]) for key, value in dict(dataset.next_observations).items()}
    elif isinstance(dataset.observations, np.ndarray):
        observations = transposed(dataset.observations, observation_space)
        next_observations = transposed(cast(np.ndarray, dataset.next_observations), observation_space)
    else:
        return dataset
    if _shape(observations) == _shape(dataset.observations):
        return dataset
    return dataclasses.replace(dataset, observations=observations, next_observations=next_observations)


def _copy(observations: Any) -> Any:
    """A shallow copy of a dict (``transpose_observations`` replaces its entries in place)."""
    return dict(observations) if isinstance(observations, dict) else observations
