"""Quality of the scripted Fetch experts (sb3_demos_envs.fetch_experts): success over many episodes without noise.

Every episode is seeded (reset seed = episode index), the expert acts deterministically for the
env's 50 steps, and success is the env's ``is_success`` at the last step. Also measured: the
steps until the task is first solved and the wall time per episode.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import gymnasium_robotics
import numpy as np
from report import machine, write_section

from sb3_demos_envs.fetch_experts import make_fetch_expert

gym.register_envs(gymnasium_robotics)
ENV_IDS = ("FetchReach-v4", "FetchPush-v4", "FetchPickAndPlace-v4")
TARGETS = {"FetchReach-v4": 1.0, "FetchPush-v4": 0.95, "FetchPickAndPlace-v4": 0.9}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--episodes", type=int, default=500)
    args = parser.parse_args()
    rows = [
        "| env id | target | success | mean steps to first success | wall time per episode |",
        "|---|---|---|---|---|",
    ]
    for env_id in ENV_IDS:
        env = gym.make(env_id)
        expert = make_fetch_expert(env_id)
        successes, first = [], []
        start = time.perf_counter()
        for episode in range(args.episodes):
            observation, _ = env.reset(seed=episode)
            solved_at = None
            for step in range(1, 51):
                observation, _, _, _, info = env.step(expert.predict(observation)[0])
                if solved_at is None and info["is_success"]:
                    solved_at = step
            successes.append(bool(info["is_success"]))
            if solved_at is not None:
                first.append(solved_at)
        seconds = (time.perf_counter() - start) / args.episodes
        rate = float(np.mean(successes))
        met = "met" if rate >= TARGETS[env_id] else "**missed**"
        rows.append(
            f"| `{env_id}` | >= {TARGETS[env_id]:.0%} | {rate:.1%} ({sum(successes)}/{args.episodes}, {met}) | "
            f"{np.mean(first):.1f} | {seconds * 1e3:.0f} ms |"
        )
        print(rows[-1], flush=True)
    header = (
        f"Command: `python benchmarks/fetch_experts.py --episodes {args.episodes}` ({machine()}; gymnasium-robotics "
        f"{gymnasium_robotics.__version__}). No action noise, reset seeds 0..{args.episodes - 1}, success = `is_success` "
        "after the env's 50 steps."
    )
    write_section("fetch-experts", "## Scripted Fetch experts\n\n" + header + "\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
