"""Tables and figures of the method comparison (``benchmarks/compare_methods.py``).

Per setting and checkpoint step T: the deterministic eval's success and return at the last eval
point <= T, and over the training episodes that ended in ``(T - 210, T]`` (10 episodes): the
final end-effector distance (the report's metric), the share of episodes that entered a penalty
zone and the share *solved* in the report's sense (within the target radius at the end, no zone
entered). Every cell is the interquartile mean over seeds with a 95 % percentile-bootstrap
interval; eval success cells add how many seeds solved the eval episode. Figures: training
episodes in bins of 105 steps (5 episodes), mean over seeds with a 95 % bootstrap band, as the
report's figures (mean episode reward and final distance).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
from report import BENCHMARKS_MD, machine, write_section
from stats import bootstrap_ci, iqm

FIGURES = BENCHMARKS_MD.parent / "figures"
WINDOW = 210
BIN = 105
METHOD_NAMES = {"vanilla": "vanilla", "bc": "BC + pre-heating", "residual": "residual (IK base)", "ddpgfd": "DDPGfD"}
# The report's reference results: final distance (px) at the end of training episodes, DDPG, 3 trials, 3000 steps
REPORT_DISTANCE = {
    ("sparse", "residual"): "23",
    ("sparse", "bc"): "196",
    ("sparse", "ddpgfd"): "110",
    ("sparse", "vanilla"): "534",
    ("dense", "residual"): "85",
    ("dense", "bc"): "199",
    ("dense", "ddpgfd"): "209",
    ("dense", "vanilla"): "76",
}


def variant_name(study: str, variant: str) -> str:
    """ "shipped" is the YAML as shipped: 1000 demos, ratio 0.5."""
    if variant == "shipped":
        return "1000 demos" if study == "demos" else "ratio 0.5"
    if variant == "ratiodecay":
        return "ratio 1.0 -> 0.0"
    return variant.replace("ratio", "ratio ").replace("50demos", "50 demos")


def at_step(result: dict[str, dict[str, np.ndarray]], step: int) -> dict[str, float]:
    """One run's metrics at env step ``step`` (see the module docstring)."""
    evals, train = result["eval"], result["train"]
    index = np.flatnonzero(evals["timesteps"] <= step)
    if len(index) == 0:
        raise ValueError(f"no eval point at or before step {step}")
    window = (train["timesteps"] > step - WINDOW) & (train["timesteps"] <= step)
    if not window.any():
        raise ValueError(f"no training episode ended in ({step - WINDOW}, {step}]")
    entered = train["penalty_steps"][window] > 0
    return {
        "eval_success": float(evals["success"][index[-1]]),
        "eval_return": float(evals["returns"][index[-1]]),
        "distance": float(train["distance"][window].mean()),
        "zone": float(entered.mean()),
        "solved": float(((train["is_success"][window] > 0) & ~entered).mean()),
    }


def cell(values: list[float], fmt: str) -> str:
    array = np.asarray(values)
    low, high = bootstrap_ci(array)
    return f"{iqm(array):{fmt}} [{low:{fmt}}, {high:{fmt}}]"


def success_cell(values: list[float]) -> str:
    """Eval success (0 or 1 per seed: one deterministic episode) with the count of seeds that solved it."""
    return f"{cell(values, '.2f')} ({sum(v > 0 for v in values)}/{len(values)})"


def bin_ends(n_timesteps: int) -> np.ndarray:
    """Right edges of the figures' bins of training episodes: BIN, 2 * BIN, ... up to n_timesteps."""
    return np.arange(BIN, n_timesteps + BIN, BIN)


def binned(train: dict[str, np.ndarray], n_timesteps: int, key: str) -> np.ndarray:
    """Per bin of ``bin_ends``, the mean of ``key`` over the episodes that ended in it (NaN if none)."""
    ends = bin_ends(n_timesteps)
    which = np.digitize(train["timesteps"], ends, right=True)
    return np.array([train[key][which == b].mean() if (which == b).any() else np.nan for b in range(len(ends))])


def plot_panel(ax: Any, curves: dict[str, list[np.ndarray]], x: np.ndarray, ylabel: str, title: str) -> None:
    for name, runs in curves.items():
        values = np.array(runs)
        kept = ~np.isnan(values).any(axis=0)  # points some seed has no value for (an empty bin)
        values, xs = values[:, kept], x[kept]
        low, high = bootstrap_ci(values, np.mean)
        ax.plot(xs, values.mean(axis=0), label=name)
        ax.fill_between(xs, low, high, alpha=0.2)
    ax.set_title(title, fontsize=9)
    ax.set_ylabel(ylabel, fontsize=8)
    ax.tick_params(labelsize=7)


