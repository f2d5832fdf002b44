"""Tuning the demonstration methods: ``sb3-demos tune`` studies, re-measured on fresh seeds.

    python benchmarks/tuning_studies.py [--studies ddpgfd residual] [--n-trials 30] [--workers 2] [--seeds 5]

For each study: ``--workers`` processes of ``sb3-demos tune`` share one Optuna study in an SQLite
file (``benchmarks/results/tuning/studies.db``) until it has ``--n-trials`` trials (pruned ones
count, as in rl_zoo3's ``--max-total-trials``), on ``ReacherPenaltyRandomSparse-v0`` with the
shipped YAML entry, 10 000 env steps per trial, 5 evaluations of 100 episodes (the objective is
rl_zoo3's: the mean return of the last one), TPE with 10 random start-up trials, median pruner.
Then the best trial's settings are written into a copy of the entry as it was when the study ran
(``yaml/{study}_shipped.yml``, kept: the baseline stays put after the tuned settings are shipped),
and both (10 000 steps) are trained on fresh seeds (101 ..) in the same invocation and evaluated
as in ``beyond_ddpgfd.py``: checkpoints every 1000 steps on 200 fixed episodes, the final model on
1000 held-out episodes. Resumable: a study continues where it stopped (trials a killed worker left
running are marked failed and not counted), finished runs and evaluations are kept.
"""

from __future__ import annotations

import argparse
import copy
import json
import shutil
import subprocess
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from beyond_ddpgfd import ENV_ID, base_path, evaluate, prepare_bases
from report import machine, write_section
from seed_cells import cell_row
from stats import bootstrap_ci
from zoo_runs import Run, prepare_demos, run_all, shipped_settings, worker_env, write_variant

ROOT = Path(__file__).resolve().parent / "results" / "tuning"
STORAGE = f"sqlite:///{ROOT / 'studies.db'}"
STUDIES: dict[str, dict[str, Any]] = {
    "ddpgfd": {"label": "DDPGfD", "conf": "td3_ddpgfd.yml", "fix": {}},
    # the shipped entry's gamma 0.9 (see its header) is outside rl_zoo3's TD3 range [0.97, 0.9999]:
    # fixed, so the study searches around the measured setting instead of away from it
    "residual": {"label": "residual on the cloned base", "conf": "td3_residual_bc.yml", "fix": {"one_minus_gamma": 0.1}},
}
STUDY_FLAGS = (
    "-n", "10000", "--n-evaluations", "5", "--eval-episodes", "100",
    "--sampler", "tpe", "--pruner", "median", "--n-startup-trials", "10",
)  # fmt: skip
N_TIMESTEPS, SAVE_FREQ, N_FIXED, N_HELD_OUT, FIRST_SEED = 10_000, 1000, 200, 1000, 101


def study_command(name: str, worker: int, n_trials: int) -> list[str]:
    """One worker of a study (run from ``ROOT``, where the YAML's relative demo and base paths resolve)."""
    spec = STUDIES[name]
    fixed = [f"{key}={value}" for key, value in spec["fix"].items()]
    return [
        str(Path(sys.executable).parent / "sb3-demos"), "tune", "--algo", "td3", "--env", ENV_ID,
        "--conf-file", str(Path(__file__).resolve().parents[1] / "hyperparams" / spec["conf"]), *STUDY_FLAGS,
        "--n-trials", str(n_trials), "--max-total-trials", str(n_trials), "--seed", str(worker),
        "--storage", STORAGE, "--study-name", f"{ENV_ID}-{name}", "--log-folder", f"logs/study-{name}-w{worker}",
        *(["--fix", *fixed] if fixed else []),
    ]  # fmt: skip


def shown_command(name: str, n_trials: int) -> str:
    """The study's command as a user types it (for the YAML header and the report)."""
    spec = STUDIES[name]
    fixed = " --fix " + " ".join(f"{k}={v}" for k, v in spec["fix"].items()) if spec["fix"] else ""
    return (
        f"sb3-demos tune --algo td3 --env {ENV_ID} --conf-file hyperparams/{spec['conf']} {' '.join(STUDY_FLAGS)} "
        f"--n-trials {n_trials} --max-total-trials {n_trials} --seed <worker> --storage sqlite:///studies.db "
        f"--study-name {ENV_ID}-{name}{fixed}"
    )


