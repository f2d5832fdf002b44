"""CriticEncoderTD3Policy: one image encoder, trained by the critics, read by the actor without gradient; SmallCNN's
random shift."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import TD3

import sb3_demos_envs  # noqa: F401
from sb3_demos import CriticEncoderTD3Policy, SmallCNN
from sb3_demos.policies.small_cnn import shift_images

POLICY_KWARGS = {"net_arch": [32], "features_extractor_class": SmallCNN, "features_extractor_kwargs": {"random_shift": 4}}


def pixel_model(**kwargs: object) -> TD3:
    env = gym.make("ReacherPenaltyPixels-v0")
    return TD3(CriticEncoderTD3Policy, env, buffer_size=500, batch_size=16, learning_starts=20, seed=0,
               policy_kwargs=POLICY_KWARGS, **kwargs)  # type: ignore[arg-type]  # fmt: skip


def test_one_encoder_trained_by_the_critics_only() -> None:
    model = pixel_model()
    policy = model.policy
    assert policy.actor.features_extractor is policy.critic.features_extractor
    assert policy.actor_target.features_extractor is policy.critic_target.features_extractor
    assert policy.actor_target.features_extractor is not policy.actor.features_extractor
    encoder = {id(p) for p in policy.critic.features_extractor.parameters()}
    actor_optimised = {id(p) for group in policy.actor.optimizer.param_groups for p in group["params"]}
    critic_optimised = {id(p) for group in policy.critic.optimizer.param_groups for p in group["params"]}
    assert not encoder & actor_optimised and encoder <= critic_optimised
    assert actor_optimised == {id(p) for name, p in policy.actor.named_parameters() if not name.startswith("features_")}

    obs = th.as_tensor(model.env.reset()).float()  # type: ignore[union-attr]
    actor_loss = -policy.critic.q1_forward(obs, policy.actor(obs)).mean()
    actor_loss.backward()
    assert all(p.grad is None for p in policy.critic.features_extractor.parameters())  # nothing from the actor's loss
    assert all(p.grad is not None for name, p in policy.actor.named_parameters() if name.startswith("mu."))
    n_actions = gym.spaces.flatdim(model.action_space)
    critic_loss = th.stack([q.mean() for q in policy.critic(obs, th.zeros(1, n_actions))]).sum()
    critic_loss.backward()
    assert all(p.grad is not None for p in policy.critic.features_extractor.parameters())


def test_training_moves_the_encoder_and_a_saved_model_acts_the_same(tmp_path: Path) -> None:
    model = pixel_model()
    before = [p.detach().clone() for p in model.policy.critic.features_extractor.parameters()]
    model.learn(60)
    after = list(model.policy.critic.features_extractor.parameters())
    assert any(not th.equal(b, a) for b, a in zip(before, after, strict=True))
    assert all(th.equal(p, q) for p, q in zip(after, model.policy.actor.features_extractor.parameters(), strict=True))
    model.save(tmp_path / "model.zip")
    loaded = TD3.load(tmp_path / "model.zip", device="cpu")
    assert loaded.policy.actor.features_extractor is loaded.policy.critic.features_extractor
    obs = np.stack([gym.make("ReacherPenaltyPixels-v0").reset(seed=s)[0] for s in range(4)])
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], model.predict(obs, deterministic=True)[0])


def test_share_features_extractor_is_refused() -> None:
    with pytest.raises(ValueError, match="share_features_extractor"):
        TD3(CriticEncoderTD3Policy, gym.make("ReacherPenaltyPixels-v0"), policy_kwargs={"share_features_extractor": True})


def test_random_shift_moves_each_image_within_the_bound_and_only_in_training_mode() -> None:
    images = th.zeros(64, 1, 24, 24)
    images[:, 0, 12, 12] = 1.0
    shifted = shift_images(images, 3)
    assert shifted.shape == images.shape and th.equal(shifted.sum((1, 2, 3)), images.sum((1, 2, 3)))
    rows, cols = (shifted[:, 0] == 1).nonzero()[:, 1], (shifted[:, 0] == 1).nonzero()[:, 2]
    assert rows.sub(12).abs().max() <= 3 and cols.sub(12).abs().max() <= 3
    assert len({(int(r), int(c)) for r, c in zip(rows, cols, strict=True)}) > 10  # each image its own offset
    edge = th.arange(24.0).repeat(24, 1)[None, None]  # columns 0..23: the shift repeats the border columns
    assert set(shift_images(edge, 2)[0, 0, 0].tolist()) <= set(range(24))
    cnn = SmallCNN(gym.spaces.Box(0, 255, (3, 32, 32), np.uint8), random_shift=2)
    x = th.rand(5, 3, 32, 32)
    cnn.eval()
    assert th.equal(cnn(x), cnn(x))
    cnn.train()
    th.manual_seed(0)
    assert not th.equal(cnn(x), cnn(x))
    with pytest.raises(ValueError, match="random_shift"):
        SmallCNN(gym.spaces.Box(0, 255, (3, 32, 32), np.uint8), random_shift=-1)


def test_behaviour_cloning_trains_the_encoder_with_the_head() -> None:
    from stable_baselines3.common.vec_env import DummyVecEnv, VecTransposeImage
    from test_bc_images import BrightnessEnv, demonstrations

    from sb3_demos import behaviour_clone

    dataset, brightness = demonstrations(with_vector=False)
    venv = VecTransposeImage(DummyVecEnv([lambda: BrightnessEnv(with_vector=False)]))
    model = TD3(CriticEncoderTD3Policy, venv, buffer_size=10, seed=0,
                policy_kwargs={"net_arch": [32], "features_extractor_class": SmallCNN})  # fmt: skip
    encoder = model.policy.critic.features_extractor
    before = [p.detach().clone() for p in encoder.parameters()]
    behaviour_clone(model, dataset, n_epochs=25, batch_size=32, validation_fraction=0.0, progress_bar=False, verbose=0)
    assert all(not th.equal(b, p) for b, p in zip(before, encoder.parameters(), strict=True))
    assert all(
        th.equal(p, q)
        for p, q in zip(encoder.parameters(), model.policy.critic_target.features_extractor.parameters(), strict=True)
    )
    actions, _ = model.predict(dataset.observations, deterministic=True)
    assert (np.sign(actions[:, 0]) == np.where(brightness == 1, 1, -1)).mean() > 0.9
    obs = th.as_tensor(dataset.observations[:4].transpose(0, 3, 1, 2)).float()  # type: ignore[union-attr]
    model.policy.zero_grad(set_to_none=True)  # the cloning's last gradients
    model.policy.actor(obs).sum().backward()  # outside the cloning: no gradient into the encoder again
    assert all(p.grad is None for p in encoder.parameters())
