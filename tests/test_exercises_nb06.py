"""Notebook 06's checks: 'not attempted' for ..., correct for the reference solution, a specific
hint for a wrong answer, and never an exception."""

import numpy as np
import pytest

from ikcourse.exercises import CheckResult, nb06

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object(), [np.inf, 0.0]]
CHECKS = [nb06.check_newton_step, nb06.check_other_branch, nb06.check_convergence_order,
          nb06.check_two_steps_ahead]


@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__)
def test_placeholder_is_not_attempted(check):
    assert check(...).status == "not attempted"


@pytest.mark.parametrize("check", CHECKS, ids=lambda c: c.__name__)
@pytest.mark.parametrize("answer", GARBAGE, ids=lambda v: "object()" if type(v) is object else repr(v))   # stable ids (xdist)
def test_checks_never_raise(check, answer):
    result = check(answer)
    assert isinstance(result, CheckResult) and result.status == "incorrect"


def test_newton_step_reference_solution_and_hints():
    arm, q0, target = nb06.STEP_ARM, np.array(nb06.STEP_Q0), nb06.STEP_TARGET
    # the notebook's reference solution
    J = arm.jacobian(q0)
    F = arm.residual(q0, target)
    h = np.linalg.solve(J, F)
    assert nb06.check_newton_step(q0 - h).correct
    assert nb06.check_newton_step(q0 - np.linalg.inv(J) @ F).correct     # same step, other route
    wrong_sign = nb06.check_newton_step(q0 + h)
    assert wrong_sign.status == "incorrect" and "sign" in wrong_sign.message
    transpose = nb06.check_newton_step(q0 - J.T @ F)
    assert "transpose" in transpose.message
    assert "first iterate" in nb06.check_newton_step(nb06.solve(arm, target, q0).q).message
    assert "swapped" in nb06.check_newton_step(q0 - h[::-1]).message
    assert "np.linalg.solve" in nb06.check_newton_step([0.0, 0.0]).message


def test_other_branch_accepts_any_start_that_reaches_theta2_negative():
    assert nb06.check_other_branch((1.5, -1.0)).correct
    assert nb06.check_other_branch((2.0, -1.0)).correct
    same = nb06.check_other_branch(nb06.BRANCH_Q0)
    assert same.status == "incorrect" and "same branch" in same.message
    singular = nb06.check_other_branch((0.3, 0.0))
    assert "does not converge" in singular.message and "singular" in singular.message
    # the property really is θ2 < 0 at a root
    res = nb06.solve(nb06.BRANCH_ARM, nb06.BRANCH_TARGET, (1.5, -1.0))
    assert res.success and np.sin(res.q[1]) < 0


def test_convergence_order():
    e = nb06.lecture_errors()
    assert e[-1] <= 1e-12 and len(e) == 7
    p = np.log(e[4] / e[3]) / np.log(e[3] / e[2])
    assert nb06.check_convergence_order(p).correct
    assert nb06.check_convergence_order(2.0).correct
    assert "linear" in nb06.check_convergence_order(1.0).message
    assert "1/p" in nb06.check_convergence_order(0.5).message
    assert nb06.check_convergence_order(3.5).status == "incorrect"


def test_convergence_order_recognises_unusable_errors():
    e = nb06.lecture_errors()
    assert e[-1] <= nb06.rounding_floor() < e[-2]        # only the last error is at the floor
    last_three = np.log(e[6] / e[5]) / np.log(e[5] / e[4])
    # looks like 1/p, but is not; where e6 rounds to exactly 0 (machines differ in the last bits) it is inf
    assert 0.4 < last_three < 0.65 or last_three == np.inf
    floor = nb06.check_convergence_order(last_three)
    assert floor.status == "incorrect" and "rounding floor" in floor.message and "1/p" not in floor.message
    assert "e2, e3, e4" in floor.message
    first = nb06.check_convergence_order(np.log(e[2] / e[1]) / np.log(e[1] / e[0]))
    assert first.status == "incorrect" and "uphill" in first.message
    # a true 1/p from usable errors is still called 1/p
    inverted = nb06.check_convergence_order(np.log(e[3] / e[2]) / np.log(e[4] / e[3]))
    assert "1/p" in inverted.message
    # every usable triple gives an accepted estimate
    for k in (1, 2, 3):
        assert nb06.check_convergence_order(nb06.order_estimates(e)[k]).correct


def test_order_estimates_and_floor():
    assert np.allclose(nb06.order_estimates([1e-1, 1e-2, 1e-4, 1e-8]), [2.0, 2.0])
    assert nb06.rounding_floor(nb06.PlanarArm([1.0])) == pytest.approx(100 * np.finfo(float).eps)


def test_two_steps_ahead():
    assert nb06.check_two_steps_ahead((1e-3) ** 4).correct
    assert "linear" in nb06.check_two_steps_ahead(1e-9).message
    assert "one step ahead" in nb06.check_two_steps_ahead(1e-6).message
    assert "positive" in nb06.check_two_steps_ahead(-1.0).message
