"""Fetch tasks: TD3 + HER against TD3 + HER + demonstrations (+ Q-filtered BC term), through rl_zoo3.train.

Both from the shipped YAMLs (``hyperparams/td3_her.yml`` and ``hyperparams/td3_her_demos.yml``,
the entries of ``--env``: the same TD3/HER settings, rl_zoo3's TQC settings for FetchPush and
FetchPickAndPlace made to fit 2 CPU cores), seeds 1-3, the YAML's budget (FetchPush-v4 50 000 env
steps, FetchPickAndPlace-v4 100 000), a deterministic evaluation of 20 episodes every 5000 steps.
Resumable: finished runs are kept (``benchmarks/results/fetch_learning``, FetchPush-v4, and
``fetch_learning_<env>`` for the others). ``--n-jobs`` runs at a time, one torch thread each;
``--settings`` picks a subset (the report is written only when every setting has its runs).

FetchPush-v4 also runs two ablations of its demo entry, generated from it under
``results/fetch_learning/yaml``: 100 demonstrations instead of 500 (the entry's earlier setting),
and 100 demonstrations with BC initialisation of the actor, 1000 steps of critic pre-heating and
the actor's learning rate warmed up over 2000 steps (``learning_starts`` 0, as pre-heating needs).
And the two best methods of "Random targets: beyond DDPGfD" against the demo entry: DDPGfD (the
entry without its BC term) and the residual on a cloned base (``residual_settings``; the base is
``sb3-demos bc``'s clone from the entry's 500 demonstrations, made once under ``models/``).
"""

from __future__ import annotations

import argparse
import copy
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import gymnasium_robotics
from report import machine, write_section
from zoo_runs import Run, evaluations, run_all, shipped_settings, wall_seconds, write_variant

gym.register_envs(gymnasium_robotics)  # this process collects the demo recipe before the runs start
SETTINGS = {"TD3 + HER (vanilla)": "td3_her.yml", "TD3 + HER + demos + Q-filtered BC": "td3_her_demos.yml"}
BUDGETS = {"FetchPush-v4": 50_000, "FetchPickAndPlace-v4": 100_000}
TARGETS = {"FetchPush-v4": 0.9, "FetchPickAndPlace-v4": 0.8}
RESULTS = Path(__file__).resolve().parent / "results"
DEMOS_100 = {"path": "demos/FetchPush-v4_fetch_100.npz", "n_episodes": 100}
ABLATIONS = {
    "FetchPush-v4": {
        "TD3 + HER + 100 demos + Q-filtered BC": "demos100",
        "TD3 + HER + 100 demos + BC init + pre-heating + Q-filtered BC": "bcinit_preheat",
        "TD3 + HER + demos, no BC term (DDPGfD)": "ddpgfd",
        "residual TD3 on a base cloned from the 500 demos (no HER)": "residual_bc",
    }
}
BASE = "models/bc_td3_FetchPush-v4.zip"  # the residual's base, relative to the runs' working directory
RESIDUAL_SCALE = 0.5


def ablation(name: str, env_id: str) -> dict[str, Any]:
    """The settings of one ablation of ``td3_her_demos.yml``'s entry for ``env_id`` (see the module docstring)."""
    if name == "residual_bc":
        return residual_settings(env_id)
    settings = shipped_settings("td3_her_demos.yml", env_id)
    if name == "ddpgfd":
        settings["callback"] = ["sb3_demos.DemoBufferCallback"]
        return settings
    demos = {**settings["replay_buffer_kwargs"]["demos"], **DEMOS_100}
    settings["replay_buffer_kwargs"]["demos"] = demos
    q_filtered = {"sb3_demos.BCRegularizerCallback": {"demos": demos, "alpha": 2.5, "q_filter": True}}
    settings["callback"] = ["sb3_demos.DemoBufferCallback", q_filtered]
    if name == "bcinit_preheat":
        settings["learning_starts"] = 0
        bc = {"demos": demos, "n_epochs": 50, "batch_size": 256, "patience": 5, "progress_bar": False}
        actor_lr = {"learning_rate": settings["learning_rate"], "warmup_steps": 2000, "warmup_start": 1000}
        settings["callback"][1:1] = [
            {"sb3_demos.BCCallback": bc},
            {"sb3_demos.PreheatCallback": {"n_steps": 1000}},
            {"sb3_demos.ActorLearningRateCallback": actor_lr},
        ]
    return copy.deepcopy(settings)


