"""rl_zoo3 runs of the DDPGfD YAMLs.

Every run starts from a copy of the shipped recipe's demo file (``seeded_cwd``), which is what the
buffer would collect on the fly (``test_zoo_bc`` shows a run collecting it), to keep the suite fast.
"""

from __future__ import annotations

import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest
from test_zoo_integration import run

from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.data.demos import DemoDataset

pytestmark = pytest.mark.integration
ENV_ID = "ReacherPenaltySparse-v0"


def train_ddpgfd(repo: Path, cwd: Path, algo: str, n_timesteps: int, *extra: str) -> Path:
    run(
        ["-m", "rl_zoo3.train", "--algo", algo, "--env", ENV_ID, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / f"{algo}_ddpgfd.yml"), "-n", str(n_timesteps), "--seed", "1",
         "--eval-freq", "-1", "--save-replay-buffer", "--log-folder", "logs", *extra],
        cwd,
    )  # fmt: skip
    return cwd / "logs" / algo


def load_buffer(path: Path) -> DemoReplayBuffer:
    with path.open("rb") as file:
        buffer = pickle.load(file)
    assert isinstance(buffer, DemoReplayBuffer)
    return buffer


@pytest.mark.parametrize("algo", ["ddpg", "sac"])
def test_ddpgfd_yaml_trains_and_saves_the_demos(algo: str, repo: Path, seeded_cwd: Path) -> None:
    logs = train_ddpgfd(repo, seeded_cwd, algo, 200)
    demos = DemoDataset.load(seeded_cwd / "demos" / f"{ENV_ID}_ik_1000.npz")
    assert demos.n_episodes == 1000 and demos.metadata["noise_std"] == 0.1
    buffer = load_buffer(logs / f"{ENV_ID}_1" / "replay_buffer.pkl")
    assert buffer.n_demos == 21_000 and buffer.pos == 200 and buffer.demo_ratio == 0.5
    np.testing.assert_array_equal(buffer.demo_part("observations"), demos.observations)


def test_td3_ddpgfd_continue_with_i_and_enjoy(repo: Path, seeded_cwd: Path) -> None:
    logs = train_ddpgfd(repo, seeded_cwd, "td3", 200)
    first = load_buffer(logs / f"{ENV_ID}_1" / "replay_buffer.pkl")
    assert first.n_demos == 21_000 and first.pos == 200
    # continue training: rl_zoo3 loads replay_buffer.pkl beside the model, demo part included
    shutil.rmtree(seeded_cwd / "demos")  # the pickled buffer must not need the file
    train_ddpgfd(repo, seeded_cwd, "td3", 50, "-i", str(logs / f"{ENV_ID}_1" / f"{ENV_ID}.zip"))
    second = load_buffer(logs / f"{ENV_ID}_2" / "replay_buffer.pkl")
    assert second.pos == 250
    for name in ("observations", "actions", "rewards", "dones", "timeouts"):
        np.testing.assert_array_equal(second.demo_part(name), first.demo_part(name))
    np.testing.assert_array_equal(second.observations[:200], first.observations[:200])
    enjoy = run(
        ["-m", "rl_zoo3.enjoy", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "sb3_demos_envs", "-f", "logs",
         "--exp-id", "2", "-n", "42", "--no-render"],
        seeded_cwd,
    )  # fmt: skip
    assert "Mean episode length: 21.00" in enjoy.stdout  # rebuilt with buffer_size=1, no demo file
