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
checkpoint after it. Resumable: finished runs and their evaluations are kept under
``benchmarks/results/beyond_ddpgfd``. ``--regimes`` / ``--methods`` choose what runs now; the
report always has every cell, from the runs kept (a cell with none says it has not run yet;
a run whose YAML changed since does not count). ``--ten-seeds`` gives the named methods 10
seeds in R2 and R3 (the issue's best two and DDPGfD). ``--smoke`` runs a tiny budget into a
scratch folder (to check the pipeline), without writing the report.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import d3rlpy_peer
import numpy as np
from bc_quality import batched_success, success
from regimes import ENV_ID, REGIMES, ROOT, regime_demos, regime_recipe
from report import machine, write_section
from stats import bootstrap_ci, iqm
from zoo_runs import Run, logged_values, run_all, shipped_settings, wall_seconds, write_variant

METHODS = {
    "ddpgfd": ("DDPGfD", "td3_ddpgfd.yml"),
    "bc_preheat": ("BC + pre-heating", "td3_bc.yml"),
    "qfilter": ("DDPGfD + Q-filter", "td3_ddpgfd_qfilter.yml"),
    "residual": ("residual on the cloned base", "td3_residual_bc.yml"),
    "ibrl": ("IBRL", "td3_ibrl.yml"),
    "rlpd": ("RLPD-style", "td3_rlpd.yml"),
    "prioritized": ("prioritised (DDPGfD PER)", "td3_ddpgfd_per.yml"),
}
#: the DDPGfD variants again, with DDPGfD's tuned TD3 settings (the 30-trial study's, td3_ddpgfd.yml) in place of
#: the pre-tuning ones they ship with: the same care for the variants as for DDPGfD. The demo ratio is DDPGfD's
#: tuned one where the variant has a numeric ratio, except RLPD-style (its 50/50 sampling is the method's own);
#: prioritised replay keeps its single pool, RLPD-style its 2 gradient steps per env step.
TUNED_FROM, TUNED_KEYS = "td3_ddpgfd.yml", ("learning_rate", "batch_size", "gamma", "tau", "noise_std")
TUNED = {"qfilter_tuned": "qfilter", "ibrl_tuned": "ibrl", "prioritized_tuned": "prioritized", "rlpd_tuned": "rlpd"}
METHODS.update({name: (f"{METHODS[base][0]} (DDPGfD's tuned TD3 settings)", METHODS[base][1]) for name, base in TUNED.items()})
FIXED_SEED, HELD_OUT_SEED = 10_000, 20_000
Cells = dict[tuple[str, str], list[Run]]  # (regime, method) -> its runs; ("-", "vanilla") uses no demonstrations


def with_recipe(settings: Any, recipe: dict[str, Any]) -> Any:
    """``settings`` with every demonstration recipe (a mapping with ``path`` and ``env_id``) replaced by ``recipe``."""
    if isinstance(settings, dict):
        if "path" in settings and "env_id" in settings:
            return dict(recipe)
        return {key: with_recipe(value, recipe) for key, value in settings.items()}
    if isinstance(settings, list):
        return [with_recipe(value, recipe) for value in settings]
    return settings


def base_path(regime: str) -> str:
    """The cloned base of a regime's residual cell, relative to the runs' working directory."""
    return f"models/bc_td3_{ENV_ID}_{regime}.zip"


def variant(root: Path, method: str, regime: str, n_timesteps: int) -> str:
    """The YAML of one cell: the shipped entry with the regime's recipe (and cloned base) and the budget."""
    settings = with_recipe(shipped_settings(METHODS[method][1], ENV_ID), regime_recipe(regime))
    if method in TUNED:
        with_tuned_td3(settings, method)
    settings["n_timesteps"] = n_timesteps
    for wrapper in settings.get("env_wrapper") or []:
        for kwargs in wrapper.values() if isinstance(wrapper, dict) else []:
            if str(kwargs.get("base", "")).endswith(".zip"):
                kwargs["base"] = base_path(regime)
    return write_variant(root / "yaml" / f"{regime}_{method}.yml", ENV_ID, settings)


def with_tuned_td3(settings: dict[str, Any], method: str) -> None:
    """Put DDPGfD's tuned TD3 settings (:data:`TUNED_KEYS`, and its demo ratio where it applies) into a variant's entry."""
    tuned = shipped_settings(TUNED_FROM, ENV_ID)
    for key in TUNED_KEYS:
        settings[key] = tuned[key]
    kwargs = settings.get("replay_buffer_kwargs")
    if method != "rlpd_tuned" and isinstance(kwargs, dict) and isinstance(kwargs.get("demo_ratio"), (int, float)):
        kwargs["demo_ratio"] = tuned["replay_buffer_kwargs"]["demo_ratio"]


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
    final = TD3.load(run.run_dir(root) / f"{ENV_ID}.zip")
    result = {
        "curve": curve,
        "final_fixed": batched_success(final, envs, n_fixed, FIXED_SEED),
        "held_out": batched_success(final, envs, n_held_out, HELD_OUT_SEED),
        "wall_seconds": wall_seconds(run, root),
    }
    if run.label.endswith("-prioritized"):  # the demo share of its batches, logged with --verbose 1
        shares = logged_values(run, root, "train/demo_ratio")
        while shares and shares[0] == 0.0:  # logged before the first batch was drawn (learning_starts)
            shares.pop(0)
        if shares:
            tenth, quarter = max(1, len(shares) // 10), max(1, len(shares) // 4)
            result["demo_share"] = [float(np.mean(shares[:tenth])), float(np.mean(shares[-quarter:]))]
    cache.write_text(json.dumps(result))
    return result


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


def demonstrator_success(regime: str, n_episodes: int) -> float:
    """The regime's demonstrator without noise on the held-out episodes."""
    import gymnasium as gym

    import sb3_demos_envs  # noqa: F401
    from sb3_demos.data.experts import load_expert

    env = gym.make(ENV_ID)
    expert = load_expert("ik", env, REGIMES[regime].get("expert_kwargs"))
    return success(expert, ENV_ID, n_episodes, HELD_OUT_SEED)


def cell_row(label: str, results: list[dict[str, Any]], checkpoints: list[int], planned: int | None = None) -> str:
    held_out = np.array([r["held_out"] for r in results])
    low, high = bootstrap_ci(held_out, iqm) if len(held_out) > 1 else (held_out[0], held_out[0])
    firsts, lows, walls = [], [], []
    for r in results:
        reached = [i for i, value in enumerate(r["curve"]) if value >= 0.9]
        if reached:
            firsts.append(checkpoints[reached[0]])
            # d3rlpy's runs record the wall time at each checkpoint (offline steps included); the
            # SB3 runs' is prorated from their total (one gradient step per env step throughout)
            wall = r.get("curve_wall")
            walls.append(wall[reached[0]] if wall else r["wall_seconds"] * checkpoints[reached[0]] / checkpoints[-1])
            lows.append(min(r["curve"][reached[0] :]))
    seeds = str(len(results)) if planned in (None, len(results)) else f"{len(results)} of {planned} (the rest not run yet)"
    cells = [label, seeds, f"{iqm(held_out):.3f} [{low:.3f}, {high:.3f}]"]
    if firsts:
        cells += [f"{np.median(firsts):.0f} ({len(firsts)}/{len(results)})", f"{np.median(walls):.0f} s", f"{min(lows):.3f}"]
    else:
        cells += [f"not reached (0/{len(results)})", "-", "-"]
    return "| " + " | ".join(cells) + " |"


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
    if args.smoke:
        cells = {key: runs[:1] for key, runs in cells.items()}
    selected = [] if args.report_only else [
        run for (regime, method), runs in cells.items()
        if method in args.methods and (regime in args.regimes or method == "vanilla")
        for run in runs
    ]  # fmt: skip
    prepare_bases(root, sorted({run.label.split("-")[0] for run in selected if run.label.endswith("-residual")}))
    start = time.perf_counter()
    import torch as th

    th.set_num_threads(1)  # the evaluations run in the workers' threads, beside the training processes

    def after(run: Run) -> None:
        evaluate(run, root, checkpoints, n_fixed, n_held_out)

    note = run_all(selected, root, eval_freq=-1, n_jobs=args.n_jobs, after=after) if selected else "no runs"
    # every cell of the table, from the runs kept (finished from the current YAMLs), run now or before
    results = {
        key: [evaluate(run, root, checkpoints, n_fixed, n_held_out) for run in runs if run.finished(root)]
        for key, runs in cells.items()
    }
    if args.smoke:
        print(json.dumps({f"{k[0]} {k[1]}": [r["held_out"] for r in v] for k, v in results.items() if v}))
        return
    command = f"python benchmarks/beyond_ddpgfd.py --seeds {args.seeds}"
    if args.ten_seeds:
        command += " --ten-seeds " + " ".join(args.ten_seeds)
    header = (
        f"Command: `{command}` (runs what is missing, then writes this section; {machine()}; last invocation: {note}, "
        f"runs and evaluations {time.perf_counter() - start:.0f} s). `{ENV_ID}`, TD3, {n_timesteps} env steps, "
        f"seeds 1-{args.seeds} (1-10 where the seeds column says 10); the wall seconds of a run are its training process's, "
        "two runs sharing the two cores."
    )
    rows = [header, ""]
    for regime in ["-", *sorted(REGIMES)]:
        keys = [key for key in cells if key[0] == regime]
        title = "no demonstrations" if regime == "-" else f"{regime}: {_describe(regime)}"
        if regime != "-":
            title += f"; the demonstrator without noise: {demonstrator_success(regime, n_held_out):.1%} held out"
        rows += [f"**{title}**", "", "| method | seeds | held-out success, IQM [95% CI] | first >= 0.9 (steps, median) "
                 "| wall s to it (median) | lowest after it |", "|---|---|---|---|---|---|"]  # fmt: skip
        for key in keys:
            label = "vanilla" if key[1] == "vanilla" else METHODS[key[1]][0]
            done, planned = results[key], len(cells[key])
            if not done:
                rows.append(f"| {label} | not run yet (0 of {planned}) | | | | |")
            else:
                rows.append(cell_row(label, done, checkpoints, planned))
        peers: dict[str, list[dict[str, Any]]] = {}
        if regime != "-":
            for algo, label in d3rlpy_peer.ALGOS.items():
                peer = d3rlpy_peer.load_results(regime, algo, range(1, args.seeds + 1))
                rows.append(
                    cell_row(label, peer, checkpoints, args.seeds)
                    if peer
                    else f"| {label} | not run yet (`python benchmarks/d3rlpy_peer.py`) | | | | |"
                )
                if len(peer) == args.seeds:
                    peers[label] = peer
            complete = {key[1]: results[key] for key in keys if len(results[key]) == len(cells[key])}
            rows += ["", targets(regime, complete, peers, checkpoints)]
        shares = [r["demo_share"] for r in results.get((regime, "prioritized"), []) if "demo_share" in r]
        if shares:
            first, last = np.mean(shares, axis=0)
            rows.append("")
            rows.append(f"Prioritised replay's demo share of its batches (mean over {len(shares)} seeds): {first:.2f} in the "
                        f"first tenth of the logged updates, {last:.2f} in the last quarter.\n")  # fmt: skip
        rows.append("")
    write_section("beyond-ddpgfd", "## Random targets: beyond DDPGfD\n\n" + "\n".join(rows))


def paired_gain(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> str:
    """Held-out success of ``a`` minus ``b`` over the seeds both ran (seed order): mean [95% bootstrap CI]."""
    n = min(len(a), len(b))
    difference = np.array([x["held_out"] for x in a[:n]]) - np.array([y["held_out"] for y in b[:n]])
    low, high = bootstrap_ci(difference, np.mean) if n > 1 else (difference[0], difference[0])
    side = "above 0" if low > 0 else "below 0" if high < 0 else "includes 0"
    return f"{np.mean(difference):+.3f} [{low:+.3f}, {high:+.3f}] ({side}, {n} paired seeds)"


def held_out_iqm(results: list[dict[str, Any]]) -> float:
    """IQM over seeds of the final models' held-out success."""
    return float(iqm(np.array([r["held_out"] for r in results])))


def targets(regime: str, complete: dict[str, list[dict[str, Any]]], peers: dict[str, list[dict[str, Any]]],
            checkpoints: list[int]) -> str:  # fmt: skip
    """The issue's targets for a regime, checked on its complete cells: the best method by held-out IQM."""
    if not complete:
        return "Targets: no complete cell yet."
    best = max(complete, key=lambda method: held_out_iqm(complete[method]))
    runs, name = complete[best], METHODS[best][0]
    held = np.array([r["held_out"] for r in runs])
    parts = [f"Best method here (held-out IQM, complete cells): **{name}**"]
    if regime == "R2":
        first = [next((c for c, v in zip(checkpoints, r["curve"], strict=True) if v >= 0.9), None) for r in runs]
        stable = [min(r["curve"][checkpoints.index(f) :]) >= 0.9 for r, f in zip(runs, first, strict=True) if f is not None]
        parts.append(f">= 0.99 held out on {int(np.sum(held >= 0.99))} of {len(runs)} seeds (target 9 of 10)")
        parts.append(f"first >= 0.9 within 2000 steps on {sum(f is not None and f <= 2000 for f in first)} of {len(runs)}")
        parts.append(f"never below 0.9 after first reaching it on {sum(stable)} of the {len(stable)} seeds that reach it")
    elif regime == "R3":
        parts.append(f">= 0.9 held out on {int(np.sum(held >= 0.9))} of {len(runs)} seeds (target 9 of 10)")
    if best != "ddpgfd" and "ddpgfd" in complete:
        parts.append(f"gain over DDPGfD {paired_gain(runs, complete['ddpgfd'])}")
    elif best == "ddpgfd":
        parts.append("gain over DDPGfD: none, DDPGfD is the best")
    else:
        parts.append("DDPGfD's cell not complete")
    if peers:
        peer = max(peers, key=lambda label: held_out_iqm(peers[label]))
        parts.append(f"over d3rlpy's best here ({peer.removeprefix('d3rlpy ')}) {paired_gain(runs, peers[peer])}")
    else:
        parts.append("d3rlpy's cells not complete")
    return "Targets: " + "; ".join(parts) + "."


def all_cells(root: Path, n_timesteps: int, save_freq: int, n_seeds: int, ten_seeds: list[str]) -> Cells:
    """Every (regime, method) cell of the table and its runs: ``n_seeds`` seeds, 10 for ``ten_seeds`` in R2 and R3."""
    extra = ("--save-freq", str(save_freq))
    cells = {("-", "vanilla"): [Run("td3", ENV_ID, _vanilla(root, n_timesteps), s, n_timesteps, "vanilla", extra)
                                for s in range(1, n_seeds + 1)]}  # fmt: skip
    for regime in sorted(REGIMES):
        for method in METHODS:
            conf = variant(root, method, regime, n_timesteps)
            logs = ("--verbose", "1") if method == "prioritized" else ()  # its demo share, from SB3's log
            seeds = range(1, (max(n_seeds, 10) if method in ten_seeds and regime in ("R2", "R3") else n_seeds) + 1)
            cells[(regime, method)] = [
                Run("td3", ENV_ID, conf, s, n_timesteps, f"{regime}-{method}", (*extra, *logs)) for s in seeds
            ]
    return cells


def _vanilla(root: Path, n_timesteps: int) -> str:
    settings = shipped_settings("td3.yml", ENV_ID)
    settings["n_timesteps"] = n_timesteps
    return write_variant(root / "yaml" / "vanilla.yml", ENV_ID, settings)


def _describe(regime: str) -> str:
    recipe = regime_recipe(regime)
    slow = f", expert_kwargs {recipe['expert_kwargs']}" if "expert_kwargs" in recipe else ""
    return f"{recipe['n_episodes']} IK demonstrations, noise 0.1{slow}"


if __name__ == "__main__":
    main()
