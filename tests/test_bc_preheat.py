from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import DDPG, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import sb3_demos_envs  # noqa: F401
from sb3_demos.methods.actor_critic import actor_parameters, critic_parameters
from sb3_demos.methods.bc import BCCallback, behaviour_clone
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset
from sb3_demos.methods.learning_rates import ActorLearningRateCallback
from sb3_demos.policies.noise_base import NoiseBaseActorCriticPolicy
from sb3_demos.methods.preheat import PreheatCallback

ENV_ID = "ReacherPenaltySparse-v0"
SMALL = {"net_arch": [64, 64]}


@pytest.fixture(scope="module")
def demos() -> DemoDataset:
    return collect_demos(ENV_ID, n_episodes=30, noise_std=0.1, seed=0, progress_bar=False, verbose=0)


def make(algo: type[BaseAlgorithm], **kwargs) -> BaseAlgorithm:  # type: ignore[no-untyped-def]
    env = gym.make(ENV_ID)
    if algo is PPO:
        return PPO("MlpPolicy", env, seed=0, n_steps=64, batch_size=32, n_epochs=2, policy_kwargs=dict(SMALL), **kwargs)
    extra = {"action_noise": NormalActionNoise(np.zeros(3), np.full(3, 0.1))} if algo in (TD3, DDPG) else {}
    return algo("MlpPolicy", env, seed=0, learning_starts=0, batch_size=64, policy_kwargs=dict(SMALL), **extra, **kwargs)


def success_rate(model: BaseAlgorithm, n: int = 2) -> float:
    env = Monitor(gym.make(ENV_ID))
    successes: list[bool] = []
    evaluate_policy(
        model,
        env,
        n_eval_episodes=n,
        callback=lambda local, _: successes.append(local["info"]["is_success"]) if local["done"] else None,
    )
    return float(np.mean(successes))


@pytest.mark.parametrize("algo", [TD3, DDPG, SAC, PPO])
def test_bc_reaches_the_expert(algo: type[BaseAlgorithm], demos: DemoDataset) -> None:
    model = make(algo)
    assert success_rate(model) == 0.0
    result = behaviour_clone(model, demos, n_epochs=60, progress_bar=False, verbose=0)
    assert result.validation_losses[result.best_epoch] < 0.03  # demo noise alone gives an MSE of 0.01
    assert result.n_validation == 3 * 21 and result.n_train == 27 * 21
    assert success_rate(model) == 1.0
    if isinstance(model, TD3):
        for a, b in zip(model.actor.parameters(), model.actor_target.parameters(), strict=True):
            assert th.equal(a, b)


def test_bc_keeps_the_best_epoch_and_stops_early(demos: DemoDataset) -> None:
    model = make(TD3)
    result = behaviour_clone(model, demos, n_epochs=500, patience=3, learning_rate=3e-3, progress_bar=False, verbose=0)
    assert len(result.train_losses) < 500
    assert len(result.train_losses) - 1 - result.best_epoch == 3
    assert result.validation_losses[result.best_epoch] == min(result.validation_losses)


def test_bc_without_a_split_keeps_weights_whose_training_loss_is_the_one_reported(demos: DemoDataset) -> None:
    from sb3_demos.methods.bc import clone_loss

    # 2 episodes, 42 transitions: one minibatch per epoch, as with 3 Meta-World demonstrations
    episodes = DemoDataset(**{**demos.__dict__, **_first_episodes(demos, 2)})
    model = make(TD3)
    obs = th.as_tensor(episodes.observations)
    targets = th.as_tensor(model.policy.scale_action(episodes.actions).astype(np.float32))

    def loss() -> float:
        with th.no_grad():
            return clone_loss(model, obs, targets).item()

    first = behaviour_clone(model, episodes, n_epochs=300, validation_fraction=0.0, progress_bar=False, verbose=0)
    assert loss() == pytest.approx(first.validation_losses[first.best_epoch], rel=1e-5)
    # cloning an already cloned actor again (a fresh Adam's first steps kick it) never hands back a worse fit: the
    # epoch kept was scored by its mean loss before its step, while its weights after the step were kept
    fitted = loss()
    second = behaviour_clone(model, episodes, n_epochs=30, validation_fraction=0.0, progress_bar=False, verbose=0)
    assert loss() == pytest.approx(min(second.validation_losses), rel=1e-5)
    assert loss() < 2 * fitted


