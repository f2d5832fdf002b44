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

This module is the command line and the measurements of the experts and clones; the grid (parts, methods,
runs, kept curves) is :mod:`metaworld_grid`, its report :mod:`metaworld_report`.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

from metaworld_grid import (
    CLONE_SIZES, EXPERT_SEED, IBRL_TASKS, METHODS, N_EXPERT, PARTS, RECORDED, RESULTS, TASKS, env_id, find_run, make_envs,
    record, runs, shipped_entry, to_run,
)  # fmt: skip
from metaworld_report import write_report
from zoo_runs import Run, run_all, worker_env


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--part", nargs="+", choices=["experts", "clone", *PARTS], default=["experts", "clone", *PARTS])
    parser.add_argument("--methods", nargs="+", choices=list(METHODS), default=list(METHODS))
    parser.add_argument("--seeds", type=int, default=None, help="seeds 1..N (default: the part's 5 or 3)")
    parser.add_argument("--first-seed", type=int, default=1, help="start at this seed (two lanes on one task's seeds)")
    parser.add_argument("--tasks", nargs="+", choices=TASKS, default=None, help="only these tasks of the parts (a pilot)")
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--report", action="store_true", help="only write the sections and the figure from what is kept")
    parser.add_argument("--record-run", nargs=2, metavar=("LABEL", "SEED"), help=argparse.SUPPRESS)  # record_apart's
    args = parser.parse_args()
    if args.first_seed < 1:
        parser.error(f"--first-seed must be at least 1, got {args.first_seed}")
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
            chosen = to_run(runs(part, args.methods, args.seeds, args.tasks, args.first_seed))
            print(run_all(chosen, RESULTS, -1, n_jobs=args.n_jobs, after=record_apart))
            for run in chosen:  # IBRL curves recorded before their proposals were measured
                if run.finished(RESULTS):
                    record(run)
    write_report()


if __name__ == "__main__":
    main()
