"""Meta-World from a handful of scripted demonstrations: vanilla TD3 against the demonstration methods.

Four parts (``--part``):

* ``experts``: Meta-World's own scripted policy (``--expert metaworld``) on every one of the 50
  tasks, 50 held-out placements each (reset seeds 20 000 ..), through the registered ids (100 env
  steps of 2 simulator steps, ending on success): the demonstrators' own rates;
* ``clone``: behaviour cloning alone (no env step) of ``td3_metaworld.yml``'s actor on 3, 10 and 50
  successful scripted episodes of IBRL's four tasks, with the cloning settings of
  ``td3_metaworld_demos.yml`` (IBRL's: 1000 epochs, no validation split), on 50 held-out placements: how far
  the demonstrations themselves generalise over new placements;
* ``ibrl``: IBRL's four tasks (assembly, box-close, coffee-push, stick-pull) from **3**
  demonstrations, 40 000 env steps, seeds 1-5;
* ``more``: eight more tasks (reach, push, pick-place, door-open, drawer-open, hammer,
  peg-insert-side, disassemble) from 10 demonstrations, 50 000 env steps, seeds 1-3.

Every run is stock ``rl_zoo3.train`` with a shipped YAML (``--methods``): ``td3``
(``hyperparams/td3_metaworld.yml``, vanilla), ``ddpgfd`` (``td3_metaworld_ddpgfd.yml``, the DDPGfD
demo buffer), ``ibrl`` (``td3_metaworld_demos.yml``: IBRL as implemented here, the best demonstration
method found), ``bc`` (``td3_metaworld_bc.yml``: the same demo buffer, starting from the clone, pre-heated, with the
Q-filtered BC term), the same TD3 settings but the demonstrations, and ``residual`` (``td3_metaworld_residual.yml``: residual
TD3 on the scripted policy, which it queries at every step: not a few-demonstration method), and ``gated``
(``td3_metaworld_gated_residual.yml``: that residual gated by its critics, ``sb3_demos.GatedResidualTD3Policy``).
rl_zoo3's own evaluation is off (its eval env is seeded like the training env, so it would replay
training placements); a checkpoint every 2500 steps is evaluated on the same 20 held-out
placements (reset seeds 20 000 ..) and the final model on 100 others (reset seeds 30 000 ..),
deterministic actions.

Resumable: runs live under ``benchmarks/results/metaworld`` (ignored by git); a finished run's
curve is kept in git under ``benchmarks/recorded/metaworld/<method>/<task>/seed<N>.json`` with the
YAML entry it ran (a curve whose entry has changed since does not count: the run runs again), the
experts' rates in ``benchmarks/recorded/metaworld/experts.json``; ``--report`` writes the
sections ``metaworld-experts``, ``metaworld-clones`` and ``metaworld`` of docs/benchmarks.md and the figure
``docs/figures/metaworld.png`` from them. ``--n-jobs`` runs at a time, one torch thread each.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
from ibrl_proposals import proposal_curves
from report import machine, write_section
from stats import bootstrap_ci, iqm
from zoo_runs import Run, checkpoint_success, first_at, run_all, shipped_settings, worker_env

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "metaworld"
RECORDED = HERE / "recorded" / "metaworld"
FIGURE = HERE.parent / "docs" / "figures" / "metaworld.png"
IBRL_TASKS = ("assembly-v3", "box-close-v3", "coffee-push-v3", "stick-pull-v3")
MORE_TASKS = (
    "reach-v3", "push-v3", "pick-place-v3", "door-open-v3", "drawer-open-v3", "hammer-v3", "peg-insert-side-v3",
    "disassemble-v3",
)  # fmt: skip
PARTS = {"ibrl": (IBRL_TASKS, 40_000, 5, 3), "more": (MORE_TASKS, 50_000, 3, 10)}  # tasks, steps, seeds, demos
METHODS = {
    "td3": ("TD3 (vanilla)", "td3_metaworld.yml"),
    "ddpgfd": ("TD3 + the DDPGfD demo buffer (td3_metaworld_ddpgfd.yml)", "td3_metaworld_ddpgfd.yml"),
    "ibrl": ("IBRL as implemented here (td3_metaworld_demos.yml, the best found)", "td3_metaworld_demos.yml"),
    "bc": ("TD3 from the clone + Q-filtered BC term (td3_metaworld_bc.yml)", "td3_metaworld_bc.yml"),
    "residual": ("residual TD3 on the scripted policy (queried every step)", "td3_metaworld_residual.yml"),
    "gated": ("the residual gated by its critics (td3_metaworld_gated_residual.yml)", "td3_metaworld_gated_residual.yml"),
}
SAVE_FREQ, N_CURVE, N_FINAL = 2500, 20, 100
#: the methods that select between two proposals (``IBRLTD3Policy``), each proposal measured alone too: the
#: introduction and header of their table in the report
PROPOSAL_TABLES = {
    "ibrl": (
        "Where IBRL's success comes from (means over the seeds measured): the final model, its RL actor alone and its "
        f"frozen IL policy alone on the {N_FINAL} final placements; on the {N_CURVE} curve placements the RL actor's "
        "best checkpoint, IBRL's best checkpoint and the IL proposal's share of the acting choices there and at the end.",
        "| task | seeds | IBRL final | RL actor alone, final | IL policy alone | RL actor alone, best checkpoint "
        "| IBRL, best checkpoint | IL share there | IL share, last checkpoint |",
    ),
    "gated": (
        "What the gated residual's gate does (means over the seeds measured): the final model, its correction "
        f"always applied (the residual ungated) and no correction (the scripted policy alone) on the {N_FINAL} "
        f"final placements; on the {N_CURVE} curve placements the ungated residual's best checkpoint, the gated "
        "one's and the share of the acting choices that kept the scripted policy's action there and at the end.",
        "| task | seeds | gated final | ungated, final | scripted policy alone | ungated, best checkpoint "
        "| gated, best checkpoint | base share there | base share, last checkpoint |",
    ),
}
SELECTING = tuple(PROPOSAL_TABLES)
CURVE_SEED, FINAL_SEED, EXPERT_SEED, N_EXPERT = 20_000, 30_000, 20_000, 50
CLONE_SIZES = (3, 10, 50)


def env_id(task: str) -> str:
    return f"MetaWorld-{task}"


def runs(part: str, methods: list[str], n_seeds: int | None = None, only: list[str] | None = None) -> list[Run]:
    tasks, n_timesteps, seeds, _ = PARTS[part]
    tasks = tuple(task for task in tasks if only is None or task in only)
    return [
        Run(
            "td3",
            env_id(task),
            METHODS[method][1],
            seed,
            n_timesteps,
            f"{method}-{task}",
            extra=("--save-freq", str(SAVE_FREQ)),
        )
        for seed in range(1, (n_seeds or seeds) + 1)
        for task in tasks
        for method in methods
    ]


def make_envs(task: str, n: int, method: str = "td3") -> list[Any]:
    """``n`` envs of the task as ``method``'s runs see them: wrapped in its YAML entry's ``env_wrapper``.

    The residual's agent acts through :class:`sb3_demos.ResidualActionWrapper` (its action is a correction to
    the scripted policy's), so it must be evaluated through it too, as rl_zoo3's eval env and ``enjoy`` do.
    """
    import gymnasium as gym
    from rl_zoo3.utils import get_wrapper_class

    import sb3_demos_envs  # noqa: F401

    wrapper = get_wrapper_class(dict(shipped_entry(method, task)))
    envs = [gym.make(env_id(task)) for _ in range(n)]
    return envs if wrapper is None else [wrapper(env) for env in envs]


def shipped_entry(method: str, task: str) -> Any:
    """The YAML entry a method's run of a task runs now (its shipped file's settings of the task's id)."""
    return shipped_settings(METHODS[method][1], env_id(task))


