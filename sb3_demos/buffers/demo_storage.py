"""The demonstration part of ``DemoReplayBuffer``: stored once, in the env's dtypes, next observations shared.

One row per demonstration transition, whatever the number of envs (the online part has a column
per env; the demonstrations do not). Observations keep the observation space's dtype (uint8 images
stay uint8, integer observations integers); actions are stored as SB3's buffer stores the agent's.
A transition's next observation is, inside an episode, the next transition's observation: it is
stored once, as that row's observation, and only the next observations that no later row holds (an
episode's last one, or any that differs from the following row's observation) are kept beside
them, so the demonstrations cost one observation per transition plus one per episode.

:class:`TwoPartSampling` gathers batches from SB3's online arrays and a :class:`DemoStorage`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np
import torch as th
from stable_baselines3.common.type_aliases import DictReplayBufferSamples, ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from sb3_demos.data.demos import join_observations, take_rows


def _equal_rows(a: Any, b: Any) -> np.ndarray:
    """Row-wise equality of two arrays, or of dicts of arrays (every key equal)."""
    if isinstance(a, dict):
        return np.logical_and.reduce([_equal_rows(a[key], b[key]) for key in a])
    return (a.reshape(len(a), -1) == b.reshape(len(b), -1)).all(axis=1)


def nbytes(values: Any) -> int:
    """Bytes of an array or of a dict of arrays."""
    if isinstance(values, dict):
        return sum(value.nbytes for value in values.values())
    return int(values.nbytes)


class DemoStorage:
    """Demonstration transitions for sampling by row (see the module docstring).

    :param observations: one observation per transition (an array, or a dict of arrays), already
        in the buffer's shapes and dtypes
    :param next_observations: the same for the next observations
    :param actions: ``(n, action_dim)`` in the buffer's dtype
    :param rewards: ``(n,)`` float32
    :param dones: ``(n,)`` float32, 1 where an episode ended (terminated or truncated)
    :param timeouts: ``(n,)`` float32, 1 where it ended by a time limit (bootstrapped)
    """

    def __init__(
        self,
        observations: Any,
        next_observations: Any,
        actions: np.ndarray,
        rewards: np.ndarray,
        dones: np.ndarray,
        timeouts: np.ndarray,
    ) -> None:
        n = len(actions)
        shared = np.zeros(n, dtype=bool)
        if n > 1:  # row i's next observation is row i + 1's observation
            shared[:-1] = _equal_rows(take_rows(next_observations, np.arange(n - 1)), take_rows(observations, np.arange(1, n)))
        own = np.flatnonzero(~shared)
        #: observations, then the next observations no row holds
        self.frames: Any = join_observations([observations, take_rows(next_observations, own)])
        #: row of :attr:`frames` that holds each transition's next observation
        self.next_rows = np.arange(1, n + 1, dtype=np.int64)
        self.next_rows[own] = n + np.arange(len(own))
        self.actions = actions
        self.rewards = rewards
        self.dones = dones
        self.timeouts = timeouts

    def __len__(self) -> int:
        return len(self.actions)

    def get(self, name: str, rows: np.ndarray) -> Any:
        """One field (``observations``, ``next_observations``, ``actions``, ...) of the given rows.

        :param name: a storage field of SB3's ``ReplayBuffer``
        :param rows: demonstration indices, any shape
        :return: the values, ``rows.shape`` first
        """
        if name == "observations":
            return take_rows(self.frames, rows)
        if name == "next_observations":
            return take_rows(self.frames, self.next_rows[rows])
        return getattr(self, name)[rows]

    def nbytes(self) -> int:
        """Bytes held (observations once, the unshared next observations, actions, rewards, ends)."""
        arrays = (self.next_rows, self.actions, self.rewards, self.dones, self.timeouts)
        return nbytes(self.frames) + sum(int(a.nbytes) for a in arrays)


def _index(values: Any, rows: np.ndarray, cols: np.ndarray) -> Any:
    """``values[rows, cols]`` of an array, or of every entry of a dict of them."""
    if isinstance(values, dict):
        return {key: value[rows, cols] for key, value in values.items()}
    return values[rows, cols]


class TwoPartSampling:
    """Batches from SB3's online arrays (rows ``< buffer_size``) and a :class:`DemoStorage` (rows ``buffer_size + j``).

    A mixin of ``DemoReplayBuffer`` (before SB3's ``ReplayBuffer`` in its bases): every batch
    lists its online rows first, then its demonstrations.
    """

    buffer_size: int
    pos: int
    n_demos: int
    n_envs: int
    optimize_memory_usage: bool
    observations: Any
    next_observations: Any
    actions: np.ndarray
    rewards: np.ndarray
    dones: np.ndarray
    timeouts: np.ndarray
    demo_storage: DemoStorage | None

    if TYPE_CHECKING:  # SB3's BaseBuffer provides them (it follows this mixin in the bases)

        def to_torch(self, array: np.ndarray, copy: bool = True) -> th.Tensor: ...

        def _normalize_obs(self, obs: Any, env: VecNormalize | None = None) -> Any: ...

        def _normalize_reward(self, reward: np.ndarray, env: VecNormalize | None = None) -> np.ndarray: ...

    def _take(self, name: str, rows: np.ndarray, cols: np.ndarray, n_online: int) -> Any:
        """One field of a batch whose first ``n_online`` rows (axis 0) are online and the rest demonstrations.

        :param name: a storage field of SB3's ``ReplayBuffer``
        :param rows: storage rows (demonstrations at ``buffer_size + j``), any shape
        :param cols: env columns of the online rows, broadcastable to ``rows``
        :param n_online: how many entries along axis 0 are online
        :return: the values, ``rows.shape`` first
        """
        online_rows = rows[:n_online]
        online_cols = (cols if cols.shape == rows.shape else np.broadcast_to(cols, rows.shape))[:n_online]
        if name == "next_observations" and self.optimize_memory_usage:  # SB3's: the following row's observation
            online = _index(self.observations, (online_rows + 1) % self.buffer_size, online_cols)
        else:
            online = _index(getattr(self, name), online_rows, online_cols)
        if n_online == len(rows):
            return online
        demo = cast(DemoStorage, self.demo_storage).get(name, rows[n_online:] - self.buffer_size)
        return demo if n_online == 0 else join_observations([online, demo])

    def _samples(self, observations: Any, next_observations: Any, **fields: th.Tensor | None) -> Any:
        """A ``ReplayBufferSamples`` (``DictReplayBufferSamples`` for Dict observations) from NumPy observations."""
        if isinstance(observations, dict):
            return DictReplayBufferSamples(
                observations={key: self.to_torch(value) for key, value in observations.items()},
                next_observations={key: self.to_torch(value) for key, value in next_observations.items()},
                **fields,  # type: ignore[arg-type]
            )
        return ReplayBufferSamples(
            observations=self.to_torch(observations),
            next_observations=self.to_torch(next_observations),
            **fields,  # type: ignore[arg-type]
        )

    def _gather(self, rows: np.ndarray, cols: np.ndarray, n_online: int, env: VecNormalize | None) -> ReplayBufferSamples:
        """SB3's one-step ``_get_samples`` with given env columns, on both parts."""
        if isinstance(self.observations, dict) or self.optimize_memory_usage or n_online in (0, len(rows)):
            take = self._take
            observations = take("observations", rows, cols, n_online)
            next_observations = take("next_observations", rows, cols, n_online)
            actions, rewards = take("actions", rows, cols, n_online), take("rewards", rows, cols, n_online)
            dones = take("dones", rows, cols, n_online) * (1 - take("timeouts", rows, cols, n_online))
        else:  # the common case, written out: each field is two np.take into one output array
            storage = cast(DemoStorage, self.demo_storage)
            flat = rows[:n_online] * self.n_envs + cols[:n_online]  # online (row, column) as a row of the flattened arrays
            demo_rows = rows[n_online:] - self.buffer_size

            def both(online: np.ndarray, demo: np.ndarray, demo_index: np.ndarray) -> np.ndarray:
                out = np.empty((len(rows), *online.shape[2:]), dtype=online.dtype)
                np.take(online.reshape(-1, *online.shape[2:]), flat, axis=0, out=out[:n_online])
                np.take(demo, demo_index, axis=0, out=out[n_online:])
                return out

            observations = both(self.observations, storage.frames, demo_rows)
            next_observations = both(self.next_observations, storage.frames, storage.next_rows[demo_rows])
            actions = both(self.actions, storage.actions, demo_rows)
            rewards = both(self.rewards, storage.rewards, demo_rows)
            dones = both(self.dones, storage.dones, demo_rows) * (1 - both(self.timeouts, storage.timeouts, demo_rows))
        return self._samples(
            self._normalize_obs(observations, env),
            self._normalize_obs(next_observations, env),
            actions=self.to_torch(actions),
            dones=self.to_torch(dones.reshape(-1, 1)),
            rewards=self.to_torch(self._normalize_reward(rewards.reshape(-1, 1), env)),
        )

    def n_step_samples(
        self,
        rows: np.ndarray,
        cols: np.ndarray,
        n_online: int,
        n_steps: int,
        gamma: float,
        env: VecNormalize | None = None,
    ) -> ReplayBufferSamples:
        """n-step returns of given transitions, as SB3's ``NStepReplayBuffer`` computes them, on both parts.

        Online windows wrap around the FIFO and stop at the newest transition; demonstration
        windows stop at their episode's end, which always lies inside the demo rows.

        :param rows: storage rows (online first, then demonstrations at ``buffer_size + j``)
        :param cols: env columns
        :param n_online: how many of the first rows are online
        :param n_steps: the horizon (1: one-step targets)
        :param gamma: the discount
        :param env: the ``VecNormalize`` env whose statistics normalise the batch, if any
        :return: the batch; ``discounts`` holds ``gamma ** k`` for the ``k`` steps summed
        """
        steps = np.arange(n_steps)
        window = rows[:, None] + steps
        window[:n_online] %= self.buffer_size
        window[n_online:] = np.minimum(window[n_online:], self.buffer_size + self.n_demos - 1)
        window_cols = cols[:, None]
        done_seq = self._take("dones", window, window_cols, n_online).astype(bool)
        timeout_seq = self._take("timeouts", window, window_cols, n_online).astype(bool)
        newest = (self.pos - 1) % self.buffer_size
        timeout_seq[:n_online] |= (window[:n_online] == newest) & ~done_seq[:n_online]
        ends = done_seq | timeout_seq
        last = np.where(ends.any(axis=1), ends.argmax(axis=1), n_steps - 1)
        mask = steps[None, :] <= last[:, None]
        rewards = self._normalize_reward(self._take("rewards", window, window_cols, n_online), env)
        returns = (rewards * (gamma**steps)[None, :] * mask).sum(axis=1, keepdims=True)
        index = np.arange(len(rows))
        last_rows = window[index, last]
        final_dones = done_seq[index, last] & ~timeout_seq[index, last]
        return self._samples(
            self._normalize_obs(self._take("observations", rows, cols, n_online), env),
            self._normalize_obs(self._take("next_observations", last_rows, cols, n_online), env),
            actions=self.to_torch(self._take("actions", rows, cols, n_online)),
            dones=self.to_torch(final_dones[:, None].astype(np.float32)),
            rewards=self.to_torch(returns.astype(np.float32)),
            discounts=self.to_torch((gamma ** (last[:, None] + 1)).astype(np.float32)),
        )
