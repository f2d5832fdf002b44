"""What the method-comparison grid costs at least: SB3's gradient steps alone (issue: comparison).

    python benchmarks/grid_floor.py

The 3000-step grid (benchmarks/compare_methods.py) is 80 rl_zoo3 runs, 40 TD3 and 40 DDPG, with
the report's batch of 640, nets [256, 256] and one gradient step per env step: 2900 gradient
steps per run (3000 for the BC and residual runs, which start learning at step 0). This times
SB3's own ``train()`` for those settings on a filled buffer, one torch thread, both algorithms in
alternating rounds (median of the rounds, so load on the machine affects them alike), and turns
it into the wall time the grid cannot go below on two cores. For comparison it also times Adam's
fused CPU kernel (same update rule, one kernel per parameter group) and a batch of 256, and one
whole vanilla TD3 run through ``rl_zoo3.train`` with the grid's arguments: what it spends beyond
its 2900 gradient steps (start-up, env steps, action selection, evaluations) is SB3's and
rl_zoo3's own per-run cost, which every run of the grid pays too.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch as th
from report import machine, write_section
from zoo_runs import Run
from stable_baselines3 import DDPG, TD3
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

import sb3_demos_envs  # noqa: F401

ENV_ID = "ReacherPenaltySparse-v0"
# gradient steps per run of each method: vanilla and DDPGfD runs start learning at step 100,
# the BC and residual runs at 0; each method has 2 rewards x 5 seeds per algorithm
GRID_STEPS = {"vanilla": 2900, "ddpgfd": 2900, "residual": 3000, "bc": 3000}
N_RUNS_PER_METHOD = 10
N_RUNS = 2 * N_RUNS_PER_METHOD * len(GRID_STEPS)  # TD3 and DDPG: the 80 runs


def filled_model(algo: type[OffPolicyAlgorithm], batch_size: int, optimizer_kwargs: dict) -> OffPolicyAlgorithm:
    model = algo(
        "MlpPolicy", gym.make(ENV_ID), batch_size=batch_size, learning_rate=1e-3, tau=0.01, learning_starts=2000,
        policy_kwargs=dict(net_arch=[256, 256], optimizer_kwargs=optimizer_kwargs), seed=0,
    )  # fmt: skip
    model.learn(2000)  # fills the buffer with 2000 random transitions, no gradient step yet
    return model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--steps", type=int, default=100, help="gradient steps per round")
    parser.add_argument("--no-zoo-run", action="store_true", help="skip the whole rl_zoo3 run")
    args = parser.parse_args()
    th.set_num_threads(1)
    settings = [
        (algo, batch, optimizer, kwargs)
        for batch, optimizer, kwargs in ((640, "Adam", {}), (640, "fused Adam", {"fused": True}), (256, "Adam", {}))
        for algo in (TD3, DDPG)
    ]
    models = {(algo.__name__, batch, name): filled_model(algo, batch, kwargs) for algo, batch, name, kwargs in settings}
    times: dict[tuple, list[float]] = {key: [] for key in models}
    for _ in range(args.rounds):
        for key, model in models.items():
            start = time.perf_counter()
            model.train(gradient_steps=args.steps, batch_size=key[1])
            times[key].append((time.perf_counter() - start) / args.steps)
    per_step = {key: float(np.median(values)) for key, values in times.items()}
    a, b = th.randn(640, 256), th.randn(256, 256)
    start = time.perf_counter()
    for _ in range(1000):
        a @ b
    gflops = 2 * 640 * 256 * 256 * 1000 / (time.perf_counter() - start) / 1e9
    grid_steps = N_RUNS_PER_METHOD * sum(GRID_STEPS.values())  # per algorithm
    rows = [
        "| algorithm | batch | optimizer | ms per gradient step "
        f"| gradient steps of the {N_RUNS}-run grid, minutes on 2 cores |",
        "|---|---|---|---|---|",
    ]
    floors: dict[tuple[int, str], float] = {}
    for key, value in per_step.items():
        minutes = grid_steps * value / 2 / 60
        floors[key[1:]] = floors.get(key[1:], 0.0) + minutes
        rows.append(f"| {key[0]} | {key[1]} | {key[2]} | {value * 1e3:.1f} | {minutes:.1f} |")
    rows.append("")
    for (batch, optimizer), minutes in floors.items():
        rows.append(f"- batch {batch}, {optimizer}: TD3 + DDPG gradient steps alone take **{minutes:.1f} min** of the grid.")
    rows.append(f"- one 640x256 by 256x256 float32 matmul, one thread: {gflops:.0f} GFLOP/s.")
    if not args.no_zoo_run:
        run = Run("td3", ENV_ID, "td3.yml", 0, 3000, "floor")
        with tempfile.TemporaryDirectory() as root:
            start = time.perf_counter()
            subprocess.run(run.command(Path(root), eval_freq=100), check=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
            wall = time.perf_counter() - start
        rest = wall - GRID_STEPS["vanilla"] * per_step[("TD3", 640, "Adam")]
        rows.append(
            f"- one vanilla TD3 run (`hyperparams/td3.yml`, {ENV_ID}, 3000 steps, eval every 100): {wall:.0f} s wall, "
            f"of which {rest:.0f} s are not gradient steps; at that cost per run the {N_RUNS} runs add "
            f"{N_RUNS * rest / 2 / 60:.1f} min on 2 cores."
        )
    write_section(
        "grid-floor",
        f"Command: `python benchmarks/grid_floor.py --rounds {args.rounds} --steps {args.steps}` ({machine()}; "
        f"{len(settings)} settings timed in alternation, median of {args.rounds} rounds of {args.steps} steps).\n\n"
        + "\n".join(rows),
    )


if __name__ == "__main__":
    main()
