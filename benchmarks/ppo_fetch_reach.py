"""FetchReach-v4 with PPO cloned from demonstrations (the policy-gradient family, as in the report's PPO runs).

Per seed: 100 episodes of the scripted Fetch expert (action noise 0.1) are collected, a PPO
``MultiInputPolicy`` (``n_steps`` 1000, batch 250, ``log_std_init`` -2) is behaviour-cloned
(``behaviour_clone``, 100 epochs at most), then fine-tuned with PPO for 10 000 steps, the value
head pre-heated over the first 1000 (``PreheatCallback``). Success: deterministic, 50 held-out
episodes (reset seeds 10 000-10 049), before cloning, after cloning and after fine-tuning.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import gymnasium_robotics
import torch as th
from bc_quality import success
from report import machine, write_section
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

from sb3_demos import PreheatCallback, behaviour_clone, collect_demos

gym.register_envs(gymnasium_robotics)
ENV_ID = "FetchReach-v4"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--fine-tune-steps", type=int, default=10_000)
    args = parser.parse_args()
    th.set_num_threads(1)
    rows = ["| seed | untrained | cloned | after fine-tuning | wall time |", "|---|---|---|---|---|"]
    for seed in range(args.seeds):
        start = time.perf_counter()
        demos = collect_demos(ENV_ID, expert="fetch", n_episodes=100, noise_std=0.1, seed=seed, progress_bar=False, verbose=0)
        env = make_vec_env(ENV_ID, n_envs=1, seed=seed)
        model = PPO("MultiInputPolicy", env, n_steps=1000, batch_size=250, seed=seed, policy_kwargs={"log_std_init": -2.0})
        untrained = success(model, ENV_ID, 50)
        behaviour_clone(model, demos, n_epochs=100, seed=seed, progress_bar=False, verbose=0)
        cloned = success(model, ENV_ID, 50)
        model.learn(args.fine_tune_steps, callback=PreheatCallback(n_steps=1000))
        tuned = success(model, ENV_ID, 50)
        rows.append(f"| {seed} | {untrained:.0%} | {cloned:.0%} | {tuned:.0%} | {time.perf_counter() - start:.0f} s |")
        print(rows[-1], flush=True)
    header = (
        f"Command: `python benchmarks/ppo_fetch_reach.py --seeds {args.seeds}` ({machine()}, one torch thread). "
        f"`{ENV_ID}`: PPO cloned from 100 scripted-expert episodes, then {args.fine_tune_steps} PPO steps with 1000 "
        "steps of value pre-heating; success over 50 held-out deterministic episodes."
    )
    write_section("ppo-fetch-reach", "### PPO cloned on FetchReach-v4\n\n" + header + "\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
