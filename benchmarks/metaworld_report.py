"""The Meta-World grid's report: the sections ``metaworld-experts``, ``metaworld-clones`` and ``metaworld`` of
docs/benchmarks.md and the figure ``docs/figures/metaworld.png``, from what :mod:`metaworld_grid` keeps in git.

The paths are read as ``grid.RECORDED`` and ``grid.FIGURE`` when a report is written, so they are set in one place.
"""

from __future__ import annotations

import json
from typing import Any

import metaworld_grid as grid
import numpy as np
from metaworld_grid import (
    CLONE_SIZES, EXPERT_SEED, IBRL_TASKS, METHODS, N_CURVE, N_EXPERT, N_FINAL, PARTS,
    PROPOSAL_TABLES, SAVE_FREQ, SELECTING, load,
)  # fmt: skip
from report import machine, write_section
from stats import bootstrap_ci, iqm
from zoo_runs import first_at


def clones_report() -> str:
    path = grid.RECORDED / "clones.json"
    if not path.exists():
        return "BC alone: not measured yet (`--part clone`)."
    rates = json.loads(path.read_text())
    header = " | ".join(f"{n} episodes" for n in CLONE_SIZES)
    rows = [f"| task | {header} |", "|---|" + "---|" * len(CLONE_SIZES)]
    for task in IBRL_TASKS:
        cells = [f"{rates[f'{task}/{n}']['success']:.2f}" if f"{task}/{n}" in rates else "not run yet" for n in CLONE_SIZES]
        rows.append(f"| {task} | " + " | ".join(cells) + " |")
    return "\n".join(
        [
            f"`python benchmarks/metaworld_demos.py --part clone` ({machine()}): BC alone (no env step) of "
            f"`{METHODS['td3'][1]}`'s actor on successful scripted episodes, the cloning settings of "
            f"`{METHODS['ibrl'][1]}`; success on {N_EXPERT} held-out placements (reset seeds {EXPERT_SEED} ..).",
            "",
            *rows,
        ]
    )


def experts_report() -> str:
    path = grid.RECORDED / "experts.json"
    if not path.exists():
        return "Not measured yet: `python benchmarks/metaworld_demos.py --part experts`."
    rates = json.loads(path.read_text())
    ordered = sorted(rates.items(), key=lambda item: item[1]["success"])
    rows = ["| task | scripted policy's success | task | scripted policy's success |", "|---|---|---|---|"]
    half = (len(ordered) + 1) // 2
    for left, right in zip(ordered[:half], [*ordered[half:], None], strict=False):
        cells = f"| {left[0]} | {left[1]['success']:.2f} |"
        cells += f" {right[0]} | {right[1]['success']:.2f} |" if right else " | |"
        rows.append(cells)
    values = np.array([r["success"] for r in rates.values()])
    seconds = sum(r["seconds"] for r in rates.values())
    return "\n".join(
        [
            f"`python benchmarks/metaworld_demos.py --part experts` ({machine()}): Meta-World's scripted policy of "
            f"each of the {len(rates)} tasks through its `MetaWorld-<task>` id (100 env steps of 2 simulator steps, the "
            f"episode ends on success), {N_EXPERT} held-out placements each (reset seeds {EXPERT_SEED} ..). Median "
            f"{np.median(values):.2f}; {np.sum(values >= 0.9)} of {len(values)} tasks at >= 0.9, lowest "
            f"{ordered[0][0]} {ordered[0][1]['success']:.2f}; {seconds / 60:.1f} min in all.",
            "",
            *rows,
        ]
    )


