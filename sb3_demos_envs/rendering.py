"""Drawing of the arena with pygame (the optional ``render`` extra), imported lazily."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from sb3_demos_envs.layout import ArenaLayout

_BACKGROUND = (245, 245, 245)
_ZONE = (220, 60, 60)
_TARGET = (40, 170, 70)
_LINK = (40, 70, 160)
_JOINT = (20, 20, 20)


def _import_pygame() -> Any:
    try:
        import pygame
    except ImportError as error:
        raise ImportError("rendering the Reacher envs needs pygame: pip install 'sb3-demos[render]'") from error
    return pygame


class ArenaRenderer:
    """Draws the arm, the target disc and the penalty zones, y up, scaled to ``size`` pixels.

    :param layout: task geometry
    :param target_radius: radius of the drawn target disc (the success radius)
    :param render_mode: ``"rgb_array"`` (return frames) or ``"human"`` (a window)
    :param render_fps: frame rate of the ``"human"`` window
    :param size: side of the square frame in pixels
    """

    def __init__(self, layout: ArenaLayout, target_radius: float, render_mode: str, render_fps: int, size: int = 500) -> None:
        self.pygame = _import_pygame()
        self.layout = layout
        self.target_radius = target_radius
        self.render_mode = render_mode
        self.render_fps = render_fps
        self.size = size
        self.zoom = size / layout.arena_size
        self.window: Any = None
        self.clock: Any = None
        if render_mode == "human":
            self.pygame.init()
            self.pygame.display.init()
            self.window = self.pygame.display.set_mode((size, size))
            self.clock = self.pygame.time.Clock()
        self.canvas = self.pygame.Surface((size, size))

    def _px(self, point: Sequence[float]) -> tuple[int, int]:
        return round(point[0] * self.zoom), round(self.size - point[1] * self.zoom)

    def draw(self, points: Sequence[Sequence[float]], target: Sequence[float]) -> np.ndarray | None:
        """Draw one frame; ``points`` are the base, the joints and the end effector.

        :return: the frame (``rgb_array``) or ``None`` (``human``)
        """
        pg = self.pygame
        canvas = self.canvas
        canvas.fill(_BACKGROUND)
        for x, y, radius in self.layout.zones:
            pg.draw.circle(canvas, _ZONE, self._px((x, y)), max(1, int(radius * self.zoom)))
        pg.draw.circle(canvas, _TARGET, self._px(target), max(1, int(self.target_radius * self.zoom)))
        pixels = [self._px(p) for p in points]
        pg.draw.lines(canvas, _LINK, False, pixels, max(3, int(10 * self.zoom)))
        for pixel in pixels:
            pg.draw.circle(canvas, _JOINT, pixel, max(4, int(10 * self.zoom)))
        if self.render_mode == "human":
            self.window.blit(canvas, canvas.get_rect())
            pg.event.pump()
            pg.display.update()
            self.clock.tick(self.render_fps)
            return None
        return np.transpose(np.array(pg.surfarray.pixels3d(canvas)), axes=(1, 0, 2)).copy()

    def close(self) -> None:
        if self.window is not None:
            self.pygame.display.quit()
            self.pygame.quit()
            self.window = None