def residual_settings(env_id: str) -> dict[str, Any]:
    """Residual TD3 on :data:`BASE` with ``td3_her.yml``'s TD3 settings, without HER.

    HER would relabel the goal the base acted on, so a stored residual would no longer be
    relative to the base's action (``ResidualActionWrapper``'s docstring). The agent's
    exploration noise is the vanilla entry's 0.1 in env action units (0.1 / scale in residual
    units), pre-heating 1000 steps at twice that noise (``learning_starts`` 0, as pre-heating
    needs): untuned choices, the Reacher residual entry's recipe carried over.
    """
    settings = shipped_settings("td3_her.yml", env_id)
    del settings["replay_buffer_class"], settings["replay_buffer_kwargs"]
    settings["policy"] = "sb3_demos.ResidualMultiInputTD3Policy"
    settings["noise_std"] = round(settings["noise_std"] / RESIDUAL_SCALE, 6)
    settings["learning_starts"] = 0
    settings["env_wrapper"] = [{"sb3_demos.ResidualActionWrapper": {"base": BASE, "residual_scale": RESIDUAL_SCALE}}]
    settings["callback"] = [{"sb3_demos.PreheatCallback": {"n_steps": 1000, "noise_scale": 2.0}}]
    return settings


def prepare_base(root: Path, env_id: str) -> None:
    """Clone the residual's base once with ``sb3-demos bc`` from the demo entry's 500 demonstrations."""
    import subprocess
    import sys

    from sb3_demos.data.recipes import DemoRecipe
    from zoo_runs import worker_env

    if (root / BASE).exists():
        return
    demos = shipped_settings("td3_her_demos.yml", env_id)["replay_buffer_kwargs"]["demos"]
    DemoRecipe.from_spec({**demos, "path": str(root / demos["path"])}).load_or_collect(progress_bar=False)
    conf = str(Path(__file__).resolve().parents[1] / "hyperparams" / "td3_her.yml")
    command = [sys.executable, "-m", "sb3_demos.cli", "bc", "--algo", "td3", "--env", env_id, "--conf-file", conf,
               "--demos", demos["path"], "--output", BASE, "--gym-packages", "gymnasium_robotics",
               "--no-progress-bar"]  # fmt: skip
    subprocess.run(command, cwd=root, env=worker_env(), check=True)


def settings_of(env_id: str, root: Path) -> dict[str, str]:
    """Label -> YAML (a file of hyperparams/ or a generated ablation) of every setting run on ``env_id``."""
    generated = {
        label: write_variant(root / "yaml" / f"{name}.yml", env_id, ablation(name, env_id))
        for label, name in ABLATIONS.get(env_id, {}).items()
    }
    return {**SETTINGS, **generated}


