"""HER with demonstrations (Nair et al., 2018): SB3's ``HerReplayBuffer`` plus a permanent demonstration part."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.type_aliases import DictReplayBufferSamples
from stable_baselines3.common.vec_env import VecEnv, VecNormalize
from stable_baselines3.her.goal_selection_strategy import GoalSelectionStrategy
from stable_baselines3.her.her_replay_buffer import HerReplayBuffer

from sb3_demos.arguments import check_ratio
from sb3_demos.data.recipes import load_demos
from sb3_demos.policies.residual_wrapper import ResidualActionWrapper
from sb3_demos.data.demos import DemoDataset, buffer_actions_and_timeouts

GOAL_KEYS = ("observation", "achieved_goal", "desired_goal")


class DemoHerReplayBuffer(HerReplayBuffer):
    """SB3's ``HerReplayBuffer`` for the agent's episodes, and demonstration episodes kept for the whole run.

    Every batch of size ``B`` holds exactly ``round(demo_ratio * B)`` demonstration transitions
    (last in the batch) and ``B - round(demo_ratio * B)`` online ones; the online ones are drawn and
    relabelled by ``HerReplayBuffer.sample`` itself, unchanged (same goals, same rewards, same
    random draws as a plain ``HerReplayBuffer`` given the same seed). Before the first online
    episode has ended (SB3's HER cannot sample then) every sample is a demonstration.

    With ``relabel_demos`` a fraction ``1 - 1 / (n_sampled_goal + 1)`` of the demonstration
    samples (the same fraction HER relabels online) gets a ``future`` goal: the achieved goal of
    a later step of the same demonstration episode, with the reward recomputed by the env's
    ``compute_reward``. Demonstrations are stored as the Box buffer stores them: observations
    raw (a ``VecNormalize`` env normalises them at sample time), Box actions scaled to [-1, 1] as
    SB3 scales agent actions (discrete ones as the integers), time-limit ends as timeouts. They
    are loaded lazily (first ``add`` or ``sample``, or :meth:`load_demos`), so ``Model.load`` and
    ``rl_zoo3.enjoy`` need no file, and are pickled with the buffer (``save_replay_buffer``,
    ``rl_zoo3.train -i``). The class name contains ``HerReplayBuffer``, which is how
    ``rl_zoo3.enjoy`` knows to pass it the env.

    :param buffer_size: capacity of the online part
    :param observation_space: Dict space with ``observation``, ``achieved_goal``, ``desired_goal``
    :param action_space: Box (stored scaled to [-1, 1]), Discrete, MultiDiscrete or MultiBinary (the integers)
    :param env: the training env (SB3 passes it to ``HerReplayBuffer`` subclasses)
    :param device: PyTorch device
    :param n_envs: number of parallel environments
    :param optimize_memory_usage: must be ``False``, as for ``HerReplayBuffer``
    :param handle_timeout_termination: treat time-limit ends as non-terminal
    :param n_sampled_goal: HER's virtual transitions per real one
    :param goal_selection_strategy: HER's strategy for the online part (``future``, ``final``, ``episode``)
    :param copy_info_dict: pass stored infos to ``compute_reward`` (online part; demos have none)
    :param demos: a ``.npz`` path, ``minari:<dataset_id>``, a recipe dict or a :class:`~sb3_demos.DemoDataset` with
        Dict observations of the same keys and shapes
    :param demo_ratio: fraction of every batch drawn from the demonstrations, in [0, 1]
    :param relabel_demos: relabel demonstration samples with ``future`` goals of their episode
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Dict,
        action_space: spaces.Space,
        env: VecEnv,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        n_sampled_goal: int = 4,
        goal_selection_strategy: GoalSelectionStrategy | str = "future",
        copy_info_dict: bool = False,
        demos: str | Path | dict[str, Any] | DemoDataset | None = None,
        demo_ratio: float = 0.5,
        relabel_demos: bool = False,
    ) -> None:
        if not isinstance(observation_space, spaces.Dict) or not set(GOAL_KEYS) <= set(observation_space.spaces):
            raise TypeError(
                f"DemoHerReplayBuffer needs a goal-conditioned env (Dict observations with keys {GOAL_KEYS}), "
                f"got {observation_space}"
            )
        if not isinstance(action_space, (spaces.Box, spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary)):
            raise TypeError(
                f"DemoHerReplayBuffer supports Box, Discrete, MultiDiscrete and MultiBinary action spaces, got {action_space}"
            )
        if demos is None:
            raise ValueError("DemoHerReplayBuffer needs `demos`: a .npz path or a recipe dict")
        check_ratio("demo_ratio", demo_ratio)
        if not isinstance(relabel_demos, bool):
            raise TypeError(f"`relabel_demos` must be a bool, got {relabel_demos!r}")
        if not isinstance(n_sampled_goal, int) or isinstance(n_sampled_goal, bool) or n_sampled_goal < 0:
            raise ValueError(f"`n_sampled_goal` must be an integer >= 0, got {n_sampled_goal!r}")
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            env,
            device=device,
            n_envs=n_envs,
            optimize_memory_usage=optimize_memory_usage,
            handle_timeout_termination=handle_timeout_termination,
            n_sampled_goal=n_sampled_goal,
            goal_selection_strategy=goal_selection_strategy,
            copy_info_dict=copy_info_dict,
        )
        self.demos_spec = demos
        self.demo_ratio = float(demo_ratio)
        self.relabel_demos = relabel_demos
        self.n_demos = 0
        self.demo_metadata: dict[str, Any] = {}
        self.last_n_demo_samples = 0
        self._demos_loaded = False

    # -- demonstrations ----------------------------------------------------------------------
    def load_demos(self, env: VecEnv | None = None) -> None:
        """Load (or collect) the demonstrations now; idempotent.

        :param env: the training env (default: the buffer's own); a
            :class:`~sb3_demos.ResidualActionWrapper` env is refused (HER relabelling changes the
            base action a residual is relative to)
        """
        if self._demos_loaded:
            return
        target = env if env is not None else self.env
        if target is not None and target.env_is_wrapped(ResidualActionWrapper)[0]:
            raise ValueError(
                "DemoHerReplayBuffer on a ResidualActionWrapper env: HER relabels goals, which changes the base action "
                "every stored residual action is relative to; use a plain buffer (DictReplayBuffer) with residual policies"
            )
        dataset = load_demos(self.demos_spec)
        dataset.check_spaces(self.observation_space, self.action_space)
        if not isinstance(dataset.observations, dict) or not isinstance(dataset.next_observations, dict):
            raise TypeError("DemoHerReplayBuffer needs demonstrations with Dict observations")
        actions, timeouts = buffer_actions_and_timeouts(dataset, self.action_space, self.handle_timeout_termination)  # type: ignore[arg-type]
        dtypes = {key: self.observations[key].dtype for key in self.observations}  # SB3's storage dtypes
        self.demo_observations = {key: dataset.observations[key].astype(dtypes[key]) for key in dtypes}
        self.demo_next_observations = {key: dataset.next_observations[key].astype(dtypes[key]) for key in dtypes}
        self.demo_actions = actions.reshape(len(dataset), self.action_dim).astype(self.actions.dtype)  # SB3's dtype
        self.demo_rewards = dataset.rewards.astype(np.float32)
        self.demo_dones = ((dataset.terminated | dataset.truncated) & ~timeouts).astype(np.float32)
        starts = np.flatnonzero(np.r_[True, np.diff(dataset.episode_ids) != 0])
        lengths = np.diff(np.r_[starts, len(dataset)])
        self.demo_episode_start = np.repeat(starts, lengths)
        self.demo_episode_end = self.demo_episode_start + np.repeat(lengths, lengths)
        self.n_demos = len(dataset)
        self.demo_metadata = dataset.metadata
        self._demos_loaded = True

    def current_demo_ratio(self) -> float:
        """The demo share of every batch.

        :return: ``demo_ratio``
        """
        return self.demo_ratio

    # -- SB3 buffer interface ----------------------------------------------------------------
    def add(  # type: ignore[override]
        self,
        obs: dict[str, np.ndarray],
        next_obs: dict[str, np.ndarray],
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        self.load_demos()
        super().add(obs, next_obs, action, reward, done, infos)

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> DictReplayBufferSamples:  # type: ignore[override]
        self.load_demos()
        online_ready = bool((self.ep_length > 0).any())
        n_demo = round(self.demo_ratio * batch_size) if online_ready else batch_size
        if n_demo > 0 and self.n_demos == 0:
            raise ValueError("the demonstration part is empty")
        self.last_n_demo_samples = n_demo
        parts = []
        if batch_size - n_demo > 0:
            parts.append(super().sample(batch_size - n_demo, env))  # SB3's HER, unchanged
        if n_demo > 0:
            parts.append(self._demo_samples(n_demo, env))
        if len(parts) == 1:
            return parts[0]
        online, demo = parts
        return DictReplayBufferSamples(
            observations={key: th.cat((online.observations[key], demo.observations[key])) for key in online.observations},
            actions=th.cat((online.actions, demo.actions)),
            next_observations={
                key: th.cat((online.next_observations[key], demo.next_observations[key])) for key in online.next_observations
            },
            dones=th.cat((online.dones, demo.dones)),
            rewards=th.cat((online.rewards, demo.rewards)),
        )

    def _demo_samples(self, n: int, env: VecNormalize | None) -> DictReplayBufferSamples:
        """``n`` demonstration transitions, a HER fraction of them relabelled with future goals if asked."""
        rows = np.random.randint(0, self.n_demos, size=n)
        observations = {key: values[rows].copy() for key, values in self.demo_observations.items()}
        next_observations = {key: values[rows].copy() for key, values in self.demo_next_observations.items()}
        rewards = self.demo_rewards[rows].copy()
        if self.relabel_demos:
            n_virtual = int(self.her_ratio * n)
            virtual = rows[:n_virtual]
            future = np.random.randint(virtual, self.demo_episode_end[virtual])  # a step at or after this one
            goals = self.demo_next_observations["achieved_goal"][future]
            observations["desired_goal"][:n_virtual] = goals
            next_observations["desired_goal"][:n_virtual] = goals
            if n_virtual > 0:
                if self.env is None:
                    raise ValueError("relabelling demonstrations needs the env (call set_env after loading the buffer)")
                achieved = next_observations["achieved_goal"][:n_virtual]
                infos: list[dict[str, Any]] = [{} for _ in range(n_virtual)]
                new_rewards = self.env.env_method("compute_reward", achieved, goals, infos, indices=[0])[0]
                rewards[:n_virtual] = np.asarray(new_rewards, dtype=np.float32)
        obs = self._normalize_obs(observations, env)
        next_obs = self._normalize_obs(next_observations, env)
        if not isinstance(obs, dict) or not isinstance(next_obs, dict):
            raise TypeError("normalised Dict observations must stay dicts")
        return DictReplayBufferSamples(
            observations={key: self.to_torch(value) for key, value in obs.items()},
            actions=self.to_torch(self.demo_actions[rows]),
            next_observations={key: self.to_torch(value) for key, value in next_obs.items()},
            dones=self.to_torch(self.demo_dones[rows]).reshape(-1, 1),
            rewards=self.to_torch(self._normalize_reward(rewards.reshape(-1, 1), env)),
        )
