"""``make quickstart``: evaluate the IK expert on ``ReacherPenaltySparse-v0`` and print its success rate.

Until the training pieces land this is the package's main job; it will train with
demonstrations once they do.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

import sb3_demos_envs


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--env", default="ReacherPenaltySparse-v0", choices=sb3_demos_envs.ENV_IDS)
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    env = Monitor(gym.make(args.env))
    env.reset(seed=args.seed)
    expert = sb3_demos_envs.IKExpert(env)
    successes: list[bool] = []

    def record(locals_: dict, globals_: dict) -> None:
        if locals_["done"]:
            successes.append(bool(locals_["info"]["is_success"]))

    returns, lengths = evaluate_policy(
        expert,
        env,
        n_eval_episodes=args.episodes,
        return_episode_rewards=True,
        callback=record,  # type: ignore[arg-type]
    )
    print(
        f"IK expert on {args.env}: success rate {np.mean(successes):.1%} over {args.episodes} episodes, "
        f"mean return {np.mean(returns):.1f} +/- {np.std(returns):.1f}, episode length {np.mean(lengths):.0f}"
    )


if __name__ == "__main__":
    main()
