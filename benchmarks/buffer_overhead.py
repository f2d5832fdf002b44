"""Sampling cost of DemoReplayBuffer against SB3's ReplayBuffer (issue: demo buffer).

    python benchmarks/buffer_overhead.py

Both buffers hold the same number of online transitions (the DemoReplayBuffer also 21 000 demo
transitions: 1000 episodes); batches of 256; the two are timed in alternation, best of 15
rounds of 500 samples, so load on the machine affects both alike.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np
from report import machine, write_section
from stable_baselines3.common.buffers import ReplayBuffer

import sb3_demos_envs  # noqa: F401
from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.data.collection import collect_demos


def fill(buffer: ReplayBuffer, n: int, rng: np.random.Generator) -> None:
    for _ in range(n):
        obs = rng.uniform(-1, 1, (1, 16)).astype(np.float32)
        buffer.add(obs, obs, rng.uniform(-1, 1, (1, 3)).astype(np.float32), rng.normal(size=1), np.zeros(1), [{}])


def best_time(buffer: ReplayBuffer, batch_size: int, n_samples: int) -> float:
    start = time.perf_counter()
    for _ in range(n_samples):
        buffer.sample(batch_size)
    return (time.perf_counter() - start) / n_samples


def main() -> None:
    env = gym.make("ReacherPenaltySparse-v0")
    demos = collect_demos("ReacherPenaltySparse-v0", n_episodes=1000, noise_std=0.1, progress_bar=False, verbose=0)
    rows = [
        "| online transitions | n_steps | SB3 ReplayBuffer | DemoReplayBuffer (ratio 0.5) | ratio |",
        "|---|---|---|---|---|",
    ]
    for n_online, n_steps in ((10_000, 1), (100_000, 1), (100_000, 3)):
        sb3 = ReplayBuffer(100_000, env.observation_space, env.action_space, device="cpu")
        ours = DemoReplayBuffer(
            100_000, env.observation_space, env.action_space, device="cpu", demos=demos, n_steps=n_steps, gamma=0.99
        )
        if n_steps > 1:
            from stable_baselines3.common.buffers import NStepReplayBuffer

            spaces = (env.observation_space, env.action_space)
            sb3 = NStepReplayBuffer(100_000, *spaces, n_steps=n_steps, gamma=0.99, device="cpu")
        fill(sb3, n_online, np.random.default_rng(0))
        fill(ours, n_online, np.random.default_rng(0))
        times: dict[str, list[float]] = {"sb3": [], "ours": []}
        for _ in range(15):
            times["sb3"].append(best_time(sb3, 256, 500))
            times["ours"].append(best_time(ours, 256, 500))
        a, b = min(times["sb3"]), min(times["ours"])
        name = "NStepReplayBuffer" if n_steps > 1 else "ReplayBuffer"
        rows.append(f"| {n_online:,} | {n_steps} | {a * 1e6:.1f} us ({name}) | {b * 1e6:.1f} us | {b / a:.2f} |")
    settings = "sample(256), best of 15 x 500 calls each, alternating"
    header = f"Command: `python benchmarks/buffer_overhead.py` ({settings}; {machine()})."
    write_section("buffer-overhead", header + "\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
