"""DDPGfD-style replay buffer: demonstrations kept for the whole run, mixed into every batch."""

from __future__ import annotations

from pathlib import Path
from typing import Any, cast

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from sb3_demos.arguments import check_ratio
from sb3_demos.data.recipes import load_demos
from sb3_demos.data.demos import DemoDataset, buffer_actions_and_timeouts
from sb3_demos.data.env_layout import demos_for_space
from sb3_demos.buffers.demo_storage import DemoStorage, TwoPartSampling
from sb3_demos.buffers.priorities import Priorities, check_priority_model, check_priority_settings, td_errors
from sb3_demos.policies.residual_wrapper import demos_for_env


#: the observation and action spaces SB3's ``ReplayBuffer`` stores as arrays (and this buffer takes)
FLAT_SPACES = (spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary)
#: the storage fields of SB3's ``ReplayBuffer``
FIELDS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _check_spaces(observation_space: spaces.Space, action_space: spaces.Space, optimize_memory_usage: bool) -> None:
    """``TypeError`` / ``ValueError`` for spaces ``DemoReplayBuffer`` does not store."""
    if isinstance(observation_space, spaces.Dict):
        nested = [key for key, space in observation_space.spaces.items() if not isinstance(space, FLAT_SPACES)]
        if nested:
            raise TypeError(
                f"DemoReplayBuffer supports Dict observations of flat spaces; {nested} are not: {observation_space}"
            )
        if optimize_memory_usage:
            raise ValueError(
                "`optimize_memory_usage=True` is not supported with Dict observations (nor by SB3's DictReplayBuffer)"
            )
    elif not isinstance(observation_space, FLAT_SPACES):
        raise TypeError(
            "DemoReplayBuffer supports Box, Discrete, MultiDiscrete, MultiBinary and Dict observations, "
            f"got {observation_space}"
        )
    if not isinstance(action_space, FLAT_SPACES):
        raise TypeError(f"DemoReplayBuffer supports Box, Discrete, MultiDiscrete and MultiBinary actions, got {action_space}")