def grid_report(parts: list[str]) -> str:
    """The grid's table per part: a row per task and method that has run on any of the part's tasks.

    A method with no kept curve on any task of a part gets no rows there (the grid's methods are not all meant
    for every part) but is named below the table; one that has run on some tasks reads "not run yet" on the rest.
    """
    lines = []
    for part in parts:
        tasks, n_timesteps, n_seeds, n_demos = PARTS[part]
        kept = {(task, method): load(method, task, n_seeds) for task in tasks for method in METHODS}
        ran = [method for method in METHODS if any(kept[task, method] for task in tasks)]
        if not ran:
            lines += [f"`--part {part}` ({len(tasks)} tasks): not run yet.", ""]
            continue
        budget = f"{n_timesteps // 1000}k"
        lines += [
            f"**{n_demos} demonstrations, {n_timesteps} env steps, {n_seeds} seeds.** Held-out success "
            f"({N_FINAL} placements, final model), IQM [95% CI] over seeds; first checkpoint at >= 0.9 on "
            f"{N_CURVE} held-out placements (median over the seeds that reach it). Wall per run: the mean "
            "time of the training run alone (not its evaluation), two runs at a time, on the machines of "
            "several sessions (up to about 2x apart in speed): a rough cost, not a comparison of methods.",
            "",
            "| task | method | seeds | final held-out success | >= 0.9 by 20k "
            f"| >= 0.9 by {budget} | first >= 0.9 | wall per run |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for task in tasks:
            for method in ran:
                lines.append(grid_row(task, method, kept[task, method], n_seeds, n_timesteps))
        absent = [f"`{method}` ({METHODS[method][1]})" for method in METHODS if method not in ran]
        if absent:
            lines += ["", f"Not run on any task of this part: {', '.join(absent)}."]
        lines += [*proposals_report(part), ""]
    return "\n".join(lines)


def grid_row(task: str, method: str, results: list[dict[str, Any]], n_seeds: int, n_timesteps: int) -> str:
    """A task's row of a method in :func:`grid_report`'s table, from its kept curves."""
    name = METHODS[method][0]
    if not results:
        return f"| {task} | {name} | 0 of {n_seeds} | not run yet | | | | |"
    finals = np.array([r["final"] for r in results])
    low, high = bootstrap_ci(finals, iqm) if len(finals) > 1 else (finals[0], finals[0])
    firsts = [first_at(r, 0.9) for r in results]
    by = [sum(f is not None and f <= limit for f in firsts) for limit in (20_000, n_timesteps)]
    reached = [f for f in firsts if f is not None]
    first = f"{int(np.median(reached))} ({len(reached)}/{len(results)})" if reached else "never"
    wall = np.nanmean([r["wall_seconds"] for r in results]) / 60
    return (
        f"| {task} | {name} | {len(results)} of {n_seeds} | {iqm(finals):.2f} [{low:.2f}, {high:.2f}] | "
        f"{by[0]}/{len(results)} | {by[1]}/{len(results)} | {first} | {wall:.1f} min |"
    )


def proposals_report(part: str) -> list[str]:
    """The two proposals of the selecting methods (:data:`SELECTING`) on their own, per task of a part."""
    return [line for method in SELECTING for line in proposals_table(part, method)]


def proposals_table(part: str, method: str) -> list[str]:
    """A selecting method's two proposals on their own, per task of a part (its runs that have them measured)."""
    tasks, _, n_seeds, _ = PARTS[part]
    rows = []
    for task in tasks:
        results = [r for r in load(method, task, n_seeds) if "rl_only" in r]
        if not results:
            continue
        best = [int(np.argmax(r["success"])) for r in results]
        cells = [
            np.mean([r["final"] for r in results]),
            np.mean([r["final_rl_only"] for r in results]),
            np.mean([r["il_only"] for r in results]),
            np.mean([max(r["rl_only"]) for r in results]),
            np.mean([r["success"][b] for r, b in zip(results, best, strict=True)]),
            np.mean([r["il_share"][b] for r, b in zip(results, best, strict=True)]),
            np.mean([r["il_share"][-1] for r in results]),
        ]
        rows.append(f"| {task} | {len(results)} | " + " | ".join(f"{value:.2f}" for value in cells) + " |")
    if not rows:
        return []
    intro, header = PROPOSAL_TABLES[method]
    return ["", intro, "", header, "|---|---|---|---|---|---|---|---|---|", *rows]


def figure(parts: list[str]) -> bool:
    """Success against steps for every task with a recorded run (nothing drawn when there is none).

    Four panels a row, one colour per method in every panel, the mean over the seeds with their range shaded; the
    scripted policy's own rate (``experts.json``, 50 placements) dotted, 0.9 dashed; one legend for all panels.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = {
        task: {method: load(method, task, PARTS[part][2]) for method in METHODS} for part in parts for task in PARTS[part][0]
    }
    tasks = [task for task, results in cells.items() if any(results.values())]
    if not tasks:
        return False
    experts_path = grid.RECORDED / "experts.json"
    experts = json.loads(experts_path.read_text()) if experts_path.exists() else {}
    n_cols = min(4, len(tasks))
    n_rows = -(-len(tasks) // n_cols)
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.2 * n_cols + 0.5, 2.6 * n_rows + 0.8), squeeze=False)
    handles: dict[str, Any] = {}
    for ax, task in zip(axes.flat, tasks, strict=False):
        for colour, (method, (name, _)) in enumerate(METHODS.items()):
            results = cells[task][method]
            if results:
                steps, curves = results[0]["timesteps"], np.array([r["success"] for r in results])
                (handles[name],) = ax.plot(steps, curves.mean(0), color=f"C{colour}")
                ax.fill_between(steps, curves.min(0), curves.max(0), color=f"C{colour}", alpha=0.2)
        if task in experts:
            handles["scripted policy alone"] = ax.axhline(experts[task]["success"], color="black", lw=1, ls=":")
        n_seeds = [len(results) for results in cells[task].values() if results]
        seeds = f"{min(n_seeds)}" if min(n_seeds) == max(n_seeds) else f"{min(n_seeds)}-{max(n_seeds)}"
        ax.set_title(f"{task} ({seeds} seed{'s' if max(n_seeds) > 1 else ''})", fontsize=9)
        ax.set_ylim(-0.02, 1.02)
        ax.axhline(0.9, color="grey", lw=0.5, ls="--")
        ax.set_xlabel("env steps")
    for ax in axes.flat[len(tasks) :]:
        ax.set_visible(False)
    for row in axes:
        row[0].set_ylabel(f"held-out success\n({N_CURVE} placements)")
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=3, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.5 / (2.6 * n_rows + 0.8), 1, 1))
    grid.FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(grid.FIGURE, dpi=90)
    plt.close(fig)
    return True


def write_report() -> None:
    """Write the three sections of docs/benchmarks.md and the figure from the kept curves and rates."""
    write_section("metaworld-experts", experts_report())
    write_section("metaworld-clones", clones_report())
    parts = list(PARTS)
    drawn = figure(parts)
    note = (
        f"`python benchmarks/metaworld_demos.py --part ibrl more` ({machine()}; then `--report`). Stock `rl_zoo3.train`, "
        f"a checkpoint every {SAVE_FREQ} steps."
    )
    write_section("metaworld", "\n".join([note, "", grid_report(parts)] + (["![](figures/metaworld.png)"] if drawn else [])))
