from __future__ import annotations

import inspect
import math
import pickle
import re
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv

import sb3_demos_envs
from sb3_demos_envs import ENV_IDS, ReacherPenaltyEnv, ReacherPenaltyGoalEnv, ReacherPenaltyPixelsEnv
from sb3_demos_envs.kinematics import forward_kinematics

START_TIP = (500.0, 940.0)


def test_ids_registered() -> None:
    assert set(ENV_IDS) == {
        "ReacherPenalty-v0",
        "ReacherPenaltySparse-v0",
        "ReacherPenaltyRandom-v0",
        "ReacherPenaltyRandomSparse-v0",
        "ReacherPenaltyGoal-v0",
        "ReacherPenaltyPixels-v0",
        "ReacherPenaltyRandomPixels-v0",
    }
    for env_id in ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.max_episode_steps == 21


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_and_sb3_checkers(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checkers must not even warn
        gym_check_env(gym.make(env_id, render_mode="rgb_array").unwrapped)
        sb3_check_env(gym.make(env_id).unwrapped)


def test_default_layout_and_observation() -> None:
    env = gym.make("ReacherPenaltySparse-v0")
    obs, info = env.reset(seed=0)
    assert obs.shape == (16,) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)
    np.testing.assert_allclose(info["end_effector"], START_TIP)
    np.testing.assert_allclose(info["target"], (250.0, 250.0))
    # joints (base-relative / 500), cos, sin, target, target - tip
    np.testing.assert_allclose(obs[:6], [0, 0.4, 0, 0.68, 0, 0.88], atol=1e-6)
    np.testing.assert_allclose(obs[6:12], [1, 1, 1, 0, 0, 0], atol=1e-6)
    np.testing.assert_allclose(obs[12:], [-0.5, -0.5, -0.5, -1.38], atol=1e-6)
    assert math.isclose(info["distance"], math.hypot(250, 690))


@pytest.mark.parametrize("link_lengths", [(200, 140), (200, 140, 100), (200, 140, 100, 80, 60)])
def test_realised_increment_matches_command(link_lengths: tuple[float, ...]) -> None:
    """The servo realises each commanded increment within 0.5 degrees (documented tolerance)."""
    env = ReacherPenaltyEnv(link_lengths=link_lengths)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(200):
        action = rng.uniform(-1, 1, len(link_lengths)).astype(np.float32)
        before = np.array(env.arm.angles())
        obs, *_ = env.step(action)
        after = np.array(env.arm.angles())
        worst = max(worst, float(np.abs(after - before - action * env.max_joint_step).max()))
        # the observation is the exact configuration at the realised angles
        points = forward_kinematics(after, np.array(link_lengths, dtype=float), np.array([500.0, 500.0]))[1:]
        np.testing.assert_allclose(obs[: 2 * len(link_lengths)], ((points - 500) / 500).ravel(), atol=1e-5)
        np.testing.assert_allclose(obs[2 * len(link_lengths) : 3 * len(link_lengths)], np.cos(after), atol=1e-6)
    assert worst < math.radians(0.5)


def test_reset_arm_is_bitwise_a_fresh_arm() -> None:
    """One space for the arm's life (thread safety): a reset arm still depends on nothing but its angles."""
    from sb3_demos_envs.arm import PymunkArm
    from sb3_demos_envs.layout import ArenaLayout

    layout = ArenaLayout()
    reused = PymunkArm(layout)
    rng = np.random.default_rng(1)
    for _ in range(3):
        start = rng.uniform(-math.pi, math.pi, 3)
        increments = rng.uniform(-1, 1, (21, 3)) * math.radians(30)
        reused.reset(start)
        fresh = PymunkArm(layout)
        fresh.reset(start)
        for step, increment in enumerate(increments):
            reused.move(increment)
            fresh.move(increment)
            assert reused.angles() == fresh.angles(), step
            assert reused.points() == fresh.points(), step
    assert len(reused.space.constraints) == 2 * layout.n_joints  # old joints left the space


def test_dense_reward_formula_and_terms() -> None:
    env = gym.make("ReacherPenalty-v0")
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(np.zeros(3, dtype=np.float32))
    d = info["distance"]
    assert math.isclose(reward, 100 / math.sqrt(d**2 + 1))
    assert info["reward_distance"] + info["reward_penalty"] == reward
    assert not terminated and not truncated


def test_penalty_per_zone_dense_and_once_sparse() -> None:
    zones = ((500.0, 940.0, 50.0), (510.0, 930.0, 40.0))  # both contain the starting tip
    dense = ReacherPenaltyEnv(reward_type="dense", zones=zones)
    dense.reset(seed=0)
    _, reward, _, _, info = dense.step(np.zeros(3, dtype=np.float32))
    assert info["n_penalty_zones"] == 2 and info["in_penalty_zone"]
    assert info["reward_penalty"] == -10.0
    assert math.isclose(reward, info["reward_distance"] - 10.0)
    sparse = ReacherPenaltyEnv(reward_type="sparse", zones=zones)
    sparse.reset(seed=0)
    _, reward, _, _, info = sparse.step(np.zeros(3, dtype=np.float32))
    assert reward == -5.0 and info["reward_penalty"] == -5.0 and info["penalty_steps"] == 1
    assert sum(info[f"reward_{k}"] for k in ("success", "penalty", "step")) == reward


