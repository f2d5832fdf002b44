"""docs/bad_input.md's table through the real ``sb3-demos`` command: one line, exit 2, nothing left behind; Ctrl-C.

The table's commands run as ``python -m sb3_demos.cli`` through :mod:`launcher`; the Ctrl-C ones in
process groups of their own.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from launcher import run_module

from sb3_demos.data.collection import collect_demos
from sb3_demos.hyperparams import get_path

REPO = Path(__file__).resolve().parents[1]
SB3_DEMOS = [sys.executable, "-m", "sb3_demos.cli"]


def table_rows() -> list[tuple[str, str]]:
    rows = []
    for line in (REPO / "docs" / "bad_input.md").read_text().splitlines():
        match = re.fullmatch(r"\| `sb3-demos (.+)` \| (.+) \|", line)
        if match:
            rows.append((match.group(1), match.group(2).replace("\\|", "|")))
    return rows


ROWS = table_rows()


@pytest.fixture(scope="module")
def fixtures(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("bad_input_fixtures")
    collect_demos("ReacherPenaltySparse-v0", n_episodes=2, progress_bar=False, verbose=0).save(folder / "sparse.npz")
    np.savez(folder / "objects.npz", actions=np.array([{"a": 1}], dtype=object))
    np.savez(folder / "plain.npz", values=np.zeros(3))
    shutil.copy(get_path("td3_ddpgfd"), folder / "td3_ddpgfd.yml")
    return folder


def test_the_table_lists_every_kind_of_bad_input() -> None:
    commands = {row[0].split()[0] for row in ROWS}
    assert len(ROWS) >= 20 and {"collect", "bc", "dagger", "tune", "convert", "info"} <= commands


@pytest.mark.parametrize(("arguments", "message"), ROWS, ids=[row[0][:60] for row in ROWS])
def test_bad_input_gives_one_line(arguments: str, message: str, fixtures: Path, tmp_path: Path) -> None:
    work = tmp_path / "work"
    shutil.copytree(fixtures, work)
    before = sorted(path.name for path in work.iterdir())
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    env.pop("SB3_DEMOS_DEBUG", None)
    done = run_module("sb3_demos.cli", shlex.split(arguments), work, env, timeout=120)
    command = arguments.split()[0]
    assert "Traceback" not in done.stderr and done.returncode == 2, done.stderr[-3000:]
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"sb3-demos {command}: error: "), done.stderr
    assert message in lines[0], lines[0]
    assert sorted(path.name for path in work.iterdir()) == before  # no file, folder, database or lock left


def running_in_group(group: int) -> list[str]:
    """Processes of a process group that are still running (zombies waiting for a parent that is gone excluded)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == group and fields[0] != "Z":
            found.append(stat.parent.name)
    return found


def start_in_foreground(command: list[str], cwd: Path) -> subprocess.Popen[str]:
    """Start ``command`` in a process group of its own, with SIGINT's default action, as a terminal starts it.

    A job a non-interactive shell starts in the background (``make test &``, ``nohup ... &``) inherits
    SIGINT ignored, and Python keeps an ignored SIGINT ignored: the command would never see the Ctrl-C
    (a CI run launched that way hung here until the timeout).
    """
    return subprocess.Popen(
        command, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip


def stop_group(process: subprocess.Popen[str]) -> None:
    """Kill what is left of the process group of a failed test: a 1 000 000-episode collection must not outlive it."""
    if process.poll() is None or running_in_group(process.pid):
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        process.communicate()


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads /proc")
@pytest.mark.parametrize("n_envs", [1, 2])
def test_ctrl_c_exits_130_with_one_line_and_leaves_nothing(n_envs: int, tmp_path: Path) -> None:
    output = tmp_path / "big.npz"
    command = [*SB3_DEMOS, "collect", "--env", "ReacherPenaltySparse-v0", "--episodes", "1000000", "--n-envs", str(n_envs),
               "--output", str(output)]  # fmt: skip
    process = start_in_foreground(command, tmp_path)
    try:
        deadline = time.monotonic() + 60
        while len(running_in_group(process.pid)) < (1 if n_envs == 1 else 3) and time.monotonic() < deadline:
            time.sleep(0.2)  # until the workers run
        time.sleep(3)
        os.killpg(process.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole group
        # a bound on the clean-up, not a speed check: under two benchmark runs beside the suite on two cores
        # the interrupted command took more than 60 s to exit (an idle machine: a few seconds)
        _, stderr = process.communicate(timeout=180)
        # 130, or killed by SIGINT (-2), which a shell reports as 130 too: CPython re-raises SIGINT at exit when an
        # interrupt hit an import that ran code through PyRun (torch's), even though the command caught it
        assert process.returncode in (130, -signal.SIGINT) and stderr == "sb3-demos collect: interrupted\n", stderr[-3000:]
        time.sleep(1)
        assert running_in_group(process.pid) == []
        assert list(tmp_path.iterdir()) == []  # no partial file, no temporary file, no lock
    finally:
        stop_group(process)  # after the checks: what a failed test leaves running


def test_ctrl_c_in_tune_exits_130_after_rl_zoo3_stops_the_study(tmp_path: Path) -> None:
    # the shipped entry with a 20-episode recipe: the trial starts training a few seconds in
    entries = yaml.safe_load(get_path("td3_ddpgfd").read_text())
    entry = entries["ReacherPenaltySparse-v0"]
    entry["replay_buffer_kwargs"]["demos"].update(n_episodes=20, path="demos/ReacherPenaltySparse-v0_ik_20.npz")
    (tmp_path / "td3_ddpgfd.yml").write_text(yaml.safe_dump({"ReacherPenaltySparse-v0": entry}))
    command = [*SB3_DEMOS, "tune", "--algo", "td3", "--env", "ReacherPenaltySparse-v0", "--conf-file", "td3_ddpgfd.yml",
               "-n", "1000000", "--n-trials", "1", "--log-folder", "logs"]  # fmt: skip
    process = start_in_foreground(command, tmp_path)
    try:
        deadline = time.monotonic() + 120
        while not list((tmp_path / "demos").glob("*.npz")) and time.monotonic() < deadline:
            time.sleep(0.5)  # the trial has collected its demonstrations: it is training
        time.sleep(3)
        os.killpg(process.pid, signal.SIGINT)
        stdout, stderr = process.communicate(timeout=120)
    finally:
        stop_group(process)
    assert process.returncode in (130, -signal.SIGINT), stderr[-3000:]
    assert "Traceback" not in stderr and stderr.splitlines()[-1] == "sb3-demos tune: interrupted", stderr[-3000:]
    assert "Number of finished trials" in stdout  # rl_zoo3 stopped the study and reported
