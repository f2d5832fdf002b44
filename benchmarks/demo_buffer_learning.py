"""Learning with the DDPGfD demo buffer against vanilla, on ReacherPenaltySparse-v0 (issue: demo buffer).

    python benchmarks/demo_buffer_learning.py --seeds 5 --n-timesteps 3000

For TD3, DDPG and SAC: vanilla (hyperparams/{algo}.yml) and the demo buffer
(hyperparams/{algo}_ddpgfd.yml: 1000 IK demos with noise 0.1, ratio 0.5), one rl_zoo3 run per
seed, deterministic evaluation on a separate env every 250 steps. The env and the target are
fixed, so a deterministic policy plays one episode: its eval success is 0 or 1 at every point,
and the table reports per setting how many seeds are solved.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from report import machine, write_section
from zoo_runs import REPO, Run, evaluations, run_all

ENV_ID = "ReacherPenaltySparse-v0"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--n-timesteps", type=int, default=3000)
    parser.add_argument("--eval-freq", type=int, default=250)
    parser.add_argument("--algos", nargs="+", default=["td3", "ddpg", "sac"])
    parser.add_argument("--root", type=Path, default=REPO / "benchmarks" / "results" / "demo_buffer")
    args = parser.parse_args()
    runs = [
        Run(algo, ENV_ID, conf, seed, args.n_timesteps, label)
        for algo in args.algos
        for label, conf in (("vanilla", f"{algo}.yml"), ("ddpgfd", f"{algo}_ddpgfd.yml"))
        for seed in range(args.seeds)
    ]
    timing = run_all(runs, args.root, args.eval_freq)
    rows = [
        "| algo | method | seeds with eval success at the end | seeds solved at any eval | first solved (median step) "
        "| seeds solved at 1000 | final eval return (mean) |",
        "|---|---|---|---|---|---|---|",
    ]
    for algo in args.algos:
        for label in ("vanilla", "ddpgfd"):
            curves = [evaluations(r, args.root) for r in runs if r.algo == algo and r.label == label]
            final = [c["success"][-1] >= 0.9 for c in curves]
            ever = [bool((c["success"] >= 0.9).any()) for c in curves]
            first = [c["timesteps"][np.argmax(c["success"] >= 0.9)] for c in curves if (c["success"] >= 0.9).any()]
            at_1000 = [c["success"][c["timesteps"] <= 1000][-1] >= 0.9 for c in curves]
            ret = np.mean([c["returns"][-1] for c in curves])
            rows.append(
                f"| {algo} | {'demo buffer, ratio 0.5' if label == 'ddpgfd' else 'vanilla'} | {sum(final)}/{len(curves)} "
                f"| {sum(ever)}/{len(curves)} | {np.median(first) if first else '-'} "
                f"| {sum(at_1000)}/{len(curves)} | {ret:.1f} |"
            )
    header = (
        f"Command: `python benchmarks/demo_buffer_learning.py --seeds {args.seeds} --n-timesteps {args.n_timesteps}` "
        f"({ENV_ID}, {args.n_timesteps} env steps, deterministic eval every {args.eval_freq} steps, success = end "
        f"effector within 30 px at the episode's end; {timing}; {machine()})."
    )
    write_section("demo-buffer-learning", header + "\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
