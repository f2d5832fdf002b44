"""DAgger (Ross et al., 2011): behaviour cloning on the states the learner itself visits, labelled by an expert.

Round 0 clones the actor on the given demonstrations (or, without them, on
``n_episodes_per_round`` episodes of the expert, executed with the rounds' ``noise_std``). Each later round ``r`` runs
``n_episodes_per_round`` episodes in the model's env where every step executes the expert's
action with probability ``beta(r)`` and the current policy's deterministic action otherwise,
labels every visited state with the expert's action, adds those transitions to the data, and
clones the actor again on everything gathered so far (continuing from its current weights, with
:func:`~sb3_demos.behaviour_clone`). Any SB3 actor that :func:`~sb3_demos.behaviour_clone`
fits works (TD3, DDPG, SAC, TQC, PPO, A2C, DQN; Box and Dict observations; any action space the
model takes), with any expert of the
``predict`` protocol (:func:`~sb3_demos.load_expert`: ``ik``, ``fetch``,
``module:attr``, a model file). The model stays a normal SB3 model: save it and continue with
``rl_zoo3.train -i``.

Rollouts run in the model's own ``VecEnv`` (its wrappers included; under a ``VecNormalize`` the
inner env is stepped, the policy sees observations normalised with the current statistics and
the expert the raw ones, and the statistics are not updated). The aggregated dataset is a normal
demonstration file whose ``actions`` are the expert's **labels**, not the executed actions
(``metadata["dagger"]`` says so and records the rounds): use it for cloning, not as transitions
for a replay buffer.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecEnv, VecNormalize
from tqdm.auto import tqdm

from sb3_demos.arguments import check_number
from sb3_demos.methods.bc import BCResult, behaviour_clone
from sb3_demos.methods.demo_batches import update_vec_normalize
from sb3_demos.data.demo_spaces import check_actions_fit, describe_action_space, describe_space
from sb3_demos.data.demos import (
    DemoDataset,
    Observations,
    bare_env_id,
    join_observations,
    take_rows,
    scale_actions,
    unscale_actions,
)
from sb3_demos.data.experts import Predictor, load_expert
from sb3_demos.data.privileged import PrivilegedExpert
from sb3_demos.data.recipes import load_demos, save_demos
from sb3_demos.policies.residual_wrapper import ResidualActionWrapper


@dataclass
class DaggerResult:
    """What a DAgger run did: per round the episodes added, the share of executed expert actions, the BC losses.

    :param dataset: the aggregated demonstrations (expert labels)
    :param betas: ``beta`` of every round (round 0: the initial demonstrations, 1.0)
    :param expert_action_fractions: fraction of executed steps that took the expert's action, per round
    :param rollout_success: success rate of the round's rollout episodes (``nan`` without ``is_success``)
    :param bc_results: the :class:`~sb3_demos.BCResult` of every round's cloning
    """

    dataset: DemoDataset
    betas: list[float] = field(default_factory=list)
    expert_action_fractions: list[float] = field(default_factory=list)
    rollout_success: list[float] = field(default_factory=list)
    bc_results: list[BCResult] = field(default_factory=list)

    @property
    def n_expert_episodes(self) -> int:
        """Episodes the expert labelled (the initial demonstrations included)."""
        return self.dataset.n_episodes


def _beta_schedule(beta: float | Callable[[int], float]) -> Callable[[int], float]:
    if callable(beta):
        return beta
    if isinstance(beta, bool) or not isinstance(beta, (int, float)) or not 0 <= beta <= 1:
        raise ValueError(f"`beta` must be a number in [0, 1] or a callable round -> beta, got {beta!r}")
    return lambda _: float(beta)


def _check_positive_int(name: str, value: Any, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"`{name}` must be an integer >= {minimum}, got {value!r}")


def _check_arguments(
    n_rounds: Any, n_episodes_per_round: Any, beta: Any, noise_std: Any, bc_kwargs: dict[str, Any] | None
) -> tuple[Callable[[int], float], dict[str, Any]]:
    """``ValueError`` naming the first bad argument of :func:`dagger`; the beta schedule and a copy of ``bc_kwargs``."""
    _check_positive_int("n_rounds", n_rounds, 0)
    _check_positive_int("n_episodes_per_round", n_episodes_per_round, 1)
    schedule = _beta_schedule(beta)
    if noise_std is not None:
        check_number("noise_std", noise_std)
    bc_kwargs = dict(bc_kwargs or {})
    if "seed" in bc_kwargs:
        raise ValueError("`bc_kwargs` cannot set `seed`: every round clones with `seed + round`")
    return schedule, bc_kwargs


def dagger(
    model: BaseAlgorithm,
    expert: Any,
    demos: str | Path | dict[str, Any] | DemoDataset | None = None,
    n_rounds: int = 6,
    n_episodes_per_round: int = 25,
    beta: float | Callable[[int], float] = 0.5,
    noise_std: float | None = None,
    expert_kwargs: dict[str, Any] | None = None,
    relabel_demos: bool = False,
    bc_kwargs: dict[str, Any] | None = None,
    dataset_path: str | Path | None = None,
    seed: int = 0,
    progress_bar: bool = True,
    verbose: int = 1,
) -> DaggerResult:
    """Train the actor of ``model`` with DAgger (see the module docstring).

    :param model: an SB3 model with an env (``model.get_env()``); its actor is trained in place
    :param expert: expert specification or object with ``predict`` (:func:`~sb3_demos.load_expert`)
    :param demos: initial demonstrations (a ``.npz`` path, ``minari:<id>``, a recipe dict or a
        dataset); ``None`` starts from ``n_episodes_per_round`` episodes of the expert
    :param n_rounds: rounds after the initial cloning
    :param n_episodes_per_round: episodes run and labelled per round
    :param beta: probability of executing the expert's action in round ``r >= 1``: a number
        (every round) or a callable ``r -> beta`` (``lambda r: 0.5 ** r``, ...); 0 runs the
        learner's own policy only
    :param noise_std: Gaussian noise added to every executed action in the rounds' rollouts, in
        normalised units (the action box mapped to [-1, 1], then clipped, as in
        :func:`~sb3_demos.collect_demos`): the visited states spread around the
        learner's path (the labels stay noise-free). Box actions only; ``None``: 0.1 on Box
        actions, none on Discrete, MultiDiscrete and MultiBinary ones (where ``noise_std > 0`` is
        an error)
    :param expert_kwargs: keyword arguments of the expert's class
    :param relabel_demos: replace the initial demonstrations' actions (executed, noise included) by
        the expert's deterministic labels of their states, as every later round is labelled
    :param bc_kwargs: keyword arguments of :func:`~sb3_demos.behaviour_clone` for every round
        (``n_epochs``, ``batch_size``, ``patience``, ...); its ``seed`` is ``seed + round``. With
        ``init_vec_normalize`` (the default) a ``VecNormalize``'s observation statistics count every
        labelled state once: the initial data before round 0, each round's new states before its cloning
    :param dataset_path: where to save the aggregated dataset (``.npz`` or ``minari:<id>``) at the end
    :param seed: seeds the rollouts' resets, the ``beta`` draws and the cloning
    :param progress_bar: show a progress bar over the rollout episodes (only on a terminal)
    :param verbose: 1 prints a line per round
    :return: the rounds' statistics and the aggregated dataset
    """
    schedule, bc_kwargs = _check_arguments(n_rounds, n_episodes_per_round, beta, noise_std, bc_kwargs)
    init_vec_normalize = bool(bc_kwargs.pop("init_vec_normalize", True))
    env = model.get_env()
    if env is None:
        raise ValueError("DAgger needs a model with an env (model.get_env() is None)")
    if env.env_is_wrapped(ResidualActionWrapper)[0]:
        raise ValueError("DAgger on a ResidualActionWrapper env is not supported: the expert's actions are absolute")
    if noise_std is None:
        noise_std = 0.1 if isinstance(model.action_space, spaces.Box) else 0.0
    elif noise_std > 0 and not isinstance(model.action_space, spaces.Box):
        raise ValueError(
            f"`noise_std` (--noise-std) is Gaussian noise on Box actions; the model has {model.action_space}: set it to 0"
        )
    rollout = _Rollout(model, env, expert, expert_kwargs, float(noise_std), seed)
    rounds: list[DemoDataset] = []
    if demos is not None:
        initial = load_demos(demos)
        initial.check_spaces(model.observation_space, model.action_space)
        spec = env.get_attr("spec", [0])[0]
        if spec is not None:
            initial.check_env_id(spec.id)  # same spaces, another env (dense vs sparse reward) is still refused
        if relabel_demos:
            initial = dataclasses.replace(initial, actions=rollout.labels(initial.observations, len(initial)))
        rounds.append(initial)
        recorded = initial.metadata.get("summary", {}).get("success_rate")
        first_beta, fraction, success = 1.0, 1.0, float(recorded) if recorded is not None else float("nan")
    else:
        first_beta = 1.0
        initial, fraction, success = rollout.run(n_episodes_per_round, 1.0, 0, progress_bar)
        rounds.append(initial)
    result = DaggerResult(dataset=initial)
    for round_index in range(n_rounds + 1):
        if round_index > 0:
            round_beta = float(schedule(round_index))
            if not 0 <= round_beta <= 1:
                raise ValueError(f"`beta` gave {round_beta} for round {round_index}; it must be in [0, 1]")
            data, fraction, success = rollout.run(n_episodes_per_round, round_beta, round_index, progress_bar)
            rounds.append(data)
        else:
            round_beta = first_beta
        aggregated = _aggregate(rounds)
        if round_index > 0 and init_vec_normalize:
            update_vec_normalize(model, rounds[-1].observations)  # only the new states: each is counted once
        bc = behaviour_clone(
            model,
            aggregated,
            seed=seed + round_index,
            init_vec_normalize=init_vec_normalize and round_index == 0,
            **{"progress_bar": False, "verbose": 0, **bc_kwargs},
        )
        result.betas.append(round_beta)
        result.expert_action_fractions.append(fraction)
        result.rollout_success.append(success)
        result.bc_results.append(bc)
        if verbose:
            print(
                f"DAgger round {round_index}: beta {round_beta:.2f}, {aggregated.n_episodes} labelled episodes "
                f"({len(aggregated)} transitions), rollout success {success:.1%}, "
                f"BC validation loss {min(bc.validation_losses, default=float('nan')):.4g}"
            )
    env_spec = env.get_attr("spec", [0])[0]
    result.dataset = dataclasses.replace(
        aggregated,
        metadata={
            "env_id": bare_env_id(env_spec.id) if env_spec is not None else initial.metadata.get("env_id"),
            "expert": str(expert),
            "n_episodes": aggregated.n_episodes,
            "observation_space": describe_space(model.observation_space),
            "action_space": rounds[-1].metadata["action_space"] if len(rounds) > 1 else initial.metadata.get("action_space"),
            "summary": {"episodes": aggregated.n_episodes, "transitions": len(aggregated)},
            "dagger": {
                "actions": "expert labels of the visited states (not the executed actions)",
                "n_rounds": n_rounds,
                "n_episodes_per_round": n_episodes_per_round,
                "betas": result.betas,
                "noise_std": float(noise_std),
                "expert_action_fractions": result.expert_action_fractions,
                "rollout_success": result.rollout_success,
                "expert_kwargs": expert_kwargs,
                "seed": seed,
                "initial_metadata": initial.metadata if demos is not None else None,
            },
        },
    )
    if dataset_path is not None:
        where = save_demos(result.dataset, dataset_path)
        if verbose:
            print(f"saved the aggregated DAgger dataset to {where}")
    return result


class _Rollout:
    """Episodes in the model's env with the beta-mixture of expert and learner, labelled by the expert."""

    def __init__(
        self, model: BaseAlgorithm, env: VecEnv, expert: Any, expert_kwargs: dict[str, Any] | None, noise_std: float, seed: int
    ) -> None:
        self.model = model
        self.noise_std = noise_std
        self.normalize = env if isinstance(env, VecNormalize) else None
        self.venv: VecEnv = env.venv if isinstance(env, VecNormalize) else env
        expert_env: Any = self.venv.envs[0] if hasattr(self.venv, "envs") else self.venv  # IKExpert also reads a VecEnv
        self.expert: Predictor = load_expert(expert, expert_env, expert_kwargs)
        if isinstance(self.expert, PrivilegedExpert):  # it labels every env's state, not only the first one's
            self.expert = self.expert.reading(self.venv)
        expert_space, space = getattr(self.expert, "action_space", None), model.action_space
        if (
            isinstance(expert_space, spaces.Box)
            and isinstance(space, spaces.Box)
            and (
                expert_space.shape != space.shape
                or not np.allclose(expert_space.low, space.low)
                or not np.allclose(expert_space.high, space.high)
            )
        ):
            raise ValueError(f"the expert's action space {expert_space} differs from the model's {model.action_space}")
        self.rng = np.random.default_rng(seed)
        self.seed = seed

    def labels(self, observations: Observations, n: int) -> np.ndarray:
        """The expert's deterministic actions for a batch of ``n`` raw observations, checked (Box: clipped to the bounds)."""
        actions = np.asarray(self.expert.predict(observations, deterministic=True)[0])
        space = self.model.action_space
        if actions.shape != (n, *(space.shape or ())):
            raise ValueError(
                f"the expert returned actions of shape {actions.shape[1:]}, the model's action space is {space.shape}"
            )
        if not np.isfinite(actions.astype(np.float64)).all():
            raise ValueError("the expert returned NaN or infinite actions")
        if isinstance(space, spaces.Box):
            return np.clip(actions.astype(np.float64), space.low, space.high).astype(space.dtype)
        check_actions_fit(actions, space)
        return actions.astype(space.dtype)

    def run(self, n_episodes: int, beta: float, round_index: int, progress_bar: bool) -> tuple[DemoDataset, float, float]:
        """``n_episodes`` complete episodes (the ones still running when they are done are dropped)."""
        venv, n_envs = self.venv, self.venv.num_envs
        venv.seed(self.seed + 1_000_003 * round_index)
        obs = cast(Observations, venv.reset())
        running: list[dict[str, list[Any]]] = [_empty() for _ in range(n_envs)]
        finished: list[dict[str, list[Any]]] = []
        successes: list[bool] = []
        n_expert = n_steps = 0
        bar = tqdm(
            total=n_episodes, desc=f"DAgger round {round_index}", disable=None if progress_bar else True, unit="episode"
        )
        while len(finished) < n_episodes:
            labels = self.labels(obs, n_envs)
            policy_obs = self.normalize.normalize_obs(obs) if self.normalize is not None else obs
            learner, _ = self.model.predict(policy_obs, deterministic=True)
            use_expert = self.rng.random(n_envs) < beta
            executed = np.where(use_expert.reshape(-1, *[1] * (labels.ndim - 1)), labels, learner.reshape(labels.shape))
            if self.noise_std > 0:
                space = cast(spaces.Box, self.model.action_space)
                scaled = scale_actions(executed, space.low, space.high) + self.rng.normal(0.0, self.noise_std, executed.shape)
                executed = unscale_actions(np.clip(scaled, -1.0, 1.0), space.low, space.high).astype(space.dtype)
            step = venv.step(executed)
            next_obs, rewards, dones, infos = cast(Observations, step[0]), step[1], step[2], step[3]
            n_expert, n_steps = n_expert + int(use_expert.sum()), n_steps + n_envs
            for i in range(n_envs):
                truncated = bool(infos[i].get("TimeLimit.truncated", False))
                final = infos[i]["terminal_observation"] if dones[i] else take_rows(next_obs, i)
                for key, value in zip(
                    _KEYS,
                    (take_rows(obs, i), labels[i], rewards[i], final, bool(dones[i] and not truncated), truncated),
                    strict=True,
                ):
                    running[i][key].append(value)
                if dones[i]:
                    if len(finished) < n_episodes:
                        finished.append(running[i])
                        successes.append(bool(infos[i].get("is_success", False)))
                        bar.update(1)
                    running[i] = _empty()
            obs = next_obs
        bar.close()
        has_success = any("is_success" in info for info in infos)
        dataset = _episodes_dataset(finished, self.model, venv)
        return dataset, n_expert / n_steps, float(np.mean(successes)) if has_success else float("nan")