class DemoReplayBuffer(TwoPartSampling, ReplayBuffer):
    """Replay buffer with a separate, permanent demonstration part (DDPGfD; prioritised replay as an option).

    The online part is SB3's FIFO storage, unchanged (``optimize_memory_usage`` included). The
    demonstrations live in arrays of their own that are never overwritten, stored once whatever
    ``n_envs`` (:class:`~sb3_demos.buffers.demo_storage.DemoStorage`: one observation per
    transition, in the observation space's dtype). Dict observations (SB3's ``DictReplayBuffer``
    case, goal-conditioned or not) make it a :class:`DemoDictReplayBuffer`, a subclass of both.

    Every batch of size ``B`` holds exactly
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
    :param observation_space: observation space (Box, Discrete, MultiDiscrete, MultiBinary, or a Dict of them)
    :param action_space: action space (Box, Discrete, MultiDiscrete or MultiBinary)
    :param device: PyTorch device
    :param n_envs: number of parallel environments
    :param optimize_memory_usage: SB3's memory-efficient online part (next observations read from
        the following row; needs ``handle_timeout_termination=False``, as in SB3; not with Dict
        observations or ``prioritized``)
    :param handle_timeout_termination: treat time-limit ends as non-terminal, as SB3 does
    :param demos: a ``.npz`` path, ``minari:<dataset_id>``, a recipe dict (see :class:`sb3_demos.DemoRecipe`:
        collected and cached when the file is missing), or a :class:`~sb3_demos.DemoDataset`
    :param demo_ratio: fraction of every batch drawn from the demonstrations, in [0, 1]; ``None``:
        no fixed share, both parts are one pool (every stored transition, demonstration or online,
        equally likely: the demonstrations' natural share, as in a replay they are preloaded into;
        with ``prioritized``, by priority)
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

    def __new__(cls, *args: Any, **kwargs: Any) -> DemoReplayBuffer:
        """Dict observation spaces make a :class:`DemoDictReplayBuffer` (as SB3 picks ``DictReplayBuffer``)."""
        observation_space = args[1] if len(args) > 1 else kwargs.get("observation_space")
        if cls is DemoReplayBuffer and isinstance(observation_space, spaces.Dict):
            cls = DemoDictReplayBuffer
        return super().__new__(cls)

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
        _check_spaces(observation_space, action_space, optimize_memory_usage)
        if optimize_memory_usage and prioritized:
            raise ValueError("`optimize_memory_usage=True` is not supported with `prioritized=True`")
        if demos is None:
            raise ValueError("DemoReplayBuffer needs `demos`: a .npz path or a recipe dict")
        if not isinstance(prioritized, bool):
            raise TypeError(f"`prioritized` must be a bool, got {prioritized!r}")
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
            optimize_memory_usage=optimize_memory_usage,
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
        self.demo_storage: DemoStorage | None = None
        self.demo_metadata: dict[str, Any] = {}
        self._demos_loaded = False
        self.last_n_demo_samples = 0
        self.last_demo_share = 0.0
        #: storage rows, env columns and number of online rows of the last batch (for losses on
        #: the same transitions, e.g. :class:`~sb3_demos.DQfDCallback`'s); not pickled
        self.last_batch_indices: tuple[np.ndarray, np.ndarray, int] | None = None

    # -- demonstrations ----------------------------------------------------------------------
    def load_demos(self, env: VecEnv | None = None) -> None:
        """Load (or collect) the demonstrations now; idempotent.

        They are kept apart from SB3's arrays (:attr:`demo_storage`), addressed as the rows
        ``buffer_size + j`` of a batch, which SB3's FIFO rows never reach.

        :param env: the training env; on a :class:`~sb3_demos.ResidualActionWrapper` env
            the demonstrations' absolute actions are converted to residual actions
            (:func:`sb3_demos.demos_for_env`). :class:`sb3_demos.DemoBufferCallback`
            passes it; without it, the first ``add`` from a residual env raises ``ValueError``.
        """
        if self._demos_loaded:
            return
        dataset = demos_for_env(load_demos(self.demos_spec), env)
        if env is None:  # no env to read the wrappers from: channel-last images transposed by the spaces alone
            dataset = demos_for_space(dataset, self.observation_space)
        try:
            dataset.check_spaces(self.observation_space, self.action_space)
        except ValueError as error:
            if env is None and "observations have shape" in str(error):
                raise ValueError(
                    f"{error} (behind VecFrameStack, add sb3_demos.DemoBufferCallback to the callbacks: it lays the "
                    "demonstrations out as the wrapped env shows them)"
                ) from None
            raise
        scaled_actions, timeouts = buffer_actions_and_timeouts(dataset, self.action_space, self.handle_timeout_termination)
        self.demo_storage = DemoStorage(
            observations=self._as_stored(dataset.observations),
            next_observations=self._as_stored(dataset.next_observations),
            actions=scaled_actions.reshape(len(dataset), self.action_dim).astype(self.actions.dtype),
            rewards=dataset.rewards.astype(np.float32),
            dones=(dataset.terminated | dataset.truncated).astype(np.float32),
            timeouts=timeouts.astype(np.float32),
        )
        self.n_demos = len(dataset)
        self.demo_metadata = dataset.metadata
        self._demos_loaded = True
        if self.prioritized:
            self.priorities = Priorities(self.buffer_size, self.n_envs, self.n_demos, *self.priority_settings)

    def _as_stored(self, observations: Any) -> Any:
        """Demonstration observations in the online part's shapes and dtypes (one row per transition)."""
        if isinstance(self.observations, dict):
            if not isinstance(observations, dict):
                raise TypeError(f"the env has Dict observations, the demonstrations {type(observations).__name__} ones")
            shapes = cast(dict[str, tuple[int, ...]], self.obs_shape)
            return {
                key: np.asarray(observations[key]).reshape(-1, *shapes[key]).astype(store.dtype)
                for key, store in self.observations.items()
            }
        if isinstance(observations, dict):
            raise TypeError("DemoReplayBuffer of array observations got demonstrations with Dict observations")
        return np.asarray(observations).reshape(-1, *cast(tuple[int, ...], self.obs_shape)).astype(self.observations.dtype)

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
        state["last_batch_indices"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        if "demo_storage" not in state:  # pickled by sb3-demos <= 0.2.0: demonstrations as rows buffer_size: of SB3's arrays
            size, n = state["buffer_size"], state.get("n_demos", 0)
            storage = None
            if state.get("_demos_loaded"):
                storage = DemoStorage(**{name: state[name][size : size + n, 0] for name in FIELDS})
            for name in FIELDS:
                if isinstance(state.get(name), np.ndarray):
                    state[name] = state[name][:size].copy()
            state["demo_storage"] = storage
            state.setdefault("last_batch_indices", None)
        self.__dict__.update(state)

    def demo_part(self, name: str) -> np.ndarray:
        """The stored demonstrations of one field (``observations``, ``actions``, ...).

        :param name: a storage field of SB3's ``ReplayBuffer``
        :return: one row per demonstration transition (a dict of arrays for Dict observations)
        """
        self.load_demos()
        return cast(DemoStorage, self.demo_storage).get(name, np.arange(self.n_demos))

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
        if online_size == 0:
            n_demo = batch_size
        elif self.demo_ratio is None:  # one uniform pool: the batch's demo count is binomial in their share
            n_demo = int(np.random.binomial(batch_size, self.n_demos / (self.n_demos + online_size * self.n_envs)))
        else:
            n_demo = round(self.current_demo_ratio() * batch_size)
        if n_demo > 0 and self.n_demos == 0:
            raise ValueError("the demonstration part is empty")
        self.last_n_demo_samples = n_demo
        self.last_demo_share = n_demo / batch_size
        n_online = batch_size - n_demo
        # uniform rows of both parts from one draw of the global generator (seeded by SB3);
        # cheaper than two np.random.randint calls, which dominate the cost of a small batch
        uniform = np.random.random(batch_size)
        # optimize_memory_usage: once full, row `pos` is the oldest transition, whose observation the
        # newest next observation overwrote (SB3 skips it the same way)
        skip_oldest = self.optimize_memory_usage and self.full
        uniform[:n_online] *= online_size - 1 if skip_oldest else online_size
        uniform[n_online:] *= self.n_demos
        rows = uniform.astype(np.int64)
        if skip_oldest:
            rows[:n_online] = (rows[:n_online] + 1 + self.pos) % self.buffer_size
        rows[n_online:] += self.buffer_size
        # env columns as SB3's ``_get_samples`` draws them (the same call), kept with the rows
        cols = np.random.randint(0, high=self.n_envs, size=(batch_size,))
        self.last_batch_indices = (rows, cols, n_online)
        return self._batch(rows, cols, n_online, env)

    def _get_samples(self, batch_inds: np.ndarray, env: VecNormalize | None = None) -> ReplayBufferSamples:  # type: ignore[override]
        """SB3's gather of given online rows (random env columns), with n-step returns when ``n_steps > 1``.

        :param batch_inds: online rows
        :param env: the ``VecNormalize`` env whose statistics normalise the batch, if any
        :return: the batch
        """
        rows = np.asarray(batch_inds, dtype=np.int64)
        cols = np.random.randint(0, high=self.n_envs, size=(len(rows),))
        return self._batch(rows, cols, len(rows), env)

    def sample_demos(self, batch_size: int, env: VecNormalize | None = None) -> ReplayBufferSamples:
        """A batch of demonstrations only (uniform, with replacement), with the buffer's ``n_steps``.

        For training on the demonstrations before any interaction (DQfD's pre-training);
        :attr:`last_batch_indices` describes it afterwards.

        :param batch_size: transitions in the batch
        :param env: the ``VecNormalize`` env whose statistics normalise the batch, if any
        :return: the batch
        """
        self.load_demos()
        if self.n_demos == 0:
            raise ValueError("the demonstration part is empty")
        rows = self.buffer_size + np.random.randint(0, self.n_demos, size=batch_size)
        cols = np.zeros(batch_size, dtype=np.int64)
        self.last_batch_indices = (rows, cols, 0)
        return self._batch(rows, cols, 0, env)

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
        samples = self._batch(rows, cols, n_online, env)
        self._last_batch = (rows, cols, n_online, samples, priorities.writes[rows[:n_online]].copy())
        self.last_batch_indices = (rows, cols, n_online)
        return samples

    def _batch(self, rows: np.ndarray, cols: np.ndarray, n_online: int, env: VecNormalize | None) -> ReplayBufferSamples:
        """The batch of given rows and env columns, one-step or n-step.

        SB3's one-step gather, or n-step returns with the buffer's own ``n_steps`` and ``gamma``
        (checked in ``__init__`` whenever ``n_steps > 1``).
        """
        if self.n_steps == 1:
            return self._gather(rows, cols, n_online, env)
        return self.n_step_samples(rows, cols, n_online, self.n_steps, float(self.gamma or 0.0), env)


class DemoDictReplayBuffer(DemoReplayBuffer, DictReplayBuffer):  # type: ignore[misc]
    """:class:`DemoReplayBuffer` for Dict observations (SB3's ``DictReplayBuffer`` underneath).

    ``DemoReplayBuffer(...)`` returns one when the observation space is a Dict, so YAMLs name
    ``sb3_demos.DemoReplayBuffer`` for every space; the parameters are :class:`DemoReplayBuffer`'s.
    """
