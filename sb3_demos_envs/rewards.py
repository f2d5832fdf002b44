"""Reward functions of the Reacher penalty-zone tasks (the source report's definitions).

* ``"dense"``: ``dense_reward_scale / sqrt(d**2 + 1)`` plus ``zone_penalty`` for *each* zone
  that is touched.
* ``"sparse"``: ``success_reward`` if ``d < target_radius``; otherwise ``zone_penalty`` if any
  zone is touched; otherwise ``step_reward``.

``d`` is the end-effector-to-target distance after the action. :meth:`RewardSpec.terms`
returns the reward split into named terms that sum to the reward (the env puts them in
``info`` as ``reward_<term>``); :meth:`RewardSpec.batch` is the vectorised form used by
``compute_reward`` of the goal-conditioned env.

>>> spec = RewardSpec("sparse")
>>> spec.terms(10.0, 0)
{'success': 20.0, 'penalty': 0.0, 'step': 0.0}
>>> spec.terms(100.0, 1)
{'success': 0.0, 'penalty': -5.0, 'step': 0.0}
>>> spec.batch(np.array([10.0, 100.0, 100.0]), np.array([0, 1, 0])).tolist()
[20.0, -5.0, -1.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

REWARD_TYPES = ("dense", "sparse")


@dataclass(frozen=True)
class RewardSpec:
    """Reward constants of the task.

    :param reward_type: ``"dense"`` or ``"sparse"``
    :param target_radius: distance under which the end effector is on target (success)
    :param dense_reward_scale: numerator of the dense distance term
    :param zone_penalty: reward added for a touched zone (negative)
    :param success_reward: sparse reward on target
    :param step_reward: sparse reward elsewhere (outside zones)
    """

    reward_type: str = "dense"
    target_radius: float = 30.0
    dense_reward_scale: float = 100.0
    zone_penalty: float = -5.0
    success_reward: float = 20.0
    step_reward: float = -1.0

    def __post_init__(self) -> None:
        if self.reward_type not in REWARD_TYPES:
            raise ValueError(f"`reward_type` must be one of {REWARD_TYPES}, got {self.reward_type!r}")
        for name in ("target_radius", "dense_reward_scale", "zone_penalty", "success_reward", "step_reward"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"`{name}` must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        if self.target_radius <= 0:
            raise ValueError(f"`target_radius` must be > 0, got {self.target_radius}")

    @property
    def term_names(self) -> tuple[str, ...]:
        """The names of the reward terms, in the order of :meth:`terms`.

        :return: the names of the reward terms
        """
        return ("distance", "penalty") if self.reward_type == "dense" else ("success", "penalty", "step")

    def terms(self, distance: float, n_zones: int) -> dict[str, float]:
        """Reward terms for one transition (they sum to the reward).

        :return: the named terms
        """
        if self.reward_type == "dense":
            return {
                "distance": self.dense_reward_scale / math.sqrt(distance * distance + 1.0),
                "penalty": self.zone_penalty * n_zones,
            }
        if distance < self.target_radius:
            return {"success": self.success_reward, "penalty": 0.0, "step": 0.0}
        if n_zones > 0:
            return {"success": 0.0, "penalty": self.zone_penalty, "step": 0.0}
        return {"success": 0.0, "penalty": 0.0, "step": self.step_reward}

    def batch(self, distance: np.ndarray, n_zones: np.ndarray) -> np.ndarray:
        """Rewards for arrays of distances and touched-zone counts (same shapes).

        :return: the rewards, same shape
        """
        distance = np.asarray(distance, dtype=np.float64)
        n_zones = np.asarray(n_zones)
        if self.reward_type == "dense":
            return self.dense_reward_scale / np.sqrt(distance**2 + 1.0) + self.zone_penalty * n_zones
        return np.where(
            distance < self.target_radius,
            self.success_reward,
            np.where(n_zones > 0, self.zone_penalty, self.step_reward),
        )
