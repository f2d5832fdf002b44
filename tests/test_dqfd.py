"""DQfD for SB3's DQN, and cloning of discrete policies (DQN, PPO, A2C; BC and DAgger)."""

from __future__ import annotations

import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
import yaml
from gymnasium import spaces
from stable_baselines3 import A2C, DQN, PPO
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import DummyVecEnv
from test_discrete_spaces import CartPoleExpert
from test_zoo_integration import run

from sb3_demos import DemoBufferCallback, DemoReplayBuffer, DQfDCallback, behaviour_clone, collect_demos, dagger
from sb3_demos.buffers.priorities import td_errors
from sb3_demos.data.demos import DemoDataset
from sb3_demos.methods.dqfd import margin_loss


@pytest.fixture(scope="module")
def cartpole_demos() -> DemoDataset:
    return collect_demos("CartPole-v1", CartPoleExpert(), n_episodes=3, seed=0, progress_bar=False, verbose=0)


def cartpole_return(model: object, n_episodes: int = 3) -> float:
    """Mean return of the deterministic policy on CartPole episodes from a fixed seed (the same every run)."""
    env = DummyVecEnv([lambda: gym.make("CartPole-v1")])
    env.seed(0)
    mean_return, _ = evaluate_policy(model, env, n_eval_episodes=n_episodes, warn=False)  # type: ignore[arg-type]
    return float(mean_return)


def dqn(demos: DemoDataset, seed: int = 0, **buffer_kwargs: object) -> DQN:
    kwargs = {"demos": demos, "demo_ratio": 0.25, **buffer_kwargs}
    return DQN("MlpPolicy", gym.make("CartPole-v1"), seed=seed, learning_rate=1e-3, learning_starts=100, batch_size=64,
               train_freq=4, target_update_interval=100, policy_kwargs={"net_arch": [64, 64]},
               replay_buffer_class=DemoReplayBuffer, replay_buffer_kwargs=kwargs)  # fmt: skip


def test_the_margin_loss_by_hand() -> None:
    q = th.tensor([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [0.0, 0.5, 0.0]])
    # a_E = 2: max(1.8, 2.8, 3) - 3 = 0; a_E = 0: max(1, 2.8, 3.8) - 1 = 2.8; a_E = 1: max(0.8, 0.5, 0.8) - 0.5 = 0.3
    loss = margin_loss(q, th.tensor([2, 0, 1]), 0.8)
    assert loss.item() == pytest.approx((0.0 + 2.8 + 0.3) / 3)
    assert margin_loss(q[:0], th.tensor([], dtype=th.long), 0.8).item() == 0.0


def test_zero_weights_leave_dqn_bitwise_unchanged(cartpole_demos: DemoDataset) -> None:
    plain = dqn(cartpole_demos)
    plain.learn(400, callback=DemoBufferCallback())
    hooked = dqn(cartpole_demos)
    hooked.learn(400, callback=[DemoBufferCallback(), DQfDCallback(lambda_margin=0.0, lambda_n_step=0.0, l2_coef=0.0)])
    for a, b in zip(plain.q_net.parameters(), hooked.q_net.parameters(), strict=True):
        assert th.equal(a, b)


def test_the_added_gradient_is_dqfds_loss_on_the_same_batch(cartpole_demos: DemoDataset) -> None:
    model = dqn(cartpole_demos)
    callback = DQfDCallback(n_steps=3)
    model.learn(200, callback=[DemoBufferCallback(), callback])
    buffer = model.replay_buffer
    assert isinstance(buffer, DemoReplayBuffer)
    rows, _, n_online = buffer.last_batch_indices  # type: ignore[misc]
    assert n_online == 48 and (rows[n_online:] >= buffer.buffer_size).all() and (rows[:n_online] < buffer.pos).all()
    loss = callback.extra_loss()
    # the margin term by hand on the batch's 16 demonstrations
    demo_rows = rows[n_online:] - buffer.buffer_size
    observations = th.as_tensor(buffer.demo_part("observations")[demo_rows])
    demo_actions = th.as_tensor(buffer.demo_part("actions")[demo_rows, 0])
    with th.no_grad():
        q = model.q_net(observations)
    expected_margin = (
        (q + 0.8 * (th.arange(2)[None] != demo_actions[:, None])).max(1).values - q[th.arange(16), demo_actions]
    ).mean()
    assert callback.last_losses["margin_loss"] == pytest.approx(expected_margin.item(), rel=1e-5)
    l2 = sum(float((p.detach() ** 2).sum()) for p in model.q_net.parameters())
    assert callback.last_losses["l2"] == pytest.approx(l2, rel=1e-5)
    total = callback.last_losses["n_step_loss"] + callback.last_losses["margin_loss"] + 1e-5 * l2
    assert loss.item() == pytest.approx(total, rel=1e-5)
    with pytest.raises(TypeError, match=r"DQfDCallback needs `replay_buffer_class: sb3_demos\.DemoReplayBuffer`"):
        DQN("MlpPolicy", "CartPole-v1", learning_starts=10).learn(20, callback=DQfDCallback())


