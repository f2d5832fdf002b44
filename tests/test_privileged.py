"""Privileged experts: the IK expert acts from the simulator's state while the files and the learner see images."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv

import sb3_demos_envs
from sb3_demos import collect_demos, load_expert
from sb3_demos.data.privileged import PrivilegedExpert
from sb3_demos.policies.residual_wrapper import ResidualActionWrapper

PIXELS, STATE = "ReacherPenaltyPixels-v0", "ReacherPenaltySparse-v0"


def test_pixel_demos_record_images_and_the_state_expert_s_actions() -> None:
    pixels = collect_demos(PIXELS, n_episodes=3, seed=4, only_successful=True, progress_bar=False, verbose=0)
    state = collect_demos(STATE, n_episodes=3, seed=4, only_successful=True, progress_bar=False, verbose=0)
    assert pixels.observations.shape == (63, 64, 64, 3) and pixels.observations.dtype == np.uint8  # type: ignore[union-attr]
    np.testing.assert_array_equal(pixels.actions, state.actions)  # the same sim, the same IK actions
    np.testing.assert_array_equal(pixels.rewards, state.rewards)
    env = gym.make(PIXELS)
    first, _ = env.reset(seed=4)
    np.testing.assert_array_equal(pixels.observations[0], first)  # type: ignore[index]
    assert pixels.metadata["summary"]["success_rate"] == 1.0


def test_ik_is_privileged_on_pixel_envs_only() -> None:
    assert isinstance(load_expert("ik", gym.make(PIXELS)), PrivilegedExpert)
    assert isinstance(load_expert("ik", gym.make(STATE)), sb3_demos_envs.IKExpert)
    with pytest.raises(ValueError, match="offers no state_observation"):
        PrivilegedExpert(sb3_demos_envs.IKExpert(gym.make(STATE)), gym.make(STATE))


@pytest.mark.parametrize("vec_env_cls", [None, SubprocVecEnv])
def test_on_a_vec_env_it_reads_every_env_s_state(vec_env_cls: type | None) -> None:
    venv = make_vec_env("sb3_demos_envs:ReacherPenaltyRandomPixels-v0", n_envs=3, seed=7, vec_env_cls=vec_env_cls)
    try:
        observations = venv.reset()
        expert = load_expert("ik", gym.make("ReacherPenaltyRandomPixels-v0"))
        assert isinstance(expert, PrivilegedExpert)
        with pytest.raises(ValueError, match="a batch of 3 observations"):
            expert.predict(observations)
        batched = expert.reading(venv)
        actions, _ = batched.predict(observations)
        states = np.stack(venv.env_method("state_observation"))
        ik = sb3_demos_envs.IKExpert(gym.make("ReacherPenaltyRandomSparse-v0"))
        np.testing.assert_array_equal(actions, ik.predict(states)[0])
        assert len({tuple(row) for row in actions}) == 3  # three envs, three random targets
        with pytest.raises(ValueError, match="batch of its 3 envs"):
            batched.predict(observations[:2])
    finally:
        venv.close()


def test_collection_in_several_processes() -> None:
    demos = collect_demos(PIXELS, n_episodes=4, n_envs=2, seed=1, progress_bar=False, verbose=0)
    assert demos.n_episodes == 4 and demos.observations.dtype == np.uint8  # type: ignore[union-attr]
    assert demos.metadata["summary"]["success_rate"] == 1.0


def test_a_zero_residual_on_the_privileged_ik_base_is_the_ik_expert() -> None:
    env = ResidualActionWrapper(gym.make(PIXELS), base="ik")
    reference = gym.make(STATE)
    ik = sb3_demos_envs.IKExpert(reference)
    env.reset(seed=3)
    expected, _ = reference.reset(seed=3)
    for _ in range(21):
        _, _, terminated, truncated, info = env.step(np.zeros(3, np.float32))
        action = ik.predict(expected)[0]
        np.testing.assert_array_equal(info["base_action"], action)
        expected, *_ = reference.step(action)
        if terminated or truncated:
            break
    assert info["is_success"]


def test_dagger_labels_pixel_rollouts_from_the_state() -> None:
    from stable_baselines3 import TD3

    from sb3_demos import dagger

    venv = make_vec_env(PIXELS, n_envs=2, seed=0)
    model = TD3("CnnPolicy", venv, buffer_size=10, policy_kwargs={"net_arch": [32]}, seed=0)
    result = dagger(model, "ik", None, n_rounds=1, n_episodes_per_round=2, beta=0.0, noise_std=0.0,
                    bc_kwargs={"n_epochs": 1}, seed=2, progress_bar=False, verbose=0)  # fmt: skip
    dataset = result.dataset
    assert dataset.n_episodes == 4 and dataset.observations.dtype == np.uint8  # type: ignore[union-attr]
    assert result.expert_action_fractions == [1.0, 0.0] and result.rollout_success[0] == 1.0
    # round 0 ran the expert itself on the fixed target: each episode is the IK expert's on the state env
    reference = collect_demos(STATE, n_episodes=1, noise_std=0.0, progress_bar=False, verbose=0)
    for episode in (0, 1):
        np.testing.assert_array_equal(dataset.actions[dataset.episode_ids == episode], reference.actions)
    # round 1 ran the untrained clone: its states are labelled from the state too (the IK expert's actions there)
    assert np.abs(dataset.actions[dataset.episode_ids >= 2]).max() > 0.1


def test_the_bc_recipe_and_the_demo_buffer_train_a_cnn_td3_from_pixel_demos(tmp_path: Path) -> None:
    """BC initialisation, pre-heating, the BC term and the demo buffer on channel-last pixel demos behind VecTransposeImage."""
    import torch as th
    from stable_baselines3 import TD3

    from sb3_demos import BCCallback, BCRegularizerCallback, DemoBufferCallback, DemoReplayBuffer, PreheatCallback

    path = collect_demos(PIXELS, n_episodes=2, noise_std=0.1, progress_bar=False, verbose=0).save(tmp_path / "px.npz")
    venv = make_vec_env(PIXELS, n_envs=1, seed=0)
    model = TD3(
        "CnnPolicy", venv, batch_size=16, learning_starts=0, buffer_size=200, seed=0,
        policy_kwargs={"net_arch": [32], "features_extractor_kwargs": {"features_dim": 16}, "share_features_extractor": True},
        replay_buffer_class=DemoReplayBuffer, replay_buffer_kwargs={"demos": str(path), "demo_ratio": 0.5},
    )  # fmt: skip
    bc = BCCallback(str(path), n_epochs=2, batch_size=16, progress_bar=False, verbose=0)
    preheat = PreheatCallback(n_steps=20)
    actor_before: dict[str, th.Tensor] = {}

    class Snapshot(DemoBufferCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps == 1:
                actor_before.update({k: v.clone() for k, v in self.model.actor.state_dict().items()})
            return super()._on_step()

    model.learn(40, callback=[Snapshot(), bc, preheat, BCRegularizerCallback(str(path), batch_size=16)])
    assert bc.result is not None and len(bc.result.train_losses) == 2
    buffer = model.replay_buffer
    assert isinstance(buffer, DemoReplayBuffer) and buffer.n_demos == 42  # loaded by DemoBufferCallback, transposed
    batch = buffer.sample(16)
    assert batch.observations.shape == (16, 3, 64, 64) and batch.observations.dtype == th.uint8
    changed = [k for k, v in model.actor.state_dict().items() if not th.equal(v, actor_before[k])]
    assert changed  # trained after the pre-heating (the shared CNN trains with the critic throughout)
