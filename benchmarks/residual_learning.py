"""Residual TD3 on the IK expert and on a weak BC base (issue: residual policy).

    python benchmarks/residual_learning.py --seeds 5 --weak-seeds 5 --variants

A. ReacherPenaltySparse-v0, hyperparams/td3_residual.yml (IK base, residual scale 0.2, zero
   initial residual, 600 pre-heating steps with noise x5), 10 000 steps, deterministic eval every
   250 steps. Fixed start and target: each eval is one episode, success 0 or 1.
B. ReacherPenaltyRandomSparse-v0, hyperparams/td3_residual_bc.yml with a deliberately weak base:
   TD3 behaviour-cloned from 50 IK demos (`sb3-demos bc`), 20 000 steps. The base alone and each
   final residual model are evaluated on the same 200 episodes (reset seeds 10 000..10 199).
   Three settings: the YAML as shipped (exploration noise std 0.333 in residual units, the
   report's 2 degrees of executed joint step at residual scale 0.2; gamma 0.9), and two
   generated into the results folder with the report's gamma 0.99: ``noise 2 deg`` and
   ``noise 0.4 deg`` (std 0.0667, the other residual YAMLs' value).
C. (``--variants``) one seed of each variant of B's ``noise 2 deg`` setting (gamma 0.99, the
   setting shipped before gamma 0.9 was found here): more exploration noise, a larger residual
   scale, the base action in the observation, n-step returns, two gradient steps per env step,
   larger nets, a lower and a higher learning rate, a slower target update, shorter horizons
   (gamma 0.95, 0.9 = the shipped setting, 0.8), gamma 0.9 with a slower target update or a
   narrower target policy smoothing, and residual SAC (``sac_residual_bc.yml`` as shipped).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from report import machine, write_section
from stable_baselines3 import SAC, TD3
from zoo_runs import REPO, Run, evaluations, run_all, shipped_settings, write_variant

import sb3_demos_envs  # noqa: F401
from sb3_demos.wrappers import ResidualActionWrapper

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


def reference_settings() -> dict[str, Any]:
    """B's shipped setting with the report's gamma 0.99: what C's variants and ``noise_variant`` change."""
    config = shipped_settings("td3_residual_bc.yml", RANDOM_ID)
    config["gamma"] = 0.99
    return config


def noise_variant(root: Path, noise_std: float) -> str:
    config = reference_settings()
    config["noise_std"] = noise_std
    return write_variant(root / f"td3_residual_bc_noise{noise_std}.yml", RANDOM_ID, config)


WRAPPER = "sb3_demos.wrappers.ResidualActionWrapper"
# name -> (algo, YAML settings replaced in B's shipped setting, wrapper kwargs replaced)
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


def variant_run(root: Path, name: str) -> tuple[Run, dict[str, Any]]:
    """The seed-0 run of one variant and the wrapper kwargs to evaluate it with."""
    algo, changes, wrapper_changes = VARIANTS[name]
    config = reference_settings() if algo == "td3" else shipped_settings(f"{algo}_residual_bc.yml", RANDOM_ID)
    config.update(changes)
    config["env_wrapper"][0][WRAPPER].update(wrapper_changes)
    wrapper_kwargs = {k: v for k, v in config["env_wrapper"][0][WRAPPER].items() if k != "base"}
    slug = "".join(c if c.isalnum() else "_" for c in name.lower()).strip("_")
    if changes or wrapper_changes:
        conf = write_variant(root / f"variant_{slug}.yml", RANDOM_ID, config)
    else:
        conf = f"{algo}_residual_bc.yml"
    return Run(algo, RANDOM_ID, conf, 0, 20_000, f"variant_{slug}"), wrapper_kwargs


def success_on_fixed_episodes(predict, env: gym.Env, n: int = 200) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    successes, returns = [], []
    for episode in range(n):
        obs, _ = env.reset(seed=10_000 + episode)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(predict(obs))
            total += float(reward)
            done = terminated or truncated
        successes.append(info["is_success"])
        returns.append(total)
    return float(np.mean(successes)), float(np.mean(returns))


