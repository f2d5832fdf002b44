"""The peer library for "Random targets: beyond DDPGfD": d3rlpy's IQL and TD3+BC, offline then online.

    python benchmarks/d3rlpy_peer.py [--seeds 5] [--regimes R1 R2 R3] [--algos iql td3_plus_bc] [--n-jobs 2]

d3rlpy 2.8.1 pins gymnasium 1.0.0, which SB3 2.9 does not accept, so this script makes a venv
of its own (``benchmarks/results/d3rlpy/venv``: ``torch==2.13.0``, ``d3rlpy==2.8.1``, pymunk and
this package installed without dependencies; only ``sb3_demos_envs`` is imported there) and
runs every (regime, algorithm, seed) in it as a worker process (``--worker``), one torch thread
each. Everything a cell shares with the SB3 methods of ``benchmarks/beyond_ddpgfd.py`` is the
same: the regime's demonstration file (the same ``.npz``), the seeds, ``ReacherPenaltyRandomSparse-v0``,
the evaluation episodes (200 fixed ones from reset seed 10 000 every 1000 env steps, the final
policy on 1000 held-out ones from reset seed 20 000) and the budget of 10 000 env steps.

Per run: 3000 offline gradient steps on the demonstrations (batch 640, as the TD3 YAMLs'
batch), then ``fit_online`` for 10 000 env steps, one update per step, with the demonstrations
kept in its replay buffer; d3rlpy's defaults otherwise (TD3+BC explores with ``NormalNoise``
std 0.1, IQL samples its Gaussian policy). The ``*_known`` algorithms are the same with the
settings known to work here (:data:`KNOWN_GOOD`: actor lr 1e-4, critic lr 1e-3, tau 0.01), so the
peer is not judged at defaults only. Wall seconds count training only (offline steps
included), not the evaluations. Each run's result (a few numbers) is kept in git under
``benchmarks/recorded/d3rlpy`` (the grid resumes in a fresh checkout), read by ``beyond_ddpgfd.py``,
which puts them in its table; the venv, the locks and d3rlpy's logs stay under
``benchmarks/results/d3rlpy``. Two invocations can
share the work: a run is locked while it runs (``run.lock`` beside its result), and the other
invocation skips it.
"""

from __future__ import annotations

import argparse
import fcntl
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent / "results" / "d3rlpy"
RECORDED = Path(__file__).resolve().parent / "recorded" / "d3rlpy"
REPO = Path(__file__).resolve().parents[1]
ENV_ID = "ReacherPenaltyRandomSparse-v0"
ALGOS = {
    "iql": "d3rlpy IQL",
    "td3_plus_bc": "d3rlpy TD3+BC",
    "iql_known": "d3rlpy IQL, known-good settings",
    "td3_plus_bc_known": "d3rlpy TD3+BC, known-good settings",
}
#: the settings known to work for d3rlpy on this task (the issue's IQL probe: 0.97-1.0 on R1, seeds 1-3),
#: which are also this project's pre-tuning TD3 settings; batch 640 is every cell's
KNOWN_GOOD = {"actor_learning_rate": 1e-4, "critic_learning_rate": 1e-3, "tau": 0.01}
N_OFFLINE, N_ONLINE, EVAL_EVERY, BATCH_SIZE = 3000, 10_000, 1000, 640
FIXED_SEED, HELD_OUT_SEED, N_FIXED, N_HELD_OUT = 10_000, 20_000, 200, 1000
VENV_PACKAGES = ("torch==2.13.0", "d3rlpy==2.8.1", "pymunk>=7,<8")


def result_path(regime: str, algo: str, seed: int) -> Path:
    """A run's result, kept in git (a few numbers: the grid resumes and its tables regenerate in a fresh checkout)."""
    return RECORDED / f"{regime}-{algo}" / f"seed{seed}.json"