def load_study(name: str) -> Any:
    import optuna

    return optuna.load_study(study_name=f"{ENV_ID}-{name}", storage=STORAGE)


def run_study(name: str, n_trials: int, n_workers: int) -> float:
    """Run the workers until the study has ``n_trials`` trials; return this invocation's wall seconds."""
    from optuna.trial import TrialState

    try:
        study = load_study(name)
    except KeyError:
        study = None
    if study is not None:  # trials a killed worker left running would count towards the total forever
        for trial in study.get_trials(states=[TrialState.RUNNING]):
            study._storage.set_trial_state_values(trial._trial_id, TrialState.FAIL)
        counted = study.get_trials(states=[TrialState.COMPLETE, TrialState.PRUNED])
        if len(counted) >= n_trials:
            return 0.0
    env = worker_env()
    start = time.perf_counter()
    workers = []
    for worker in range(1, n_workers + 1):
        out = (ROOT / f"study-{name}-w{worker}.txt").open("a")
        workers.append(subprocess.Popen(study_command(name, worker, n_trials), cwd=ROOT, env=env, stdout=out, stderr=out))
        time.sleep(2.0)  # the first worker creates the study's tables
    codes = [worker.wait() for worker in workers]
    if any(codes):
        raise RuntimeError(f"study {name}: workers exited with {codes}; see {ROOT}/study-{name}-w*.txt")
    return time.perf_counter() - start


def prepare(names: list[str]) -> None:
    """The demonstrations and the cloned base the shipped entries read, under ``ROOT``."""
    ROOT.mkdir(parents=True, exist_ok=True)
    for name in names:
        baseline_conf(name)
        conf = str(Path(__file__).resolve().parents[1] / "hyperparams" / STUDIES[name]["conf"])
        prepare_demos(ROOT, [Run("td3", ENV_ID, conf, 0, N_TIMESTEPS, name)])
    if "residual" in names:
        # the shipped entry's base, made as its header says: BC of the td3 model on 50 IK demos
        # (noise 0.1, seed 0): beyond_ddpgfd's regime R2 base
        shipped = shipped_settings(STUDIES["residual"]["conf"], ENV_ID)["env_wrapper"][0]
        target = ROOT / next(iter(shipped.values()))["base"]
        if not target.exists():
            prepare_bases(ROOT, ["R2"])
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(ROOT / base_path("R2"), target)


def settings_from_trial(params: dict[str, Any], entry: dict[str, Any]) -> dict[str, Any]:
    """A YAML entry with one trial's parameters written in, as that trial trained.

    rl_zoo3's TD3 sampler is replayed on the parameters (``FixedTrial``), as its objective ran it:
    its keys replace the entry's (``policy_kwargs`` becomes just the sampled ``net_arch``; without a
    sampled noise type the entry's noise stays), and the demonstration knobs are written where
    ``sb3-demos tune`` writes them.

    :param params: the trial's ``params``
    :param entry: the YAML entry the study ran (not changed)
    :return: the new entry
    """
    import optuna
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_SAMPLER

    from sb3_demos.cli.knobs import apply_knobs, resolve_search_space

    settings = copy.deepcopy(entry)
    replay: Any = optuna.trial.FixedTrial(params)  # rl_zoo3's samplers are typed for Trial; FixedTrial has its suggest_*
    with warnings.catch_warnings():  # a value fixed outside rl_zoo3's range (--fix): known, and warned of at the study
        warnings.filterwarnings("ignore", message=".* is out of the range of the distribution")
        sampled = HYPERPARAMS_SAMPLER["td3"](replay, 2, 1, {"using_her_replay_buffer": False})
    for key, value in sampled.items():
        if key == "policy_kwargs":
            settings[key] = f"dict(net_arch={value['net_arch']})"
        elif key == "action_noise":
            settings["noise_type"], settings["noise_std"] = params["noise_type"], float(params["noise_std"])
        else:
            settings[key] = value.item() if isinstance(value, np.generic) else value
    space = resolve_search_space(settings, {})
    apply_knobs(replay, space, settings, settings.get("callback"), settings.get("env_wrapper"))
    return settings


