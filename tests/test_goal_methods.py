"""The methods on Dict observations and TQC: BC, the BC term with the Q-filter, pre-heating, the actor learning rate."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from sb3_contrib import TQC
from stable_baselines3 import SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

import sb3_demos_envs  # noqa: F401
from sb3_demos.methods.actor_critic import actor_parameters, critic_parameters, deterministic_actions, q_value
from sb3_demos.methods.bc import BCRegularizerCallback, behaviour_clone
from sb3_demos.data.collection import collect_demos
from sb3_demos.data.demos import DemoDataset
from sb3_demos.methods.learning_rates import ActorLearningRateCallback
from sb3_demos.methods.preheat import PreheatCallback

ENV_ID = "ReacherPenaltyGoal-v0"
ALGOS = [TD3, SAC, TQC]


@pytest.fixture(scope="module")
def demos() -> DemoDataset:
    return collect_demos(ENV_ID, n_episodes=20, noise_std=0.05, seed=0, progress_bar=False, verbose=0)


def make(algo: type[BaseAlgorithm], normalize: bool = False) -> BaseAlgorithm:
    venv = make_vec_env(ENV_ID)
    env = VecNormalize(venv, norm_reward=False) if normalize else venv
    kwargs = {"net_arch": [64, 64], **({"n_critics": 2, "n_quantiles": 5} if algo is TQC else {})}
    return algo("MultiInputPolicy", env, seed=0, learning_starts=0, batch_size=32, policy_kwargs=kwargs)


def observations(model: BaseAlgorithm, demos: DemoDataset) -> dict[str, th.Tensor]:
    raw = {key: value.astype(np.float32) for key, value in demos.observations.items()}  # type: ignore[union-attr]
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None:
        raw = vec_normalize.normalize_obs(raw)  # type: ignore[assignment]
    return {key: th.as_tensor(np.asarray(value, dtype=np.float32)) for key, value in raw.items()}


@pytest.mark.parametrize("algo", ALGOS)
def test_bc_on_dict_observations_fits_the_demos(algo: type[BaseAlgorithm], demos: DemoDataset) -> None:
    model = make(algo, normalize=True)
    obs = observations(model, demos)  # before BC: VecNormalize's initial statistics
    with th.no_grad():
        before = th.nn.functional.mse_loss(deterministic_actions(model, obs), th.as_tensor(demos.actions)).item()
    result = behaviour_clone(model, demos, n_epochs=60, batch_size=64, progress_bar=False, verbose=0)
    vec_normalize = model.get_vec_normalize_env()
    assert vec_normalize is not None and vec_normalize.obs_rms["observation"].count > 400  # initialised from demos
    obs = observations(model, demos)
    with th.no_grad():
        after = th.nn.functional.mse_loss(deterministic_actions(model, obs), th.as_tensor(demos.actions)).item()
    assert after < 0.3 * before and result.best_epoch > 0


@pytest.mark.parametrize("algo", ALGOS)
def test_preheat_and_actor_lr_on_dict_observations(algo: type[BaseAlgorithm]) -> None:
    model = make(algo)
    actor = [p.detach().clone() for p in actor_parameters(model)]
    critic = [p.detach().clone() for p in critic_parameters(model)]
    ent = model.log_ent_coef.detach().clone() if hasattr(model, "log_ent_coef") else None
    model.learn(64, callback=[PreheatCallback(n_steps=64), ActorLearningRateCallback(1e-4)])
    assert all(th.equal(a, b) for a, b in zip(actor, actor_parameters(model), strict=True))  # frozen bitwise
    assert not all(th.equal(a, b) for a, b in zip(critic, critic_parameters(model), strict=True))
    if ent is not None:
        assert th.equal(ent, model.log_ent_coef)  # type: ignore[attr-defined]


@pytest.mark.parametrize("algo", ALGOS)
def test_q_filter_keeps_only_demos_the_critic_prefers(algo: type[BaseAlgorithm], demos: DemoDataset) -> None:
    model = make(algo)
    callback = BCRegularizerCallback(demos, alpha=2.5, batch_size=len(demos), q_filter=True)
    model.learn(40, callback=callback)
    assert callback.last_kept is not None and 0.0 <= callback.last_kept <= 1.0
    # the filter's decision, by hand, with the trained critic, on every demonstration
    obs = observations(model, demos)
    scaled = th.as_tensor(model.policy.scale_action(demos.actions), dtype=th.float32)
    with th.no_grad():
        prefer = (q_value(model, obs, scaled) > q_value(model, obs, deterministic_actions(model, obs))).float().mean().item()
    assert 0.0 < prefer < 1.0  # some demos kept, some filtered: the filter is doing something


def test_q_filter_gradient_is_the_masked_bc_gradient(demos: DemoDataset) -> None:
    """With every demo in one batch, the added gradient equals the hand-computed masked BC loss's."""
    model = make(TD3)
    model.learn(30)  # a trained critic
    n = len(demos)
    obs = observations(model, demos)
    scaled = th.as_tensor(model.policy.scale_action(demos.actions), dtype=th.float32)
    params = actor_parameters(model)
    actions = deterministic_actions(model, obs)
    with th.no_grad():
        q_pi = q_value(model, obs, actions)
        keep = (q_value(model, obs, scaled) > q_pi).float()
    loss = q_pi.abs().mean() / 2.5 * (keep * ((actions - scaled) ** 2).mean(dim=1, keepdim=True)).mean()
    expected = th.autograd.grad(loss, params)
    callback = BCRegularizerCallback(demos, alpha=2.5, batch_size=n, q_filter=True)
    callback.init_callback(model)
    callback.on_training_start(locals(), globals())
    callback._rng = type("AllRows", (), {"integers": staticmethod(lambda low, high, size: np.arange(n))})()  # every demo once
    for group in model.actor.optimizer.param_groups:
        group["lr"] = 0.0  # the step must not move the actor: only the pre-hook's gradient matters here
    for p in params:
        p.grad = th.zeros_like(p)
    model.actor.optimizer.step()  # the pre-hook adds the BC term's gradient to the (zero) actor gradients
    callback._on_training_end()
    assert callback.last_kept == pytest.approx(float(keep.mean())) and 0 < float(keep.mean()) < 1
    assert callback.last_loss == pytest.approx(float(loss), rel=1e-5)
    for parameter, gradient in zip(params, expected, strict=True):
        th.testing.assert_close(parameter.grad, gradient, rtol=1e-5, atol=1e-7)


