"""``python -m <module> <args>`` for the integration tests, without paying for the imports every time.

A run is a fresh child process that executes the module as ``__main__`` (:func:`runpy.run_module`, as
``python -m`` does), in its own working directory, with its own environment, arguments and captured
output, and exits as the interpreter would: with ``SystemExit``'s code, 1 after printing an uncaught
exception. The child is forked from a :mod:`multiprocessing` fork server that imported torch, SB3,
rl_zoo3 and this package once per test worker, so a run starts in a fraction of a second instead of
the ~5 s a new interpreter spends importing them (most of a short rl_zoo3 run on these machines).
Nothing else carries over: every child starts from the server's freshly imported state, with its
``sys.path`` that of a plain ``python -m`` in its working directory and the random generators reseeded
from the OS (a new interpreter's). Runs that must be a process of their own (signals, process groups,
another interpreter, the first import of a module) use :mod:`subprocess` instead.
"""

from __future__ import annotations

import atexit
import functools
import json
import multiprocessing
import os
import random
import runpy
import subprocess
import sys
import tempfile
from pathlib import Path

PRELOAD = ["torch", "stable_baselines3", "sb3_contrib", "rl_zoo3.utils", "rl_zoo3.exp_manager", "sb3_demos", "sb3_demos_envs"]
_CONTEXT = multiprocessing.get_context("forkserver")
_CONTEXT.set_forkserver_preload(PRELOAD)


@functools.cache
def _base_path() -> list[str]:
    """``sys.path`` of a new interpreter, without the script's place and the entries pytest adds."""
    code = "import json, sys; print(json.dumps(sys.path[1:]))"
    return json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)


def _main(module: str, args: list[str], cwd: str, env: dict[str, str], stdout: str, stderr: str, path: list[str]) -> None:
    for fd, name in ((1, stdout), (2, stderr)):
        target = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        os.dup2(target, fd)
        os.close(target)
    sys.stdout = open(1, "w", encoding="utf-8", closefd=False)
    sys.stderr = open(2, "w", encoding="utf-8", errors="backslashreplace", closefd=False, buffering=1)
    sys.stdin = open(os.devnull)
    os.chdir(cwd)
    os.environ.clear()
    os.environ.update(env)
    sys.path[:] = [cwd, *path]  # python -m puts the working directory first
    sys.argv = [module, *args]  # runpy sets [0] to the module's file
    import numpy as np
    import torch as th

    random.seed()
    np.random.seed()
    th.seed()
    if env.get("OMP_NUM_THREADS", "").isdigit():
        th.set_num_threads(int(env["OMP_NUM_THREADS"]))
    try:
        runpy.run_module(module, run_name="__main__", alter_sys=True)
    finally:
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()


def run_env() -> dict[str, str]:
    """The environment of a test's run: this one, headless, with one torch thread (two xdist workers fill the two cores)."""
    return {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy", "OMP_NUM_THREADS": "1"}


class Child:
    """``python -m module *args`` in ``cwd`` with ``env``, started (see the module docstring) and not waited for.

    :meth:`communicate` and :attr:`returncode` behave as :class:`subprocess.Popen`'s with ``stdout`` and
    ``stderr`` piped and ``text=True``: several runs can go at once (two workers of one study, say).
    """

    def __init__(self, module: str, args: list[str], cwd: Path, env: dict[str, str]) -> None:
        self.args = [sys.executable, "-m", module, *args]
        self._folder = tempfile.TemporaryDirectory()
        self._outputs = [os.path.join(self._folder.name, name) for name in ("stdout", "stderr")]
        self._process = _CONTEXT.Process(target=_main, args=(module, args, str(cwd), env, *self._outputs, _base_path()))
        self._process.start()

    @property
    def returncode(self) -> int | None:
        return self._process.exitcode

    def communicate(self, timeout: float | None = None) -> tuple[str, str]:
        """Wait for the run to end and return its output.

        :raises subprocess.TimeoutExpired: after ``timeout`` seconds (the child is killed)
        """
        try:
            self._process.join(timeout)
            if self._process.exitcode is None:
                self._process.kill()
                self._process.join()
                raise subprocess.TimeoutExpired(self.args, timeout or 0.0)
            stdout, stderr = (Path(path).read_text(encoding="utf-8", errors="replace") for path in self._outputs)
            return stdout, stderr
        finally:
            self._folder.cleanup()


def run_module(
    module: str, args: list[str], cwd: Path, env: dict[str, str], timeout: float = 600
) -> subprocess.CompletedProcess[str]:
    """Run ``python -m module *args`` in ``cwd`` with ``env`` (see the module docstring) and wait for it.

    :return: the exit code and captured output, as :func:`subprocess.run` with ``capture_output=True, text=True``
    :raises subprocess.TimeoutExpired: after ``timeout`` seconds (the child is killed)
    """
    child = Child(module, args, cwd, env)
    stdout, stderr = child.communicate(timeout)
    return subprocess.CompletedProcess(child.args, child.returncode, stdout, stderr)
