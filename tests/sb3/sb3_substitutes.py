"""The demo buffers that stand in for SB3's in SB3 2.9.2's own tests (``conftest.py`` installs them).

* :func:`setup_model_with_demos` (SB3's ``_setup_model``) gives every off-policy model a
  :class:`~sb3_demos.DemoReplayBuffer` where SB3 would build a ``ReplayBuffer``,
  ``DictReplayBuffer`` or ``NStepReplayBuffer`` (the same ``n_steps`` and ``gamma``), and a
  :class:`~sb3_demos.DemoHerReplayBuffer` (demonstrations relabelled too) where the test asks for
  ``HerReplayBuffer``, holding :data:`N_EPISODES` random-action demonstration episodes of the
  test's own env (a deep copy of it, so the test's env, its RNG and NumPy's global RNG are
  untouched) at ``demo_ratio`` :data:`DEMO_RATIO`;
* :class:`ReplayBuffer`, :class:`DictReplayBuffer` and :class:`NStepReplayBuffer` replace the
  classes the test files construct themselves: demo buffers with demonstrations drawn from the spaces.
"""

from __future__ import annotations

import copy
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common import buffers as sb3_buffers
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.her.her_replay_buffer import HerReplayBuffer

from sb3_demos import DemoHerReplayBuffer, DemoReplayBuffer
from sb3_demos.buffers.demo_buffer import DemoDictReplayBuffer
from sb3_demos.data.demos import DemoDataset
from sb3_demos.data.env_layout import demos_for_wrappers

N_EPISODES = 3
MAX_STEPS = 40
DEMO_RATIO = 0.25
#: the per-step lists a demonstration episode is recorded into, in this order
STEP_KEYS = ("observations", "actions", "rewards", "next_observations", "terminated", "truncated", "episode_ids")


def _stack(values: list[Any]) -> Any:
    if isinstance(values[0], dict):
        return {key: np.stack([value[key] for value in values]) for key in values[0]}
    return np.stack(values)


def _dataset(steps: dict[str, list[Any]], env_id: str | None) -> DemoDataset:
    return DemoDataset(
        observations=_stack(steps["observations"]),
        actions=np.asarray(steps["actions"]),
        rewards=np.asarray(steps["rewards"], dtype=np.float32),
        next_observations=_stack(steps["next_observations"]),
        terminated=np.asarray(steps["terminated"], dtype=bool),
        truncated=np.asarray(steps["truncated"], dtype=bool),
        episode_ids=np.asarray(steps["episode_ids"], dtype=np.int64),
        metadata={"env_id": env_id} if env_id else {},
    )


def env_demos(env: VecEnv) -> DemoDataset | None:
    """Random-action episodes of a copy of the VecEnv's first env (``None`` if it cannot be copied)."""
    try:
        raw = copy.deepcopy(env.envs[0]) if hasattr(env, "envs") else None  # type: ignore[attr-defined]
    except Exception:  # an env that does not deep-copy (a live renderer, ...)
        raw = None
    if raw is None:
        spec = env.get_attr("spec", [0])[0]
        if spec is None:
            return None
        try:
            raw = gym.make(spec.id)
        except gym.error.Error:  # an unregistered id (an env class made by SubprocVecEnv, say)
            return None
    action_space = copy.deepcopy(raw.action_space)
    action_space.seed(0)
    steps: dict[str, list[Any]] = {key: [] for key in STEP_KEYS}
    for episode in range(N_EPISODES):
        obs, _ = raw.reset(seed=episode)
        for t in range(MAX_STEPS):
            action = action_space.sample()
            next_obs, reward, terminated, truncated, _ = raw.step(action)
            truncated = (truncated or t == MAX_STEPS - 1) and not terminated
            for key, value in zip(steps, (obs, action, reward, next_obs, terminated, truncated, episode), strict=True):
                steps[key].append(value)
            obs = next_obs
            if terminated or truncated:
                break
    spec = getattr(raw, "spec", None)
    return _dataset(steps, spec.id if spec is not None else None)


def space_demos(observation_space: spaces.Space, action_space: spaces.Space) -> DemoDataset:
    """:data:`N_EPISODES` episodes of 5 steps drawn from the spaces (each next observation the following one)."""
    observation_space, action_space = copy.deepcopy(observation_space), copy.deepcopy(action_space)
    observation_space.seed(0)
    action_space.seed(0)
    steps: dict[str, list[Any]] = {key: [] for key in STEP_KEYS}
    for episode in range(N_EPISODES):
        frames = [observation_space.sample() for _ in range(6)]
        for t in range(5):
            values = (frames[t], action_space.sample(), 0.0, frames[t + 1], False, t == 4, episode)
            for key, value in zip(steps, values, strict=True):
                steps[key].append(value)
    return _dataset(steps, None)


