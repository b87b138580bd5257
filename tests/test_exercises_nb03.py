"""Notebook 03's checks: reference answers pass, wrong ones get specific hints, garbage never raises."""

import numpy as np
import pytest
import sympy as sp

from ikcourse.exercises import CheckResult, nb03
from ikcourse.symbolic import symbols

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object(), [np.inf, 0.0]]
(t1, t2, t3), (L1, L2, L3) = symbols(3)


def test_column_length():
    assert nb03.check_column_length(2.0).correct
    wrong = nb03.check_column_length(np.hypot(2.0, 2.0))
    assert wrong.status == "incorrect" and "column 1" in wrong.message
    assert "distance from joint 2" in nb03.check_column_length(3.0).message


def test_dy_dtheta2():
    assert nb03.check_dy_dtheta2(L2 * sp.cos(t1 + t2) + L3 * sp.cos(t1 + t2 + t3)).correct
    # the student's own plain symbols, or the lecture's l2, l3, are accepted
    a, b, c, l2, l3 = sp.symbols("θ1 θ2 θ3 l2 l3")
    assert nb03.check_dy_dtheta2(l2 * sp.cos(a + b) + l3 * sp.cos(a + b + c)).correct
    assert nb03.check_dy_dtheta2("L2*cos(θ1 + θ2) + L3*cos(θ1 + θ2 + θ3)").correct
    assert "link 3" in nb03.check_dy_dtheta2(L2 * sp.cos(t1 + t2)).message
    assert "∂x/∂θ2" in nb03.check_dy_dtheta2(-L2 * sp.sin(t1 + t2) - L3 * sp.sin(t1 + t2 + t3)).message
    dy_dt1 = L1 * sp.cos(t1) + L2 * sp.cos(t1 + t2) + L3 * sp.cos(t1 + t2 + t3)
    assert "∂y/∂θ1" in nb03.check_dy_dtheta2(dy_dt1).message


def test_tip_velocity():
    J = nb03.RATE_ARM.jacobian(nb03.RATE_Q)
    qdot = np.array(nb03.RATE_QDOT)
    assert nb03.check_tip_velocity(J @ qdot).correct
    assert "joint 3" in nb03.check_tip_velocity(J[:, :2] @ qdot[:2]).message
    assert "rad/s" in nb03.check_tip_velocity(J @ np.radians(qdot)).message
    assert not nb03.check_tip_velocity(J.T[:2, :2] @ qdot[:2])


def test_rates_for_velocity_accepts_the_property_not_a_golden_array():
    J = nb03.INVERSE_ARM.jacobian(nb03.INVERSE_Q)
    qdot = np.linalg.solve(J, nb03.INVERSE_V)
    assert nb03.check_rates_for_velocity(qdot).correct
    assert nb03.check_rates_for_velocity(tuple(qdot + 1e-5)).correct
    assert "Jᵀ" in nb03.check_rates_for_velocity(J.T @ np.array(nb03.INVERSE_V)).message
    assert not nb03.check_rates_for_velocity([1.0, 1.0])


@pytest.mark.parametrize("answer", GARBAGE)
def test_checks_never_raise(answer):
    for check in (nb03.check_column_length, nb03.check_dy_dtheta2, nb03.check_tip_velocity,
                  nb03.check_rates_for_velocity):
        result = check(answer)
        assert isinstance(result, CheckResult) and result.status == "incorrect"
        assert check(...).status == "not attempted"
