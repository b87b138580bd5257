"""Homogeneous transforms: the product ⁰T₁ ¹T₂ … equals the trig FK, and its Jacobian is the same matrix."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given

from ikcourse import PlanarArm
from ikcourse.symbolic import fk_expr, finite_difference_jacobian, jacobian_expr, lambdify_jacobian
from ikcourse.transforms import (chain_transform_expr, chain_transforms, fk_from_transforms_expr,
                                 geometric_jacobian, jacobian_from_transforms_expr, link_transform_expr,
                                 link_transforms, tip_from_transforms)
from strategies import arm_and_q


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_symbolic_product_equals_trig_fk_and_its_jacobian(n):
    assert sp.simplify(fk_from_transforms_expr(n, "pose") - fk_expr(n, "pose")) == sp.zeros(3, 1)
    assert sp.simplify(jacobian_from_transforms_expr(n, "pose") - jacobian_expr(n, "pose")) == sp.zeros(3, n)
    T = chain_transform_expr(n)
    assert T[2, :] == sp.Matrix([[0, 0, 1]])
    phi = sum(sp.Matrix(fk_expr(n, "pose"))[2:, :])
    assert sp.simplify(T[:2, :2] - sp.Matrix([[sp.cos(phi), -sp.sin(phi)], [sp.sin(phi), sp.cos(phi)]])) == sp.zeros(2, 2)


def test_link_transform_is_rotation_then_translation_along_the_new_x():
    T = link_transform_expr(1, 1)
    th, L = sorted(T.free_symbols, key=str)[::-1]          # θ1, L1
    numeric = np.array(T.subs({th: 0.7, L: 2.0}), dtype=float)
    assert np.allclose(numeric[:2, :2].T @ numeric[:2, :2], np.eye(2))
    assert np.allclose(numeric[:2, 2], 2.0 * np.array([np.cos(0.7), np.sin(0.7)]))


@given(arm_and_q(batch=5))
def test_numpy_frames_agree_with_planar_arm(case):
    arm, q = case
    frames = chain_transforms(arm, q)
    assert frames.shape == (5, arm.n + 1, 3, 3)
    np.testing.assert_allclose(frames[..., :, :2, 2], arm.joint_positions(q), atol=1e-9)
    np.testing.assert_allclose(tip_from_transforms(arm, q), arm.fk(q), atol=1e-9)
    # rotation blocks are rotations by the absolute angles
    phi = np.cumsum(q, axis=-1)
    np.testing.assert_allclose(frames[..., 1:, 0, 0], np.cos(phi), atol=1e-12)
    np.testing.assert_allclose(frames[..., 1:, 1, 0], np.sin(phi), atol=1e-12)


@given(arm_and_q(batch=8))
def test_geometric_jacobian_equals_closed_form(case):
    arm, q = case
    np.testing.assert_allclose(geometric_jacobian(arm, q), arm.jacobian(q), atol=1e-9)
    np.testing.assert_allclose(geometric_jacobian(arm, q, "pose"), arm.jacobian(q, "pose"), atol=1e-9)


def test_the_notebook_table_bounds():
    """The bounds notebook 03 prints: sympy and transforms < 1e-12, finite differences < 1e-8."""
    rng = np.random.default_rng(3)
    for lengths in ([2.0, 1.0], [2.0, 1.0, 1.0], rng.uniform(0.5, 2.0, 4), rng.uniform(0.5, 2.0, 7)):
        arm = PlanarArm(lengths)
        q = rng.uniform(-np.pi, np.pi, (1000, arm.n))
        J = arm.jacobian(q)
        assert np.abs(lambdify_jacobian(arm.n)(q, arm.lengths) - J).max() < 1e-12
        assert np.abs(geometric_jacobian(arm, q) - J).max() < 1e-12
        assert np.abs(finite_difference_jacobian(arm.fk, q) - J).max() < 1e-8


def test_lecture_example_2_jacobian():
    """J(0, π/2, 0) = [[−(l2+l3), −(l2+l3), −l3], [l1, 0, 0]], as the lecture prints it."""
    arm = PlanarArm([1.5, 0.7, 0.3])
    np.testing.assert_allclose(geometric_jacobian(arm, [0.0, np.pi / 2, 0.0]),
                               [[-1.0, -1.0, -0.3], [1.5, 0.0, 0.0]], atol=1e-12)


def test_bad_input_names_the_argument():
    arm = PlanarArm([1.0, 1.0])
    with pytest.raises(ValueError, match="arm"):
        chain_transforms([1.0, 1.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="q"):
        link_transforms(arm, [0.0, np.nan])
    with pytest.raises(ValueError, match="q"):
        geometric_jacobian(arm, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="task"):
        geometric_jacobian(arm, [0.0, 0.0], task="velocity")
    with pytest.raises(ValueError, match="i must"):
        link_transform_expr(3, 2)
    with pytest.raises(ValueError, match="n"):
        chain_transform_expr(0)
    with pytest.raises(ValueError, match="task"):
        fk_from_transforms_expr(2, "orientation")
