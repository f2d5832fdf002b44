from __future__ import annotations

import hashlib
import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import TD3

import sb3_demos_envs
from sb3_demos.cli import main as cli_main
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.recipes import DemoRecipe, load_demos
from sb3_demos.data.demos import DemoDataset
from sb3_demos.data.experts import ModelExpert, load_expert


@pytest.fixture(scope="module")
def sparse_demos() -> DemoDataset:
    return collect_demos("ReacherPenaltySparse-v0", "ik", n_episodes=6, noise_std=0.1, seed=0, progress_bar=False, verbose=0)


def test_collected_structure(sparse_demos: DemoDataset) -> None:
    d = sparse_demos
    assert len(d) == 6 * 21 and d.n_episodes == 6
    assert d.observations.shape == (126, 16) and d.actions.shape == (126, 3)
    np.testing.assert_array_equal(np.bincount(d.episode_ids), [21] * 6)
    # every episode ends by the time limit: truncated, never terminated
    assert not d.terminated.any()
    assert d.truncated.sum() == 6 and d.truncated[20::21].all()
    # next observation = following observation inside an episode
    inside = ~d.truncated
    np.testing.assert_array_equal(d.next_observations[:-1][inside[:-1]], d.observations[1:][inside[:-1]])
    assert (np.abs(d.actions) <= 1).all()
    meta = d.metadata
    assert meta["env_id"] == "ReacherPenaltySparse-v0" and meta["expert"] == "ik" and meta["noise_std"] == 0.1
    assert meta["summary"]["transitions"] == 126 and "gymnasium" in meta["versions"]


def test_stored_actions_are_the_executed_noisy_ones(sparse_demos: DemoDataset) -> None:
    env = gym.make("ReacherPenaltySparse-v0")
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs, sparse_demos.observations[0])
    for t in range(21):  # replaying the stored actions reproduces the stored episode exactly
        obs, reward, _, _, _ = env.step(sparse_demos.actions[t])
        np.testing.assert_array_equal(obs, sparse_demos.next_observations[t])
        assert reward == sparse_demos.rewards[t]
    expert_action, _ = sb3_demos_envs.IKExpert(env).predict(sparse_demos.observations[0])
    assert not np.allclose(expert_action, sparse_demos.actions[0])  # noise was added


def test_noise_free_collection_reproduces_the_expert() -> None:
    d = collect_demos("ReacherPenaltySparse-v0", "ik", n_episodes=1, noise_std=0.0, progress_bar=False, verbose=0)
    expert = sb3_demos_envs.IKExpert(gym.make("ReacherPenaltySparse-v0"))
    np.testing.assert_array_equal(expert.predict(d.observations)[0], d.actions)
    assert d.metadata["summary"]["success_rate"] == 1.0


def test_same_seed_same_file_contents(tmp_path: Path) -> None:
    def digest(seed: int) -> str:
        path = collect_demos(
            "ReacherPenaltyRandomSparse-v0", "ik", n_episodes=3, noise_std=0.1, seed=seed, progress_bar=False, verbose=0
        ).save(tmp_path / f"d{seed}_{len(list(tmp_path.iterdir()))}.npz")
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files if k != "metadata"}
        return hashlib.sha256(b"".join(arrays[k].tobytes() for k in sorted(arrays))).hexdigest()

    assert digest(1) == digest(1)
    assert digest(1) != digest(2)


def test_save_load_round_trip_without_pickle(sparse_demos: DemoDataset, tmp_path: Path) -> None:
    path = sparse_demos.save(tmp_path / "sub" / "demos.npz")
    with np.load(path, allow_pickle=False) as data:
        assert all(data[k].dtype != object for k in data.files)
        assert json.loads(str(data["metadata"]))["format_version"] == 1
    loaded = DemoDataset.load(path)
    for name in ("observations", "actions", "rewards", "next_observations", "terminated", "truncated", "episode_ids"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(sparse_demos, name))
    assert loaded.metadata["env_id"] == "ReacherPenaltySparse-v0"


