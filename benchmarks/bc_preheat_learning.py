"""BC initialisation with and without critic pre-heating (issue: BC + pre-heating).

    python benchmarks/bc_preheat_learning.py --seeds 5 --n-timesteps 3000

For TD3 and DDPG on ReacherPenaltySparse-v0 and ReacherPenalty-v0, three settings, one rl_zoo3
run per seed, deterministic evaluation every 100 steps:

* ``recipe``: hyperparams/{algo}_bc.yml as shipped (BC from 1000 IK demos, 600 pre-heating
  steps, actor lr 1e-4 warmed up from 0 over steps 600-1600, BC term in the actor loss);
* ``no pre-heating``: the same with ``PreheatCallback(n_steps=0)`` and the actor lr warm-up
  starting at step 0 (a warm-up from step 600 would hold the actor's rate at 0, i.e. freeze it,
  for the first 600 steps: pre-heating by another name);
* ``no BC term``: pre-heating and the warm-up but no BC term in the actor loss, which is closest
  to the report's recipe (run folder label: ``report``);
* ``BC only``: neither pre-heating nor the BC term (warm-up from step 0): the report's recipe
  without pre-heating, its Fig. 14 drop.

The ablation YAMLs are generated from the shipped ones into the results folder. The cloned
policy's own success is the recipe run's eval success before step 600
(the actor is frozen until then; the same seed clones the same actor in every setting); "no
collapse" = once the actor is released (step 600 with pre-heating, step 0 without) the eval
success never falls below half of it.
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import numpy as np
import yaml
from report import machine, write_section
from zoo_runs import REPO, Run, evaluations, kept_task, run_all

ENV_IDS = ("ReacherPenaltySparse-v0", "ReacherPenalty-v0")
SETTINGS = ("recipe", "no preheat", "report", "bc only")
DISPLAY = {"recipe": "recipe", "no preheat": "no pre-heating", "report": "no BC term", "bc only": "BC only"}


def ablation(algo: str, setting: str, root: Path) -> str:
    if setting == "recipe":
        return f"{algo}_bc.yml"
    config = yaml.safe_load((REPO / "hyperparams" / f"{algo}_bc.yml").read_text())
    for env_config in config.values():
        callbacks = []
        for callback in env_config["callback"]:
            ((name, kwargs),) = callback.items()
            if setting in ("report", "bc only") and name.endswith("BCRegularizerCallback"):
                continue
            kwargs = copy.deepcopy(kwargs)
            if setting in ("no preheat", "bc only"):
                if name.endswith("PreheatCallback"):
                    kwargs["n_steps"] = 0
                if name.endswith("ActorLearningRateCallback"):
                    kwargs["warmup_start"] = 0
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
        "| env | algo | setting | BC policy success (seeds) | no collapse after release | worst eval success after release "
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
                release = 600 if setting in ("recipe", "report") else 0  # when the actor starts to move
                after = {s: c["success"][c["timesteps"] > release] for s, c in curves.items()}
                kept = sum(kept_task(c, bc_success[s], release) for s, c in curves.items())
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
