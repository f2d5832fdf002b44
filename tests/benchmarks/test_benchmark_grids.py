"""The benchmark grids' settings and records: the Reacher residuals, beyond DDPGfD, the Fetch ablations and the peers."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import sb3_demos_envs  # noqa: F401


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