def test_bc_uses_and_initialises_vec_normalize(demos: DemoDataset) -> None:
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID)]), norm_reward=False)
    model = TD3("MlpPolicy", venv, seed=0, learning_starts=0, policy_kwargs=dict(SMALL))
    behaviour_clone(model, demos, n_epochs=60, progress_bar=False, verbose=0)
    np.testing.assert_allclose(venv.obs_rms.mean, demos.observations.mean(axis=0), atol=0.05)
    obs = demos.observations[:50]
    normalised = th.as_tensor(venv.normalize_obs(obs))
    with th.no_grad():
        on_normalised = model.actor(normalised).numpy()
        on_raw = model.actor(th.as_tensor(obs)).numpy()
    error_normalised = np.mean((on_normalised - demos.actions[:50]) ** 2)
    assert error_normalised < 0.03 < np.mean((on_raw - demos.actions[:50]) ** 2)


def test_bc_rejects_mismatched_demos(demos: DemoDataset) -> None:
    five_joints = TD3("MlpPolicy", gym.make(ENV_ID, link_lengths=(200, 140, 100, 80, 60)), learning_starts=0)
    with pytest.raises(ValueError, match="observations have shape"):
        behaviour_clone(five_joints, demos, progress_bar=False)
    with pytest.raises(ValueError, match="validation_fraction"):
        behaviour_clone(make(TD3), demos, validation_fraction=1.0)


def _snapshot(params: list[th.nn.Parameter]) -> list[th.Tensor]:
    return [p.detach().clone() for p in params]


@pytest.mark.parametrize("algo", [TD3, DDPG, SAC, PPO])
def test_preheat_freezes_the_actor_bitwise_while_the_critic_trains(algo: type[BaseAlgorithm]) -> None:
    model = make(algo)
    actor, critic = _snapshot(actor_parameters(model)), _snapshot(critic_parameters(model))
    ent_coef = model.log_ent_coef.detach().clone() if isinstance(model, SAC) else None
    preheat = PreheatCallback(n_steps=128)
    model.learn(128, callback=preheat)
    assert all(th.equal(a, b) for a, b in zip(actor, actor_parameters(model), strict=True))
    assert not all(th.equal(a, b) for a, b in zip(critic, critic_parameters(model), strict=True))
    if ent_coef is not None:
        assert th.equal(ent_coef, model.log_ent_coef)
    assert preheat.active and preheat.end_step is None  # the train() after step 128 was still frozen
    # one more rollout: released, the actor trains
    steps = 64 if algo is PPO else 2  # TD3 updates its actor every policy_delay=2 gradient steps
    model.learn(steps, callback=preheat, reset_num_timesteps=False)
    assert not preheat.active and preheat.end_step == 128
    assert not all(th.equal(a, b) for a, b in zip(actor, actor_parameters(model), strict=True))


def test_preheat_scales_the_noise_and_restores_it() -> None:
    model = make(TD3)
    seen: list[float] = []

    class Spy(PreheatCallback):
        def _on_step(self) -> bool:
            seen.append(float(self.model.action_noise._sigma[0]))  # the noise of the step just taken
            return super()._on_step()

    model.learn(40, callback=Spy(n_steps=20, noise_scale=5.0))
    assert seen[:20] == pytest.approx([0.5] * 20)
    assert seen[20:] == pytest.approx([0.1] * 20)


def test_preheat_noise_base_of_ppo() -> None:
    model = PPO(NoiseBaseActorCriticPolicy, gym.make(ENV_ID), n_steps=64, batch_size=32, policy_kwargs={"noise_base": 0.2})
    values: list[float] = []

    class Spy(PreheatCallback):
        def _on_step(self) -> bool:
            values.append(self.model.policy.noise_base)
            return super()._on_step()

    model.learn(128, callback=Spy(n_steps=64, noise_scale=2.0))
    assert values[0] == pytest.approx(0.4) and values[-1] == pytest.approx(0.2)


def test_preheat_stops_on_plateau() -> None:
    model = make(TD3)
    preheat = PreheatCallback(n_steps=10_000, stop_on_plateau=True, plateau_window=10, plateau_tolerance=0.5)
    model.learn(300, callback=preheat)
    assert preheat.end_step is not None and preheat.end_step < 300


