"""How IBRL's trained policy should pick its action when it acts: which critics, and with what margin.

    python benchmarks/ibrl_selection.py --tasks reach-v3 push-v3 --seeds 1 2 --margins 0.02 0.05
    python benchmarks/ibrl_selection.py --method gated --tasks stick-pull-v3 --seeds 3 4 5 --margins 0.02
    python benchmarks/ibrl_selection.py --method gated --pilot gated-margin-utd1 --tasks stick-pull-v3 --margins 0.01

:class:`sb3_demos.IBRLTD3Policy` acts with whichever of its RL actor's and its IL policy's actions the
critics value more: the online critics by default, the target ones with ``act_with_target_critics=True``
(the reference implementation's rule), and the RL proposal must beat the IL one by ``act_margin`` (0 by
default, IBRL's plain comparison). :class:`sb3_demos.GatedResidualTD3Policy` makes the same choice between
its actor's correction and none (the scripted policy alone) with the same two options. The RL actor is
trained to maximise the online critics, so they may overrate its actions; this script takes the *final
model* of finished Meta-World grid runs (``metaworld_demos.py``, method ``ibrl`` or ``gated``; their
folders under ``benchmarks/results/metaworld``, ignored by git, so only on the disk that ran them) and
evaluates it with each rule on the grid's 100 final held-out placements (reset seeds 30 000 ..),
deterministic, with the IL proposal's share of the choices: the online critics (the shipped rule), the
target critics, and the online critics with each margin. Nothing is trained: it measures the selection
rule of one trained model, not training with that rule acting. With ``--pilot NAME`` the models are those of
:mod:`metaworld_pilot`'s runs of that name (under ``benchmarks/results/metaworld_pilots``), which are
evaluated on the same placements.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from sb3_demos.arguments import check_number
from ibrl_proposals import acting_success
from metaworld_grid import FINAL_SEED, N_CURVE, N_FINAL, RESULTS, TASKS, curve_path, find_run, make_envs, pilot_path
from metaworld_pilot import ROOT as PILOT_RESULTS
from metaworld_pilot import pilot_run


def selection(task: str, seed: int, margins: list[float], method: str = "ibrl", pilot: str | None = None) -> dict[str, float]:
    """The final model of the grid's IBRL (or gated residual) run of ``task`` and ``seed``, acting with each rule.

    :param method: ``ibrl`` or ``gated`` (the base, the scripted policy, is then the IL proposal)
    :param margins: the ``act_margin`` values to evaluate with the online critics
    :param pilot: the name of a :mod:`metaworld_pilot` variant of the method's entry whose run to take instead
    :return: success and IL share with the online critics (``online``, ``online_il_share``), the target
        ones (``target``, ...) and the online ones with each margin (``margin <m>``, ...), and the recorded
        final success (``recorded``) and IL policy alone's (``il_only``)
    """
    from stable_baselines3 import TD3

    if pilot is None:
        run, root, kept = find_run(f"{method}-{task}", seed), RESULTS, curve_path(method, task, seed)
        if not run.finished(root):
            raise ValueError(f"the {method} run of {task} seed {seed} is not finished under {root}")
    else:
        run, root, kept = pilot_run(pilot, task, seed), PILOT_RESULTS, pilot_path(pilot, task, seed)
        if not run.finished(root) or not kept.is_file():
            raise ValueError(f"pilot {pilot!r} of {task} seed {seed} has no finished, evaluated run ({run.model_path(root)})")
    model = TD3.load(run.model_path(root), device="cpu")
    policy: Any = model.policy
    envs = make_envs(task, N_CURVE, method)
    rules = [("online", False, 0.0), ("target", True, 0.0)] + [(f"margin {m:g}", False, m) for m in margins]
    result = {}
    for name, target, margin in rules:
        policy.act_with_target_critics, policy.act_margin = target, margin
        result[name], result[f"{name}_il_share"] = acting_success(model, envs, N_FINAL, FINAL_SEED)
    recorded = json.loads(kept.read_text())
    result.update(recorded=recorded["final"], il_only=recorded["il_only"])
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--method", choices=["ibrl", "gated"], default="ibrl", help="the grid's method")
    parser.add_argument("--tasks", nargs="+", choices=TASKS, required=True, help="Meta-World tasks with finished runs of it")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1], help="the runs' seeds (each must be finished)")
    parser.add_argument("--margins", type=float, nargs="*", default=[], help="act_margin values to evaluate too")
    parser.add_argument("--pilot", metavar="NAME", help="take the runs of this metaworld_pilot.py variant instead")
    args = parser.parse_args()
    try:  # the policy's own check of act_margin (selection() sets the attribute directly)
        args.margins = [check_number("act_margin", m) for m in args.margins]
    except ValueError as error:
        parser.error(str(error))
    names = ["online", "target"] + [f"margin {m:g}" for m in args.margins]
    header = ["online critics (shipped)", "target critics", *(f"online, act_margin {m:g}" for m in args.margins)]
    alone, share = ("scripted policy alone", "base share") if args.method == "gated" else ("IL policy alone", "IL share")
    print(f"| task | seed | {' | '.join(header)} | recorded final | {alone} |")
    print("|---|---|" + "---|" * (len(header) + 2))
    for task in args.tasks:
        for seed in args.seeds:
            start = time.perf_counter()
            r = selection(task, seed, args.margins, args.method, args.pilot)
            cells = [f"{r[name]:.2f} ({share} {r[f'{name}_il_share']:.2f})" for name in names]
            print(f"| {task} | {seed} | {' | '.join(cells)} | {r['recorded']:.2f} | {r['il_only']:.2f} |", flush=True)
            print(f"{task} seed {seed}: {time.perf_counter() - start:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
