"""The Reacher penalty-zone task seen through a camera: uint8 images instead of the state vector."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_demos_envs.raster import ArenaRaster
from sb3_demos_envs.reacher_penalty import ReacherPenaltyEnv


class ReacherPenaltyPixelsEnv(ReacherPenaltyEnv):
    """
    ## Description
    The task of :class:`ReacherPenaltyEnv` observed as a top-down image of the whole arena: the
    penalty zones (red), the target disc (green), the links (blue) and the end effector (black)
    on a light background, drawn by a NumPy rasteriser (no pygame, no display, the same image for
    the same state). The simulator's state stays readable on the unwrapped env (`target`,
    `_points`, `_angles`), which is what a privileged expert acts from.

    ## Action Space
    `Box(-1, 1, (n_joints,), float32)`, as in :class:`ReacherPenaltyEnv`.

    ## Observation Space
    `Box(0, 255, (image_size, image_size, 3), uint8)`, channel-last (SB3 transposes it with
    `VecTransposeImage`). Row 0 is the top of the arena. At the default 64 x 64 a pixel covers
    15.6 x 15.6 arena units: the target disc (radius 30) is about 4 pixels across, a link 2.

    ## Rewards
    As in :class:`ReacherPenaltyEnv` (sparse for the registered pixel ids).

    ## Starting State
    As in :class:`ReacherPenaltyEnv`.

    ## Episode End
    As in :class:`ReacherPenaltyEnv`: truncation after 21 steps for the registered ids.

    ## Arguments
    | Argument | Default | Description |
    |----------|---------|-------------|
    | `image_size` | `64` | side of the square observation image, in pixels (>= 16) |
    | `reward_type` | `"sparse"` | `"dense"` or `"sparse"` |
    | `**kwargs` | | every other argument of :class:`ReacherPenaltyEnv` |

    ## Version History
    * v0: initial version.
    """

    def __init__(self, image_size: int = 64, reward_type: str = "sparse", **kwargs: Any) -> None:
        if isinstance(image_size, bool) or not isinstance(image_size, int) or image_size < 16:
            raise ValueError(f"`image_size` must be an integer >= 16, got {image_size!r}")
        self.image_size = image_size
        self._raster: ArenaRaster | None = None
        super().__init__(reward_type=reward_type, **kwargs)

    def _make_observation_space(self) -> spaces.Box:  # type: ignore[override]
        return spaces.Box(0, 255, (self.image_size, self.image_size, 3), np.uint8)

    def _get_obs(self) -> np.ndarray:
        if self._raster is None:
            self._raster = ArenaRaster(self.layout, self.reward_spec.target_radius, self.image_size)
        return self._raster.draw([self.layout.base, *self._points], tuple(self.target))

    def state_observation(self) -> np.ndarray:
        """The state vector :class:`ReacherPenaltyEnv` observes (what a privileged expert reads).

        :return: ``(4 * n_joints + 4,)`` float32
        """
        return ReacherPenaltyEnv._get_obs(self)
