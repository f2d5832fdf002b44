"""Residual TD3 on the IK expert and on a weak BC base (issue: residual policy).

    python benchmarks/residual_learning.py --seeds 5 --weak-seeds 5 --variants

A. ReacherPenaltySparse-v0, hyperparams/td3_residual.yml (IK base, residual scale 0.2, zero
   initial residual, 600 pre-heating steps with noise x5), 10 000 steps, deterministic eval every
   250 steps. Fixed start and target: each eval is one episode, success 0 or 1.
B. ReacherPenaltyRandomSparse-v0, hyperparams/td3_residual_bc.yml with a deliberately weak base:
   TD3 behaviour-cloned from 50 IK demos (`sb3-demos bc`), 20 000 steps. The base alone and each
   final residual model are evaluated on the same 200 episodes (reset seeds 10 000..10 199); the
   shipped setting also at its checkpoints (every 2000 steps). Four settings (``B_SETTINGS``): the
   YAML as shipped (residual scale 0.3, gamma 0.9, exploration noise of the report's 2 degrees of
   executed joint step) and three generated into the results folder with the earlier scale 0.2:
   gamma 0.9, and the report's gamma 0.99 with 2 or 0.4 degrees of noise.
C. (``--variants``) one seed of each variant of B's ``scale 0.2, noise 2 deg, gamma 0.99``
   setting (shipped two studies ago): more exploration noise, a larger residual scale, the base
   action in the observation, n-step returns, two gradient steps per env step, larger nets, a
   lower and a higher learning rate, a slower target update, shorter horizons (gamma 0.95, 0.9,
   0.8), gamma 0.9 with a slower target update or a narrower target policy smoothing, and
   residual SAC (``sac_residual_bc.yml`` as shipped).
D. (``--variants``) variants of ``scale 0.2, noise 2 deg, gamma 0.9`` on its worst seed (3), each
   evaluated at its checkpoints: a linearly decaying learning rate, two gradient steps, a narrow
   target policy smoothing, residual scale 0.3 (the shipped setting's seed 3) and 0.4, and 0.3
   with the narrow smoothing.
"""

from __future__ import annotations

import argparse
import copy
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from report import machine, write_section
from stable_baselines3 import SAC, TD3
from zoo_runs import REPO, Run, evaluations, run_all, shipped_settings, write_variant

import sb3_demos_envs  # noqa: F401
from sb3_demos.policies.residual_wrapper import ResidualActionWrapper

RANDOM_ID = "ReacherPenaltyRandomSparse-v0"
BASE = f"models/bc_td3_{RANDOM_ID}_50.zip"


def make_weak_base(root: Path) -> None:
    if (root / BASE).exists():
        return
    root.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    demos = f"demos/{RANDOM_ID}_ik_50.npz"
    for args in (
        ["collect", "--env", RANDOM_ID, "--episodes", "50", "--noise-std", "0.1", "--seed", "0", "--output", demos],
        ["bc", "--algo", "td3", "--env", RANDOM_ID, "--demos", demos, "--output", BASE, "--seed", "0"],
    ):
        subprocess.run([sys.executable, "-m", "sb3_demos.cli", *args, "--no-progress-bar"], cwd=root, env=env, check=True)


WRAPPER = "sb3_demos.ResidualActionWrapper"
WEAK_STEPS = 20_000  # length of every run of B, C and D
CHECKPOINT_STEPS = range(2000, WEAK_STEPS + 1, 2000)  # B's shipped setting and D keep these
CHECKPOINTS: tuple[str, ...] = ("--save-freq", str(CHECKPOINT_STEPS.step))
# B: name -> (results label, YAML settings replaced in the shipped setting, wrapper kwargs replaced)
B_SETTINGS: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] = {
    "scale 0.2, noise 0.4 deg, gamma 0.99": ("bc50_base", {"gamma": 0.99, "noise_std": 0.0667}, {"residual_scale": 0.2}),
    "scale 0.2, noise 2 deg, gamma 0.99": ("bc50_noise2deg", {"gamma": 0.99, "noise_std": 0.333}, {"residual_scale": 0.2}),
    "scale 0.2, noise 2 deg, gamma 0.9": ("bc50_gamma0.9", {"noise_std": 0.333}, {"residual_scale": 0.2}),
    "scale 0.3, noise 2 deg, gamma 0.9, as shipped before tuning": ("bc50_scale0.3", {}, {}),
}
SHIPPED = next(name for name, (_, changes, wrapper_changes) in B_SETTINGS.items() if not changes and not wrapper_changes)