def test_n_step_returns_of_demonstrations_stop_at_the_episode_end(cartpole_demos: DemoDataset) -> None:
    buffer = DemoReplayBuffer(100, gym.make("CartPole-v1").observation_space, spaces.Discrete(2), device="cpu",
                              demos=cartpole_demos, demo_ratio=1.0)  # fmt: skip
    buffer.load_demos()
    end = int(np.flatnonzero(cartpole_demos.truncated)[0])  # the first episode's last transition (a time limit)
    rows = buffer.buffer_size + np.array([end - 4, end - 1, end])
    samples = buffer.n_step_samples(rows, np.zeros(3, dtype=np.int64), 0, 3, 0.9)
    np.testing.assert_allclose(samples.rewards.numpy()[:, 0], [1 + 0.9 + 0.81, 1 + 0.9, 1.0], rtol=1e-6)
    np.testing.assert_allclose(samples.discounts.numpy()[:, 0], [0.9**3, 0.9**2, 0.9], rtol=1e-6)  # type: ignore[union-attr]
    assert samples.dones.numpy().sum() == 0  # a truncation bootstraps
    np.testing.assert_array_equal(samples.next_observations.numpy()[1:], cartpole_demos.next_observations[[end, end]])


def test_pretraining_imitates_and_is_not_repeated_when_training_continues(cartpole_demos: DemoDataset) -> None:
    model = dqn(cartpole_demos)
    callback = DQfDCallback(pretrain_steps=1500)
    model.learn(1, callback=[DemoBufferCallback(), callback])
    assert len(callback.pretrain_losses) == 1500
    assert np.mean(callback.pretrain_losses[-100:]) < 0.5 * np.mean(callback.pretrain_losses[:100])
    greedy = model.q_net(th.as_tensor(cartpole_demos.observations)).argmax(1).numpy()
    assert (greedy == cartpole_demos.actions).mean() > 0.85
    mean_return = cartpole_return(model)
    assert mean_return > 200  # the heuristic itself reaches 500; a random policy ~20
    weights = [p.detach().clone() for p in model.q_net.parameters()]
    callback.pretrain_losses = []
    model.learn(1, callback=[DemoBufferCallback(), callback], reset_num_timesteps=False)
    assert callback.pretrain_losses == []  # num_timesteps > 0: no second pre-training
    assert all(th.equal(a, b) for a, b in zip(weights, model.q_net.parameters(), strict=True))


def test_prioritized_dqfd_uses_dqns_td_errors(cartpole_demos: DemoDataset) -> None:
    model = dqn(cartpole_demos, demo_ratio=None, prioritized=True)
    model.learn(300, callback=[DemoBufferCallback(), DQfDCallback()])
    buffer = model.replay_buffer
    assert isinstance(buffer, DemoReplayBuffer) and buffer.priorities is not None
    batch = buffer.sample(32)
    with th.no_grad():
        next_q = model.q_net_target(batch.next_observations).max(1, keepdim=True).values
        expected = (
            batch.rewards
            + (1 - batch.dones) * model.gamma * next_q
            - model.q_net(batch.observations).gather(1, batch.actions.long())
        )
    np.testing.assert_allclose(td_errors(model, batch), expected.abs().squeeze(1).numpy(), rtol=1e-5)
    assert buffer.priorities.demo.min() > 0 and not np.allclose(buffer.priorities.demo, buffer.priorities.demo[0])


@pytest.mark.parametrize("algo", [DQN, PPO, A2C], ids=["DQN", "PPO", "A2C"])
def test_behaviour_cloning_of_discrete_policies_balances_the_pole(algo: type, cartpole_demos: DemoDataset) -> None:
    model = algo("MlpPolicy", gym.make("CartPole-v1"), seed=0)
    result = behaviour_clone(model, cartpole_demos, n_epochs=150, progress_bar=False, verbose=0)
    assert result.validation_losses[result.best_epoch] < result.validation_losses[0]
    mean_return = cartpole_return(model)
    assert mean_return > 400
    if algo is DQN:  # the target network is synced with the cloned Q-network
        assert all(th.equal(a, b) for a, b in zip(model.q_net.parameters(), model.q_net_target.parameters(), strict=True))


