"""Random targets: beyond DDPGfD. IBRL, RLPD-style critics, prioritised replay and the Q-filter in three demo regimes.

    python benchmarks/beyond_ddpgfd.py [--seeds 5] [--ten-seeds ddpgfd residual] [--regimes R1 R2 R3]
        [--methods ddpgfd ibrl ...] [--report-only] [--n-jobs 2]

``ReacherPenaltyRandomSparse-v0``, TD3, 10 000 env steps, every method from its shipped YAML
(the entry of this id) with only the demonstration recipe and the budget changed:

* R1: 1000 IK demonstrations, action noise 0.1 (the shipped recipe);
* R2: 50 IK demonstrations, noise 0.1;
* R3: 1000 demonstrations of a slow demonstrator, the IK expert with ``max_cartesian_step=20``
  (px per step; noise 0.1): too slow for far targets.

Methods: vanilla TD3 (``td3.yml``, once: it uses no demonstrations), DDPGfD (``td3_ddpgfd.yml``),
BC + pre-heating (``td3_bc.yml``), residual TD3 on a base cloned from the regime's demonstrations
(``td3_residual_bc.yml``; the base is ``sb3-demos bc``'s model, made once per regime under
``models/``), DDPGfD + Q-filtered BC term (``td3_ddpgfd_qfilter.yml``), IBRL (``td3_ibrl.yml``),
RLPD-style (``td3_rlpd.yml``), prioritised replay (``td3_ddpgfd_per.yml``); and the four variants
again with DDPGfD's tuned TD3 settings (``qfilter_tuned``, ``ibrl_tuned``, ``prioritized_tuned``,
``rlpd_tuned``: :data:`TUNED`), which ship with pre-tuning settings while DDPGfD was tuned.
Checkpoints every 1000 steps are evaluated afterwards on 200 fixed episodes (reset seeds 10 000
..); the final model on 1000 held-out episodes (reset seeds 20 000 ..); the demonstrator's own
success on the held-out episodes is measured beside each regime. Per cell: IQM over seeds with a
95% bootstrap interval, the steps and wall seconds to the first checkpoint >= 0.9, the lowest
checkpoint after it. Resumable: finished runs are kept under ``benchmarks/results/beyond_ddpgfd``
(ignored by git), and each run's evaluation, with the YAML entry it ran, in git under
``benchmarks/recorded/beyond_ddpgfd`` (:data:`RECORDED`). ``--regimes`` / ``--methods`` choose what
runs now; the report has every cell, from the runs kept (a cell with none says it has not run yet;
a run whose YAML entry changed since does not count), in two sections: the shipped methods
(rewritten only when every one of its cells has a result kept: its rows were measured before
evaluations were recorded) and the tuned variants. ``--ten-seeds`` gives the named methods 10
seeds in R2 and R3 (the issue's best two and DDPGfD). ``--smoke`` runs a tiny budget into a
scratch folder (to check the pipeline), without writing the report.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from bc_quality import batched_success
from beyond_ddpgfd_cells import FIXED_SEED, HELD_OUT_SEED, METHODS, all_cells, base_path, logs_demo_share
from beyond_ddpgfd_report import write_report
from regimes import ENV_ID, REGIMES, ROOT, regime_demos
from report import machine
from zoo_runs import Run, logged_values, run_all, wall_seconds

#: every run's evaluation, kept in git (a few numbers) with the YAML entry it ran, so the tables regenerate in a
#: fresh checkout; the runs themselves (models, logs) stay under ROOT, ignored
RECORDED = Path(__file__).resolve().parent / "recorded" / "beyond_ddpgfd"


def prepare_bases(root: Path, regimes: list[str]) -> None:
    """Clone each regime's base once, as ``sb3-demos bc --algo td3`` does (the shipped td3.yml, BC defaults)."""
    from sb3_demos.methods.bc import behaviour_clone
    from sb3_demos.hyperparams import get_path
    from sb3_demos.cli.zoo import make_zoo_model

    for regime in regimes:
        target = root / base_path(regime)
        if target.exists():
            continue
        demos = regime_demos(root, regime)
        model = make_zoo_model("td3", ENV_ID, str(get_path("td3")), seed=0, verbose=0)
        behaviour_clone(model, demos, progress_bar=False, verbose=0)
        target.parent.mkdir(parents=True, exist_ok=True)
        model.save(target)