def curve_path(method: str, task: str, seed: int) -> Path:
    """Where a run's curve is kept in git."""
    return RECORDED / method / task / f"seed{seed}.json"


def kept_curves(method: str, task: str, seeds: Iterable[int]) -> dict[int, dict[str, Any]]:
    """The curves of ``seeds`` kept in git from the method's current YAML entry (missing or stale ones left out)."""
    entry = shipped_entry(method, task)
    found = {}
    for seed in seeds:
        path = curve_path(method, task, seed)
        data = json.loads(path.read_text()) if path.exists() else None
        if data is not None and data.get("entry") == entry:
            found[seed] = data
    return found


def kept(method: str, task: str, seed: int) -> dict[str, Any] | None:
    """A run's curve kept in git from the method's current YAML entry, or ``None`` (none, or the entry changed since)."""
    return kept_curves(method, task, [seed]).get(seed)


def complete(data: dict[str, Any] | None, method: str) -> bool:
    """Whether a kept curve needs nothing more: an IBRL or gated curve also holds its proposals' (``rl_only``)."""
    return data is not None and (method not in SELECTING or "rl_only" in data)


def to_run(chosen: list[Run]) -> list[Run]:
    """The runs of ``chosen`` whose complete curve is not kept in git from the current YAML entry.

    The run folders under ``RESULTS`` are ignored by git, so a fresh clone has none: without this it would run the
    kept runs again.
    """
    left = []
    for run in chosen:
        method, task = run.label.split("-", 1)
        if not complete(kept(method, task, run.seed), method):
            left.append(run)
    return left


