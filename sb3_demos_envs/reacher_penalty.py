"""Planar Reacher arm with two penalty zones, simulated with pymunk."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_demos_envs.arm import PymunkArm
from sb3_demos_envs.layout import (
    DEFAULT_ARENA_SIZE,
    DEFAULT_BASE,
    DEFAULT_LINK_LENGTHS,
    DEFAULT_TARGET,
    DEFAULT_ZONES,
    ArenaLayout,
    ArenaPoint,
    Zone,
)
from sb3_demos_envs.rewards import RewardSpec

PENALTY_MODES = ("end_effector", "arm")


class ReacherPenaltyEnv(gym.Env[np.ndarray, np.ndarray]):
    """
    ## Description
    A planar arm of revolute joints on a fixed base (three links of 200, 140 and 100 px by
    default, reach 440 px, base at the centre of a 1000 x 1000 arena) must bring its end
    effector to a target while avoiding two circular penalty zones. The default layout is the
    one of the source report "Reinforcement Learning with Initialized Policy": the arm starts
    vertical, the target lies 250 px left of and 250 px below the base, and the straight route
    to it crosses the first zone; the good route passes through the 180 px gap between the
    zones. Each link is a pymunk rigid body joined by pivot joints and driven by motors (see
    :mod:`sb3_demos_envs.arm`).

    Coordinates are world coordinates: origin at the arena's bottom-left corner, y up. The
    report's screen coordinates have y down (``y_world = 1000 - y_screen``).

    ## Action Space
    `Box(-1, 1, (n_joints,), float32)`: one relative joint-angle increment per joint, scaled by
    `max_joint_step_deg` (30 degrees by default) and executed by a position servo over the
    physics substeps. Finite actions outside [-1, 1] are clipped to the box; non-finite actions
    raise `ValueError` and leave the simulation untouched.

    ## Observation Space
    `Box(float32)` of size `4 * n_joints + 4` (16 for three joints). Positions are relative to
    the base and divided by half the arena side (500 px), so they lie in about [-1, 1].

    | Index | Observation |
    |-------|-------------|
    | `0 : 2n` | (x, y) of every moving joint, then of the end effector |
    | `2n : 3n` | cosine of each relative joint angle |
    | `3n : 4n` | sine of each relative joint angle |
    | `4n : 4n+2` | (x, y) of the target |
    | `4n+2 : 4n+4` | target minus end effector |

    The zones are fixed for an env instance and therefore not observed. The time step is not
    observed either: the time limit is a truncation, and SB3 bootstraps values across it.

    ## Rewards
    With ``d`` the end-effector-to-target distance after the action:

    * ``"dense"``: `100 / sqrt(d^2 + 1)`, plus `-5` for each zone that is touched.
    * ``"sparse"``: `+20` if `d < 30`; else `-5` if a zone is touched; else `-1`.

    A zone is touched when it contains the end effector (`penalty_on="end_effector"`, as in the
    report) or overlaps any link (`penalty_on="arm"`). `info` holds the terms as `reward_<name>`
    (dense: `distance`, `penalty`; sparse: `success`, `penalty`, `step`), which sum to the reward.

    ## Starting State
    The arm at rest at `initial_angles` (default: all zero, i.e. vertical, end effector at
    (500, 940)) plus uniform noise of `initial_angle_noise_deg` per joint. The target is
    `target`, or, if `target=None`, sampled uniformly over the reachable area inside the arena
    and outside the zones at every reset. `reset(options={"target": (x, y)})` sets the target
    for one episode.

    ## Episode End
    No termination. The registered ids truncate after 21 steps (the report's episode length).
    `info["is_success"]` is `True` while the end effector is within `target_radius`
    of the target; SB3 reads it at the episode's end.

    ## Arguments
    | Argument | Default | Description |
    |----------|---------|-------------|
    | `reward_type` | `"dense"` | `"dense"` or `"sparse"` |
    | `target` | `(250, 250)` | fixed target (x, y), or `None` for a new random target per reset |
    | `link_lengths` | `(200, 140, 100)` | one length per link, at least two links |
    | `base` | `(500, 500)` | position of the first joint |
    | `zones` | `((365, 595, 50), (85, 595, 50))` | penalty zones as (x, y, radius) |
    | `arena_size` | `1000` | side of the square arena |
    | `target_radius` | `30` | success distance |
    | `max_joint_step_deg` | `30` | joint increment for an action of 1, in degrees |
    | `initial_angles` | `None` | starting relative joint angles in radians (`None`: all zero) |
    | `initial_angle_noise_deg` | `0` | half-width of uniform noise on the starting angles |
    | `dense_reward_scale` | `100` | numerator of the dense distance term |
    | `zone_penalty` | `-5` | reward for touching a zone |
    | `success_reward` | `20` | sparse reward on target |
    | `step_reward` | `-1` | sparse reward elsewhere |
    | `penalty_on` | `"end_effector"` | `"end_effector"` or `"arm"` |
    | `n_substeps` | `8` | physics substeps per action |
    | `render_mode` | `None` | `None`, `"human"` or `"rgb_array"` |

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 10}  # noqa: RUF012 (as gym.Env)

    def __init__(
        self,
        reward_type: str = "dense",
        target: ArenaPoint | None = DEFAULT_TARGET,
        link_lengths: Sequence[float] = DEFAULT_LINK_LENGTHS,
        base: ArenaPoint = DEFAULT_BASE,
        zones: Sequence[Zone] = DEFAULT_ZONES,
        arena_size: float = DEFAULT_ARENA_SIZE,
        target_radius: float = 30.0,
        max_joint_step_deg: float = 30.0,
        initial_angles: Sequence[float] | None = None,
        initial_angle_noise_deg: float = 0.0,
        dense_reward_scale: float = 100.0,
        zone_penalty: float = -5.0,
        success_reward: float = 20.0,
        step_reward: float = -1.0,
        penalty_on: str = "end_effector",
        n_substeps: int = 8,
        render_mode: str | None = None,
    ) -> None:
        self.layout = ArenaLayout(tuple(link_lengths), base, tuple(zones), arena_size)
        self.reward_spec = RewardSpec(
            reward_type, target_radius, dense_reward_scale, zone_penalty, success_reward, step_reward
        )
        self.fixed_target = None if target is None else self.layout.check_target(target)
        n = self.layout.n_joints
        if not isinstance(max_joint_step_deg, (int, float)) or not 0 < max_joint_step_deg <= 180:
            raise ValueError(f"`max_joint_step_deg` must be in (0, 180], got {max_joint_step_deg!r}")
        self.max_joint_step = math.radians(max_joint_step_deg)
        if initial_angles is None:
            initial_angles = (0.0,) * n
        angles = np.asarray(initial_angles, dtype=np.float64)
        if angles.shape != (n,) or not np.all(np.isfinite(angles)):
            raise ValueError(f"`initial_angles` must be {n} finite angles in radians, got {initial_angles!r}")
        self.initial_angles = angles
        if not isinstance(initial_angle_noise_deg, (int, float)) or not 0 <= initial_angle_noise_deg <= 180:
            raise ValueError(f"`initial_angle_noise_deg` must be in [0, 180], got {initial_angle_noise_deg!r}")
        self.initial_angle_noise = math.radians(initial_angle_noise_deg)
        if penalty_on not in PENALTY_MODES:
            raise ValueError(f"`penalty_on` must be one of {PENALTY_MODES}, got {penalty_on!r}")
        self.penalty_on = penalty_on
        if isinstance(n_substeps, bool) or not isinstance(n_substeps, int) or n_substeps < 1:
            raise ValueError(f"`n_substeps` must be an integer >= 1, got {n_substeps!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"`render_mode` must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode

        self.arm = PymunkArm(self.layout, n_substeps=n_substeps)
        self.arm.set_angles(self.initial_angles)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)
        self.observation_space = self._make_observation_space()
        self.target = np.array(
            self.fixed_target if self.fixed_target is not None else self.layout.sample_target(np.random.default_rng(0))
        )
        self._renderer: Any = None
        self._penalty_steps = 0
        self._read_arm()

    # -- spaces and observations -------------------------------------------------------------
    def _bounds(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Exact bounds of every observation part, in observation units."""
        n, s = self.layout.n_joints, self.layout.scale
        reach = self.layout.reach[1] / s
        base = np.asarray(self.layout.base)
        target_low, target_high = -base / s, (self.layout.arena_size - base) / s
        return {
            "points": (np.full(2 * n, -reach), np.full(2 * n, reach)),
            "cos_sin": (-np.ones(2 * n), np.ones(2 * n)),
            "target": (target_low, target_high),
            "delta": (target_low - reach, target_high + reach),
        }

    def _make_observation_space(self) -> spaces.Box:
        b = self._bounds()
        parts = ("points", "cos_sin", "target", "delta")
        low = np.concatenate([b[p][0] for p in parts])
        high = np.concatenate([b[p][1] for p in parts])
        # float32 rounding must not push an exact bound outside the space
        return spaces.Box(low.astype(np.float32) - 1e-6, high.astype(np.float32) + 1e-6, dtype=np.float32)

    def _arm_features(self) -> list[float]:
        """Joint positions (base-relative, scaled) followed by cos and sin of the joint angles."""
        bx, by = self.layout.base
        s = self.layout.scale
        features = []
        for x, y in self._points:
            features += [(x - bx) / s, (y - by) / s]
        features += [math.cos(a) for a in self._angles]
        features += [math.sin(a) for a in self._angles]
        return features

    def _get_obs(self) -> np.ndarray:
        bx, by = self.layout.base
        s = self.layout.scale
        tx, ty = self.target
        ex, ey = self._points[-1]
        extra = [(tx - bx) / s, (ty - by) / s, (tx - ex) / s, (ty - ey) / s]
        return np.array(self._arm_features() + extra, dtype=np.float32)

    def _read_arm(self) -> None:
        self._angles = self.arm.angles()
        self._points = self.arm.points()

    # -- dynamics ----------------------------------------------------------------------------
    def _touched_zones(self) -> int:
        if self.penalty_on == "end_effector":
            return self.arm.zones_touched_by_point(self._points[-1])
        return self.arm.zones_touched_by_links()

    def _info(self, distance: float, n_zones: int) -> dict[str, Any]:
        return {
            "distance": distance,
            "is_success": distance < self.reward_spec.target_radius,
            "in_penalty_zone": n_zones > 0,
            "n_penalty_zones": n_zones,
            "penalty_steps": self._penalty_steps,
            "end_effector": np.array(self._points[-1]),
            "target": self.target.copy(),
        }

    def _distance(self) -> float:
        ex, ey = self._points[-1]
        return math.hypot(self.target[0] - ex, self.target[1] - ey)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        options = dict(options or {})
        target = options.pop("target", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}; supported: ['target']")
        if target is not None:
            self.target = np.array(self.layout.check_target(target, "options['target']"))
        elif self.fixed_target is not None:
            self.target = np.array(self.fixed_target)
        else:
            self.target = self.layout.sample_target(self.np_random)
        angles = self.initial_angles
        if self.initial_angle_noise > 0:
            angles = angles + self.np_random.uniform(-self.initial_angle_noise, self.initial_angle_noise, angles.shape)
        self.arm.reset(angles)
        self._read_arm()
        self._penalty_steps = 0
        n_zones = self._touched_zones()
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), self._info(self._distance(), n_zones)

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        if not np.isfinite(action).all():
            raise ValueError(f"action must be finite, got {action}")
        increments = np.clip(action, -1.0, 1.0) * self.max_joint_step
        self.arm.move(increments.tolist())
        self._read_arm()
        distance = self._distance()
        n_zones = self._touched_zones()
        self._penalty_steps += n_zones > 0
        terms = self.reward_spec.terms(distance, n_zones)
        info = self._info(distance, n_zones)
        for name, value in terms.items():
            info["reward_" + name] = value
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), sum(terms.values()), False, False, info

    # -- rendering ---------------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human' to gym.make")
            return None
        if self._renderer is None:
            from sb3_demos_envs.rendering import ArenaRenderer

            self._renderer = ArenaRenderer(
                self.layout, self.reward_spec.target_radius, self.render_mode, self.metadata["render_fps"]
            )
        points = [self.layout.base, *self._points]
        return self._renderer.draw(points, tuple(self.target))

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        # Pygame surfaces do not pickle; a copy re-creates its own. The pymunk space pickles its
        # bodies and constraints but not the solver's warm-start impulse cache, so a copy's next
        # step may differ from the original's by ~1e-6 (a reset makes them identical again).
        state["_renderer"] = None
        return state
