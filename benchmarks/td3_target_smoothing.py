"""TD3's target policy smoothing on the dense reward: SB3's default against the shipped setting.

    python benchmarks/td3_target_smoothing.py --seeds 5

On ``ReacherPenalty-v0`` (dense), vanilla TD3 (``hyperparams/td3.yml``), DDPGfD
(``td3_ddpgfd.yml``) and BC + pre-heating (``td3_bc.yml``), each with ``target_policy_noise`` /
``target_noise_clip`` = 0.2 / 0.5 (TD3's defaults) and 0.05 / 0.1 (what the YAMLs ship for the
dense ids), 3000 steps, deterministic eval every 100 steps. The YAMLs are generated from the
shipped ones into the results folder with only those two keys changed. "Kept the task" (BC
only): after pre-heating (step 600) the eval success never falls below half of the cloned
policy's.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from report import machine, write_section
from zoo_runs import REPO, Run, evaluations, kept_task, run_all, shipped_settings, write_variant

ENV_ID = "ReacherPenalty-v0"
METHODS = {"vanilla": "td3.yml", "ddpgfd": "td3_ddpgfd.yml", "bc": "td3_bc.yml"}
SMOOTHING = {"0.2": (0.2, 0.5), "0.05": (0.05, 0.1)}


def conf(method: str, smoothing: str, root: Path) -> str:
    config = shipped_settings(METHODS[method], ENV_ID)
    config["target_policy_noise"], config["target_noise_clip"] = SMOOTHING[smoothing]
    return write_variant(root / f"{method}_tpn{smoothing}.yml", ENV_ID, config)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--root", type=Path, default=REPO / "benchmarks" / "results" / "td3_target_smoothing")
    args = parser.parse_args()
    runs = {
        (m, s): [Run("td3", ENV_ID, conf(m, s, args.root), seed, 3000, f"{m}_tpn{s}") for seed in range(args.seeds)]
        for m in METHODS
        for s in SMOOTHING
    }
    timing = run_all([r for rs in runs.values() for r in rs], args.root, eval_freq=100)
    rows = [
        "| method | target_policy_noise / clip | eval success at 3000 (seeds) | kept the task after pre-heating "
        "| final eval return: mean (range) |",
        "|---|---|---|---|---|",
    ]
    for (method, smoothing), cell in runs.items():
        curves = [evaluations(r, args.root) for r in cell]
        solved = sum(c["success"][-1] > 0 for c in curves)
        returns = np.array([c["returns"][-1] for c in curves])
        kept = "-"
        if method == "bc":
            before = [c["success"][c["timesteps"] <= 600].mean() for c in curves]
            kept_n = sum(kept_task(c, b, release=600) for c, b in zip(curves, before, strict=True))
            kept = f"{kept_n}/{len(curves)}"
        noise, clip = SMOOTHING[smoothing]
        rows.append(
            f"| {method} | {noise} / {clip} | {solved}/{len(curves)} | {kept} "
            f"| {returns.mean():.0f} ({returns.min():.0f}-{returns.max():.0f}) |"
        )
    header = (
        f"Command: `python benchmarks/td3_target_smoothing.py --seeds {args.seeds}` (`{ENV_ID}`, 3000 steps, "
        f"deterministic eval every 100 steps; {timing}; {machine()})."
    )
    write_section("td3-target-smoothing", header + "\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
