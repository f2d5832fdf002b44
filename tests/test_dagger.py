"""DAgger: expert labels on the visited states, the beta mixture, Box and Dict observations, VecNormalize, errors."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO, TD3
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import sb3_demos_envs
from sb3_demos.data.collection import collect_demos
from sb3_demos.methods.dagger import dagger
from sb3_demos.data.demos import DemoDataset
from sb3_demos.policies.residual_wrapper import ResidualActionWrapper

ENV_ID = "ReacherPenaltyRandomSparse-v0"
FAST_BC = {"n_epochs": 2}


def round_seed(seed: int, round_index: int) -> int:
    """The reset seed of a round's rollouts (``sb3_demos.methods.dagger``)."""
    return seed + 1_000_003 * round_index


@pytest.fixture(scope="module")
def demos() -> DemoDataset:
    return collect_demos(ENV_ID, n_episodes=3, noise_std=0.1, seed=0, progress_bar=False, verbose=0)


def td3(env: Any = None) -> TD3:
    return TD3("MlpPolicy", env if env is not None else gym.make(ENV_ID), seed=0, policy_kwargs={"net_arch": [32, 32]})


def test_labels_beta_and_aggregation(demos: DemoDataset, tmp_path: Path) -> None:
    model = td3()
    schedule = {1: 1.0, 2: 0.0}
    result = dagger(model, "ik", demos, n_rounds=2, n_episodes_per_round=2, beta=schedule.__getitem__, noise_std=0.0,
                    bc_kwargs=FAST_BC, dataset_path=tmp_path / "agg.npz", seed=5, progress_bar=False, verbose=0)  # fmt: skip
    data = result.dataset
    assert data.n_episodes == 3 + 2 + 2 == result.n_expert_episodes
    assert result.betas == [1.0, 1.0, 0.0] and result.expert_action_fractions == [1.0, 1.0, 0.0]
    assert len(result.bc_results) == 3
    # the initial demonstrations come first, unchanged (noisy executed actions)
    first = data.episode_ids < 3
    np.testing.assert_array_equal(data.actions[first], demos.actions)
    np.testing.assert_array_equal(data.observations[first], demos.observations)
    # every later action is the expert's label of its state
    expert = sb3_demos_envs.IKExpert(gym.make(ENV_ID))
    later = ~first
    np.testing.assert_array_equal(data.actions[later], expert.predict(data.observations[later])[0])
    # round 1 executes the expert (beta 1, no noise): its episodes are the expert's from the round's seed
    reference = collect_demos(ENV_ID, n_episodes=2, seed=round_seed(5, 1), progress_bar=False, verbose=0)
    round1 = (data.episode_ids >= 3) & (data.episode_ids < 5)
    for name in ("observations", "actions", "rewards", "next_observations", "terminated", "truncated"):
        np.testing.assert_array_equal(getattr(data, name)[round1], getattr(reference, name), err_msg=name)
    # round 2 runs the learner: not the expert's trajectory
    round2 = data.episode_ids >= 5
    assert not np.array_equal(data.observations[round2][:21], data.observations[round1][:21])
    saved = DemoDataset.load(tmp_path / "agg.npz")
    np.testing.assert_array_equal(saved.actions, data.actions)
    assert saved.metadata["dagger"]["betas"] == [1.0, 1.0, 0.0]
    assert saved.metadata["dagger"]["actions"].startswith("expert labels")
    assert saved.metadata["env_id"] == ENV_ID and saved.metadata["n_episodes"] == 7


def test_without_demos_round_zero_is_the_expert_and_noise_spreads_the_states() -> None:
    result = dagger(td3(), "ik", None, n_rounds=0, n_episodes_per_round=2, noise_std=0.0, bc_kwargs=FAST_BC, seed=1,
                    progress_bar=False, verbose=0)  # fmt: skip
    reference = collect_demos(ENV_ID, n_episodes=2, seed=round_seed(1, 0), progress_bar=False, verbose=0)
    np.testing.assert_array_equal(result.dataset.observations, reference.observations)
    np.testing.assert_array_equal(result.dataset.actions, reference.actions)
    noisy = dagger(td3(), "ik", None, n_rounds=1, n_episodes_per_round=2, beta=1.0, noise_std=0.2, bc_kwargs=FAST_BC,
                   seed=1, progress_bar=False, verbose=0).dataset  # fmt: skip
    assert noisy.n_episodes == 4
    assert not np.array_equal(noisy.observations[noisy.episode_ids < 2], reference.observations)  # executed with noise
    expert = sb3_demos_envs.IKExpert(gym.make(ENV_ID))
    np.testing.assert_array_equal(noisy.actions, expert.predict(noisy.observations)[0])  # labels noise-free


