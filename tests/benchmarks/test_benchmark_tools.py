"""The statistics and run readers of benchmarks/ (the method comparison's numbers come from them)."""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.monitor import Monitor

import sb3_demos_envs  # noqa: F401

from compare_report import at_step, binned
from stats import bootstrap_ci, iqm
from zoo_runs import Run, training_episodes


def test_iqm_is_the_mean_of_the_middle_half() -> None:
    assert iqm(np.array([0.0, 1.0, 2.0, 3.0, 100.0])) == 2.0  # 5 values: floor(5/4) = 1 cut per end
    assert iqm(np.array([5.0, 0.0, 1.0, 9.0])) == 3.0  # mean of 1 and 5
    assert iqm(np.array([7.0, 1.0])) == 4.0  # too few to cut
    np.testing.assert_array_equal(iqm(np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 50.0], [9.0, 5.0]])), [3.0, 4.0])
    with pytest.raises(ValueError, match="NaN"):
        iqm(np.array([1.0, np.nan]))


def test_bootstrap_interval() -> None:
    assert bootstrap_ci(np.full(5, 0.7)) == pytest.approx((0.7, 0.7))
    values = np.array([0.0, 0.0, 1.0, 1.0, 1.0])
    low, high = bootstrap_ci(values)
    assert 0.0 <= low <= iqm(values) <= high <= 1.0 and low < high
    assert bootstrap_ci(values, seed=3) == bootstrap_ci(values, seed=3)
    low2, high2 = bootstrap_ci(np.stack([values, 2 * values], axis=1), np.mean)
    assert low2.shape == high2.shape == (2,)
    assert low2[1] == pytest.approx(2 * low2[0]) and high2[1] == pytest.approx(2 * high2[0])


def test_training_episodes_read_a_real_monitor_file(tmp_path: Path) -> None:
    run = Run("td3", "ReacherPenaltySparse-v0", "td3.yml", 0, 100, "x")
    run_dir = run.run_dir(tmp_path)
    run_dir.mkdir(parents=True)
    env = Monitor(
        gym.make("ReacherPenaltySparse-v0"), str(run_dir / "0"), info_keywords=("distance", "is_success", "penalty_steps")
    )
    env.action_space.seed(0)
    finals = []
    env.reset(seed=0)
    for _ in range(3 * 21):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        if terminated or truncated:
            finals.append(info)
            env.reset()
    env.close()
    episodes = training_episodes(run, tmp_path)
    np.testing.assert_array_equal(episodes["timesteps"], [21, 42, 63])
    np.testing.assert_allclose(episodes["distance"], [i["distance"] for i in finals], rtol=1e-5)
    np.testing.assert_array_equal(episodes["is_success"], [float(i["is_success"]) for i in finals])
    np.testing.assert_array_equal(episodes["penalty_steps"], [i["penalty_steps"] for i in finals])


def test_resume_reruns_a_run_killed_after_its_first_evaluation(tmp_path: Path) -> None:
    from zoo_runs import run_all, wall_seconds

    run = Run("td3", "ReacherPenaltySparse-v0", "td3.yml", 0, 60, "resume")
    partial = run.run_dir(tmp_path)
    partial.mkdir(parents=True)
    np.savez(partial / "evaluations.npz", timesteps=np.array([30]), results=np.zeros((1, 1)))  # killed after one eval
    assert not run.finished(tmp_path) and np.isnan(wall_seconds(run, tmp_path))
    note = run_all([run], tmp_path, eval_freq=30, n_jobs=1)
    assert note.startswith("1 runs in") and run.finished(tmp_path)
    assert 0 < wall_seconds(run, tmp_path) < 600  # kept beside the run
    assert np.load(partial / "evaluations.npz")["timesteps"].tolist() == [30, 60]  # the rerun, in the same folder
    assert not (partial.parent / "ReacherPenaltySparse-v0_2").exists()
    assert run_all([run], tmp_path, eval_freq=30, n_jobs=1).startswith("0 runs in")  # finished: skipped

    # a changed YAML makes the finished run stale: it runs again, from the new file
    conf = tmp_path / "variant.yml"
    conf.write_text((Path(__file__).resolve().parents[2] / "hyperparams" / "td3.yml").read_text())
    variant = Run("td3", "ReacherPenaltySparse-v0", str(conf), 0, 60, "variant")
    run_all([variant], tmp_path, eval_freq=30, n_jobs=1)
    assert variant.finished(tmp_path) and (variant.log_folder(tmp_path) / "conf.yml").read_text() == conf.read_text()
    conf.write_text("# a comment changes nothing the run ran with\n" + conf.read_text())
    assert variant.finished(tmp_path)
    conf.write_text(conf.read_text().replace("learning_starts: 100", "learning_starts: 50", 1))
    assert not variant.finished(tmp_path)
    assert run_all([variant], tmp_path, eval_freq=30, n_jobs=1).startswith("1 runs in") and variant.finished(tmp_path)


