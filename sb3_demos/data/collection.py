"""Collect demonstrations from an expert (the recipes that cache them are :mod:`sb3_demos.data.recipes`).

Noise: Gaussian with std ``noise_std`` is added to the expert's action *in normalised units*
(the action box mapped to [-1, 1], as SB3 scales actions), the result is clipped to [-1, 1] and
mapped back; the executed noisy action is what is stored. Episodes are seeded once (the first
reset gets ``seed``, later resets continue the env's generator) and the noise has its own
generator from ``seed``, so the same arguments give identical files.
"""

from __future__ import annotations

import platform
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from tqdm.auto import tqdm

from sb3_demos.arguments import check_number
from sb3_demos.data.demo_spaces import describe_action_space, describe_space
from sb3_demos.data.demos import DemoDataset, bare_env_id, scale_actions, unscale_actions
from sb3_demos.data.experts import load_expert
from sb3_demos.cli.zoo import import_env_packages


def _versions() -> dict[str, str]:
    import stable_baselines3

    import sb3_demos

    return {
        "sb3_demos": sb3_demos.__version__,
        "gymnasium": gym.__version__,
        "numpy": np.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "python": platform.python_version(),
    }


_COLUMNS = ("observations", "next_observations", "actions", "rewards", "terminated", "truncated", "episode_ids")


@dataclass
class _Episodes:
    """What one collection process recorded: transitions per key, and per-episode outcomes."""

    columns: dict[str, list[Any]] = field(default_factory=lambda: {key: [] for key in _COLUMNS})
    successes: list[bool] = field(default_factory=list)
    penalty_episodes: list[bool] = field(default_factory=list)
    attempted: int = 0
    has_zones: bool = False
    has_success: bool = False


def _check_collection_args(n_episodes: Any, noise_std: Any, n_envs: Any) -> None:
    if not isinstance(n_episodes, int) or isinstance(n_episodes, bool) or n_episodes < 1:
        raise ValueError(f"`n_episodes` must be an integer >= 1, got {n_episodes!r}")
    check_number("noise_std", noise_std)
    if not isinstance(n_envs, int) or isinstance(n_envs, bool) or n_envs < 1:
        raise ValueError(f"`n_envs` must be an integer >= 1, got {n_envs!r}")


def _record(
    env_id: str,
    expert: Any,
    n_episodes: int,
    noise_std: float,
    seed: int,
    env_kwargs: dict[str, Any],
    expert_kwargs: dict[str, Any] | None,
    only_successful: bool,
    gym_packages: tuple[str, ...] = (),
    progress: Any = None,
) -> _Episodes:
    """Run the expert in one env until ``n_episodes`` are kept (all, or the successful ones)."""
    import_env_packages(gym_packages, env_id)
    env = gym.make(env_id, **env_kwargs)
    action_space = env.action_space
    discrete = isinstance(action_space, (spaces.Discrete, spaces.MultiDiscrete, spaces.MultiBinary))
    if not discrete and not (
        isinstance(action_space, spaces.Box) and np.isfinite(action_space.low).all() and np.isfinite(action_space.high).all()
    ):
        raise ValueError(
            "demonstrations need a bounded Box, Discrete, MultiDiscrete or MultiBinary action space, "
            f"{env_id} has {action_space}"
        )
    if discrete and noise_std > 0:
        raise ValueError(
            f"noise_std (--noise-std) is Gaussian noise on Box actions; {env_id} has {action_space}: collect without it"
        )
    predictor = load_expert(expert, env, expert_kwargs)
    rng = np.random.default_rng(seed)
    if isinstance(action_space, spaces.Box):
        low, high = action_space.low.astype(np.float64), action_space.high.astype(np.float64)
    max_attempts = 10 * n_episodes + 100 if only_successful else n_episodes
    record = _Episodes()
    obs, _ = env.reset(seed=seed)
    while len(record.successes) < n_episodes:
        if record.attempted == max_attempts:
            raise ValueError(
                f"only {len(record.successes)} of {record.attempted} episodes of {env_id} ended in success; "
                f"--only-successful needs {n_episodes}"
            )
        done, touched, info, episode = False, False, dict[str, Any](), dict[str, list[Any]]({key: [] for key in _COLUMNS})
        while not done:
            action, _ = predictor.predict(obs, deterministic=True)
            if discrete:  # as the expert chose it (checked against the space when the file is used)
                executed = np.asarray(action).astype(action_space.dtype).reshape(action_space.shape)
            else:
                scaled = scale_actions(action, low, high)
                if noise_std > 0:
                    scaled = scaled + rng.normal(0.0, noise_std, size=scaled.shape)
                executed = unscale_actions(np.clip(scaled, -1.0, 1.0), low, high).astype(action_space.dtype)
            next_obs, reward, term, trunc, info = env.step(executed)
            for key, value in zip(_COLUMNS, (obs, next_obs, executed, reward, term, trunc and not term), strict=False):
                episode[key].append(value)
            record.has_zones |= "in_penalty_zone" in info
            touched |= bool(info.get("in_penalty_zone", False))
            done = term or trunc
            obs = next_obs
        record.attempted += 1
        if only_successful and "is_success" not in info:
            raise ValueError(f"{env_id} reports no `is_success` in its step info: --only-successful cannot tell success")
        record.has_success |= "is_success" in info
        success = bool(info.get("is_success", False))
        if success or not only_successful:
            episode["episode_ids"] = [len(record.successes)] * len(episode["actions"])
            for key in _COLUMNS:
                record.columns[key].extend(episode[key])
            record.successes.append(success)
            record.penalty_episodes.append(touched)
            if progress is not None:
                progress.put(1)
        obs, _ = env.reset()
    env.close()
    return record


