"""rl_zoo3 runs of hyperparams/td3_her_demos.yml: FetchReach-v4 from an empty directory, enjoy afterwards."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
from test_zoo_integration import run

from sb3_demos.data.demos import DemoDataset
from sb3_demos.buffers.her_buffer import DemoHerReplayBuffer

pytest.importorskip("gymnasium_robotics")
pytestmark = pytest.mark.integration
ENV_ID = "FetchReach-v4"


def test_fetch_reach_her_demos_collects_trains_saves_and_enjoys(repo: Path, tmp_path: Path) -> None:
    run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "gymnasium_robotics",
         "--conf-file", str(repo / "hyperparams" / "td3_her_demos.yml"), "-n", "150", "--seed", "1",
         "--hyperparams", "learning_starts:100", "--eval-freq", "-1", "--save-replay-buffer", "--log-folder", "logs"],
        tmp_path,
    )  # fmt: skip
    demos = DemoDataset.load(tmp_path / "demos" / f"{ENV_ID}_fetch_100.npz")  # collected on the first run
    assert demos.n_episodes == 100 and demos.metadata["expert"] == "fetch"
    assert demos.metadata["summary"]["success_rate"] >= 0.9  # noise 0.1 on the scripted expert
    with (tmp_path / "logs" / "td3" / f"{ENV_ID}_1" / "replay_buffer.pkl").open("rb") as file:
        buffer = pickle.load(file)
    assert isinstance(buffer, DemoHerReplayBuffer) and buffer.n_demos == 5000 and buffer.pos == 150
    assert buffer.demo_ratio == 0.25 and buffer.relabel_demos
    for key in ("observation", "achieved_goal", "desired_goal"):
        np.testing.assert_array_equal(buffer.demo_observations[key], demos.observations[key])  # type: ignore[index]
    (tmp_path / "demos" / f"{ENV_ID}_fetch_100.npz").unlink()  # enjoy must not need the demo file
    run(
        ["-m", "rl_zoo3.enjoy", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "gymnasium_robotics",
         "-f", "logs", "-n", "60", "--no-render"],
        tmp_path,
    )  # fmt: skip
    # continued with -i: rl_zoo3 loads the pickled buffer beside the model, demo part intact, online part kept
    first_run = tmp_path / "logs" / "td3" / f"{ENV_ID}_1"
    run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "gymnasium_robotics",
         "--conf-file", str(repo / "hyperparams" / "td3_her_demos.yml"), "-i", str(first_run / f"{ENV_ID}.zip"),
         "-n", "100", "--seed", "2", "--eval-freq", "-1", "--save-replay-buffer", "--log-folder", "logs"],
        tmp_path,
    )  # fmt: skip
    with (tmp_path / "logs" / "td3" / f"{ENV_ID}_2" / "replay_buffer.pkl").open("rb") as file:
        continued = pickle.load(file)
    assert isinstance(continued, DemoHerReplayBuffer) and continued.n_demos == 5000 and continued.pos == 250
    for key in ("observation", "achieved_goal", "desired_goal"):
        np.testing.assert_array_equal(continued.demo_observations[key], buffer.demo_observations[key])


@pytest.mark.parametrize("algo", ["sac", "tqc"])
def test_sac_and_tqc_her_demo_yamls(algo: str, repo: Path, tmp_path: Path) -> None:
    """The SAC and TQC entries train with the same buffer and demonstrations as TD3's."""
    run(
        ["-m", "rl_zoo3.train", "--algo", algo, "--env", ENV_ID, "--gym-packages", "gymnasium_robotics",
         "--conf-file", str(repo / "hyperparams" / f"{algo}_her_demos.yml"), "-n", "200", "--seed", "1",
         "--hyperparams", "learning_starts:100", "--eval-freq", "-1", "--save-replay-buffer", "--log-folder", "logs"],
        tmp_path,
    )  # fmt: skip
    with (tmp_path / "logs" / algo / f"{ENV_ID}_1" / "replay_buffer.pkl").open("rb") as file:
        buffer = pickle.load(file)
    assert isinstance(buffer, DemoHerReplayBuffer) and buffer.n_demos == 5000 and buffer.demo_ratio == 0.25


@pytest.mark.parametrize("algo", ["td3", "sac", "tqc"])
def test_vanilla_and_demo_her_yamls_differ_only_in_the_demo_parts(algo: str, repo: Path) -> None:
    import yaml

    demo_only = {"replay_buffer_class", "replay_buffer_kwargs", "callback"}
    vanilla = yaml.safe_load((repo / "hyperparams" / f"{algo}_her.yml").read_text())
    with_demos = yaml.safe_load((repo / "hyperparams" / f"{algo}_her_demos.yml").read_text())
    assert (
        set(vanilla) == set(with_demos) == {"ReacherPenaltyGoal-v0", "FetchReach-v4", "FetchPush-v4", "FetchPickAndPlace-v4"}
    )
    for env_id, settings in vanilla.items():
        assert {k: v for k, v in settings.items() if k not in demo_only} == {
            k: v for k, v in with_demos[env_id].items() if k not in demo_only
        }, env_id
        assert settings["replay_buffer_class"] == "HerReplayBuffer"
        assert with_demos[env_id]["replay_buffer_kwargs"]["demos"]["env_id"] == env_id