def test_goal_env_dict_observations(tmp_path: Path) -> None:
    d = collect_demos("ReacherPenaltyGoal-v0", "ik", n_episodes=2, noise_std=0.05, progress_bar=False, verbose=0)
    assert set(d.observations) == {"observation", "achieved_goal", "desired_goal"}
    loaded = DemoDataset.load(d.save(tmp_path / "goal.npz"))
    np.testing.assert_array_equal(loaded.observations["desired_goal"], d.observations["desired_goal"])
    env = gym.make("ReacherPenaltyGoal-v0")
    loaded.check_spaces(env.observation_space, env.action_space)
    with pytest.raises(ValueError, match="Dict observations"):
        loaded.check_spaces(gym.make("ReacherPenaltySparse-v0").observation_space, env.action_space)


def test_validation_names_the_mismatch(sparse_demos: DemoDataset, tmp_path: Path) -> None:
    env = gym.make("ReacherPenaltySparse-v0")
    five = gym.make("ReacherPenaltySparse-v0", link_lengths=(200, 140, 100, 80, 60))
    with pytest.raises(ValueError, match=r"observations have shape \(16,\), the env's \(24,\)"):
        sparse_demos.check_spaces(five.observation_space, env.action_space)
    with pytest.raises(ValueError, match=r"actions have shape \(3,\), the env's \(5,\)"):
        sparse_demos.check_spaces(env.observation_space, five.action_space)
    with pytest.raises(ValueError, match="collected on 'ReacherPenaltySparse-v0', not on 'ReacherPenalty-v0'"):
        sparse_demos.check_env_id("ReacherPenalty-v0")
    bad = {name: getattr(sparse_demos, name).copy() for name in ("observations", "actions", "rewards", "next_observations")}
    bad["actions"][3, 1] = np.nan
    with pytest.raises(ValueError, match="`actions` contains NaN"):
        DemoDataset(
            **bad,
            terminated=sparse_demos.terminated,
            truncated=sparse_demos.truncated,
            episode_ids=sparse_demos.episode_ids,
        )
    with pytest.raises(ValueError, match="`rewards` has 5 rows"):
        DemoDataset(
            sparse_demos.observations,
            sparse_demos.actions,
            sparse_demos.rewards[:5],
            sparse_demos.next_observations,
            sparse_demos.terminated,
            sparse_demos.truncated,
            sparse_demos.episode_ids,
        )
    not_ended = sparse_demos.truncated.copy()
    not_ended[-1] = False
    with pytest.raises(ValueError, match="must end with a terminated or truncated"):
        DemoDataset(
            sparse_demos.observations,
            sparse_demos.actions,
            sparse_demos.rewards,
            sparse_demos.next_observations,
            sparse_demos.terminated,
            not_ended,
            sparse_demos.episode_ids,
        )


def test_load_rejects_foreign_files(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="sb3-demos collect"):
        DemoDataset.load(tmp_path / "missing.npz")
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(ValueError, match="missing"):
        DemoDataset.load(tmp_path / "other.npz")
    np.savez(tmp_path / "pickled.npz", actions=np.array([{"a": 1}], dtype=object))
    with pytest.raises(ValueError, match="is not a demonstration file: it holds Python objects") as error:
        DemoDataset.load(tmp_path / "pickled.npz")
    assert "allow_pickle" not in str(error.value)  # no invitation to load a foreign file unsafely


def test_saved_files_follow_the_umask(tmp_path: Path) -> None:
    import os

    dataset = collect_demos("ReacherPenaltySparse-v0", n_episodes=1, progress_bar=False, verbose=0)
    previous = os.umask(0o027)
    try:
        mode = dataset.save(tmp_path / "a.npz").stat().st_mode & 0o777
    finally:
        os.umask(previous)
    assert mode == 0o640  # 0o666 & ~umask, as for any file (mkstemp's 0o600 before)


