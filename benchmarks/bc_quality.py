"""Behaviour-cloning quality against the IK expert (issue: BC).

    python benchmarks/bc_quality.py

For DDPG, TD3, SAC and PPO: clone a fresh model from 1000 and from 50 IK demonstrations (action
noise 0.1) and evaluate the cloned policy deterministically. BC settings: from 1000 demos those of
hyperparams/*_bc.yml (at most 50 epochs, batch 512, patience 5); from 50 demos the defaults of
`behaviour_clone` (at most 200 epochs, batch 256, patience 20), since 50 epochs of 2 minibatches
leave a policy under-trained (PPO's near-zero initial output layer most of all). ReacherPenaltySparse-v0 has a fixed start and
target (one episode per policy: success 0 or 1), so it is cloned with 3 seeds; the
random-target ReacherPenaltyRandomSparse-v0 is cloned once and evaluated on 200 episodes. The
expert's deterministic success is 100% on both (benchmarks/expert_quality.py).
"""

from __future__ import annotations

import time
from typing import Any

import gymnasium as gym
import numpy as np
from report import machine, write_section
from stable_baselines3 import DDPG, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm

import sb3_demos_envs  # noqa: F401
from sb3_demos.methods.bc import behaviour_clone
from sb3_demos.data.collection import collect_demos

ALGOS: dict[str, Any] = {"ddpg": DDPG, "td3": TD3, "sac": SAC, "ppo": PPO}
BC: dict[int, dict[str, Any]] = {
    1000: {"n_epochs": 50, "batch_size": 512, "patience": 5, "progress_bar": False, "verbose": 0},
    50: {"progress_bar": False, "verbose": 0},
}


def success(
    model: BaseAlgorithm | Any, env_id: str, n_episodes: int, first_seed: int = 10_000, env: gym.Env | None = None
) -> float:
    """Deterministic success over held-out episodes (reset seeds ``first_seed``, ``first_seed + 1``, ...), each run
    to its end; observations normalised with the model's ``VecNormalize`` statistics if it has them. ``model``
    may be any object with SB3's ``predict`` (an expert); ``env`` replaces ``gym.make(env_id)`` (a wrapped env)."""
    env = env if env is not None else gym.make(env_id)
    normalize = model.get_vec_normalize_env() if hasattr(model, "get_vec_normalize_env") else None
    results = []
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=first_seed + episode)
        done = False
        while not done:
            seen = normalize.normalize_obs(obs) if normalize is not None else obs
            obs, _, terminated, truncated, info = env.step(model.predict(seen, deterministic=True)[0])
            done = terminated or truncated
        results.append(bool(info["is_success"]))
    return float(np.mean(results))


def batched_success(model: BaseAlgorithm | Any, envs: list[gym.Env], n_episodes: int, first_seed: int = 10_000) -> float:
    """:func:`success` with ``len(envs)`` episodes stepped together, one batched ``predict`` per step.

    The same episodes (reset seeds ``first_seed, ...``) and rule as :func:`success`, several
    times faster for a network policy (IBRL's, which runs the critics to choose, most of all);
    the actions are the same up to the last bits of a batched matrix product (for a
    batch-independent policy, such as the IK expert, exactly the same).

    :param model: anything with SB3's batched ``predict``
    :param envs: the envs the episodes run in, reset by seed before each (the id, wrapped as the model's env is)
    :param n_episodes: how many episodes
    :param first_seed: reset seed of the first episode
    :return: the fraction of successful episodes
    """
    normalize = model.get_vec_normalize_env() if hasattr(model, "get_vec_normalize_env") else None
    results: list[bool] = []
    for start in range(first_seed, first_seed + n_episodes, len(envs)):
        seeds = range(start, min(start + len(envs), first_seed + n_episodes))
        obs = {i: envs[i].reset(seed=seed)[0] for i, seed in enumerate(seeds)}
        while obs:
            active = sorted(obs)
            batch = np.stack([obs[i] for i in active])
            actions = model.predict(normalize.normalize_obs(batch) if normalize is not None else batch, deterministic=True)[0]
            for i, action in zip(active, actions, strict=True):
                obs[i], _, terminated, truncated, info = envs[i].step(action)
                if terminated or truncated:
                    results.append(bool(info["is_success"]))
                    del obs[i]
    return float(np.mean(results))


def clone(algo: str, env_id: str, demos, seed: int, n_demos: int) -> BaseAlgorithm:  # type: ignore[no-untyped-def]
    kwargs = {"net_arch": [256, 256]} if algo != "ppo" else {"net_arch": {"pi": [256, 256], "vf": [256, 256]}}
    model = ALGOS[algo]("MlpPolicy", gym.make(env_id), seed=seed, policy_kwargs=kwargs)
    behaviour_clone(model, demos, seed=seed, **BC[n_demos])
    return model


def main() -> None:
    start = time.perf_counter()
    demos = {
        (env_id, n): collect_demos(env_id, n_episodes=n, noise_std=0.1, seed=0, progress_bar=False, verbose=0)
        for env_id in ("ReacherPenaltySparse-v0", "ReacherPenaltyRandomSparse-v0")
        for n in (1000, 50)
    }
    rows = [
        "| algo | demos | fixed target: seeds solved | random targets: success (200 episodes) "
        "| ratio to the expert (random) |",
        "|---|---|---|---|---|",
    ]
    for algo in ALGOS:
        for n in (1000, 50):
            fixed = [
                success(
                    clone(algo, "ReacherPenaltySparse-v0", demos[("ReacherPenaltySparse-v0", n)], s, n),
                    "ReacherPenaltySparse-v0",
                    1,
                )
                for s in range(3)
            ]
            random = success(
                clone(algo, "ReacherPenaltyRandomSparse-v0", demos[("ReacherPenaltyRandomSparse-v0", n)], 0, n),
                "ReacherPenaltyRandomSparse-v0",
                200,
            )
            rows.append(f"| {algo} | {n} | {int(sum(fixed))}/3 | {random:.1%} | {random / 1.0:.2f} |")  # fmt: skip
            print(rows[-1], flush=True)
    header = f"Command: `python benchmarks/bc_quality.py` ({time.perf_counter() - start:.0f} s, {machine()})."
    write_section("bc-quality", header + "\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