def test_preheat_demands_learning_starts_zero_and_valid_noise() -> None:
    td3 = TD3("MlpPolicy", gym.make(ENV_ID), learning_starts=100)
    with pytest.raises(ValueError, match="learning_starts=0"):
        td3.learn(10, callback=PreheatCallback())
    sac = SAC("MlpPolicy", gym.make(ENV_ID), learning_starts=0)
    with pytest.raises(ValueError, match="noise_scale"):
        sac.learn(10, callback=PreheatCallback(noise_scale=5.0))
    with pytest.raises(ValueError, match="n_steps"):
        PreheatCallback(n_steps=-1)


@pytest.mark.parametrize("algo", [TD3, DDPG, SAC])
def test_actor_learning_rate_survives_sb3_reset(algo: type[BaseAlgorithm]) -> None:
    model = make(algo, learning_rate=1e-3)
    rates: dict[str, list[float]] = {"actor": [], "critic": []}
    model.actor.optimizer.register_step_pre_hook(lambda o, a, k: None)  # a hook of the user's stays working
    model.actor.optimizer.register_step_post_hook(lambda o, a, k: rates["actor"].append(o.param_groups[0]["lr"]))
    model.critic.optimizer.register_step_post_hook(lambda o, a, k: rates["critic"].append(o.param_groups[0]["lr"]))
    model.learn(50, callback=ActorLearningRateCallback(1e-4))
    assert rates["actor"] and set(rates["actor"]) == {1e-4}
    assert set(rates["critic"]) == {1e-3}
    for rate in (0.0, -1e-4, float("nan"), float("inf"), True):
        with pytest.raises(ValueError, match=r"`learning_rate` must be a finite number > 0, got"):
            ActorLearningRateCallback(rate)
    with pytest.raises(TypeError, match="DDPG, TD3, SAC and TQC"):
        PPO("MlpPolicy", gym.make(ENV_ID), n_steps=64).learn(64, callback=ActorLearningRateCallback(1e-4))


