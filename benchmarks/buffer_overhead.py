"""Sampling cost and memory of DemoReplayBuffer against SB3's ReplayBuffer.

    python benchmarks/buffer_overhead.py [--part timing|memory|all]

Timing: both buffers hold the same number of online transitions (the DemoReplayBuffer also
21 000 demo transitions: 1000 episodes); batches of 256; the two are timed in alternation, best
of 15 rounds of 500 samples, so load on the machine affects both alike.

Memory: bytes per stored transition on an ``84x84x4`` uint8 observation (Atari's frame stack),
SB3's ``ReplayBuffer`` against ``DemoReplayBuffer`` holding 2000 online transitions plus 1000
demonstration transitions (10 episodes of 100), with and without ``optimize_memory_usage``, for
1 and 4 envs: every array the buffer holds, counted with ``nbytes``.
"""

from __future__ import annotations

import argparse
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


def memory() -> None:
    from gymnasium import spaces

    from sb3_demos.buffers.demo_storage import nbytes
    from sb3_demos.data.demos import DemoDataset

    frame = spaces.Box(0, 255, (84, 84, 4), np.uint8)
    action_space = spaces.Discrete(6)
    rng = np.random.default_rng(0)
    n_demos, length = 1000, 100
    frames = rng.integers(0, 256, size=(n_demos + 1, 84, 84, 4), dtype=np.uint8)
    ends = np.arange(n_demos) % length == length - 1
    demos = DemoDataset(observations=frames[:-1], actions=rng.integers(0, 6, n_demos), rewards=np.zeros(n_demos, np.float32),
                        next_observations=frames[1:], terminated=np.zeros(n_demos, bool), truncated=ends,
                        episode_ids=np.arange(n_demos) // length, metadata={})  # fmt: skip

    def held(buffer: ReplayBuffer) -> int:
        fields = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
        total = sum(nbytes(getattr(buffer, name)) for name in fields if getattr(buffer, name, None) is not None)
        storage = getattr(buffer, "demo_storage", None)
        return total + (storage.nbytes() if storage is not None else 0)

    rows = [
        "| optimize_memory_usage | n_envs | SB3 ReplayBuffer, bytes per transition "
        "| DemoReplayBuffer, bytes per transition (online + demos) | ratio |",
        "|---|---|---|---|---|",
    ]
    for optimize in (True, False):
        for n_envs in (1, 4):
            kwargs = {
                "device": "cpu",
                "n_envs": n_envs,
                "optimize_memory_usage": optimize,
                "handle_timeout_termination": not optimize,
            }
            sb3 = ReplayBuffer(2000, frame, action_space, **kwargs)  # type: ignore[arg-type]
            ours = DemoReplayBuffer(2000, frame, action_space, demos=demos, **kwargs)  # type: ignore[arg-type]
            ours.load_demos()
            a = held(sb3) / 2000
            b = held(ours) / (2000 + n_demos)
            rows.append(f"| {optimize} | {n_envs} | {a:,.0f} | {b:,.0f} | {b / a:.3f} |")
    header = (
        f"Command: `python benchmarks/buffer_overhead.py --part memory` ({machine()}). 84x84x4 uint8 observations, "
        "Discrete(6) actions; 2000 online transitions (SB3's arrays, the same in both), 1000 demonstration transitions "
        "in 10 episodes of 100."
    )
    write_section("buffer-memory", header + "\n\n" + "\n".join(rows))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--part", choices=["timing", "memory", "all"], default="all")
    part = parser.parse_args().part
    if part in ("memory", "all"):
        memory()
    if part in ("timing", "all"):
        timing()


def timing() -> None:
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