def changed(config: dict[str, Any], changes: dict[str, Any], wrapper_changes: dict[str, Any]) -> dict[str, Any]:
    """``config`` (changed in place) with some YAML settings and some of its wrapper's kwargs replaced."""
    config.update(changes)
    config["env_wrapper"][0][WRAPPER].update(wrapper_changes)
    return config


# B and C measured the entry as it was before the tuning study (benchmarks/tuning_studies.py);
# the shipped entry has carried the study's settings since: these put the earlier ones back
BEFORE_TUNING: dict[str, Any] = {
    "learning_rate": 1e-3, "batch_size": 640, "tau": 0.01, "train_freq": 1, "gradient_steps": 1,
    "callback": [{"sb3_demos.PreheatCallback": {"n_steps": 600, "noise_scale": 5.0}}],
}  # fmt: skip
BEFORE_TUNING_WRAPPER = {"residual_scale": 0.3}


def entry_before_tuning() -> dict[str, Any]:
    """``td3_residual_bc.yml``'s entry of the random-target id as B and C measured it."""
    return changed(shipped_settings("td3_residual_bc.yml", RANDOM_ID), copy.deepcopy(BEFORE_TUNING), BEFORE_TUNING_WRAPPER)


def b_settings(name: str) -> dict[str, Any]:
    """The YAML settings of one of B's settings: the entry before tuning with that setting's changes."""
    _, changes, wrapper_changes = B_SETTINGS[name]
    return changed(entry_before_tuning(), changes, wrapper_changes)


def reference_settings() -> dict[str, Any]:
    """C's reference (what its variants change): B's ``scale 0.2, noise 2 deg, gamma 0.99``."""
    return b_settings("scale 0.2, noise 2 deg, gamma 0.99")


def wrapper_kwargs_of(config: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in config["env_wrapper"][0][WRAPPER].items() if k != "base"}


def weak_runs(root: Path, n_seeds: int) -> list[tuple[str, Run, dict[str, Any]]]:
    """B's runs: (setting name, run, wrapper kwargs to evaluate it with); the shipped one keeps checkpoints."""
    runs = []
    for name, (label, changes, wrapper_changes) in B_SETTINGS.items():
        config = b_settings(name)
        conf = write_variant(root / f"td3_residual_{label}.yml", RANDOM_ID, config)
        extra = () if changes or wrapper_changes else CHECKPOINTS
        runs += [
            (name, Run("td3", RANDOM_ID, conf, s, WEAK_STEPS, label, extra), wrapper_kwargs_of(config)) for s in range(n_seeds)
        ]
    return runs


# C: name -> (algo, YAML settings replaced in B's shipped setting, wrapper kwargs replaced)
VARIANTS: dict[str, tuple[str, dict[str, Any], dict[str, Any]]] = {
    "noise 4 deg": ("td3", {"noise_std": 0.667}, {}),
    "residual scale 0.5 (noise 2 deg)": ("td3", {"noise_std": 0.133}, {"residual_scale": 0.5}),
    "observe_base_action": ("td3", {}, {"observe_base_action": True}),
    "n_steps 3": ("td3", {"n_steps": 3}, {}),
    "n_steps 5": ("td3", {"n_steps": 5}, {}),
    "gradient_steps 2": ("td3", {"gradient_steps": 2}, {}),
    "net_arch [400, 300]": ("td3", {"policy_kwargs": "dict(net_arch=[400, 300])"}, {}),
    "learning_rate 3e-4": ("td3", {"learning_rate": 3e-4}, {}),
    "tau 0.005": ("td3", {"tau": 0.005}, {}),
    "learning_rate 2e-3": ("td3", {"learning_rate": 2e-3}, {}),
    "gamma 0.95": ("td3", {"gamma": 0.95}, {}),
    "gamma 0.9": ("td3", {"gamma": 0.9}, {}),
    "gamma 0.8": ("td3", {"gamma": 0.8}, {}),
    "gamma 0.9, tau 0.005": ("td3", {"gamma": 0.9, "tau": 0.005}, {}),
    "gamma 0.9, target_policy_noise 0.1": ("td3", {"gamma": 0.9, "target_policy_noise": 0.1, "target_noise_clip": 0.25}, {}),
    "SAC (sac_residual_bc.yml)": ("sac", {}, {}),
}


