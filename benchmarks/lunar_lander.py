"""LunarLander-v3: vanilla DQN against DQfD and against behaviour cloning alone, from Gymnasium's own heuristic.

The expert nobody here wrote: ``gymnasium.envs.box2d.lunar_lander.heuristic`` (``--expert
gymnasium.envs.box2d.lunar_lander:heuristic``), 50 episodes without noise (the recipe of
``hyperparams/dqn_dqfd.yml``, collected once). Three settings, seeds 1-5:

* **DQN (vanilla)**: ``hyperparams/dqn.yml``, rl_zoo3 2.9.2's own LunarLander entry and budget (1e5 env steps);
* **DQfD**: ``hyperparams/dqn_dqfd.yml``, the same settings and budget plus the demo buffer (a
  quarter of every batch), ``DQfDCallback``'s losses and 5000 pre-training steps;
* **BC alone**: ``behaviour_clone`` of the same DQN (``make_zoo_model`` from ``dqn.yml``) on the
  same 50 episodes (cross-entropy on the Q-values, 200 epochs at most, early stopping), no env step.

Both rl_zoo3 settings evaluate the deterministic policy on 10 episodes every 2500 env steps
(rl_zoo3's eval env, the same for both); BC alone is evaluated on 20 episodes of its own. Targets
(the issue's): DQfD mean eval return >= 200 on 5/5 seeds by 20 000 env steps, stretch: never below
200 after 10 000.

Resumable: runs live under ``benchmarks/results/lunar_lander`` (ignored by git) and a finished
run's curve is kept in git under ``benchmarks/recorded/lunar_lander/<setting>/seed<N>.json``,
from which ``--report`` writes the section ``lunar-lander`` of docs/benchmarks.md. ``--n-jobs``
runs at a time, one torch thread each.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from report import machine, write_section
from zoo_runs import REPO, Run, evaluations, prepare_demos, run_all, wall_seconds

ENV_ID = "LunarLander-v3"
BUDGET = 100_000
EVAL_FREQ = 2500
SETTINGS = {"dqn": ("DQN (vanilla, rl_zoo3's settings)", "dqn.yml"), "dqfd": ("DQfD (50 heuristic episodes)", "dqn_dqfd.yml")}
RESULTS = Path(__file__).resolve().parent / "results" / "lunar_lander"
RECORDED = Path(__file__).resolve().parent / "recorded" / "lunar_lander"
DEMOS = "demos/LunarLander-v3_heuristic_50.npz"  # the recipe of dqn_dqfd.yml, relative to RESULTS
CHECKPOINTS = (10_000, 20_000, 50_000, 100_000)


def runs(seeds: range, settings: list[str]) -> list[Run]:
    """The rl_zoo3 runs, seed by seed (so that a partial grid holds pairs)."""
    return [
        Run("dqn", ENV_ID, SETTINGS[key][1], seed, BUDGET, key, extra=("--eval-episodes", "10"))
        for seed in seeds
        for key in settings
    ]


def record(run: Run) -> None:
    """Keep a finished run's curve and wall time in git (small JSON)."""
    curve = evaluations(run, RESULTS)
    path = RECORDED / run.label / f"seed{run.seed}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    data = {
        "timesteps": curve["timesteps"].tolist(),
        "returns": curve["returns"].tolist(),
        "wall_seconds": wall_seconds(run, RESULTS),
    }
    path.write_text(json.dumps(data))


