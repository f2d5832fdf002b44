"""The substitution is in effect in this folder, and only here."""

from __future__ import annotations

import numpy as np
from stable_baselines3 import DQN, SAC, HerReplayBuffer
from stable_baselines3.common.envs import BitFlippingEnv

from sb3_demos import DemoHerReplayBuffer, DemoReplayBuffer


def test_sb3_models_here_get_demo_buffers_with_demonstrations_of_their_env() -> None:
    model = SAC("MlpPolicy", "Pendulum-v1", buffer_size=100, n_steps=3)
    buffer = model.replay_buffer
    assert type(buffer) is DemoReplayBuffer and buffer.n_steps == 3 and buffer.demo_ratio == 0.25
    buffer.load_demos()
    assert buffer.n_demos == 3 * 40 and buffer.demo_metadata["env_id"] == "Pendulum-v1"  # 3 random episodes, cut at 40
    assert np.abs(buffer.demo_part("actions")).max() <= 1  # scaled as SB3 scales actions
    assert model.replay_buffer_class is None and "demos" not in model.replay_buffer_kwargs  # saved as the test gave them
    her = DQN("MultiInputPolicy", BitFlippingEnv(n_bits=4), replay_buffer_class=HerReplayBuffer, buffer_size=100)
    assert isinstance(her.replay_buffer, DemoHerReplayBuffer) and her.replay_buffer.relabel_demos
