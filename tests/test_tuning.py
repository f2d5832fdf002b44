"""sb3-demos tune: the demo-aware search space, errors before any trial, two workers on one SQLite / PostgreSQL study."""

from __future__ import annotations

import copy
import os
import shutil
import socket
import subprocess
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import optuna
import pytest
import yaml
from launcher import Child, run_env, run_module

import sb3_demos_envs  # noqa: F401  (registers the ids)

from sb3_demos.cli.knobs import applicable_knobs, apply_knobs, parse_knob, resolve_search_space
from sb3_demos.cli.tuning import DemoExperimentManager

REPO = Path(__file__).resolve().parents[1]
ENV_ID = "ReacherPenaltySparse-v0"


def entry(conf: str) -> dict:
    return yaml.safe_load((REPO / "hyperparams" / conf).read_text())[ENV_ID]


def test_the_knobs_follow_the_methods_the_entry_uses() -> None:
    assert applicable_knobs(entry("td3.yml")) == []  # no demonstration method: no demo knob
    assert applicable_knobs(entry("td3_ddpgfd.yml")) == ["demo_ratio"]
    assert applicable_knobs(entry("td3_ddpgfd_per.yml")) == []  # demo_ratio null: the share follows priorities
    assert applicable_knobs(entry("td3_ddpgfd_qfilter.yml")) == ["demo_ratio", "bc_alpha", "bc_q_filter"]
    assert applicable_knobs(entry("td3_bc.yml")) == [
        "bc_alpha", "bc_q_filter", "preheat_steps", "preheat_noise_scale", "actor_learning_rate", "actor_warmup_steps",
    ]  # fmt: skip


def test_search_space_overrides_and_errors() -> None:
    bc = entry("td3_bc.yml")
    space = resolve_search_space(
        bc, {"bc_alpha": [1.0, 4.0], "bc_q_filter": True, "preheat_steps": "off", "actor_warmup_steps": 500}
    )
    assert space["bc_alpha"] == ("sample", 1.0, 4.0) and space["bc_q_filter"] == ("fix", True)
    assert "preheat_steps" not in space and space["actor_warmup_steps"] == ("fix", 500)
    assert space["actor_learning_rate"] == ("sample", 1e-5, 1e-3)  # the documented default range
    with pytest.raises(ValueError, match="unknown knob 'demo_rate'"):
        resolve_search_space(bc, {"demo_rate": 0.5})
    with pytest.raises(ValueError, match="knob 'demo_ratio' does not apply to this entry"):
        resolve_search_space(bc, {"demo_ratio": 0.5})
    with pytest.raises(ValueError, match=r"range \[0.5, 1.5\] is outside its domain \[0.0, 1.0\]"):
        resolve_search_space(entry("td3_ddpgfd.yml"), {"demo_ratio": [0.5, 1.5]})
    with pytest.raises(ValueError, match="is true or false"):
        resolve_search_space(bc, {"bc_q_filter": 0.5})
    assert parse_knob("demo_ratio=0.2:0.6") == ("demo_ratio", [0.2, 0.6])
    assert parse_knob("bc_q_filter=true") == ("bc_q_filter", True) and parse_knob("preheat_steps=off") == (
        "preheat_steps",
        "off",
    )
    for bad in ("demo_ratio", "demo_ratio=", "demo_ratio=a:b", "demo_ratio=1:2:3"):
        with pytest.raises(ValueError, match="knob"):
            parse_knob(bad)


def test_apply_knobs_edits_the_trial_copies() -> None:
    qfilter = entry("td3_ddpgfd_qfilter.yml")
    space = resolve_search_space(qfilter, {"bc_alpha": [1.0, 4.0]})
    hyperparams = {"replay_buffer_kwargs": dict(qfilter["replay_buffer_kwargs"])}
    callbacks = list(qfilter["callback"])
    trial = optuna.trial.FixedTrial({"demo_ratio": 0.3, "bc_alpha": 2.0, "bc_q_filter": False})
    values = apply_knobs(trial, space, hyperparams, callbacks)
    assert values == {"demo_ratio": 0.3, "bc_alpha": 2.0, "bc_q_filter": False}
    assert hyperparams["replay_buffer_kwargs"]["demo_ratio"] == 0.3
    assert qfilter["replay_buffer_kwargs"]["demo_ratio"] == 0.5  # the entry itself is untouched
    bc_term = callbacks[1]["sb3_demos.BCRegularizerCallback"]
    assert bc_term["alpha"] == 2.0 and bc_term["q_filter"] is False and bc_term["demos"] == qfilter["callback"][1][
        "sb3_demos.BCRegularizerCallback"]["demos"]  # fmt: skip
    assert callbacks[0] == "sb3_demos.DemoBufferCallback"


