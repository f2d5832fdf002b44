"""TD3 with a DDPGfD-style demonstration buffer on ReacherPenaltySparse-v0, in the Python API.

The IK expert's demonstrations stay in the replay buffer for the whole run and make up half of
every batch (``demo_ratio=0.5``). The recipe collects them the first time and caches the file.

    python examples/ddpgfd_td3.py            # 3000 steps, about a minute on one core
    python examples/ddpgfd_td3.py --smoke    # a few seconds
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
from stable_baselines3 import TD3
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise

import sb3_demos_envs  # noqa: F401  (registers the ReacherPenalty ids)
from sb3_demos import DemoBufferCallback, DemoReplayBuffer

ENV_ID = "ReacherPenaltySparse-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smoke", action="store_true", help="tiny budget (tests)")
    args = parser.parse_args()
    n_demos, n_steps = (5, 200) if args.smoke else (1000, 3000)

    env = gym.make(ENV_ID)
    # a recipe: collected from the IK expert (action noise 0.1) when the file is missing, cached after
    recipe = {"path": f"demos/{ENV_ID}_ik_{n_demos}.npz", "env_id": ENV_ID, "n_episodes": n_demos, "noise_std": 0.1}
    model = TD3(
        "MlpPolicy",
        env,
        learning_rate=1e-3,
        batch_size=256,
        learning_starts=100,
        action_noise=NormalActionNoise(np.zeros(3), np.full(3, 0.0667)),  # 2 degrees per step
        replay_buffer_class=DemoReplayBuffer,
        replay_buffer_kwargs={"demos": recipe, "demo_ratio": 0.5},
        policy_kwargs={"net_arch": [256, 256]},
        seed=0,
    )
    # checks the demos' env id against the training env and logs train/demo_ratio
    model.learn(n_steps, callback=DemoBufferCallback(verbose=1))

    buffer = model.replay_buffer
    assert isinstance(buffer, DemoReplayBuffer)
    print(f"{buffer.n_demos} demonstration transitions kept beside {buffer.pos} online ones")
    eval_env = Monitor(gym.make(ENV_ID))
    mean_return, _ = evaluate_policy(model, eval_env, n_eval_episodes=1)
    obs, _ = eval_env.reset(seed=0)
    for _ in range(21):
        obs, _, _, _, info = eval_env.step(model.predict(obs, deterministic=True)[0])
    print(f"after {n_steps} steps: return {mean_return:.1f}, final distance {info['distance']:.1f} px")


if __name__ == "__main__":
    main()