def baseline_conf(name: str) -> Path:
    """``yaml/{name}_shipped.yml``: the shipped entry at the studies' budget, written the first time (at the study)."""
    path = ROOT / "yaml" / f"{name}_shipped.yml"
    if not path.exists():
        write_variant(path, ENV_ID, {**shipped_settings(STUDIES[name]["conf"], ENV_ID), "n_timesteps": N_TIMESTEPS})
    return path


def remeasure_runs(name: str, n_seeds: int) -> dict[str, list[Run]]:
    """The entry as the study found it and the best trial's settings, at the studies' budget, on fresh seeds.

    The baseline is the entry as it was when the studies ran, kept in ``yaml/{name}_shipped.yml``
    (written once): after the tuned settings are shipped, a rerun still compares against the old ones.
    """
    baseline = baseline_conf(name)
    entry = yaml.safe_load(baseline.read_text())[ENV_ID]
    best = load_study(name).best_trial
    tuned = write_variant(ROOT / "yaml" / f"{name}_tuned.yml", ENV_ID, settings_from_trial(best.params, entry))
    seeds = range(FIRST_SEED, FIRST_SEED + n_seeds)
    extra = ("--save-freq", str(SAVE_FREQ))
    return {
        kind: [Run("td3", ENV_ID, str(conf), seed, N_TIMESTEPS, f"{name}-{kind}", extra) for seed in seeds]
        for kind, conf in (("shipped", baseline), ("tuned", tuned))
    }


def study_summary(name: str) -> dict[str, Any]:
    from optuna.trial import TrialState

    study = load_study(name)
    states = [trial.state for trial in study.trials]
    complete = [t for t in study.trials if t.state == TrialState.COMPLETE]
    spans = [(t.datetime_complete - t.datetime_start).total_seconds() for t in study.trials if t.datetime_complete]
    starts = [t.datetime_start for t in study.trials if t.datetime_start]
    ends = [t.datetime_complete for t in study.trials if t.datetime_complete]
    return {
        "complete": states.count(TrialState.COMPLETE),
        "pruned": states.count(TrialState.PRUNED),
        "failed": states.count(TrialState.FAIL),
        "values": sorted((t.value for t in complete), reverse=True),
        "trial_seconds": float(np.median(spans)) if spans else float("nan"),
        "span_minutes": (max(ends) - min(starts)).total_seconds() / 60 if ends else float("nan"),
    }


def verdict(shipped: np.ndarray, tuned: np.ndarray) -> tuple[float, float, float, bool]:
    """Paired (same seeds) difference tuned - shipped of held-out success: mean, 95% bootstrap CI, and whether it wins.

    The tuned settings win when the interval's lower end is above 0.
    """
    difference = tuned - shipped
    low, high = bootstrap_ci(difference, np.mean)
    return float(np.mean(difference)), float(low), float(high), bool(low > 0)


def describe(settings: dict[str, Any], shipped: dict[str, Any], prefix: str = "") -> str:
    """The keys the tuned entry changes, ``key: shipped -> tuned`` (a mapping's changed keys as ``key.sub``)."""
    changes = []
    for key, value in settings.items():
        old = shipped.get(key)
        if old == value:
            continue
        if isinstance(value, dict) and isinstance(old, dict):
            changes.append(describe(value, old, f"{prefix}{key}."))
        elif isinstance(value, list):
            changes.append(f"`{prefix}{key}`: {json.dumps(value)}")
        else:
            changes.append(f"`{prefix}{key}`: {_short(old)} -> {_short(value)}")
    return "; ".join(changes)


