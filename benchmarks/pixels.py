"""Learning from pixels with demonstrations: behaviour cloning, and TD3 with the demo buffer against vanilla TD3.

    python benchmarks/pixels.py [--part bc bc-random fixed random] [--seeds 3] [--n-jobs 2] [--report]

The pixel Reacher ids (64x64x3 uint8 top-down images, sparse reward, 21-step episodes); every
demonstration comes from the IK expert acting from the simulator's state (a privileged expert:
the files record the images the learner sees). Four parts (``--part``), seeds 1-3:

* ``bc``: :func:`~sb3_demos.behaviour_clone` of ``hyperparams/td3_pixels.yml``'s TD3 policy
  (``sb3_demos.CriticEncoderTD3Policy`` with ``sb3_demos.SmallCNN``) on **1000** demonstrations of
  ``ReacherPenaltyPixels-v0`` (action noise 0.1, the state task's shipped recipe), the state task's
  1000-demo cloning settings (50 epochs at most, batch 512, patience 5), no env step; evaluated on
  200 episodes (target >= 0.9);
* ``fixed``: stock ``rl_zoo3.train`` with ``hyperparams/td3_pixels.yml`` (vanilla) and
  ``hyperparams/td3_pixels_ddpgfd.yml`` (the same settings plus the demo buffer of 100
  demonstrations, half of every batch) on ``ReacherPenaltyPixels-v0``, 10 000 env steps (target:
  >= 0.9 by 10 000 on 3/3 seeds);
* ``random``: the same pair on ``ReacherPenaltyRandomPixels-v0`` at the YAMLs' 20 000 steps;
* ``bc-random``: the ``bc`` part on ``ReacherPenaltyRandomPixels-v0`` (1000 demonstrations of it):
  whether the demonstrations teach the network to find a target that moves.

rl_zoo3's own evaluation is off; a checkpoint every 1000 steps is evaluated afterwards on 100
fixed episodes (reset seeds 10 000 ..) and the final model on 200 others (reset seeds 20 000 ..),
deterministic actions, one batched ``predict`` per step. Resumable: runs and the demonstrations
live under ``benchmarks/results/pixels`` (ignored by git); a finished run's curve (and each BC
seed's result) is kept in git under ``benchmarks/recorded/pixels/<setting>/seed<N>.json``, from
which ``--report`` writes the section ``pixels`` of docs/benchmarks.md. ``--n-jobs`` runs at a
time, one torch thread each.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from report import machine, write_section
from zoo_runs import REPO, Run, checkpoint_success, first_at, run_all

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "pixels"
RECORDED = HERE / "recorded" / "pixels"
FIXED, RANDOM = "ReacherPenaltyPixels-v0", "ReacherPenaltyRandomPixels-v0"
PARTS = {"fixed": (FIXED, 10_000), "random": (RANDOM, 20_000)}
METHODS = {"td3": ("TD3 (vanilla)", "td3_pixels.yml"), "ddpgfd": ("TD3 + demo buffer (100 demos)", "td3_pixels_ddpgfd.yml")}
BC_RECIPE = {"expert": "ik", "n_episodes": 1000, "noise_std": 0.1, "seed": 0}
BC_PARTS = {"bc": FIXED, "bc-random": RANDOM}  # part (and its record's folder): env id
BC_SETTINGS: dict[str, Any] = {"n_epochs": 50, "batch_size": 512, "patience": 5, "progress_bar": False, "verbose": 0}
SAVE_FREQ, N_CURVE, N_FINAL, CURVE_SEED, FINAL_SEED = 1000, 100, 200, 10_000, 20_000
N_ENVS = 20  # episodes stepped together in an evaluation


def runs(part: str, methods: list[str], seeds: range) -> list[Run]:
    env_id, n_timesteps = PARTS[part]
    extra = ("--save-freq", str(SAVE_FREQ))
    return [
        Run("td3", env_id, METHODS[m][1], seed, n_timesteps, f"{m}-{part}", extra=extra) for seed in seeds for m in methods
    ]


def make_envs(env_id: str, n: int) -> list[Any]:
    import gymnasium as gym

    import sb3_demos_envs  # noqa: F401

    return [gym.make(env_id) for _ in range(n)]


def record(run: Run) -> None:
    """Evaluate a finished run's checkpoints and final model; keep the curve in git."""
    import torch as th

    path = RECORDED / run.label / f"seed{run.seed}.json"
    if path.exists():
        return
    th.set_num_threads(1)
    data = checkpoint_success(
        run, RESULTS, make_envs(run.env_id, N_ENVS), SAVE_FREQ, (N_CURVE, CURVE_SEED), (N_FINAL, FINAL_SEED)
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))


def bc_demos(env_id: str) -> str:
    """The 1000 pixel demonstrations of a BC part, collected once; their path."""
    from sb3_demos.data.recipes import DemoRecipe

    path = RESULTS / "demos" / f"{env_id}_ik_1000.npz"
    DemoRecipe.from_spec({**BC_RECIPE, "env_id": env_id, "path": str(path)}).load_or_collect(progress_bar=False)
    return str(path)