def test_dict_observations_with_ppo() -> None:
    env_id = "ReacherPenaltyGoal-v0"
    demos = collect_demos(env_id, n_episodes=2, noise_std=0.1, progress_bar=False, verbose=0)
    model = PPO("MultiInputPolicy", gym.make(env_id), seed=0, n_steps=64, policy_kwargs={"net_arch": [32, 32]})
    before = [p.detach().clone() for p in model.policy.action_net.parameters()]
    result = dagger(model, "ik", demos, n_rounds=1, n_episodes_per_round=2, beta=0.0, bc_kwargs=FAST_BC,
                    progress_bar=False, verbose=0)  # fmt: skip
    data = result.dataset
    assert isinstance(data.observations, dict) and set(data.observations) == {"observation", "achieved_goal", "desired_goal"}
    assert data.n_episodes == 4 and result.expert_action_fractions == [1.0, 0.0]
    expert = sb3_demos_envs.IKExpert(gym.make(env_id))
    later = data.episode_ids >= 2
    observations = {key: value[later] for key, value in data.observations.items()}
    np.testing.assert_array_equal(data.actions[later], expert.predict(observations)[0])
    assert any(not th_equal(a, b) for a, b in zip(before, model.policy.action_net.parameters(), strict=True))


def th_equal(a: Any, b: Any) -> bool:
    return bool((a == b).all())


def test_vec_normalize_rollouts_see_raw_observations_and_leave_the_statistics(demos: DemoDataset) -> None:
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID)]), norm_reward=False)
    model = td3(venv)
    counts = venv.obs_rms.count
    result = dagger(model, "ik", demos, n_rounds=1, n_episodes_per_round=2, beta=1.0, noise_std=0.0,
                    bc_kwargs={**FAST_BC, "init_vec_normalize": False}, seed=2, progress_bar=False, verbose=0)  # fmt: skip
    assert venv.obs_rms.count == counts  # rollouts do not update the statistics
    reference = collect_demos(ENV_ID, n_episodes=2, seed=round_seed(2, 1), progress_bar=False, verbose=0)
    data = result.dataset
    np.testing.assert_array_equal(data.observations[data.episode_ids >= 3], reference.observations)  # raw, not normalised


def test_vec_normalize_counts_every_labelled_state_once(demos: DemoDataset) -> None:
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID)]), norm_reward=False)
    model = td3(venv)
    before = venv.obs_rms.count
    result = dagger(model, "ik", demos, n_rounds=3, n_episodes_per_round=2, beta=0.5, noise_std=0.1,
                    bc_kwargs=FAST_BC, seed=2, progress_bar=False, verbose=0)  # fmt: skip
    assert len(result.dataset) == len(demos) + 3 * 2 * 21
    assert venv.obs_rms.count - before == pytest.approx(len(result.dataset), abs=1e-6)
    observations = result.dataset.observations.astype(np.float64)
    np.testing.assert_allclose(venv.obs_rms.mean, observations.mean(axis=0), rtol=1e-4, atol=1e-3)
    np.testing.assert_allclose(venv.obs_rms.var, observations.var(axis=0), rtol=1e-3, atol=1e-2)


class _WrongShapeExpert:
    def __init__(self, env: gym.Env) -> None:
        pass

    def predict(self, observation, state=None, episode_start=None, deterministic=True):  # type: ignore[no-untyped-def]
        return np.zeros((len(observation), 2), dtype=np.float32), state