def _short(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--studies", nargs="+", choices=list(STUDIES), default=list(STUDIES))
    parser.add_argument("--n-trials", type=int, default=30)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--only-studies", action="store_true", help="run the studies, not the re-measurement")
    args = parser.parse_args()
    prepare(args.studies)
    walls = {}
    for name in args.studies:
        walls[name] = run_study(name, args.n_trials, args.workers)
        print(f"study {name}: {walls[name]:.0f} s in this invocation", flush=True)
    if args.only_studies:
        return
    cells = {name: remeasure_runs(name, args.seeds) for name in args.studies}
    checkpoints = list(range(SAVE_FREQ, N_TIMESTEPS + 1, SAVE_FREQ))
    import torch as th

    th.set_num_threads(1)

    def after(run: Run) -> None:
        evaluate(run, ROOT, checkpoints, N_FIXED, N_HELD_OUT)

    start = time.perf_counter()
    all_runs = [run for runs in cells.values() for kind in runs.values() for run in kind]
    note = run_all(all_runs, ROOT, eval_freq=-1, n_jobs=args.workers, after=after)
    rows = [
        f"Command: `python benchmarks/tuning_studies.py --n-trials {args.n_trials} --workers {args.workers} --seeds "
        f"{args.seeds}` ({machine()}; re-measurement: {note}, {time.perf_counter() - start:.0f} s with its evaluations). "
        f"`{ENV_ID}`, TD3. Each study: {args.workers} `sb3-demos tune` workers on one SQLite study; trials of "
        f"{N_TIMESTEPS} env steps, objective the mean return over 100 episodes at the last of 5 evaluations, "
        "TPE (10 random start-up trials), median pruner. Re-measured: the shipped entry and the best trial's "
        f"settings, both at {N_TIMESTEPS} steps, seeds {FIRST_SEED}-{FIRST_SEED + args.seeds - 1} (none used in the "
        "studies, whose trials rl_zoo3 leaves unseeded), checkpoints every 1000 steps on 200 fixed episodes, the "
        "final model on 1000 held-out episodes (as in the section above). The tuned settings win when the 95% "
        "bootstrap interval of the paired (same seed) held-out difference is above 0.",
        "",
    ]
    for name in args.studies:
        spec, summary = STUDIES[name], study_summary(name)
        baseline = yaml.safe_load((ROOT / "yaml" / f"{name}_shipped.yml").read_text())[ENV_ID]
        tuned = yaml.safe_load((ROOT / "yaml" / f"{name}_tuned.yml").read_text())[ENV_ID]
        best = load_study(name).best_trial
        results = {
            kind: [evaluate(run, ROOT, checkpoints, N_FIXED, N_HELD_OUT) for run in runs] for kind, runs in cells[name].items()
        }
        held = {kind: np.array([r["held_out"] for r in res]) for kind, res in results.items()}
        mean, low, high, wins = verdict(held["shipped"], held["tuned"])
        values = summary["values"]
        rows += [
            f"**{spec['label']}** (`hyperparams/{spec['conf']}`): `{shown_command(name, args.n_trials)}` "
            f"(one per worker, `--seed 1` and `2`). {summary['complete']} trials complete, {summary['pruned']} pruned, "
            f"{summary['failed']} failed (a killed worker's); median trial {summary['trial_seconds']:.0f} s, "
            f"first start to last end {summary['span_minutes']:.0f} min. Objective of the complete trials: best "
            f"{values[0]:.1f} (trial {best.number}), median {np.median(values):.1f}, worst {values[-1]:.1f}.",
            "",
            f"Best trial's changes to the entry: {describe(tuned, baseline)}.",
            "",
            "| settings | seeds | held-out success, IQM [95% CI] | first >= 0.9 (steps, median) "
            "| wall s to it (median) | lowest after it |",
            "|---|---|---|---|---|---|",
            cell_row("shipped", results["shipped"], checkpoints),
            cell_row(f"best trial ({best.number})", results["tuned"], checkpoints),
            "",
            f"Held-out success per seed ({FIRST_SEED}-{FIRST_SEED + args.seeds - 1}): shipped "
            + ", ".join(f"{v:.3f}" for v in held["shipped"])
            + "; tuned "
            + ", ".join(f"{v:.3f}" for v in held["tuned"])
            + ". "
            + f"Tuned - shipped, paired over seeds: {mean:+.3f} [{low:+.3f}, {high:+.3f}]: "
            + (
                "**the tuned settings win**: shipped in the YAML, the study's command in its header."
                if wins
                else "no win on fresh seeds: the YAML keeps its settings."
            ),
            "",
        ]
        (ROOT / f"{name}_verdict.json").write_text(
            json.dumps({"wins": wins, "difference": [mean, low, high], "trial": best.number})
        )
    write_section("tuning", "## Tuning the demonstration methods with `sb3-demos tune`\n\n" + "\n".join(rows))


if __name__ == "__main__":
    main()
