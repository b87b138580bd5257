"""Every solver under one call (ikcourse.practice): scipy's least squares, the shoot-out."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ikcourse import PlanarArm
from ikcourse.practice import (circle_waypoints, least_squares_ik, path_smoothness,
                               reachable_targets, shootout, solve_with)

from strategies import angles, scaled_arms

PROPERTY = settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def test_least_squares_reaches_the_targets_by_fk():
    arm = PlanarArm([1.0] * 7)
    T = reachable_targets(arm, 20, seed=2)
    res = least_squares_ik(arm, T, np.full(7, 0.3), tol=1e-9)
    err = np.linalg.norm(arm.fk(res.q) - T, axis=-1)
    assert np.array_equal(res.success, err <= 1e-9) and res.success.mean() == 1.0
    assert res.method == "least_squares" and np.all(res.iterations > 0)
    np.testing.assert_allclose(res.residual, err, atol=1e-15)


def test_least_squares_pose_task_and_history():
    arm = PlanarArm([2.0, 1.0, 1.0])
    target = arm.pose([0.4, 0.5, -0.3])
    res = least_squares_ik(arm, target, [0.1, 0.1, 0.1], tol=1e-10)
    assert res.success and res.history.shape == (res.iterations + 1, 3)
    assert res.errors[-1] == pytest.approx(res.residual, abs=1e-15)


def test_least_squares_unreachable_and_limits():
    arm = PlanarArm([2.0, 1.0])
    res = least_squares_ik(arm, [[5.0, 0.0], [0.2, 0.0], [2.0, 1.0]], [0.3, 0.3])
    assert res.reason.tolist() == ["unreachable", "unreachable", "converged"]
    arm3 = PlanarArm([1.0, 1.0, 1.0])
    lim = np.array([[-0.5, 0.5]] * 3)
    res = least_squares_ik(arm3, [0.0, -2.5], [0.0, 0.0, 0.0], bounds=lim, history=True)
    assert res.reason == "limits" and not res.success
    assert np.all(res.history >= -0.5) and np.all(res.history <= 0.5)


@PROPERTY
@given(arm=scaled_arms(2, 7), data=st.data())
def test_property_least_squares_never_a_false_success_and_limits_kept(arm, data):
    q_true = np.array(data.draw(st.lists(angles, min_size=arm.n, max_size=arm.n)))
    target = arm.fk(q_true)
    tol = 1e-9 * arm.scale
    lim = np.column_stack([q_true - 0.4, q_true + 0.9])
    start = q_true + data.draw(st.floats(-0.4, 0.9))
    for bounds in (None, lim):
        res = least_squares_ik(arm, target, start, tol=tol, max_iter=100, bounds=bounds,
                               history=True)
        err = float(np.linalg.norm(arm.fk(res.q) - target))
        assert res.success == (err <= tol)
        if bounds is not None:
            assert np.all(res.history >= lim[:, 0]) and np.all(res.history <= lim[:, 1])


def test_solve_with_least_squares_and_its_bad_input():
    arm = PlanarArm([2.0, 1.0, 1.0])
    assert solve_with(arm, [1.0, 2.0], [0.3] * 3, "least_squares").success
    for call, name in [
        (lambda: solve_with(arm, [1.0, 2.0], [0.3] * 3, "least_squares", damping=0.1), "damping"),
        (lambda: least_squares_ik(arm, [1.0, np.nan], [0.3] * 3), "target"),
        (lambda: least_squares_ik(arm, [1.0, 2.0], [0.3] * 2), "q0"),
        (lambda: least_squares_ik(arm, [1.0, 2.0], [0.3] * 3, tol=0.0), "tol"),
        (lambda: least_squares_ik(arm, [1.0, 2.0], [0.9] * 3, bounds=[[-0.5, 0.5]] * 3), "q0"),
        (lambda: least_squares_ik(object(), [1.0, 2.0], [0.3] * 3), "arm"),
        (lambda: reachable_targets(arm, -1), "count"),
        (lambda: shootout(arm, np.zeros((3, 2)), [0.3] * 3, ("ccd", "simplex")), "methods"),
    ]:
        with pytest.raises(ValueError, match=name):
            call()


def test_shootout_rows_measure_what_they_say():
    arm = PlanarArm([2.0, 1.0, 1.0])
    lim = [[-2.0, 2.0]] * 3
    T = reachable_targets(arm, 15, seed=3, bounds=lim)
    path = circle_waypoints(arm, 8)
    rows = shootout(arm, T, [0.3] * 3, ("ccd", "fabrik", "lm", "least_squares"), bounds=lim,
                    path=path, timed=False)
    assert [r.method for r in rows] == ["ccd", "fabrik", "lm", "least_squares"]
    for r in rows:
        res = solve_with(arm, T, [0.3] * 3, r.method, 1e-9, 500)
        assert r.success == res.success.mean() and r.median_iterations == np.median(res.iterations)
        assert r.us_per_target is None and r.limit_violations == 0 and 0 <= r.outside_unlimited <= 1
        q, ok = path_smoothness(arm, r.method, path, solve_with(arm, path[0], [0.3] * 3, "lm",
                                                                bounds=lim).q, bounds=lim)
        assert r.path_max_step == pytest.approx(np.abs(np.diff(q, axis=0)).max())
        assert r.path_success == ok.mean()


def test_an_unreachable_target_whose_closest_configuration_breaks_a_limit_stays_unreachable():
    arm = PlanarArm([2.0, 1.0])
    lim = [[-0.2, 0.2], [-0.2, 0.2]]                 # the closest configuration of (0, 5) is θ1 = π/2
    for call in (lambda: least_squares_ik(arm, [0.0, 5.0], [0.0, 0.0], bounds=lim),
                 lambda: solve_with(arm, [0.0, 5.0], [0.0, 0.0], "ccd", bounds=lim),
                 lambda: solve_with(arm, [0.0, 5.0], [0.0, 0.0], "lm", bounds=lim)):
        res = call()
        assert res.reason == "unreachable" and not res.success
        assert np.all(np.abs(res.q) <= 0.2)
