"""Which critics should pick IBRL's action when it acts: the online ones (the shipped default) or the target ones.

    python benchmarks/ibrl_selection.py --tasks reach-v3 push-v3 --seed 1

:class:`sb3_demos.IBRLTD3Policy` acts with whichever of its RL actor's and its IL policy's actions the
critics value more: the online critics by default, the target ones with ``act_with_target_critics=True``
(the reference implementation's rule). The RL actor is trained to maximise the online critics, so they may
overrate its actions; this script takes the *final model* of finished Meta-World grid runs
(``metaworld_demos.py``, method ``ibrl``; their folders under ``benchmarks/results/metaworld``, ignored by
git, so only on the disk that ran them) and evaluates it both ways on the grid's 100 final held-out
placements (reset seeds 30 000 ..), deterministic, with the IL proposal's share of the choices. Nothing is
trained: it measures the selection rule of one trained model, not training with the target critics acting.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from ibrl_proposals import acting_success
from metaworld_grid import FINAL_SEED, N_CURVE, N_FINAL, RESULTS, curve_path, find_run, make_envs


def selection(task: str, seed: int) -> dict[str, float]:
    """The final model of the grid's IBRL run of ``task`` and ``seed``, selecting with either set of critics.

    :return: success and IL share with the online (``online``, ``online_il_share``) and the target critics
        (``target``, ``target_il_share``), and the recorded final success (``recorded``) and IL policy alone's
        (``il_only``)
    """
    from stable_baselines3 import TD3

    run = find_run(f"ibrl-{task}", seed)
    if not run.finished(RESULTS):
        raise ValueError(f"the IBRL run of {task} seed {seed} is not finished under {RESULTS}")
    model = TD3.load(run.run_dir(RESULTS) / f"{run.env_id}.zip", device="cpu")
    policy: Any = model.policy
    envs = make_envs(task, N_CURVE, "ibrl")
    result = {}
    for name, target in (("online", False), ("target", True)):
        policy.act_with_target_critics = target
        result[name], result[f"{name}_il_share"] = acting_success(model, envs, N_FINAL, FINAL_SEED)
    recorded = json.loads(curve_path("ibrl", task, seed).read_text())
    result.update(recorded=recorded["final"], il_only=recorded["il_only"])
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", required=True, help="Meta-World tasks with a finished IBRL run")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    print("| task | online critics select (shipped) | target critics select | recorded final | IL policy alone |")
    print("|---|---|---|---|---|")
    for task in args.tasks:
        start = time.perf_counter()
        r = selection(task, args.seed)
        print(
            f"| {task} | {r['online']:.2f} (IL share {r['online_il_share']:.2f}) | {r['target']:.2f} "
            f"(IL share {r['target_il_share']:.2f}) | {r['recorded']:.2f} | {r['il_only']:.2f} |",
            flush=True,
        )
        print(f"{task}: {time.perf_counter() - start:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
