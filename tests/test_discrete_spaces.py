"""Discrete, MultiDiscrete and MultiBinary spaces: demo files keep their integers, DQN trains with the demo buffer."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3 import DQN

from sb3_demos.buffers.callbacks import DemoBufferCallback
from sb3_demos.buffers.demo_buffer import DemoReplayBuffer
from sb3_demos.cli import main as cli_main
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset


class CartPoleExpert:
    """Push toward the side the pole falls to (angle plus a share of its velocity): balances for 500 steps."""

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True) -> Any:
        observation = np.asarray(observation)
        return (observation[..., 2] + 0.5 * observation[..., 3] > 0).astype(np.int64), state


def cartpole_expert(env: gym.Env, observation: np.ndarray) -> int:
    """The same rule in the ``function(env, observation)`` form (``--expert test_discrete_spaces:cartpole_expert``)."""
    return int(observation[2] + 0.5 * observation[3] > 0)


@pytest.fixture(scope="module")
def cartpole_demos() -> DemoDataset:
    return collect_demos("CartPole-v1", CartPoleExpert(), n_episodes=3, seed=0, progress_bar=False, verbose=0)


def test_discrete_actions_are_recorded_as_integers(cartpole_demos: DemoDataset, tmp_path: Path) -> None:
    assert cartpole_demos.actions.dtype == np.int64 and cartpole_demos.actions.shape == (len(cartpole_demos),)
    assert set(np.unique(cartpole_demos.actions)) == {0, 1}
    assert (cartpole_demos.episode_returns() == 500).all()  # the rule balances: every episode reaches the time limit
    assert cartpole_demos.metadata["action_space"] == {"type": "Discrete", "n": 2, "start": 0, "dtype": "int64"}
    loaded = DemoDataset.load(cartpole_demos.save(tmp_path / "cartpole.npz"))
    assert loaded.actions.dtype == np.int64
    np.testing.assert_array_equal(loaded.actions, cartpole_demos.actions)
    loaded.check_spaces(gym.make("CartPole-v1").observation_space, gym.make("CartPole-v1").action_space)


def test_the_cli_records_discrete_demos_and_info_describes_them(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    output = tmp_path / "cartpole.npz"
    cli_main(["collect", "--env", "CartPole-v1", "--expert", "test_discrete_spaces:cartpole_expert", "--episodes", "2",
              "--output", str(output), "--no-progress-bar"])  # fmt: skip
    assert "without action noise" in capsys.readouterr().out
    cli_main(["info", str(output)])
    text = capsys.readouterr().out
    assert "action space:       Discrete(2)" in text and "episodes:           2" in text


def test_a_discrete_file_on_a_box_env_and_out_of_range_actions_are_refused(cartpole_demos: DemoDataset) -> None:
    pendulum = gym.make("Pendulum-v1")
    with pytest.raises(ValueError, match=r"observations have shape \(4,\), the env's \(3,\)"):
        cartpole_demos.check_spaces(pendulum.observation_space, pendulum.action_space)
    box = spaces.Box(-1, 1, (), np.float32)
    with pytest.raises(ValueError, match="actions lie outside the env's action bounds"):
        DemoDataset(**{**vars(cartpole_demos), "actions": cartpole_demos.actions * 3}).check_spaces(
            gym.make("CartPole-v1").observation_space, box
        )
    with pytest.raises(ValueError, match=r"actions lie outside the env's Discrete\(2\)"):
        DemoDataset(**{**vars(cartpole_demos), "actions": cartpole_demos.actions + 1}).check_spaces(
            gym.make("CartPole-v1").observation_space, gym.make("CartPole-v1").action_space
        )
    with pytest.raises(ValueError, match=r"actions have shape \(\), the env's \(3,\) \(MultiDiscrete"):
        cartpole_demos.check_spaces(gym.make("CartPole-v1").observation_space, spaces.MultiDiscrete([2, 2, 2]))


def test_dqn_trains_with_the_demo_buffer(cartpole_demos: DemoDataset) -> None:
    model = DQN("MlpPolicy", gym.make("CartPole-v1"), seed=0, learning_starts=100, batch_size=32, train_freq=4,
                policy_kwargs={"net_arch": [32]}, replay_buffer_class=DemoReplayBuffer,
                replay_buffer_kwargs={"demos": cartpole_demos, "demo_ratio": 0.25})  # fmt: skip
    model.learn(300, callback=DemoBufferCallback())
    buffer = model.replay_buffer
    assert isinstance(buffer, DemoReplayBuffer) and buffer.n_demos == len(cartpole_demos)
    np.testing.assert_array_equal(buffer.demo_part("actions")[:, 0], cartpole_demos.actions)  # integers, not rescaled
    np.testing.assert_array_equal(buffer.demo_part("observations"), cartpole_demos.observations)
    batch = buffer.sample(32)
    assert batch.actions.shape == (32, 1) and buffer.last_n_demo_samples == 8
    assert set(np.unique(batch.actions.numpy())) <= {0, 1}


@pytest.mark.parametrize(
    "space",
    [spaces.Discrete(5), spaces.MultiDiscrete([3, 4]), spaces.MultiBinary(6)],
    ids=["Discrete", "MultiDiscrete", "MultiBinary"],
)
def test_integer_observations_and_actions_in_the_demo_buffer(space: spaces.Space) -> None:
    rng = np.random.default_rng(0)
    n = 10
    observations = np.stack([space.sample() for _ in range(n + 1)]).astype(space.dtype)
    actions = np.stack([space.sample() for _ in range(n)]).astype(space.dtype)
    end = np.arange(n) == n - 1
    dataset = DemoDataset(observations=observations[:-1], actions=actions, rewards=rng.normal(size=n).astype(np.float32),
                          next_observations=observations[1:], terminated=np.zeros(n, bool), truncated=end,
                          episode_ids=np.zeros(n, np.int64), metadata={"env_id": "Synthetic-v0"})  # fmt: skip
    dataset.check_spaces(space, space)
    buffer = DemoReplayBuffer(50, space, space, device="cpu", n_envs=2, demos=dataset, demo_ratio=1.0)
    buffer.load_demos()
    assert buffer.observations.dtype == space.dtype and buffer.actions.dtype == space.dtype  # SB3's own dtypes
    np.testing.assert_array_equal(buffer.demo_part("actions"), actions.reshape(n, -1))
    np.testing.assert_array_equal(buffer.demo_part("observations").reshape(observations[:-1].shape), observations[:-1])
    batch = buffer.sample(16)
    assert batch.observations.shape == (16, *buffer.obs_shape)


def test_a_recipe_without_noise_collects_discrete_actions_noise_free(tmp_path: Path) -> None:
    from sb3_demos.data.recipes import DemoRecipe

    spec = {"path": str(tmp_path / "cartpole.npz"), "env_id": "CartPole-v1", "n_episodes": 2,
            "expert": "test_discrete_spaces:cartpole_expert"}  # fmt: skip
    dataset = DemoRecipe.from_spec(spec).load_or_collect(progress_bar=False)  # default noise: none on Discrete
    assert dataset.metadata["noise_std"] == 0.0 and dataset.actions.dtype == np.int64
    DemoRecipe.from_spec(spec).check(dataset)  # the cached file matches the recipe that made it
    box = DemoRecipe.from_spec({"path": str(tmp_path / "reacher.npz"), "env_id": "ReacherPenaltySparse-v0", "n_episodes": 1})
    assert box.load_or_collect(progress_bar=False).metadata["noise_std"] == 0.1  # 0.1 on Box actions
    with pytest.raises(ValueError, match=r"noise_std=0.0, the recipe asks for noise_std=0.5"):
        DemoRecipe.from_spec({**spec, "noise_std": 0.5}).check(dataset)
