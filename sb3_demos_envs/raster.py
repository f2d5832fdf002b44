"""A small NumPy rasteriser of the arena, for pixel observations (no pygame, no display)."""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from sb3_demos_envs.layout import ArenaLayout

BACKGROUND = (245, 245, 245)
ZONE = (220, 60, 60)
TARGET = (40, 170, 70)
LINK = (40, 70, 160)
END_EFFECTOR = (20, 20, 20)


class ArenaRaster:
    """Draws the penalty zones, the target disc, the links and the end effector into a ``size x size x 3`` uint8 image.

    Pixel ``(row, col)`` shows the arena point at its centre, row 0 at the top (y up in the
    world). Everything is drawn at least one pixel wide, whatever the resolution: links with a
    half-width of ``max(12, pixel)`` arena units, the end effector as a disc of ``max(20, 1.5 pixel)``.

    :param layout: the task geometry
    :param target_radius: radius of the target disc (the success radius)
    :param size: side of the image in pixels
    """

    def __init__(self, layout: ArenaLayout, target_radius: float, size: int) -> None:
        self.layout = layout
        self.target_radius = float(target_radius)
        self.size = size
        pixel = layout.arena_size / size
        centres = (np.arange(size) + 0.5) * pixel
        self.x = np.broadcast_to(centres[None, :], (size, size))
        self.y = np.broadcast_to(layout.arena_size - centres[:, None], (size, size))
        self.link_half_width = max(12.0, pixel)
        self.effector_radius = max(20.0, 1.5 * pixel)
        self.background = np.empty((size, size, 3), dtype=np.uint8)
        self.background[:] = BACKGROUND
        for zx, zy, radius in layout.zones:
            self._paint_disc(self.background, zx, zy, max(radius, pixel / 2), ZONE)

    def _window(self, x_low: float, x_high: float, y_low: float, y_high: float) -> tuple[slice, slice]:
        """The rows and columns whose pixel centres can lie in the box (clipped to the image)."""
        pixel = self.layout.arena_size / self.size
        arena = self.layout.arena_size
        rows = slice(max(0, int((arena - y_high) / pixel)), min(self.size, int((arena - y_low) / pixel) + 2))
        cols = slice(max(0, int(x_low / pixel)), min(self.size, int(x_high / pixel) + 2))
        return rows, cols

    def _paint_disc(self, frame: np.ndarray, cx: float, cy: float, radius: float, colour: tuple[int, int, int]) -> None:
        rows, cols = self._window(cx - radius, cx + radius, cy - radius, cy + radius)
        x, y = self.x[rows, cols], self.y[rows, cols]
        frame[rows, cols][(x - cx) ** 2 + (y - cy) ** 2 <= radius**2] = colour

    def _paint_segment(self, frame: np.ndarray, a: Sequence[float], b: Sequence[float]) -> None:
        w = self.link_half_width
        rows, cols = self._window(min(a[0], b[0]) - w, max(a[0], b[0]) + w, min(a[1], b[1]) - w, max(a[1], b[1]) + w)
        x, y = self.x[rows, cols], self.y[rows, cols]
        ax, ay = a
        dx, dy = b[0] - ax, b[1] - ay
        length2 = dx * dx + dy * dy
        t = np.zeros_like(x) if length2 == 0 else np.clip(((x - ax) * dx + (y - ay) * dy) / length2, 0.0, 1.0)
        frame[rows, cols][(x - ax - t * dx) ** 2 + (y - ay - t * dy) ** 2 <= w**2] = LINK

    def draw(self, points: Sequence[Sequence[float]], target: Sequence[float]) -> np.ndarray:
        """One frame; ``points`` are the base, the joints and the end effector (world coordinates).

        Each shape is computed only over the pixels of its bounding box.

        :return: a new ``(size, size, 3)`` uint8 array
        """
        frame = self.background.copy()
        pixel = self.layout.arena_size / self.size
        self._paint_disc(frame, target[0], target[1], max(self.target_radius, pixel / 2), TARGET)
        for a, b in itertools.pairwise(points):
            self._paint_segment(frame, a, b)
        self._paint_disc(frame, points[-1][0], points[-1][1], self.effector_radius, END_EFFECTOR)
        return frame
