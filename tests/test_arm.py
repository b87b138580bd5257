"""PlanarArm: FK, joint positions, Jacobians, residuals, and input validation."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ikcourse import PlanarArm, wrap_angle
from ikcourse.symbolic import finite_difference_jacobian

from strategies import arm_and_q, arms


def test_lecture_worked_example_start():
    arm = PlanarArm([2.0, 1.0, 1.0])
    q0 = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
    x, y, phi = arm.pose(q0)
    assert x == pytest.approx(0.5, abs=1e-12)
    assert y == pytest.approx(np.sqrt(3) + 1 + np.sqrt(3) / 2, abs=1e-12)   # 3.5981
    assert phi == pytest.approx(2 * np.pi / 3)
    J = arm.jacobian(q0, task="pose")
    # the lecture's J(θ(0)), 4 decimals
    np.testing.assert_allclose(J, [[-3.5981, -1.8660, -0.8660], [0.5, -0.5, -0.5], [1, 1, 1]], atol=1e-4)


def test_lecture_home_position_jacobians():
    l1, l2, l3 = 2.0, 1.0, 1.0
    arm = PlanarArm([l1, l2, l3])
    np.testing.assert_allclose(arm.jacobian([0, 0, 0]), [[0, 0, 0], [l1 + l2 + l3, l2 + l3, l3]], atol=1e-15)
    np.testing.assert_allclose(arm.jacobian([0, np.pi / 2, 0]),
                               [[-l2 - l3, -l2 - l3, -l3], [l1, 0, 0]], atol=1e-15)


@given(arm_and_q())
def test_fk_is_last_joint_position(data):
    arm, q = data
    pts = arm.joint_positions(q)
    assert pts.shape == (arm.n + 1, 2)
    np.testing.assert_array_equal(pts[0], [0.0, 0.0])
    np.testing.assert_allclose(pts[-1], arm.fk(q), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(np.diff(pts, axis=0), axis=1), arm.lengths, rtol=1e-12)


@given(arm_and_q())
def test_tip_stays_in_the_annulus(data):
    arm, q = data
    r = np.linalg.norm(arm.fk(q))
    r_min, r_max = arm.reach
    assert r_min - 1e-9 <= r <= r_max + 1e-9


@given(arms())
def test_reach_bounds_are_attained(arm):
    r_min, r_max = arm.reach
    assert np.linalg.norm(arm.fk(np.zeros(arm.n))) == pytest.approx(r_max)
    # fold every link except the longest back onto it
    k = int(np.argmax(arm.lengths))
    phi = np.where(np.arange(arm.n) == k, 0.0, np.pi)
    q = np.diff(np.concatenate([[0.0], phi]))
    if arm.n == 1 or 2 * arm.lengths.max() >= arm.lengths.sum():
        assert np.linalg.norm(arm.fk(q)) == pytest.approx(r_min, abs=1e-9)


@given(arm_and_q(), st.sampled_from(["position", "pose"]))
def test_jacobian_matches_finite_differences(data, task):
    arm, q = data
    f = arm.fk if task == "position" else arm.pose
    np.testing.assert_allclose(arm.jacobian(q, task), finite_difference_jacobian(f, q), atol=1e-8)


@given(arm_and_q(batch=6))
def test_methods_broadcast_over_leading_axes(data):
    arm, q = data
    grid = q.reshape(2, 3, arm.n)
    assert arm.fk(grid).shape == (2, 3, 2)
    assert arm.pose(grid).shape == (2, 3, 3)
    assert arm.joint_positions(grid).shape == (2, 3, arm.n + 1, 2)
    assert arm.jacobian(grid, "pose").shape == (2, 3, 3, arm.n)
    for i in range(2):
        for j in range(3):
            np.testing.assert_allclose(arm.jacobian(grid)[i, j], arm.jacobian(grid[i, j]), atol=1e-14)
            np.testing.assert_allclose(arm.fk(grid)[i, j], arm.fk(grid[i, j]), atol=1e-14)


def test_residual_wraps_the_angle_error():
    arm = PlanarArm([2.0, 1.0, 1.0])
    q = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
    target = arm.pose(q)
    np.testing.assert_allclose(arm.residual(q, target - [0, 0, 2 * np.pi]), 0, atol=1e-12)
    assert arm.residual(q, target[:2]).shape == (2,)
    with pytest.raises(ValueError, match="task"):
        arm.residual(q, target, task="position")


@given(st.floats(-50, 50))
def test_wrap_angle_range_and_equivalence(a):
    w = float(wrap_angle(a))
    assert -np.pi < w <= np.pi
    assert np.cos(w) == pytest.approx(np.cos(a), abs=1e-9)
    assert np.sin(w) == pytest.approx(np.sin(a), abs=1e-9)


@pytest.mark.parametrize("lengths, match", [
    ([], "lengths"), ([1.0, -1.0], "lengths"), ([1.0, 0.0], "lengths"), ([1.0, np.nan], "lengths"),
    ([np.inf], "lengths"), ([[1.0, 2.0]], "lengths"), ("abc", "lengths"), (None, "lengths"),
])
def test_bad_lengths_raise_value_error(lengths, match):
    with pytest.raises(ValueError, match=match):
        PlanarArm(lengths)


@pytest.mark.parametrize("q", [[0.0], [0.0, 0.0, 0.0], [np.nan, 0.0], [np.inf, 0.0], "xy", [[0.0, 1.0, 2.0]]])
@pytest.mark.parametrize("method", ["fk", "pose", "joint_positions", "jacobian"])
def test_bad_configurations_raise_value_error_naming_q(q, method):
    with pytest.raises(ValueError, match=r"\bq\b"):
        getattr(PlanarArm([1.0, 1.0]), method)(q)


def test_unknown_task_names_the_argument():
    with pytest.raises(ValueError, match="task"):
        PlanarArm([1.0, 1.0]).jacobian([0.0, 0.0], task="orientation")


def test_bad_targets_raise_value_error_naming_target():
    arm = PlanarArm([1.0, 1.0])
    for target in ([1.0], [1.0, 2.0, 3.0, 4.0], [np.nan, 1.0], [np.inf, 0.0]):
        with pytest.raises(ValueError, match="target"):
            arm.residual([0.0, 0.0], target)


def test_lengths_are_read_only_copies():
    given_lengths = np.array([1.0, 2.0])
    arm = PlanarArm(given_lengths)
    given_lengths[0] = 5.0
    assert arm.lengths.tolist() == [1.0, 2.0]
    with pytest.raises(ValueError):
        arm.lengths[0] = 3.0
    assert arm == PlanarArm([1.0, 2.0]) and hash(arm) == hash(PlanarArm([1.0, 2.0]))
