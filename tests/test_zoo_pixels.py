"""The pixel YAMLs through rl_zoo3 (SmallCNN, privileged IK demonstrations of images) and SmallCNN itself."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
import torch as th
import yaml
from gymnasium import spaces
from stable_baselines3 import TD3
from test_zoo_integration import run

from sb3_demos import CriticEncoderTD3Policy, DemoReplayBuffer, SmallCNN
from sb3_demos.data.demos import DemoDataset

pytestmark = pytest.mark.integration
ENV_ID = "ReacherPenaltyPixels-v0"


def test_small_cnn_shapes_and_bad_spaces() -> None:
    extractor = SmallCNN(spaces.Box(0, 255, (3, 64, 64), np.uint8), features_dim=32)
    features = extractor(th.zeros(5, 3, 64, 64))
    assert features.shape == (5, 32) and extractor.features_dim == 32
    n_weights = sum(p.numel() for p in extractor.parameters())
    assert n_weights == (3 * 64 * 16 + 16) + (16 * 16 * 32 + 32) + (32 * 6 * 6 * 32 + 32)
    with pytest.raises(ValueError, match="image observations"):
        SmallCNN(spaces.Box(-1, 1, (16,), np.float32))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="at least 20 x 20"):
        SmallCNN(spaces.Box(0, 255, (3, 16, 16), np.uint8))
    with pytest.raises(ValueError, match="`features_dim`"):
        SmallCNN(spaces.Box(0, 255, (3, 64, 64), np.uint8), features_dim=0)


def test_pixel_ddpgfd_yaml_collects_image_demos_and_trains(repo: Path, tmp_path: Path) -> None:
    run(
        ["-m", "rl_zoo3.train", "--algo", "td3", "--env", ENV_ID, "--gym-packages", "sb3_demos_envs",
         "--conf-file", str(repo / "hyperparams" / "td3_pixels_ddpgfd.yml"), "-n", "130", "--seed", "1",
         "--hyperparams", "learning_starts:100", "--eval-freq", "-1", "--save-replay-buffer", "--log-folder", "logs"],
        tmp_path,
    )  # fmt: skip
    demos = DemoDataset.load(tmp_path / "demos" / f"{ENV_ID}_ik_100.npz")  # the privileged IK expert, images recorded
    assert demos.n_episodes == 100 and demos.observations.shape[1:] == (64, 64, 3)  # type: ignore[union-attr]
    with (tmp_path / "logs" / "td3" / f"{ENV_ID}_1" / "replay_buffer.pkl").open("rb") as file:
        buffer = pickle.load(file)
    assert isinstance(buffer, DemoReplayBuffer) and buffer.n_demos == len(demos) and buffer.pos == 130
    first = buffer.demo_storage.get("observations", np.arange(5))
    np.testing.assert_array_equal(first, demos.observations[:5].transpose(0, 3, 1, 2))  # type: ignore[union-attr]
    model = TD3.load(tmp_path / "logs" / "td3" / f"{ENV_ID}_1" / f"{ENV_ID}.zip", device="cpu")
    assert isinstance(model.policy, CriticEncoderTD3Policy)
    assert model.policy.actor.features_extractor is model.policy.critic.features_extractor


def test_the_pixel_yamls_differ_only_in_the_demo_parts(repo: Path) -> None:
    vanilla = yaml.safe_load((repo / "hyperparams" / "td3_pixels.yml").read_text())
    with_demos = yaml.safe_load((repo / "hyperparams" / "td3_pixels_ddpgfd.yml").read_text())
    assert set(vanilla) == set(with_demos) == {"ReacherPenaltyPixels-v0", "ReacherPenaltyRandomPixels-v0"}
    for env_id, settings in vanilla.items():
        other = {
            k: v for k, v in with_demos[env_id].items() if k not in ("replay_buffer_class", "replay_buffer_kwargs", "callback")
        }
        assert other == settings
        assert "SmallCNN" in settings["policy_kwargs"] and "random_shift=4" in settings["policy_kwargs"]
        assert settings["policy"] == "sb3_demos.CriticEncoderTD3Policy"
