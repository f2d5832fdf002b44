"""Env steps per second against Gymnasium's MuJoCo Reacher-v5 (state and pixel ids), and IK expert predict time.

    python benchmarks/env_speed.py --steps 50000

Both envs are made with ``gym.make`` (so both carry the same standard wrappers), stepped with
the same pre-sampled random actions, reset at the time limit; the measured ratio is the
``ReacherPenalty`` rate over the ``Reacher-v5`` rate in the same run, best of ``--repeats``.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import gymnasium as gym
import numpy as np
from report import machine, write_section

from sb3_demos_envs import IKExpert


def steps_per_second(env_id: str, n_steps: int, **kwargs: Any) -> float:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(1000)]
    start = time.perf_counter()
    for i in range(n_steps):
        _, _, terminated, truncated, _ = env.step(actions[i % 1000])
        if terminated or truncated:
            env.reset()
    return n_steps / (time.perf_counter() - start)


def predict_time(batch: int, n_calls: int) -> float:
    env = gym.make("ReacherPenaltyRandomSparse-v0")
    expert = IKExpert(env)
    observations = np.stack([env.reset(seed=i)[0] for i in range(batch)])
    obs = observations[0] if batch == 1 else observations
    start = time.perf_counter()
    for _ in range(n_calls):
        expert.predict(obs)
    return (time.perf_counter() - start) / n_calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--steps", type=int, default=50_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    ours = {
        "ReacherPenalty-v0": max(steps_per_second("ReacherPenalty-v0", args.steps) for _ in range(args.repeats)),
        "ReacherPenalty-v0, 4 substeps": max(
            steps_per_second("ReacherPenalty-v0", args.steps, n_substeps=4) for _ in range(args.repeats)
        ),
        "ReacherPenalty-v0, penalty_on='arm'": max(
            steps_per_second("ReacherPenalty-v0", args.steps, penalty_on="arm") for _ in range(args.repeats)
        ),
        "ReacherPenaltyGoal-v0": max(steps_per_second("ReacherPenaltyGoal-v0", args.steps) for _ in range(args.repeats)),
        "ReacherPenaltyPixels-v0 (64x64x3 uint8)": max(
            steps_per_second("ReacherPenaltyPixels-v0", args.steps) for _ in range(args.repeats)
        ),
        "ReacherPenaltyPixels-v0, image_size=96": max(
            steps_per_second("ReacherPenaltyPixels-v0", args.steps, image_size=96) for _ in range(args.repeats)
        ),
    }
    mujoco = max(steps_per_second("Reacher-v5", args.steps) for _ in range(args.repeats))
    rows = ["| env | steps/s | ratio to Reacher-v5 |", "|---|---|---|", f"| `Reacher-v5` (MuJoCo) | {mujoco:,.0f} | 1.00 |"]
    rows += [f"| `{name}` | {rate:,.0f} | {rate / mujoco:.2f} |" for name, rate in ours.items()]
    single = predict_time(1, 2000)
    batched = predict_time(64, 50)
    predict_rows = [
        "| call | time per call | time per observation |",
        "|---|---|---|",
        f"| `IKExpert.predict`, one observation | {single * 1e6:.0f} us | {single * 1e6:.0f} us |",
        f"| `IKExpert.predict`, batch of 64 | {batched * 1e3:.2f} ms | {batched / 64 * 1e6:.0f} us |",
    ]
    header = (
        f"Command: `python benchmarks/env_speed.py --steps {args.steps} --repeats {args.repeats}` "
        f"(random actions, best of {args.repeats}, one process, {machine()})."
    )
    write_section("env-speed", header + "\n\n" + "\n".join(rows) + "\n\n" + "\n".join(predict_rows))


if __name__ == "__main__":
    main()
