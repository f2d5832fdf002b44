"""Run a grid of ``rl_zoo3.train`` jobs in parallel, resumably, and read their evaluations.

Every run is a subprocess ``python -m rl_zoo3.train ... --gym-packages sb3_demos_envs`` with a
YAML from ``hyperparams/``, in one shared working directory (so demonstrations are collected
once per recipe and cached). A run whose ``evaluations.npz`` exists is skipped.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Run:
    """One training run: algorithm, env id, YAML file, seed and extra rl_zoo3 arguments."""

    algo: str
    env_id: str
    conf: str
    seed: int
    n_timesteps: int
    label: str
    extra: tuple[str, ...] = field(default=())

    def log_folder(self, root: Path) -> Path:
        return root / "logs" / self.label

    def run_dir(self, root: Path) -> Path:
        return self.log_folder(root) / self.algo / f"{self.env_id}_1"

    def command(self, root: Path, eval_freq: int) -> list[str]:
        return [
            sys.executable, "-m", "rl_zoo3.train", "--algo", self.algo, "--env", self.env_id,
            "--gym-packages", "sb3_demos_envs", "--conf-file", str(REPO / "hyperparams" / self.conf),
            "-n", str(self.n_timesteps), "--seed", str(self.seed), "--eval-freq", str(eval_freq),
            "--eval-episodes", "1", "--n-eval-envs", "1", "--log-folder", str(self.log_folder(root)),
            "--verbose", "0", *self.extra,
        ]  # fmt: skip


def prepare_demos(root: Path, runs: list[Run]) -> None:
    """Collect every recipe's demonstrations once, before the parallel runs start."""
    import yaml

    from sb3_demos.collection import DemoRecipe

    seen = set()
    for run in runs:
        kwargs = yaml.safe_load((REPO / "hyperparams" / run.conf).read_text())[run.env_id].get("replay_buffer_kwargs")
        if isinstance(kwargs, dict) and isinstance(kwargs.get("demos"), dict) and kwargs["demos"]["path"] not in seen:
            seen.add(kwargs["demos"]["path"])
            cwd = os.getcwd()
            os.chdir(root)
            try:
                DemoRecipe.from_spec(kwargs["demos"]).load_or_collect(progress_bar=False)
            finally:
                os.chdir(cwd)


def run_all(runs: list[Run], root: Path, eval_freq: int, n_jobs: int = 2) -> None:
    root.mkdir(parents=True, exist_ok=True)
    prepare_demos(root, runs)
    todo = [r for r in runs if not (r.run_dir(root) / "evaluations.npz").exists()]
    print(f"{len(runs) - len(todo)} of {len(runs)} runs already done; running {len(todo)} on {n_jobs} workers")
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "SDL_VIDEODRIVER": "dummy"}
    start = time.perf_counter()

    def one(run: Run) -> tuple[Run, int, float]:
        t0 = time.perf_counter()
        result = subprocess.run(run.command(root, eval_freq), cwd=root, env=env, capture_output=True, text=True)
        if result.returncode != 0:
            print(result.stderr[-2000:], file=sys.stderr)
        return run, result.returncode, time.perf_counter() - t0

    with ThreadPoolExecutor(n_jobs) as pool:
        futures = [pool.submit(one, run) for run in todo]
        for done, future in enumerate(as_completed(futures), 1):
            run, code, seconds = future.result()
            status = "ok" if code == 0 else f"FAILED ({code})"
            print(f"[{done}/{len(todo)}] {run.label} {run.algo} {run.env_id} seed {run.seed}: {status} in {seconds:.0f} s "
                  f"(elapsed {time.perf_counter() - start:.0f} s)", flush=True)  # fmt: skip


def evaluations(run: Run, root: Path) -> dict[str, np.ndarray]:
    """Eval curve of a run: timesteps, mean return, success (per eval point)."""
    data = np.load(run.run_dir(root) / "evaluations.npz")
    return {
        "timesteps": data["timesteps"],
        "returns": data["results"].mean(axis=1),
        "success": data["successes"].mean(axis=1) if "successes" in data.files else np.full(len(data["timesteps"]), np.nan),
    }
