"""The source report's method comparison (its Figs. 24-27), rerun through ``rl_zoo3.train``.

    python benchmarks/compare_methods.py                      # everything: 5 seeds, 3000 steps
    python benchmarks/compare_methods.py --studies main       # only the method grid
    python benchmarks/compare_methods.py --n-timesteps 10000  # longer runs (own results folder)

Main grid (``main``): vanilla (``hyperparams/{algo}.yml``), policy replacement = BC + critic
pre-heating (``{algo}_bc.yml``), residual on the IK expert (``{algo}_residual.yml``) and DDPGfD
with demo ratio 0.5 (``{algo}_ddpgfd.yml``), for DDPG and TD3, on ``ReacherPenalty-v0`` (dense)
and ``ReacherPenaltySparse-v0`` (sparse), every YAML as shipped. Side studies (TD3 on the sparse
reward unless ``--side-algos``/``--side-envs`` say otherwise): ``demos``, 50 instead of 1000
demonstrations for BC + pre-heating and DDPGfD (BC from 50 demos with ``behaviour_clone``'s
defaults, since 50 epochs of two minibatches under-fit); ``ratio``, DDPGfD with demo ratio 0,
0.2, 0.5, 0.8, 1.0 and a ratio decaying linearly from 1.0 to 0.0 over the run. Side-study YAMLs
are generated from the shipped ones into the results folder.

Measured per run: rl_zoo3's deterministic evaluation on a separate env every ``--eval-freq``
steps (one episode: the fixed-target env and the policy are deterministic), and, through
``monitor_kwargs`` info keywords, every training episode's final end-effector distance, success
and penalty-zone steps: the report's metric is the final distance at the end of training
episodes (with exploration noise). Runs go two at a time, skip what is already finished
(resumable) and print progress.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from compare_report import write_report
from zoo_runs import REPO, Run, evaluations, run_all, shipped_settings, training_episodes, write_variant

ENV_IDS = {"dense": "ReacherPenalty-v0", "sparse": "ReacherPenaltySparse-v0"}
METHODS = {"vanilla": "{algo}.yml", "bc": "{algo}_bc.yml", "residual": "{algo}_residual.yml", "ddpgfd": "{algo}_ddpgfd.yml"}
RATIOS = (0.0, 0.2, 0.5, 0.8, 1.0, "decay")
MONITOR = "monitor_kwargs:dict(info_keywords=('distance','is_success','penalty_steps'))"


@dataclass(frozen=True)
class Setting:
    """One cell of a study: method (and its variant) x algorithm x reward type."""

    study: str
    method: str
    variant: str
    algo: str
    reward: str

    @property
    def label(self) -> str:
        return self.method if self.variant == "shipped" else f"{self.method}_{self.variant}"


def _replace_demos(spec: dict[str, Any], n_episodes: int) -> dict[str, Any]:
    spec = dict(spec, n_episodes=n_episodes)
    spec["path"] = spec["path"].replace("_1000.npz", f"_{n_episodes}.npz")
    return spec


def variant_conf(setting: Setting, root: Path) -> str:
    """The shipped YAML, or a generated variant of it written under ``root/confs``."""
    shipped = METHODS[setting.method].format(algo=setting.algo)
    if setting.variant == "shipped":
        return shipped
    env_config = shipped_settings(shipped, ENV_IDS[setting.reward])
    if setting.variant == "50demos":
        buffer_kwargs = env_config.get("replay_buffer_kwargs")
        if buffer_kwargs:
            buffer_kwargs["demos"] = _replace_demos(buffer_kwargs["demos"], 50)
        for callback in env_config.get("callback") or []:
            if not isinstance(callback, dict):  # a bare class name has no demos
                continue
            ((name, kwargs),) = callback.items()
            if isinstance(kwargs, dict) and "demos" in kwargs:
                kwargs["demos"] = _replace_demos(kwargs["demos"], 50)
                if name.endswith("bc.BCCallback"):
                    for key in ("n_epochs", "batch_size", "patience"):
                        kwargs.pop(key, None)
    elif setting.variant.startswith("ratio"):
        ratio = setting.variant.removeprefix("ratio")
        if ratio == "decay":
            env_config["replay_buffer_kwargs"].update(
                demo_ratio=1.0, demo_ratio_end=0.0, demo_ratio_decay_steps=int(env_config["n_timesteps"])
            )
        else:
            env_config["replay_buffer_kwargs"]["demo_ratio"] = float(ratio)
    else:
        raise ValueError(f"unknown variant {setting.variant!r}")
    return write_variant(
        root / "confs" / f"{setting.algo}_{setting.label}_{setting.reward}.yml", ENV_IDS[setting.reward], env_config
    )


def settings(studies: list[str], algos: list[str], side_algos: list[str], side_envs: list[str]) -> list[Setting]:
    cells = []
    if "main" in studies:
        cells += [Setting("main", m, "shipped", a, r) for r in ENV_IDS for a in algos for m in METHODS]
    if "demos" in studies:
        for reward in side_envs:
            for algo in side_algos:
                for method in ("bc", "ddpgfd"):
                    cells += [Setting("demos", method, v, algo, reward) for v in ("shipped", "50demos")]
    if "ratio" in studies:
        for reward in side_envs:
            for algo in side_algos:
                cells += [Setting("ratio", "ddpgfd", "shipped" if r == 0.5 else f"ratio{r}", algo, reward) for r in RATIOS]
    return cells


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--studies", nargs="+", default=["main", "demos", "ratio"], choices=["main", "demos", "ratio"])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--n-timesteps", type=int, default=3000)
    parser.add_argument("--eval-freq", type=int, default=100)
    parser.add_argument("--algos", nargs="+", default=["ddpg", "td3"])
    parser.add_argument("--side-algos", nargs="+", default=["td3"])
    parser.add_argument("--side-envs", nargs="+", default=["sparse"], choices=list(ENV_IDS))
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--root", type=Path, default=None, help="results folder (default benchmarks/results/compare_<n>)")
    parser.add_argument("--no-write", action="store_true", help="print the report instead of writing docs/")
    args = parser.parse_args()
    root = args.root or REPO / "benchmarks" / "results" / f"compare_{args.n_timesteps}"

    cells = settings(args.studies, args.algos, args.side_algos, args.side_envs)
    runs: dict[Setting, list[Run]] = {}
    for cell in cells:
        conf = variant_conf(cell, root)
        runs[cell] = [
            Run(cell.algo, ENV_IDS[cell.reward], conf, seed, args.n_timesteps, cell.label, ("--hyperparams", MONITOR))
            for seed in range(args.seeds)
        ]
    # the wall time of the invocation that ran a study's runs is kept in the results folder, so
    # rereading finished runs (a resumed or repeated invocation) does not overwrite it
    timing_file = root / "wall_times.json"
    timings = json.loads(timing_file.read_text()) if timing_file.exists() else {}
    for study in args.studies:  # the main grid first and timed on its own (its wall time is a target)
        todo = sorted({r for c, rs in runs.items() if c.study == study for r in rs}, key=lambda r: (r.label, r.seed))
        start = time.perf_counter()
        note = run_all(todo, root, args.eval_freq, n_jobs=args.n_jobs)
        print(f"{study}: {time.perf_counter() - start:.0f} s")
        if not note.startswith("0 runs") or study not in timings:
            timings[study] = note
    timing_file.write_text(json.dumps(timings, indent=1))
    timings = {study: timings[study] for study in args.studies}

    results = {
        cell: [{"eval": evaluations(run, root), "train": training_episodes(run, root)} for run in cell_runs]
        for cell, cell_runs in runs.items()
    }
    write_report(results, timings, args, print_only=args.no_write)


if __name__ == "__main__":
    main()
