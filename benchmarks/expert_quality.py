"""IK expert quality over many episodes per env id (issue: IK expert).

    python benchmarks/expert_quality.py --episodes 1000

Success = end effector within the target radius at the episode's end; a zone entry = any step
of the episode with the end effector in a penalty zone; steps to reach = first step on target.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import gymnasium as gym
import numpy as np
from report import machine, write_section

import sb3_demos_envs
from sb3_demos_envs import IKExpert

VARIANTS: list[tuple[str, dict[str, Any]]] = [(env_id, {}) for env_id in sb3_demos_envs.ENV_IDS] + [
    ("ReacherPenaltyRandomSparse-v0", {"link_lengths": (200.0, 140.0)}),
    ("ReacherPenaltyRandomSparse-v0", {"link_lengths": (200.0, 140.0, 100.0, 80.0, 60.0)}),
]


def evaluate(env_id: str, kwargs: dict, n_episodes: int) -> dict[str, float]:
    env = gym.make(env_id, **kwargs)
    expert = IKExpert(env)
    success, entered, returns, reach, distance = [], [], [], [], []
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=episode)
        done, total, first, step, touched = False, 0.0, np.nan, 0, False
        while not done:
            action, _ = expert.predict(obs)
            obs, reward, terminated, truncated, info = env.step(action)
            step += 1
            total += float(reward)
            touched |= info["in_penalty_zone"]
            if info["is_success"] and np.isnan(first):
                first = step
            done = terminated or truncated
        success.append(info["is_success"])
        entered.append(touched)
        returns.append(total)
        reach.append(first)
        distance.append(info["distance"])
    return {
        "success": float(np.mean(success)),
        "entered": float(np.mean(entered)),
        "reach": float(np.nanmean(reach)),
        "return": float(np.mean(returns)),
        "distance": float(np.mean(distance)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--episodes", type=int, default=1000)
    args = parser.parse_args()
    rows = [
        "| env id | arm | success | episodes entering a zone | mean steps to reach | mean return | mean final distance (px) |",
        "|---|---|---|---|---|---|---|",
    ]
    start = time.perf_counter()
    for env_id, kwargs in VARIANTS:
        r = evaluate(env_id, kwargs, args.episodes)
        arm = f"{len(kwargs.get('link_lengths', (0, 0, 0)))} joints"
        rows.append(
            f"| `{env_id}` | {arm} | {r['success']:.1%} | {r['entered']:.1%} | {r['reach']:.2f} | "
            f"{r['return']:.1f} | {r['distance']:.2f} |"
        )
    elapsed = time.perf_counter() - start
    header = (
        f"Command: `python benchmarks/expert_quality.py --episodes {args.episodes}` "
        f"({args.episodes} episodes per row, seeds 0..{args.episodes - 1}, deterministic expert, no action noise; "
        f"{elapsed:.0f} s on {machine()})."
    )
    write_section("expert-quality", header + "\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