def with_space_demos(observation_space: spaces.Space, action_space: spaces.Space, kwargs: dict[str, Any]) -> dict[str, Any]:
    """The keyword arguments of a buffer the test constructs itself, with demonstrations drawn from the spaces."""
    return {"demos": space_demos(observation_space, action_space), "demo_ratio": DEMO_RATIO, **kwargs}


_setup_model = OffPolicyAlgorithm._setup_model


def setup_model_with_demos(self: OffPolicyAlgorithm) -> None:
    """SB3's ``_setup_model`` with the demo buffer that stands in for SB3's (see the module docstring)."""
    chosen = self.replay_buffer_class
    given = self.replay_buffer_kwargs
    kwargs = dict(given)
    if chosen is None or chosen in (sb3_buffers.ReplayBuffer, sb3_buffers.DictReplayBuffer, sb3_buffers.NStepReplayBuffer):
        if chosen is None and self.n_steps > 1:  # SB3 would build an NStepReplayBuffer with the model's
            kwargs.update(n_steps=self.n_steps, gamma=self.gamma)
        elif chosen is sb3_buffers.NStepReplayBuffer:  # the user's class: its own defaults, untouched by n_steps
            kwargs.update(n_steps=kwargs.get("n_steps", 3), gamma=kwargs.get("gamma", 0.99))
        substitute: type = DemoReplayBuffer
    elif chosen is HerReplayBuffer:
        substitute = DemoHerReplayBuffer
        kwargs.setdefault("relabel_demos", True)  # the demonstrations get HER's future goals too, as online episodes do
    else:
        return _setup_model(self)
    dataset = env_demos(self.env) if self.env is not None else None
    if dataset is None:
        dataset = space_demos(self.observation_space, self.action_space)
    self.replay_buffer_class = substitute
    self.replay_buffer_kwargs = {**kwargs, "demos": demos_for_wrappers(dataset, self.env), "demo_ratio": DEMO_RATIO}
    n_steps = self.n_steps
    if chosen is None:  # SB3 warns about n_steps only for a class the user chose
        self.n_steps = 1
    try:
        _setup_model(self)
    finally:  # the model keeps the arguments the test gave (they are saved with it)
        self.replay_buffer_class = chosen
        self.replay_buffer_kwargs = given
        self.n_steps = n_steps


class ReplayBuffer(DemoReplayBuffer):
    """What the test files construct as ``ReplayBuffer``: a demo buffer with demonstrations drawn from the spaces."""

    _maybe_cast_dtype = staticmethod(sb3_buffers.ReplayBuffer._maybe_cast_dtype)

    def __init__(self, buffer_size: int, observation_space: spaces.Space, action_space: spaces.Space, *args: Any,
                 **kwargs: Any) -> None:  # fmt: skip
        kwargs = with_space_demos(observation_space, action_space, kwargs)
        super().__init__(buffer_size, observation_space, action_space, *args, **kwargs)


class DictReplayBuffer(DemoDictReplayBuffer):
    """What the test files construct as ``DictReplayBuffer``: the Dict demo buffer, demonstrations drawn from the spaces."""

    def __init__(self, buffer_size: int, observation_space: spaces.Space, action_space: spaces.Space, *args: Any,
                 **kwargs: Any) -> None:  # fmt: skip
        kwargs = with_space_demos(observation_space, action_space, kwargs)
        super().__init__(buffer_size, observation_space, action_space, *args, **kwargs)


class NStepReplayBuffer(DemoReplayBuffer):
    """What the test files construct as ``NStepReplayBuffer``: the demo buffer with ``n_steps`` (SB3's defaults)."""

    def __init__(self, buffer_size: int, observation_space: spaces.Space, action_space: spaces.Space, *args: Any,
                 n_steps: int = 3, gamma: float = 0.99, **kwargs: Any) -> None:  # fmt: skip
        kwargs = with_space_demos(observation_space, action_space, kwargs)
        super().__init__(buffer_size, observation_space, action_space, *args, n_steps=n_steps, gamma=gamma, **kwargs)