def test_training_episodes_need_the_info_keywords(tmp_path: Path) -> None:
    run = Run("td3", "ReacherPenaltySparse-v0", "td3.yml", 0, 100, "x")
    run.run_dir(tmp_path).mkdir(parents=True)
    env = Monitor(gym.make("ReacherPenaltySparse-v0"), str(run.run_dir(tmp_path) / "0"))
    env.reset(seed=0)
    for _ in range(21):
        env.step(env.action_space.sample())
    env.close()
    with pytest.raises(ValueError, match="info_keywords"):
        training_episodes(run, tmp_path)


def test_metrics_at_a_step_use_the_last_eval_and_a_window_of_episodes() -> None:
    ends = np.arange(21, 1261, 21)  # 60 episodes
    result = {
        "eval": {
            "timesteps": np.array([500, 1000, 1100]),
            "returns": np.array([1.0, 2.0, 3.0]),
            "success": np.array([0.0, 1.0, 0.0]),
        },
        "train": {
            "timesteps": ends,
            "returns": np.zeros(60),
            "distance": ends.astype(float),
            "is_success": (ends > 900).astype(float),
            "penalty_steps": (ends % 2).astype(float),  # odd end steps entered a zone
        },
    }  # fmt: skip
    metrics = at_step(result, 1050)
    window = ends[(ends > 1050 - 210) & (ends <= 1050)]  # 10 episodes ending in (840, 1050]
    assert len(window) == 10
    assert metrics["eval_success"] == 1.0 and metrics["eval_return"] == 2.0
    assert metrics["distance"] == window.mean()
    assert metrics["zone"] == 0.5
    assert metrics["solved"] == float(((window > 900) & (window % 2 == 0)).mean())
    with pytest.raises(ValueError, match="no eval point"):
        at_step(result, 400)
    curve = binned(result["train"], 1260, "distance")
    assert curve.shape == (12,) and curve[0] == np.mean([21, 42, 63, 84, 105])


def test_evaluations_success_is_exact_for_thresholds(tmp_path: Path) -> None:
    import numpy as np
    from zoo_runs import Run, evaluations

    run = Run("td3", "FetchPush-v4", "td3_her.yml", 1, 100, "label")
    run.run_dir(tmp_path).mkdir(parents=True)
    successes = np.zeros((2, 20), dtype=np.float32)  # as rl_zoo3's EvalCallback saves them
    successes[0, :18] = 1.0
    successes[1, :16] = 1.0
    np.savez(run.run_dir(tmp_path) / "evaluations.npz", timesteps=np.array([50, 100]),
             results=np.zeros((2, 20)), ep_lengths=np.full((2, 20), 50), successes=successes)  # fmt: skip
    curve = evaluations(run, tmp_path)
    assert curve["success"].tolist() == [0.9, 0.8] and curve["success"].tolist()[0] >= 0.9


def test_logged_values_reads_sb3s_stdout_tables(tmp_path: Path) -> None:
    from stable_baselines3.common.logger import HumanOutputFormat, Logger
    from zoo_runs import Run, logged_values

    run = Run("td3", "ReacherPenaltyRandomSparse-v0", "td3.yml", 1, 100, "R2-prioritized")
    run.log_folder(tmp_path).mkdir(parents=True)
    with open(run.log_folder(tmp_path) / "stdout.txt", "w") as out:
        logger = Logger(None, [HumanOutputFormat(out)])
        for share in (0.5, 0.25, 0.125):
            logger.record("train/demo_ratio", share)
            logger.record("rollout/demo_ratio", 9.0)  # same name in another group: not read
            logger.record("time/fps", 100)
            logger.dump(1)
    assert logged_values(run, tmp_path, "train/demo_ratio") == [0.5, 0.25, 0.125]
    assert logged_values(run, tmp_path, "time/fps") == [100.0, 100.0, 100.0]


def test_batched_success_runs_the_same_episodes_as_success() -> None:
    import gymnasium as gym
    from bc_quality import batched_success, success

    from sb3_demos.data.experts import load_expert

    env_id = "ReacherPenaltyRandomSparse-v0"
    slow = load_expert("ik", gym.make(env_id), {"max_cartesian_step": 20})  # fails on far targets: not all 1
    envs = [gym.make(env_id) for _ in range(7)]  # 30 episodes in batches of 7, the last one short
    expected = success(slow, env_id, 30, 500)
    assert 0.0 < expected < 1.0 and batched_success(slow, envs, 30, 500) == expected
    assert batched_success(slow, envs[:1], 30, 500) == expected