def record(run: Run) -> None:
    """Evaluate a finished run's checkpoints and final model on held-out placements; keep the curve in git.

    The curve is kept with the YAML entry the run ran; a kept curve whose entry has changed since does not count
    (:func:`kept`) and is replaced once the run has run again. An IBRL run also gets
    :func:`ibrl_proposals.proposal_curves` (added to a curve recorded before it was measured, while the run is on
    this disk).
    """
    method, task = run.label.split("-", 1)
    data = kept(method, task, run.seed)
    if not run.finished(RESULTS) or complete(data, method):
        return
    if data is None:
        data = {"entry": shipped_entry(method, task), **evaluate(run, RESULTS, task, method)}
    else:
        data = evaluate(run, RESULTS, task, method, data)
    path = curve_path(method, task, run.seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))


def evaluate(run: Run, root: Path, task: str, method: str, data: dict[str, Any] | None = None) -> dict[str, Any]:
    """The grid's evaluation of a finished run (its checkpoints on N_CURVE held-out placements, the final model on
    N_FINAL others); an IBRL or gated run also gets :func:`ibrl_proposals.proposal_curves` on the same placements.

    :param run: the run, finished under ``root``
    :param root: the folder holding its logs
    :param task: the Meta-World task
    :param method: the method key (:data:`METHODS`): the placements are made through its YAML's wrapper
    :param data: a curve already measured, to complete with the proposal curves only
    :return: the curve
    """
    envs = make_envs(task, N_CURVE, method)
    if data is None:
        data = checkpoint_success(run, root, envs, SAVE_FREQ, (N_CURVE, CURVE_SEED), (N_FINAL, FINAL_SEED))
    if method in SELECTING:
        data.update(proposal_curves(run, root, envs, SAVE_FREQ, (N_CURVE, CURVE_SEED), (N_FINAL, FINAL_SEED)))
    return data


def record_apart(run: Run) -> None:
    """:func:`record` in a process of its own (``--record-run``), as :func:`zoo_runs.run_all`'s ``after``.

    ``run_all`` calls ``after`` in its worker threads: two evaluations there (the paired runs finish together)
    shared one core under the GIL while both training lanes waited; in a process each takes a core. The
    evaluation is the same code on the same placements, so the curves do not change.
    """
    command = [sys.executable, __file__, "--record-run", run.label, str(run.seed)]
    result = subprocess.run(command, env=worker_env(), capture_output=True, text=True)
    if result.returncode != 0:
        print(f"recording {run.label} seed {run.seed} failed:\n{result.stderr[-2000:]}", file=sys.stderr)


