"""Behaviour cloning, then fine-tuning with critic pre-heating (the report's "policy replacement"), in the Python API.

1. ``behaviour_clone`` fits TD3's actor to IK demonstrations (the target actor is synced);
2. RL continues with three stabilisers: the actor frozen for the first 600 steps while the
   critic learns the cloned policy's values (``PreheatCallback``), a gentler actor learning
   rate warmed up after pre-heating (``ActorLearningRateCallback``) and a TD3+BC term in the
   actor's loss (``BCRegularizerCallback``).

    python examples/bc_finetune.py            # 3000 steps
    python examples/bc_finetune.py --smoke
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
from sb3_demos import ActorLearningRateCallback, BCRegularizerCallback, PreheatCallback, behaviour_clone, load_demos

ENV_ID = "ReacherPenaltySparse-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smoke", action="store_true", help="tiny budget (tests)")
    args = parser.parse_args()
    n_demos, n_steps, n_preheat = (10, 150, 100) if args.smoke else (1000, 3000, 600)

    demos = load_demos({"path": f"demos/{ENV_ID}_ik_{n_demos}.npz", "env_id": ENV_ID, "n_episodes": n_demos, "noise_std": 0.1})
    env = gym.make(ENV_ID)
    model = TD3(
        "MlpPolicy",
        env,
        learning_rate=1e-3,  # the critic's; the actor gets its own below
        batch_size=256,
        learning_starts=0,  # before learning_starts SB3 acts at random, replacing the cloned actor
        action_noise=NormalActionNoise(np.zeros(3), np.full(3, 0.0667)),
        policy_kwargs={"net_arch": [256, 256]},
        seed=0,
    )
    result = behaviour_clone(model, demos, n_epochs=50, batch_size=512, patience=5, progress_bar=False)
    print(f"cloned: best epoch {result.best_epoch}, validation MSE {result.validation_losses[result.best_epoch]:.4f}")
    print(f"cloned policy's return: {evaluate_policy(model, Monitor(gym.make(ENV_ID)), n_eval_episodes=1)[0]:.1f}")

    callbacks = [
        PreheatCallback(n_steps=n_preheat),
        ActorLearningRateCallback(learning_rate=1e-4, warmup_steps=n_preheat, warmup_start=n_preheat),
        BCRegularizerCallback(demos, alpha=0.5),
    ]
    model.learn(n_steps, callback=callbacks)
    fine_tuned_return, _ = evaluate_policy(model, Monitor(gym.make(ENV_ID)), n_eval_episodes=1)
    print(f"after {n_steps} fine-tuning steps: return {fine_tuned_return:.1f}")


if __name__ == "__main__":
    main()