def figure(panels: list[tuple[str, dict[str, list[dict[str, Any]]]]], n_timesteps: int, path: Path) -> None:
    """Columns = panels (title, {line name: per-seed results}); rows = return, distance, eval success."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, len(panels), figsize=(4.2 * len(panels), 7.5), squeeze=False, sharex=True)
    x = bin_ends(n_timesteps)
    for column, (title, lines) in enumerate(panels):
        for row, (key, ylabel) in enumerate((("returns", "training episode return"), ("distance", "final distance (px)"))):
            curves = {name: [binned(r["train"], n_timesteps, key) for r in results] for name, results in lines.items()}
            plot_panel(axes[row, column], curves, x, ylabel, title)
        success = {name: [r["eval"]["success"] for r in results] for name, results in lines.items()}
        first = next(iter(lines.values()))[0]["eval"]["timesteps"]
        plot_panel(axes[2, column], success, first, "deterministic eval success", title)
        axes[2, column].set_xlabel("env steps", fontsize=8)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=70)
    plt.close(fig)


Row = tuple[list[str], "str | None", list[dict[str, Any]]]


def table(rows: list[Row], steps: list[int], head: list[str], report: bool) -> str:
    """One row per setting: its names, the report's figure (or None) and its per-seed results."""
    columns = [*head]
    columns += [f"eval success @{s}" for s in steps] + [f"final distance px @{s}" for s in steps]
    columns += ["report @3000 (DDPG)"] if report else []
    columns += [f"zone entries @{steps[-1]}", f"solved @{steps[-1]}", f"eval return @{steps[-1]}"]
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for names, reported, results in rows:
        metric = {s: [at_step(r, s) for r in results] for s in steps}
        values = [success_cell([m["eval_success"] for m in metric[s]]) for s in steps]
        values += [cell([m["distance"] for m in metric[s]], ".0f") for s in steps]
        values += [reported or ""] if report else []
        last = metric[steps[-1]]
        values += [cell([m["zone"] for m in last], ".2f"), cell([m["solved"] for m in last], ".2f")]
        values += [cell([m["eval_return"] for m in last], ".0f")]
        lines.append("| " + " | ".join(names + values) + " |")
    return "\n".join(lines)


def write_report(
    results: dict[Any, list[dict[str, Any]]], timings: dict[str, str], args: argparse.Namespace, print_only: bool
) -> None:
    """Tables and figures of every study in ``results`` ({setting: per-seed results}) into docs/."""
    n = args.n_timesteps
    steps = sorted({s for s in (1000, 3000, n) if s <= n})
    suffix = "" if n == 3000 else f"_{n}"
    parts = [
        f"Command: `python benchmarks/compare_methods.py --seeds {args.seeds} --n-timesteps {n}` ({machine()}; "
        f"deterministic eval every {args.eval_freq} steps; cells: IQM over {args.seeds} seeds [95% bootstrap CI]).",
        "",
        "Wall time: " + "; ".join(f"{study}: {note}" for study, note in timings.items()) + ".",
    ]
    main = {c: r for c, r in results.items() if c.study == "main"}
    if main:
        rows: list[Row] = [
            ([reward, c.algo, METHOD_NAMES[c.method]], REPORT_DISTANCE[(reward, c.method)] if c.algo == "ddpg" else None, r)
            for reward in ("sparse", "dense")
            for c, r in main.items()
            if c.reward == reward
        ]
        parts += ["", "### Method grid", "", table(rows, steps, ["reward", "algo", "method"], report=True)]
        for algo in args.algos:
            panels = [
                (
                    f"{algo}, {reward} reward",
                    {METHOD_NAMES[c.method]: r for c, r in main.items() if (c.algo, c.reward) == (algo, reward)},
                )
                for reward in ("dense", "sparse")
            ]
            path = FIGURES / f"compare_{algo}{suffix}.png"
            if not print_only:
                figure(panels, n, path)
            parts += ["", f"![{algo}: methods compared](figures/{path.name})"]
    for study, title in (("demos", "50 vs 1000 demonstrations"), ("ratio", "DDPGfD demo ratio")):
        side = {c: r for c, r in results.items() if c.study == study}
        if not side:
            continue
        rows = [([c.reward, c.algo, METHOD_NAMES[c.method], variant_name(study, c.variant)], None, r) for c, r in side.items()]
        parts += ["", f"### {title}", "", table(rows, steps, ["reward", "algo", "method", "setting"], report=False)]
        for algo, reward in sorted({(c.algo, c.reward) for c in side}):
            lines = {
                f"{METHOD_NAMES[c.method]}, {variant_name(study, c.variant)}": r
                for c, r in side.items()
                if (c.algo, c.reward) == (algo, reward)
            }
            path = FIGURES / f"compare_{study}_{algo}_{reward}{suffix}.png"
            if not print_only:
                figure([(f"{algo}, {reward}: {title}", lines)], n, path)
            parts += ["", f"![{title}](figures/{path.name})"]
    markdown = "\n".join(parts)
    if print_only:
        print(markdown)
    else:
        write_section(f"compare-methods{suffix}", markdown)