def test_residual_scale_rebuilds_the_wrapper() -> None:
    import gymnasium as gym
    from rl_zoo3.utils import get_wrapper_class

    residual = entry("td3_residual.yml")
    assert applicable_knobs(residual) == ["preheat_steps", "preheat_noise_scale", "residual_scale"]
    space = resolve_search_space(residual, {"preheat_steps": "off", "preheat_noise_scale": "off"})
    wrappers = list(residual["env_wrapper"])
    values = apply_knobs(optuna.trial.FixedTrial({"residual_scale": 0.35}), space, {}, [], wrappers)
    assert values == {"residual_scale": 0.35} and residual["env_wrapper"][0]["sb3_demos.ResidualActionWrapper"][
        "residual_scale"] == 0.2  # fmt: skip
    wrapped = get_wrapper_class({"env_wrapper": wrappers})(gym.make(ENV_ID))
    assert wrapped.residual_scale == 0.35 and wrapped.base_spec == "ik"


def test_demo_search_space_in_the_yaml(tmp_path: Path) -> None:
    settings = {**entry("td3_ddpgfd.yml"), "demo_search_space": {"demo_ratio": [0.3, 0.4]}}
    conf = tmp_path / "tune.yml"
    conf.write_text(yaml.safe_dump({ENV_ID: settings}))
    manager = DemoExperimentManager(
        None, "td3", ENV_ID, str(tmp_path / "logs"), config=str(conf), optimize_hyperparameters=True
    )
    hyperparams, _ = manager.read_hyperparameters()
    assert "demo_search_space" not in hyperparams and manager.search_space == {"demo_ratio": ("sample", 0.3, 0.4)}
    conf.write_text(yaml.safe_dump({ENV_ID: {**settings, "demo_search_space": {"demo_ratio": False}}}))  # YAML's `off`
    manager.read_hyperparameters()
    assert manager.search_space == {}


def tune(cwd: Path, *args: str) -> Child:
    """``python -m sb3_demos.cli tune ...`` in ``cwd``, started from the test worker's fork server (tests/launcher.py)."""
    arguments = ["tune", "--algo", "td3", "--env", ENV_ID, "--conf-file", str(REPO / "hyperparams" / "td3_ddpgfd.yml"),
                 "--eval-episodes", "1", *args]  # fmt: skip
    return Child("sb3_demos.cli", arguments, cwd, run_env())