def find_run(label: str, seed: int) -> Run:
    """The grid's run of a label (``{method}-{task}``) and seed, whichever part holds it."""
    for part in PARTS:
        for run in runs(part, list(METHODS)):
            if run.label == label and run.seed == seed:
                return run
    raise ValueError(f"no run {label} seed {seed} in the grid")


def measure_experts() -> None:
    """The scripted policy of every task on :data:`N_EXPERT` held-out placements (kept in git, resumable per task)."""
    from bc_quality import batched_success

    from sb3_demos_envs import METAWORLD_TASKS
    from sb3_demos_envs.metaworld_experts import MetaWorldExpert

    path = RECORDED / "experts.json"
    rates = json.loads(path.read_text()) if path.exists() else {}
    for task in METAWORLD_TASKS:
        if task in rates:
            continue
        start = time.perf_counter()
        success = batched_success(MetaWorldExpert(task), make_envs(task, 10), N_EXPERT, EXPERT_SEED)
        rates[task] = {"success": success, "seconds": time.perf_counter() - start}
        print(f"{task}: {success:.2f} in {rates[task]['seconds']:.0f} s", flush=True)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(rates, indent=1))


def measure_clones() -> None:
    """BC alone from :data:`CLONE_SIZES` scripted episodes of each of IBRL's tasks (kept in git, resumable per cell)."""
    import torch as th
    from bc_quality import batched_success
    from zoo_runs import REPO

    from sb3_demos import behaviour_clone
    from sb3_demos.cli.zoo import make_zoo_model
    from sb3_demos.data.recipes import DemoRecipe

    th.set_num_threads(1)
    path = RECORDED / "clones.json"
    rates = json.loads(path.read_text()) if path.exists() else {}
    for task in IBRL_TASKS:
        ibrl = shipped_entry("ibrl", task)
        cloning = dict(ibrl["callback"][1]["sb3_demos.IBRLCallback"])
        recipe = {k: v for k, v in cloning.pop("demos").items() if k != "path"}
        for n in CLONE_SIZES:
            key = f"{task}/{n}"
            if key in rates:
                continue
            start = time.perf_counter()
            demos = DemoRecipe.from_spec(
                {**recipe, "n_episodes": n, "path": str(RESULTS / "demos" / f"{env_id(task)}_metaworld_{n}.npz")}
            ).load_or_collect(progress_bar=False)
            model = make_zoo_model("td3", env_id(task), REPO / "hyperparams" / METHODS["td3"][1], seed=0, verbose=0)
            behaviour_clone(model, demos, **{**cloning, "verbose": 0})
            success = batched_success(model, make_envs(task, 10), N_EXPERT, EXPERT_SEED)
            rates[key] = {"success": success, "transitions": len(demos.actions), "seconds": time.perf_counter() - start}
            print(f"BC {task} from {n} episodes: {success:.2f} in {rates[key]['seconds']:.0f} s", flush=True)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(rates, indent=1))


def clones_report() -> str:
    path = RECORDED / "clones.json"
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


def load(method: str, task: str, n_seeds: int) -> list[dict[str, Any]]:
    """The kept curves of seeds 1..n_seeds from the method's current YAML entry."""
    return list(kept_curves(method, task, range(1, n_seeds + 1)).values())


