"""Goal-conditioned variant of the Reacher penalty-zone task (for HER)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_demos_envs.reacher_penalty import ReacherPenaltyEnv


class ReacherPenaltyGoalEnv(ReacherPenaltyEnv):
    """
    ## Description
    The task of :class:`ReacherPenaltyEnv` with a `Dict` observation in the layout that
    hindsight experience replay expects (SB3's `HerReplayBuffer`): the target is the desired
    goal, the end effector the achieved goal, and `compute_reward` recomputes rewards for any
    goal, penalty term included.

    ## Action Space
    `Box(-1, 1, (n_joints,), float32)`, as in :class:`ReacherPenaltyEnv`.

    ## Observation Space
    `Dict` with

    | Key | Shape | Content |
    |-----|-------|---------|
    | `observation` | `(4n,)` | joint and end-effector positions, cos and sin of the joint angles |
    | `achieved_goal` | `(2,)` | end-effector position |
    | `desired_goal` | `(2,)` | target position |

    All positions relative to the base, divided by half the arena side (500 px by default).
    `observation` does not contain the target, so relabelled goals stay consistent.

    ## Rewards
    As in :class:`ReacherPenaltyEnv` (sparse by default). The penalty depends only on the
    achieved goal (the end effector), so `penalty_on="arm"` is not supported here.
    `compute_reward(achieved_goal, desired_goal, info)` is vectorised over a leading batch
    axis and ignores `info` (empty dicts are fine).

    ## Starting State
    As in :class:`ReacherPenaltyEnv`; a random target at every reset by default.

    ## Episode End
    As in :class:`ReacherPenaltyEnv`: truncation after 21 steps for the registered id.

    ## Arguments
    | Argument | Default | Description |
    |----------|---------|-------------|
    | `reward_type` | `"sparse"` | `"dense"` or `"sparse"` |
    | `target` | `None` | fixed target (x, y), or `None` for a random target per reset |
    | `**kwargs` | | every other argument of :class:`ReacherPenaltyEnv` |

    ## Version History
    * v0: initial version.
    """

    def __init__(self, reward_type: str = "sparse", target: tuple[float, float] | None = None, **kwargs: Any) -> None:
        if kwargs.get("penalty_on", "end_effector") != "end_effector":
            raise ValueError(
                "ReacherPenaltyGoalEnv computes rewards from achieved goals, so `penalty_on` must be "
                f"'end_effector', got {kwargs['penalty_on']!r}"
            )
        super().__init__(reward_type=reward_type, target=target, **kwargs)

    def _make_observation_space(self) -> spaces.Dict:  # type: ignore[override]
        b = self._bounds()
        arm_low = np.concatenate((b["points"][0], b["cos_sin"][0])).astype(np.float32) - 1e-6
        arm_high = np.concatenate((b["points"][1], b["cos_sin"][1])).astype(np.float32) + 1e-6
        reach = b["points"][1][:2].astype(np.float32) + 1e-6
        target_low, target_high = (x.astype(np.float32) for x in b["target"])
        return spaces.Dict(
            {
                "observation": spaces.Box(arm_low, arm_high, dtype=np.float32),
                "achieved_goal": spaces.Box(-reach, reach, dtype=np.float32),
                "desired_goal": spaces.Box(target_low - 1e-6, target_high + 1e-6, dtype=np.float32),
            }
        )

    def _get_obs(self) -> dict[str, np.ndarray]:  # type: ignore[override]
        bx, by = self.layout.base
        s = self.layout.scale
        ex, ey = self._points[-1]
        tx, ty = self.target
        return {
            "observation": np.array(self._arm_features(), dtype=np.float32),
            "achieved_goal": np.array([(ex - bx) / s, (ey - by) / s], dtype=np.float32),
            "desired_goal": np.array([(tx - bx) / s, (ty - by) / s], dtype=np.float32),
        }

    def compute_reward(self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any) -> np.ndarray:
        """Rewards for goals in observation units, shapes ``(2,)`` or ``(batch, 2)``.

        :return: the rewards, shape ``()`` or ``(batch,)``
        """
        achieved = np.asarray(achieved_goal, dtype=np.float64)
        desired = np.asarray(desired_goal, dtype=np.float64)
        if achieved.shape != desired.shape or achieved.shape[-1:] != (2,):
            raise ValueError(
                "achieved_goal and desired_goal must both have shape (2,) or (batch, 2), "
                f"got {achieved.shape} and {desired.shape}"
            )
        s = self.layout.scale
        distance = np.linalg.norm(achieved - desired, axis=-1) * s
        end_effector = achieved * s + np.asarray(self.layout.base)
        return self.reward_spec.batch(distance, self.layout.zones_containing_batch(end_effector))