@pytest.mark.parametrize("space", [spaces.MultiDiscrete([3, 2]), spaces.MultiBinary(3)], ids=["MultiDiscrete", "MultiBinary"])
def test_ppo_clones_multi_discrete_and_multi_binary_actions(space: spaces.Space) -> None:
    rng = np.random.default_rng(0)
    n = 400
    observations = rng.normal(size=(n, 3)).astype(np.float32)
    if isinstance(space, spaces.MultiBinary):
        actions = (observations > 0).astype(np.int8)
    else:
        actions = np.stack([np.digitize(observations[:, 0], [-0.5, 0.5]), observations[:, 1] > 0], axis=1).astype(np.int64)
    ends = np.arange(n) % 20 == 19
    dataset = DemoDataset(observations=observations, actions=actions, rewards=np.zeros(n, np.float32),
                          next_observations=observations, terminated=np.zeros(n, bool), truncated=ends,
                          episode_ids=np.arange(n) // 20, metadata={})  # fmt: skip

    class Env(gym.Env):
        observation_space = spaces.Box(-np.inf, np.inf, (3,), np.float32)
        action_space = space

        def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
            return np.zeros(3, np.float32), {}

        def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
            return np.zeros(3, np.float32), 0.0, False, False, {}

    model = PPO("MlpPolicy", Env(), seed=0, n_steps=64, batch_size=64)
    behaviour_clone(model, dataset, n_epochs=100, learning_rate=3e-3, progress_bar=False, verbose=0)
    predicted, _ = model.predict(observations, deterministic=True)
    assert predicted.shape == actions.shape and (predicted == actions).mean() > 0.9


@pytest.mark.parametrize("algo", [DQN, PPO], ids=["DQN", "PPO"])
def test_dagger_with_discrete_actions(algo: type) -> None:
    model = algo("MlpPolicy", gym.make("CartPole-v1"), seed=0)
    result = dagger(model, CartPoleExpert(), n_rounds=1, n_episodes_per_round=2, bc_kwargs={"n_epochs": 30},
                    progress_bar=False, verbose=0)  # fmt: skip
    assert result.dataset.actions.dtype == np.int64 and result.dataset.actions.ndim == 1
    assert result.dataset.metadata["action_space"]["type"] == "Discrete" and result.dataset.n_episodes == 4
    labels = CartPoleExpert().predict(result.dataset.observations)[0]
    np.testing.assert_array_equal(result.dataset.actions, labels)  # the expert's labels, not the executed actions
    with pytest.raises(
        ValueError, match=r"`noise_std` \(--noise-std\) is Gaussian noise on Box actions; the model has Discrete\(2\)"
    ):
        dagger(model, CartPoleExpert(), noise_std=0.1)


@pytest.mark.integration
def test_the_dqfd_yaml_trains_saves_and_continues_with_the_demos_bitwise(repo: Path, tmp_path: Path) -> None:
    pytest.importorskip("Box2D")
    config = yaml.safe_load((repo / "hyperparams" / "dqn_dqfd.yml").read_text())
    entry = config["LunarLander-v3"]
    assert entry["callback"][1]["sb3_demos.DQfDCallback"]["pretrain_steps"] == 5000  # the shipped setting
    # the shipped entry, smaller: 3 demonstration episodes, 20 pre-training steps, verbose
    entry["replay_buffer_kwargs"]["demos"].update(n_episodes=3, path="demos/lunar_3.npz")
    entry["callback"][1]["sb3_demos.DQfDCallback"].update(pretrain_steps=20, verbose=1)
    conf = tmp_path / "dqn_dqfd_small.yml"
    conf.write_text(yaml.safe_dump(config))

    def train(n: int, *extra: str) -> str:
        args = ["-m", "rl_zoo3.train", "--algo", "dqn", "--env", "LunarLander-v3", "--conf-file", str(conf), "-n", str(n),
                "--seed", "1", "--eval-freq", "-1", "--save-replay-buffer", "--log-folder", "logs", *extra]  # fmt: skip
        return run(args, tmp_path).stdout

    first_out = train(300)
    assert "DQfD pre-training: 20 steps" in first_out
    demos = DemoDataset.load(tmp_path / "demos" / "lunar_3.npz")
    assert demos.actions.dtype == np.int64 and demos.metadata["expert"] == "gymnasium.envs.box2d.lunar_lander:heuristic"
    logs = tmp_path / "logs" / "dqn"
    with (logs / "LunarLander-v3_1" / "replay_buffer.pkl").open("rb") as file:
        first = pickle.load(file)
    assert first.n_demos == len(demos) and first.pos == 300
    np.testing.assert_array_equal(first.demo_part("actions")[:, 0], demos.actions)
    (tmp_path / "demos" / "lunar_3.npz").unlink()  # the pickled buffer must not need the file
    second_out = train(100, "-i", str(logs / "LunarLander-v3_1" / "LunarLander-v3.zip"))
    assert "DQfD pre-training" not in second_out  # continued runs are not pre-trained again
    with (logs / "LunarLander-v3_2" / "replay_buffer.pkl").open("rb") as file:
        second = pickle.load(file)
    assert second.pos == 400
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        np.testing.assert_array_equal(second.demo_part(name), first.demo_part(name))
    # the saved model loads without the demo file and carries on the update count
    first_model = DQN.load(logs / "LunarLander-v3_1" / "LunarLander-v3.zip")
    loaded = DQN.load(logs / "LunarLander-v3_2" / "LunarLander-v3.zip")
    assert loaded._n_updates == first_model._n_updates + 100  # train_freq 4, gradient_steps -1: one per env step
    action, _ = loaded.predict(gym.make("LunarLander-v3").reset(seed=0)[0], deterministic=True)
    assert 0 <= int(action) < 4


def test_sb3_demos_bc_and_dagger_with_algo_dqn(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from sb3_demos.cli import main as cli_main

    demos = tmp_path / "cartpole.npz"
    cli_main(["collect", "--env", "CartPole-v1", "--expert", "test_discrete_spaces:cartpole_expert", "--episodes", "3",
              "--output", str(demos), "--no-progress-bar"])  # fmt: skip
    assert "no success signal" in capsys.readouterr().out  # CartPole reports no is_success
    model_path = tmp_path / "bc_dqn.zip"
    cli_main(["bc", "--algo", "dqn", "--env", "CartPole-v1", "--demos", str(demos), "--output", str(model_path),
              "--epochs", "100", "--no-progress-bar"])  # fmt: skip
    assert "no entry for CartPole-v1" in capsys.readouterr().out  # dqn.yml has LunarLander-v3 only: SB3's defaults
    model = DQN.load(model_path)
    demo_data = DemoDataset.load(demos)
    greedy, _ = model.predict(demo_data.observations, deterministic=True)
    assert (greedy == demo_data.actions).mean() > 0.9  # the clone takes the demonstrated actions
    assert cartpole_return(model) > 200  # a random policy: about 20
    dagger_path = tmp_path / "dagger_dqn.zip"
    cli_main(["dagger", "--algo", "dqn", "--env", "CartPole-v1", "--expert", "test_discrete_spaces:cartpole_expert",
              "--rounds", "1", "--episodes-per-round", "2", "--epochs", "20", "--output", str(dagger_path),
              "--no-progress-bar"])  # fmt: skip
    assert "DAgger-trained dqn model" in capsys.readouterr().out and DQN.load(dagger_path).num_timesteps == 0


def test_dqfd_for_qrdqn_pretrains_on_the_quantiles_and_trains(cartpole_demos: DemoDataset) -> None:
    from sb3_contrib import QRDQN

    model = QRDQN("MlpPolicy", gym.make("CartPole-v1"), seed=0, learning_rate=1e-3, learning_starts=100, batch_size=64,
                  train_freq=4, target_update_interval=100, policy_kwargs={"net_arch": [64, 64], "n_quantiles": 10},
                  replay_buffer_class=DemoReplayBuffer,
                  replay_buffer_kwargs={"demos": cartpole_demos, "demo_ratio": None, "prioritized": True})  # fmt: skip
    callback = DQfDCallback(pretrain_steps=1500, n_steps=3)

    def agreement() -> float:
        greedy = model.quantile_net(th.as_tensor(cartpole_demos.observations)).mean(dim=1).argmax(1).numpy()
        return float((greedy == cartpole_demos.actions).mean())

    untrained = agreement()
    model.learn(1, callback=[DemoBufferCallback(), callback])
    assert agreement() > max(0.7, untrained + 0.15)  # the greedy action of the quantiles' mean follows the demos
    before = [p.detach().clone() for p in model.quantile_net.parameters()]
    model.learn(300, callback=[DemoBufferCallback(), callback], reset_num_timesteps=False)
    assert set(callback.last_losses) == {"margin_loss", "n_step_loss", "l2"} and callback.last_losses["n_step_loss"] > 0
    assert not all(th.equal(a, b) for a, b in zip(before, model.quantile_net.parameters(), strict=True))
    buffer = model.replay_buffer
    assert isinstance(buffer, DemoReplayBuffer) and buffer.priorities is not None and buffer.priorities.max_priority > 1.001
