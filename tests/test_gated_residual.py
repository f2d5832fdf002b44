"""The gated residual: the per-state choice between the correction and none, saving (base exactly: test_residual.py)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import TD3
from test_ibrl import numpy_selection

from sb3_demos.policies.gated_residual import GatedResidualTD3Policy
from sb3_demos.policies.residual_wrapper import ResidualActionWrapper

ENV_ID = "ReacherPenaltyRandomSparse-v0"


def linear_model() -> TD3:
    """Actor ``tanh(W o + b)``, two critics ``Q_i = v_i . o + w_i . a`` (no hidden layers), random actor weights."""
    env = ResidualActionWrapper(gym.make(ENV_ID), base="ik")
    model = TD3(GatedResidualTD3Policy, env, seed=0, policy_kwargs={"net_arch": {"pi": [], "qf": []}})
    generator = th.Generator().manual_seed(1)
    with th.no_grad():
        for parameter in [*model.policy.actor.parameters(), *model.policy.actor_target.parameters()]:
            parameter.copy_(th.randn(parameter.shape, generator=generator))
    return model


def observations(n: int) -> np.ndarray:
    env = gym.make(ENV_ID)
    return np.stack([env.reset(seed=seed)[0] for seed in range(n)]).astype(np.float32)


def test_acting_and_the_target_choose_per_state_between_the_correction_and_none() -> None:
    model = linear_model()
    policy = model.policy
    obs = observations(64)
    tensor = th.as_tensor(obs)
    with th.no_grad():
        chosen = policy._predict(tensor).numpy()
        target = policy.actor_target(tensor).numpy()
    # the hand computation of IBRL's test, with the zero-initialised "IL policy": tanh(0) = 0 for every state
    expected = numpy_selection(obs, policy.actor, policy.il_actor, policy.critic)
    np.testing.assert_allclose(chosen, expected, rtol=0, atol=1e-6)
    expected_target = numpy_selection(obs, policy.actor_target, policy.il_actor, policy.critic_target)
    np.testing.assert_allclose(target, expected_target, rtol=0, atol=1e-6)
    kept_base = ~chosen.any(axis=1)
    assert 0 < kept_base.sum() < len(obs)  # both win somewhere: the choice is per state
    assert policy.ibrl_counts["act"] == [int(kept_base.sum()), len(obs)]
    assert policy.ibrl_counts["target"][1] == len(obs)
    np.testing.assert_array_equal(policy.il_actions(tensor).numpy(), np.zeros((len(obs), 3), dtype=np.float32))


def test_a_saved_model_loads_and_acts_the_same(tmp_path: Path) -> None:
    model = linear_model()
    model.learn(64)
    obs = observations(16)
    before, _ = model.predict(obs, deterministic=True)
    model.save(tmp_path / "model.zip")
    loaded = TD3.load(tmp_path / "model.zip")
    assert type(loaded.policy) is GatedResidualTD3Policy and bool(loaded.policy.il_ready)
    after, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(after, before)


def test_it_takes_no_il_policy() -> None:
    policy = linear_model().policy
    with pytest.raises(TypeError, match="zero correction"):
        policy.set_il_actor(policy.actor.state_dict())
