"""The arm and its penalty zones simulated with pymunk.

Each link is a dynamic rigid body carrying a segment shape, joined to its parent (the static
world body for the first link) by a :class:`pymunk.PivotJoint` and driven by a
:class:`pymunk.SimpleMotor`. A joint-increment command is executed as a position servo over
``n_substeps`` physics substeps: before every substep each motor's rate is set to the remaining
angle divided by the remaining time, so the increment is spread over the step and the last
substep closes the residual error. At the end of a step the servo brakes: all body velocities
are set to zero, so the arm rests at the commanded configuration and the joint angles fully
describe the state (the environment stays Markov without velocities in its observation).

A velocity-level solver lets pivots drift apart while links swing fast (up to ~12 px within a
30 degree step at 8 substeps). After each step that drift is projected out (post-stabilisation):
the bodies are re-placed on their pivots at the joint angles the simulation reached, so every
observation is an exact, consistent arm configuration. With the defaults the realised joint
increment matches the command within 0.5 degrees (tested).

The penalty zones are static sensor circles in the same space: they never push the arm, and
overlaps are found with pymunk's queries (a point query for the end effector, a shape query
for the links).

Thread safety: Chipmunk is not thread-safe and pymunk's cffi calls release the GIL, so while one
thread is inside ``cpSpaceStep`` another thread's garbage collection can run the finalisers of
discarded pymunk objects. Building a new space per reset left such garbage behind (the old
space with its bodies, shapes and joints), and collecting it during a step aborted the process
("Aborting due to Chipmunk error ... !space->locked"). So the arm keeps one space, its bodies
and its shapes for its whole life and calls only pymunk's public API; a reset removes the
joints and motors from the space and adds fresh ones, which also clears Chipmunk's warm-start
impulses (a reset arm depends on nothing but its angles). The discarded joints belong to no
space, so their finalisers only free their own memory, safely on any thread (tested with a
thread collecting garbage in a loop).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from itertools import pairwise
from typing import Any, cast

import numpy as np
import pymunk

from sb3_demos_envs.layout import ArenaLayout

_ARM_GROUP = 1  # links share a group: they never collide with each other


# pymunk routes every attribute assignment through a typing mixin's Python ``__setattr__`` that
# only forwards to ``object.__setattr__``: in this hot loop it costs ~20% of an env step, so the
# properties' own setters (and the angle getter) are called directly (same effect).
def _accessor(cls: type, name: str, setter: bool = True) -> Callable[..., Any]:
    prop = cast(property, getattr(cls, name))
    function = prop.fset if setter else prop.fget
    if function is None:
        raise TypeError(f"{cls.__name__}.{name} is not a settable property")
    return function


_set_rate = _accessor(pymunk.SimpleMotor, "rate")
_set_angle = _accessor(pymunk.Body, "angle")
_set_position = _accessor(pymunk.Body, "position")
_set_velocity = _accessor(pymunk.Body, "velocity")
_set_angular_velocity = _accessor(pymunk.Body, "angular_velocity")
_get_angle = _accessor(pymunk.Body, "angle", setter=False)


def _relative(absolute: list[float]) -> list[float]:
    """Relative joint angles from the links' absolute orientations."""
    return [absolute[0]] + [b - a for a, b in pairwise(absolute)]