def test_a_trial_is_written_into_the_entry_as_it_trained() -> None:
    import yaml
    from tuning_studies import describe, settings_from_trial, verdict

    repo = Path(__file__).resolve().parents[2]
    entry = yaml.safe_load((repo / "hyperparams" / "td3_residual_bc.yml").read_text())["ReacherPenaltyRandomSparse-v0"]
    before = yaml.safe_dump(entry)
    params = {"one_minus_gamma": 0.1, "batch_size_pow": 7, "learning_rate": 3e-4, "train_freq": 4, "tau": 0.02,
              "noise_type": None, "noise_std": 0.3, "net_arch": "small", "preheat_steps": 250,
              "preheat_noise_scale": 2.0, "residual_scale": 0.5}  # fmt: skip
    tuned = settings_from_trial(params, entry)
    assert yaml.safe_dump(entry) == before  # the entry itself is not changed
    assert tuned["gamma"] == pytest.approx(0.9) and tuned["batch_size"] == 128 and tuned["learning_rate"] == 3e-4
    assert tuned["train_freq"] == tuned["gradient_steps"] == 4 and tuned["tau"] == 0.02
    assert tuned["policy_kwargs"] == "dict(net_arch=[64, 64])"
    assert (tuned["noise_type"], tuned["noise_std"]) == ("normal", 0.222)  # no sampled noise: the entry's stays
    assert tuned["callback"] == [{"sb3_demos.PreheatCallback": {"n_steps": 250, "noise_scale": 2.0}}]
    wrapper = tuned["env_wrapper"][0]["sb3_demos.ResidualActionWrapper"]
    assert wrapper == {"base": "models/bc_td3_ReacherPenaltyRandomSparse-v0_50.zip", "residual_scale": 0.5}
    noisy = settings_from_trial({**params, "noise_type": "ornstein-uhlenbeck"}, entry)
    assert (noisy["noise_type"], noisy["noise_std"]) == ("ornstein-uhlenbeck", 0.3)
    changes = describe(tuned, entry)
    assert f"`batch_size`: {entry['batch_size']} -> 128" in changes and "`learning_rate`:" in changes
    assert "`gamma`" not in changes and "`policy`" not in changes  # what the trial left as the entry had it
    mean, low, high, wins = verdict(np.array([0.8, 0.9, 0.85]), np.array([0.9, 0.95, 0.9]))
    assert mean == pytest.approx(1 / 15) and 0 < low <= mean <= high and wins
    assert not verdict(np.array([0.8, 0.9, 0.85]), np.array([0.9, 0.85, 0.85]))[3]


SCRIPTS = sorted(
    path.stem
    for path in (Path(__file__).resolve().parents[2] / "benchmarks").glob("*.py")
    if "def main" in path.read_text() and "argparse" in path.read_text()
)


@pytest.mark.parametrize("script", SCRIPTS)
def test_every_benchmark_script_prints_its_help(
    script: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--help`` formats every option's help (a bare ``%`` in one made argparse raise ``TypeError``)."""
    import importlib

    monkeypatch.setattr(sys, "argv", [f"{script}.py", "--help"])
    with pytest.raises(SystemExit) as exit_info:
        importlib.import_module(script).main()
    assert exit_info.value.code == 0
    assert "usage:" in capsys.readouterr().out


def test_no_import_cycle_among_the_benchmark_scripts() -> None:
    import ast

    folder = Path(__file__).resolve().parents[2] / "benchmarks"
    local = {path.stem for path in folder.glob("*.py")}
    graph: dict[str, set[str]] = {}
    for path in folder.glob("*.py"):
        names: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.add(node.module.split(".")[0])
        graph[path.stem] = (names & local) - {path.stem}
    state: dict[str, int] = {}

    def visit(name: str, trail: list[str]) -> None:
        if state.get(name) == 1:
            raise AssertionError(f"import cycle: {' -> '.join([*trail, name])}")
        if state.get(name) == 2:
            return
        state[name] = 1
        for other in sorted(graph[name]):
            visit(other, [*trail, name])
        state[name] = 2

    for name in sorted(graph):
        visit(name, [])
    assert "regimes" in graph["d3rlpy_peer"] and "beyond_ddpgfd" not in graph["d3rlpy_peer"]
