"""RLPD-style critics: LayerNorm present and trained, the ensemble, the random target subset, validation, saving."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest
import torch as th
from stable_baselines3 import SAC, TD3
from torch import nn

import sb3_demos_envs  # noqa: F401
from sb3_demos.policies.critics import RLPDSACPolicy, RLPDTD3Policy

ENV_ID = "ReacherPenaltyRandomSparse-v0"
KWARGS = {"net_arch": [32, 32], "n_critics": 5, "critic_layer_norm": True, "n_target_critics": 2}


def model(**policy_kwargs: object) -> TD3:
    return TD3(RLPDTD3Policy, gym.make(ENV_ID), seed=0, learning_starts=20, batch_size=32, gradient_steps=2,
               policy_kwargs={**KWARGS, **policy_kwargs})  # fmt: skip


def test_layer_norm_ensemble_and_target_subset(tmp_path: Path) -> None:
    agent = model()
    critic, target = agent.policy.critic, agent.policy.critic_target
    assert len(critic.q_networks) == 5
    for q_net in critic.q_networks:
        kinds = [type(layer) for layer in q_net]
        assert kinds == [nn.Linear, nn.LayerNorm, nn.ReLU, nn.Linear, nn.LayerNorm, nn.ReLU, nn.Linear]
    # every parameter of the ensemble is in the critic's optimiser
    optimised = {id(p) for group in critic.optimizer.param_groups for p in group["params"]}
    assert all(id(p) in optimised for p in critic.parameters())
    obs = th.zeros((4, 16))
    actions = th.zeros((4, 3))
    assert len(critic(obs, actions)) == 5  # the online critics: every member, each is trained
    th.manual_seed(0)
    with th.no_grad():
        values = [th.cat(target(obs + i, actions), dim=1) for i in range(20)]
    assert all(v.shape == (4, 2) for v in values)
    with th.no_grad():
        members = [th.cat([q(th.cat([obs + i, actions], dim=1)) for q in target.q_networks], dim=1) for i in range(20)]
    picked = [{int((m[0] == v[0, j]).nonzero()[0]) for j in range(2)} for v, m in zip(values, members, strict=True)]
    assert all(len(p) == 2 for p in picked) and len({frozenset(p) for p in picked}) > 1  # two distinct, redrawn
    layer_norms = [layer for q in critic.q_networks for layer in q if isinstance(layer, nn.LayerNorm)]
    before = [ln.weight.detach().clone() for ln in layer_norms]
    agent.learn(60)
    assert all(not th.equal(ln.weight, b) for ln, b in zip(layer_norms, before, strict=True))  # LayerNorm is trained
    agent.save(tmp_path / "rlpd.zip")
    loaded = TD3.load(tmp_path / "rlpd.zip")
    assert loaded.policy.n_target_critics == 2 and loaded.policy.critic_target.target_subset == 2
    assert any(isinstance(layer, nn.LayerNorm) for layer in loaded.policy.critic.q_networks[4])
    for name, value in agent.policy.critic.state_dict().items():
        assert th.equal(loaded.policy.critic.state_dict()[name], value)


def test_options_off_give_td3s_critic() -> None:
    agent = model(critic_layer_norm=False, n_target_critics=None)
    assert not any(isinstance(layer, nn.LayerNorm) for q in agent.policy.critic.q_networks for layer in q)
    assert len(agent.policy.critic_target(th.zeros((1, 16)), th.zeros((1, 3)))) == 5


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n_critics": 1}, "ensemble size"),
        ({"n_target_critics": 6}, r"n_target_critics.*\[1, n_critics=5\]"),
        ({"n_target_critics": 0}, "n_target_critics"),
        ({"critic_layer_norm": "yes"}, "critic_layer_norm"),
    ],
)
def test_invalid_options(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises((ValueError, TypeError), match=message):
        model(**kwargs)


def sac_model(**policy_kwargs: object) -> SAC:
    return SAC(RLPDSACPolicy, gym.make(ENV_ID), seed=0, learning_starts=20, batch_size=32, gradient_steps=2,
               policy_kwargs={**KWARGS, **policy_kwargs})  # fmt: skip


def test_sac_actor_loss_takes_the_ensemble_mean() -> None:
    agent = sac_model()
    critic = agent.policy.critic
    assert len(critic.q_networks) == 5 and agent.policy.critic_target.target_subset == 2
    assert all(isinstance(q[1], nn.LayerNorm) for q in critic.q_networks)
    obs = th.randn((4, 16))
    replay_actions = th.rand((4, 3)) * 2 - 1
    assert len(critic(obs, replay_actions)) == 5  # the critic's loss: every member
    actions_pi = replay_actions.clone().requires_grad_(True)  # as the actor's output carries gradients
    (mean,) = critic(obs, actions_pi)
    members = th.cat([q(th.cat([obs, replay_actions], dim=1)) for q in critic.q_networks], dim=1)
    assert th.allclose(mean, members.mean(dim=1, keepdim=True))
    # SAC's train takes min over what the critic returns: the mean itself
    assert th.equal(th.min(th.cat((mean,), dim=1), dim=1, keepdim=True)[0], mean)
    with th.no_grad():
        assert len(critic(obs, actions_pi)) == 5
    plain = sac_model(actor_q_mean=False)
    assert len(plain.policy.critic(obs, actions_pi)) == 5  # SAC's rule: min over every member
    agent.learn(60)
    assert agent.logger.name_to_value["train/actor_loss"] != 0.0


def test_sac_rlpd_saves_and_validates(tmp_path: Path) -> None:
    agent = sac_model()
    agent.save(tmp_path / "sac_rlpd.zip")
    loaded = SAC.load(tmp_path / "sac_rlpd.zip")
    assert loaded.policy.actor_q_mean and loaded.policy.critic.actor_mean
    assert loaded.policy.critic_target.target_subset == 2 and not loaded.policy.critic_target.actor_mean
    with pytest.raises(TypeError, match="actor_q_mean"):
        sac_model(actor_q_mean=1)
    with pytest.raises(ValueError, match="ensemble size"):
        sac_model(n_critics=1)


@pytest.mark.integration
@pytest.mark.parametrize(("algo", "policy_class"), [("td3", RLPDTD3Policy), ("sac", RLPDSACPolicy)])
def test_rlpd_yaml_with_rl_zoo3(repo: Path, seeded_cwd: Path, algo: str, policy_class: type) -> None:
    from rl_zoo3 import ALGOS
    from test_zoo_integration import run

    env_id = "ReacherPenaltySparse-v0"
    run(
        ["-m", "rl_zoo3.train", "--algo", algo, "--env", env_id, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / f"{algo}_rlpd.yml"), "-n", "150", "--seed", "1",
         "--eval-freq", "-1", "--log-folder", "logs"],
        seeded_cwd,
    )  # fmt: skip
    loaded = ALGOS[algo].load(seeded_cwd / "logs" / algo / f"{env_id}_1" / f"{env_id}.zip")
    assert isinstance(loaded.policy, policy_class) and len(loaded.policy.critic.q_networks) == 10
    assert loaded.gradient_steps == 2 and loaded.policy.critic_target.target_subset == 2
    assert loaded.policy.critic.actor_mean == (algo == "sac")