def residual_success(run: Run, root: Path, wrapper_kwargs: dict[str, Any]) -> tuple[float, float]:
    """Success rate and mean return of a run's final residual model on the 200 fixed episodes."""
    model = (SAC if run.algo == "sac" else TD3).load(run.run_dir(root) / f"{RANDOM_ID}.zip")
    wrapped = ResidualActionWrapper(gym.make(RANDOM_ID), base=str(root / BASE), **wrapper_kwargs)
    return success_on_fixed_episodes(lambda o: model.predict(o, deterministic=True)[0], wrapped)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5, help="seeds of part A")
    parser.add_argument("--weak-seeds", type=int, default=5, help="seeds of part B (20 000 steps each)")
    parser.add_argument("--variants", action="store_true", help="also run part C (16 runs of 20 000 steps)")
    parser.add_argument("--root", type=Path, default=REPO / "benchmarks" / "results" / "residual")
    args = parser.parse_args()
    make_weak_base(args.root)
    fixed = [Run("td3", "ReacherPenaltySparse-v0", "td3_residual.yml", s, 10_000, "ik_base") for s in range(args.seeds)]
    weak_settings = {
        "noise 0.4 deg, gamma 0.99": (noise_variant(args.root, 0.0667), "bc50_base"),
        "noise 2 deg, gamma 0.99": (noise_variant(args.root, 0.333), "bc50_noise2deg"),
        "noise 2 deg, gamma 0.9, as shipped": ("td3_residual_bc.yml", "bc50_gamma0.9"),
    }
    weak = [
        (name, Run("td3", RANDOM_ID, conf, s, 20_000, label))
        for name, (conf, label) in weak_settings.items()
        for s in range(args.weak_seeds)
    ]
    timing_a = run_all(fixed, args.root, eval_freq=250)
    timing_b = run_all([run for _, run in weak], args.root, eval_freq=2000)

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
    base_success, base_ret = success_on_fixed_episodes(lambda o: base_model.predict(o, deterministic=True)[0], env)
    rows_b = [
        "| policy | success on 200 fixed episodes | mean return |",
        "|---|---|---|",
        f"| BC base alone (50 demos) | {base_success:.1%} | {base_ret:.1f} |",
    ]
    gains: dict[str, list[float]] = {name: [] for name in weak_settings}
    reference_seed0 = float("nan")
    for name, run in weak:
        success, ret = residual_success(run, args.root, {"residual_scale": 0.2})
        gains[name].append(success - base_success)
        if name == "noise 2 deg, gamma 0.99" and run.seed == 0:
            reference_seed0 = success
        rows_b.append(f"| residual TD3 ({name}), seed {run.seed}, 20 000 steps | {success:.1%} | {ret:.1f} |")
    for name, values in gains.items():
        rows_b.append(
            f"\n{name}: gain over the base {np.mean(values) * 100:+.1f} points on average; seeds with >= +20 points: "
            f"{sum(g >= 0.2 for g in values)}/{len(values)}."
        )
    part_c = ""
    if args.variants:
        variants = {name: variant_run(args.root, name) for name in VARIANTS}
        timing_c = run_all([run for run, _ in variants.values()], args.root, eval_freq=2000)
        rows_c = [
            f"C. Variants of B's `noise 2 deg, gamma 0.99` setting, seed 0 ({timing_c}); that setting's seed 0: "
            f"{reference_seed0:.1%}.\n",
            "| variant | success on 200 fixed episodes | gain over the base | mean return |",
            "|---|---|---|---|",
        ]
        for name, (run, wrapper_kwargs) in variants.items():
            success, ret = residual_success(run, args.root, wrapper_kwargs)
            rows_c.append(f"| {name} | {success:.1%} | {(success - base_success) * 100:+.1f} | {ret:.1f} |")
        part_c = "\n\n" + "\n".join(rows_c)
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
