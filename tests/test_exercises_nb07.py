"""Notebook 07's checks: reference solutions pass, wrong answers get specific hints, garbage never raises."""

import numpy as np
import pytest

from ikcourse.exercises import CheckResult, nb07

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object(), [np.inf, 0.0, 0.0], [],
           -1.0, 0.0]


def dls_by_hand():
    q = np.array(nb07.DLS_Q)
    J = nb07.DLS_ARM.jacobian(q)
    F = nb07.DLS_ARM.residual(q, nb07.DLS_TARGET)
    return J.T @ np.linalg.solve(J @ J.T + nb07.DLS_LAMBDA ** 2 * np.eye(2), F), J, F


def test_self_check_simulation_lambda():
    assert nb07.check_simulation_lambda(0.01).correct
    assert "λ²I" in nb07.check_simulation_lambda(0.1).message
    assert "other way round" in nb07.check_simulation_lambda(np.sqrt(0.1)).message
    assert not nb07.check_simulation_lambda(0.5)


def test_exercise_1_dls_step():
    h, J, F = dls_by_hand()
    ok = nb07.check_dls_step(h)
    assert ok.correct and "≤ ‖F‖/(2λ)" in ok.message
    assert np.linalg.norm(h) > 0.1                 # a real, non-trivial step
    assert "sign" in nb07.check_dls_step(-h).message
    lam_i = J.T @ np.linalg.solve(J @ J.T + nb07.DLS_LAMBDA * np.eye(2), F)
    assert "λ²I" in nb07.check_dls_step(lam_i).message
    assert "undamped" in nb07.check_dls_step(np.linalg.pinv(J) @ F).message
    assert "away from the DLS step" in nb07.check_dls_step([0.1, 0.2, 0.3]).message


def test_exercise_2_null_motion():
    J = nb07.NULL_ARM.jacobian(np.array(nb07.NULL_Q))
    v = np.cross(J[0], J[1])
    assert nb07.check_null_motion(v).correct
    assert nb07.check_null_motion(-3 * v).correct
    assert "non-zero" in nb07.check_null_motion([0.0, 0.0, 0.0]).message
    wrong = nb07.check_null_motion([1.0, 0.0, 0.0])
    assert wrong.status == "incorrect" and "J v = 0" in wrong.message


def test_exercise_3_speed_lambda():
    assert nb07.check_speed_lambda(2.0).correct
    low = nb07.check_speed_lambda(1.0)
    assert low.status == "incorrect" and "too little damping" in low.message
    high = nb07.check_speed_lambda(5.0)
    assert high.status == "incorrect" and "more damping than needed" in high.message
    assert "positive" in nb07.check_speed_lambda(-2.0).message


@pytest.mark.parametrize("answer", GARBAGE)
def test_checks_never_raise(answer):
    checks = (nb07.check_simulation_lambda, nb07.check_dls_step, nb07.check_null_motion,
              nb07.check_speed_lambda)
    for check in checks:
        result = check(answer)
        assert isinstance(result, CheckResult)
        assert result.status in ("incorrect", "not attempted")
    for check in checks:
        assert check(...).status == "not attempted"
