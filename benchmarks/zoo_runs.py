"""Run a grid of ``rl_zoo3.train`` jobs in parallel, resumably, and read their evaluations.

Every run is a subprocess ``python -m rl_zoo3.train ... --gym-packages sb3_demos_envs`` with a
YAML from ``hyperparams/``, in one shared working directory (so demonstrations are collected
once per recipe and cached). A run counts as finished only when rl_zoo3 saved its final model,
which it does after ``n_timesteps`` steps (``evaluations.npz`` is rewritten at every evaluation,
so it also exists for a run killed half-way): finished runs are skipped, the folders of
unfinished ones (and of runs whose YAML has changed since they ran) are deleted and the runs
started again.
"""

from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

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
    gym_packages: tuple[str, ...] = ("sb3_demos_envs",)

    def conf_path(self) -> Path:
        """``conf`` is a file of hyperparams/ or an absolute path (e.g. a generated ablation)."""
        return Path(self.conf) if Path(self.conf).is_absolute() else REPO / "hyperparams" / self.conf

    def log_folder(self, root: Path) -> Path:
        # one folder per run: rl_zoo3 numbers experiments by counting the folders already there,
        # which races when parallel runs share a log folder
        return root / "logs" / self.label / f"seed{self.seed}"

    def run_dir(self, root: Path) -> Path:
        return self.log_folder(root) / self.algo / f"{self.env_id}_1"

    def model_path(self, root: Path) -> Path:
        """The final model rl_zoo3 saves once ``learn`` has returned: ``{env_id}.zip`` in :meth:`run_dir`."""
        return self.run_dir(root) / f"{self.env_id}.zip"

    def finished(self, root: Path) -> bool:
        """rl_zoo3 saved ``{env_id}.zip`` (once ``learn`` returned, i.e. after ``n_timesteps`` steps), from this YAML.

        A finished run keeps a copy of the YAML it ran (``conf.yml``): when the run's entry has
        changed since (a shipped entry retuned), the run is stale and runs again; comments and the
        file's other entries do not count. Runs from before the copy was kept count as finished.
        """
        import yaml

        if not self.model_path(root).is_file():
            return False
        ran = self.log_folder(root) / "conf.yml"
        if not ran.exists():
            return True
        entries = [yaml.safe_load(text) or {} for text in (ran.read_text(), self.conf_path().read_text())]
        return bool(entries[0].get(self.env_id) == entries[1].get(self.env_id))

    def command(self, root: Path, eval_freq: int) -> list[str]:
        return [
            sys.executable, "-m", "rl_zoo3.train", "--algo", self.algo, "--env", self.env_id,
            "--gym-packages", *self.gym_packages, "--conf-file", str(self.conf_path()),
            "-n", str(self.n_timesteps), "--seed", str(self.seed), "--eval-freq", str(eval_freq),
            "--eval-episodes", "1", "--n-eval-envs", "1", "--log-folder", str(self.log_folder(root)),
            "--verbose", "0", *self.extra,
        ]  # fmt: skip


def shipped_settings(conf: str, env_id: str) -> dict[str, Any]:
    """A copy of one env id's settings in ``hyperparams/{conf}`` (to edit into a variant)."""
    import yaml

    return copy.deepcopy(yaml.safe_load((REPO / "hyperparams" / conf).read_text())[env_id])


