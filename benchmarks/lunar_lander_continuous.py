"""LunarLanderContinuous-v3: vanilla TD3 (rl_zoo3's settings) against TD3 + the demo buffer from Gymnasium's heuristic.

The same expert as ``benchmarks/lunar_lander.py`` (``gymnasium.envs.box2d.lunar_lander.heuristic``),
50 episodes with action noise std 0.1 (the recipe of the ``LunarLanderContinuous-v3`` entry of
``hyperparams/td3_ddpgfd.yml``, collected once). Two settings, seeds 1-5:

* **TD3 (vanilla)**: ``hyperparams/td3.yml``, rl_zoo3 2.9.2's own entry (learning_starts 10000);
* **TD3 + demo buffer**: ``hyperparams/td3_ddpgfd.yml``, the same settings plus the demo buffer (a
  quarter of every batch);
* **BC + pre-heating + BC term + demo buffer**: ``hyperparams/td3_bc.yml``, the same settings and
  buffer plus the cloned actor at the start, 2000 steps of pre-heating, the actor's rate 1e-4
  (warmed up) and the Q-filtered BC term; learning_starts 0 (see the entry's comment).

Both evaluate the deterministic policy on 10 episodes every 2500 env steps (rl_zoo3's eval env).
rl_zoo3's budget is 3e5 env steps; one run of its [400, 300] networks costs ~12 min per 30 000
steps here, so both settings run ``--n-timesteps`` (default 30 000: the issue's target, >= 200 by
30 000 steps on 5/5 seeds, is read there). TD3 has no schedule that depends on the budget: a
shorter run is the first part of the longer one.

Resumable, like ``benchmarks/lunar_lander.py`` (whose results folder, recorded curves and
``record`` it shares); ``--report`` writes the section ``lunar-lander-continuous``.
"""

from __future__ import annotations

import argparse

import numpy as np
from lunar_lander import RESULTS, checkpoint_cells, header, load, record
from report import machine, write_section
from zoo_runs import Run, run_all

ENV_ID = "LunarLanderContinuous-v3"
EVAL_FREQ = 2500
SETTINGS = {
    "td3_continuous": ("TD3 (vanilla, rl_zoo3's settings)", "td3.yml"),
    "ddpgfd_continuous": ("TD3 + demo buffer (50 heuristic episodes)", "td3_ddpgfd.yml"),
    "bc_continuous": ("BC + pre-heating + BC term + demo buffer", "td3_bc.yml"),
}


def runs(seeds: range, settings: list[str], n_timesteps: int) -> list[Run]:
    return [
        Run("td3", ENV_ID, SETTINGS[key][1], seed, n_timesteps, key, extra=("--eval-episodes", "10"))
        for seed in seeds
        for key in settings
    ]


def report(seeds: range, n_timesteps: int) -> str:
    checkpoints = [step for step in (10_000, 20_000, 30_000, 50_000, 100_000) if step <= n_timesteps]
    rows = header(checkpoints, ["seeds >= 200 by 30k", "first >= 200 (median)", "never < 200 after first", "wall per run"])
    for key, (name, conf) in SETTINGS.items():
        curves = load(key, seeds)
        if not curves:
            rows.append(f"| {name} (`{conf}`) | 0 of {len(seeds)} | " + "not run yet | " * (len(checkpoints) + 4))
            continue
        cells = checkpoint_cells(curves, checkpoints)
        firsts = [
            next((t for t, r in zip(c["timesteps"], c["returns"], strict=True) if r >= 200), None) for c in curves.values()
        ]
        by_30k = sum(f is not None and f <= 30_000 for f in firsts)
        kept = sum(
            f is not None and all(r >= 200 for t, r in zip(c["timesteps"], c["returns"], strict=True) if t >= f)
            for f, c in zip(firsts, curves.values(), strict=True)
        )
        reached = [f for f in firsts if f is not None]
        first = f"{int(np.median(reached))} ({len(reached)}/{len(curves)})" if reached else f"never (0/{len(curves)})"
        wall = np.nanmean([c["wall_seconds"] for c in curves.values()])
        held = f"{kept}/{len(reached)}" if reached else "-"
        rows.append(
            f"| {name} (`{conf}`) | {len(curves)} of {len(seeds)} | " + " | ".join(cells)
            + f" | {by_30k}/{len(curves)} | {first} | {held} | {wall / 60:.1f} min |"
        )  # fmt: skip
    return "\n".join(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--settings", nargs="+", choices=list(SETTINGS), default=list(SETTINGS))
    parser.add_argument("--n-timesteps", type=int, default=30_000)
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--report", action="store_true", help="only write the table from the runs kept")
    args = parser.parse_args()
    seeds = range(1, args.seeds + 1)
    if not args.report:
        print(run_all(runs(seeds, args.settings, args.n_timesteps), RESULTS, EVAL_FREQ, n_jobs=args.n_jobs, after=record))
    write_section(
        "lunar-lander-continuous",
        "\n".join(
            [
                f"`python benchmarks/lunar_lander_continuous.py --seeds {args.seeds} --n-timesteps {args.n_timesteps}` "
                f"({machine()}; then `--report`). Deterministic evaluation of 10 episodes every {EVAL_FREQ} env steps, "
                f"{args.n_timesteps} env steps for both settings (rl_zoo3's budget is 3e5; see the script's docstring).",
                "",
                report(seeds, args.n_timesteps),
            ]
        ),
    )


if __name__ == "__main__":
    main()