def test_errors_before_any_trial(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from sb3_demos.cli.parser import main

    conf = str(REPO / "hyperparams" / "td3_ddpgfd.yml")
    # one as a process: the exit status and no traceback
    done = tune(tmp_path, "--knob", "demo_rate=0.5", "--storage", f"sqlite:///{tmp_path}/s.db", "--study-name", "s")
    _, stderr = done.communicate(timeout=120)
    assert done.returncode == 2 and "unknown knob 'demo_rate'" in stderr and "Traceback" not in stderr, stderr[-2000:]
    monkeypatch.chdir(tmp_path)  # the rest in this process (the same main), as `tune` runs it
    for args, message in [
        (("--knob", "demo_ratio=0.5:1.5"), "outside its domain"),
        (("--storage", "postgresql+psycopg://nobody@127.0.0.1:1/none", "--study-name", "s"), "cannot use the Optuna storage"),
        (("--storage", f"sqlite:///{tmp_path}/s.db"), "--storage needs --study-name"),
        (("--fix", "gama=0.9"), "rl_zoo3's td3 sampler has no parameter 'gama'; it samples batch_size_pow, learning_rate"),
        (("--fix", "net_arch=huge"), "--fix net_arch: 'huge' is not one of ['small', 'medium', 'big']"),
        (("--fix", "train_freq=2.5"), "--fix train_freq: an integer is needed, got 2.5"),
        (("--fix", "tau=small"), "--fix tau: a number is needed, got 'small'"),
        (("--fix", "tau"), "--fix takes name=value"),
    ]:
        with pytest.raises(SystemExit) as exit_info:
            main(["tune", "--algo", "td3", "--env", ENV_ID, "--conf-file", conf, *args])
        assert exit_info.value.code == 2 and message in capsys.readouterr().err
    storage = optuna.storages.RDBStorage(f"sqlite:///{tmp_path}/s.db")
    assert optuna.get_all_study_summaries(storage) == []  # no study was created


def two_workers(cwd: Path, storage: str, fix: tuple[str, ...] = ()) -> list[optuna.trial.FrozenTrial]:
    args = ("-n", "150", "--n-trials", "2", "--n-evaluations", "1", "--storage", storage, "--study-name", "demo",
            "--knob", "demo_ratio=0.2:0.6", "--sampler", "random", "--pruner", "none", *fix)  # fmt: skip
    workers = [tune(cwd, *args, "--seed", str(seed)) for seed in (1, 2)]
    outputs = [worker.communicate(timeout=600) for worker in workers]
    for worker, (_, stderr) in zip(workers, outputs, strict=True):
        assert worker.returncode == 0, stderr[-3000:]
    study = optuna.load_study(study_name="demo", storage=storage)
    trials = study.get_trials(states=[optuna.trial.TrialState.COMPLETE])
    assert len(trials) == 4  # both workers' trials in one study
    assert all(
        0.2 <= t.params["demo_ratio"] <= 0.6 and t.user_attrs["demo_knob_demo_ratio"] == t.params["demo_ratio"] for t in trials
    )
    assert any("learning_rate" in t.params for t in trials)  # rl_zoo3's own sampler ran too
    assert "demonstration knobs: {'demo_ratio': ('sample', 0.2, 0.6)}" in outputs[0][0]
    assert list((cwd / "logs" / "td3").glob("report_*.csv"))  # rl_zoo3's report (pandas)
    return trials


@pytest.mark.integration
def test_two_workers_share_an_sqlite_study(seeded_cwd: Path) -> None:
    # and --fix holds rl_zoo3's own parameters, even outside its range (gamma 0.9 < 0.97), in every trial
    fix = ("--fix", "one_minus_gamma=0.1", "net_arch=small", "noise_type=none")
    trials = two_workers(seeded_cwd, f"sqlite:///{seeded_cwd}/study.db", fix)
    for trial in trials:
        assert trial.params["one_minus_gamma"] == 0.1 and trial.user_attrs["gamma"] == 0.9
        assert trial.params["net_arch"] == "small" and trial.params["noise_type"] is None
    assert len({t.params["learning_rate"] for t in trials}) == 4  # the rest is still sampled


def test_parse_fixed_param() -> None:
    from sb3_demos.cli.tuning import parse_fixed_param

    assert parse_fixed_param("train_freq=4") == ("train_freq", 4)
    assert parse_fixed_param("one_minus_gamma=0.1") == ("one_minus_gamma", 0.1)
    assert parse_fixed_param("net_arch=medium") == ("net_arch", "medium")
    assert parse_fixed_param("noise_type=None") == ("noise_type", None)
    assert parse_fixed_param("use_sde=true") == ("use_sde", True)
    for bad in ("tau", "=1", "tau="):
        with pytest.raises(ValueError, match="--fix takes name=value"):
            parse_fixed_param(bad)


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@pytest.fixture
def postgres() -> Iterator[str]:
    """A throwaway PostgreSQL server (Debian's package; installed with apt-get where missing and possible)."""
    bin_dirs = sorted(Path("/usr/lib/postgresql").glob("*/bin"))
    if not bin_dirs and shutil.which("apt-get") and os.geteuid() == 0:
        subprocess.run(["apt-get", "install", "-y", "-q", "postgresql"], check=False, capture_output=True)
        bin_dirs = sorted(Path("/usr/lib/postgresql").glob("*/bin"))
    if not bin_dirs:
        pytest.skip("no PostgreSQL server binaries (Debian's postgresql package) and no way to install them")
    bin_dir = bin_dirs[-1]
    root = Path(tempfile.mkdtemp(prefix="sb3_demos_postgres_"))  # not under pytest's 0700 tmp: the server's user must reach it
    data, sockets = root / "data", root / "run"
    sockets.mkdir()
    as_postgres = ["runuser", "-u", "postgres", "--"] if os.geteuid() == 0 else []
    if as_postgres:
        shutil.chown(root, "postgres")
        shutil.chown(sockets, "postgres")
    subprocess.run([*as_postgres, str(bin_dir / "initdb"), "-D", str(data), "-U", "postgres", "-A", "trust"],
                   check=True, capture_output=True)  # fmt: skip
    port = _free_port()
    subprocess.run([*as_postgres, str(bin_dir / "pg_ctl"), "-D", str(data), "-l", str(root / "log"), "-w", "start",
                    "-o", f"-p {port} -k {sockets} -c listen_addresses=''"], check=True, capture_output=True)  # fmt: skip
    try:
        url = f"postgresql+psycopg://postgres@/postgres?host={sockets}&port={port}"
        for _ in range(50):
            try:
                optuna.storages.RDBStorage(url)
                break
            except Exception:
                time.sleep(0.2)
        yield url
    finally:
        subprocess.run([*as_postgres, str(bin_dir / "pg_ctl"), "-D", str(data), "-m", "fast", "stop"], capture_output=True)
        shutil.rmtree(root, ignore_errors=True)


@pytest.mark.integration
def test_two_workers_share_a_postgresql_study(seeded_cwd: Path, postgres: str) -> None:
    two_workers(seeded_cwd, postgres)


@pytest.mark.integration
def test_stock_rl_zoo3_optimize_still_works(seeded_cwd: Path) -> None:
    done = run_module(
        "rl_zoo3.train",
        ["--algo", "td3", "--env", ENV_ID, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(REPO / "hyperparams" / "td3_ddpgfd.yml"), "-optimize", "--n-trials", "1", "-n", "150",
         "--n-evaluations", "1", "--eval-episodes", "1", "--no-optim-plots", "--log-folder", "logs",
         "--storage", f"sqlite:///{seeded_cwd}/stock.db", "--study-name", "stock"],
        seeded_cwd, {**os.environ, "OMP_NUM_THREADS": "1"},
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    assert "Number of finished trials:  1" in done.stdout
    (trial,) = optuna.load_study(study_name="stock", storage=f"sqlite:///{seeded_cwd}/stock.db").trials
    assert "learning_rate" in trial.params and "demo_ratio" not in trial.params  # rl_zoo3's own space, nothing added
    assert list((seeded_cwd / "logs" / "td3").glob("report_*.csv"))


def _check(url: str, results: Any) -> None:
    from sb3_demos.cli.tuning import check_storage

    try:
        check_storage(url)
        results.put("ok")
    except ValueError as error:
        results.put(str(error))


def test_workers_starting_together_on_a_new_sqlite_file(tmp_path: Path) -> None:
    """Both create the schema at once; without retries one of them failed on 7 of 30 tries here."""
    import multiprocessing

    context = multiprocessing.get_context("fork")
    for attempt in range(5):
        url = f"sqlite:///{tmp_path}/race{attempt}.db"
        results = context.Queue()
        workers = [context.Process(target=_check, args=(url, results)) for _ in range(2)]
        for worker in workers:
            worker.start()
        for worker in workers:
            worker.join(timeout=60)
        assert [results.get(timeout=5), results.get(timeout=5)] == ["ok", "ok"]


def test_parallel_trials_each_see_their_own_settings(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Optuna's ``n_jobs=2`` runs two trials in threads at once: each trains with the knobs it records."""
    import threading

    from rl_zoo3.exp_manager import ExperimentManager

    manager = DemoExperimentManager(
        None, "td3", ENV_ID, str(tmp_path / "logs"), config=str(REPO / "hyperparams" / "td3_ddpgfd_qfilter.yml"),
        optimize_hyperparameters=True,
    )  # fmt: skip
    hyperparams, _ = manager.read_hyperparameters()
    shared_hyperparams = {"replay_buffer_kwargs": dict(hyperparams["replay_buffer_kwargs"])}
    shared_callbacks = copy.deepcopy(hyperparams["callback"])
    manager._hyperparams = shared_hyperparams
    manager.specified_callbacks = shared_callbacks
    both_started = threading.Barrier(2, timeout=30)
    seen: dict[int, tuple[float, float, float, float]] = {}

    def parent_objective(self: DemoExperimentManager, trial: optuna.Trial) -> float:
        def read() -> tuple[float, float]:
            bc_term = self.specified_callbacks[1]["sb3_demos.BCRegularizerCallback"]
            return self._hyperparams["replay_buffer_kwargs"]["demo_ratio"], bc_term["alpha"]

        before = read()
        both_started.wait()  # the other trial has installed its copies by now
        seen[trial.number] = (*before, *read())
        both_started.wait()
        return 0.0

    monkeypatch.setattr(ExperimentManager, "objective", parent_objective)
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    study.optimize(manager.objective, n_trials=2, n_jobs=2)
    trials = study.get_trials(states=[optuna.trial.TrialState.COMPLETE])
    assert len(trials) == 2 and trials[0].params["demo_ratio"] != trials[1].params["demo_ratio"]
    for trial in trials:
        own = (trial.params["demo_ratio"], trial.params["bc_alpha"])
        assert seen[trial.number] == (*own, *own), (trial.number, seen)
        assert trial.user_attrs["demo_knob_demo_ratio"] == own[0]
    # the manager keeps its own settings, untouched by the trials
    assert manager._hyperparams is shared_hyperparams and manager.specified_callbacks is shared_callbacks
    assert shared_hyperparams["replay_buffer_kwargs"]["demo_ratio"] == 0.5
    assert shared_callbacks == hyperparams["callback"]
