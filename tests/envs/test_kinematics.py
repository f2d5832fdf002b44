from __future__ import annotations

import numpy as np
import pytest

from sb3_demos_envs.kinematics import end_effector_and_jacobian, forward_kinematics, jacobian, reach_limits

LENGTHS = np.array([200.0, 140.0, 100.0])
BASE = np.array([500.0, 500.0])


def test_zero_angles_point_straight_up() -> None:
    points = forward_kinematics(np.zeros(3), LENGTHS, BASE)
    np.testing.assert_allclose(points, [[500, 500], [500, 700], [500, 840], [500, 940]])


def test_positive_angle_turns_counter_clockwise() -> None:
    points = forward_kinematics(np.array([np.pi / 2, 0.0, 0.0]), LENGTHS, BASE)
    np.testing.assert_allclose(points[-1], [60.0, 500.0], atol=1e-9)


@pytest.mark.parametrize("n_joints", [2, 3, 5])
def test_jacobian_matches_finite_differences(n_joints: int) -> None:
    rng = np.random.default_rng(n_joints)
    lengths = rng.uniform(50, 200, n_joints)
    q = rng.uniform(-np.pi, np.pi, n_joints)
    eps = 1e-6
    numeric = np.stack(
        [
            (forward_kinematics(q + eps * e, lengths, BASE)[-1] - forward_kinematics(q - eps * e, lengths, BASE)[-1])
            / (2 * eps)
            for e in np.eye(n_joints)
        ],
        axis=-1,
    )
    np.testing.assert_allclose(jacobian(q, lengths), numeric, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("n_joints", [2, 3, 5])
def test_end_effector_and_jacobian_are_bitwise_the_two_functions(n_joints: int) -> None:
    rng = np.random.default_rng(n_joints)
    lengths = rng.uniform(50, 200, n_joints)
    for q in rng.uniform(-np.pi, np.pi, (200, n_joints)):
        end, jac = end_effector_and_jacobian(q, lengths, BASE)
        np.testing.assert_array_equal(end, forward_kinematics(q, lengths, BASE)[-1])
        np.testing.assert_array_equal(jac, jacobian(q, lengths))


def test_batched_shapes() -> None:
    q = np.zeros((4, 7, 3))
    assert forward_kinematics(q, LENGTHS, BASE).shape == (4, 7, 4, 2)
    assert jacobian(q, LENGTHS).shape == (4, 7, 2, 3)


def test_reach_limits() -> None:
    assert reach_limits(np.array([200.0, 140.0])) == (60.0, 340.0)
    assert reach_limits(LENGTHS) == (0.0, 440.0)
