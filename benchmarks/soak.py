"""Soak test: 1e6 env steps through the IK expert, the env and DemoReplayBuffer's add / sample.

Every step: the IK expert predicts (with action noise 0.1 in normalised units, like the demo
recipes), the env steps, the transition goes into a ``DemoReplayBuffer`` (1000 IK demos, ratio
0.5, 100 000 online transitions, so the FIFO fills after 1e5 steps and wraps 9 times), and a
batch of 256 is sampled. Checked at every step: no non-finite value in the observation, action,
reward or any sampled tensor. Printed every 1e5 steps: the resident memory (``VmRSS``), which
must stay flat once the buffer is full. ``--steps`` shortens it.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch as th
from report import machine, write_section

import sb3_demos_envs
from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.data.collection import collect_demos

ENV_ID = "ReacherPenaltyRandomSparse-v0"


def resident_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--report-every", type=int, default=100_000)
    args = parser.parse_args()
    th.set_num_threads(1)
    demos = collect_demos(ENV_ID, n_episodes=1000, noise_std=0.1, seed=0, progress_bar=False, verbose=0)
    env = gym.make(ENV_ID)
    expert = sb3_demos_envs.IKExpert(env)
    buffer = DemoReplayBuffer(100_000, env.observation_space, env.action_space, device="cpu", demos=demos, demo_ratio=0.5)
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    rows = ["| env steps | resident memory (MiB) | online transitions | episodes | wall time (s) |", "|---|---|---|---|---|"]
    full_memory: list[float] = []  # resident memory at the reports once the FIFO is full
    episodes, start = 0, time.perf_counter()
    for step in range(1, args.steps + 1):
        action = np.clip(expert.predict(obs)[0] + rng.normal(0.0, 0.1, 3), -1.0, 1.0).astype(np.float32)
        next_obs, reward, terminated, truncated, _ = env.step(action)
        if not (np.isfinite(next_obs).all() and np.isfinite(action).all() and np.isfinite(float(reward))):
            raise RuntimeError(f"non-finite value at step {step}: obs {next_obs}, action {action}, reward {reward}")
        infos = [{"TimeLimit.truncated": truncated and not terminated}]
        buffer.add(obs[None], next_obs[None], action[None], np.array([reward]), np.array([terminated or truncated]), infos)
        batch = buffer.sample(256)
        for name, tensor in batch._asdict().items():
            if tensor is not None and not th.isfinite(tensor).all():
                raise RuntimeError(f"non-finite `{name}` in the batch sampled at step {step}")
        obs = next_obs
        if terminated or truncated:
            obs, _ = env.reset()
            episodes += 1
        if step % args.report_every == 0:
            size = buffer.buffer_size if buffer.full else buffer.pos
            if buffer.full:
                full_memory.append(resident_mib())
            row = f"| {step:,} | {resident_mib():.1f} | {size:,} | {episodes:,} | {time.perf_counter() - start:.0f} |"
            rows.append(row)
            print(row, flush=True)
    header = (
        f"Command: `python benchmarks/soak.py --steps {args.steps}` ({machine()}, one torch thread). {args.steps:,} steps of "
        f"`{ENV_ID}`: IK expert `predict` (noise 0.1), env step, `DemoReplayBuffer.add` (100 000 online transitions "
        "beside 21 000 demonstration ones) and `sample(256)` at every step. No non-finite value in any observation, "
        "action, reward or sampled batch (checked at every step; the run stops at the first)."
    )
    footer = (
        f"Resident memory once the buffer was full: {min(full_memory):.1f} to {max(full_memory):.1f} MiB "
        f"over {len(full_memory)} reports ({args.steps // buffer.buffer_size - 1} wrap-arounds of the FIFO)."
        if full_memory
        else "The buffer never filled: run more steps to see the memory once full."
    )
    markdown = "## Soak: a million steps through the buffer\n\n" + header + "\n\n" + "\n".join(rows) + "\n\n" + footer
    write_section("soak", markdown)


if __name__ == "__main__":
    main()