def test_crossq_is_refused_clearly() -> None:
    from sb3_contrib import CrossQ

    model = CrossQ("MlpPolicy", make_vec_env("ReacherPenaltySparse-v0"), learning_starts=0, policy_kwargs={"net_arch": [16]})
    with pytest.raises(TypeError, match="CrossQ is not supported"):
        model.learn(2, callback=PreheatCallback(n_steps=1))
    demos = collect_demos("ReacherPenaltySparse-v0", n_episodes=1, progress_bar=False, verbose=0)
    with pytest.raises(TypeError, match="supports DDPG, TD3, SAC and TQC"):
        model.learn(2, callback=BCRegularizerCallback(demos))


def test_dict_demos_of_other_keys_are_rejected() -> None:
    model = make(TD3)
    box = collect_demos("ReacherPenaltySparse-v0", n_episodes=1, progress_bar=False, verbose=0)
    with pytest.raises(ValueError, match="Box observations, the env has Dict"):
        behaviour_clone(model, box, progress_bar=False)


def test_ppo_bc_and_value_preheat_on_dict_observations(demos: DemoDataset) -> None:
    from stable_baselines3 import PPO

    model = PPO("MultiInputPolicy", make_vec_env(ENV_ID), n_steps=64, batch_size=32, seed=0, policy_kwargs={"net_arch": [64]})
    obs = observations(model, demos)
    with th.no_grad():
        before = th.nn.functional.mse_loss(deterministic_actions(model, obs), th.as_tensor(demos.actions)).item()
    behaviour_clone(model, demos, n_epochs=300, batch_size=64, patience=300, progress_bar=False, verbose=0)
    with th.no_grad():
        after = th.nn.functional.mse_loss(deterministic_actions(model, obs), th.as_tensor(demos.actions)).item()
    assert after < 0.3 * before
    actor = [p.detach().clone() for p in actor_parameters(model)]
    model.learn(64, callback=PreheatCallback(n_steps=64))
    assert all(th.equal(a, b) for a, b in zip(actor, actor_parameters(model), strict=True))  # value head only
