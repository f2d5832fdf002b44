"""The statistics and run readers of benchmarks/ (the method comparison's numbers come from them)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.monitor import Monitor

import sb3_demos_envs  # noqa: F401

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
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
    conf.write_text((Path(__file__).resolve().parents[1] / "hyperparams" / "td3.yml").read_text())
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


def _differing(settings: dict, reference: dict) -> set:
    return {key for key in reference if settings.get(key) != reference[key]} | (settings.keys() - reference.keys())


def test_residual_settings_change_only_what_they_name(tmp_path: Path) -> None:
    import yaml
    from residual_learning import (
        B_SETTINGS,
        CHECKPOINTS,
        D_REFERENCE,
        D_SEED,
        D_VARIANTS,
        RANDOM_ID,
        SHIPPED,
        VARIANTS,
        WRAPPER,
        b_settings,
        d_run,
        entry_before_tuning,
        reference_settings,
        variant_run,
        weak_runs,
    )
    from zoo_runs import shipped_settings

    # B: the entry as it was before the tuning study unchanged, the others differ from it in what they name only
    shipped = entry_before_tuning()
    assert b_settings(SHIPPED) == shipped and B_SETTINGS[SHIPPED][1:] == ({}, {})
    tuned = shipped_settings("td3_residual_bc.yml", RANDOM_ID)
    assert _differing(shipped, tuned) == {"learning_rate", "batch_size", "tau", "train_freq", "gradient_steps", "callback",
                                          "env_wrapper"}  # fmt: skip
    assert shipped["env_wrapper"][0][WRAPPER] == {**tuned["env_wrapper"][0][WRAPPER], "residual_scale": 0.3}
    for name, (_, changes, wrapper_changes) in B_SETTINGS.items():
        settings = b_settings(name)
        assert _differing(settings, shipped) <= set(changes) | {"env_wrapper"}
        assert settings["env_wrapper"][0][WRAPPER] == {**shipped["env_wrapper"][0][WRAPPER], **wrapper_changes}
    runs = weak_runs(tmp_path, 2)
    assert len({run.label for _, run, _ in runs}) == len(B_SETTINGS) and len(runs) == 2 * len(B_SETTINGS)
    for name, run, wrapper_kwargs in runs:
        assert yaml.safe_load(run.conf_path().read_text())[RANDOM_ID] == b_settings(name)
        assert wrapper_kwargs == {k: v for k, v in b_settings(name)["env_wrapper"][0][WRAPPER].items() if k != "base"}
        assert run.extra == (CHECKPOINTS if name == SHIPPED else ())
    # C's reference: the report's gamma 0.99 at the earlier residual scale 0.2 with 2 degrees of noise
    reference = reference_settings()
    assert (reference["gamma"], reference["noise_std"], reference["env_wrapper"][0][WRAPPER]["residual_scale"]) == (
        0.99,
        0.333,
        0.2,
    )
    assert _differing(reference, shipped) == {"gamma", "noise_std", "env_wrapper"}
    labels = set()
    for name, (algo, changes, wrapper_changes) in VARIANTS.items():
        run, wrapper_kwargs = variant_run(tmp_path, name)
        labels.add(run.label)
        assert (run.algo, run.env_id, run.seed, run.n_timesteps) == (algo, RANDOM_ID, 0, 20_000)
        settings = yaml.safe_load(run.conf_path().read_text())[RANDOM_ID]
        if algo == "sac":  # the shipped SAC file itself, not a copy
            assert run.conf == "sac_residual_bc.yml" and not changes
            continue
        assert _differing(settings, reference) <= set(changes) | {"env_wrapper"}
        assert all(settings[key] == value for key, value in changes.items())
        wrapper = settings["env_wrapper"][0][WRAPPER]
        assert wrapper == {**reference["env_wrapper"][0][WRAPPER], **wrapper_changes}
        assert wrapper_kwargs == {k: v for k, v in wrapper.items() if k != "base"}
    assert len(labels) == len(VARIANTS)  # one results folder per variant
    # D: variants of B's scale-0.2 gamma-0.9 setting on one seed, with checkpoints
    d_reference = b_settings(D_REFERENCE)
    d_labels = set()
    for name, (changes, wrapper_changes) in D_VARIANTS.items():
        run, wrapper_kwargs = d_run(tmp_path, name)
        d_labels.add(run.label)
        assert (run.seed, run.n_timesteps, run.extra) == (D_SEED, 20_000, CHECKPOINTS)
        settings = yaml.safe_load(run.conf_path().read_text())[RANDOM_ID]
        assert _differing(settings, d_reference) <= set(changes) | {"env_wrapper"}
        assert all(settings[key] == value for key, value in changes.items())
        assert settings["env_wrapper"][0][WRAPPER] == {**d_reference["env_wrapper"][0][WRAPPER], **wrapper_changes}
    assert len(d_labels) == len(D_VARIANTS) and not d_labels & labels


def test_beyond_ddpgfd_cells_change_only_the_recipe_and_the_budget(tmp_path: Path) -> None:
    import yaml
    from beyond_ddpgfd_cells import ENV_ID, METHODS, REGIMES, TUNED, base_path, regime_recipe, variant
    from zoo_runs import shipped_settings

    def strip(settings: object) -> object:  # every recipe replaced by a marker
        if isinstance(settings, dict):
            if "path" in settings and "env_id" in settings:
                return "RECIPE"
            return {key: "BASE" if key == "base" and str(value).endswith(".zip") else strip(value)
                    for key, value in settings.items() if key != "n_timesteps"}  # fmt: skip
        if isinstance(settings, list):
            return [strip(value) for value in settings]
        return settings

    for method, (_, conf) in METHODS.items():
        if method in TUNED:
            continue  # below: they change the TD3 settings too
        shipped = shipped_settings(conf, ENV_ID)
        for regime in REGIMES:
            cell = yaml.safe_load(Path(variant(tmp_path, method, regime, 1234)).read_text())[ENV_ID]
            assert cell["n_timesteps"] == 1234 and strip(cell) == strip(shipped), (method, regime)
            recipes: list[dict] = []

            def collect(node: object, found: list[dict] = recipes) -> None:
                if isinstance(node, dict):
                    if "path" in node and "env_id" in node:
                        found.append(node)
                    else:
                        for value in node.values():
                            collect(value)
                elif isinstance(node, list):
                    for value in node:
                        collect(value)

            collect(cell)
            if method == "residual":  # no demonstrations in the run itself: its base is cloned from them
                wrapper = cell["env_wrapper"][0]["sb3_demos.ResidualActionWrapper"]
                assert not recipes and wrapper["base"] == base_path(regime)
                continue
            assert recipes and all(recipe == regime_recipe(regime) for recipe in recipes), (method, regime)
    assert regime_recipe("R3")["expert_kwargs"] == {"max_cartesian_step": 20} and regime_recipe("R2")["n_episodes"] == 50


def test_beyond_ddpgfd_tuned_variants_change_only_the_td3_settings(tmp_path: Path) -> None:
    """The variants with DDPGfD's tuned TD3 settings: the plain variant's cell but for those settings (and the ratio)."""
    import yaml
    from beyond_ddpgfd_cells import ENV_ID, TUNED, TUNED_KEYS, variant
    from zoo_runs import shipped_settings

    tuned = shipped_settings("td3_ddpgfd.yml", ENV_ID)
    for method, base in TUNED.items():
        cell = yaml.safe_load(Path(variant(tmp_path, method, "R2", 1234)).read_text())[ENV_ID]
        plain = yaml.safe_load(Path(variant(tmp_path, base, "R2", 1234)).read_text())[ENV_ID]
        assert all(cell[key] == tuned[key] for key in TUNED_KEYS) and any(plain[key] != tuned[key] for key in TUNED_KEYS)
        ratio = {"qfilter_tuned": tuned["replay_buffer_kwargs"]["demo_ratio"], "ibrl_tuned": tuned["replay_buffer_kwargs"][
            "demo_ratio"], "prioritized_tuned": None, "rlpd_tuned": 0.5}[method]  # fmt: skip
        assert cell["replay_buffer_kwargs"]["demo_ratio"] == ratio, method
        rest = {key for key in cell if key not in (*TUNED_KEYS, "replay_buffer_kwargs")}
        assert {key: cell[key] for key in rest} == {key: plain[key] for key in rest}, method


def test_beyond_ddpgfd_table_has_every_cell_and_ten_seeds_where_asked(tmp_path: Path) -> None:
    from beyond_ddpgfd_cells import METHODS, REGIMES, all_cells
    from seed_cells import cell_row

    cells = all_cells(tmp_path, 1234, 100, 5, ["ddpgfd", "residual"])
    assert set(cells) == {("-", "vanilla")} | {(regime, method) for regime in REGIMES for method in METHODS}
    for (regime, method), runs in cells.items():
        ten = method in ("ddpgfd", "residual") and regime in ("R2", "R3")
        assert [run.seed for run in runs] == list(range(1, 11 if ten else 6)), (regime, method)
        assert len({run.log_folder(tmp_path) for run in runs}) == len(runs)
        assert all(run.n_timesteps == 1234 and run.extra[:2] == ("--save-freq", "100") for run in runs)
    # a cell with fewer finished seeds than planned says so; IQM and the first checkpoint >= 0.9 from what ran
    results = [{"held_out": value, "curve": [0.5, 0.95, 0.92], "wall_seconds": 30.0} for value in (0.9, 0.95, 1.0)]
    row = cell_row("DDPGfD", results, [100, 200, 300], 10).split(" | ")
    assert row[1] == "3 of 10 (the rest not run yet)" and row[2].startswith("0.950 [")
    assert row[3:] == ["200 (3/3)", "20 s", "0.920 |"]
    assert cell_row("DDPGfD", results, [100, 200, 300], 3).split(" | ")[1] == "3"


def test_beyond_ddpgfd_targets_pick_the_best_cell_and_pair_the_seeds() -> None:
    from beyond_ddpgfd_report import targets
    from seed_cells import paired_gain

    checkpoints = [1000, 2000, 3000]

    def runs(held_out: list[float], curve: list[float]) -> list[dict]:
        return [{"held_out": value, "curve": curve} for value in held_out]

    complete = {
        "ddpgfd": runs([0.90, 0.92, 0.94], [0.5, 0.9, 0.95]),
        "residual": runs([0.99, 0.995, 1.0], [0.95, 0.85, 0.99]),
    }
    peers = {"d3rlpy IQL": runs([0.7, 0.8, 0.9], [0.0] * 3), "d3rlpy TD3+BC": runs([0.1] * 3, [0.0] * 3)}
    line = targets("R2", complete, peers, checkpoints)
    assert "**residual on the cloned base**" in line and ">= 0.99 held out on 3 of 3 seeds" in line
    assert "first >= 0.9 within 2000 steps on 3 of 3" in line
    assert "never below 0.9 after first reaching it on 0 of the 3 seeds that reach it" in line
    assert "gain over DDPGfD +0.075 [" in line and "(above 0, 3 paired seeds)" in line
    assert "over d3rlpy's best here (IQL) +0.195" in line
    assert ">= 0.9 held out on 3 of 3" in targets("R3", complete, {}, checkpoints)
    assert "d3rlpy's cells not complete" in targets("R1", complete, {}, checkpoints)
    assert "DDPGfD's cell not complete" in targets("R1", {"residual": complete["residual"]}, peers, checkpoints)
    assert "gain over DDPGfD: none, DDPGfD is the best" in targets("R1", {"ddpgfd": complete["ddpgfd"]}, peers, checkpoints)
    # paired over the seeds both have, in seed order; an interval across 0 says so
    assert paired_gain(runs([0.5, 0.9], []), runs([0.6, 0.8, 0.0], [])).endswith("(includes 0, 2 paired seeds)")


def test_beyond_ddpgfd_results_are_recorded_with_their_entry_and_stale_ones_do_not_count(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import beyond_ddpgfd
    import yaml
    from beyond_ddpgfd import kept_result
    from beyond_ddpgfd_cells import ENV_ID, all_cells

    run = all_cells(tmp_path, 1234, 100, 1, [])[("R2", "ibrl_tuned")][0]
    recorded = tmp_path / "recorded"
    evaluated: list[str] = []
    monkeypatch.setattr(beyond_ddpgfd, "evaluate", lambda r, *args: evaluated.append(r.label) or {"held_out": 0.5})
    assert kept_result(run, tmp_path, [100], 5, 5, recorded) is None  # neither recorded nor finished here
    run.run_dir(tmp_path).mkdir(parents=True)
    (run.run_dir(tmp_path) / f"{ENV_ID}.zip").write_bytes(b"")  # rl_zoo3's final model: the run finished
    entry = yaml.safe_load(run.conf_path().read_text())[ENV_ID]
    assert kept_result(run, tmp_path, [100], 5, 5, recorded) == {"held_out": 0.5} and evaluated == [run.label]
    path = recorded / run.label / f"seed{run.seed}.json"
    assert json.loads(path.read_text()) == {"held_out": 0.5, "entry": entry}  # kept with the entry it ran
    (run.run_dir(tmp_path) / f"{ENV_ID}.zip").unlink()  # a fresh checkout: only the record is left
    assert kept_result(run, tmp_path, [100], 5, 5, recorded) == {"held_out": 0.5, "entry": entry}
    assert evaluated == [run.label]
    changed = {ENV_ID: {**entry, "tau": 0.5}}  # the entry retuned since: the record is stale
    Path(run.conf).write_text(yaml.safe_dump(changed))
    assert kept_result(run, tmp_path, [100], 5, 5, recorded) is None
    assert kept_result(run, tmp_path, [100], 5, 5, None) is None and evaluated == [run.label]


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


def test_beyond_ddpgfd_report_keeps_the_shipped_section_until_every_cell_has_results(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import beyond_ddpgfd_report
    import d3rlpy_peer
    from beyond_ddpgfd_cells import TUNED, all_cells
    from beyond_ddpgfd_report import SHIPPED_SECTION, TUNED_SECTION, write_report

    monkeypatch.setattr(beyond_ddpgfd_report, "demonstrator_success", lambda regime, n: 1.0)
    monkeypatch.setattr(d3rlpy_peer, "load_results", lambda regime, algo, seeds: [])
    cells = all_cells(tmp_path, 300, 100, 2, [])
    one = {"held_out": 0.95, "curve": [0.5, 0.95, 0.9], "wall_seconds": 30.0}
    results = {key: [one, one] if key[1] in TUNED else [] for key in cells}
    md = tmp_path / "benchmarks.md"
    old = f"<!-- {SHIPPED_SECTION}:start -->\nmeasured before\n<!-- {SHIPPED_SECTION}:end -->\n"
    md.write_text(old)
    write_report(cells, results, [100, 200, 300], (2, 10), ("python x.py", "details."), md)
    text = md.read_text()
    assert text.startswith(old) and f"<!-- {TUNED_SECTION}:start -->" in text  # the shipped rows kept, tuned added
    assert "python x.py --methods " + " ".join(TUNED) in text and "vanilla" not in text
    assert text.count("| IBRL (DDPGfD's tuned TD3 settings) | 2 | 0.950 [") == 3  # one per regime
    # the peer with the same care beside the tuned variants (d3rlpy's defaults are the shipped section's)
    assert "| d3rlpy IQL, known-good settings | not run yet" in text and "| d3rlpy IQL | " not in text
    assert "gain over DDPGfD" not in text
    results = {key: [one, one] for key in cells}
    write_report(cells, results, [100, 200, 300], (2, 10), ("python x.py", "details."), md)
    text = md.read_text()
    assert "measured before" not in text and "| vanilla | 2 | 0.950 [" in text and "| DDPGfD | 2 |" in text
    assert text.count("| d3rlpy IQL | not run yet") == 3 and text.count("| d3rlpy IQL, known-good settings |") == 6
    assert text.count(f"<!-- {TUNED_SECTION}:start -->") == 1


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


def test_fetch_push_ablations_change_only_what_they_name(tmp_path: Path) -> None:
    import yaml
    from fetch_learning import ablation, settings_of
    from zoo_runs import shipped_settings

    env_id = "FetchPush-v4"
    shipped = shipped_settings("td3_her_demos.yml", env_id)
    assert shipped["replay_buffer_kwargs"]["demos"]["n_episodes"] == 500
    fewer = ablation("demos100", env_id)
    demos = fewer["replay_buffer_kwargs"]["demos"]
    assert demos == {**shipped["replay_buffer_kwargs"]["demos"], "n_episodes": 100, "path": "demos/FetchPush-v4_fetch_100.npz"}
    assert fewer["callback"][1]["sb3_demos.BCRegularizerCallback"] == {"demos": demos, "alpha": 2.5, "q_filter": True}
    assert fewer["callback"] == [shipped["callback"][0], {"sb3_demos.BCRegularizerCallback": {
        **shipped["callback"][1]["sb3_demos.BCRegularizerCallback"], "demos": demos}}]  # fmt: skip
    assert {k: v for k, v in fewer.items() if k not in ("replay_buffer_kwargs", "callback")} == {
        k: v for k, v in shipped.items() if k not in ("replay_buffer_kwargs", "callback")
    }
    warm = ablation("bcinit_preheat", env_id)
    assert warm["learning_starts"] == 0 and {k: v for k, v in warm.items() if k not in ("learning_starts", "callback")} == {
        k: v for k, v in fewer.items() if k not in ("learning_starts", "callback")
    }
    names = [next(iter(c)) if isinstance(c, dict) else c for c in warm["callback"]]
    assert names == ["sb3_demos.DemoBufferCallback", "sb3_demos.BCCallback", "sb3_demos.PreheatCallback",
                     "sb3_demos.ActorLearningRateCallback", "sb3_demos.BCRegularizerCallback"]  # fmt: skip
    assert warm["callback"][1]["sb3_demos.BCCallback"]["demos"] == demos
    ddpgfd = ablation("ddpgfd", env_id)
    assert ddpgfd["callback"] == ["sb3_demos.DemoBufferCallback"]
    assert {k: v for k, v in ddpgfd.items() if k != "callback"} == {k: v for k, v in shipped.items() if k != "callback"}
    vanilla, residual = shipped_settings("td3_her.yml", env_id), ablation("residual_bc", env_id)
    assert "replay_buffer_class" in vanilla and "replay_buffer_class" not in residual  # no HER under a residual
    wrapper = residual["env_wrapper"][0]["sb3_demos.ResidualActionWrapper"]
    assert wrapper == {"base": "models/bc_td3_FetchPush-v4.zip", "residual_scale": 0.5}
    assert residual["noise_std"] == vanilla["noise_std"] / 0.5 and residual["learning_starts"] == 0
    assert residual["policy"] == "sb3_demos.ResidualMultiInputTD3Policy"
    changed = {"replay_buffer_class", "replay_buffer_kwargs", "policy", "noise_std", "learning_starts", "env_wrapper"}
    changed.add("callback")
    assert {k: v for k, v in residual.items() if k not in changed} == {k: v for k, v in vanilla.items() if k not in changed}
    confs = settings_of(env_id, tmp_path)
    assert list(confs.values())[:2] == ["td3_her.yml", "td3_her_demos.yml"]
    assert list(confs.values())[2:] == [
        str(tmp_path / "yaml" / f"{name}.yml") for name in ("demos100", "bcinit_preheat", "ddpgfd", "residual_bc")
    ]
    assert yaml.safe_load(Path(confs["TD3 + HER + 100 demos + Q-filtered BC"]).read_text()) == {env_id: fewer}
    assert set(settings_of("FetchPickAndPlace-v4", tmp_path).values()) == {"td3_her.yml", "td3_her_demos.yml"}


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

    repo = Path(__file__).resolve().parents[1]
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
    for path in (Path(__file__).resolve().parents[1] / "benchmarks").glob("*.py")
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


def test_d3rlpy_runs_are_skipped_while_another_invocation_has_them(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import fcntl

    import d3rlpy_peer

    monkeypatch.setattr(d3rlpy_peer, "ROOT", tmp_path / "work")
    monkeypatch.setattr(d3rlpy_peer, "RECORDED", tmp_path / "recorded")
    output = d3rlpy_peer.work_path("R1", "iql", 1)
    output.parent.mkdir(parents=True)
    with open(output.parent / "run.lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)  # the other invocation, running it
        assert d3rlpy_peer.run_one(Path("/nonexistent/python"), "R1", "iql", 1, smoke=False)[1] is None
    output.write_text('{"held_out": 0.5}')  # the other invocation finished it: skipped, and its result recorded
    assert d3rlpy_peer.run_one(Path("/nonexistent/python"), "R1", "iql", 1, smoke=False)[1] is None
    recorded = d3rlpy_peer.result_path("R1", "iql", 1)
    assert recorded.read_text() == '{"held_out": 0.5}' and recorded.parent.parent == tmp_path / "recorded"
    assert d3rlpy_peer.load_results("R1", "iql", range(1, 3)) == [{"held_out": 0.5}]
    output.unlink()
    recorded.unlink()  # free and not done: it runs (and fails here, on the missing interpreter)
    with pytest.raises(FileNotFoundError):
        d3rlpy_peer.run_one(Path("/nonexistent/python"), "R1", "iql", 1, smoke=False)


def test_d3rlpy_known_good_report(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import json

    import d3rlpy_peer

    monkeypatch.setattr(d3rlpy_peer, "ROOT", tmp_path / "work")
    monkeypatch.setattr(d3rlpy_peer, "RECORDED", tmp_path)
    for seed, (held, curve) in enumerate([(0.96, [0.8, 0.92, 0.95]), (0.98, [0.91, 0.9, 0.97]), (0.90, [0.5, 0.6, 0.7])], 1):
        path = d3rlpy_peer.result_path("R2", "iql_known", seed)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"held_out": held, "curve": curve, "offline": 0.5, "wall_seconds": 100.0 * seed}))
    table = d3rlpy_peer.known_good_report(range(1, 6), ["R2"]).splitlines()
    iql = next(line for line in table if "IQL" in line)
    # the IQM of 3 seeds trims int(0.25 * 3) = 0 from each end: their mean; range, offline mean, the median
    # first step >= 0.9 among the seeds that reach it (2000 and 1000 -> 1500), the mean wall time
    assert iql.startswith("| R2 | d3rlpy IQL, known-good settings | 3 of 5 | 0.947 [") and "| 0.900-0.980 | 0.500 |" in iql
    assert "| 1500 (2/3) | 200 s |" in iql
    assert "| R2 | d3rlpy TD3+BC, known-good settings | 0 of 5 | not run yet | | | | |" in table


def test_no_import_cycle_among_the_benchmark_scripts() -> None:
    import ast

    folder = Path(__file__).resolve().parents[1] / "benchmarks"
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


def test_lunar_lander_report(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import json

    import lunar_lander

    monkeypatch.setattr(lunar_lander, "RECORDED", tmp_path)
    monkeypatch.setattr(lunar_lander, "RESULTS", tmp_path / "absent")
    steps = list(range(2500, 100_001, 2500))
    curves = {
        "dqfd": [[250.0] * 40, [150.0, 180.0, 210.0, 230.0, 190.0] + [230.0] * 35],  # seed 2: 200 at 7500, 190 at 12 500
        "dqn": [[-100.0] * 39 + [220.0]],
    }
    for label, runs in curves.items():
        for seed, returns in enumerate(runs, 1):
            path = tmp_path / label / f"seed{seed}.json"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps({"timesteps": steps, "returns": returns, "wall_seconds": 600.0}))
    (tmp_path / "bc").mkdir()
    (tmp_path / "bc" / "seed1.json").write_text(json.dumps({"returns": [250.0, 150.0], "n_epochs": 30, "wall_seconds": 10.0}))
    text = lunar_lander.report(range(1, 6))
    dqfd = next(line for line in text.splitlines() if line.startswith("| DQfD"))
    # at 10k: seeds 250 and 230 (mean 240, min 230); both >= 200 by 20k; only seed 1 never below 200 after 10k
    # (seed 2: 190 at 12 500); first >= 200: 2500 and 7500 -> median 5000
    assert "| 2 of 5 | 240; 230 | 240; 230 |" in dqfd and "| 2/2 | 1/2 | 5000 (2/2) | 10.0 min |" in dqfd
    dqn = next(line for line in text.splitlines() if line.startswith("| DQN"))
    assert "| 1 of 5 |" in dqn and "| 0/1 | 0/1 | 100000 (1/1) |" in dqn
    assert "BC alone (no env step; 20 evaluation episodes per seed, 1 seeds): mean return 200 " in text
    assert "50% of the episodes >= 200" in text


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