def test_bc_callback_runs_once_at_training_start(demos: DemoDataset, tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = demos.save(tmp_path / "d.npz")
    model = make(TD3)
    callback = BCCallback(str(path), n_epochs=40, progress_bar=False, verbose=0)
    model.learn(1, callback=[callback, PreheatCallback(n_steps=1)])
    assert callback.result is not None and success_rate(model) == 1.0


def test_noise_base_policy_std_and_save_load(tmp_path) -> None:  # type: ignore[no-untyped-def]
    model = PPO(
        NoiseBaseActorCriticPolicy, gym.make(ENV_ID), n_steps=64, policy_kwargs={"noise_base": 0.3, "log_std_init": -2.0}
    )
    obs = th.zeros(1, 16)
    std = model.policy.get_distribution(obs).distribution.stddev
    np.testing.assert_allclose(std.detach().numpy(), 0.3 + np.exp(-2.0), rtol=1e-6)
    model.save(tmp_path / "ppo.zip")
    loaded = PPO.load(tmp_path / "ppo.zip")
    assert isinstance(loaded.policy, NoiseBaseActorCriticPolicy) and loaded.policy.noise_base == 0.3
    with pytest.raises(ValueError, match="noise_base"):
        PPO(NoiseBaseActorCriticPolicy, gym.make(ENV_ID), policy_kwargs={"noise_base": -1.0})


def test_actor_learning_rate_warmup() -> None:
    model = make(TD3, learning_rate=1e-3)
    rates: list[tuple[int, float]] = []
    model.actor.optimizer.register_step_post_hook(lambda o, a, k: rates.append((model.num_timesteps, o.param_groups[0]["lr"])))
    model.learn(60, callback=ActorLearningRateCallback(1e-4, warmup_steps=20, warmup_start=20))
    for step, rate in rates:
        assert rate == pytest.approx(1e-4 * min(1.0, max(0.0, (step - 20) / 20)))
    assert rates[0][1] == 0.0 and rates[-1][1] == pytest.approx(1e-4)
    with pytest.raises(ValueError, match="warmup_steps"):
        ActorLearningRateCallback(1e-4, warmup_steps=-1)


def test_ppo_preheat_clips_value_gradients_only_and_keeps_one_noise_per_rollout(monkeypatch: pytest.MonkeyPatch) -> None:
    model = PPO(
        NoiseBaseActorCriticPolicy, gym.make(ENV_ID), seed=0, n_steps=64, batch_size=32, n_epochs=2,
        max_grad_norm=0.5, policy_kwargs={"noise_base": 0.2, **SMALL},
    )  # fmt: skip
    actor = actor_parameters(model)
    clipped_with_actor_gradients: list[bool] = []
    noise_at_train: list[float] = []
    clip = th.nn.utils.clip_grad_norm_

    def spy_clip(parameters, max_norm, *args, **kwargs):  # type: ignore[no-untyped-def]
        parameters = list(parameters)
        clipped_with_actor_gradients.append(any(p.grad is not None for p in actor))
        return clip(parameters, max_norm, *args, **kwargs)

    monkeypatch.setattr(th.nn.utils, "clip_grad_norm_", spy_clip)
    train = model.train

    def spy_train() -> None:
        noise_at_train.append(model.policy.noise_base)
        train()

    monkeypatch.setattr(model, "train", spy_train)
    rollout_noise: list[set[float]] = []

    class Spy(PreheatCallback):
        def _on_rollout_start(self) -> None:
            super()._on_rollout_start()
            rollout_noise.append(set())

        def _on_step(self) -> bool:
            rollout_noise[-1].add(self.model.policy.noise_base)
            return super()._on_step()

    preheat = Spy(n_steps=100, noise_scale=2.0)  # 100 is not a rollout boundary: pre-heats 128 steps
    model.learn(256, callback=preheat)
    n_updates_per_train = 2 * 64 // 32
    assert clipped_with_actor_gradients[: 2 * n_updates_per_train] == [False] * (2 * n_updates_per_train)
    assert all(clipped_with_actor_gradients[2 * n_updates_per_train :])  # released: the actor trains
    assert [sorted(noise) for noise in rollout_noise] == [[0.4], [0.4], [0.2], [0.2]]
    assert noise_at_train == pytest.approx([0.4, 0.4, 0.2, 0.2])  # each rollout trained with its own noise
    assert preheat.end_step == 128 and all(p.requires_grad for p in actor)


def test_bc_errors_name_the_problem(demos: DemoDataset, monkeypatch: pytest.MonkeyPatch) -> None:
    model = make(TD3)
    two_episodes = DemoDataset(**{**demos.__dict__, **_first_episodes(demos, 2)})
    with pytest.raises(ValueError, match=r"no training transitions: validation_fraction=0\.9 holds out all 2 episodes"):
        behaviour_clone(model, two_episodes, validation_fraction=0.9, progress_bar=False)
    before = _snapshot(actor_parameters(model))
    mse = th.nn.functional.mse_loss
    monkeypatch.setattr(th.nn.functional, "mse_loss", lambda a, b: mse(a, b) * float("nan"))
    with pytest.raises(ValueError, match="behaviour cloning diverged: training loss nan in epoch 0"):
        behaviour_clone(model, demos, progress_bar=False)
    monkeypatch.undo()
    assert all(th.equal(a, b) for a, b in zip(before, actor_parameters(model), strict=True))
    from sb3_demos.data.collection import collect_demos as collect

    goal = collect("ReacherPenaltyGoal-v0", n_episodes=1, progress_bar=False, verbose=0)
    with pytest.raises(ValueError, match="Dict observations, the env has Box"):
        behaviour_clone(model, goal, progress_bar=False)


def _first_episodes(demos: DemoDataset, n: int) -> dict:
    rows = demos.episode_ids < n
    return {
        "observations": demos.observations[rows],  # type: ignore[index]
        "next_observations": demos.next_observations[rows],  # type: ignore[index]
        **{name: getattr(demos, name)[rows] for name in ("actions", "rewards", "terminated", "truncated", "episode_ids")},
    }


def test_progress_bars_only_on_a_terminal(demos: DemoDataset, capsys: pytest.CaptureFixture[str]) -> None:
    """A log file (here pytest's captured stderr, not a terminal) gets no progress bar, however many epochs."""
    model = TD3("MlpPolicy", gym.make("ReacherPenaltySparse-v0"), seed=0, policy_kwargs={"net_arch": [16]})
    behaviour_clone(model, demos, n_epochs=30, progress_bar=True, verbose=0)
    collect_demos("ReacherPenaltySparse-v0", n_episodes=3, progress_bar=True, verbose=0)
    captured = capsys.readouterr()
    assert "behaviour cloning" not in captured.err and "collecting" not in captured.err and captured.err.count("\r") == 0
