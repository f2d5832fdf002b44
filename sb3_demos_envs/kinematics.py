"""Planar serial-arm kinematics in NumPy (no physics).

Conventions used across the package: world frame with x to the right and y up, angles in
radians, joint angles *relative* (each link to its parent), angle 0 = the first link points
straight up (+y) and positive angles turn counter-clockwise. Link ``i`` therefore points along
``(-sin(phi_i), cos(phi_i))`` with ``phi_i = q_0 + ... + q_i``.

>>> import numpy as np
>>> points = forward_kinematics(np.zeros(3), np.array([200.0, 140.0, 100.0]), np.array([500.0, 500.0]))
>>> points[-1].tolist()
[500.0, 940.0]
"""

from __future__ import annotations

import numpy as np


def absolute_angles(angles: np.ndarray) -> np.ndarray:
    """Absolute link angles ``phi`` from relative joint angles ``q`` (last axis = joints).

    :return: the absolute angles, same shape
    """
    return np.cumsum(angles, axis=-1)


def forward_kinematics(angles: np.ndarray, link_lengths: np.ndarray, base: np.ndarray) -> np.ndarray:
    """Positions of the base, every joint and the end effector.

    :param angles: relative joint angles, shape ``(..., n_joints)``
    :param link_lengths: shape ``(n_joints,)``
    :param base: position of the first joint, shape ``(2,)``
    :return: shape ``(..., n_joints + 1, 2)``; index 0 is the base, index -1 the end effector
    """
    phi = absolute_angles(angles)
    steps = np.stack((-np.sin(phi), np.cos(phi)), axis=-1) * link_lengths[:, None]
    cumulative = np.cumsum(steps, axis=-2)
    zero = np.zeros((*cumulative.shape[:-2], 1, 2))
    return base + np.concatenate((zero, cumulative), axis=-2)


def jacobian(angles: np.ndarray, link_lengths: np.ndarray) -> np.ndarray:
    """Jacobian of the end-effector position with respect to the relative joint angles.

    :param angles: shape ``(..., n_joints)``
    :param link_lengths: shape ``(n_joints,)``
    :return: shape ``(..., 2, n_joints)``

    >>> import numpy as np
    >>> (jacobian(np.zeros(2), np.array([1.0, 1.0])) + 0.0).tolist()
    [[-2.0, -1.0], [0.0, 0.0]]
    """
    phi = absolute_angles(angles)
    # d(end effector)/d(phi_k) for the link k alone, then a reverse cumulative sum over links
    # because q_j moves every link k >= j.
    link_dx = -np.cos(phi) * link_lengths
    link_dy = -np.sin(phi) * link_lengths
    dx = np.flip(np.cumsum(np.flip(link_dx, -1), -1), -1)
    dy = np.flip(np.cumsum(np.flip(link_dy, -1), -1), -1)
    return np.stack((dx, dy), axis=-2)


def end_effector_and_jacobian(angles: np.ndarray, link_lengths: np.ndarray, base: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``forward_kinematics(...)[-1]`` and ``jacobian(...)`` of one configuration, from one sin/cos.

    The same floating-point operations as those two functions, so bitwise the same results, for the
    inverse-kinematics loop of :class:`~sb3_demos_envs.expert.IKExpert` (one call per iteration).

    :param angles: relative joint angles, shape ``(n_joints,)``
    :param link_lengths: shape ``(n_joints,)``
    :param base: position of the first joint, shape ``(2,)``
    :return: the end effector, shape ``(2,)``, and the Jacobian, shape ``(2, n_joints)``

    >>> import numpy as np
    >>> end, jac = end_effector_and_jacobian(np.zeros(2), np.array([1.0, 1.0]), np.zeros(2))
    >>> (end + 0.0).tolist(), (jac + 0.0).tolist()
    ([0.0, 2.0], [[-2.0, -1.0], [0.0, 0.0]])
    """
    phi = absolute_angles(angles)
    sin, cos = np.sin(phi), np.cos(phi)
    end = base + np.array([(-sin * link_lengths).cumsum()[-1], (cos * link_lengths).cumsum()[-1]])
    # reverse cumulative sums over the links, as in jacobian
    jac = np.stack(((-cos * link_lengths)[::-1].cumsum()[::-1], (-sin * link_lengths)[::-1].cumsum()[::-1]))
    return end, jac


def reach_limits(link_lengths: np.ndarray) -> tuple[float, float]:
    """Inner and outer radius of the annulus the end effector can reach around the base.

    :return: ``(inner, outer)`` radii

    >>> reach_limits(np.array([200.0, 140.0]))
    (60.0, 340.0)
    >>> reach_limits(np.array([200.0, 140.0, 100.0]))
    (0.0, 440.0)
    """
    total = float(np.sum(link_lengths))
    longest = float(np.max(link_lengths))
    return max(0.0, 2.0 * longest - total), total
