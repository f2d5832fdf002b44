"""Residual TD3 on top of the IK expert, in the Python API.

The agent chooses a correction ``a_res`` in [-1, 1]; the env executes
``clip(ik(obs) + 0.2 * a_res)``. The residual actor's output layer starts at zero, so the first
policy is the expert exactly; the critic pre-heats for 600 steps with the exploration noise x5.

    python examples/residual_ik.py            # 3000 steps
    python examples/residual_ik.py --smoke
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
from stable_baselines3 import TD3
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise

import sb3_demos_envs  # noqa: F401
from sb3_demos import PreheatCallback, ResidualActionWrapper, ResidualTD3Policy

ENV_ID = "ReacherPenaltySparse-v0"


def make_env() -> ResidualActionWrapper:
    return ResidualActionWrapper(gym.make(ENV_ID), base="ik", residual_scale=0.2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smoke", action="store_true", help="tiny budget (tests)")
    args = parser.parse_args()
    n_steps, n_preheat = (150, 100) if args.smoke else (3000, 600)

    model = TD3(
        ResidualTD3Policy,  # zero-initialised output layer: the residual starts at exactly 0
        make_env(),
        learning_rate=1e-3,
        batch_size=256,
        learning_starts=0,
        action_noise=NormalActionNoise(np.zeros(3), np.full(3, 0.0667)),
        policy_kwargs={"net_arch": [256, 256]},
        seed=0,
    )
    base_return, _ = evaluate_policy(model, Monitor(make_env()), n_eval_episodes=1)
    print(f"before training (the IK expert itself): return {base_return:.1f}")
    model.learn(n_steps, callback=PreheatCallback(n_steps=n_preheat, noise_scale=5.0))
    trained_return, _ = evaluate_policy(model, Monitor(make_env()), n_eval_episodes=1)
    print(f"after {n_steps} steps: return {trained_return:.1f}")


if __name__ == "__main__":
    main()
