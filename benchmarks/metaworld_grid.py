"""The Meta-World grid's runs and their kept curves: :mod:`metaworld_demos` runs them, :mod:`metaworld_report` reports them.

The parts (tasks, env steps, seeds, demonstrations), the methods (one shipped YAML each), the runs they
make, the held-out evaluation of a finished run, and its curve kept in git with the YAML entry it ran
(a curve whose entry has changed since does not count).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from ibrl_proposals import proposal_curves
from zoo_runs import Run, checkpoint_success, shipped_settings

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "metaworld"
RECORDED = HERE / "recorded" / "metaworld"
FIGURE = HERE.parent / "docs" / "figures" / "metaworld.png"
IBRL_TASKS = ("assembly-v3", "box-close-v3", "coffee-push-v3", "stick-pull-v3")
MORE_TASKS = (
    "reach-v3", "push-v3", "pick-place-v3", "door-open-v3", "drawer-open-v3", "hammer-v3", "peg-insert-side-v3",
    "disassemble-v3",
)  # fmt: skip
TASKS = IBRL_TASKS + MORE_TASKS  # the task names every script takes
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


def runs(
    part: str, methods: list[str], n_seeds: int | None = None, only: list[str] | None = None, first_seed: int = 1
) -> list[Run]:
    """The part's runs of ``methods``: seeds ``first_seed``..``n_seeds`` (the part's count by default), ``only``
    these tasks if given."""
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
        for seed in range(first_seed, (n_seeds or seeds) + 1)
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


def pilot_path(name: str, task: str, seed: int) -> Path:
    """Where :mod:`metaworld_pilot` keeps a pilot's curve in git (the name keys it, not the method)."""
    return RECORDED / "pilots" / f"{name}-{task}-seed{seed}.json"


def adopt(name: str, method: str) -> list[str]:
    """Keep as the grid's curves those of pilot ``name`` that ran the method's current YAML entry.

    A pilot trains and is evaluated as the grid's run of the same entry, task and seed is (stock ``rl_zoo3.train``,
    the part's env steps and checkpoints, :func:`evaluate`), so once a shipped entry has been changed to a
    variant, that variant's pilots are the grid's runs of it and need not run again. A pilot of another entry, one
    without its proposals' curves (:func:`complete`) and a seed the grid already keeps from the current entry are
    left as they are.

    :param name: the pilot's name
    :param method: the method key (:data:`METHODS`) whose YAML the pilot varied
    :return: one line per pilot curve of the grid's tasks and seeds, saying what became of it
    """
    lines = []
    for tasks, _, n_seeds, _ in PARTS.values():
        for task in tasks:
            entry = shipped_entry(method, task)
            for seed in range(1, n_seeds + 1):
                source = pilot_path(name, task, seed)
                if not source.exists():
                    continue
                data = json.loads(source.read_text())
                target = curve_path(method, task, seed)
                if data.get("entry") != entry:
                    lines.append(f"{source.name}: ran another entry than {METHODS[method][1]}'s now, not adopted")
                elif complete(kept(method, task, seed), method):
                    lines.append(f"{source.name}: {target} already keeps a curve of this entry, left as it is")
                elif not complete(data, method):
                    lines.append(f"{source.name}: no proposal curves, not adopted")
                else:
                    target.parent.mkdir(parents=True, exist_ok=True)
                    target.write_text(json.dumps(data))
                    lines.append(f"{source.name}: adopted as {target}")
    return lines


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


def find_run(label: str, seed: int) -> Run:
    """The grid's run of a label (``{method}-{task}``) and seed, whichever part holds it."""
    for part in PARTS:
        for run in runs(part, list(METHODS)):
            if run.label == label and run.seed == seed:
                return run
    raise ValueError(f"no run {label} seed {seed} in the grid")


def load(method: str, task: str, n_seeds: int) -> list[dict[str, Any]]:
    """The kept curves of seeds 1..n_seeds from the method's current YAML entry."""
    return list(kept_curves(method, task, range(1, n_seeds + 1)).values())