def test_sparse_success_and_step_rewards() -> None:
    env = ReacherPenaltyEnv(reward_type="sparse", target=(500.0, 920.0))  # 20 px from the start
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.zeros(3, dtype=np.float32))
    assert info["is_success"] and reward == 20.0
    env = ReacherPenaltyEnv(reward_type="sparse")
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.zeros(3, dtype=np.float32))
    assert not info["is_success"] and reward == -1.0 and info["reward_step"] == -1.0


def test_penalty_on_arm_uses_link_overlap() -> None:
    zones = ((500.0, 600.0, 20.0),)  # on the first link, far from the tip
    tip_only = ReacherPenaltyEnv(zones=zones, penalty_on="end_effector", reward_type="sparse")
    whole_arm = ReacherPenaltyEnv(zones=zones, penalty_on="arm", reward_type="sparse")
    for env, expected in ((tip_only, 0), (whole_arm, 1)):
        env.reset(seed=0)
        _, reward, _, _, info = env.step(np.zeros(3, dtype=np.float32))
        assert info["n_penalty_zones"] == expected
    assert reward == -5.0
    # turning the base joint 90 degrees moves the whole arm off the zone
    whole_arm.step(np.array([1.0, 0.0, 0.0], dtype=np.float32))
    _, _, _, _, info = whole_arm.step(np.array([1.0, 0.0, 0.0], dtype=np.float32))
    assert info["n_penalty_zones"] == 0


def _rollout(env: gym.Env, seed: int, n_steps: int = 30) -> list[np.ndarray]:
    rng = np.random.default_rng(123)
    obs, _ = env.reset(seed=seed)
    trajectory = [obs]
    for _ in range(n_steps):
        obs, reward, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        trajectory += [obs, np.array([reward])]
        if terminated or truncated:
            obs, _ = env.reset()
            trajectory.append(obs)
    return trajectory


def test_same_seed_same_trajectory() -> None:
    first = _rollout(gym.make("ReacherPenaltyRandomSparse-v0"), seed=7)
    second = _rollout(gym.make("ReacherPenaltyRandomSparse-v0"), seed=7)
    other = _rollout(gym.make("ReacherPenaltyRandomSparse-v0"), seed=8)
    assert all(np.array_equal(a, b) for a, b in zip(first, second, strict=True))
    assert not np.array_equal(first[0], other[0])


def test_random_targets_are_reachable_and_outside_zones() -> None:
    env = gym.make("ReacherPenaltyRandom-v0")
    targets = np.array([env.reset(seed=i)[1]["target"] for i in range(300)])
    from_base = np.linalg.norm(targets - 500.0, axis=1)
    assert from_base.max() <= 440.0 + 1e-9
    for x, y, r in env.unwrapped.layout.zones:
        assert (np.linalg.norm(targets - [x, y], axis=1) > r).all()
    assert len(np.unique(targets, axis=0)) == 300
    # uniform over the disc: about a quarter of the area lies within half the reach
    assert 0.15 < np.mean(from_base < 220.0) < 0.35


def test_reset_option_sets_target_and_rejects_unknown_options() -> None:
    env = gym.make("ReacherPenaltyRandom-v0")
    _, info = env.reset(seed=0, options={"target": (600.0, 300.0)})
    np.testing.assert_allclose(info["target"], (600.0, 300.0))
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"goal": (1, 2)})


def test_non_finite_action_raises_and_leaves_state() -> None:
    env = ReacherPenaltyEnv()
    env.reset(seed=0)
    env.step(np.array([0.3, -0.2, 0.1], dtype=np.float32))
    before = env.arm.angles()
    for bad in ([np.nan, 0, 0], [0, np.inf, 0]):
        with pytest.raises(ValueError, match="finite"):
            env.step(np.array(bad, dtype=np.float32))
    assert env.arm.angles() == before
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(2, dtype=np.float32))


