"""Notebook 04's checks: reference answers pass, wrong ones get specific hints, garbage never raises."""

import numpy as np
import pytest

from ikcourse.exercises import CheckResult, nb04

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object(), [np.inf, 0.0]]


def test_self_check_example1_theta3():
    assert nb04.check_example1_theta3((0.0, 0.1)).correct
    assert "column 3" in nb04.check_example1_theta3((0.0, 0.2)).message
    exact = nb04.HOME_ARM.fk(np.add(nb04.HOME_Q, nb04.HOME_DQ)) - nb04.HOME_ARM.fk(nb04.HOME_Q)
    assert "exact change" in nb04.check_example1_theta3(exact).message


def test_example2_linear_and_exact():
    L = nb04.EX2_ARM.lengths
    linear = (-(L[1] + L[2]) / 10, 0.0)
    exact = nb04.EX2_ARM.fk(np.add(nb04.EX2_Q, nb04.EX2_DQ)) - nb04.EX2_ARM.fk(nb04.EX2_Q)
    assert nb04.check_example2_linear(linear).correct
    assert "exact change" in nb04.check_example2_linear(exact).message
    assert "link 1" in nb04.check_example2_linear((-L.sum() / 10, 0.0)).message
    assert nb04.check_example2_exact(exact).correct
    assert "linear prediction" in nb04.check_example2_exact(linear).message
    # the exact answer is really different from the linear one (second order): the checks can tell them apart
    assert np.linalg.norm(np.subtract(exact, linear)) > 1e-3


def test_major_semi_axis():
    J = nb04.ELLIPSE_ARM.jacobian(nb04.ELLIPSE_Q)
    cov = J @ (nb04.ELLIPSE_SIGMA ** 2 * np.eye(3)) @ J.T
    lam = np.linalg.eigvalsh(cov).max()
    assert nb04.check_major_semi_axis(2 * np.sqrt(lam)).correct
    assert "1σ" in nb04.check_major_semi_axis(np.sqrt(lam)).message
    assert "variance" in nb04.check_major_semi_axis(4 * lam).message or "variance" in \
        nb04.check_major_semi_axis(lam).message
    J_deg = 2 * np.sqrt(np.linalg.eigvalsh(J @ (0.25 * np.eye(3)) @ J.T).max())
    assert "radians" in nb04.check_major_semi_axis(J_deg).message


@pytest.mark.parametrize("answer", GARBAGE)
def test_checks_never_raise(answer):
    for check in (nb04.check_example1_theta3, nb04.check_example2_linear, nb04.check_example2_exact,
                  nb04.check_major_semi_axis):
        result = check(answer)
        assert isinstance(result, CheckResult) and result.status == "incorrect"
        assert check(...).status == "not attempted"