def slug(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name.lower()).strip("_")


def variant_run(root: Path, name: str) -> tuple[Run, dict[str, Any]]:
    """The seed-0 run of one variant of C and the wrapper kwargs to evaluate it with."""
    algo, changes, wrapper_changes = VARIANTS[name]
    config = reference_settings() if algo == "td3" else shipped_settings(f"{algo}_residual_bc.yml", RANDOM_ID)
    config = changed(config, changes, wrapper_changes)
    if changes or wrapper_changes:
        conf = write_variant(root / f"variant_{slug(name)}.yml", RANDOM_ID, config)
    else:
        conf = f"{algo}_residual_bc.yml"
    return Run(algo, RANDOM_ID, conf, 0, WEAK_STEPS, f"variant_{slug(name)}"), wrapper_kwargs_of(config)


D_REFERENCE = "scale 0.2, noise 2 deg, gamma 0.9"
D_SEED = 3  # that setting's worst seed in B (94.0%)
# D: name -> (YAML settings replaced in B's D_REFERENCE setting, wrapper kwargs replaced); residual
# scale 0.3 with 2 degrees of noise is B's shipped setting, whose seed-3 run D reads from B
D_VARIANTS: dict[str, tuple[dict[str, Any], dict[str, Any]]] = {
    "reference (scale 0.2, gamma 0.9), with checkpoints": ({}, {}),
    "learning_rate lin_1e-3 (linear decay to 0)": ({"learning_rate": "lin_1e-3"}, {}),
    "gradient_steps 2": ({"gradient_steps": 2}, {}),
    "target_policy_noise 0.05": ({"target_policy_noise": 0.05, "target_noise_clip": 0.1}, {}),
    "residual scale 0.4 (noise 2 deg)": ({"noise_std": 0.1667}, {"residual_scale": 0.4}),
    "residual scale 0.3, target_policy_noise 0.05": (
        {"noise_std": 0.222, "target_policy_noise": 0.05, "target_noise_clip": 0.1},
        {"residual_scale": 0.3},
    ),
}


def d_run(root: Path, name: str) -> tuple[Run, dict[str, Any]]:
    """The seed-3 run of one variant of D (with checkpoints) and the wrapper kwargs to evaluate it with."""
    changes, wrapper_changes = D_VARIANTS[name]
    config = changed(b_settings(D_REFERENCE), changes, wrapper_changes)
    conf = write_variant(root / f"d_{slug(name)}.yml", RANDOM_ID, config)
    return Run("td3", RANDOM_ID, conf, D_SEED, WEAK_STEPS, f"d_{slug(name)}", CHECKPOINTS), wrapper_kwargs_of(config)


# first reset seeds of the 200 fixed episodes and of the 1000 held-out ones (a tighter estimate of each success rate)
TEST_SEED, HELD_OUT_SEED, N_HELD_OUT = 10_000, 20_000, 1000


def success_on_fixed_episodes(
    predict: Callable[[np.ndarray], np.ndarray], env: gym.Env, n: int = 200, first_seed: int = TEST_SEED
) -> tuple[float, float]:
    successes, returns = [], []
    for episode in range(n):
        obs, _ = env.reset(seed=first_seed + episode)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(predict(obs))
            total += float(reward)
            done = terminated or truncated
        successes.append(info["is_success"])
        returns.append(total)
    return float(np.mean(successes)), float(np.mean(returns))


def greedy(model: Any) -> Callable[[np.ndarray], np.ndarray]:
    return lambda obs: model.predict(obs, deterministic=True)[0]


def load_model(run: Run, root: Path, model_file: str = "") -> Any:
    """A run's final model, or the file ``model_file`` of its folder (a checkpoint)."""
    return (SAC if run.algo == "sac" else TD3).load(run.run_dir(root) / (model_file or f"{RANDOM_ID}.zip"))


def residual_env(root: Path, wrapper_kwargs: dict[str, Any]) -> gym.Env:
    return ResidualActionWrapper(gym.make(RANDOM_ID), base=str(root / BASE), **wrapper_kwargs)