def work_path(regime: str, algo: str, seed: int) -> Path:
    """Where the worker writes the result, beside its lock and d3rlpy's logs (ignored by git)."""
    return ROOT / f"{regime}-{algo}" / f"seed{seed}" / "evaluation.json"


def record_finished() -> int:
    """Copy results finished in the work folder (by this or an earlier invocation) to :func:`result_path`.

    :return: how many were copied
    """
    copied = 0
    for work in ROOT.glob("*-*/seed*/evaluation.json"):
        cell, seed = work.parent.parent.name, int(work.parent.name.removeprefix("seed"))
        regime, algo = cell.split("-", 1)
        target = result_path(regime, algo, seed)
        if not target.exists():
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(work.read_text())
            copied += 1
    return copied


def load_results(regime: str, algo: str, seeds: range) -> list[dict[str, Any]]:
    """The cached results of one cell, for the seeds that have run (in seed order)."""
    paths = [result_path(regime, algo, seed) for seed in seeds]
    return [json.loads(path.read_text()) for path in paths if path.exists()]


def venv_python() -> Path:
    """The d3rlpy venv's interpreter, made on first use."""
    venv = ROOT / "venv"
    python = venv / "bin" / "python"
    if not (venv / "ready").exists():
        subprocess.run([sys.executable, "-m", "venv", "--clear", str(venv)], check=True)
        pip = [str(python), "-m", "pip", "install", "--quiet"]
        subprocess.run([*pip, VENV_PACKAGES[0]], check=True)  # the CPU build first, as the README does
        subprocess.run([*pip, *VENV_PACKAGES[1:]], check=True)
        subprocess.run([*pip, "--no-deps", str(REPO)], check=True)
        (venv / "ready").write_text("")
    return python


# ---------------------------------------------------------------------------------------------
# the worker: runs inside the d3rlpy venv (no SB3, no sb3_demos)


def success(algo: Any, n_episodes: int, first_seed: int) -> float:
    """Deterministic success of a d3rlpy policy over episodes with reset seeds ``first_seed, ...``.

    ``bc_quality.success``'s rule, restated: that module imports SB3, which this venv cannot have.
    """
    import gymnasium as gym

    env = gym.make(ENV_ID)
    results = []
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=first_seed + episode)
        done = False
        while not done:
            action = algo.predict(obs[None].astype(np.float32))[0]
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        results.append(bool(info["is_success"]))
    return float(np.mean(results))


def worker(demo_file: str, algo_name: str, seed: int, output: str, n_fixed: int, n_held_out: int, scale: float) -> None:
    import d3rlpy
    import gymnasium as gym
    import torch as th

    import sb3_demos_envs  # noqa: F401

    th.set_num_threads(1)
    d3rlpy.seed(seed)
    data = np.load(demo_file, allow_pickle=False)
    dataset = d3rlpy.dataset.MDPDataset(
        observations=data["observations"],
        actions=data["actions"],
        rewards=data["rewards"],
        terminals=data["terminated"].astype(np.float32),
        timeouts=data["truncated"].astype(np.float32),
    )
    settings = KNOWN_GOOD if algo_name.endswith("_known") else {}
    if algo_name.startswith("iql"):
        algo = d3rlpy.algos.IQLConfig(batch_size=BATCH_SIZE, **settings).create(device="cpu:0")
        explorer = None
    else:
        algo = d3rlpy.algos.TD3PlusBCConfig(batch_size=BATCH_SIZE, **settings).create(device="cpu:0")
        explorer = d3rlpy.algos.NormalNoise(mean=0.0, std=0.1)
    env = gym.make(ENV_ID)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    n_offline, n_online, every = (int(N_OFFLINE * scale), int(N_ONLINE * scale), max(1, int(EVAL_EVERY * scale)))
    logs = str(Path(output).parent / "d3rlpy_logs")
    start = time.perf_counter()
    algo.fit(dataset, n_steps=n_offline, n_steps_per_epoch=n_offline, show_progress=False, experiment_name="offline",
             logger_adapter=d3rlpy.logging.FileAdapterFactory(root_dir=logs))  # fmt: skip
    evaluation_seconds = [0.0]  # excluded from the wall time
    t0 = time.perf_counter()
    offline = success(algo, n_fixed, FIXED_SEED)
    evaluation_seconds[0] += time.perf_counter() - t0
    curve, curve_wall = [], []

    def evaluate(algo: Any, epoch: int, total_step: int) -> None:
        if total_step % every == 0:
            t0 = time.perf_counter()
            curve_wall.append(t0 - start - evaluation_seconds[0])
            curve.append(success(algo, n_fixed, FIXED_SEED))
            evaluation_seconds[0] += time.perf_counter() - t0

    buffer = d3rlpy.dataset.create_fifo_replay_buffer(limit=1_000_000, episodes=dataset.episodes)
    algo.fit_online(env, buffer, explorer, n_steps=n_online, n_steps_per_epoch=n_online, update_start_step=0,
                    random_steps=0, show_progress=False, experiment_name="online", save_interval=10**9,
                    logger_adapter=d3rlpy.logging.FileAdapterFactory(root_dir=logs), callback=evaluate)  # fmt: skip
    result = {
        "offline": offline,
        "curve": curve,
        "curve_wall": curve_wall,
        "final_fixed": curve[-1],
        "held_out": success(algo, n_held_out, HELD_OUT_SEED),
        "wall_seconds": curve_wall[-1],
    }
    Path(output).write_text(json.dumps(result))


