"""CCD and FABRIK (ikcourse.heuristics): answers that reach, limits kept, honest failures, bad input."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ikcourse import IKResult, PlanarArm, solve
from ikcourse.heuristics import ccd, fabrik, nearest_representative, solve_heuristic
from ikcourse.spatial import puma560

from strategies import angles, scaled_arms

PROPERTY = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
METHODS = ("ccd", "fabrik")


@pytest.mark.parametrize("method", METHODS)
def test_the_answer_reaches_the_target_by_fk(method):
    rng = np.random.default_rng(0)
    for lengths in ([2.0, 1.0, 1.0], [1.0] * 7, [0.3, 0.2]):
        arm = PlanarArm(lengths)
        targets = arm.fk(rng.uniform(-np.pi, np.pi, (150, arm.n)))
        res = solve_heuristic(arm, targets, np.full(arm.n, 0.3), method, tol=1e-9, max_iter=600)
        assert isinstance(res, IKResult) and res.method == method
        err = np.linalg.norm(arm.fk(res.q) - targets, axis=-1)
        np.testing.assert_allclose(res.residual, err, rtol=0, atol=1e-15)
        assert np.array_equal(res.success, err <= 1e-9)                # never a false success
        assert np.array_equal(res.success, res.reason == "converged")
        if arm.n > 2:
            assert res.success.mean() == 1.0
        else:   # 2 links: linear convergence crawls near the boundary circles (a singular J there)
            r = np.linalg.norm(targets[~res.success], axis=-1)
            assert res.success.mean() > 0.9 and np.all((r > 0.49) | (r < 0.11))
        np.testing.assert_allclose(res.reached, arm.fk(res.q), atol=1e-15)


@pytest.mark.parametrize("method", METHODS)
def test_one_problem_alone_equals_the_same_problem_in_a_batch(method):
    arm = PlanarArm([2.0, 1.0, 1.0])
    targets = np.array([[1.0, 2.0], [2.5, -1.0], [0.2, 0.1]])
    batch = solve_heuristic(arm, targets, [0.3, 0.3, 0.3], method)
    for k in range(3):
        one = solve_heuristic(arm, targets[k], [0.3, 0.3, 0.3], method)
        assert one.reason == batch.reason[k] and one.iterations == batch.iterations[k]
        np.testing.assert_allclose(one.q, batch.q[k], rtol=0, atol=1e-14)
        assert one.history.shape == (one.iterations + 1, 3) and one.errors[-1] == one.residual


def _same_result(a, b):
    for name in ("q", "history", "errors", "reached", "residual", "iterations", "reason", "success"):
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.shape == y.shape and np.array_equal(x, y), f"{name}: {x} != {y}"


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("lengths, bounds", [
    ([2.0, 1.0, 1.0], None), ([2.0, 1.0, 1.0], [[-np.pi, np.pi], [-0.2, 2.0], [-1.2, 0.8]]),
    ([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4], None), ([0.3, 0.2], [[-1.0, 1.0], [-2.0, 2.0]]),
    ([1e-3, 2e-3, 5e-4], None)])
def test_one_problem_on_python_floats_equals_the_batched_loop_bit_for_bit(method, lengths, bounds, monkeypatch):
    """The plain loop for one target (``heuristics._ONE``) against the numpy loop on the same problem."""
    from ikcourse import heuristics
    arm = PlanarArm(lengths)
    rng = np.random.default_rng(len(lengths) + (bounds is not None))
    lo = np.full(arm.n, -np.pi) if bounds is None else np.array(bounds)[:, 0]
    hi = np.full(arm.n, np.pi) if bounds is None else np.array(bounds)[:, 1]
    q0s = rng.uniform(lo, hi, (40, arm.n))
    targets = np.concatenate([arm.fk(rng.uniform(-np.pi, np.pi, (30, arm.n))),            # reachable
                              rng.uniform(-1.2, 1.2, (10, 2)) * arm.scale])               # some not
    screen = heuristics.default_reachability
    problems = [(t, q, tol, cap, screen) for t, q, tol, cap in zip(targets, q0s, [1e-9, 1e-12, 1e-6, 1e-9] * 10,
                                                                   [500, 500, 500, 7] * 10)]
    straight = np.clip(np.zeros(arm.n), lo, hi)
    problems += [(arm.fk(straight) * 0.999999, straight, 1e-9, 500, screen),              # near the border
                 (arm.fk(straight) * 3.0, straight, 1e-9, 500, None)]                    # out of reach, unscreened
    fast = [solve_heuristic(arm, t, q, method, tol=tol, max_iter=cap, bounds=bounds, reachability=r)
            for t, q, tol, cap, r in problems]
    monkeypatch.setattr(heuristics, "_ONE", {})                                         # the numpy loop
    for (t, q, tol, cap, r), one in zip(problems, fast):
        _same_result(one, solve_heuristic(arm, t, q, method, tol=tol, max_iter=cap, bounds=bounds, reachability=r))
    reasons = {str(r.reason) for r in fast}
    assert {"converged", "unreachable"} <= reasons and reasons & {"stalled", "limits"} and len(reasons) >= 3


def test_the_bit_for_bit_comparison_sees_one_ulp():
    arm = PlanarArm([2.0, 1.0, 1.0])
    a = ccd(arm, [1.0, 2.0], [0.3, 0.3, 0.3])
    b = ccd(arm, [1.0, 2.0], [0.3, 0.3, np.nextafter(0.3, 1.0)])
    with pytest.raises(AssertionError):
        _same_result(a, b)


@pytest.mark.parametrize("method", METHODS)
def test_unreachable_targets_are_reported_and_get_the_closest_configuration(method):
    arm = PlanarArm([2.0, 1.0])                     # annulus 1 <= r <= 3
    res = solve_heuristic(arm, [[5.0, 0.0], [0.0, 0.5], [2.0, 1.0]], [0.3, 0.3], method)
    assert res.reason.tolist() == ["unreachable", "unreachable", "converged"]
    assert res.success.tolist() == [False, False, True]
    np.testing.assert_allclose(res.residual[:2], [2.0, 0.5], atol=1e-12)
    assert res.iterations[:2].tolist() == [0, 0]


@pytest.mark.parametrize("method", METHODS)
def test_limits_are_never_violated(method):
    rng = np.random.default_rng(1)
    arm = PlanarArm([1.0] * 7)
    bounds = np.column_stack([np.full(7, -0.6), np.full(7, 1.1)])
    targets = arm.fk(rng.uniform(-0.6, 1.1, (150, 7)))           # reachable within the limits
    res = solve_heuristic(arm, targets, np.zeros(7), method, bounds=bounds, history=True)
    assert np.all(res.history >= -0.6) and np.all(res.history <= 1.1)     # every iterate
    assert res.success.mean() > 0.8     # measured 0.88 for both (lm with bounds: 0.99)
    blocked = ~res.success
    assert set(res.reason[blocked].tolist()) <= {"limits", "max_iter", "stalled"}


def test_ccd_against_a_limit_reports_limits_fabrik_keeps_them_too():
    arm = PlanarArm([1.0, 1.0, 1.0])
    lim = [[-0.5, 0.5]] * 3
    for method in METHODS:
        res = solve_heuristic(arm, [0.0, -2.5], [0.0, 0.0, 0.0], method, bounds=lim)
        assert res.reason == "limits" and not res.success
        assert np.all(np.abs(res.q) <= 0.5)
    free = ccd(arm, [0.0, -2.5], [0.0, 0.0, 0.0])
    assert free.success                           # the limits, not the target, were the problem


def test_fabrik_reads_angles_without_2pi_jumps():
    arm = PlanarArm([1.0, 1.0])
    q0 = np.array([3.0, 1.1])                        # near π: a wrapped read-off would jump to -π
    res = fabrik(arm, arm.fk([3.1, 1.2]), q0)
    assert res.success and np.abs(res.q - q0).max() < 0.5
    assert nearest_representative(np.array([-3.1]), np.array([3.0])).round(4).tolist() == [3.1832]


@PROPERTY
@given(arm=scaled_arms(2, 7), data=st.data(), method=st.sampled_from(METHODS))
def test_property_never_a_false_success_and_limits_kept(arm, data, method):
    q_true = np.array(data.draw(st.lists(angles, min_size=arm.n, max_size=arm.n)))
    target = arm.fk(q_true)
    tol = 1e-9 * arm.scale
    res = solve_heuristic(arm, target, np.full(arm.n, 0.3), method, tol=tol, max_iter=200)
    err = float(np.linalg.norm(arm.fk(res.q) - target))
    assert res.success == (err <= tol) and res.residual == pytest.approx(err, rel=1e-12, abs=1e-300)
    assert res.reason in ("converged", "max_iter", "stalled")
    lim = np.column_stack([q_true - 0.5, q_true + 0.7])
    start = q_true + data.draw(st.floats(-0.5, 0.7))
    bounded = solve_heuristic(arm, target, start, method, tol=tol, max_iter=200, bounds=lim,
                              history=True)
    assert np.all(bounded.history >= lim[:, 0]) and np.all(bounded.history <= lim[:, 1])
    assert bounded.success == (np.linalg.norm(arm.fk(bounded.q) - target) <= tol)


@pytest.mark.parametrize("call, name", [
    (lambda: ccd(puma560(), [0.5, 0.0], np.zeros(6)), "arm"),
    (lambda: ccd(object(), [0.5, 0.0], np.zeros(2)), "arm"),
    (lambda: ccd(PlanarArm([1.0, 1.0]), [0.5, 0.0, 0.1], [0.0, 0.0]), "target"),
    (lambda: ccd(PlanarArm([1.0, 1.0]), [np.nan, 0.0], [0.0, 0.0]), "target"),
    (lambda: fabrik(PlanarArm([1.0, 1.0]), [1.0, 0.0], [0.0, np.inf]), "q0"),
    (lambda: fabrik(PlanarArm([1.0, 1.0]), [1.0, 0.0], [0.0, 0.0, 0.0]), "q0"),
    (lambda: fabrik(PlanarArm([1.0, 1.0]), np.zeros((3, 2)), np.zeros((2, 2))), "target"),
    (lambda: ccd(PlanarArm([1.0, 1.0]), [1.0, 0.0], [0.9, 0.0], bounds=[[-0.5, 0.5]] * 2), "q0"),
    (lambda: ccd(PlanarArm([1.0, 1.0]), [1.0, 0.0], [0.0, 0.0], bounds=[[0.5, -0.5]] * 2), "bounds"),
    (lambda: ccd(PlanarArm([1.0, 1.0]), [1.0, 0.0], [0.0, 0.0], tol=-1.0), "tol"),
    (lambda: ccd(PlanarArm([1.0, 1.0]), [1.0, 0.0], [0.0, 0.0], max_iter=1.5), "max_iter"),
    (lambda: solve_heuristic(PlanarArm([1.0, 1.0]), [1.0, 0.0], [0.0, 0.0], "newton"), "method"),
])
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=name) as info:
        call()
    assert not isinstance(info.value, np.linalg.LinAlgError)


def test_same_iteration_cap_semantics_as_solve():
    arm = PlanarArm([2.0, 1.0, 1.0])
    target = arm.fk([0.4, 0.5, 0.6])
    for method in METHODS:
        zero = solve_heuristic(arm, target, [0.0, 0.1, 0.1], method, max_iter=0)
        ref = solve(arm, target, [0.0, 0.1, 0.1], method="lm", max_iter=0)
        assert zero.iterations == 0 == ref.iterations and zero.reason == ref.reason == "max_iter"
        assert zero.residual == pytest.approx(ref.residual, rel=1e-15)


def test_solve_with_calls_every_solver_by_name_like_for_like():
    from ikcourse.practice import solve_with, solver_names
    arm = PlanarArm([2.0, 1.0, 1.0])
    targets = arm.fk(np.random.default_rng(4).uniform(-np.pi, np.pi, (20, 3)))
    for name in solver_names():
        if name == "newton":              # needs a square Jacobian: the 3-link pose task
            continue
        res = solve_with(arm, targets, [0.3, 0.3, 0.3], name, tol=1e-9, max_iter=200)
        assert res.method == name and res.q.shape == (20, 3)
        assert np.array_equal(res.success, np.linalg.norm(arm.fk(res.q) - targets, axis=-1) <= 1e-9)
    with pytest.raises(ValueError, match="damping"):
        solve_with(arm, targets, [0.3] * 3, "ccd", damping=0.1)
