"""Three routes to FK and the Jacobian agree: sympy (lambdified), closed-form numpy, finite differences."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given
from hypothesis import strategies as st

from ikcourse import PlanarArm, wrap_angle
from ikcourse.symbolic import (finite_difference_jacobian, fk_expr, jacobian_expr, lambdify_fk,
                               lambdify_jacobian, symbols)

from strategies import angles, lengths


@pytest.mark.parametrize("task", ["position", "pose"])
@pytest.mark.parametrize("n", range(2, 8))
def test_three_routes_agree(n, task):
    rng = np.random.default_rng(n)
    arm = PlanarArm(rng.uniform(0.2, 3.0, n))
    q = rng.uniform(-np.pi, np.pi, (300, n))
    f_num = arm.fk if task == "position" else arm.pose
    np.testing.assert_allclose(lambdify_fk(n, task)(q, arm.lengths), f_num(q), atol=1e-12)
    J_sym = lambdify_jacobian(n, task)(q, arm.lengths)
    J_num = arm.jacobian(q, task)
    J_fd = finite_difference_jacobian(f_num, q)
    assert J_sym.shape == J_num.shape == J_fd.shape == (300, len(fk_expr(n, task)), n)
    np.testing.assert_allclose(J_sym, J_num, atol=1e-12)
    np.testing.assert_allclose(J_fd, J_num, atol=1e-8)


@given(st.integers(2, 7).flatmap(lambda n: st.tuples(
    st.lists(lengths, min_size=n, max_size=n), st.lists(angles, min_size=n, max_size=n))))
def test_sympy_jacobian_property(data):
    ls, qs = data
    n = len(ls)
    arm = PlanarArm(ls)
    np.testing.assert_allclose(lambdify_jacobian(n, "pose")(qs, ls), arm.jacobian(qs, "pose"), atol=1e-11)
    np.testing.assert_allclose(finite_difference_jacobian(arm.pose, np.array(qs)),
                               arm.jacobian(qs, "pose"), atol=1e-7)


def test_lecture_partials_of_the_three_link_arm():
    (t1, t2, t3), (l1, l2, l3) = symbols(3)
    J = jacobian_expr(3)
    expected = sp.Matrix([
        [-l1 * sp.sin(t1) - l2 * sp.sin(t1 + t2) - l3 * sp.sin(t1 + t2 + t3),
         -l2 * sp.sin(t1 + t2) - l3 * sp.sin(t1 + t2 + t3), -l3 * sp.sin(t1 + t2 + t3)],
        [l1 * sp.cos(t1) + l2 * sp.cos(t1 + t2) + l3 * sp.cos(t1 + t2 + t3),
         l2 * sp.cos(t1 + t2) + l3 * sp.cos(t1 + t2 + t3), l3 * sp.cos(t1 + t2 + t3)]])
    assert sp.simplify(J - expected) == sp.zeros(2, 3)
    assert jacobian_expr(3, "pose")[2, :] == sp.Matrix([[1, 1, 1]])


def test_lambdified_functions_validate_input():
    with pytest.raises(ValueError, match="q"):
        lambdify_jacobian(2)([0.0, np.nan], [1.0, 1.0])
    with pytest.raises(ValueError, match="lengths"):
        lambdify_fk(2)([0.0, 0.0], [1.0, -1.0])
    with pytest.raises(ValueError, match="n"):
        symbols(0)
    with pytest.raises(ValueError, match="task"):
        fk_expr(2, "orientation")
    with pytest.raises(ValueError, match="step"):
        finite_difference_jacobian(np.sin, [0.0], step=0.0)


def test_finite_difference_with_wrapping():
    arm = PlanarArm([1.0, 1.0])
    q = np.array([np.pi - 1e-7, 0.0])   # φ crosses ±π inside the difference stencil: wrap it
    J = finite_difference_jacobian(lambda v: np.concatenate([arm.fk(v), wrap_angle(arm.pose(v)[..., 2:])], -1),
                                   q, wrap=wrap_angle)
    np.testing.assert_allclose(J, arm.jacobian(q, "pose"), atol=1e-6)