def bc_alone(part: str, seed: int) -> None:
    """Clone td3_pixels.yml's policy on the part's 1000 demonstrations, evaluate on 200 episodes; kept in git."""
    import torch as th
    from bc_quality import batched_success

    from sb3_demos import behaviour_clone
    from sb3_demos.cli.zoo import make_zoo_model

    env_id = BC_PARTS[part]
    path = RECORDED / part / f"seed{seed}.json"
    if path.exists():
        return
    th.set_num_threads(1)
    demos = bc_demos(env_id)
    start = time.perf_counter()
    model = make_zoo_model("td3", env_id, REPO / "hyperparams" / "td3_pixels.yml", seed=seed)
    result = behaviour_clone(model, demos, seed=seed, **BC_SETTINGS)
    seconds = time.perf_counter() - start
    data = {
        "success": batched_success(model, make_envs(env_id, N_ENVS), N_FINAL, FINAL_SEED),
        "n_epochs": len(result.train_losses),
        "best_epoch": result.best_epoch,
        "wall_seconds": seconds,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))
    print(f"BC {env_id} seed {seed}: success {data['success']:.3f}, {data['n_epochs']} epochs in {seconds:.0f} s", flush=True)


def load(label: str, seeds: range) -> list[dict[str, Any]]:
    found = [RECORDED / label / f"seed{seed}.json" for seed in seeds]
    return [json.loads(p.read_text()) for p in found if p.exists()]


def grid_report(seeds: range) -> str:
    rows = [
        "| task | setting | seeds | success at 2k / 5k / 10k / 20k (mean; min) | final, 200 episodes (mean; min) "
        "| seeds >= 0.9 by 10k | first >= 0.9 (median) | wall per run |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for part, (env_id, _) in PARTS.items():
        for key, (name, conf) in METHODS.items():
            curves = load(f"{key}-{part}", seeds)
            if not curves:
                rows.append(f"| {env_id} | {name} (`{conf}`) | 0 of {len(seeds)} | not run yet | | | | |")
                continue
            at = []
            for step in (2000, 5000, 10_000, 20_000):
                values = [c["success"][c["timesteps"].index(step)] for c in curves if step in c["timesteps"]]
                at.append(f"{np.mean(values):.2f}; {np.min(values):.2f}" if values else "-")
            finals = [c["final"] for c in curves]
            firsts = [first_at(c, 0.9) for c in curves]
            by_10k = sum(f is not None and f <= 10_000 for f in firsts)
            reached = [f for f in firsts if f is not None]
            first = f"{int(np.median(reached))} ({len(reached)}/{len(curves)})" if reached else f"never (0/{len(curves)})"
            wall = np.nanmean([c["wall_seconds"] for c in curves])
            rows.append(
                f"| {env_id} | {name} (`{conf}`) | {len(curves)} of {len(seeds)} | {' / '.join(at)} "
                f"| {np.mean(finals):.3f}; {np.min(finals):.3f} | {by_10k}/{len(curves)} | {first} | {wall / 60:.0f} min |"
            )
    return "\n".join(rows)


def bc_report(part: str, seeds: range) -> str:
    env_id = BC_PARTS[part]
    results = load(part, seeds)
    if not results:
        return f"BC from 1000 pixel demonstrations ({env_id}): not run yet."
    rates = np.array([r["success"] for r in results])
    target = "; target >= 0.9" if env_id == FIXED else ""  # the target is for the fixed target
    return (
        f"BC from 1000 pixel demonstrations ({env_id}, {len(results)} of {len(seeds)} seeds, 200 episodes each): "
        f"success {rates.mean():.3f} (seeds {', '.join(f'{r:.3f}' for r in rates)}{target}), "
        f"{np.mean([r['n_epochs'] for r in results]):.0f} epochs, "
        f"{np.mean([r['wall_seconds'] for r in results]) / 60:.1f} min per clone (no env step)."
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--part", nargs="+", choices=[*BC_PARTS, *PARTS], default=[*BC_PARTS, *PARTS])
    parser.add_argument("--methods", nargs="+", choices=list(METHODS), default=list(METHODS))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--report", action="store_true", help="only write the section from the results kept")
    args = parser.parse_args()
    seeds = range(1, args.seeds + 1)
    if not args.report:
        for part in (part for part in args.part if part in BC_PARTS):
            for seed in seeds:
                bc_alone(part, seed)
        grid = [run for part in args.part if part in PARTS for run in runs(part, args.methods, seeds)]
        if grid:
            print(run_all(grid, RESULTS, -1, n_jobs=args.n_jobs, after=record))
    note = (
        f"`python benchmarks/pixels.py --seeds {args.seeds}` ({machine()}; then `--report`). Stock `rl_zoo3.train`, "
        f"a checkpoint every {SAVE_FREQ} steps evaluated on {N_CURVE} episodes, the final model on {N_FINAL} others."
    )
    bc_lines = [line for part in BC_PARTS for line in (bc_report(part, seeds), "")]
    write_section("pixels", "\n".join([note, "", *bc_lines, grid_report(seeds)]))


if __name__ == "__main__":
    main()
