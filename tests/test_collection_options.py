"""Collection options: parallel processes (``n_envs``), ``only_successful``, ``expert_kwargs``; the ``info`` command."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sb3_demos_envs  # noqa: F401
from sb3_demos.cli import main as cli_main
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset
from sb3_demos.data.info import describe
from sb3_demos.data.recipes import load_demos

ENV_ID = "ReacherPenaltyRandomSparse-v0"
SLOW = {"max_cartesian_step": 20}  # the IK expert too slow for far targets: succeeds on ~44%


def collect(**kwargs: object) -> DemoDataset:
    return collect_demos(ENV_ID, **{"noise_std": 0.1, "progress_bar": False, "verbose": 0, **kwargs})  # type: ignore[arg-type]


def rows(dataset: DemoDataset, episodes: np.ndarray) -> dict[str, np.ndarray]:
    keep = np.isin(dataset.episode_ids, episodes)
    names = ("observations", "actions", "rewards", "next_observations", "terminated", "truncated")
    return {name: getattr(dataset, name)[keep] for name in names}


def test_parallel_collection_is_reproducible_and_shared_out_as_documented() -> None:
    first, second = collect(n_episodes=5, seed=3, n_envs=2), collect(n_episodes=5, seed=3, n_envs=2)
    for name in ("observations", "actions", "rewards", "next_observations", "terminated", "truncated", "episode_ids"):
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name))
    assert first.n_episodes == 5 and first.metadata["n_envs"] == 2
    # process i collects its share with SeedSequence(seed).spawn(n_envs)[i]: 3 episodes, then 2
    seeds = [int(child.generate_state(1)[0]) for child in np.random.SeedSequence(3).spawn(2)]
    part0, part1 = collect(n_episodes=3, seed=seeds[0]), collect(n_episodes=2, seed=seeds[1])
    for name, value in rows(first, np.arange(3)).items():
        np.testing.assert_array_equal(value, rows(part0, np.arange(3))[name])
    for name, value in rows(first, np.arange(3, 5)).items():
        np.testing.assert_array_equal(value, rows(part1, np.arange(2))[name])
    assert "n_envs" not in collect(n_episodes=1, seed=3).metadata  # the default is not recorded


def test_only_successful_keeps_the_successful_episodes_of_the_same_stream() -> None:
    kept = collect(n_episodes=4, seed=1, only_successful=True, expert_kwargs=SLOW)
    summary = kept.metadata["summary"]
    attempted = 4 + summary["discarded_episodes"]
    assert summary["success_rate"] == 1.0 and summary["discarded_episodes"] > 0
    assert kept.metadata["only_successful"] is True and kept.metadata["expert_kwargs"] == SLOW
    # the same env and noise stream without the filter: the kept episodes are its successful ones
    everything = collect(n_episodes=attempted, seed=1, expert_kwargs=SLOW)
    successful = [e for e in range(attempted) if _succeeded(everything, e)]
    assert len(successful) == 4
    for name, value in rows(kept, np.arange(4)).items():
        np.testing.assert_array_equal(value, rows(everything, np.array(successful))[name])


def _succeeded(dataset: DemoDataset, episode: int) -> bool:
    """``is_success`` at an episode's last step: on this sparse env, the only positive reward is the success reward."""
    return bool(dataset.rewards[dataset.episode_ids == episode][-1] > 0)


def test_expert_kwargs_are_recorded_validated_and_part_of_the_recipe(tmp_path: Path) -> None:
    slow = collect(n_episodes=2, seed=0, expert_kwargs=SLOW)
    fast = collect(n_episodes=2, seed=0)
    assert not np.array_equal(slow.actions, fast.actions)
    assert slow.metadata["expert_kwargs"] == SLOW and "expert_kwargs" not in fast.metadata
    with pytest.raises(ValueError, match=r"invalid expert_kwargs \(--expert-kwargs\) .*max_step"):
        collect(n_episodes=1, expert_kwargs={"max_step": 3})
    with pytest.raises(ValueError, match="max_cartesian_step"):
        collect(n_episodes=1, expert_kwargs={"max_cartesian_step": -1})
    spec = {"path": str(tmp_path / "slow.npz"), "env_id": ENV_ID, "n_episodes": 2, "expert_kwargs": SLOW}
    cached = load_demos(spec)
    np.testing.assert_array_equal(cached.actions, slow.actions)
    with pytest.raises(ValueError, match=r"collected with expert_kwargs=.*max_cartesian_step.*asks for expert_kwargs=None"):
        load_demos({**spec, "expert_kwargs": None})
    with pytest.raises(ValueError, match="collected with only_successful=False"):
        load_demos({**spec, "only_successful": True})
    old = {"path": str(tmp_path / "plain.npz"), "env_id": ENV_ID, "n_episodes": 2}
    load_demos(old)
    load_demos({**old, "expert_kwargs": {}, "n_envs": 1})  # the defaults, spelt out, match a file without them


def test_only_successful_errors() -> None:
    with pytest.raises(ValueError, match=r"only 0 of 110 episodes .* ended in success"):
        collect(expert="test_demos:_ConstantExpert", n_episodes=1, noise_std=0.0, only_successful=True)
    with pytest.raises(ValueError, match="reports no `is_success`"):
        collect_demos("Pendulum-v1", "test_demos:_ConstantExpert", n_episodes=1, only_successful=True, progress_bar=False)
    with pytest.raises(ValueError, match="n_envs"):
        collect(n_episodes=1, n_envs=0)


def test_cli_collect_options_and_info(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    output = tmp_path / "slow.npz"
    cli_main(
        ["collect", "--env", ENV_ID, "--episodes", "3", "--noise-std", "0.1", "--seed", "1", "--n-envs", "2",
         "--only-successful", "--expert-kwargs", '{"max_cartesian_step": 20}', "--output", str(output), "--no-progress-bar"]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert "3 episodes" in out and "unsuccessful episodes discarded" in out and "success rate 100.0%" in out
    dataset = DemoDataset.load(output)
    assert dataset.metadata["n_envs"] == 2 and dataset.metadata["expert_kwargs"] == SLOW
    cli_main(["info", str(output)])
    info = capsys.readouterr().out
    assert info == describe(dataset, str(output)) + "\n"
    assert "episodes:           3 (0 terminated, 3 truncated)" in info
    assert f"transitions:        {len(dataset)} (episode length 21-21, mean 21.0)" in info
    assert "success rate:       100.0%" in info and 'expert_kwargs: {"max_cartesian_step": 20}' in info
    with pytest.raises(SystemExit) as exit_info:
        cli_main(["info", str(tmp_path / "missing.npz")])
    assert exit_info.value.code == 2