def residual_success(run: Run, root: Path, wrapper_kwargs: dict[str, Any]) -> tuple[float, float]:
    """Success rate and mean return of a run's final residual model on the 200 fixed episodes."""
    return success_on_fixed_episodes(greedy(load_model(run, root)), residual_env(root, wrapper_kwargs))


def checkpoint_success(run: Run, root: Path, wrapper_kwargs: dict[str, Any]) -> list[float]:
    """Success on the 200 fixed episodes at each of ``CHECKPOINT_STEPS``, then of the final model.

    The checkpoint at the last step is saved before that step's gradient update, the final model after it.
    """
    missing = [s for s in CHECKPOINT_STEPS if not (run.run_dir(root) / f"rl_model_{s}_steps.zip").exists()]
    if missing:
        raise FileNotFoundError(f"{run.run_dir(root)} has no checkpoints at steps {missing}: run it with {CHECKPOINTS}")
    env = residual_env(root, wrapper_kwargs)
    files = [f"rl_model_{s}_steps.zip" for s in CHECKPOINT_STEPS] + [""]
    return [success_on_fixed_episodes(greedy(load_model(run, root, name)), env)[0] for name in files]


def curve_row(label: str, values: list[float]) -> str:
    return f"| {label} | " + " | ".join(f"{v:.1%}" for v in values) + " |"