# ---------------------------------------------------------------------------------------------
# the orchestrator: runs in the project's environment


def run_one(python: Path, regime: str, algo: str, seed: int, smoke: bool) -> tuple[str, int | None, float]:
    """One worker run; ``None`` as its code when another invocation has it (running or done)."""
    name = f"{regime} {algo} seed {seed}"
    output = work_path(regime, algo, seed) if not smoke else Path(f"/tmp/d3rlpy_smoke/{regime}-{algo}-{seed}.json")
    output.parent.mkdir(parents=True, exist_ok=True)
    with open(output.parent / "run.lock", "w") as lock:
        try:  # held until the run ends, released by the OS if this process dies
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return name, None, 0.0
        if not smoke and (result_path(regime, algo, seed).exists() or output.exists()):
            record_finished()
            return name, None, 0.0
        code, seconds = _run_locked(python, regime, algo, seed, smoke, output)
        if code == 0 and not smoke:
            record_finished()
        return name, code, seconds


def _run_locked(python: Path, regime: str, algo: str, seed: int, smoke: bool, output: Path) -> tuple[int, float]:
    """The worker process's exit code and wall seconds."""
    from regimes import ROOT as SB3_ROOT
    from regimes import regime_recipe

    demo_file = SB3_ROOT / regime_recipe(regime)["path"]
    sizes = ("5", "5", "0.01") if smoke else (str(N_FIXED), str(N_HELD_OUT), "1")
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    command = [str(python), __file__, "--worker", str(demo_file), algo, str(seed), str(output), *sizes]
    t0 = time.perf_counter()
    result = subprocess.run(command, env=env, capture_output=True, text=True, cwd=output.parent)
    if result.returncode != 0:
        print(result.stderr[-3000:], file=sys.stderr)
    return result.returncode, time.perf_counter() - t0


def prepare_demos(regimes: list[str]) -> None:
    """The regimes' demonstration files, the very ones ``beyond_ddpgfd.py``'s runs use."""
    from regimes import ROOT as SB3_ROOT
    from regimes import regime_demos

    for regime in regimes:
        regime_demos(SB3_ROOT, regime)


