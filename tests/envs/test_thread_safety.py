"""Stepping the envs while another thread collects garbage must not abort the interpreter.

pymunk's cffi calls release the GIL, so a garbage collection on another thread (a progress-bar
thread, pytest-xdist's I/O thread, a data loader) can run pymunk finalisers in the middle of a
physics step. When resets left discarded spaces and joints behind, this aborted the process
("Aborting due to Chipmunk error ... !space->locked") or crashed it within a second or two.
The stress runs in a subprocess, since the failure kills the process.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

STRESS = textwrap.dedent(
    """
    import gc, sys, threading, time
    import gymnasium as gym
    import numpy as np
    import sb3_demos_envs  # noqa: F401

    stop = threading.Event()

    def collect_garbage():
        while not stop.is_set():
            gc.collect()
            time.sleep(0.0001)

    threading.Thread(target=collect_garbage, daemon=True).start()
    env = gym.make(sys.argv[1])
    rng = np.random.default_rng(0)
    for episode in range(int(sys.argv[2])):
        env.reset(seed=episode)
        for _ in range(3):  # short episodes: many resets, the moments garbage was made
            env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
    stop.set()
    print("clean", episode + 1)
    """
)


@pytest.mark.parametrize("env_id", ["ReacherPenaltyRandomSparse-v0", "ReacherPenaltyGoal-v0"])
def test_stepping_survives_garbage_collection_on_another_thread(env_id: str) -> None:
    # the arm of the previous code (a new space per reset) died here on 10 of 10 tries, within ~3 s (a few
    # hundred episodes); 1000 episodes take ~10 s on a loaded two-core machine
    n_episodes = 1000
    result = subprocess.run(
        [sys.executable, "-c", STRESS, env_id, str(n_episodes)], capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.split() == ["clean", str(n_episodes)]