def test_errors_name_the_problem(demos: DemoDataset) -> None:
    model = td3()
    with pytest.raises(ValueError, match=r"expert returned actions of shape \(2,\), the model's action space is \(3,\)"):
        dagger(model, "test_dagger:_WrongShapeExpert", demos, n_rounds=1, n_episodes_per_round=1, progress_bar=False)
    with pytest.raises(ValueError, match="`beta` must be a number in"):
        dagger(model, "ik", demos, beta=1.5)
    with pytest.raises(ValueError, match=r"`beta` gave 2\.0 for round 1"):
        dagger(model, "ik", demos, beta=lambda r: 2.0, bc_kwargs=FAST_BC, progress_bar=False, verbose=0)
    with pytest.raises(ValueError, match="n_episodes_per_round"):
        dagger(model, "ik", demos, n_episodes_per_round=0)
    with pytest.raises(ValueError, match="noise_std"):
        dagger(model, "ik", demos, noise_std=-0.1)
    with pytest.raises(ValueError, match="cannot set `seed`"):
        dagger(model, "ik", demos, bc_kwargs={"seed": 3})
    dense = collect_demos("ReacherPenaltyRandom-v0", n_episodes=1, progress_bar=False, verbose=0)  # same spaces
    with pytest.raises(ValueError, match="collected on 'ReacherPenaltyRandom-v0', not on 'ReacherPenaltyRandomSparse-v0'"):
        dagger(model, "ik", dense)
    goal = collect_demos("ReacherPenaltyGoal-v0", n_episodes=1, progress_bar=False, verbose=0)
    with pytest.raises(ValueError, match="Dict observations, the env has Box"):
        dagger(model, "ik", goal)
    residual = td3(ResidualActionWrapper(gym.make(ENV_ID), base="ik"))
    with pytest.raises(ValueError, match="ResidualActionWrapper"):
        dagger(residual, "ik", demos)


def test_model_without_env_is_refused(demos: DemoDataset, tmp_path: Path) -> None:
    td3().save(tmp_path / "m.zip")
    with pytest.raises(ValueError, match=r"needs a model with an env"):
        dagger(TD3.load(tmp_path / "m.zip"), "ik", demos)


@pytest.mark.integration
def test_cli_dagger_model_continues_with_rl_zoo3(repo: Path, tmp_path: Path) -> None:
    from test_zoo_integration import continue_with_rl_zoo3, run

    run(["-m", "sb3_demos.cli", "collect", "--env", ENV_ID, "--episodes", "5", "--noise-std", "0.1", "--output", "d5.npz",
         "--no-progress-bar"], tmp_path)  # fmt: skip
    done = run(
        ["-m", "sb3_demos.cli", "dagger", "--algo", "td3", "--env", ENV_ID, "--expert", "ik", "--demos", "d5.npz",
         "--output", "dagger_td3.zip", "--rounds", "1", "--episodes-per-round", "3", "--epochs", "5",
         "--dataset-output", "aggregated.npz", "--no-progress-bar"],
        tmp_path,
    )  # fmt: skip
    assert "DAgger round 1: beta 0.50, 8 labelled episodes" in done.stdout
    assert "(8 expert-labelled episodes)" in done.stdout
    model = TD3.load(tmp_path / "dagger_td3.zip")
    assert model.batch_size == 640  # built from the shipped td3.yml entry
    assert DemoDataset.load(tmp_path / "aggregated.npz").n_episodes == 8
    continued = TD3.load(continue_with_rl_zoo3(repo, tmp_path, "dagger_td3.zip", ENV_ID))
    assert continued.num_timesteps == 50


@pytest.mark.parametrize("algo", ["ddpg", "sac"])
def test_other_off_policy_actors(algo: str, demos: DemoDataset) -> None:
    from stable_baselines3 import DDPG, SAC

    model = {"ddpg": DDPG, "sac": SAC}[algo]("MlpPolicy", gym.make(ENV_ID), seed=0, policy_kwargs={"net_arch": [32]})
    before = model.predict(demos.observations[:5], deterministic=True)[0]
    result = dagger(model, "ik", demos, n_rounds=1, n_episodes_per_round=1, bc_kwargs=FAST_BC, progress_bar=False, verbose=0)
    assert result.dataset.n_episodes == 4 and len(result.bc_results) == 2
    assert not np.array_equal(model.predict(demos.observations[:5], deterministic=True)[0], before)


def test_relabel_demos_replaces_the_noisy_actions_with_labels(demos: DemoDataset) -> None:
    result = dagger(td3(), "ik", demos, n_rounds=0, relabel_demos=True, bc_kwargs=FAST_BC, progress_bar=False, verbose=0)
    expert = sb3_demos_envs.IKExpert(gym.make(ENV_ID))
    np.testing.assert_array_equal(result.dataset.actions, expert.predict(demos.observations)[0])
    assert not np.array_equal(result.dataset.actions, demos.actions)  # the executed ones carried noise 0.1
    np.testing.assert_array_equal(result.dataset.observations, demos.observations)