def known_good_report(seeds: range, regimes: list[str]) -> str:
    """The ``*_known`` cells (d3rlpy with the settings known to work), from the runs kept so far."""
    from stats import bootstrap_ci, iqm

    rows = [
        "| regime | algorithm | seeds | held out, IQM [95% CI] | range | offline (fixed 200) | first >= 0.9 (fixed) | wall |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for regime in regimes:
        for algo in ("iql_known", "td3_plus_bc_known"):
            results = load_results(regime, algo, seeds)
            if not results:
                rows.append(f"| {regime} | {ALGOS[algo]} | 0 of {len(seeds)} | not run yet | | | | |")
                continue
            held = np.array([r["held_out"] for r in results])
            low, high = bootstrap_ci(held) if len(held) > 1 else (held[0], held[0])
            firsts = [next((EVAL_EVERY * (i + 1) for i, v in enumerate(r["curve"]) if v >= 0.9), None) for r in results]
            reached = [f for f in firsts if f is not None]
            first = (
                f"{int(np.median(reached))} ({len(reached)}/{len(results)})" if reached else f"not reached (0/{len(results)})"
            )
            rows.append(
                f"| {regime} | {ALGOS[algo]} | {len(results)} of {len(seeds)} | {iqm(held):.3f} [{low:.3f}, {high:.3f}] | "
                f"{held.min():.3f}-{held.max():.3f} | {np.mean([r['offline'] for r in results]):.3f} | {first} | "
                f"{np.mean([r['wall_seconds'] for r in results]):.0f} s |"
            )
    return "\n".join(rows)


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        demo_file, algo, seed, output, n_fixed, n_held_out, scale = sys.argv[2:9]
        worker(demo_file, algo, int(seed), output, int(n_fixed), int(n_held_out), float(scale))
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--regimes", nargs="+", choices=["R1", "R2", "R3"], default=["R1", "R2", "R3"])
    parser.add_argument("--algos", nargs="+", choices=sorted(ALGOS), default=sorted(ALGOS))
    parser.add_argument("--n-jobs", type=int, default=2)
    parser.add_argument("--smoke", action="store_true", help="1%% of the budget, seed 1, 5 evaluation episodes, /tmp")
    parser.add_argument("--report", action="store_true", help="print the known-good cells' table from the runs kept")
    args = parser.parse_args()
    if args.report:
        from report import machine, write_section

        record_finished()
        table = known_good_report(range(1, args.seeds + 1), args.regimes)
        write_section(
            "d3rlpy-known-good",
            "\n".join(
                [
                    "### d3rlpy with the settings known to work",
                    "",
                    f"`python benchmarks/d3rlpy_peer.py --seeds {args.seeds} --algos iql_known td3_plus_bc_known` "
                    f"({machine()}), "
                    "then `--report`. The same cells as above (the regime's demonstration file, 3000 offline steps, "
                    "10 000 online steps, batch 640, the same evaluation episodes) with actor lr 1e-4, critic lr 1e-3 "
                    "and tau 0.01 instead of d3rlpy's defaults (3e-4, 3e-4, 0.005): the settings the issue found to "
                    "work for IQL, which are also this project's pre-tuning TD3 settings. Wall seconds are per run, "
                    "two runs sharing the two cores.",
                    "",
                    table,
                ]
            ),
        )
        return
    record_finished()
    python = venv_python()
    prepare_demos(args.regimes)
    seeds = range(1, 2 if args.smoke else args.seeds + 1)
    todo = [
        (regime, algo, seed)
        for regime in args.regimes
        for algo in args.algos
        for seed in seeds
        if args.smoke or not result_path(regime, algo, seed).exists()
    ]
    print(f"running {len(todo)} d3rlpy runs on {args.n_jobs} workers")
    start = time.perf_counter()
    with ThreadPoolExecutor(args.n_jobs) as pool:
        jobs = pool.map(lambda job: run_one(python, job[0], job[1], job[2], args.smoke), todo)
        for done, (name, code, seconds) in enumerate(jobs, 1):
            status = "ok" if code == 0 else "run by another invocation" if code is None else f"FAILED ({code})"
            print(f"[{done}/{len(todo)}] {name}: {status} in {seconds:.0f} s (elapsed {time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