def test_recipe_collects_once_then_caches_and_checks(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    spec = {"path": "demos/r.npz", "env_id": "ReacherPenaltySparse-v0", "n_episodes": 2, "noise_std": 0.1, "seed": 3}
    first = load_demos(spec)
    assert (tmp_path / "demos" / "r.npz").exists()
    mtime = (tmp_path / "demos" / "r.npz").stat().st_mtime_ns
    second = load_demos(spec)
    assert (tmp_path / "demos" / "r.npz").stat().st_mtime_ns == mtime
    np.testing.assert_array_equal(first.actions, second.actions)
    with pytest.raises(ValueError, match="n_episodes=2, the recipe asks for n_episodes=5"):
        load_demos({**spec, "n_episodes": 5})
    with pytest.raises(ValueError, match="collected on 'ReacherPenaltySparse-v0', not on 'ReacherPenalty-v0'"):
        load_demos({**spec, "env_id": "ReacherPenalty-v0"})
    with pytest.raises(ValueError, match="unknown demonstration recipe keys"):
        DemoRecipe.from_spec({**spec, "episodes": 3})
    with pytest.raises(ValueError, match="needs"):
        DemoRecipe.from_spec({"path": "x.npz"})


def test_bad_collection_arguments() -> None:
    with pytest.raises(ValueError, match="n_episodes"):
        collect_demos("ReacherPenaltySparse-v0", n_episodes=0)
    with pytest.raises(ValueError, match="noise_std"):
        collect_demos("ReacherPenaltySparse-v0", noise_std=float("nan"))
    with pytest.raises(
        ValueError, match=r"noise_std \(--noise-std\) is Gaussian noise on Box actions; CartPole-v1 has Discrete"
    ):
        collect_demos("CartPole-v1", n_episodes=1, noise_std=0.1)  # discrete actions are recorded as chosen


class _ConstantExpert:
    def __init__(self, env: gym.Env) -> None:
        self.action = np.full(env.action_space.shape, 0.25, dtype=np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):  # type: ignore[no-untyped-def]
        return self.action, state


def test_expert_specs(tmp_path: Path) -> None:
    env = gym.make("ReacherPenaltySparse-v0")
    assert isinstance(load_expert("ik", env), sb3_demos_envs.IKExpert)
    factory = load_expert("test_demos:_ConstantExpert", env)
    assert factory.predict(np.zeros(16))[0].tolist() == [0.25] * 3
    with pytest.raises(ValueError, match="cannot import expert"):
        load_expert("no_such_module:thing", env)
    with pytest.raises(ValueError, match="unknown expert"):
        load_expert("expert-please", env)
    with pytest.raises(TypeError, match="predict"):
        load_expert(42, env)
    model = TD3("MlpPolicy", env, seed=0, learning_starts=10)
    model.save(tmp_path / "td3.zip")
    loaded = load_expert(str(tmp_path / "td3.zip"), env)
    assert isinstance(loaded, ModelExpert)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(loaded.predict(obs)[0], model.predict(obs, deterministic=True)[0])
    d = collect_demos("ReacherPenaltySparse-v0", str(tmp_path / "td3.zip"), n_episodes=1, progress_bar=False, verbose=0)
    assert d.metadata["expert"].endswith("td3.zip")


def test_cli_collect(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    output = tmp_path / "cli.npz"
    cli_main(
        ["collect", "--env", "ReacherPenaltySparse-v0", "--expert", "ik", "--episodes", "2", "--noise-std", "0.1",
         "--seed", "0", "--output", str(output), "--no-progress-bar"]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert "2 episodes, 42 transitions" in out and "success rate" in out and "penalty zone" in out
    assert DemoDataset.load(output).metadata["seed"] == 0
    with pytest.raises(SystemExit):
        cli_main(["collect", "--env", "ReacherPenaltySparse-v0", "--output", str(tmp_path / "x.txt")])
    with pytest.raises(SystemExit):
        cli_main(["collect", "--env", "ReacherPenaltySparse-v0", "--env-kwargs", "[1]", "--output", str(output)])


def test_model_experts_load_without_the_buffer_they_trained_with(tmp_path: Path) -> None:
    from stable_baselines3 import HerReplayBuffer

    from sb3_demos.buffers.demo_buffer import DemoReplayBuffer

    # HER's buffer needs an env to load; the expert only acts, so it must not need one
    goal_env = gym.make("ReacherPenaltyGoal-v0")
    her = TD3("MultiInputPolicy", goal_env, replay_buffer_class=HerReplayBuffer, learning_starts=0, seed=0,
              replay_buffer_kwargs={"n_sampled_goal": 2}, policy_kwargs={"net_arch": [16]})  # fmt: skip
    her.save(tmp_path / "her.zip")
    expert = load_expert(str(tmp_path / "her.zip"), goal_env)
    obs, _ = goal_env.reset(seed=3)
    np.testing.assert_array_equal(expert.predict(obs)[0], her.predict(obs, deterministic=True)[0])
    # a demo buffer's demonstrations are gone: not loaded again for acting
    env = gym.make("ReacherPenaltySparse-v0")
    demos = collect_demos("ReacherPenaltySparse-v0", "ik", n_episodes=2, seed=0, progress_bar=False, verbose=0)
    demos.save(tmp_path / "d.npz")
    model = TD3("MlpPolicy", env, replay_buffer_class=DemoReplayBuffer, seed=0,
                replay_buffer_kwargs={"demos": str(tmp_path / "d.npz")}, policy_kwargs={"net_arch": [16]})  # fmt: skip
    model.save(tmp_path / "demo.zip")
    (tmp_path / "d.npz").unlink()
    obs, _ = env.reset(seed=3)
    loaded = load_expert(str(tmp_path / "demo.zip"), env)
    assert isinstance(loaded, ModelExpert) and loaded.model.replay_buffer.buffer_size == 1  # type: ignore[union-attr]
    np.testing.assert_array_equal(loaded.predict(obs)[0], model.predict(obs, deterministic=True)[0])


def test_model_experts_of_any_rl_zoo3_algorithm(tmp_path: Path) -> None:
    from sb3_contrib import TQC
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    env = gym.make("ReacherPenaltySparse-v0")
    obs, _ = env.reset(seed=0)
    tqc = TQC("MlpPolicy", env, seed=0, policy_kwargs={"net_arch": [16], "n_critics": 2})
    tqc.save(tmp_path / "tqc.zip")
    expert = load_expert(str(tmp_path / "tqc.zip"), env)  # found from the policy's package
    assert isinstance(expert, ModelExpert) and isinstance(expert.model, TQC)
    np.testing.assert_array_equal(expert.predict(obs)[0], tqc.predict(obs, deterministic=True)[0])
    assert isinstance(load_expert(f"tqc:{tmp_path / 'tqc.zip'}", env).model, TQC)  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match="unknown algorithm 'nope'"):
        ModelExpert.load(tmp_path / "tqc.zip", env, algo="nope")

    # an rl_zoo3 run folder: <run>/<env>.zip, <run>/<env>/args.yml and vecnormalize.pkl
    run = tmp_path / "logs" / "td3" / "ReacherPenaltySparse-v0_1"
    (run / "ReacherPenaltySparse-v0").mkdir(parents=True)
    venv = VecNormalize(DummyVecEnv([lambda: gym.make("ReacherPenaltySparse-v0")]))
    venv.obs_rms.mean[:] = 3.0
    venv.save(str(run / "ReacherPenaltySparse-v0" / "vecnormalize.pkl"))
    td3 = TD3("MlpPolicy", venv, seed=0)
    td3.save(run / "ReacherPenaltySparse-v0.zip")
    (run / "ReacherPenaltySparse-v0" / "args.yml").write_text(
        "!!python/object/apply:collections.OrderedDict\n- - - algo\n    - td3\n  - - env\n    - ReacherPenaltySparse-v0\n"
    )  # the shape rl_zoo3 writes (yaml.dump of an OrderedDict)
    loaded = load_expert(str(run / "ReacherPenaltySparse-v0.zip"), env)
    assert isinstance(loaded, ModelExpert) and loaded.vec_normalize is not None
    np.testing.assert_array_equal(loaded.vec_normalize.obs_rms.mean, np.full(16, 3.0))
    normalized = venv.normalize_obs(obs)
    np.testing.assert_array_equal(loaded.predict(obs)[0], td3.predict(normalized, deterministic=True)[0])
    assert ModelExpert.algorithm_class(run / "ReacherPenaltySparse-v0.zip") is TD3
    (run / "ReacherPenaltySparse-v0" / "args.yml").write_text("algo: ddpg\n")  # what rl_zoo3 recorded wins
    assert ModelExpert.algorithm_class(run / "ReacherPenaltySparse-v0.zip").__name__ == "DDPG"
    with pytest.raises(ValueError, match="pass `env` to load them"):
        ModelExpert.load(run / "ReacherPenaltySparse-v0.zip")
    # a checkpoint or best_model.zip of that run, or `sb3-demos bc`'s output: the stats in <folder>/<env id>/
    td3.save(run / "best_model.zip")
    loaded = load_expert(str(run / "best_model.zip"), env)
    assert isinstance(loaded, ModelExpert) and loaded.vec_normalize is not None
    np.testing.assert_array_equal(loaded.predict(obs)[0], td3.predict(normalized, deterministic=True)[0])
    other = gym.make("ReacherPenaltyRandomSparse-v0")  # another env id: no stats of its own there
    assert ModelExpert.load(run / "best_model.zip", other).vec_normalize is None
