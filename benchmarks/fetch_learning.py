"""FetchPush-v4: TD3 + HER against TD3 + HER + demonstrations (+ Q-filtered BC term), through rl_zoo3.train.

Both from the shipped YAMLs (``hyperparams/td3_her.yml`` and ``hyperparams/td3_her_demos.yml``,
FetchPush-v4 entries: the same TD3/HER settings, rl_zoo3's TQC settings for FetchPush made to fit
2 CPU cores), seeds 1-3, 50 000 env steps, a deterministic evaluation of 20 episodes every 5000
steps. Resumable: finished runs are kept (``benchmarks/results/fetch_learning``). Two runs at a
time, one torch thread each.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import gymnasium_robotics
from report import machine, write_section
from zoo_runs import Run, evaluations, run_all

gym.register_envs(gymnasium_robotics)  # this process collects the demo recipe before the runs start
ENV_ID = "FetchPush-v4"
SETTINGS = {"TD3 + HER (vanilla)": "td3_her.yml", "TD3 + HER + demos + Q-filtered BC": "td3_her_demos.yml"}
ROOT = Path(__file__).resolve().parent / "results" / "fetch_learning"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--n-timesteps", type=int, default=50_000)
    parser.add_argument("--eval-freq", type=int, default=5000)
    args = parser.parse_args()
    runs = [
        Run("td3", ENV_ID, conf, seed, args.n_timesteps, conf.removesuffix(".yml"), ("--eval-episodes", "20"),
            gym_packages=("gymnasium_robotics",))
        for conf in SETTINGS.values()
        for seed in range(1, args.seeds + 1)
    ]  # fmt: skip
    note = run_all(runs, ROOT, args.eval_freq)
    checkpoints = list(range(args.eval_freq, args.n_timesteps + 1, args.eval_freq))
    rows = [
        "| setting | seed | " + " | ".join(f"{step // 1000}k" for step in checkpoints) + " | first >= 0.9 |",
        "|---|---|" + "---|" * len(checkpoints) + "---|",
    ]
    for label, conf in SETTINGS.items():
        for run in (r for r in runs if r.conf == conf):
            curve = evaluations(run, ROOT)
            success = dict(zip(curve["timesteps"].tolist(), curve["success"].tolist(), strict=True))
            reached = [step for step in checkpoints if success.get(step, 0.0) >= 0.9]
            cells = " | ".join(f"{success[step]:.2f}" if step in success else "-" for step in checkpoints)
            rows.append(f"| {label} | {run.seed} | {cells} | {reached[0] if reached else 'not reached'} |")
    header = (
        f"Command: `python benchmarks/fetch_learning.py --seeds {args.seeds}` ({machine()}; {note}). "
        f"`{ENV_ID}`, TD3 from the shipped YAMLs, eval success over 20 deterministic episodes every "
        f"{args.eval_freq} env steps (seeds 1-{args.seeds}); rl_zoo3's own budget for FetchPush is 1e6 steps "
        f"(TQC), {1e6 / args.n_timesteps:.0f}x this one."
    )
    figure = save_figure(runs, ROOT, Path(__file__).resolve().parents[1] / "docs" / "figures" / "fetch_push.png")
    markdown = "## Goal-conditioned manipulation\n\n" + header + "\n\n" + "\n".join(rows)
    markdown += f"\n\n![FetchPush-v4: eval success against env steps, both settings](figures/{figure.name})"
    write_section("fetch-learning", markdown)


def save_figure(runs: list[Run], root: Path, path: Path) -> Path:
    """Eval success against env steps: every seed thin, the mean over seeds thick, per setting."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 3.5))
    for (label, conf), color in zip(SETTINGS.items(), ("tab:gray", "tab:blue"), strict=True):
        curves = [evaluations(run, root) for run in runs if run.conf == conf]
        for curve in curves:
            ax.plot(curve["timesteps"], curve["success"], color=color, alpha=0.35, linewidth=1)
        length = min(len(curve["timesteps"]) for curve in curves)
        mean = np.mean([curve["success"][:length] for curve in curves], axis=0)
        ax.plot(curves[0]["timesteps"][:length], mean, color=color, linewidth=2.5, label=f"{label} (mean of {len(curves)})")
    ax.axhline(0.9, color="black", linestyle=":", linewidth=1)
    ax.set(xlabel="env steps", ylabel="eval success (20 episodes)", ylim=(-0.03, 1.03), title=ENV_ID)
    ax.legend(loc="center right", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


if __name__ == "__main__":
    main()
