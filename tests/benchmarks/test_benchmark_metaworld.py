"""The Meta-World benchmark's grid: runs, kept curves, evaluation envs, tables and figure."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import sb3_demos_envs  # noqa: F401


def test_metaworld_curves_are_kept_with_their_entry_and_stale_ones_do_not_count(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import metaworld_grid
    from metaworld_grid import kept, load, record, runs, shipped_entry, to_run

    monkeypatch.setattr(metaworld_grid, "RECORDED", tmp_path / "recorded")
    monkeypatch.setattr(metaworld_grid, "RESULTS", tmp_path / "results")
    monkeypatch.setattr(metaworld_grid, "make_envs", lambda task, n, method="td3": [])
    curve = {"timesteps": [2500], "success": [0.5], "final": 0.4}
    monkeypatch.setattr(metaworld_grid, "checkpoint_success", lambda *args: dict(curve))
    run, ibrl_run = runs("ibrl", ["td3", "ibrl"], 1, ["assembly-v3"])
    record(run)  # not finished: nothing kept
    assert kept("td3", "assembly-v3", 1) is None and load("td3", "assembly-v3", 5) == []
    assert to_run([run, ibrl_run]) == [run, ibrl_run]
    run.run_dir(tmp_path / "results").mkdir(parents=True)
    (run.run_dir(tmp_path / "results") / f"{run.env_id}.zip").write_bytes(b"")  # finished (no conf.yml: counts)
    record(run)
    entry = shipped_entry("td3", "assembly-v3")
    assert entry["policy_delay"] == 1 and kept("td3", "assembly-v3", 1) == {**curve, "entry": entry}
    assert load("td3", "assembly-v3", 5) == [{**curve, "entry": entry}]
    shutil.rmtree(tmp_path / "results")  # a fresh clone: the kept curve alone says the run is done
    assert to_run([run, ibrl_run]) == [ibrl_run]
    ibrl_path = tmp_path / "recorded" / "ibrl" / "assembly-v3" / "seed1.json"
    ibrl_path.parent.mkdir(parents=True)
    ibrl_path.write_text(json.dumps({**curve, "entry": shipped_entry("ibrl", "assembly-v3")}))
    assert to_run([run, ibrl_run]) == [ibrl_run]  # an IBRL curve without its proposals' is not complete
    ibrl_path.write_text(json.dumps({**curve, "rl_only": [0.0], "entry": shipped_entry("ibrl", "assembly-v3")}))
    assert to_run([run, ibrl_run]) == []
    path = tmp_path / "recorded" / "td3" / "assembly-v3" / "seed1.json"
    path.write_text(json.dumps({**curve, "entry": {**entry, "learning_rate": 3e-4}}))  # kept from other settings
    assert kept("td3", "assembly-v3", 1) is None and load("td3", "assembly-v3", 5) == []
    assert to_run([run, ibrl_run]) == [run]
    path.write_text(json.dumps(curve))  # kept before entries were: stale too
    assert kept("td3", "assembly-v3", 1) is None


def test_metaworld_pilots_of_the_shipped_entry_are_adopted_as_grid_runs_and_no_others(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import metaworld_grid
    from metaworld_grid import adopt, curve_path, kept, pilot_path, runs, shipped_entry, to_run

    monkeypatch.setattr(metaworld_grid, "RECORDED", tmp_path / "recorded")
    entry = shipped_entry("gated", "assembly-v3")
    curve = {"timesteps": [2500], "success": [0.5], "final": 0.4, "rl_only": [0.3]}
    assert adopt("variant", "gated") == []
    pilot_path("variant", "assembly-v3", 1).parent.mkdir(parents=True)
    pilot_path("variant", "assembly-v3", 1).write_text(json.dumps({**curve, "entry": entry}))
    pilot_path("variant", "assembly-v3", 2).write_text(json.dumps({**curve, "entry": {**entry, "tau": 0.5}}))
    pilot_path("variant", "box-close-v3", 1).write_text(json.dumps({"final": 0.1, "entry": entry}))  # no proposals
    pilot_path("variant", "assembly-v3", 6).write_text(json.dumps({**curve, "entry": entry}))  # not a grid seed
    pilot_path("other", "assembly-v3", 3).write_text(json.dumps({**curve, "entry": entry}))  # another pilot's
    lines = adopt("variant", "gated")
    assert lines == [
        f"variant-assembly-v3-seed1.json: adopted as {curve_path('gated', 'assembly-v3', 1)}",
        "variant-assembly-v3-seed2.json: ran another entry than td3_metaworld_gated_residual.yml's now, not adopted",
        "variant-box-close-v3-seed1.json: no proposal curves, not adopted",
    ]
    assert kept("gated", "assembly-v3", 1) == {**curve, "entry": entry}
    assert [kept("gated", "assembly-v3", seed) for seed in (2, 3, 6)] == [None, None, None]
    assert not curve_path("gated", "box-close-v3", 1).exists()
    assert [run.seed for run in to_run(runs("ibrl", ["gated"], 3, ["assembly-v3"]))] == [2, 3]
    # a second adoption keeps the grid's curve as it is, whatever the pilot's now says
    pilot_path("variant", "assembly-v3", 1).write_text(json.dumps({**curve, "final": 0.9, "entry": entry}))
    assert adopt("variant", "gated")[0].endswith("already keeps a curve of this entry, left as it is")
    assert kept("gated", "assembly-v3", 1) == {**curve, "entry": entry}
    # the IBRL YAML's entry is another entry: none of these pilots is IBRL's
    ibrl_lines = adopt("variant", "ibrl")
    assert len(ibrl_lines) == 3 and all(line.endswith("not adopted") for line in ibrl_lines)
    assert not (tmp_path / "recorded" / "ibrl").exists()


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["--task", "coffee-push"], "argument --task: invalid choice: 'coffee-push'"),
        (["--set", "learning_rat=1e-3"], "--set 'learning_rat=1e-3': KEY=VALUE with a key of the entry"),
        (["--set", "learning_rate"], "--set 'learning_rate': KEY=VALUE"),
        (["--adopt", "--set", "tau=0.5"], "--adopt takes the pilot's kept curves as they are: no --set"),
    ],
)
def test_metaworld_pilot_refuses_a_task_off_the_grid_and_unknown_keys(
    arguments: list[str], message: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import metaworld_pilot

    monkeypatch.setattr(metaworld_pilot, "write_variant", lambda *args: pytest.fail("wrote a variant YAML"))
    monkeypatch.setattr(metaworld_pilot, "adopt", lambda *args: pytest.fail("adopted"))
    monkeypatch.setattr("sys.argv", ["metaworld_pilot.py", "cli-check", *arguments])
    with pytest.raises(SystemExit) as exited:
        metaworld_pilot.main()
    assert exited.value.code == 2 and message in capsys.readouterr().err


@pytest.mark.parametrize(
    "script, work, arguments",
    [("metaworld_demos", "write_report", ["--report"]), ("ibrl_selection", "selection", [])],
)
def test_metaworld_scripts_refuse_a_task_off_the_grid(
    script: str, work: str, arguments: list[str], monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import importlib

    module = importlib.import_module(script)
    monkeypatch.setattr(module, work, lambda *args: pytest.fail(f"{script} went on to {work}"))
    monkeypatch.setattr("sys.argv", [f"{script}.py", *arguments, "--tasks", "coffee-push"])
    with pytest.raises(SystemExit) as exited:
        module.main()
    assert exited.value.code == 2 and "argument --tasks: invalid choice: 'coffee-push'" in capsys.readouterr().err


def test_metaworld_gated_curves_need_their_proposals_and_get_their_own_table(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import metaworld_grid
    from metaworld_grid import runs, shipped_entry, to_run
    from metaworld_report import proposals_report

    monkeypatch.setattr(metaworld_grid, "RECORDED", tmp_path / "recorded")
    (gated,) = runs("ibrl", ["gated"], 1, ["box-close-v3"])
    path = tmp_path / "recorded" / "gated" / "box-close-v3" / "seed1.json"
    path.parent.mkdir(parents=True)
    curve = {"timesteps": [2500, 5000], "success": [0.9, 0.6], "final": 0.5, "entry": shipped_entry("gated", "box-close-v3")}
    path.write_text(json.dumps(curve))
    assert to_run([gated]) == [gated] and proposals_report("ibrl") == []  # no proposal curves yet: not complete
    proposals = {"rl_only": [0.2, 0.4], "il_share": [0.75, 0.25], "final_rl_only": 0.3, "il_only": 0.96}
    path.write_text(json.dumps({**curve, **proposals}))
    assert to_run([gated]) == []
    table = proposals_report("ibrl")
    assert "base share there" in table[3] and "IBRL final" not in "\n".join(table)
    # final, ungated final, base alone, ungated best, gated best (0.9 at 2500), base share there (0.75) and last (0.25)
    assert table[-1] == "| box-close-v3 | 1 | 0.50 | 0.30 | 0.96 | 0.40 | 0.90 | 0.75 | 0.25 |"


def test_metaworld_grid_table_has_rows_only_for_methods_that_ran_in_the_part(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import metaworld_grid
    from metaworld_grid import curve_path, shipped_entry
    from metaworld_report import grid_report

    monkeypatch.setattr(metaworld_grid, "RECORDED", tmp_path / "recorded")
    assert grid_report(["more"]) == "`--part more` (8 tasks): not run yet.\n"
    runs = [("td3", "reach-v3", 0.0, 45_000), ("td3", "push-v3", 0.5, 10_000), ("ibrl", "reach-v3", 1.0, 30_000)]
    for method, task, final, reached in runs:
        path = curve_path(method, task, 1)
        path.parent.mkdir(parents=True, exist_ok=True)
        curve = {"timesteps": [reached - 2500, reached], "success": [0.5, 0.95], "final": final, "wall_seconds": 60.0}
        path.write_text(json.dumps({**curve, "entry": shipped_entry(method, task)}))
    lines = grid_report(["more"]).splitlines()
    assert "| >= 0.9 by 50k |" in lines[2]  # the part's own budget
    rows = [line for line in lines if line.startswith("| ") and "| task |" not in line]
    assert len(rows) == 16  # 8 tasks x the two methods that ran; the four others have no rows
    assert rows[0] == "| reach-v3 | TD3 (vanilla) | 1 of 3 | 0.00 [0.00, 0.00] | 0/1 | 1/1 | 45000 (1/1) | 1.0 min |"
    assert rows[1].startswith("| reach-v3 | IBRL as implemented here") and rows[1].endswith(
        "| 0/1 | 1/1 | 30000 (1/1) | 1.0 min |"
    )
    assert rows[2] == "| push-v3 | TD3 (vanilla) | 1 of 3 | 0.50 [0.50, 0.50] | 1/1 | 1/1 | 10000 (1/1) | 1.0 min |"
    assert rows[3].startswith("| push-v3 | IBRL as implemented here") and rows[3].endswith("| 0 of 3 | not run yet | | | | |")
    absent = "Not run on any task of this part: `ddpgfd` (td3_metaworld_ddpgfd.yml), `bc` (td3_metaworld_bc.yml), "
    assert absent + "`residual` (td3_metaworld_residual.yml), `gated` (td3_metaworld_gated_residual.yml)." in lines


def test_metaworld_runs_are_recorded_apart_by_label_and_seed(monkeypatch: pytest.MonkeyPatch) -> None:
    import metaworld_demos
    from metaworld_demos import record_apart
    from metaworld_grid import find_run, runs

    ibrl_run = runs("ibrl", ["ibrl"], 2, ["stick-pull-v3"])[1]
    assert find_run("ibrl-stick-pull-v3", 2) == ibrl_run
    assert [run.seed for run in runs("ibrl", ["gated"], 5, ["box-close-v3"], first_seed=4)] == [4, 5]  # a second lane's
    assert find_run("td3-reach-v3", 3) == runs("more", ["td3"], 3, ["reach-v3"])[2]  # the other part's runs too
    with pytest.raises(ValueError, match="no run ibrl-stick-pull-v3 seed 6 in the grid"):
        find_run("ibrl-stick-pull-v3", 6)
    commands = []

    def spawned(command: list[str], **kwargs: Any) -> subprocess.CompletedProcess[str]:
        commands.append((command, kwargs))
        return subprocess.CompletedProcess(command, 0, "", "")

    monkeypatch.setattr(metaworld_demos.subprocess, "run", spawned)
    record_apart(ibrl_run)  # a process of its own, with one torch thread
    ((command, kwargs),) = commands
    assert command[-3:] == ["--record-run", "ibrl-stick-pull-v3", "2"] and command[1] == metaworld_demos.__file__
    assert kwargs["env"]["OMP_NUM_THREADS"] == "1"


def test_ibrl_proposals_act_alone_and_ibrl_picks_one_of_them() -> None:
    import torch as th
    from ibrl_proposals import Proposal
    from stable_baselines3 import TD3

    from sb3_demos import IBRLTD3Policy

    env = gym.make("ReacherPenaltySparse-v0")
    model = TD3(IBRLTD3Policy, env, seed=0, policy_kwargs={"net_arch": [16, 16]})
    other = TD3(IBRLTD3Policy, env, seed=1, policy_kwargs={"net_arch": [16, 16]})
    policy = model.policy
    policy.set_il_actor(other.policy.actor.state_dict())
    obs = np.stack([env.observation_space.sample() for _ in range(64)])
    rl, il = Proposal(policy, "rl").predict(obs)[0], Proposal(policy, "il").predict(obs)[0]
    with th.no_grad():
        expected_rl = policy.actor(th.as_tensor(obs, dtype=th.float32)).numpy()
        expected_il = other.policy.actor(th.as_tensor(obs, dtype=th.float32)).numpy()
    np.testing.assert_array_equal(rl, policy.unscale_action(np.clip(expected_rl, -1, 1)))
    np.testing.assert_array_equal(il, policy.unscale_action(np.clip(expected_il, -1, 1)))
    assert not np.allclose(rl, il)
    policy.ibrl_counts["act"] = [0, 0]
    chosen = model.predict(obs, deterministic=True)[0]
    from_il = np.all(np.isclose(chosen, il, atol=1e-6), axis=1)
    assert np.all(from_il | np.all(np.isclose(chosen, rl, atol=1e-6), axis=1))  # every row is one of the two
    assert policy.ibrl_counts["act"] == [int(from_il.sum()), 64]  # the tally proposal_curves reads
    with pytest.raises(ValueError, match="'rl' or 'il'"):
        Proposal(policy, "bc")


def test_metaworld_eval_envs_are_the_methods_own_the_residual_through_its_wrapper() -> None:
    pytest.importorskip("metaworld")
    from metaworld_grid import make_envs

    from sb3_demos import ResidualActionWrapper
    from sb3_demos_envs.metaworld_experts import MetaWorldExpert

    (plain,) = make_envs("assembly-v3", 1, "td3")
    (residual,) = make_envs("assembly-v3", 1, "residual")
    assert not isinstance(plain, ResidualActionWrapper) and isinstance(residual, ResidualActionWrapper)
    # the residual agent's zero action executes the scripted policy's (a plain env would execute zeros)
    obs, _ = residual.reset(seed=20_000)
    scripted = MetaWorldExpert("assembly-v3").act(obs)
    _, _, _, _, info = residual.step(np.zeros(4, dtype=np.float32))
    assert np.abs(scripted).max() > 0.1
    np.testing.assert_allclose(info["base_action"], scripted, atol=1e-6)


def test_metaworld_figure_draws_the_kept_curves_and_nothing_without_them(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import metaworld_grid
    from metaworld_grid import curve_path, shipped_entry
    from metaworld_report import figure

    monkeypatch.setattr(metaworld_grid, "RECORDED", tmp_path / "recorded")
    monkeypatch.setattr(metaworld_grid, "FIGURE", tmp_path / "metaworld.png")
    assert figure(["ibrl"]) is False and not (tmp_path / "metaworld.png").exists()
    (tmp_path / "recorded").mkdir()
    (tmp_path / "recorded" / "experts.json").write_text(json.dumps({"assembly-v3": {"success": 1.0, "seconds": 1.0}}))
    for method, seed in [("td3", 1), ("ibrl", 1), ("ibrl", 2)]:
        path = curve_path(method, "assembly-v3", seed)
        path.parent.mkdir(parents=True, exist_ok=True)
        curve = {"timesteps": [2500, 5000], "success": [0.0, 0.5 * seed], "final": 0.1}
        path.write_text(json.dumps({**curve, "entry": shipped_entry(method, "assembly-v3")}))
    assert figure(["ibrl"]) is True
    assert (tmp_path / "metaworld.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_ibrl_selection_of_a_pilot_needs_its_finished_evaluated_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import ibrl_selection
    import metaworld_grid

    monkeypatch.setattr(ibrl_selection, "PILOT_RESULTS", tmp_path / "pilots")
    monkeypatch.setattr(metaworld_grid, "RECORDED", tmp_path / "recorded")
    run_dir = tmp_path / "pilots" / "logs" / "variant-stick-pull-v3" / "seed2" / "td3" / "MetaWorld-stick-pull-v3_1"
    with pytest.raises(ValueError, match="pilot 'variant' of stick-pull-v3 seed 2 has no finished, evaluated run"):
        ibrl_selection.selection("stick-pull-v3", 2, [0.02], "gated", pilot="variant")
    run_dir.mkdir(parents=True)
    (run_dir / "MetaWorld-stick-pull-v3.zip").write_bytes(b"")  # trained, but its curve not kept yet
    with pytest.raises(ValueError, match="has no finished, evaluated run"):
        ibrl_selection.selection("stick-pull-v3", 2, [0.02], "gated", pilot="variant")