CURVE_HEADER = (
    "| run | " + " | ".join(f"{s // 1000}k" for s in CHECKPOINT_STEPS) + " | final |\n|---|"
    + "---|" * (len(CHECKPOINT_STEPS) + 1)
)  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5, help="seeds of part A")
    parser.add_argument("--weak-seeds", type=int, default=5, help="seeds of part B (20 000 steps each)")
    parser.add_argument(
        "--variants",
        action="store_true",
        help=f"also run parts C and D ({len(VARIANTS)} + {len(D_VARIANTS)} runs of {WEAK_STEPS} steps)",
    )
    parser.add_argument("--root", type=Path, default=REPO / "benchmarks" / "results" / "residual")
    args = parser.parse_args()
    if args.variants and args.weak_seeds <= D_SEED:
        raise ValueError(f"--variants reads seed {D_SEED} of B's shipped setting: it needs --weak-seeds > {D_SEED}")
    make_weak_base(args.root)
    fixed = [Run("td3", "ReacherPenaltySparse-v0", "td3_residual.yml", s, 10_000, "ik_base") for s in range(args.seeds)]
    weak = weak_runs(args.root, args.weak_seeds)
    timing_a = run_all(fixed, args.root, eval_freq=250)
    timing_b = run_all([run for _, run, _ in weak], args.root, eval_freq=2000)

    base_return = 252.0  # the IK expert's deterministic return on the fixed task (benchmarks/expert_quality.py)
    rows_a = [
        "| seed | eval success at step 250 | lowest eval success, 250..10 000 | final eval return (IK base: 252) "
        "| steps on target in the final episode (base: 13) |",
        "|---|---|---|---|---|",
    ]
    kept = 0
    for run in fixed:
        curve = evaluations(run, args.root)
        final = curve["returns"][-1]
        kept += bool(curve["success"].min() >= 0.8 and final >= base_return)
        # sparse return = 20 * on_target - (21 - on_target) without zone entries
        on_target = (final + 21) / 21
        rows_a.append(
            f"| {run.seed} | {curve['success'][0]:.0%} | {curve['success'].min():.0%} | {final:.0f} | {on_target:.0f} |"
        )
    rows_a.append(f"\nSeeds that never fell below 80% and ended with a return >= the base's: {kept}/{len(fixed)}.")

    env = gym.make(RANDOM_ID)
    base_model = TD3.load(args.root / BASE)
    base_success, base_ret = success_on_fixed_episodes(greedy(base_model), env)
    base_held_out, _ = success_on_fixed_episodes(greedy(base_model), env, N_HELD_OUT, HELD_OUT_SEED)
    rows_b = [
        f"| policy | success on 200 fixed episodes | mean return | success on {N_HELD_OUT} held-out episodes |",
        "|---|---|---|---|",
        f"| BC base alone (50 demos) | {base_success:.1%} | {base_ret:.1f} | {base_held_out:.1%} |",
    ]
    gains: dict[str, list[float]] = {name: [] for name in B_SETTINGS}
    held_out_gains: dict[str, list[float]] = {name: [] for name in B_SETTINGS}
    successes: dict[tuple[str, int], float] = {}
    for name, run, wrapper_kwargs in weak:
        policy, wrapped = greedy(load_model(run, args.root)), residual_env(args.root, wrapper_kwargs)
        success, ret = success_on_fixed_episodes(policy, wrapped)
        gains[name].append(success - base_success)
        successes[name, run.seed] = success
        held_out, _ = success_on_fixed_episodes(policy, wrapped, N_HELD_OUT, HELD_OUT_SEED)
        held_out_gains[name].append(held_out - base_held_out)
        rows_b.append(f"| residual TD3 ({name}), seed {run.seed}, 20 000 steps | {success:.1%} | {ret:.1f} | {held_out:.1%} |")

    def met(values: list[float]) -> str:  # gains are differences of fractions of episodes: allow for rounding
        n_met = sum(g >= 0.2 - 1e-9 for g in values)
        return f"{np.mean(values) * 100:+.1f} points on average, seeds with >= +20 points: {n_met}/{len(values)}"

    for name, values in gains.items():
        rows_b.append(f"\n{name}: gain over the base {met(values)}; on the held-out episodes {met(held_out_gains[name])}.")
    shipped_runs = [(run, wrapper_kwargs) for name, run, wrapper_kwargs in weak if name == SHIPPED]
    rows_b += ["\nThe shipped setting on the same 200 episodes at its checkpoints:\n", CURVE_HEADER]
    rows_b += [curve_row(f"seed {run.seed}", checkpoint_success(run, args.root, kw)) for run, kw in shipped_runs]
    part_c = ""
    if args.variants:
        variants = {name: variant_run(args.root, name) for name in VARIANTS}
        timing_c = run_all([run for run, _ in variants.values()], args.root, eval_freq=2000)
        rows_c = [
            f"C. Variants of B's `scale 0.2, noise 2 deg, gamma 0.99` setting, seed 0 ({timing_c}); that setting's seed 0: "
            f"{successes['scale 0.2, noise 2 deg, gamma 0.99', 0]:.1%}.\n",
            "| variant | success on 200 fixed episodes | gain over the base | mean return |",
            "|---|---|---|---|",
        ]
        for name, (run, wrapper_kwargs) in variants.items():
            success, ret = residual_success(run, args.root, wrapper_kwargs)
            rows_c.append(f"| {name} | {success:.1%} | {(success - base_success) * 100:+.1f} | {ret:.1f} |")
        d_runs = {name: d_run(args.root, name) for name in D_VARIANTS}
        timing_d = run_all([run for run, _ in d_runs.values()], args.root, eval_freq=2000)
        d_runs["residual scale 0.3 (noise 2 deg): B's shipped setting"] = next(
            (run, kw) for run, kw in shipped_runs if run.seed == D_SEED
        )
        rows_d = [
            f"D. Variants of B's `{D_REFERENCE}` setting, seed {D_SEED} ({timing_d}); success on the 200 fixed "
            f"episodes at each checkpoint. That setting's seed {D_SEED} in B: {successes[D_REFERENCE, D_SEED]:.1%}.\n",
            CURVE_HEADER.replace("| run |", "| variant |"),
        ]
        rows_d += [curve_row(name, checkpoint_success(run, args.root, kw)) for name, (run, kw) in d_runs.items()]
        part_c = "\n\n" + "\n".join(rows_c) + "\n\n" + "\n".join(rows_d)
    header = (
        f"Command: `python benchmarks/residual_learning.py --seeds {args.seeds} --weak-seeds {args.weak_seeds}"
        f"{' --variants' if args.variants else ''}` (A: {timing_a}; B: {timing_b}; {machine()})."
    )
    write_section(
        "residual-learning",
        header + "\n\nA. IK base, `ReacherPenaltySparse-v0`:\n\n" + "\n".join(rows_a)
        + f"\n\nB. Weak BC base, `{RANDOM_ID}`:\n\n" + "\n".join(rows_b) + part_c,
    )  # fmt: skip


if __name__ == "__main__":
    main()