def evaluate(run: Run, root: Path, checkpoints: list[int], n_fixed: int, n_held_out: int) -> dict[str, Any]:
    """Checkpoint curve and held-out success of a finished run (cached beside it)."""
    cache = run.log_folder(root) / "evaluation.json"
    if cache.exists():
        return dict(json.loads(cache.read_text()))
    from stable_baselines3 import TD3

    envs = [eval_env(run, root) for _ in range(100)]  # 100 episodes stepped together, the envs reused
    curve = [
        batched_success(TD3.load(run.run_dir(root) / f"rl_model_{step}_steps.zip"), envs, n_fixed, FIXED_SEED)
        for step in checkpoints
    ]
    final = TD3.load(run.model_path(root))
    result = {
        "curve": curve,
        "final_fixed": batched_success(final, envs, n_fixed, FIXED_SEED),
        "held_out": batched_success(final, envs, n_held_out, HELD_OUT_SEED),
        "wall_seconds": wall_seconds(run, root),
    }
    if logs_demo_share(run.label.rpartition("-")[2]):  # the demo share of its batches, logged with --verbose 1
        shares = logged_values(run, root, "train/demo_ratio")
        while shares and shares[0] == 0.0:  # logged before the first batch was drawn (learning_starts)
            shares.pop(0)
        if shares:
            tenth, quarter = max(1, len(shares) // 10), max(1, len(shares) // 4)
            result["demo_share"] = [float(np.mean(shares[:tenth])), float(np.mean(shares[-quarter:]))]
    cache.write_text(json.dumps(result))
    return result


def kept_result(run: Run, root: Path, checkpoints: list[int], n_fixed: int, n_held_out: int,
                recorded: Path | None = RECORDED) -> dict[str, Any] | None:  # fmt: skip
    """A run's evaluation: recorded (from the run's current YAML entry), else of the finished run (then recorded).

    A recorded result whose YAML entry differs from the run's current one (a shipped entry retuned since) does not
    count, as :meth:`Run.finished` treats a stale run. ``recorded=None`` (the smoke run) keeps nothing in git.

    :return: the result, or ``None`` when the run has neither a current record nor a finished run on this disk
    """
    kept = recorded_result(run, recorded)
    if kept is not None:
        return kept
    if not run.finished(root):
        return None
    result = evaluate(run, root, checkpoints, n_fixed, n_held_out)
    if recorded is not None:
        path = record_path(run, recorded)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({**result, "entry": run_entry(run)}))
    return result


def run_entry(run: Run) -> Any:
    """The YAML entry a run runs (its variant file's settings of :data:`ENV_ID`)."""
    import yaml

    return yaml.safe_load(run.conf_path().read_text())[ENV_ID]


def record_path(run: Run, recorded: Path) -> Path:
    """Where a run's evaluation is kept under ``recorded``: ``<label>/seed<N>.json``."""
    return recorded / run.label / f"seed{run.seed}.json"


def recorded_result(run: Run, recorded: Path | None) -> dict[str, Any] | None:
    """A run's evaluation kept in ``recorded`` from its current YAML entry, or ``None``."""
    path = None if recorded is None else record_path(run, recorded)
    if path is None or not path.exists():
        return None
    data = json.loads(path.read_text())
    return dict(data) if data.get("entry") == run_entry(run) else None


