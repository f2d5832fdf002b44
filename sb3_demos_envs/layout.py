"""Geometry of a Reacher-with-penalty-zones task: arena, arm, zones and target region.

The layout is shared by the environment (which simulates it) and the IK expert (which plans
in it), so both agree exactly on link lengths, zone positions and reachable area.
World frame: origin at the arena's bottom-left corner, x right, y up, units = pixels of the
source report. The report quotes *screen* coordinates (y down); ``y_world = arena_size - y_screen``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sb3_demos_envs.kinematics import reach_limits

ArenaPoint = tuple[float, float]
Zone = tuple[float, float, float]

#: The report's default layout, in world coordinates.
DEFAULT_ARENA_SIZE = 1000.0
DEFAULT_BASE: ArenaPoint = (500.0, 500.0)
DEFAULT_LINK_LENGTHS: tuple[float, ...] = (200.0, 140.0, 100.0)
#: Screen (365, 405) and (85, 405), radius 50: 95 px above the base, 135 px and 415 px to its left.
DEFAULT_ZONES: tuple[Zone, ...] = ((365.0, 595.0, 50.0), (85.0, 595.0, 50.0))
#: Screen (250, 750): 250 px left of and 250 px below the base.
DEFAULT_TARGET: ArenaPoint = (250.0, 250.0)


def _finite_float(value: object, name: str) -> float:
    try:
        result = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as error:
        raise TypeError(f"`{name}` must be a number, got {value!r}") from error
    if not math.isfinite(result):
        raise ValueError(f"`{name}` must be finite, got {value!r}")
    return result


def _point(value: object, name: str) -> ArenaPoint:
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)) or len(value) != 2:
        raise ValueError(f"`{name}` must be a pair (x, y), got {value!r}")
    return (_finite_float(value[0], f"{name}[0]"), _finite_float(value[1], f"{name}[1]"))


@dataclass(frozen=True)
class ArenaLayout:
    """Validated geometry of the task.

    :param link_lengths: length of each link, at least two links, all > 0
    :param base: position of the first joint (fixed to the world)
    :param zones: penalty zones as ``(x, y, radius)``, radius > 0 (may be empty)
    :param arena_size: side of the square arena; the base and the target must lie inside it
    """

    link_lengths: tuple[float, ...] = DEFAULT_LINK_LENGTHS
    base: ArenaPoint = DEFAULT_BASE
    zones: tuple[Zone, ...] = DEFAULT_ZONES
    arena_size: float = DEFAULT_ARENA_SIZE

    def __post_init__(self) -> None:
        if isinstance(self.link_lengths, (str, bytes)) or not isinstance(self.link_lengths, (Sequence, np.ndarray)):
            raise TypeError(f"`link_lengths` must be a sequence of numbers, got {self.link_lengths!r}")
        lengths = tuple(_finite_float(x, f"link_lengths[{i}]") for i, x in enumerate(self.link_lengths))
        if len(lengths) < 2:
            raise ValueError(f"`link_lengths` needs at least 2 links, got {len(lengths)}")
        if min(lengths) <= 0:
            raise ValueError(f"`link_lengths` must all be > 0, got {lengths}")
        arena_size = _finite_float(self.arena_size, "arena_size")
        if arena_size <= 0:
            raise ValueError(f"`arena_size` must be > 0, got {arena_size}")
        base = _point(self.base, "base")
        if not (0 <= base[0] <= arena_size and 0 <= base[1] <= arena_size):
            raise ValueError(f"`base` {base} lies outside the arena [0, {arena_size}]^2")
        if isinstance(self.zones, (str, bytes)) or not isinstance(self.zones, (Sequence, np.ndarray)):
            raise TypeError(f"`zones` must be a sequence of (x, y, radius), got {self.zones!r}")
        zones = []
        for i, zone in enumerate(self.zones):
            if isinstance(zone, (str, bytes)) or not isinstance(zone, (Sequence, np.ndarray)) or len(zone) != 3:
                raise ValueError(f"`zones[{i}]` must be (x, y, radius), got {zone!r}")
            x, y, radius = (_finite_float(v, f"zones[{i}]") for v in zone)
            if radius <= 0:
                raise ValueError(f"`zones[{i}]` radius must be > 0, got {radius}")
            zones.append((x, y, radius))
        object.__setattr__(self, "link_lengths", lengths)
        object.__setattr__(self, "base", base)
        object.__setattr__(self, "zones", tuple(zones))
        object.__setattr__(self, "arena_size", arena_size)

    @property
    def n_joints(self) -> int:
        """The number of joints (links).

        :return: the number of joints
        """
        return len(self.link_lengths)

    @property
    def reach(self) -> tuple[float, float]:
        """Inner and outer radius of the reachable annulus around the base.

        :return: ``(inner, outer)`` radii
        """
        return reach_limits(np.asarray(self.link_lengths))

    @property
    def scale(self) -> float:
        """Length that maps positions to observation units: half the arena side.

        :return: the length, world units
        """
        return self.arena_size / 2.0

    def check_target(self, target: object, name: str = "target") -> ArenaPoint:
        """Validate a target position: a finite pair inside the arena.

        :return: the target as a float array of shape ``(2,)``
        """
        point = _point(target, name)
        if not (0 <= point[0] <= self.arena_size and 0 <= point[1] <= self.arena_size):
            raise ValueError(f"`{name}` {point} lies outside the arena [0, {self.arena_size}]^2")
        return point

    def zones_containing(self, point: np.ndarray) -> int:
        """Number of zones whose closed disc contains ``point`` (shape ``(2,)``).

        :return: the number of zones
        """
        return sum((point[0] - x) ** 2 + (point[1] - y) ** 2 <= r * r for x, y, r in self.zones)

    def zones_containing_batch(self, points: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`zones_containing` for ``points`` of shape ``(..., 2)``.

        :return: the counts, shape ``(...)``
        """
        count = np.zeros(points.shape[:-1], dtype=np.int64)
        for x, y, r in self.zones:
            count += (points[..., 0] - x) ** 2 + (points[..., 1] - y) ** 2 <= r * r
        return count

    def sample_target(self, rng: np.random.Generator) -> np.ndarray:
        """A target uniform over the reachable area that lies in the arena and outside every zone.

        :return: the target, world units
        """
        r_min, r_max = self.reach
        for _ in range(10_000):
            radius = math.sqrt(rng.uniform(r_min**2, r_max**2))
            angle = rng.uniform(-math.pi, math.pi)
            point = np.array([self.base[0] + radius * math.cos(angle), self.base[1] + radius * math.sin(angle)])
            inside_arena = 0 <= point[0] <= self.arena_size and 0 <= point[1] <= self.arena_size
            if inside_arena and self.zones_containing(point) == 0:
                return point
        raise ValueError("no reachable target outside the zones: check `zones`, `base` and `link_lengths`")