def bc_alone(seed: int) -> None:
    """BC of rl_zoo3's DQN on the 50 heuristic episodes, evaluated on 20 episodes; kept like the runs."""
    import time

    import gymnasium as gym
    import torch as th
    from stable_baselines3.common.evaluation import evaluate_policy

    from sb3_demos import behaviour_clone
    from sb3_demos.cli.zoo import make_zoo_model

    path = RECORDED / "bc" / f"seed{seed}.json"
    if path.exists():
        return
    th.set_num_threads(1)
    t0 = time.perf_counter()
    model = make_zoo_model("dqn", ENV_ID, REPO / "hyperparams" / "dqn.yml", seed=seed)
    result = behaviour_clone(model, str(RESULTS / DEMOS), seed=seed, progress_bar=False, verbose=0)
    env = gym.make(ENV_ID)
    env.reset(seed=10_000 + seed)
    returns, _ = evaluate_policy(model, env, n_eval_episodes=20, deterministic=True, return_episode_rewards=True, warn=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = {
        "returns": [float(r) for r in np.atleast_1d(returns)],
        "n_epochs": len(result.train_losses),
        "wall_seconds": time.perf_counter() - t0,
    }
    path.write_text(json.dumps(data))
    print(f"BC alone seed {seed}: mean return {np.mean(returns):.1f} in {data['wall_seconds']:.0f} s", flush=True)


def load(label: str, seeds: range) -> dict[int, dict]:
    found = {}
    for seed in seeds:
        path = RECORDED / label / f"seed{seed}.json"
        if path.exists():
            found[seed] = json.loads(path.read_text())
    return found


def _at(curve: dict, step: int) -> float:
    timesteps = np.asarray(curve["timesteps"])
    index = np.flatnonzero(timesteps == step)
    return float(np.asarray(curve["returns"])[index[0]]) if len(index) else float("nan")


def header(checkpoints: tuple[int, ...] | list[int], columns: list[str]) -> list[str]:
    """The first two lines of a table of return curves: setting, seeds, one column per checkpoint, then ``columns``."""
    names = ["setting", "seeds", *(f"return at {s // 1000}k (mean; min)" for s in checkpoints), *columns]
    return ["| " + " | ".join(names) + " |", "|" + "---|" * len(names)]


def checkpoint_cells(curves: dict[int, dict], checkpoints: tuple[int, ...] | list[int]) -> list[str]:
    """Mean and minimum over the seeds of the return at each checkpoint (NaN where a curve has no evaluation there)."""
    cells = []
    for step in checkpoints:
        values = np.array([_at(c, step) for c in curves.values()])
        cells.append(f"{values.mean():.0f}; {values.min():.0f}")
    return cells


def report(seeds: range) -> str:
    columns = ["seeds >= 200 by 20k", "never < 200 after 10k", "first >= 200 (median)", "wall per run"]
    rows = header(CHECKPOINTS, columns)
    for key, (name, conf) in SETTINGS.items():
        curves = load(key, seeds)
        if not curves:
            rows.append(f"| {name} (`{conf}`) | 0 of {len(seeds)} | " + "not run yet | " * (len(CHECKPOINTS) + 4))
            continue
        cells = checkpoint_cells(curves, CHECKPOINTS)
        by_20k = sum(
            any(r >= 200 for t, r in zip(c["timesteps"], c["returns"], strict=True) if t <= 20_000) for c in curves.values()
        )
        kept = sum(
            all(r >= 200 for t, r in zip(c["timesteps"], c["returns"], strict=True) if t > 10_000) for c in curves.values()
        )
        firsts = [
            next((t for t, r in zip(c["timesteps"], c["returns"], strict=True) if r >= 200), None) for c in curves.values()
        ]
        reached = [f for f in firsts if f is not None]
        first = f"{int(np.median(reached))} ({len(reached)}/{len(curves)})" if reached else f"never (0/{len(curves)})"
        wall = np.nanmean([c["wall_seconds"] for c in curves.values()])
        rows.append(
            f"| {name} (`{conf}`) | {len(curves)} of {len(seeds)} | " + " | ".join(cells)
            + f" | {by_20k}/{len(curves)} | {kept}/{len(curves)} | {first} | {wall / 60:.1f} min |"
        )  # fmt: skip
    bc = load("bc", seeds)
    if bc:
        means = np.array([np.mean(b["returns"]) for b in bc.values()])
        share = np.mean([np.mean(np.array(b["returns"]) >= 200) for b in bc.values()])
        bc_line = (
            f"BC alone (no env step; 20 evaluation episodes per seed, {len(bc)} seeds): mean return {means.mean():.0f} "
            f"(seeds {means.min():.0f} to {means.max():.0f}), {share:.0%} of the episodes >= 200, "
            f"{np.mean([b['wall_seconds'] for b in bc.values()]):.0f} s per seed."
        )
    else:
        bc_line = "BC alone: not run yet."
    demos_path = RESULTS / DEMOS
    if demos_path.exists():
        from sb3_demos.data.demos import DemoDataset

        returns = DemoDataset.load(demos_path).episode_returns()
        expert_line = (
            f"The heuristic's own 50 episodes (the demonstrations): mean return {returns.mean():.0f}, "
            f"{np.mean(returns >= 200):.0%} >= 200, min {returns.min():.0f}."
        )
    else:
        expert_line = ""
    return "\n".join([*rows, "", bc_line, "", expert_line])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--settings", nargs="+", choices=[*SETTINGS, "bc"], default=[*SETTINGS, "bc"])
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--report", action="store_true", help="only write the table from the runs kept")
    args = parser.parse_args()
    seeds = range(1, args.seeds + 1)
    if not args.report:
        prepare_demos(RESULTS, runs(range(1, 2), ["dqfd"]))  # the recipe, collected once
        if "bc" in args.settings:
            for seed in seeds:
                bc_alone(seed)
        zoo = [key for key in args.settings if key in SETTINGS]
        if zoo:
            print(run_all(runs(seeds, zoo), RESULTS, EVAL_FREQ, n_jobs=args.n_jobs, after=record))
    write_section(
        "lunar-lander",
        "\n".join(
            [
                f"`python benchmarks/lunar_lander.py --seeds {args.seeds}` ({machine()}; then `--report`). "
                f"Deterministic evaluation of 10 episodes every {EVAL_FREQ} env steps, budget {BUDGET} env steps "
                "for both rl_zoo3 settings (the same exploration schedule: it is a fraction of the budget).",
                "",
                report(seeds),
            ]
        ),
    )


if __name__ == "__main__":
    main()