def eval_env(run: Run, root: Path) -> Any:
    """The env a run's model acts in: the id with the run's ``env_wrapper`` (the residual cell), paths from ``root``."""
    import gymnasium as gym
    import yaml
    from rl_zoo3.utils import get_wrapper_class

    import sb3_demos_envs  # noqa: F401

    wrappers = yaml.safe_load(run.conf_path().read_text())[ENV_ID].get("env_wrapper") or []
    for wrapper in wrappers:
        for kwargs in wrapper.values() if isinstance(wrapper, dict) else []:
            if str(kwargs.get("base", "")).endswith(".zip"):
                kwargs["base"] = str(root / kwargs["base"])
    env = gym.make(ENV_ID)
    wrap = get_wrapper_class({"env_wrapper": wrappers}) if wrappers else None
    return wrap(env) if wrap is not None else env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--ten-seeds", nargs="*", choices=list(METHODS), default=[], metavar="METHOD",
                        help="methods whose R2 and R3 cells get 10 seeds (the best two and DDPGfD)")  # fmt: skip
    parser.add_argument("--regimes", nargs="+", choices=sorted(REGIMES), default=sorted(REGIMES))
    parser.add_argument("--methods", nargs="+", choices=["vanilla", *METHODS], default=["vanilla", *METHODS])
    parser.add_argument("--report-only", action="store_true", help="run nothing; rewrite the report from what is kept")
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--smoke", action="store_true", help="300 steps, 1 seed, 5 evaluation episodes, scratch folder")
    args = parser.parse_args()
    n_timesteps, save_freq, n_fixed, n_held_out = (300, 100, 5, 5) if args.smoke else (10_000, 1000, 200, 1000)
    root = Path("/tmp/beyond_ddpgfd_smoke") if args.smoke else ROOT
    checkpoints = list(range(save_freq, n_timesteps + 1, save_freq))
    cells = all_cells(root, n_timesteps, save_freq, 1 if args.smoke else args.seeds, args.ten_seeds)
    recorded = None if args.smoke else RECORDED
    if args.smoke:
        cells = {key: runs[:1] for key, runs in cells.items()}
    selected = [] if args.report_only else [
        run for (regime, method), runs in cells.items()
        if method in args.methods and (regime in args.regimes or method == "vanilla")
        for run in runs
        if recorded_result(run, recorded) is None  # recorded: ran here or in another checkout
    ]  # fmt: skip
    prepare_bases(root, sorted({run.label.split("-")[0] for run in selected if run.label.endswith("-residual")}))
    start = time.perf_counter()
    import torch as th

    th.set_num_threads(1)  # the evaluations run in the workers' threads, beside the training processes

    def after(run: Run) -> None:
        kept_result(run, root, checkpoints, n_fixed, n_held_out, recorded)

    note = run_all(selected, root, eval_freq=-1, n_jobs=args.n_jobs, after=after) if selected else "no runs"
    # every cell of the table, from the runs kept (recorded from the current YAMLs, or finished here), run now or before
    results = {
        key: [r for r in (kept_result(run, root, checkpoints, n_fixed, n_held_out, recorded) for run in runs) if r]
        for key, runs in cells.items()
    }
    if args.smoke:
        print(json.dumps({f"{k[0]} {k[1]}": [r["held_out"] for r in v] for k, v in results.items() if v}))
        return
    command = f"python benchmarks/beyond_ddpgfd.py --seeds {args.seeds}"
    if args.ten_seeds:
        command += " --ten-seeds " + " ".join(args.ten_seeds)
    details = (
        f"runs what is missing, then writes this section ({machine()}; last invocation: {note}, "
        f"runs and evaluations {time.perf_counter() - start:.0f} s). `{ENV_ID}`, TD3, {n_timesteps} env steps, "
        f"seeds 1-{args.seeds} (1-10 where the seeds column says 10); the wall seconds of a run are its training process's, "
        "two runs sharing the two cores."
    )
    write_report(cells, results, checkpoints, (args.seeds, n_held_out), (command, details))


if __name__ == "__main__":
    main()
