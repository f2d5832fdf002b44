"""DDPGfD-style replay buffer: demonstrations kept for the whole run, mixed into every batch."""

from __future__ import annotations

from pathlib import Path
from typing import Any, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from sb3_demos.data.recipes import load_demos
from sb3_demos.data.demos import DemoDataset, buffer_actions_and_timeouts, check_ratio
from sb3_demos.buffers.priorities import Priorities, check_priority_model, check_priority_settings, td_errors
from sb3_demos.policies.residual_wrapper import demos_for_env


#: the observation and action spaces SB3's ``ReplayBuffer`` stores as arrays (and this buffer takes)
FLAT_SPACES = (spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary)


class DemoReplayBuffer(ReplayBuffer):
    """Replay buffer with a separate, permanent demonstration part (DDPGfD; prioritised replay as an option).

    The online part is SB3's FIFO storage, unchanged. The demonstrations live in arrays of their
    own that are never overwritten. Every batch of size ``B`` holds exactly
    ``round(ratio * B)`` demonstration transitions and ``B - round(ratio * B)`` online ones;
    the batch size stays ``B``. While the online part is empty every sample is a demonstration
    (this only happens when ``sample`` is called before any ``add``; SB3 trains after its first
    rollout). A small online part is sampled with replacement, like SB3 does.

    Demonstration actions are stored exactly as SB3 stores agent actions (Box: scaled to [-1, 1]
    with ``policy.scale_action``; Discrete, MultiDiscrete, MultiBinary: the integers, as DQN's
    buffer holds them), observations raw, so a ``VecNormalize`` env normalises both halves at
    sample time. Time-limit ends are timeouts (values bootstrap), MDP ends are dones.

    Demonstrations are loaded on the first ``add`` or ``sample`` (or by :meth:`load_demos`), so a
    model can be loaded for inference (``Model.load``, ``rl_zoo3.enjoy``) without the demo file.
    They are pickled with the buffer (``save_replay_buffer`` / ``rl_zoo3.train -i``).

    :param buffer_size: capacity of the online part
    :param observation_space: observation space (Box, Discrete, MultiDiscrete or MultiBinary; Dict: not yet)
    :param action_space: action space (Box, Discrete, MultiDiscrete or MultiBinary)
    :param device: PyTorch device
    :param n_envs: number of parallel environments
    :param optimize_memory_usage: must be ``False`` (not supported)
    :param handle_timeout_termination: treat time-limit ends as non-terminal, as SB3 does
    :param demos: a ``.npz`` path, ``minari:<dataset_id>``, a recipe dict (see :class:`sb3_demos.DemoRecipe`:
        collected and cached when the file is missing), or a :class:`~sb3_demos.DemoDataset`
    :param demo_ratio: fraction of every batch drawn from the demonstrations, in [0, 1]
    :param demo_ratio_end: if given, the ratio moves linearly from ``demo_ratio`` to this value
        over ``demo_ratio_decay_steps`` env steps (counted from the transitions added)
    :param demo_ratio_decay_steps: length of the linear schedule, in env steps
    :param n_steps: n-step returns on both parts (1: plain one-step targets)
    :param gamma: discount of the n-step returns; required when ``n_steps > 1`` (the
        algorithm's ``gamma``), unused otherwise
    :param prioritized: sample by priority (DDPGfD's prioritised replay with a demonstration
        bonus, :mod:`sb3_demos.buffers.priorities`; needs :class:`~sb3_demos.DemoBufferCallback`,
        which hands the buffer the model whose TD errors set the priorities). With a number as
        ``demo_ratio`` the share stays fixed and priorities act within each part; with
        ``demo_ratio=None`` both parts are one prioritised pool and the demonstrations' share
        follows their priorities (logged as ``train/demo_ratio``)
    :param priority_alpha: priority exponent (0: uniform)
    :param priority_eps: added to every ``|delta|``
    :param priority_eps_demo: added to the demonstrations' priorities on top
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        demos: str | Path | dict[str, Any] | DemoDataset | None = None,
        demo_ratio: float | None = 0.5,
        demo_ratio_end: float | None = None,
        demo_ratio_decay_steps: int = 0,
        n_steps: int = 1,
        gamma: float | None = None,
        prioritized: bool = False,
        priority_alpha: float = 0.6,
        priority_eps: float = 1e-3,
        priority_eps_demo: float = 0.1,
    ) -> None:
        if not isinstance(observation_space, FLAT_SPACES):
            raise TypeError(
                f"DemoReplayBuffer supports Box, Discrete, MultiDiscrete and MultiBinary observations, got {observation_space}"
            )
        if not isinstance(action_space, FLAT_SPACES):
            raise TypeError(
                f"DemoReplayBuffer supports Box, Discrete, MultiDiscrete and MultiBinary actions, got {action_space}"
            )
        if optimize_memory_usage:
            raise ValueError("DemoReplayBuffer does not support `optimize_memory_usage=True`")
        if demos is None:
            raise ValueError("DemoReplayBuffer needs `demos`: a .npz path or a recipe dict")
        if not isinstance(prioritized, bool):
            raise TypeError(f"`prioritized` must be a bool, got {prioritized!r}")
        if demo_ratio is None and not prioritized:
            raise ValueError("`demo_ratio=None` (the share set by priorities) needs `prioritized=True`")
        if demo_ratio is not None:
            check_ratio("demo_ratio", demo_ratio)
        elif demo_ratio_end is not None:
            raise ValueError("`demo_ratio_end` needs a number as `demo_ratio`")
        check_priority_settings(priority_alpha, priority_eps, priority_eps_demo)
        if demo_ratio_end is not None:
            check_ratio("demo_ratio_end", demo_ratio_end)
        if not isinstance(demo_ratio_decay_steps, int) or demo_ratio_decay_steps < 0:
            raise ValueError(f"`demo_ratio_decay_steps` must be an integer >= 0, got {demo_ratio_decay_steps!r}")
        if demo_ratio_end is not None and demo_ratio_decay_steps == 0:
            raise ValueError("`demo_ratio_end` needs `demo_ratio_decay_steps` > 0")
        if not isinstance(n_steps, int) or n_steps < 1:
            raise ValueError(f"`n_steps` must be an integer >= 1, got {n_steps!r}")
        if n_steps > 1 and (gamma is None or not 0 <= gamma <= 1):
            raise ValueError("`gamma` in [0, 1] is required with `n_steps` > 1: pass the algorithm's gamma")
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device=device,
            n_envs=n_envs,
            optimize_memory_usage=False,
            handle_timeout_termination=handle_timeout_termination,
        )
        self.demos_spec = demos
        self.demo_ratio = None if demo_ratio is None else float(demo_ratio)
        self.prioritized = prioritized
        self.priority_settings = (float(priority_alpha), float(priority_eps), float(priority_eps_demo))
        self.priorities: Priorities | None = None
        self._priority_model: BaseAlgorithm | None = None
        self._last_batch: tuple[np.ndarray, np.ndarray, int, ReplayBufferSamples, np.ndarray] | None = None
        self.demo_ratio_end = None if demo_ratio_end is None else float(demo_ratio_end)
        self.demo_ratio_decay_steps = demo_ratio_decay_steps
        self.n_steps = n_steps
        self.gamma = gamma
        self.n_added = 0  # env steps added to the online part
        self.n_demos = 0
        self.demo_metadata: dict[str, Any] = {}
        self._demos_loaded = False
        self.last_n_demo_samples = 0
        self.last_demo_share = 0.0

    # -- demonstrations ----------------------------------------------------------------------
    def load_demos(self, env: VecEnv | None = None) -> None:
        """Load (or collect) the demonstrations now; idempotent.

        They are appended as rows ``buffer_size:`` of SB3's own storage arrays (the same
        transition in every env column), which SB3's FIFO writes never reach; one index then
        gathers a mixed batch.

        :param env: the training env; on a :class:`~sb3_demos.ResidualActionWrapper` env
            the demonstrations' absolute actions are converted to residual actions
            (:func:`sb3_demos.demos_for_env`). :class:`sb3_demos.DemoBufferCallback`
            passes it; without it, the first ``add`` from a residual env raises ``ValueError``.
        """
        if self._demos_loaded:
            return
        dataset = demos_for_env(load_demos(self.demos_spec), env)
        dataset.check_spaces(self.observation_space, self.action_space)
        if not isinstance(dataset.observations, np.ndarray) or not isinstance(dataset.next_observations, np.ndarray):
            raise TypeError("DemoReplayBuffer needs demonstrations with array observations, got Dict observations")
        scaled_actions, timeouts = buffer_actions_and_timeouts(dataset, self.action_space, self.handle_timeout_termination)
        demo_part = {
            "observations": dataset.observations.reshape(-1, *self.obs_shape),
            "next_observations": dataset.next_observations.reshape(-1, *self.obs_shape),
            "actions": scaled_actions,
            "rewards": dataset.rewards,
            "dones": dataset.terminated | dataset.truncated,
            "timeouts": timeouts,
        }
        for name, values in demo_part.items():
            online = getattr(self, name)[: self.buffer_size]
            demo = np.broadcast_to(values.astype(online.dtype)[:, None], (len(dataset), *online.shape[1:]))
            setattr(self, name, np.concatenate((online, demo)))
        self.n_demos = len(dataset)
        self.demo_metadata = dataset.metadata
        self._demos_loaded = True
        if self.prioritized:
            self.priorities = Priorities(self.buffer_size, self.n_envs, self.n_demos, *self.priority_settings)

    def set_priority_model(self, model: BaseAlgorithm) -> None:
        """The model whose TD errors set the priorities (``prioritized``; ``DemoBufferCallback`` calls it).

        :param model: DDPG, TD3, SAC or TQC
        """
        check_priority_model(model)
        self._priority_model = model

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_priority_model"] = None  # the model is saved on its own; the callback attaches it again
        state["_last_batch"] = None
        return state

    def demo_part(self, name: str) -> np.ndarray:
        """The stored demonstrations of one field (``observations``, ``actions``, ...), env column 0.

        :param name: a storage field of SB3's ``ReplayBuffer``
        :return: a view of the demonstration rows
        """
        return getattr(self, name)[self.buffer_size : self.buffer_size + self.n_demos, 0]

    def current_demo_ratio(self) -> float:
        """The demo share of the next batch (after the decay schedule, if any).

        :return: a ratio in [0, 1] (``demo_ratio=None``: the share in the last batch)
        """
        if self.demo_ratio is None:
            return self.last_demo_share
        if self.demo_ratio_end is None:
            return self.demo_ratio
        progress = min(1.0, self.n_added / self.demo_ratio_decay_steps)
        return self.demo_ratio + progress * (self.demo_ratio_end - self.demo_ratio)

    # -- SB3 buffer interface ----------------------------------------------------------------
    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        self.load_demos()
        if self.n_added == 0 and "residual" not in self.demo_metadata and any("residual_action" in i for i in infos):
            raise ValueError(
                "the env is wrapped in ResidualActionWrapper, but the demonstrations hold absolute actions: add "
                "sb3_demos.DemoBufferCallback to the callbacks (it converts them to residual actions) or call "
                "buffer.load_demos(env) before training"
            )
        super().add(obs, next_obs, action, reward, done, infos)
        self.n_added += self.n_envs
        if self.priorities is not None:
            self.priorities.added((self.pos - 1) % self.buffer_size)

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> ReplayBufferSamples:
        self.load_demos()
        online_size = self.buffer_size if self.full else self.pos
        if self.priorities is not None:
            return self._prioritized_sample(batch_size, online_size, env)
        n_demo = batch_size if online_size == 0 else round(self.current_demo_ratio() * batch_size)
        if n_demo > 0 and self.n_demos == 0:
            raise ValueError("the demonstration part is empty")
        self.last_n_demo_samples = n_demo
        self.last_demo_share = n_demo / batch_size
        n_online = batch_size - n_demo
        # uniform rows of both parts from one draw of the global generator (seeded by SB3);
        # cheaper than two np.random.randint calls, which dominate the cost of a small batch
        uniform = np.random.random(batch_size)
        uniform[:n_online] *= online_size
        uniform[n_online:] *= self.n_demos
        rows = uniform.astype(np.int64)
        rows[n_online:] += self.buffer_size
        if self.n_steps == 1:
            return self._get_samples(rows, env=env)  # SB3's own one-step gather
        return self._get_n_step_samples(rows, n_online, env)

    def _prioritized_sample(self, batch_size: int, online_size: int, env: VecNormalize | None) -> ReplayBufferSamples:
        """Update the last batch's priorities from its TD errors, then draw a batch by priority."""
        priorities = cast(Priorities, self.priorities)
        if self._priority_model is None:
            raise ValueError(
                "a prioritized DemoReplayBuffer needs the model's TD errors: add sb3_demos.DemoBufferCallback "
                "to the callbacks (or call buffer.set_priority_model(model))"
            )
        if self._last_batch is not None:
            rows, cols, n_online, samples, writes = self._last_batch
            errors = td_errors(self._priority_model, samples)
            priorities.update(rows, cols, n_online, errors, self.buffer_size, writes)
        fixed = None
        if self.demo_ratio is not None:
            fixed = batch_size if online_size == 0 else round(self.current_demo_ratio() * batch_size)
        rows, cols, n_online = priorities.sample(batch_size, online_size, fixed)
        rows[n_online:] += self.buffer_size
        self.last_n_demo_samples = batch_size - n_online
        self.last_demo_share = self.last_n_demo_samples / batch_size
        if self.n_steps == 1:
            samples = self._gather(rows, cols, env)
        else:
            samples = self._get_n_step_samples(rows, n_online, env, cols=cols)
        self._last_batch = (rows, cols, n_online, samples, priorities.writes[rows[:n_online]].copy())
        return samples

    def _gather(self, rows: np.ndarray, cols: np.ndarray, env: VecNormalize | None) -> ReplayBufferSamples:
        """SB3's one-step ``_get_samples`` with given env columns."""
        dones = self.dones[rows, cols] * (1 - self.timeouts[rows, cols])
        data = (
            self._normalize_obs(self.observations[rows, cols, :], env),  # type: ignore[arg-type]
            self.actions[rows, cols, :],
            self._normalize_obs(self.next_observations[rows, cols, :], env),  # type: ignore[arg-type]
            dones.reshape(-1, 1),
            self._normalize_reward(self.rewards[rows, cols].reshape(-1, 1), env),
        )
        return ReplayBufferSamples(*tuple(map(self.to_torch, data)))  # type: ignore[arg-type]

    def _get_n_step_samples(
        self, rows: np.ndarray, n_online: int, env: VecNormalize | None, cols: np.ndarray | None = None
    ) -> ReplayBufferSamples:
        """n-step returns, as SB3's ``NStepReplayBuffer`` computes them, on both parts.

        Online windows wrap around the FIFO and stop at the newest transition; demonstration
        windows stop at their episode's end, which always lies inside the demo rows.
        """
        gamma = float(self.gamma or 0.0)  # set (checked in __init__) whenever n_steps > 1
        if cols is None:
            cols = np.random.randint(0, self.n_envs, size=len(rows))
        steps = np.arange(self.n_steps)
        window = rows[:, None] + steps
        window[:n_online] %= self.buffer_size
        window[n_online:] = np.minimum(window[n_online:], self.buffer_size + self.n_demos - 1)
        done_seq = self.dones[window, cols[:, None]].astype(bool)
        timeout_seq = self.timeouts[window, cols[:, None]].astype(bool)
        newest = (self.pos - 1) % self.buffer_size
        timeout_seq[:n_online] |= (window[:n_online] == newest) & ~done_seq[:n_online]
        ends = done_seq | timeout_seq
        last = np.where(ends.any(axis=1), ends.argmax(axis=1), self.n_steps - 1)
        mask = steps[None, :] <= last[:, None]
        rewards = self._normalize_reward(self.rewards[window, cols[:, None]], env)
        returns = (rewards * (gamma**steps)[None, :] * mask).sum(axis=1, keepdims=True)
        index = np.arange(len(rows))
        last_rows = window[index, last]
        final_dones = done_seq[index, last] & ~timeout_seq[index, last]
        return ReplayBufferSamples(
            observations=self.to_torch(self._normalize_obs(self.observations[rows, cols], env)),  # type: ignore[arg-type]
            actions=self.to_torch(self.actions[rows, cols]),
            next_observations=self.to_torch(self._normalize_obs(self.next_observations[last_rows, cols], env)),  # type: ignore[arg-type]
            dones=self.to_torch(final_dones[:, None].astype(np.float32)),
            rewards=self.to_torch(returns.astype(np.float32)),
            discounts=self.to_torch((gamma ** (last[:, None] + 1)).astype(np.float32)),
        )