def _record_in_process(kwargs: dict[str, Any]) -> _Episodes:
    return _record(**kwargs)


def collect_demos(
    env_id: str,
    expert: Any = "ik",
    n_episodes: int = 50,
    noise_std: float = 0.0,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    expert_kwargs: dict[str, Any] | None = None,
    only_successful: bool = False,
    n_envs: int = 1,
    gym_packages: tuple[str, ...] | list[str] = (),
    progress_bar: bool = True,
    verbose: int = 1,
) -> DemoDataset:
    """Run ``expert`` (see :func:`sb3_demos.load_expert`) for ``n_episodes`` and record them.

    With ``n_envs > 1`` the episodes are shared out between ``n_envs`` processes with one env
    each: process ``i`` collects ``n_episodes // n_envs`` episodes (one more for the first
    ``n_episodes % n_envs``) with its own seed, ``SeedSequence(seed).spawn(n_envs)[i]``, for its
    first reset and its noise, and the file holds process 0's episodes first. The same ``seed``
    and ``n_envs`` give the same file; ``n_envs=1`` seeds the env and the noise with ``seed``
    itself. An expert object (not a string) must be picklable to go to the processes.

    :param env_id: a registered Gymnasium id with a bounded Box, Discrete, MultiDiscrete or
        MultiBinary action space and any observation space (``module:EnvId`` imports ``module``
        first); the file records the id without the module prefix and keeps the spaces' dtypes
        (integer actions stay integers, uint8 images stay uint8)
    :param expert: expert specification or object with ``predict``
    :param n_episodes: number of episodes kept
    :param noise_std: std of the Gaussian action noise, in normalised action units (Box actions only:
        a discrete action space with ``noise_std > 0`` is an error)
    :param seed: seeds the first reset and the noise
    :param env_kwargs: keyword arguments for ``gym.make``
    :param expert_kwargs: keyword arguments of the expert's class (see :func:`~sb3_demos.load_expert`)
    :param only_successful: keep only episodes whose last step reports ``info["is_success"]``, and
        run until ``n_episodes`` are kept (at most ``10 * n_episodes + 100`` tries per process);
        the summary counts the discarded ones
    :param n_envs: number of collection processes (one env each)
    :param gym_packages: modules that register the env id, imported in every process (as rl_zoo3's ``--gym-packages``)
    :param progress_bar: show a progress bar over episodes (only on a terminal: none in a log file)
    :param verbose: 1 prints a summary when done
    :return: the demonstrations, with their metadata
    """
    _check_collection_args(n_episodes, noise_std, n_envs)
    if not isinstance(only_successful, bool):
        raise TypeError(f"`only_successful` must be a bool, got {only_successful!r}")
    gym_packages = tuple(gym_packages)
    import_env_packages(gym_packages, env_id)
    env_kwargs = dict(env_kwargs or {})
    expert_kwargs = dict(expert_kwargs) if expert_kwargs else None
    env = gym.make(env_id, **env_kwargs)
    settings = dict(
        env_id=env_id, expert=expert, noise_std=float(noise_std), env_kwargs=env_kwargs, expert_kwargs=expert_kwargs,
        only_successful=only_successful, gym_packages=gym_packages,
    )  # fmt: skip
    with tqdm(total=n_episodes, desc=f"collecting {env_id}", disable=None if progress_bar else True, unit="episode") as bar:
        if n_envs == 1:
            records = [_record(n_episodes=n_episodes, seed=seed, progress=_Bar(bar), **settings)]
        else:
            records = _record_in_processes(settings, n_episodes, seed, n_envs, bar)
    record = _merge(records)
    columns = record.columns
    returns = np.bincount(columns["episode_ids"], weights=np.asarray(columns["rewards"], dtype=np.float64))
    summary: dict[str, Any] = {
        "episodes": n_episodes,
        "transitions": len(columns["actions"]),
        "success_rate": float(np.mean(record.successes)) if record.has_success else None,  # the env reports none
        "mean_return": float(np.mean(returns)),
        "std_return": float(np.std(returns)),
    }
    if only_successful:
        summary["discarded_episodes"] = record.attempted - n_episodes
    if record.has_zones:
        summary["penalty_episodes"] = int(np.sum(record.penalty_episodes))
    action_space = env.action_space  # checked by _record
    metadata: dict[str, Any] = {
        "env_id": env.spec.id if env.spec is not None else bare_env_id(env_id),
        "env_kwargs": env_kwargs,
        "expert": str(expert),
        "noise_std": float(noise_std),
        "seed": seed,
        "n_episodes": n_episodes,
        "observation_space": describe_space(env.observation_space),
        "action_space": describe_action_space(action_space),
        "versions": _versions(),
        "summary": summary,
    }
    metadata.update(_non_default(expert_kwargs, only_successful, n_envs))
    env.close()
    dataset = DemoDataset.from_steps(columns, action_space.dtype, metadata)
    if verbose:
        print(
            f"{env_id}: {summary['episodes']} episodes, {summary['transitions']} transitions, "
            + (f"success rate {summary['success_rate']:.1%} " if record.has_success else "no success signal ")
            + f"({f'with action noise std {noise_std:g}' if noise_std > 0 else 'without action noise'}), "
            f"mean return {summary['mean_return']:.1f} "
            f"+/- {summary['std_return']:.1f}"
            + (f", {summary['discarded_episodes']} unsuccessful episodes discarded" if only_successful else "")
            + (f", {summary['penalty_episodes']} episodes entering a penalty zone" if record.has_zones else "")
        )
    return dataset