def results_root(env_id: str) -> Path:
    """Where the runs of ``env_id`` are kept (FetchPush-v4 keeps its first folder name)."""
    return RESULTS / ("fetch_learning" if env_id == "FetchPush-v4" else f"fetch_learning_{env_id}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="FetchPush-v4", choices=sorted(BUDGETS))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--eval-freq", type=int, default=5000)
    parser.add_argument("--n-jobs", type=int, default=2)
    names = [
        *(Path(conf).stem for conf in SETTINGS.values()),
        *(n for ablations in ABLATIONS.values() for n in ablations.values()),
    ]
    parser.add_argument("--settings", nargs="+", choices=sorted(names), help="a subset (default: all of --env's)")
    args = parser.parse_args()
    env_id, n_timesteps, target, root = args.env, BUDGETS[args.env], TARGETS[args.env], results_root(args.env)
    settings = settings_of(env_id, root)
    runs = [
        Run("td3", env_id, conf, seed, n_timesteps, Path(conf).stem, ("--eval-episodes", "20"),
            gym_packages=("gymnasium_robotics",))
        for conf in settings.values()
        for seed in range(1, args.seeds + 1)
    ]  # fmt: skip
    chosen = [run for run in runs if args.settings is None or run.label in args.settings]
    if any(run.label == "residual_bc" and not run.finished(root) for run in chosen):
        prepare_base(root, env_id)
    note = run_all(chosen, root, args.eval_freq, n_jobs=args.n_jobs)
    if not all(run.finished(root) for run in runs):
        print("not every setting has its runs yet: no report written")
        return
    checkpoints = list(range(args.eval_freq, n_timesteps + 1, args.eval_freq))
    rows = [
        "| setting | seed | " + " | ".join(f"{step // 1000}k" for step in checkpoints) + f" | first >= {target} | wall s |",
        "|---|---|" + "---|" * len(checkpoints) + "---|---|",
    ]
    for label, conf in settings.items():
        for run in (r for r in runs if r.conf == conf):
            curve = evaluations(run, root)
            success = dict(zip(curve["timesteps"].tolist(), curve["success"].tolist(), strict=True))
            reached = [step for step in checkpoints if success.get(step, 0.0) >= target]
            cells = " | ".join(f"{success[step]:.2f}" if step in success else "-" for step in checkpoints)
            wall = wall_seconds(run, root)
            wall_cell = "-" if math.isnan(wall) else f"{wall:.0f}"
            rows.append(f"| {label} | {run.seed} | {cells} | {reached[0] if reached else 'not reached'} | {wall_cell} |")
    header = (
        f"Command: `python benchmarks/fetch_learning.py --env {env_id} --seeds {args.seeds}` ({machine()}; {note}). "
        f"`{env_id}`, TD3 from the shipped YAMLs, eval success over 20 deterministic episodes every "
        f"{args.eval_freq} env steps (seeds 1-{args.seeds}); rl_zoo3's own budget for this task is 1e6 steps "
        f"(TQC), {1e6 / n_timesteps:.0f}x this one. Wall seconds: a run's training process, evaluations "
        "included, with another run beside it on the two cores."
    )
    name = "fetch_push.png" if env_id == "FetchPush-v4" else f"{env_id.split('-')[0].lower()}.png"
    figure = save_figure(runs, settings, root, Path(__file__).resolve().parents[1] / "docs" / "figures" / name, env_id)
    title = "## Goal-conditioned manipulation" if env_id == "FetchPush-v4" else f"### {env_id}"
    markdown = title + "\n\n" + header + "\n\n" + "\n".join(rows)
    markdown += f"\n\n![{env_id}: eval success against env steps, every setting](figures/{figure.name})"
    write_section("fetch-learning" if env_id == "FetchPush-v4" else f"fetch-learning-{env_id}", markdown)


def save_figure(runs: list[Run], settings: dict[str, str], root: Path, path: Path, env_id: str) -> Path:
    """Eval success against env steps: every seed thin, the mean over seeds thick, per setting."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6.5, 5))
    colors = ("tab:gray", "tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")
    for (label, conf), color in zip(settings.items(), colors[: len(settings)], strict=True):
        curves = [evaluations(run, root) for run in runs if run.conf == conf]
        for curve in curves:
            ax.plot(curve["timesteps"], curve["success"], color=color, alpha=0.35, linewidth=1)
        length = min(len(curve["timesteps"]) for curve in curves)
        mean = np.mean([curve["success"][:length] for curve in curves], axis=0)
        ax.plot(curves[0]["timesteps"][:length], mean, color=color, linewidth=2.5, label=f"{label} (mean of {len(curves)})")
    ax.axhline(TARGETS[env_id], color="black", linestyle=":", linewidth=1)
    ax.set(xlabel="env steps", ylabel="eval success (20 episodes)", ylim=(-0.03, 1.03), title=env_id)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8)  # below: the curves fill the axes
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


if __name__ == "__main__":
    main()
