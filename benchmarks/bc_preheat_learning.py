"""BC initialisation with and without critic pre-heating (issue: BC + pre-heating).

    python benchmarks/bc_preheat_learning.py --seeds 5 --n-timesteps 3000

For TD3 and DDPG on ReacherPenaltySparse-v0 and ReacherPenalty-v0, three settings, one rl_zoo3
run per seed, deterministic evaluation every 100 steps:

* ``recipe``: hyperparams/{algo}_bc.yml as shipped (BC from 1000 IK demos, 600 pre-heating
  steps, actor lr 1e-4, BC term in the actor loss);
* ``no pre-heating``: the same with ``PreheatCallback(n_steps=0)`` (the report's Fig. 14 drop);
* ``no BC term``: pre-heating (and the actor lr warm-up) but no BC term in the actor loss,
  which is closest to the report's recipe (run folder label: ``report``).

The ablation YAMLs are generated from the shipped ones into the results folder. The cloned
policy's own success is the eval success during pre-heating (the actor is frozen until step
600); "no collapse" = after step 600 the eval success never falls below half of it.
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import numpy as np
import yaml
from report import machine, write_section
from zoo_runs import REPO, Run, evaluations, run_all

ENV_IDS = ("ReacherPenaltySparse-v0", "ReacherPenalty-v0")
SETTINGS = ("recipe", "no pre-heating", "report")
DISPLAY = {"recipe": "recipe", "no pre-heating": "no pre-heating", "report": "no BC term"}


def ablation(algo: str, setting: str, root: Path) -> str:
    if setting == "recipe":
        return f"{algo}_bc.yml"
    config = yaml.safe_load((REPO / "hyperparams" / f"{algo}_bc.yml").read_text())
    for env_config in config.values():
        callbacks = []
        for callback in env_config["callback"]:
            ((name, kwargs),) = callback.items()
            if setting == "report" and name.endswith("BCRegularizerCallback"):
                continue
            kwargs = copy.deepcopy(kwargs)
            if setting == "no pre-heating" and name.endswith("PreheatCallback"):
                kwargs["n_steps"] = 0
            callbacks.append({name: kwargs})
        env_config["callback"] = callbacks
    path = root / f"{algo}_bc_{setting.replace(' ', '_').replace('-', '_')}.yml"
    root.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return str(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--n-timesteps", type=int, default=3000)
    parser.add_argument("--eval-freq", type=int, default=100)
    parser.add_argument("--algos", nargs="+", default=["td3", "ddpg"])
    parser.add_argument("--root", type=Path, default=REPO / "benchmarks" / "results" / "bc_preheat")
    args = parser.parse_args()
    runs = [
        Run(algo, env_id, ablation(algo, setting, args.root), seed, args.n_timesteps, setting.replace(" ", "_"))
        for algo in args.algos
        for env_id in ENV_IDS
        for setting in SETTINGS
        for seed in range(args.seeds)
    ]
    timing = run_all(runs, args.root, args.eval_freq)
    rows = [
        "| env | algo | setting | BC policy success (seeds) | no collapse after step 600 | worst eval success after 600 "
        "| eval success at 3000 (>= 0.9) | final eval return (mean) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for env_id in ENV_IDS:
        for algo in args.algos:
            bc_success = {}
            for run in runs:
                if run.algo == algo and run.env_id == env_id and run.label == "recipe":
                    curve = evaluations(run, args.root)
                    bc_success[run.seed] = float(curve["success"][curve["timesteps"] <= 600].mean())
            for setting in SETTINGS:
                curves = {
                    r.seed: evaluations(r, args.root)
                    for r in runs
                    if (r.algo, r.env_id, r.label) == (algo, env_id, setting.replace(" ", "_"))
                }
                after = {s: c["success"][c["timesteps"] > 600] for s, c in curves.items()}
                kept = sum(bool((after[s] >= 0.5 * bc_success[s]).all()) for s in curves)
                worst = np.mean([after[s].min() for s in curves])
                final = sum(c["success"][-1] >= 0.9 for c in curves.values())
                ret = np.mean([c["returns"][-1] for c in curves.values()])
                bc = np.mean(list(bc_success.values()))
                rows.append(
                    f"| `{env_id}` | {algo} | {DISPLAY[setting]} | {bc:.0%} | {kept}/{len(curves)} | {worst:.2f} "
                    f"| {final}/{len(curves)} | {ret:.1f} |"
                )
    header = (
        f"Command: `python benchmarks/bc_preheat_learning.py --seeds {args.seeds} --n-timesteps {args.n_timesteps}` "
        f"(deterministic eval every {args.eval_freq} steps on a separate env; {timing}; {machine()})."
    )
    write_section("bc-preheat-learning", header + "\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
