"""Joint-error propagation: the lecture's examples, the Taylor remainder, J Σ Jᵀ against Monte Carlo."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ikcourse import PlanarArm
from ikcourse.joint_errors import (coverage, ellipse_axes, ellipse_points, exact_tip_error, joint_covariance,
                                   linear_tip_error, linearization_error, mahalanobis_sq, monte_carlo,
                                   tip_covariance)
from strategies import arm_and_q

ARM = PlanarArm([2.0, 1.0, 1.0])
HOME, EX2, DQ = np.zeros(3), np.array([0.0, np.pi / 2, 0.0]), np.array([0.0, 0.1, 0.0])


@pytest.mark.parametrize("lengths", [(2.0, 1.0, 1.0), (1.5, 0.8, 0.4), (0.3, 2.2, 1.1)])
def test_lecture_examples_linear_and_exact(lengths):
    arm = PlanarArm(lengths)
    l2l3 = lengths[1] + lengths[2]
    # the lecture's printed results, as first-order predictions
    np.testing.assert_allclose(linear_tip_error(arm, HOME, DQ), [0.0, l2l3 / 10], atol=1e-15)
    np.testing.assert_allclose(linear_tip_error(arm, EX2, DQ), [-l2l3 / 10, 0.0], atol=1e-15)
    # the exact change: the tip swings on a circle of radius l2 + l3 about joint 2
    np.testing.assert_allclose(exact_tip_error(arm, HOME, DQ), [-l2l3 * (1 - np.cos(0.1)), l2l3 * np.sin(0.1)],
                               atol=1e-14)
    np.testing.assert_allclose(exact_tip_error(arm, EX2, DQ), [-l2l3 * np.sin(0.1), -l2l3 * (1 - np.cos(0.1))],
                               atol=1e-14)
    assert exact_tip_error(arm, HOME, DQ)[0] < -0.004 * l2l3     # δx at home is not 0 exactly


def test_gap_falls_like_the_square_slope_2():
    rng = np.random.default_rng(0)
    q, u = rng.uniform(-np.pi, np.pi, 3), rng.normal(size=3)
    u /= np.linalg.norm(u)
    s = np.logspace(-4, -1, 13)
    gap = linearization_error(ARM, q, s[:, None] * u)
    slope = np.polyfit(np.log(s), np.log(gap), 1)[0]
    assert abs(slope - 2.0) < 0.01
    # the constant is half the second directional derivative (central second difference of FK)
    h = 1e-4
    d2 = (ARM.fk(q + h * u) - 2 * ARM.fk(q) + ARM.fk(q - h * u)) / h**2
    np.testing.assert_allclose(gap[0] / s[0] ** 2, 0.5 * np.linalg.norm(d2), rtol=1e-3)


@given(arm_and_q(batch=4))
def test_linear_error_is_jacobian_times_dq_and_pose_angle_is_sum(case):
    arm, q = case
    dq = np.linspace(-0.01, 0.02, arm.n)
    np.testing.assert_allclose(linear_tip_error(arm, q, dq), np.einsum("bij,j->bi", arm.jacobian(q), dq), atol=1e-12)
    pose = exact_tip_error(arm, q, dq, task="pose")
    assert pose.shape == (4, 3)
    np.testing.assert_allclose(pose[:, 2], dq.sum(), atol=1e-12)
    assert np.all(linearization_error(arm, q, dq) <= 0.5 * arm.lengths.sum() * (np.abs(dq).sum()) ** 2 + 1e-12)


def test_joint_covariance_forms():
    np.testing.assert_allclose(joint_covariance(0.1, 3), 0.01 * np.eye(3))
    np.testing.assert_allclose(joint_covariance([0.1, 0.2, 0.3], 3), np.diag([0.01, 0.04, 0.09]))
    full = np.array([[1.0, 0.5], [0.5, 2.0]])
    np.testing.assert_allclose(joint_covariance(full, 2), full)
    for bad, match in [(-0.1, "sigma"), ([0.1, 0.2], "shape"), ([[1.0, 2.0], [0.0, 1.0]], "symmetric"),
                       ([[1.0, 2.0], [2.0, 1.0]], "semi-definite"), (np.nan, "sigma")]:
        with pytest.raises(ValueError, match=match):
            joint_covariance(bad, 2 if np.ndim(bad) == 2 else 3)


def test_tip_covariance_singular_at_home_and_batched():
    cov = tip_covariance(ARM, HOME, 0.01)
    np.testing.assert_allclose(cov, 1e-4 * np.array([[0.0, 0.0], [0.0, 16 + 4 + 1]]), atol=1e-18)
    e = ellipse_axes(cov, 2.0)
    assert e.semi_axes[1] == 0.0 and e.aspect == 0.0
    np.testing.assert_allclose(e.semi_axes[0], 2 * 0.01 * np.sqrt(21))
    assert abs(abs(float(e.angle)) - np.pi / 2) < 1e-12 or float(e.angle) == pytest.approx(np.pi / 2)
    qs = np.random.default_rng(1).uniform(-np.pi, np.pi, (6, 5, 3))
    assert tip_covariance(ARM, qs, [0.01, 0.02, 0.03]).shape == (6, 5, 2, 2)


@given(st.floats(0.1, 5.0), st.floats(0.1, 5.0), st.floats(-np.pi, np.pi))
def test_ellipse_axes_recover_a_rotated_diagonal(a, b, angle):
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    cov = R @ np.diag([a**2, b**2]) @ R.T
    e = ellipse_axes(cov)
    np.testing.assert_allclose(e.semi_axes, sorted([a, b], reverse=True), rtol=1e-9)
    assert -np.pi / 2 < float(e.angle) <= np.pi / 2
    pts = ellipse_points([1.0, -2.0], cov, k=1.0, num=50)
    np.testing.assert_allclose(mahalanobis_sq(pts, [1.0, -2.0], cov), 1.0, rtol=1e-7)
    np.testing.assert_allclose(pts[0], pts[-1], atol=1e-12)


def test_monte_carlo_matches_linear_covariance_and_coverage():
    q = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
    sigma = np.radians(0.5)
    s = monte_carlo(ARM, q, sigma, np.random.default_rng(2), size=40000)
    cov = tip_covariance(ARM, q, sigma)
    np.testing.assert_allclose(np.cov(s.tip.T), cov, rtol=0.03, atol=1e-3 * cov.max())
    np.testing.assert_allclose(np.cov(s.dq.T), sigma**2 * np.eye(3), rtol=0.03, atol=0.03 * sigma**2)
    inside = np.mean(mahalanobis_sq(s.tip, ARM.fk(q), cov) <= 4.0)
    assert abs(inside - coverage(2.0)) < 0.01
    np.testing.assert_allclose(s.linear, ARM.fk(q) + s.dq @ ARM.jacobian(q).T, atol=1e-14)
    # reproducible from the seed, batched over configurations
    again = monte_carlo(ARM, q, sigma, np.random.default_rng(2), size=40000)
    np.testing.assert_array_equal(s.tip, again.tip)
    assert monte_carlo(ARM, np.zeros((4, 3)), sigma, np.random.default_rng(0), size=7).tip.shape == (4, 7, 2)


def test_monte_carlo_at_home_bends_inwards():
    """At the singular home position the linear spread along x is 0; the true cloud lies at x <= 4."""
    s = monte_carlo(ARM, HOME, np.radians(2.0), np.random.default_rng(3), size=5000)
    assert np.all(s.tip[:, 0] <= 4.0 + 1e-12) and s.tip[:, 0].std() > 0
    assert np.all(np.abs(s.linear[:, 0] - 4.0) < 1e-12)


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="arm"):
        linear_tip_error([1.0, 1.0], [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="dq"):
        exact_tip_error(ARM, HOME, [0.0, np.inf, 0.0])
    with pytest.raises(ValueError, match="q"):
        linear_tip_error(ARM, [0.0, 0.0], DQ)
    with pytest.raises(ValueError, match="task"):
        linear_tip_error(ARM, HOME, DQ, task="speed")
    with pytest.raises(ValueError, match="rng"):
        monte_carlo(ARM, HOME, 0.1, rng=42)
    with pytest.raises(ValueError, match="size"):
        monte_carlo(ARM, HOME, 0.1, np.random.default_rng(0), size=0)
    with pytest.raises(ValueError, match="cov"):
        ellipse_axes(np.eye(3))
    with pytest.raises(ValueError, match="k"):
        ellipse_axes(np.eye(2), k=-1.0)
    with pytest.raises(ValueError, match="singular"):
        mahalanobis_sq([[0.0, 0.0]], [0.0, 0.0], tip_covariance(ARM, HOME, 0.1))
    with pytest.raises(ValueError, match="num"):
        ellipse_points([0.0, 0.0], np.eye(2), num=2)