def test_out_of_range_actions_are_clipped() -> None:
    clipped, reference = ReacherPenaltyEnv(), ReacherPenaltyEnv()
    clipped.reset(seed=0)
    reference.reset(seed=0)
    big = clipped.step(np.array([5.0, -3.0, 1.5], dtype=np.float32))[0]
    unit = reference.step(np.array([1.0, -1.0, 1.0], dtype=np.float32))[0]
    np.testing.assert_array_equal(big, unit)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"link_lengths": (200.0,)}, "link_lengths"),
        ({"link_lengths": (200.0, -1.0)}, "link_lengths"),
        ({"link_lengths": (200.0, float("nan"))}, "link_lengths"),
        ({"zones": ((1.0, 2.0, 0.0),)}, "zones"),
        ({"zones": ((1.0, 2.0),)}, "zones"),
        ({"target": (2000.0, 10.0)}, "target"),
        ({"base": (500.0,)}, "base"),
        ({"arena_size": -1.0}, "arena_size"),
        ({"reward_type": "shaped"}, "reward_type"),
        ({"penalty_on": "links"}, "penalty_on"),
        ({"target_radius": 0.0}, "target_radius"),
        ({"zone_penalty": float("inf")}, "zone_penalty"),
        ({"max_joint_step_deg": 0}, "max_joint_step_deg"),
        ({"initial_angles": (0.0, 0.0)}, "initial_angles"),
        ({"initial_angle_noise_deg": -1}, "initial_angle_noise_deg"),
        ({"n_substeps": 0}, "n_substeps"),
        ({"render_mode": "ansi"}, "render_mode"),
    ],
)
def test_invalid_arguments_name_the_argument(kwargs: dict, name: str) -> None:
    with pytest.raises((ValueError, TypeError), match=f"`{name}"):
        ReacherPenaltyEnv(**kwargs)


def test_pickle_round_trip_continues_identically() -> None:
    env = ReacherPenaltyEnv(target=None)
    env.reset(seed=3)
    env.step(np.array([0.5, 0.5, -0.5], dtype=np.float32))
    copy = pickle.loads(pickle.dumps(env))
    action = np.array([-0.2, 0.4, 0.1], dtype=np.float32)
    a, b = env.step(action), copy.step(action)
    # the configuration and the random state are pickled exactly; pymunk's warm-start impulse
    # cache is not, which moves the next step by less than 1e-5 observation units
    np.testing.assert_allclose(a[0], b[0], atol=1e-5)
    assert math.isclose(a[1], b[1], rel_tol=1e-6)
    np.testing.assert_array_equal(env.reset(seed=5)[0], copy.reset(seed=5)[0])
    np.testing.assert_array_equal(env.target, copy.target)


def test_runs_in_subproc_vec_env() -> None:
    # subprocesses start without the registry of the parent: "module:EnvId" imports the module there
    vec_env = make_vec_env("sb3_demos_envs:ReacherPenaltySparse-v0", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv)
    try:
        obs = vec_env.reset()
        assert obs.shape == (2, 16)
        for step in range(1, 22):
            obs, rewards, dones, infos = vec_env.step(np.zeros((2, 3), dtype=np.float32))
            assert rewards.shape == (2,) and dones.tolist() == [step == 21] * 2
        # the time limit is a truncation: SB3 bootstraps from the terminal observation
        assert all(info["TimeLimit.truncated"] and "terminal_observation" in info for info in infos)
    finally:
        vec_env.close()


def test_rgb_array_frame_shows_arm_zones_and_target() -> None:
    env = gym.make("ReacherPenaltySparse-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (500, 500, 3) and frame.dtype == np.uint8
    zone_pixel = frame[500 - 595 // 2, 365 // 2]  # zone centre, y flipped, 0.5 px per unit
    target_pixel = frame[500 - 250 // 2, 250 // 2]
    assert zone_pixel[0] > 150 > zone_pixel[1]
    assert target_pixel[1] > 120 > target_pixel[0]
    np.testing.assert_array_equal(frame[500 - 800 // 2, 500 // 2], (40, 70, 160))  # the arm, above the base


def test_human_mode_renders_headless() -> None:
    env = gym.make("ReacherPenaltySparse-v0", render_mode="human")
    env.reset(seed=0)
    env.step(np.zeros(3, dtype=np.float32))
    env.close()


def test_rendering_without_pygame_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pygame", None)
    env = gym.make("ReacherPenaltySparse-v0", render_mode="rgb_array")
    env.reset(seed=0)
    with pytest.raises(ImportError, match=r"sb3-demos\[render\]"):
        env.render()


@pytest.mark.parametrize("env_class", [ReacherPenaltyEnv, ReacherPenaltyGoalEnv, ReacherPenaltyPixelsEnv])
def test_arguments_table_matches_signature(env_class: type) -> None:
    doc = inspect.getdoc(env_class) or ""
    for section in (
        "Description",
        "Action Space",
        "Observation Space",
        "Rewards",
        "Starting State",
        "Episode End",
        "Arguments",
        "Version History",
    ):
        assert f"## {section}" in doc
    table = doc.split("## Arguments")[1].split("##")[0]
    documented = re.findall(r"^\| `([^`]+)` \|", table, flags=re.MULTILINE)
    parameters = [
        ("**" + p.name) if p.kind is p.VAR_KEYWORD else p.name
        for p in inspect.signature(env_class.__init__).parameters.values()
        if p.name != "self"
    ]
    assert documented == parameters


def test_version_is_exposed() -> None:
    assert re.fullmatch(r"\d+\.\d+\.\d+", sb3_demos_envs.__version__)
