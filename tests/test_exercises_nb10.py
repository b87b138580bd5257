"""Notebook 10's checks: reference solutions pass, wrong answers get specific hints, garbage never raises."""

import numpy as np
import pytest

from ikcourse.exercises import CheckResult, nb10

GARBAGE = ["abc", None, [1, 2, 3, 4, 5], {"x": 1}, float("nan"), object(), [np.inf, 0.0, 0.0], [],
           -1.0, 0.0, ([1.0] * 4, [np.nan] * 4)]


def box_by_hand():
    th, lo, hi = (np.array(v) for v in (nb10.BOX_THETA, nb10.BOX_LOWER, nb10.BOX_UPPER))
    reach = np.array(nb10.BOX_SPEED) * nb10.BOX_DT
    return np.maximum(lo - th, -reach), np.minimum(hi - th, reach)


def test_self_check_upper_step():
    assert nb10.check_upper_step(0.05).correct
    assert "both bounds apply" in nb10.check_upper_step(0.2).message
    assert "a speed (rad/s)" in nb10.check_upper_step(2.0).message
    assert not nb10.check_upper_step(0.1)


def test_exercise_1_step_box():
    lo, hi = box_by_hand()
    assert nb10.check_step_box((lo, hi)).correct
    # the box is not trivial: on some joint the position limit binds, on another the speed limit
    reach = np.array(nb10.BOX_SPEED) * nb10.BOX_DT
    assert np.any(hi < reach) and np.any(hi == reach) and np.any(lo > -reach)
    th = np.array(nb10.BOX_THETA)
    assert "subtract the current θ" in nb10.check_step_box((nb10.BOX_LOWER, nb10.BOX_UPPER)).message
    assert "speed limit alone" in nb10.check_step_box((-reach, reach)).message
    assert "position limit alone" in nb10.check_step_box(
        (np.array(nb10.BOX_LOWER) - th, np.array(nb10.BOX_UPPER) - th)).message
    assert "swapped" in nb10.check_step_box((hi, lo)).message
    wrong = lo.copy()
    wrong[2] = -0.15
    verdict = nb10.check_step_box((wrong, hi))
    assert verdict.status == "incorrect" and "joint 3" in verdict.message


def test_exercise_2_null_space_velocity():
    J = nb10.NULL_ARM.jacobian(np.array(nb10.NULL_Q))
    Jp = np.linalg.pinv(J)
    xdot, g = np.array(nb10.NULL_XDOT), nb10.NULL_GAIN * np.array(nb10.NULL_GRADIENT)
    v = Jp @ xdot + (np.eye(3) - Jp @ J) @ g
    ok = nb10.check_null_space_velocity(v)
    assert ok.correct and np.allclose(J @ v, xdot)
    assert np.array(nb10.NULL_GRADIENT) @ v > np.array(nb10.NULL_GRADIENT) @ (Jp @ xdot)   # H really gains
    assert "primary part" in nb10.check_null_space_velocity(Jp @ xdot).message
    assert "unprojected" in nb10.check_null_space_velocity(Jp @ xdot + g).message
    assert "sign" in nb10.check_null_space_velocity(Jp @ xdot - (np.eye(3) - Jp @ J) @ g).message
    assert "primary task is not met" in nb10.check_null_space_velocity([1.0, 0.0, 0.0]).message
    # meets the task, wrong null-space part
    other = Jp @ xdot + 0.5 * (np.eye(3) - Jp @ J) @ g
    assert "null-space part" in nb10.check_null_space_velocity(other).message


def test_exercise_3_ccd_angle():
    a = nb10.ccd_angle()
    assert nb10.check_ccd_angle(a).correct
    assert nb10.check_ccd_angle(a + 2 * np.pi).correct              # any turn
    assert "away from the target" in nb10.check_ccd_angle(a + np.pi).message
    assert "degrees" in nb10.check_ccd_angle(np.degrees(a)).message
    assert "still" in nb10.check_ccd_angle(0.0).message
    # the property: after the rotation joint 2, tip and target are collinear, tip on the target's side
    q = np.array(nb10.CCD_Q)
    q[nb10.CCD_JOINT] += a
    pivot = nb10.CCD_ARM.joint_positions(q)[nb10.CCD_JOINT]
    u, w = nb10.CCD_ARM.fk(q) - pivot, np.array(nb10.CCD_TARGET) - pivot
    assert abs(u[0] * w[1] - u[1] * w[0]) < 1e-12 and u @ w > 0


def test_exercise_4_weight_length():
    assert nb10.check_weight_length(900.0).correct
    assert "metres" in nb10.check_weight_length(0.9).message
    assert "hardly count" in nb10.check_weight_length(1.0).message
    assert "positive" in nb10.check_weight_length(-900.0).message
    assert not nb10.check_weight_length(300.0)


CHECKS = (nb10.check_upper_step, nb10.check_step_box, nb10.check_null_space_velocity,
          nb10.check_ccd_angle, nb10.check_weight_length)


@pytest.mark.parametrize("answer", GARBAGE, ids=lambda a: type(a).__name__)
def test_checks_never_raise(answer):
    for check in CHECKS:
        result = check(answer)
        assert isinstance(result, CheckResult)
        assert result.status in ("incorrect", "not attempted")
    for check in CHECKS:
        assert check(...).status == "not attempted"