def write_variant(path: Path, env_id: str, settings: dict[str, Any]) -> str:
    """Write a one-env-id YAML (a generated variant of a shipped one); return its path for ``Run.conf``."""
    import yaml

    text = yaml.safe_dump({env_id: settings}, sort_keys=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:  # unchanged: not rewritten under a run that may be reading it
        path.write_text(text)
    return str(path)


def prepare_demos(root: Path, runs: list[Run]) -> None:
    """Collect every recipe's demonstrations once, before the parallel runs start."""
    import yaml

    from sb3_demos.data.recipes import DemoRecipe

    seen = set()
    for run in runs:
        settings = yaml.safe_load(run.conf_path().read_text())[run.env_id]
        recipes = [settings.get("replay_buffer_kwargs") or {}]
        recipes += [
            kwargs for callback in settings.get("callback") or [] if isinstance(callback, dict) for kwargs in callback.values()
        ]
        for kwargs in recipes:
            if isinstance(kwargs, dict) and isinstance(kwargs.get("demos"), dict) and kwargs["demos"]["path"] not in seen:
                seen.add(kwargs["demos"]["path"])
                # the runs resolve the recipe's relative path from their working directory, root
                spec = {**kwargs["demos"], "path": str(root / kwargs["demos"]["path"])}
                DemoRecipe.from_spec(spec).load_or_collect(progress_bar=False)


def worker_env() -> dict[str, str]:
    """The environment of a benchmark's worker process: one torch / BLAS thread, headless rendering."""
    return {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "SDL_VIDEODRIVER": "dummy"}


def run_all(runs: list[Run], root: Path, eval_freq: int, n_jobs: int = 2, after: Callable[[Run], object] | None = None) -> str:
    """Run what is missing; return a note on how many runs ran now and their wall time.

    ``after`` is called with each run that finished now, in its worker thread (an evaluation that
    then overlaps the other workers' training instead of waiting for all of them).
    """
    root.mkdir(parents=True, exist_ok=True)
    prepare_demos(root, runs)
    todo = [r for r in runs if not r.finished(root)]
    for run in todo:  # a killed run's partial folder: rl_zoo3 would number the rerun _2
        shutil.rmtree(run.log_folder(root), ignore_errors=True)
    print(f"{len(runs) - len(todo)} of {len(runs)} runs already done; running {len(todo)} on {n_jobs} workers")
    env = worker_env()
    start = time.perf_counter()

    def one(run: Run) -> tuple[Run, int, float]:
        conf_text = run.conf_path().read_text()  # the YAML as the run reads it (kept if it finishes)
        t0 = time.perf_counter()
        result = subprocess.run(run.command(root, eval_freq), cwd=root, env=env, capture_output=True, text=True)
        seconds = time.perf_counter() - t0
        if result.returncode != 0:
            print(result.stderr[-2000:], file=sys.stderr)
        else:  # kept beside the run: its wall time and output, for reports that need them later
            (run.log_folder(root) / "wall_seconds.txt").write_text(f"{seconds:.1f}\n")
            (run.log_folder(root) / "conf.yml").write_text(conf_text)
            (run.log_folder(root) / "stdout.txt").write_text(result.stdout)
            if after is not None:
                after(run)
        return run, result.returncode, seconds

    with ThreadPoolExecutor(n_jobs) as pool:
        futures = [pool.submit(one, run) for run in todo]
        for done, future in enumerate(as_completed(futures), 1):
            run, code, seconds = future.result()
            status = "ok" if code == 0 else f"FAILED ({code})"
            print(f"[{done}/{len(todo)}] {run.label} {run.algo} {run.env_id} seed {run.seed}: {status} in {seconds:.0f} s "
                  f"(elapsed {time.perf_counter() - start:.0f} s)", flush=True)  # fmt: skip
    minutes = (time.perf_counter() - start) / 60
    reused = len(runs) - len(todo)
    return f"{len(todo)} runs in {minutes:.1f} min, {n_jobs} at a time" + (
        f", {reused} reused from an earlier invocation" if reused else ""
    )


def wall_seconds(run: Run, root: Path) -> float:
    """A finished run's wall seconds as ``run_all`` measured them (NaN for runs finished before it kept them)."""
    path = run.log_folder(root) / "wall_seconds.txt"
    return float(path.read_text()) if path.exists() else float("nan")


def logged_values(run: Run, root: Path, key: str) -> list[float]:
    """Every value of ``key`` (e.g. ``train/demo_ratio``) in the SB3 log tables a run printed (``--verbose 1``)."""
    group, name = key.split("/")
    values, current = [], ""
    for line in (run.log_folder(root) / "stdout.txt").read_text().splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if len(cells) != 2:
            continue
        if cells[0].endswith("/") and not cells[1]:
            current = cells[0].rstrip("/")
        elif current == group and cells[0] == name:
            values.append(float(cells[1]))
    return values


def evaluations(run: Run, root: Path) -> dict[str, np.ndarray]:
    """Eval curve of a run: timesteps, mean return, success (per eval point)."""
    data = np.load(run.run_dir(root) / "evaluations.npz")
    return {
        "timesteps": data["timesteps"],
        "returns": data["results"].mean(axis=1),
        # in float64: rl_zoo3 stores successes as float32, whose mean 18/20 is 0.89999998 < 0.9
        "success": (
            data["successes"].astype(np.float64).mean(axis=1)
            if "successes" in data.files
            else np.full(len(data["timesteps"]), np.nan)
        ),
    }


def kept_task(curve: dict[str, np.ndarray], cloned_success: float, release: int) -> bool:
    """No collapse: after step ``release`` the eval success never falls below half of ``cloned_success``."""
    return bool((curve["success"][curve["timesteps"] > release] >= 0.5 * cloned_success).all())


def training_episodes(run: Run, root: Path) -> dict[str, np.ndarray]:
    """Training episodes of a run from its Monitor file (``monitor_kwargs`` info keywords).

    ``timesteps`` is the env step at which each episode ended; ``distance``, ``is_success`` and
    ``penalty_steps`` are the env's ``info`` at that step (the run must log them).
    """
    from stable_baselines3.common.monitor import load_results

    frame = load_results(str(run.run_dir(root)))  # every *monitor.csv of the run, sorted by time
    missing = {"distance", "is_success", "penalty_steps"} - set(frame.columns)
    if missing:
        raise ValueError(f"{run.run_dir(root)} has no {sorted(missing)} columns: run with monitor_kwargs info_keywords")

    def column(name: str) -> np.ndarray:
        return frame[name].astype(float).to_numpy()

    return {
        "timesteps": np.cumsum(column("l")).astype(int),
        "returns": column("r"),
        **{name: column(name) for name in ("distance", "is_success", "penalty_steps")},
    }


def checkpoint_success(
    run: Run, root: Path, envs: list[Any], save_freq: int, curve: tuple[int, int], final: tuple[int, int]
) -> dict[str, Any]:
    """Held-out success of a finished TD3 run's checkpoints (``--save-freq save_freq``) and of its final model.

    :param run: the finished run
    :param root: the benchmark's results folder
    :param envs: envs of the run's id, stepped together (:func:`bc_quality.batched_success`)
    :param save_freq: the checkpoint interval the run was given
    :param curve: ``(n_episodes, first_reset_seed)`` of each checkpoint's evaluation
    :param final: ``(n_episodes, first_reset_seed)`` of the final model's
    :return: ``timesteps``, ``success`` (one per checkpoint), ``final`` and the run's ``wall_seconds``
    """
    from bc_quality import batched_success
    from stable_baselines3 import TD3

    steps = list(range(save_freq, run.n_timesteps + 1, save_freq))
    folder = run.run_dir(root)
    successes = [
        batched_success(TD3.load(folder / f"rl_model_{step}_steps.zip", device="cpu"), envs, *curve) for step in steps
    ]
    model = TD3.load(run.model_path(root), device="cpu")
    return {
        "timesteps": steps,
        "success": successes,
        "final": batched_success(model, envs, *final),
        "wall_seconds": wall_seconds(run, root),
    }


def first_at(curve: dict[str, Any], level: float) -> int | None:
    """The first checkpoint of a :func:`checkpoint_success` curve whose success is at least ``level`` (``None``: never)."""
    return next((t for t, s in zip(curve["timesteps"], curve["success"], strict=True) if s >= level), None)
