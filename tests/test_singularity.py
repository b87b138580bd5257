"""Singularity measures, the singular test's tolerance convention, the inverses, and the 3-R wrist."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from ikcourse import PlanarArm
from ikcourse.singularity import (RANK_RCOND, condition_number, ellipse_points, is_singular,
                                  left_inverse, manipulability, numerical_rank, pseudoinverse,
                                  right_inverse, singular_values, smallest_singular_value,
                                  velocity_ellipse)
from ikcourse.symbolic import jacobian_expr, symbols
from ikcourse.wrist import (wrist_jacobian, wrist_jacobian_expr, wrist_jacobian_from_rotation,
                            wrist_rotation_expr, wrist_symbols)
from strategies import arm_and_q

ARM2 = PlanarArm([2.0, 1.0])
ARM3 = PlanarArm([2.0, 1.0, 1.0])


def penrose_residual(A, X):
    """Largest violation of the four Moore-Penrose conditions by X as the pseudoinverse of A."""
    T = lambda M: np.swapaxes(M, -1, -2)  # noqa: E731
    return max(np.abs(A @ X @ A - A).max(), np.abs(X @ A @ X - X).max(),
               np.abs(T(A @ X) - A @ X).max(), np.abs(T(X @ A) - X @ A).max())


# ---------------------------------------------------------------------------- measures
@given(arm_and_q(n_min=2, n_max=7, batch=20))
def test_manipulability_is_sqrt_det_JJt_and_product_of_singular_values(data):
    arm, q = data
    J = arm.jacobian(q)
    w = manipulability(J)
    with np.errstate(divide="ignore", invalid="ignore"):      # LAPACK's det warns on exactly singular J Jᵀ
        det = np.linalg.det(J @ np.swapaxes(J, -1, -2))
    np.testing.assert_allclose(w ** 2, det, atol=1e-9 * max(1.0, float(np.abs(det).max())))
    scale = max(1.0, float(np.abs(J).max()))
    np.testing.assert_allclose(w, np.prod(np.linalg.svd(J, compute_uv=False), axis=-1), rtol=1e-12,
                               atol=1e-13 * scale ** 2)
    assert np.all(w >= 0)


def test_two_link_manipulability_is_L1_L2_abs_sin_theta2_and_abs_det():
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (1000, 2))
    J = ARM2.jacobian(q)
    np.testing.assert_allclose(manipulability(J), 2.0 * np.abs(np.sin(q[:, 1])), atol=1e-12)
    np.testing.assert_allclose(manipulability(J), np.abs(np.linalg.det(J)), atol=1e-12)


def test_two_link_det_in_sympy_is_L1_L2_sin_theta2():
    (t1, t2), (L1, L2) = symbols(2)
    assert sp.simplify(jacobian_expr(2).det() - L1 * L2 * sp.sin(t2)) == 0


@given(arm_and_q(n_min=1, n_max=6, batch=10))
def test_condition_number_and_smallest_singular_value_match_numpy(data):
    arm, q = data
    J = arm.jacobian(q, task="pose")[..., :, :]
    s = np.linalg.svd(J, compute_uv=False)
    np.testing.assert_allclose(smallest_singular_value(J), s[..., -1], atol=1e-12)
    np.testing.assert_allclose(singular_values(J), s, atol=1e-12)
    cond = condition_number(J)
    ok = s[..., -1] > 1e-6 * s[..., 0]
    np.testing.assert_allclose(cond[ok], np.linalg.cond(J[ok]), rtol=1e-8)
    assert np.all(cond >= 1 - 1e-12)


@pytest.mark.parametrize("shape", [(2, 2), (2, 3), (2, 7), (3, 2), (6, 2), (2, 1), (3, 3), (4, 5)])
def test_singular_values_match_lapack_from_isotropic_to_singular(shape):
    """The closed form for two rows/columns is as accurate as the SVD, also for σ2 → 0 and σ1 ≈ σ2."""
    rng = np.random.default_rng(sum(shape))
    m, n = shape
    k = min(m, n)
    U = np.linalg.qr(rng.normal(size=(300, m, m)))[0]
    V = np.linalg.qr(rng.normal(size=(300, n, n)))[0]
    for small in (3.0 - 1e-9, 1.0, 1e-6, 1e-12, 0.0):
        S = np.zeros((300, m, n))
        S[:, 0, 0] = 3.0
        if k > 1:
            S[:, 1, 1] = small
        s = singular_values(U @ S @ V)
        assert s.shape == (300, k)
        np.testing.assert_allclose(s[:, 0], 3.0, atol=1e-14)
        if k > 1:
            np.testing.assert_allclose(s[:, 1], small, atol=1e-14)
    np.testing.assert_array_equal(singular_values([[0.0, 0.0, 0.0], [4.0, 2.0, 1.0]]), [np.sqrt(21.0), 0.0])
    np.testing.assert_array_equal(singular_values(np.zeros((2, 4))), [0.0, 0.0])


def test_condition_number_is_inf_at_exact_singularity_and_1_when_isotropic():
    assert condition_number(np.zeros((2, 2))) == np.inf
    assert condition_number([[0.0, 0.0, 0.0], [4.0, 2.0, 1.0]]) == np.inf
    iso = PlanarArm([np.sqrt(2.0), 1.0]).jacobian([0.3, 3 * np.pi / 4])
    assert condition_number(iso) == pytest.approx(1.0, abs=1e-12)


# ---------------------------------------------------------------------------- the lecture's examples
def test_lecture_example_1_and_2_ranks():
    J1 = ARM3.jacobian([0.0, 0.0, 0.0])
    np.testing.assert_array_equal(J1, [[0, 0, 0], [4, 2, 1]])
    assert numerical_rank(J1) == np.linalg.matrix_rank(J1) == 1 and is_singular(J1)
    J2 = ARM3.jacobian([0.0, np.pi / 2, 0.0])
    np.testing.assert_allclose(J2, [[-2, -2, -1], [2, 0, 0]], atol=1e-15)
    assert numerical_rank(J2) == np.linalg.matrix_rank(J2) == 2 and not is_singular(J2)
    assert manipulability(J2) ** 2 == pytest.approx(20.0)    # det(J Jᵀ) = L1²((L2+L3)² + L3²)


def test_three_link_is_singular_exactly_when_links_are_collinear():
    rng = np.random.default_rng(3)
    t1 = rng.uniform(-np.pi, np.pi, 50)
    for t2 in (0.0, np.pi, -np.pi):
        for t3 in (0.0, np.pi):
            q = np.stack([t1, np.full(50, t2), np.full(50, t3)], axis=-1)
            assert np.all(is_singular(ARM3.jacobian(q)))
    q = rng.uniform(-np.pi, np.pi, (2000, 3))
    away = (np.abs(np.sin(q[:, 1])) > 1e-3) | (np.abs(np.sin(q[:, 2])) > 1e-3)
    assert not np.any(is_singular(ARM3.jacobian(q[away])))


# ---------------------------------------------------------------------------- the tolerance convention
def test_singular_tolerance_is_relative_and_documented():
    J = ARM2.jacobian([0.2, 1e-4])
    s = singular_values(J)
    assert not is_singular(J)                                # 1e-4 rad from straight: ill-conditioned, not singular
    assert is_singular(J, rcond=1.01 * s[1] / s[0]) and not is_singular(J, rcond=0.99 * s[1] / s[0])
    assert is_singular(J, atol=1.01 * s[1]) and not is_singular(J, atol=0.99 * s[1])
    for unit in (1e-3, 1.0, 1e3):                            # metres, millimetres: same verdicts
        assert is_singular(unit * ARM2.jacobian([0.2, 0.0])) and not is_singular(unit * J)
    assert is_singular(np.zeros((2, 3)))
    assert RANK_RCOND == 1e-8
    assert numerical_rank(J, rcond=0.99 * s[1] / s[0]) == 2 and numerical_rank(J, rcond=1.01 * s[1] / s[0]) == 1


@pytest.mark.parametrize("bad", [-1e-3, float("nan"), float("inf"), "1e-8"])
def test_tolerances_are_validated(bad):
    with pytest.raises(ValueError, match="rcond"):
        is_singular(np.eye(2), rcond=bad)
    with pytest.raises(ValueError, match="atol"):
        numerical_rank(np.eye(2), atol=bad)


@pytest.mark.parametrize("f", [singular_values, manipulability, condition_number, is_singular,
                               smallest_singular_value, velocity_ellipse])
def test_measures_reject_bad_matrices_naming_J(f):
    for bad in ([1.0, 2.0], [[np.nan, 0.0], [0.0, 1.0]], [[np.inf]], "abc", np.zeros((2, 0))):
        with pytest.raises(ValueError, match="J"):
            f(bad)


def test_measures_broadcast_over_a_grid_like_single_calls():
    rng = np.random.default_rng(5)
    q = rng.uniform(-np.pi, np.pi, (7, 11, 3))
    J = ARM3.jacobian(q)
    for f in (manipulability, condition_number, smallest_singular_value, is_singular, numerical_rank):
        grid = f(J)
        assert grid.shape == (7, 11)
        np.testing.assert_array_equal(grid[4, 6], f(J[4, 6]))


# ---------------------------------------------------------------------------- velocity ellipse
@given(arm_and_q(n_min=2, n_max=5))
def test_velocity_ellipse_axes_are_images_of_unit_joint_rates(data):
    arm, q = data
    J = arm.jacobian(q)
    e = velocity_ellipse(J)
    np.testing.assert_allclose(e.axes, np.linalg.svd(J, compute_uv=False), atol=1e-12)
    np.testing.assert_allclose(e.directions.T @ e.directions, np.eye(2), atol=1e-12)
    _, _, Vt = np.linalg.svd(J)
    for k in range(2):                                       # J v_k = σ_k u_k
        np.testing.assert_allclose(J @ Vt[k], e.axes[k] * e.directions[:, k], atol=1e-10)


def test_ellipse_points_lie_on_the_image_of_the_unit_ball():
    rng = np.random.default_rng(2)
    q = rng.uniform(-np.pi, np.pi, (30, 2))
    q[:, 1] = np.where(np.abs(np.sin(q[:, 1])) < 0.1, 1.0, q[:, 1])
    J = ARM2.jacobian(q)
    tips = ARM2.fk(q)
    pts = ellipse_points(J, tips, scale=0.5, num=41)
    assert pts.shape == (30, 41, 2)
    d = (pts - tips[:, None, :]) / 0.5
    M = np.linalg.inv(J @ np.swapaxes(J, -1, -2))            # xᵀ (J Jᵀ)⁻¹ x = 1 on the boundary
    np.testing.assert_allclose(np.einsum("kti,kij,ktj->kt", d, M, d), 1.0, atol=1e-9)
    np.testing.assert_allclose(pts[:, 0], pts[:, -1], atol=1e-12)


def test_ellipse_collapses_to_a_line_when_the_arm_straightens():
    pts = ellipse_points(ARM2.jacobian([0.4, 0.0]), num=50)
    along = np.array([np.cos(0.4), np.sin(0.4)])
    np.testing.assert_allclose(pts @ along, 0.0, atol=1e-12)  # no velocity along the arm
    e = velocity_ellipse(PlanarArm([1.0]).jacobian(np.zeros((3, 1))))  # m > n: padded with 0
    assert e.axes.shape == (3, 2) and np.all(e.axes[:, 1] == 0)
    with pytest.raises(ValueError, match="2 rows"):
        ellipse_points(ARM3.jacobian([0.0, 0.0, 0.0], task="pose"))
    with pytest.raises(ValueError, match="scale"):
        ellipse_points(np.eye(2), scale=0)
    with pytest.raises(ValueError, match="num"):
        ellipse_points(np.eye(2), num=2)


# ---------------------------------------------------------------------------- inverses
def test_left_and_right_inverse_match_pinv_and_their_identities():
    rng = np.random.default_rng(11)
    tall = rng.normal(size=(50, 5, 3))
    L = left_inverse(tall)
    np.testing.assert_allclose(L @ tall, np.broadcast_to(np.eye(3), (50, 3, 3)), atol=1e-10)
    np.testing.assert_allclose(L, np.linalg.pinv(tall), atol=1e-10)
    assert penrose_residual(tall, L) < 1e-10
    wide = np.swapaxes(tall, -1, -2)
    R = right_inverse(wide)
    np.testing.assert_allclose(wide @ R, np.broadcast_to(np.eye(3), (50, 3, 3)), atol=1e-10)
    np.testing.assert_allclose(R, np.linalg.pinv(wide), atol=1e-10)
    sq = rng.normal(size=(4, 4))
    np.testing.assert_allclose(left_inverse(sq), np.linalg.inv(sq), atol=1e-10)
    np.testing.assert_allclose(right_inverse(sq), np.linalg.inv(sq), atol=1e-10)


def test_right_inverse_gives_the_minimum_norm_joint_rates():
    rng = np.random.default_rng(4)
    J = ARM3.jacobian([0.3, 1.2, -0.6])
    xdot = np.array([0.5, -0.2])
    qdot = right_inverse(J) @ xdot
    np.testing.assert_allclose(J @ qdot, xdot, atol=1e-12)
    null = np.linalg.svd(J)[2][-1]                            # J @ null = 0
    for c in rng.normal(size=20):
        other = qdot + c * null
        np.testing.assert_allclose(J @ other, xdot, atol=1e-12)
        assert np.linalg.norm(other) > np.linalg.norm(qdot)


def test_inverses_raise_value_error_on_wrong_shape_and_rank_loss():
    with pytest.raises(ValueError, match="use right_inverse"):
        left_inverse(np.ones((2, 3)))
    with pytest.raises(ValueError, match="use left_inverse"):
        right_inverse(np.ones((3, 2)))
    with pytest.raises(ValueError, match="rank 1 < 2"):
        right_inverse(ARM3.jacobian([0.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match="rank-deficient"):
        left_inverse([[1.0, 2.0], [2.0, 4.0], [3.0, 6.0]])
    with pytest.raises(ValueError, match="rank-deficient"):
        left_inverse(np.zeros((3, 3)))
    batch = ARM3.jacobian(np.array([[0.0, 1.0, 1.0], [0.1, 0.2, 0.3], [0.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match=r"matrix \(2,\) of the batch, 1 rank-deficient"):
        right_inverse(batch)
    for f in (left_inverse, right_inverse, pseudoinverse):
        with pytest.raises(ValueError, match="A must"):
            f([[np.nan, 1.0]])
        with pytest.raises(ValueError, match="A must"):
            f([1.0, 2.0])


def _exact_right_inverse(J):
    """Jᵀ(J Jᵀ)⁻¹ of the float matrix J, in exact rational arithmetic."""
    Js = sp.Matrix([[sp.Rational(float(x)) for x in row] for row in J.tolist()])
    return np.array((Js.T * (Js * Js.T).inv()).evalf(30).tolist(), dtype=float)


def test_near_singular_formula_loses_accuracy_but_the_svd_pseudoinverse_does_not():
    """The normal equations square the condition number; the SVD does not."""
    J = ARM3.jacobian([0.7, 1e-6, -2e-6])                    # cond ≈ 5e6, cond² ≈ 2e13
    exact = _exact_right_inverse(J)
    rel = lambda X: np.abs(X - exact).max() / np.abs(exact).max()  # noqa: E731
    assert rel(right_inverse(J)) > 1e-5                       # ≈ ε cond²: only 3-4 digits left
    assert rel(pseudoinverse(J)) < 1e-8                       # ≈ ε cond
    np.testing.assert_allclose(pseudoinverse(J), np.linalg.pinv(J, rtol=RANK_RCOND), rtol=1e-6)
    singular = ARM3.jacobian([0.0, 0.0, 0.0])
    with pytest.raises(ValueError):
        right_inverse(singular)
    P0 = pseudoinverse(singular)
    np.testing.assert_allclose(P0, np.linalg.pinv(singular), atol=1e-12)
    assert penrose_residual(singular, P0) < 1e-12


@given(st.integers(1, 4), st.integers(1, 4), st.integers(0, 3), st.integers(0, 1000))
def test_pseudoinverse_matches_numpy_pinv_also_when_rank_deficient(m, n, rank, seed):
    rng = np.random.default_rng(seed)
    r = min(rank, m, n)
    A = rng.normal(size=(m, r)) @ rng.normal(size=(r, n)) if r else np.zeros((m, n))
    P = pseudoinverse(A)
    np.testing.assert_allclose(P, np.linalg.pinv(A, rtol=RANK_RCOND), atol=1e-8)
    assert penrose_residual(A, P) < 1e-8


# ---------------------------------------------------------------------------- the 3-R wrist
def test_wrist_jacobian_two_sympy_derivations_and_the_lecture_matrix():
    t1, t2, t3 = wrist_symbols()
    s1, c1, s2, c2 = sp.sin(t1), sp.cos(t1), sp.sin(t2), sp.cos(t2)
    lecture = sp.Matrix([[0, -s1, c1 * s2], [0, c1, s1 * s2], [1, 0, c2]])
    assert sp.simplify(wrist_jacobian_expr() - lecture) == sp.zeros(3, 3)
    assert sp.simplify(wrist_jacobian_from_rotation() - lecture) == sp.zeros(3, 3)
    # the lecture's intermediate step, then the result
    assert sp.expand(lecture.det()) == sp.expand(-s1 ** 2 * s2 - c1 ** 2 * s2)
    assert sp.simplify(lecture.det()) == -s2


def test_wrist_jacobian_numpy_matches_sympy_and_finite_differences_of_R():
    rng = np.random.default_rng(9)
    q = rng.uniform(-np.pi, np.pi, (25, 3))
    J = wrist_jacobian(q)
    f = sp.lambdify([wrist_symbols()], wrist_jacobian_expr(), "numpy")
    for qi, Ji in zip(q, J):
        np.testing.assert_allclose(Ji, np.array(f(qi), dtype=float), atol=1e-12)
    R = sp.lambdify([wrist_symbols()], wrist_rotation_expr(), "numpy")
    h = 1e-6
    for qi, Ji in zip(q[:5], J[:5]):
        for i in range(3):
            dq = np.zeros(3)
            dq[i] = h
            W = (np.array(R(qi + dq)) - np.array(R(qi - dq))) / (2 * h) @ np.array(R(qi)).T
            np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], Ji[:, i], atol=1e-8)
    np.testing.assert_allclose(np.linalg.det(J), -np.sin(q[:, 1]), atol=1e-12)
    assert np.all(is_singular(wrist_jacobian([[0.4, 0.0, 1.0], [-1.0, np.pi, 2.0]])))
    with pytest.raises(ValueError, match="q"):
        wrist_jacobian([0.0, 0.0])