_KEYS = ("observations", "actions", "rewards", "next_observations", "terminated", "truncated")


def _empty() -> dict[str, list[Any]]:
    return {key: [] for key in _KEYS}


def _episodes_dataset(episodes: list[dict[str, list[Any]]], model: BaseAlgorithm, venv: VecEnv) -> DemoDataset:
    space = model.action_space
    spec = venv.get_attr("spec", [0])[0]
    flat = {key: [value for episode in episodes for value in episode[key]] for key in _KEYS}
    flat["episode_ids"] = [i for i, episode in enumerate(episodes) for _ in episode["actions"]]
    return DemoDataset.from_steps(
        flat,
        cast(Any, space.dtype),
        {
            "env_id": bare_env_id(spec.id) if spec is not None else None,
            "observation_space": describe_space(model.observation_space),
            "action_space": describe_action_space(space),
        },
    )


def _aggregate(rounds: list[DemoDataset]) -> DemoDataset:
    """The rounds' datasets one after the other, episode ids renumbered; the first one's metadata."""
    if len(rounds) == 1:
        return rounds[0]
    offsets = np.cumsum([0] + [data.n_episodes for data in rounds[:-1]])
    return DemoDataset(
        observations=join_observations([data.observations for data in rounds]),
        actions=np.concatenate([data.actions.astype(rounds[0].actions.dtype) for data in rounds]),
        rewards=np.concatenate([data.rewards.astype(np.float32) for data in rounds]),
        next_observations=join_observations([data.next_observations for data in rounds]),
        terminated=np.concatenate([data.terminated for data in rounds]),
        truncated=np.concatenate([data.truncated for data in rounds]),
        episode_ids=np.concatenate([data.episode_ids + offset for data, offset in zip(rounds, offsets, strict=True)]),
        metadata=dict(rounds[0].metadata),
    )