def experts_report() -> str:
    path = RECORDED / "experts.json"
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
    lines = []
    for part in parts:
        if not any(load(method, task, PARTS[part][2]) for task in PARTS[part][0] for method in METHODS):
            lines += [f"`--part {part}` ({len(PARTS[part][0])} tasks): not run yet.", ""]
            continue
        tasks, n_timesteps, n_seeds, n_demos = PARTS[part]
        lines += [
            f"**{n_demos} demonstrations, {n_timesteps} env steps, {n_seeds} seeds.** Held-out success "
            f"({N_FINAL} placements, final model), IQM [95% CI] over seeds; first checkpoint at >= 0.9 on "
            f"{N_CURVE} held-out placements (median over the seeds that reach it). Wall per run: the mean "
            "time of the training run alone (not its evaluation), two runs at a time, on the machines of "
            "several sessions (up to about 2x apart in speed): a rough cost, not a comparison of methods.",
            "",
            "| task | method | seeds | final held-out success | >= 0.9 by 20k | >= 0.9 by 40k | first >= 0.9 | wall per run |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for task in tasks:
            for method, (name, _) in METHODS.items():
                results = load(method, task, n_seeds)
                if not results:
                    lines.append(f"| {task} | {name} | 0 of {n_seeds} | not run yet | | | | |")
                    continue
                finals = np.array([r["final"] for r in results])
                low, high = bootstrap_ci(finals, iqm) if len(finals) > 1 else (finals[0], finals[0])
                firsts = [first_at(r, 0.9) for r in results]
                by = {limit: sum(f is not None and f <= limit for f in firsts) for limit in (20_000, 40_000)}
                reached = [f for f in firsts if f is not None]
                first = f"{int(np.median(reached))} ({len(reached)}/{len(results)})" if reached else "never"
                wall = np.nanmean([r["wall_seconds"] for r in results]) / 60
                lines.append(
                    f"| {task} | {name} | {len(results)} of {n_seeds} | {iqm(finals):.2f} [{low:.2f}, {high:.2f}] | "
                    f"{by[20_000]}/{len(results)} | {by[40_000]}/{len(results)} | {first} | {wall:.1f} min |"
                )
        lines += [*proposals_report(part), ""]
    return "\n".join(lines)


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
    experts_path = RECORDED / "experts.json"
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
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIGURE, dpi=90)
    plt.close(fig)
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--part", nargs="+", choices=["experts", "clone", *PARTS], default=["experts", "clone", *PARTS])
    parser.add_argument("--methods", nargs="+", choices=list(METHODS), default=list(METHODS))
    parser.add_argument("--seeds", type=int, default=None, help="seeds 1..N (default: the part's 5 or 3)")
    parser.add_argument("--tasks", nargs="+", default=None, help="only these tasks of the parts (a pilot)")
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--report", action="store_true", help="only write the sections and the figure from what is kept")
    parser.add_argument("--record-run", nargs=2, metavar=("LABEL", "SEED"), help=argparse.SUPPRESS)  # record_apart's
    args = parser.parse_args()
    if args.record_run is not None:
        record(find_run(args.record_run[0], int(args.record_run[1])))
        return
    grid = [part for part in args.part if part in PARTS]
    if not args.report:
        import sb3_demos_envs  # noqa: F401  # registers the ids for the demonstrations collected here

        if "experts" in args.part:
            measure_experts()
        if "clone" in args.part:
            measure_clones()
        for part in grid:
            chosen = to_run(runs(part, args.methods, args.seeds, args.tasks))
            print(run_all(chosen, RESULTS, -1, n_jobs=args.n_jobs, after=record_apart))
            for run in chosen:  # IBRL curves recorded before their proposals were measured
                if run.finished(RESULTS):
                    record(run)
    write_section("metaworld-experts", experts_report())
    write_section("metaworld-clones", clones_report())
    parts = list(PARTS)
    drawn = figure(parts)
    note = (
        f"`python benchmarks/metaworld_demos.py --part ibrl more` ({machine()}; then `--report`). Stock `rl_zoo3.train`, "
        f"a checkpoint every {SAVE_FREQ} steps."
    )
    write_section("metaworld", "\n".join([note, "", grid_report(parts)] + (["![](figures/metaworld.png)"] if drawn else [])))


if __name__ == "__main__":
    main()