class PymunkArm:
    """A planar serial arm on a fixed base, with sensor penalty zones.

    :param layout: the task geometry (links, base, zones)
    :param link_radius: thickness of the link segments (matters for zone overlaps of the links)
    :param n_substeps: physics substeps per command
    :param step_duration: simulated seconds per command
    :param solver_iterations: pymunk solver iterations per substep; ``None`` scales them with
        the chain length (``max(10, 8 * n_joints)``), which longer chains need to converge
    """

    def __init__(
        self,
        layout: ArenaLayout,
        link_radius: float = 4.0,
        n_substeps: int = 8,
        step_duration: float = 0.1,
        solver_iterations: int | None = None,
    ) -> None:
        self.layout = layout
        self.n_substeps = n_substeps
        self.dt = step_duration / n_substeps
        self.link_radius = link_radius
        self.solver_iterations = solver_iterations or max(10, 8 * layout.n_joints)
        self._tip = (0.0, layout.link_lengths[-1])
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.iterations = self.solver_iterations
        self.bodies: list[pymunk.Body] = []
        self.links: list[pymunk.Segment] = []
        for length in layout.link_lengths:
            mass = length / 100.0
            body = pymunk.Body(mass, pymunk.moment_for_segment(mass, (0, 0), (0, length), self.link_radius))
            body.center_of_gravity = (0.0, length / 2.0)
            segment = pymunk.Segment(body, (0, 0), (0, length), self.link_radius)
            segment.filter = pymunk.ShapeFilter(group=_ARM_GROUP)
            self.space.add(body, segment)
            self.bodies.append(body)
            self.links.append(segment)
        self.zone_shapes: list[pymunk.Circle] = []
        for x, y, radius in layout.zones:
            zone = pymunk.Circle(self.space.static_body, radius, (x, y))
            zone.sensor = True
            self.space.add(zone)
            self.zone_shapes.append(zone)
        self.pivots: list[pymunk.PivotJoint] = []
        self.motors: list[pymunk.SimpleMotor] = []
        self.reset([0.0] * layout.n_joints)

    def reset(self, angles: Sequence[float] | np.ndarray) -> None:
        """Put the arm at rest at ``angles`` with fresh joints and motors (no warm-start impulses).

        The space, the bodies and the shapes are kept (see the module docstring); the old joints
        and motors are removed from the space before new ones are added, so the arm's state
        afterwards depends on nothing but ``angles`` (same seed, same trajectory).
        """
        if self.pivots:
            self.space.remove(*self.pivots, *self.motors)
        self.set_angles([0.0] * self.layout.n_joints)  # joints are anchored in the vertical pose
        self.pivots, self.motors = [], []
        parent = self.space.static_body
        anchor = self.layout.base
        for body, length in zip(self.bodies, self.layout.link_lengths, strict=True):
            pivot = pymunk.PivotJoint(parent, body, anchor)
            motor = pymunk.SimpleMotor(parent, body, 0.0)
            self.space.add(pivot, motor)
            self.pivots.append(pivot)
            self.motors.append(motor)
            parent = body
            anchor = (anchor[0], anchor[1] + length)
        self.set_angles(angles)

    def set_angles(self, angles: Sequence[float] | np.ndarray) -> None:
        """Place the arm at rest at the given relative joint angles."""
        phi = 0.0
        x, y = self.layout.base
        for body, angle, length in zip(self.bodies, angles, self.layout.link_lengths, strict=True):
            phi += float(angle)
            _set_angle(body, phi)
            _set_position(body, (x, y))
            _set_velocity(body, (0.0, 0.0))
            _set_angular_velocity(body, 0.0)
            x, y = x - length * math.sin(phi), y + length * math.cos(phi)

    def angles(self) -> list[float]:
        """Relative joint angles, read from the bodies' orientations.

        :return: the relative joint angles (radians)
        """
        return _relative([_get_angle(body) for body in self.bodies])

    def points(self) -> list[tuple[float, float]]:
        """Positions of every moving joint and of the end effector (the base excluded).

        :return: ``(x, y)`` of every moving joint, then of the end effector
        """
        points = [tuple(body.position) for body in self.bodies[1:]]
        tip = self.bodies[-1].local_to_world(self._tip)
        points.append((tip[0], tip[1]))
        return points  # type: ignore[return-value]

    def move(self, increments: Sequence[float]) -> None:
        """Execute relative joint increments (radians) with the servo described above."""
        start = self.angles()
        targets = [a + d for a, d in zip(start, increments, strict=True)]
        n = self.n_substeps
        current = start
        for k in range(n):
            remaining = (n - k) * self.dt
            for motor, target, angle in zip(self.motors, targets, current, strict=True):
                # SimpleMotor drives parent.w - child.w to `rate`, hence the sign.
                _set_rate(motor, (angle - target) / remaining)
            self.space.step(self.dt)
            current = self.angles()
        self.set_angles(current)

    def zones_touched_by_point(self, point: tuple[float, float]) -> int:
        """Number of zones containing ``point`` (pymunk point queries).

        :return: the number of zones
        """
        return sum(zone.point_query(point).distance <= 0.0 for zone in self.zone_shapes)

    def zones_touched_by_links(self) -> int:
        """Number of zones overlapped by any link (pymunk shape queries).

        :return: the number of zones
        """
        for body in self.bodies:
            self.space.reindex_shapes_for_body(body)
        touched: set[int] = set()
        zone_ids = {id(zone): i for i, zone in enumerate(self.zone_shapes)}
        for link in self.links:
            for hit in self.space.shape_query(link):
                if id(hit.shape) in zone_ids:
                    touched.add(zone_ids[id(hit.shape)])
        return len(touched)
