"""DAgger against plain behaviour cloning, with the number of expert-labelled episodes each one used.

    python benchmarks/dagger.py [--seeds 5] [--env ReacherPenaltyRandomSparse-v0|FetchPickAndPlace-v4]

Every model is the one ``sb3-demos bc`` / ``sb3-demos dagger`` build: TD3 from the shipped YAML's
entry (``hyperparams/td3.yml``; ``td3_her.yml`` for the Fetch task, whose ``normalize: true``
makes a ``VecNormalize`` env), seeds 0 .. seeds-1. Demonstrations: the IK expert (the scripted
Fetch expert) with action noise 0.1, collection seed 0; the 50 initial episodes of DAgger are the
``BC, 50 demos`` set. Settings:

* BC from 50, 200 and 1000 demonstrations (``behaviour_clone`` defaults: at most 200 epochs,
  batch 256, patience 20; 1000 demos with the ``*_bc.yml`` budget, 50 epochs of batch 512,
  patience 5, as in ``benchmarks/bc_quality.py``);
* DAgger with its defaults (6 rounds of 25 episodes after the 50 demos: 200 labelled episodes,
  beta 0.5, noise 0.1), and the textbook variant (the same rounds with beta 0: only the learner
  acts; no noise).

The defaults were chosen in a pilot on model seeds 0-4 and held-out episodes 20 000-20 999
(rounds x episodes 3 x 50, 6 x 25, 15 x 10; beta 0, 0.5, 0.75, a linear decay; noise 0, 0.1,
0.2; relabelling the initial demos; retraining from scratch each round; longer BC): this script
measures on other seeds and episodes, model seeds 5 .. 4 + seeds and held-out episodes from
reset seed 30 000 (1000 of them; 200 for the Fetch task), with the expert's own success on the
same episodes. Resumable: one JSON per run
under ``benchmarks/results/dagger``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from bc_quality import success
from report import machine, write_section
from stats import bootstrap_ci, iqm

from sb3_demos.methods.bc import behaviour_clone
from sb3_demos.data.collection import collect_demos
from sb3_demos.methods.dagger import dagger
from sb3_demos.data.demos import DemoDataset
from sb3_demos.data.experts import load_expert
from sb3_demos.hyperparams import get_path
from sb3_demos.cli.zoo import import_env_packages, make_zoo_model

ROOT = Path(__file__).resolve().parent / "results" / "dagger"
CONF = {"ReacherPenaltyRandomSparse-v0": "td3.yml", "FetchPickAndPlace-v4": "td3_her.yml"}
EXPERT = {"ReacherPenaltyRandomSparse-v0": "ik", "FetchPickAndPlace-v4": "fetch"}
HELD_OUT = {"ReacherPenaltyRandomSparse-v0": 1000, "FetchPickAndPlace-v4": 200}
FIRST_SEED = 30_000  # held-out episodes; the pilot that chose the defaults used 20 000 ..
FIRST_MODEL_SEED = 5  # the pilot used model seeds 0-4
BC_1000 = {"n_epochs": 50, "batch_size": 512, "patience": 5}
SETTINGS: dict[str, tuple[str, dict[str, Any]]] = {  # file name: (label, setting)
    "bc50": ("BC, 50 demos", {"demos": 50}),
    "bc200": ("BC, 200 demos", {"demos": 200}),
    "bc1000": ("BC, 1000 demos", {"demos": 1000, "bc": BC_1000}),
    "dagger": ("DAgger, 50 demos + 6 x 25 episodes (defaults: beta 0.5, noise 0.1)", {"demos": 50, "dagger": {}}),
    "dagger_beta0": (
        "DAgger, 50 demos + 6 x 25 episodes, beta 0, no noise",
        {"demos": 50, "dagger": {"beta": 0.0, "noise_std": 0.0}},
    ),
}


def demos(env_id: str, n: int) -> DemoDataset:
    path = ROOT / "demos" / f"{env_id}_{EXPERT[env_id]}_{n}.npz"
    if path.exists():
        return DemoDataset.load(path)
    dataset = collect_demos(env_id, expert=EXPERT[env_id], n_episodes=n, noise_std=0.1, seed=0, progress_bar=False, verbose=0)
    dataset.save(path)
    return dataset


def one_run(env_id: str, name: str, seed: int) -> dict[str, Any]:
    path = ROOT / env_id / f"{name}_{seed}.json"
    if path.exists():
        return dict(json.loads(path.read_text()))
    label, setting = SETTINGS[name]
    start = time.perf_counter()
    model = make_zoo_model("td3", env_id, str(get_path(CONF[env_id].removesuffix(".yml"))), seed=seed)
    data = demos(env_id, setting["demos"])
    if "dagger" in setting:
        result = dagger(model, EXPERT[env_id], data, seed=seed, progress_bar=False, verbose=0, **setting["dagger"])
        labelled, fractions = result.n_expert_episodes, result.expert_action_fractions
    else:
        behaviour_clone(model, data, seed=seed, progress_bar=False, verbose=0, **setting.get("bc", {}))
        labelled, fractions = data.n_episodes, []
    train_seconds = time.perf_counter() - start
    record = {
        "label": label, "seed": seed, "labelled_episodes": labelled, "expert_action_fractions": fractions,
        "train_seconds": train_seconds, "held_out": success(model, env_id, HELD_OUT[env_id], first_seed=FIRST_SEED),
    }  # fmt: skip
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record))
    print(f"{env_id} {label} seed {seed}: {record['held_out']:.3f} ({train_seconds:.0f} s)", flush=True)
    return record


def expert_success(env_id: str) -> float:
    import gymnasium as gym

    return success(load_expert(EXPERT[env_id], gym.make(env_id)), env_id, HELD_OUT[env_id], first_seed=FIRST_SEED)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="ReacherPenaltyRandomSparse-v0", choices=sorted(CONF))
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args()
    th.set_num_threads(1)
    import_env_packages(("gymnasium_robotics",) if args.env.startswith("Fetch") else (), args.env)
    start = time.perf_counter()
    seeds = range(FIRST_MODEL_SEED, FIRST_MODEL_SEED + args.seeds)
    records = {label: [one_run(args.env, name, seed) for seed in seeds] for name, (label, _) in SETTINGS.items()}
    n = HELD_OUT[args.env]
    rows = [
        f"| setting | expert-labelled episodes | success on {n} held-out episodes, IQM [95% CI] | per seed | >= 0.99 "
        "| train time per run |",
        "|---|---|---|---|---|---|",
    ]
    for label, runs in records.items():
        values = np.array([run["held_out"] for run in runs])
        low, high = bootstrap_ci(values, iqm)
        rows.append(
            f"| {label} | {runs[0]['labelled_episodes']} | {iqm(values):.3f} [{low:.3f}, {high:.3f}] "
            f"| {', '.join(f'{v:.3f}' for v in values)} | {(values >= 0.99).sum()}/{len(values)} "
            f"| {np.mean([run['train_seconds'] for run in runs]):.0f} s |"
        )
    header = (
        f"Command: `python benchmarks/dagger.py --env {args.env} --seeds {args.seeds}` ({machine()}, one torch "
        f"thread; {time.perf_counter() - start:.0f} s for what was not cached). `{args.env}`, TD3 from "
        f"`hyperparams/{CONF[args.env]}`, model seeds {seeds[0]}-{seeds[-1]}; the expert ({EXPERT[args.env]}) succeeds on "
        f"{expert_success(args.env):.1%} of the same held-out episodes (reset seeds {FIRST_SEED}-{FIRST_SEED + n - 1})."
    )
    title = "## DAgger" if args.env.startswith("Reacher") else f"### DAgger on {args.env}"
    write_section(f"dagger-{args.env}", f"{title}\n\n{header}\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
