"""IBRL: the selection against a hand computation, the target actor, cloning at training start, saving, errors."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import SAC, TD3
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import sb3_demos_envs  # noqa: F401
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset
from stable_baselines3.td3.policies import Actor

from sb3_demos.methods.ibrl import IBRLCallback, IBRLTD3Policy

ENV_ID = "ReacherPenaltyRandomSparse-v0"


@pytest.fixture(scope="module")
def demos() -> DemoDataset:
    return collect_demos(ENV_ID, n_episodes=5, noise_std=0.1, progress_bar=False, verbose=0)


def linear_model(seed: int = 0, **policy_kwargs: Any) -> TD3:
    """Actor ``tanh(W o + b)``, two critics ``Q_i = v_i . o + w_i . a`` (no hidden layers): easy to compute by hand."""
    return TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=seed, policy_kwargs={"net_arch": {"pi": [], "qf": []}, **policy_kwargs})


def numpy_act(obs: np.ndarray, module: th.nn.Module) -> np.ndarray:
    linear = module.mu[0]
    return np.tanh(obs @ linear.weight.detach().numpy().T + linear.bias.detach().numpy())


def numpy_q_min(obs: np.ndarray, actions: np.ndarray, critic: th.nn.Module) -> np.ndarray:
    values = []
    for q_net in critic.q_networks:
        weight, bias = q_net[0].weight.detach().numpy()[0], q_net[0].bias.detach().numpy()[0]
        values.append(np.concatenate([obs, actions], axis=1) @ weight + bias)
    return np.min(values, axis=0)


def numpy_selection(
    obs: np.ndarray, actor: th.nn.Module, il_actor: th.nn.Module, critic: th.nn.Module, margin: float = 0.0
) -> np.ndarray:
    rl, il = numpy_act(obs, actor), numpy_act(obs, il_actor)
    return np.where((numpy_q_min(obs, il, critic) + margin > numpy_q_min(obs, rl, critic))[:, None], il, rl)


def test_selection_matches_a_hand_computation(demos: DemoDataset) -> None:
    model = linear_model()
    policy = model.policy
    obs = demos.observations[:64]
    tensor = th.as_tensor(obs)
    with th.no_grad():
        np.testing.assert_array_equal(policy._predict(tensor).numpy(), policy.actor(tensor).numpy())  # off until ready
        plain_target = policy.actor_target(tensor).numpy()
    generator = th.Generator().manual_seed(1)
    state = {key: th.randn(value.shape, generator=generator) for key, value in policy.actor.state_dict().items()}
    policy.set_il_actor(state)
    with th.no_grad():
        chosen = policy._predict(tensor).numpy()
    expected = numpy_selection(obs, policy.actor, policy.il_actor, policy.critic)
    np.testing.assert_allclose(chosen, expected, rtol=0, atol=1e-6)
    il = np.tanh(obs @ state["mu.0.weight"].numpy().T + state["mu.0.bias"].numpy())
    wins = np.isclose(chosen, il, atol=1e-6).all(axis=1)
    assert 0 < wins.sum() < len(obs)  # both proposals win somewhere: the choice is per state
    assert policy.ibrl_counts["act"] == [int(wins.sum()), len(obs)]
    # the target actor selects with the target critics, on its own (target) weights
    with th.no_grad():
        target = policy.actor_target(tensor).numpy()
    np.testing.assert_allclose(
        target, numpy_selection(obs, policy.actor_target, policy.il_actor, policy.critic_target), atol=1e-6
    )
    assert not np.array_equal(target, plain_target)
    assert policy.ibrl_counts["target"][1] == len(obs)
    # the target actor is an Actor for SB3: same parameters and keys as the actor, so Polyak updates pair them
    assert [name for name, _ in policy.actor_target.named_parameters()] == [
        name for name, _ in policy.actor.named_parameters()
    ]
    policy.actor_target.load_state_dict(policy.actor.state_dict())


def test_the_reference_options_act_with_the_target_critics_and_smooth_only_the_rl_target_proposal(
    demos: DemoDataset, tmp_path: Path
) -> None:
    model = linear_model(act_with_target_critics=True, target_proposal_noise=0.3, target_proposal_noise_clip=0.2)
    policy = model.policy
    generator = th.Generator().manual_seed(1)
    policy.set_il_actor({key: th.randn(value.shape, generator=generator) for key, value in policy.actor.state_dict().items()})
    with th.no_grad():  # target critics unlike the online ones, so the two selections differ
        for parameter in policy.critic_target.parameters():
            parameter.copy_(th.randn(parameter.shape, generator=generator))
    obs = demos.observations[:64]
    tensor = th.as_tensor(obs)
    with th.no_grad():
        chosen = policy._predict(tensor).numpy()
    np.testing.assert_allclose(chosen, numpy_selection(obs, policy.actor, policy.il_actor, policy.critic_target), atol=1e-6)
    online = numpy_selection(obs, policy.actor, policy.il_actor, policy.critic)
    assert not np.allclose(chosen, online, atol=1e-6)  # the online critics would have chosen otherwise somewhere
    # the target: clipped noise on the target actor's proposal, then the selection; a winning IL action is as it is
    with th.no_grad():
        plain = policy.actor_target.mu(tensor)
        th.manual_seed(5)
        target = policy.actor_target(tensor).numpy()
        th.manual_seed(5)
        noisy = (plain + (th.randn(plain.shape) * 0.3).clamp(-0.2, 0.2)).clamp(-1, 1).numpy()
        il = policy.il_actor(tensor).numpy()
    q_min = [
        np.min([q.detach().numpy() for q in policy.critic_target(tensor, th.as_tensor(a))], axis=0)[:, 0] for a in (noisy, il)
    ]
    expected = np.where((q_min[1] > q_min[0])[:, None], il, noisy)
    np.testing.assert_allclose(target, expected, atol=1e-6)
    il_won = np.all(target == il, axis=1)
    assert 0 < il_won.sum() < len(obs)
    assert np.all(np.abs(target[~il_won] - plain.numpy()[~il_won]) <= 0.2 + 1e-6)
    assert not np.allclose(target[~il_won], plain.numpy()[~il_won])
    # saved with the model
    model.save(tmp_path / "reference.zip")
    loaded = TD3.load(tmp_path / "reference.zip").policy
    assert (loaded.act_with_target_critics, loaded.target_proposal_noise, loaded.target_proposal_noise_clip) == (
        True,
        0.3,
        0.2,
    )
    default = linear_model().policy  # the defaults keep SB3's places
    assert (default.act_with_target_critics, default.target_proposal_noise) == (False, 0.0)
    with pytest.raises(TypeError, match="act_with_target_critics must be a bool, got 'yes'"):
        linear_model(act_with_target_critics="yes")
    with pytest.raises(ValueError, match=r"`target_proposal_noise` must be a finite number >= 0, got -0\.1"):
        linear_model(target_proposal_noise=-0.1)
    with pytest.raises(ValueError, match="`target_proposal_noise_clip` must be a finite number >= 0, got nan"):
        linear_model(target_proposal_noise_clip=float("nan"))


def test_act_margin_hands_the_il_policy_the_states_where_the_rl_proposal_is_not_worth_it(
    demos: DemoDataset, tmp_path: Path
) -> None:
    obs = demos.observations[:256]
    tensor = th.as_tensor(obs)
    generator = th.Generator().manual_seed(1)
    plain = linear_model().policy
    plain.set_il_actor({key: th.randn(value.shape, generator=generator) for key, value in plain.actor.state_dict().items()})
    rl, il = numpy_act(obs, plain.actor), numpy_act(obs, plain.il_actor)
    gap = numpy_q_min(obs, rl, plain.critic) - numpy_q_min(obs, il, plain.critic)
    margin = float(np.median(gap[gap > 0]))  # half the states the RL proposal wins are within the margin
    model = linear_model(act_margin=margin)
    policy = model.policy
    policy.load_state_dict(plain.state_dict())
    with th.no_grad():
        chosen, chosen_plain = policy._predict(tensor).numpy(), plain._predict(tensor).numpy()
        target, target_plain = policy.actor_target(tensor).numpy(), plain.actor_target(tensor).numpy()
    np.testing.assert_allclose(chosen, numpy_selection(obs, policy.actor, policy.il_actor, policy.critic, margin), atol=1e-6)
    il_wins = np.isclose(chosen, il, atol=1e-6).all(axis=1)
    il_wins_plain = np.isclose(chosen_plain, il, atol=1e-6).all(axis=1)
    np.testing.assert_array_equal(il_wins, gap < margin)
    assert il_wins_plain.sum() < il_wins.sum() < len(obs)  # more states go to the IL policy, not all of them
    assert np.all(il_wins[il_wins_plain])  # and none of those it had already
    assert policy.ibrl_counts["act"] == [int(il_wins.sum()), len(obs)]
    np.testing.assert_array_equal(target, target_plain)  # the TD target's selection stays the plain one
    model.save(tmp_path / "margin.zip")
    assert TD3.load(tmp_path / "margin.zip").policy.act_margin == margin
    assert plain.act_margin == 0.0
    for bad in (-0.01, float("nan"), "0.1"):
        with pytest.raises(ValueError, match="`act_margin` must be a finite number >= 0"):
            linear_model(act_margin=bad)


def test_callback_clones_the_il_policy_and_restores_the_rl_actor(demos: DemoDataset, tmp_path: Path) -> None:
    model = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, learning_starts=100, policy_kwargs={"net_arch": [32, 32]})
    initial = {key: value.clone() for key, value in model.actor.state_dict().items()}
    model.learn(30, callback=IBRLCallback(demos=demos, n_epochs=20, verbose=0))  # no gradient step before 100
    policy = model.policy
    assert bool(policy.il_ready)
    for key, value in model.actor.state_dict().items():
        assert th.equal(value, initial[key]) and th.equal(policy.actor_target.state_dict()[key], initial[key])
    il = {key: value.clone() for key, value in policy.il_actor.state_dict().items()}
    assert any(not th.equal(il[key], initial[key]) for key in il)
    assert not any(p.requires_grad for p in policy.il_actor.parameters())
    model.learn(150, callback=IBRLCallback(demos=demos, n_epochs=20, verbose=0), reset_num_timesteps=False)  # trains
    assert all(th.equal(value, il[key]) for key, value in policy.il_actor.state_dict().items())  # frozen, not re-cloned
    assert any(not th.equal(value, initial[key]) for key, value in model.actor.state_dict().items())
    assert any(not th.equal(value, initial[key]) for key, value in policy.actor_target.state_dict().items())  # Polyak
    # saved with the model: a loaded model acts the same without the demonstrations
    model.save(tmp_path / "ibrl.zip")
    loaded = TD3.load(tmp_path / "ibrl.zip")
    assert isinstance(loaded.policy, IBRLTD3Policy) and bool(loaded.policy.il_ready)
    obs = demos.observations[:32]
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])
    # an IL policy from a saved model's actor
    fresh = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=1, learning_starts=100, policy_kwargs={"net_arch": [32, 32]})
    fresh.learn(5, callback=IBRLCallback(il_policy=str(tmp_path / "ibrl.zip"), verbose=0))
    assert all(th.equal(fresh.policy.il_actor.state_dict()[key], value) for key, value in model.actor.state_dict().items())


def test_il_warmup_acts_with_the_il_policy_until_learning_starts(demos: DemoDataset, tmp_path: Path) -> None:
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback

    env = DummyVecEnv([lambda: gym.make(ENV_ID)] * 2)
    model = TD3(IBRLTD3Policy, env, seed=0, learning_starts=60, policy_kwargs={"net_arch": [32, 32]})
    callback = IBRLCallback(demos=demos, n_epochs=20, warmup="il", verbose=0)
    saves = CheckpointCallback(save_freq=10, save_path=str(tmp_path), name_prefix="warm")  # every 20 steps, mid-warm-up
    model.learn(100, callback=CallbackList([callback, saves]))
    assert type(model) is TD3  # the warm-up class is gone after learning_starts
    buffer = model.replay_buffer
    warm = 60 // 2  # rows (one per 2 envs) written before learning_starts
    obs = th.as_tensor(buffer.observations[:warm].reshape(-1, buffer.obs_shape[0]))
    with th.no_grad():
        il = model.policy.il_actor(obs).numpy()
    actions = buffer.actions[:warm].reshape(len(il), -1)
    np.testing.assert_allclose(actions, il, rtol=0, atol=1e-6)  # the IL policy's own actions, no noise (batch-size rounding)
    later = buffer.actions[warm : buffer.pos].reshape(-1, actions.shape[1])
    later_obs = th.as_tensor(buffer.observations[warm : buffer.pos].reshape(len(later), -1))
    with th.no_grad():
        assert not np.allclose(later, model.policy.il_actor(later_obs).numpy())  # then TD3's own exploration
    # a checkpoint saved during the warm-up is a plain TD3 model
    loaded = TD3.load(tmp_path / "warm_40_steps.zip")
    assert type(loaded) is TD3 and "_sample_action" not in vars(loaded)
    # the default keeps SB3's uniform warm-up
    plain = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, learning_starts=60, policy_kwargs={"net_arch": [32, 32]})
    plain.learn(30, callback=IBRLCallback(demos=demos, n_epochs=20, verbose=0))
    random_obs = th.as_tensor(plain.replay_buffer.observations[:30, 0])
    with th.no_grad():
        il_random = plain.policy.il_actor(random_obs).numpy()
    assert not np.allclose(plain.replay_buffer.actions[:30, 0], il_random, atol=0.05)
    with pytest.raises(ValueError, match="warmup must be 'random' or 'il', got 'bc'"):
        IBRLCallback(demos=demos, warmup="bc")


def test_il_noise_false_explores_with_the_rl_proposal_and_executes_a_winning_il_action_as_it_is(
    demos: DemoDataset,
) -> None:
    from stable_baselines3.common.noise import NormalActionNoise

    def run(il_noise: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # gradient_steps=0: nothing trains, so the stored actions can be checked against the fixed networks afterwards
        noise = NormalActionNoise(np.zeros(3), 0.1 * np.ones(3))
        model = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, learning_starts=20, gradient_steps=0, action_noise=noise)
        model.learn(220, callback=IBRLCallback(demos=demos, n_epochs=20, il_noise=il_noise, verbose=0))
        assert type(model) is TD3  # the acting class is gone after training
        obs = th.as_tensor(model.replay_buffer.observations[20:220, 0])
        with th.no_grad():
            il, rl = model.policy.il_actor(obs).numpy(), model.policy.actor(obs).numpy()
        return model.replay_buffer.actions[20:220, 0], il, rl

    actions, il, rl = run(il_noise=False)
    il_won = np.all(np.abs(actions - il) < 1e-6, axis=1)
    assert 10 < il_won.sum() < 190  # both proposals win some states
    assert not np.any(np.all(np.abs(actions[~il_won] - rl[~il_won]) < 1e-6, axis=1))  # the RL proposal has its noise
    # the default (SB3's place): the noise is on the chosen action, so no stored action is the IL policy's own
    actions, il, _ = run(il_noise=True)
    assert not np.any(np.all(np.abs(actions - il) < 1e-6, axis=1))
    with pytest.raises(TypeError, match="il_noise must be a bool, got 'no'"):
        IBRLCallback(demos=demos, il_noise="no")  # type: ignore[arg-type]


def test_logged_fractions(demos: DemoDataset) -> None:
    model = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, learning_starts=10, policy_kwargs={"net_arch": [32]})
    callback = IBRLCallback(demos=demos, n_epochs=5, verbose=0)
    model.learn(40, callback=callback)
    model.policy.ibrl_counts["act"] = [3, 4]
    model.policy.ibrl_counts["target"] = [1, 8]
    callback._on_rollout_end()
    assert model.logger.name_to_value["train/ibrl_act_il"] == 0.75
    assert model.logger.name_to_value["train/ibrl_target_il"] == 0.125
    assert model.policy.ibrl_counts == {"act": [0, 0], "target": [0, 0]}


def test_errors_name_the_problem(demos: DemoDataset, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="exactly one of `demos` and `il_policy`"):
        IBRLCallback()
    with pytest.raises(ValueError, match="exactly one of"):
        IBRLCallback(demos=demos, il_policy="x.zip")
    with pytest.raises(ValueError, match=r"behaviour-cloning arguments \['n_epochs'\] given with `il_policy`"):
        IBRLCallback(il_policy="x.zip", n_epochs=3)
    plain = TD3("MlpPolicy", gym.make(ENV_ID), seed=0)
    with pytest.raises(TypeError, match=r"needs policy: sb3_demos\.IBRLTD3Policy"):
        plain.learn(1, callback=IBRLCallback(demos=demos))
    small = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, policy_kwargs={"net_arch": [8]})
    small.save(tmp_path / "small.zip")
    other = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, policy_kwargs={"net_arch": [32]})
    with pytest.raises(ValueError, match="do not fit this policy's actor"):
        other.learn(1, callback=IBRLCallback(il_policy=str(tmp_path / "small.zip")))
    SAC("MlpPolicy", gym.make(ENV_ID), seed=0).save(tmp_path / "sac.zip")
    with pytest.raises(TypeError, match="not a TD3/DDPG model"):
        other.learn(1, callback=IBRLCallback(il_policy=str(tmp_path / "sac.zip")))


@pytest.mark.integration
def test_td3_ibrl_yaml_with_rl_zoo3(repo: Path, seeded_cwd: Path) -> None:
    from test_zoo_integration import run

    env_id = "ReacherPenaltySparse-v0"
    result = run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", env_id, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / "td3_ibrl.yml"), "-n", "200", "--seed", "1",
         "--eval-freq", "-1", "--log-folder", "logs"],
        seeded_cwd,
    )  # fmt: skip
    assert "IBRL: IL policy cloned from the demonstrations" in result.stdout
    assert "ibrl_target_il" in result.stdout
    model = TD3.load(seeded_cwd / "logs" / "td3" / f"{env_id}_1" / f"{env_id}.zip")
    assert isinstance(model.policy, IBRLTD3Policy) and bool(model.policy.il_ready)
    # the cloned IL policy alone solves the fixed-target task (1000 demos): the saved model carries it
    env = gym.make(env_id)
    obs, _ = env.reset(seed=0)
    with th.no_grad():
        for _ in range(21):
            action = model.policy.il_actor(th.as_tensor(obs[None])).numpy()[0]
            obs, _, _, _, info = env.step(action)
    assert info["is_success"], info["distance"]


def normalise(raw: np.ndarray, rms: RunningMeanStd, epsilon: float = 1e-8, clip: float = 10.0) -> np.ndarray:
    return np.clip((raw - rms.mean) / np.sqrt(rms.var + epsilon), -clip, clip).astype(np.float32)


def test_il_policy_keeps_the_statistics_it_was_cloned_with(demos: DemoDataset, tmp_path: Path) -> None:
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID)]), norm_reward=False)
    model = TD3(IBRLTD3Policy, venv, seed=0, learning_starts=50, policy_kwargs={"net_arch": [32, 32]})
    model.learn(0, callback=IBRLCallback(demos=demos, n_epochs=20, verbose=0))  # clones at training start, no step
    frozen = copy.deepcopy(venv.obs_rms)
    raw = demos.observations.astype(np.float32)
    policy = model.policy
    with th.no_grad():
        expected = policy.il_actor(th.as_tensor(normalise(raw, frozen))).numpy()
    model.learn(300, callback=IBRLCallback(demos=demos, n_epochs=20, verbose=0), reset_num_timesteps=False)
    assert np.abs(venv.obs_rms.mean - frozen.mean).max() > 0.1  # the running statistics moved
    current = venv.normalize_obs(raw)
    assert (np.abs(current) < 10).all()  # nothing clipped: the raw units are recoverable
    with th.no_grad():
        seen = policy.il_actions(th.as_tensor(current)).numpy()
        drifted = policy.il_actor(th.as_tensor(current)).numpy()  # what the IL policy saw before the fix
    np.testing.assert_allclose(seen, expected, atol=1e-5)
    assert np.abs(drifted - expected).max() > 1e-2
    # saved with the model: a loaded policy maps the same way
    model.save(tmp_path / "ibrl.zip")
    loaded = TD3.load(tmp_path / "ibrl.zip")
    with th.no_grad():
        np.testing.assert_array_equal(loaded.policy.il_actions(th.as_tensor(current)).numpy(), seen)


def test_il_policy_from_a_model_uses_that_models_normalisation(demos: DemoDataset, tmp_path: Path) -> None:
    from sb3_demos.data.experts import ModelExpert

    teacher_env = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID)]), norm_reward=False)
    teacher = TD3("MlpPolicy", teacher_env, seed=0, learning_starts=100, policy_kwargs={"net_arch": [32, 32]})
    teacher.learn(200)
    teacher.save(tmp_path / "teacher.zip")
    teacher_env.save(str(tmp_path / "vecnormalize.pkl"))
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID)]), norm_reward=False)
    model = TD3(IBRLTD3Policy, venv, seed=1, learning_starts=300, policy_kwargs={"net_arch": [32, 32]})
    model.learn(250, callback=IBRLCallback(il_policy=str(tmp_path / "teacher.zip"), verbose=0))
    raw = demos.observations.astype(np.float32)
    current = venv.normalize_obs(raw)
    rows = (np.abs(current) < 10).all(axis=1)
    assert rows.sum() > 20
    expert = ModelExpert.load(tmp_path / "teacher.zip", gym.make(ENV_ID))
    assert expert.vec_normalize is not None
    with th.no_grad():
        seen = model.policy.il_actions(th.as_tensor(current[rows])).numpy()
    np.testing.assert_allclose(seen, expert.predict(raw[rows], deterministic=True)[0], atol=1e-5)


def test_a_policy_state_without_the_normalisation_buffers_loads(demos: DemoDataset) -> None:
    """Models saved by sb3-demos 0.1.0 have no observation statistics: they load, and their IL policy sees raw inputs."""
    model = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, policy_kwargs={"net_arch": [16]})
    state = {k: v for k, v in model.policy.state_dict().items() if k not in IBRLTD3Policy.NORMALISATION_KEYS}
    fresh = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=1, policy_kwargs={"net_arch": [16]})
    fresh.policy.load_state_dict(state)  # strict, as SB3's set_parameters loads
    obs = th.as_tensor(demos.observations[:8])
    assert th.equal(fresh.policy.il_observations(obs), obs)
    with pytest.raises(RuntimeError, match="Missing key"):
        fresh.policy.load_state_dict({k: v for k, v in state.items() if k != "il_ready"})  # other keys stay required


def test_actor_dropout_trains_the_actors_with_dropout_and_acts_without(demos: DemoDataset, tmp_path: Path) -> None:
    kwargs = {"net_arch": [32, 32], "actor_dropout": 0.5}
    model = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, learning_starts=100, policy_kwargs=kwargs)
    policy = model.policy
    plain = TD3("MlpPolicy", gym.make(ENV_ID), seed=0, policy_kwargs={"net_arch": [32, 32]})
    for actor in (policy.actor, policy.actor_target, policy.il_actor):
        dropouts = [module for module in actor.modules() if isinstance(module, th.nn.Dropout)]
        assert [module.p for module in dropouts] == [0.5, 0.5]  # after each hidden layer, not after the output
        assert list(actor.state_dict()) == list(plain.actor.state_dict())  # SB3's Actor's keys
    obs = th.as_tensor(demos.observations[:64])
    reference = copy.deepcopy(plain.actor)  # no dropout, the same weights
    reference.load_state_dict(policy.actor.state_dict())
    reference.set_training_mode(False)
    policy.set_training_mode(True)
    assert policy.actor.training and not policy.actor_target.training and not policy.il_actor.training
    with th.no_grad():
        th.manual_seed(0)
        first, second = policy.actor(obs), policy.actor(obs)
        assert not th.allclose(first, second)  # dropout on in training mode
        assert th.allclose(policy.actor_target(obs), reference(obs))  # the target actor never drops
    policy.set_training_mode(False)
    with th.no_grad():
        assert th.allclose(policy.actor(obs), reference(obs))
    np.testing.assert_allclose(model.predict(obs.numpy(), deterministic=True)[0], reference(obs).detach().numpy(), atol=1e-6)
    # trains with IBRL, saved with the model, and takes an IL policy from a model without dropout
    model.learn(150, callback=IBRLCallback(demos=demos, n_epochs=20, verbose=0))
    model.save(tmp_path / "dropout.zip")
    loaded = TD3.load(tmp_path / "dropout.zip")
    assert loaded.policy.actor_dropout == 0.5
    batch = obs.numpy()
    np.testing.assert_array_equal(loaded.predict(batch, deterministic=True)[0], model.predict(batch, deterministic=True)[0])
    plain.save(tmp_path / "plain.zip")
    fresh = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=1, learning_starts=100, policy_kwargs=kwargs)
    fresh.learn(5, callback=IBRLCallback(il_policy=str(tmp_path / "plain.zip"), verbose=0))
    assert all(th.equal(fresh.policy.il_actor.state_dict()[key], value) for key, value in plain.actor.state_dict().items())
    assert linear_model().policy.actor_dropout == 0.0 and not any(
        isinstance(module, th.nn.Dropout) for module in linear_model().policy.modules()
    )
    with pytest.raises(ValueError, match=r"`actor_dropout` must be < 1 \(a probability\), got 1\.0"):
        linear_model(actor_dropout=1.0)
    with pytest.raises(ValueError, match="`actor_dropout` must be a finite number >= 0, got True"):
        linear_model(actor_dropout=True)


def test_rlpd_critics_layer_norm_and_one_target_subset_for_both_proposals(demos: DemoDataset, tmp_path: Path) -> None:
    kwargs = {"net_arch": [16, 16], "critic_layer_norm": True, "n_critics": 4, "n_target_critics": 2}
    model = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, learning_starts=50, policy_kwargs=kwargs)
    policy = model.policy
    for critic in (policy.critic, policy.critic_target):
        assert len(critic.q_networks) == 4
        assert all(sum(isinstance(layer, th.nn.LayerNorm) for layer in q_net) == 2 for q_net in critic.q_networks)
    assert policy.critic.target_subset is None and policy.critic_target.target_subset == 2
    plain = TD3(IBRLTD3Policy, gym.make(ENV_ID), seed=0, policy_kwargs={"net_arch": [16, 16]}).policy
    assert not any(isinstance(layer, th.nn.LayerNorm) for layer in plain.critic.modules())  # default: TD3's critics
    assert type(plain.critic).__name__ == "ContinuousCritic"
    # the target's selection compares both proposals on the same random pair of target critics
    generator = th.Generator().manual_seed(1)
    policy.set_il_actor({key: th.randn(value.shape, generator=generator) for key, value in policy.actor.state_dict().items()})
    obs = th.as_tensor(demos.observations)
    n = len(obs)
    with th.no_grad():
        rl, il = Actor.forward(policy.actor_target, obs), policy.il_actions(obs)
        inputs = th.cat([th.cat([obs, obs]), th.cat([rl, il])], dim=1)
        q_all = th.cat([q_net(inputs) for q_net in policy.critic_target.q_networks], dim=1)
    wins = []
    for seed in range(10):
        th.manual_seed(seed)
        with th.no_grad():
            chosen = policy.actor_target(obs)
        th.manual_seed(seed)
        q_min = q_all[:, th.randperm(4)[:2]].min(dim=1).values
        il_wins = q_min[n:] > q_min[:n]
        wins.append(int(il_wins.sum()))
        np.testing.assert_allclose(chosen.numpy(), th.where(il_wins[:, None], il, rl).numpy(), rtol=0, atol=1e-6)
    assert 0 < sum(wins) < 10 * n and len(set(wins)) > 1  # both proposals win, and the random pair matters
    model.learn(80, callback=IBRLCallback(demos=demos, n_epochs=5, verbose=0))  # trains through TD3's update
    model.save(tmp_path / "ln.zip")
    loaded = TD3.load(tmp_path / "ln.zip")
    assert loaded.policy.critic_layer_norm and loaded.policy.critic_target.target_subset == 2
    np.testing.assert_array_equal(
        loaded.predict(demos.observations[:32], deterministic=True)[0],
        model.predict(demos.observations[:32], deterministic=True)[0],
    )
    with pytest.raises(TypeError, match="critic_layer_norm"):
        TD3(IBRLTD3Policy, gym.make(ENV_ID), policy_kwargs={"critic_layer_norm": 1})
    with pytest.raises(ValueError, match="n_target_critics"):
        TD3(IBRLTD3Policy, gym.make(ENV_ID), policy_kwargs={"n_critics": 2, "n_target_critics": 3})