# Collection settings recorded in the metadata only when they differ from these (files made before
# they existed stay valid for recipes that keep the defaults).
COLLECTION_DEFAULTS: dict[str, Any] = {"expert_kwargs": None, "only_successful": False, "n_envs": 1}


def _non_default(expert_kwargs: dict[str, Any] | None, only_successful: bool, n_envs: int) -> dict[str, Any]:
    values = {"expert_kwargs": expert_kwargs, "only_successful": only_successful, "n_envs": n_envs}
    return {key: value for key, value in values.items() if value != COLLECTION_DEFAULTS[key]}


class _Bar:
    """The ``put`` of a progress queue, for the in-process collection."""

    def __init__(self, bar: Any) -> None:
        self.bar = bar

    def put(self, n: int) -> None:
        self.bar.update(n)


def _record_in_processes(settings: dict[str, Any], n_episodes: int, seed: int, n_envs: int, bar: Any) -> list[_Episodes]:
    import multiprocessing
    import queue
    from concurrent.futures import ProcessPoolExecutor

    shares = [n_episodes // n_envs + (i < n_episodes % n_envs) for i in range(n_envs)]
    seeds = [int(child.generate_state(1)[0]) for child in np.random.SeedSequence(seed).spawn(n_envs)]
    context = multiprocessing.get_context("forkserver")  # workers forked from a fresh process: no torch state
    # Ctrl-C reaches the whole process group: the workers ignore it and the parent stops them
    with context.Manager() as manager:
        pool = ProcessPoolExecutor(n_envs, mp_context=context, initializer=_ignore_interrupts)
        try:
            progress = manager.Queue()
            futures = [
                pool.submit(_record_in_process, {**settings, "n_episodes": share, "seed": s, "progress": progress})
                for share, s in zip(shares, seeds, strict=True)
                if share > 0
            ]
            while not all(future.done() for future in futures):
                try:
                    bar.update(progress.get(timeout=0.2))
                except queue.Empty:
                    pass
            return [future.result() for future in futures]
        except BaseException:
            for process in list(getattr(pool, "_processes", {}).values()):  # no worker left running
                process.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        finally:
            pool.shutdown(wait=True)


def _ignore_interrupts() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _merge(records: list[_Episodes]) -> _Episodes:
    """One record of several processes' records, in order, episode ids renumbered."""
    if len(records) == 1:
        return records[0]
    merged, offset = _Episodes(), 0
    for record in records:
        for key in _COLUMNS:
            values = record.columns[key]
            merged.columns[key].extend([i + offset for i in values] if key == "episode_ids" else values)
        offset += len(record.successes)
        merged.successes += record.successes
        merged.penalty_episodes += record.penalty_episodes
        merged.attempted += record.attempted
        merged.has_zones |= record.has_zones
        merged.has_success |= record.has_success
    return merged
