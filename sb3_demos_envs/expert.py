"""Inverse-kinematics expert for the Reacher penalty-zone envs.

The expert reads the task geometry from the env once, then acts from observations alone. At
every step it

1. plans an end-effector route to the target that keeps ``zone_margin`` clear of every penalty
   zone (and of the unreachable disc around the base, if the arm has one): the shortest path in
   a visibility graph whose nodes are rings of points around the inflated zones; the straight
   segment is used whenever it is clear. Nothing about the default layout is hard-coded;
2. moves the end effector at most ``max_cartesian_step`` along that route (past waypoints),
   solving the inverse kinematics with damped least squares (a regularised
   Moore-Penrose pseudo-inverse of the Jacobian) iterated on the exact forward kinematics;
3. shortens the move until no joint needs more than the env's maximum increment, so the end
   effector lands on the planned, zone-free segment.

It follows SB3's ``predict`` protocol, batched and unbatched, so ``evaluate_policy``, demo
collection and residual wrappers accept it like a trained model.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_demos_envs.kinematics import end_effector_and_jacobian
from sb3_demos_envs.layout import ArenaLayout


def _segment_clearance(start: np.ndarray, end: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """Distance from each circle centre to each segment: ``(n_segments, n_circles)``.

    :param start: ``(n_segments, 2)``
    :param end: ``(n_segments, 2)``
    :param centres: ``(n_circles, 2)``
    """
    direction = end - start
    length_sq = np.maximum(np.einsum("ij,ij->i", direction, direction), 1e-12)
    rel = centres[None, :, :] - start[:, None, :]
    t = np.clip(np.einsum("ijk,ik->ij", rel, direction) / length_sq[:, None], 0.0, 1.0)
    closest = start[:, None, :] + t[..., None] * direction[:, None, :]
    return np.linalg.norm(centres[None, :, :] - closest, axis=-1)


class IKExpert:
    """Damped least-squares IK expert that routes the end effector around the penalty zones.

    :param env: a Reacher penalty env (wrapped or not, or a VecEnv of them) to read the
        geometry, the maximum joint step and the observation layout from
    :param zone_margin: clearance kept between the planned route and every zone edge, in px
    :param max_cartesian_step: longest end-effector move per step, in px
    :param n_ring_nodes: waypoints on the ring around each obstacle
    :param damping: damping of the least-squares IK, in px
    :param ik_iterations: Newton iterations of the IK per step
    """

    def __init__(
        self,
        env: Any,
        zone_margin: float = 30.0,
        max_cartesian_step: float = 120.0,
        n_ring_nodes: int = 16,
        damping: float = 10.0,
        ik_iterations: int = 10,
    ) -> None:
        if hasattr(env, "get_attr") and not isinstance(env, gym.Env):  # a VecEnv
            layout, max_joint_step = env.get_attr("layout", [0])[0], env.get_attr("max_joint_step", [0])[0]
            observation_space = env.observation_space
        else:
            base_env = env.unwrapped if isinstance(env, gym.Env) else env
            if not hasattr(base_env, "layout") or not hasattr(base_env, "max_joint_step"):
                raise TypeError(f"IKExpert needs a Reacher penalty env (with `layout`), got {type(base_env).__name__}")
            layout, max_joint_step = base_env.layout, base_env.max_joint_step
            observation_space = base_env.observation_space
        for name, value in (("zone_margin", zone_margin), ("max_cartesian_step", max_cartesian_step), ("damping", damping)):
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ValueError(f"`{name}` must be a finite number >= 0, got {value!r}")
        if max_cartesian_step <= 0:
            raise ValueError(f"`max_cartesian_step` must be > 0, got {max_cartesian_step}")
        if not isinstance(n_ring_nodes, int) or n_ring_nodes < 6:
            raise ValueError(f"`n_ring_nodes` must be an integer >= 6, got {n_ring_nodes!r}")
        if not isinstance(ik_iterations, int) or ik_iterations < 1:
            raise ValueError(f"`ik_iterations` must be an integer >= 1, got {ik_iterations!r}")
        self.layout: ArenaLayout = layout
        self.max_joint_step = float(max_joint_step)
        self.goal_conditioned = isinstance(observation_space, spaces.Dict)
        self.observation_space = observation_space
        self.zone_margin = float(zone_margin)
        self.max_cartesian_step = float(max_cartesian_step)
        self.damping = float(damping)
        self.ik_iterations = ik_iterations
        self._lengths = np.asarray(layout.link_lengths)
        self._base = np.asarray(layout.base)
        self._build_graph(n_ring_nodes)

    # -- planning ----------------------------------------------------------------------------
    def _build_graph(self, n_ring_nodes: int) -> None:
        r_min, r_max = self.layout.reach
        obstacles = [(x, y, r + self.zone_margin) for x, y, r in self.layout.zones]
        if r_min > 0:
            obstacles.append((*self.layout.base, r_min + self.zone_margin / 3))
        self._centres = np.array([o[:2] for o in obstacles]).reshape(-1, 2)
        self._radii = np.array([o[2] for o in obstacles])
        angles = np.linspace(0.0, 2 * math.pi, n_ring_nodes, endpoint=False)
        ring = np.stack((np.cos(angles), np.sin(angles)), axis=-1)
        # nodes slightly outside each inflated circle, so chords between neighbours clear it
        nodes = [
            c + ring * (r / math.cos(math.pi / n_ring_nodes) * 1.02) for c, r in zip(self._centres, self._radii, strict=True)
        ]
        candidates = np.concatenate(nodes) if nodes else np.zeros((0, 2))
        from_base = np.linalg.norm(candidates - self._base, axis=-1)
        keep = (from_base <= r_max - 5.0) & (from_base >= r_min + 1.0)
        if len(self._centres):
            inside = np.linalg.norm(candidates[:, None] - self._centres[None], axis=-1) < self._radii[None]
            keep &= ~inside.any(axis=1)
        self._nodes = candidates[keep]
        k = len(self._nodes)
        distance = np.full((k, k), np.inf)
        if k:
            i, j = np.triu_indices(k, 1)
            clear = (_segment_clearance(self._nodes[i], self._nodes[j], self._centres) >= self._radii - 1e-9).all(axis=1)
            lengths = np.linalg.norm(self._nodes[i] - self._nodes[j], axis=-1)
            distance[i[clear], j[clear]] = lengths[clear]
            distance[j[clear], i[clear]] = lengths[clear]
            np.fill_diagonal(distance, 0.0)
            for m in range(k):  # Floyd-Warshall: all-pairs shortest paths of the static graph
                distance = np.minimum(distance, distance[:, m : m + 1] + distance[m : m + 1, :])
        self._node_distance = distance

    def waypoint(self, end_effector: np.ndarray, target: np.ndarray) -> np.ndarray:
        """First point of the shortest zone-free route from ``end_effector`` to ``target``.

        :return: the next point to head for, world units
        """
        if not len(self._centres):
            return target
        # obstacles shrink so that neither end point lies inside one (e.g. after a noisy step)
        radii = np.minimum(
            self._radii,
            0.999
            * np.minimum(
                np.linalg.norm(end_effector - self._centres, axis=-1), np.linalg.norm(target - self._centres, axis=-1)
            ),
        )
        ends = np.stack((end_effector, target))
        if (_segment_clearance(ends[:1], ends[1:], self._centres) >= radii).all() or not len(self._nodes):
            return target
        k = len(self._nodes)
        starts = np.concatenate((np.repeat(end_effector[None], k, 0), self._nodes))
        stops = np.concatenate((self._nodes, np.repeat(target[None], k, 0)))
        clear = (_segment_clearance(starts, stops, self._centres) >= radii).all(axis=1)
        lengths = np.where(clear, np.linalg.norm(stops - starts, axis=-1), np.inf)
        cost = lengths[:k, None] + self._node_distance + lengths[None, k:]
        first, _ = np.unravel_index(np.argmin(cost), cost.shape)
        if not np.isfinite(cost.flat[np.argmin(cost)]):
            return target  # no route in the graph: head straight for the target
        return self._nodes[first]

    # -- inverse kinematics ------------------------------------------------------------------
    def _solve(self, angles: np.ndarray, goal: np.ndarray) -> np.ndarray:
        q = angles.copy()  # damped least squares
        damping = self.damping**2 * np.eye(2)
        for _ in range(self.ik_iterations):
            end_effector, jac = end_effector_and_jacobian(q, self._lengths, self._base)
            error = goal - end_effector
            if error @ error < 1e-4:
                break
            q = q + jac.T @ np.linalg.solve(jac @ jac.T + damping, error)
        return q - angles

    def act(self, angles: np.ndarray, end_effector: np.ndarray, target: np.ndarray) -> np.ndarray:
        """Normalised action for one state given in world units.

        :return: the normalised action
        """
        goal, budget = end_effector, self.max_cartesian_step
        for _ in range(8):  # advance along the planned polyline, past waypoints, up to the budget
            waypoint = self.waypoint(goal, target)
            leg = waypoint - goal
            length = float(np.linalg.norm(leg))
            if length >= budget:
                goal = goal + leg * (budget / length)
                break
            goal, budget = waypoint, budget - length
            if waypoint is target:
                break
        move = goal - end_effector
        for _ in range(6):
            increments = self._solve(angles, end_effector + move)
            excess = float(np.abs(increments).max()) / self.max_joint_step
            if excess <= 1.0:
                break
            move *= min(0.95 / excess, 0.9)
        return np.clip(increments / self.max_joint_step, -1.0, 1.0).astype(np.float32)

    # -- SB3 protocol ------------------------------------------------------------------------
    def _parse(self, observation: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        n = self.layout.n_joints
        if self.goal_conditioned:
            if not isinstance(observation, dict) or "observation" not in observation or "desired_goal" not in observation:
                raise ValueError(
                    "IKExpert for a goal-conditioned env needs dict observations with 'observation' and 'desired_goal'"
                )
            arm = np.asarray(observation["observation"], dtype=np.float64)
            target = np.asarray(observation["desired_goal"], dtype=np.float64)
        else:
            obs = np.asarray(observation, dtype=np.float64)
            arm, target = obs[..., : 4 * n], obs[..., 4 * n : 4 * n + 2]
            expected = 4 * n + 4
            if obs.shape[-1:] != (expected,):
                raise ValueError(f"IKExpert expects observations of size {expected} for {n} joints, got shape {obs.shape}")
        single = arm.ndim == 1
        if arm.shape[-1:] != (4 * n,) or target.shape[-1:] != (2,) or arm.ndim > 2 or arm.shape[:-1] != target.shape[:-1]:
            raise ValueError(f"IKExpert got observation parts of shapes {arm.shape} and {target.shape} for {n} joints")
        arm, target = np.atleast_2d(arm), np.atleast_2d(target)
        scale = self.layout.scale
        angles = np.arctan2(arm[:, 3 * n : 4 * n], arm[:, 2 * n : 3 * n])
        end_effector = arm[:, 2 * n - 2 : 2 * n] * scale + self._base
        return angles, end_effector, target * scale + self._base, single

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Actions for one observation or a batch, SB3-style; the expert is deterministic.

        :return: the action(s) in [-1, 1] and ``None`` (no recurrent state)
        """
        angles, end_effector, target, single = self._parse(observation)
        actions = np.stack([self.act(q, e, t) for q, e, t in zip(angles, end_effector, target, strict=True)])
        return (actions[0] if single else actions), state
