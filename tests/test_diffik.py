"""Differential IK with limits (ikcourse.diffik) and the weighted pose error (ikcourse.weighted)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ikcourse import PlanarArm, solve
from ikcourse.diffik import (STRATEGIES, follow_diffik, follow_diffik_gains, joint_centring, limits_problem,
                             manipulability_gradient, nullspace_rates, objective, qp_rates)
from ikcourse.singularity import manipulability
from ikcourse.spatial import puma560
from ikcourse.trajectory import rate_dls
from ikcourse.weighted import WeightedArm, pose_weight, solve_weighted, weighted_residual

from strategies import angles, arm_and_q

PROPERTY = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------------------- the QP step
def test_unconstrained_qp_step_is_the_dls_law():
    rng = np.random.default_rng(0)
    arm = PlanarArm([1.0] * 7)
    for _ in range(20):
        q = rng.uniform(-1, 1, 7)
        J, v = arm.jacobian(q), rng.normal(size=2)
        for lam in (1e-3, 0.05):    # the QP solves (JᵀJ + λ²I) θ̇ = Jᵀv: cond ~ (σ/λ)², so rtol 1e-6
            np.testing.assert_allclose(qp_rates(J, v, q, 0.01, damping=lam),
                                       rate_dls(J, v, damping=lam)[0], rtol=1e-6, atol=1e-9)
            wide = [[-10.0, 10.0]] * 7                # limits far away: inactive, same answer
            np.testing.assert_allclose(qp_rates(J, v, q, 0.01, bounds=wide, damping=lam),
                                       rate_dls(J, v, damping=lam)[0], rtol=1e-6, atol=1e-9)


def test_qp_step_is_the_bounded_least_squares_optimum():
    """An independent check: scipy's bounded-variable least squares on the stacked problem."""
    from scipy.optimize import lsq_linear
    rng = np.random.default_rng(1)
    arm = PlanarArm([2.0, 1.0, 1.0])
    for _ in range(30):
        q = rng.uniform(-0.5, 0.5, 3)
        J, v = arm.jacobian(q), 5 * rng.normal(size=2)
        bounds = np.array([[-0.6, 0.6]] * 3)
        dt, lam, vmax = 0.05, 0.01, 2.0
        x = qp_rates(J, v, q, dt, bounds=bounds, qdot_max=vmax, damping=lam)
        lo = np.maximum((bounds[:, 0] - q) / dt, -vmax)
        hi = np.minimum((bounds[:, 1] - q) / dt, vmax)
        ref = lsq_linear(np.vstack([J, lam * np.eye(3)]), np.concatenate([v, np.zeros(3)]),
                         bounds=(lo, hi), method="bvls", tol=1e-14).x
        np.testing.assert_allclose(x, ref, atol=1e-9)
        assert np.all(x >= lo) and np.all(x <= hi)


@PROPERTY
@given(aq=arm_and_q(2, 7), data=st.data())
def test_property_qp_step_keeps_position_and_speed_limits(aq, data):
    arm, q = aq
    n = arm.n
    width = data.draw(arrays(float, (n, 2), elements=st.floats(0.0, 1.0)))
    bounds = np.column_stack([q - width[:, 0], q + width[:, 1]])
    v = np.array(data.draw(st.lists(st.floats(-100, 100), min_size=2, max_size=2)))
    vmax = data.draw(st.floats(0.01, 10.0))
    dt = data.draw(st.floats(1e-3, 0.5))
    qd = qp_rates(arm.jacobian(q), v, q, dt, bounds=bounds, qdot_max=vmax)
    assert np.all(np.abs(qd) <= vmax)
    q_new = np.clip(q + qd * dt, bounds[:, 0], bounds[:, 1])
    assert np.abs(q_new - (q + qd * dt)).max() <= 1e-12 * (1 + np.abs(q).max())   # only rounding


# ---------------------------------------------------------------------------- objectives
@PROPERTY
@given(aq=arm_and_q(2, 7), task=st.sampled_from(["position", "pose"]))
def test_property_manipulability_gradient_matches_finite_differences(aq, task):
    arm, q = aq
    if task == "pose" and arm.n < 3:
        return
    w = manipulability(arm.jacobian(q, task))
    if w < 1e-3 * arm.scale ** (2 if task == "position" else 1):   # near a singularity w has a kink
        return
    exact = manipulability_gradient(arm, q, task)
    fd = manipulability_gradient(arm, q, task, step=1e-6)
    np.testing.assert_allclose(exact, fd, rtol=1e-5, atol=1e-6 * arm.scale ** 2)


def test_manipulability_gradient_of_a_spatial_arm_by_finite_differences():
    puma = puma560()
    q = np.array([0.3, -0.5, 0.4, 0.2, 0.6, 0.1])
    g = manipulability_gradient(puma, q, "position")
    h = 1e-5
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        fd = (manipulability(puma.jacobian(q + dq, "position")) -
              manipulability(puma.jacobian(q - dq, "position"))) / (2 * h)
        assert g[k] == pytest.approx(fd, rel=1e-4, abs=1e-8)


def test_joint_centring_gradient_by_finite_differences_and_batched():
    bounds = np.array([[-0.5, 1.0], [-2.0, 2.0], [0.0, 0.3]])
    Q = np.random.default_rng(2).uniform(-1, 1, (5, 3))
    w, g = joint_centring(Q, bounds)
    assert w.shape == (5,) and g.shape == (5, 3) and np.all(w <= 0)
    for k in range(3):
        dq = np.zeros(3)
        dq[k] = 1e-6
        fd = (joint_centring(Q + dq, bounds)[0] - joint_centring(Q - dq, bounds)[0]) / 2e-6
        np.testing.assert_allclose(g[:, k], fd, atol=1e-8)


def test_nullspace_motion_keeps_the_tip_still_to_first_order():
    rng = np.random.default_rng(3)
    for arm in (PlanarArm([2.0, 1.0, 1.0]), PlanarArm([1.0] * 7)):
        q = rng.uniform(-1, 1, arm.n)
        J = arm.jacobian(q)
        qd = nullspace_rates(J, np.zeros(2), manipulability_gradient(arm, q), 3.0)
        assert np.linalg.norm(qd) > 1e-3 and np.abs(J @ qd).max() < 1e-10


@pytest.mark.parametrize("lengths, q0", [([2.0, 1.0, 1.0], [0.2, 1.2, 1.5]),
                                         ([1.0] * 7, [0.2, 0.1, 0.1, 0.1, 0.1, 1.2, 1.5])])
@pytest.mark.parametrize("secondary", ["manipulability", "centring"])
def test_secondary_task_improves_while_the_tip_holds(lengths, q0, secondary):
    arm, q0 = PlanarArm(lengths), np.array(q0)
    t = np.linspace(0.0, 2.0, 81)
    xs = np.repeat(arm.fk(q0)[None], t.size, axis=0)
    bounds = [[-2.0, 2.0]] * arm.n
    for strategy in ("ignore", "qp"):
        r = follow_diffik(arm, xs, q0, t, strategy, secondary=secondary, secondary_gain=0.5,
                          bounds=bounds)
        assert r.max_error < 5e-3 * arm.scale
        assert np.all(np.diff(r.objective) >= -1e-9) and r.objective[-1] > r.objective[0] + 1e-3
    still = follow_diffik(arm, xs, q0, t, "ignore", secondary=secondary, secondary_gain=0.0)
    assert np.allclose(still.q, q0) and np.allclose(still.objective, still.objective[0])


# ---------------------------------------------------------------------------- a gain sweep at once
_RESULT_ARRAYS = ("t", "q", "tip", "desired", "error", "qdot", "objective", "violation", "speed_violation")


def _assert_same_run(a, b):
    for name in _RESULT_ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert np.array_equal(x, y), f"{name} differs by {np.max(np.abs(x - y)):.3g}"
    assert (a.strategy, a.secondary, a.secondary_gain, a.law, a.damping) == \
        (b.strategy, b.secondary, b.secondary_gain, b.law, b.damping)


@pytest.mark.parametrize("strategy", ["ignore", "clip", "nullspace"])
@pytest.mark.parametrize("secondary", ["manipulability", "centring"])
def test_a_gain_sweep_equals_one_run_per_gain_bit_for_bit(strategy, secondary):
    rng = np.random.default_rng(17)
    arm = PlanarArm([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4])
    t = np.linspace(0.0, 2.0, 41)
    q0 = rng.uniform(-0.6, 0.6, 7) + 0.3
    xs = arm.fk(q0) + 0.4 * np.stack([np.sin(t), 1 - np.cos(t)], axis=-1)
    bounds = [[-1.5, 1.5]] * 7
    gains = np.concatenate([[0.0], rng.uniform(0.0, 10.0, 9), [3.0, 3.0]])   # 0, random, a repeat
    runs = follow_diffik_gains(arm, xs, q0, t, gains, strategy, secondary=secondary, bounds=bounds,
                               qdot_max=1.5)
    assert len(runs) == gains.size
    for k, run in zip(gains, runs):
        one = follow_diffik(arm, xs, q0, t, strategy, secondary=secondary, secondary_gain=float(k),
                            bounds=bounds, qdot_max=1.5)
        _assert_same_run(run, one)


def test_a_gain_sweep_on_notebook_10s_circle_and_a_one_ulp_gain_is_told_apart():
    from ikcourse.trajectory import circle_path, sample_times, time_scaling
    arm = PlanarArm([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4])
    t = sample_times(4.0, 200)
    circle = circle_path([2.0, 1.5], 1.0, time_scaling(t, 4.0)[0])
    q0 = solve(arm, circle[0], np.full(7, 0.3), method="lm", tol=1e-12, max_iter=100).q
    gains = np.linspace(0.0, 10.0, 51)
    runs = follow_diffik_gains(arm, circle, q0, t, gains, secondary="manipulability")
    for i in (0, 1, 10, 11, 37, 50):
        _assert_same_run(runs[i], follow_diffik(arm, circle, q0, t, "ignore", secondary="manipulability",
                                                secondary_gain=gains[i]))
    # the comparison can fail: a gain one ulp away is a different run, and array_equal sees it
    near = follow_diffik(arm, circle, q0, t, "ignore", secondary="manipulability",
                         secondary_gain=float(np.nextafter(gains[10], np.inf)))
    assert not np.array_equal(near.q, runs[10].q)
    with pytest.raises(AssertionError):
        _assert_same_run(near, runs[10])


def test_a_sweep_of_more_gains_than_the_small_solve_threshold_still_matches():
    """A single run solves its damped 2 x 2 systems on Python floats (below methods._LDL_FLOATS
    problems) and forms J Jᵀ all at once; a sweep of more gains than methods._GRAM_ROWS takes the
    vector paths of both: the same bits."""
    from ikcourse import methods
    arm, q0 = PlanarArm([2.0, 1.0, 1.0]), np.array([0.2, 1.2, 1.5])
    t = np.linspace(0.0, 1.0, 21)
    xs = arm.fk(q0) + 0.3 * np.stack([t, t * t], axis=-1)
    gains = np.linspace(0.0, 5.0, max(methods._GRAM_ROWS, methods._LDL_FLOATS) + 6)
    runs = follow_diffik_gains(arm, xs, q0, t, gains, secondary="manipulability")
    for k, run in zip(gains, runs):
        _assert_same_run(run, follow_diffik(arm, xs, q0, t, "ignore", secondary="manipulability",
                                            secondary_gain=float(k)))


def test_a_qp_gain_sweep_runs_the_gains_one_by_one():
    p = limits_problem(steps=20)
    runs = follow_diffik_gains(p.arm, p.waypoints, p.q0, p.t, [0.0, 0.5], "qp", secondary="centring",
                               bounds=p.bounds, qdot_max=p.qdot_max)
    for k, run in zip([0.0, 0.5], runs):
        _assert_same_run(run, p.follow("qp", secondary="centring", secondary_gain=k))


@pytest.mark.parametrize("kwargs, name", [
    ({"gains": [[1.0, 2.0]]}, "gains"), ({"gains": [1.0, -0.5]}, "gains"), ({"gains": [1.0, np.nan]}, "gains"),
    ({"secondary": "speed"}, "secondary"), ({"strategy": "project"}, "strategy"),
    ({"strategy": "nullspace"}, "bounds"), ({"avoidance_gain": -1.0}, "avoidance_gain"),
])
def test_a_gain_sweep_rejects_bad_input_naming_the_argument(kwargs, name):
    args = {"gains": [0.0, 1.0], "strategy": "ignore", "secondary": "manipulability"} | kwargs
    arm = PlanarArm([1.0] * 3)
    with pytest.raises(ValueError, match=name):
        follow_diffik_gains(arm, np.ones((5, 2)), [0.1, 0.2, 0.3], np.arange(5.0), args.pop("gains"),
                            args.pop("strategy"), **args)


# ---------------------------------------------------------------------------- the three strategies
def test_three_joint_limit_strategies_on_the_same_path():
    p = limits_problem(steps=60)
    res = {s: p.follow(s) for s in STRATEGIES}
    assert res["ignore"].max_violation > 0.1                      # the unconstrained solution leaves
    assert res["clip"].within_limits and res["clip"].max_error > 0.03    # keeps limits, not the path
    assert res["qp"].within_limits and res["qp"].max_error < 1e-3        # keeps both
    assert res["nullspace"].max_error < 1e-3                       # keeps the path; limits: discouraged
    assert res["nullspace"].max_violation < 0.2 * res["ignore"].max_violation
    assert res["qp"].law == "qp" and res["clip"].law == "dls"
    lo, hi = p.bounds[:, 0], p.bounds[:, 1]
    for s in ("clip", "qp"):
        assert np.all(res[s].q >= lo) and np.all(res[s].q <= hi)
        assert np.all(np.abs(res[s].qdot) <= p.qdot_max * (1 + 1e-9))


def test_nullspace_avoidance_is_not_a_guarantee():
    p = limits_problem(steps=60)
    weak = p.follow("nullspace", avoidance_gain=0.0)
    assert weak.max_violation == pytest.approx(p.follow("ignore").max_violation)


# ---------------------------------------------------------------------------- weighted pose error
def test_weighted_residual_and_weight_from_the_arm_size():
    arm, mm = PlanarArm([2.0, 1.0, 1.0]), PlanarArm([2000.0, 1000.0, 1000.0])
    assert pose_weight(arm) == 4.0 and pose_weight(mm) == 4000.0
    q = np.array([0.3, 0.4, 0.5])
    target = arm.pose(q) + [0.01, 0.0, 0.02]
    np.testing.assert_allclose(weighted_residual(arm, q, target), [-0.01, 0.0, -0.08], atol=1e-12)
    np.testing.assert_allclose(weighted_residual(mm, q, target * [1000, 1000, 1]),
                               1000 * weighted_residual(arm, q, target), rtol=1e-9)


def test_weighted_solve_is_scale_free_and_finds_the_same_root():
    rng = np.random.default_rng(5)
    arm, mm = PlanarArm([2.0, 1.0, 1.0]), PlanarArm([2000.0, 1000.0, 1000.0])
    T = arm.pose(rng.uniform(-np.pi, np.pi, (200, 3)))
    a = solve_weighted(arm, T, [0.3] * 3, method="lm", tol=1e-9, damping=0.1)
    b = solve_weighted(mm, T * [1000, 1000, 1], [0.3] * 3, method="lm", tol=1e-6, damping=100.0)
    assert a.success.mean() > 0.95 and (a.success == b.success).mean() > 0.98
    ok = a.success
    np.testing.assert_allclose(arm.pose(a.q[ok])[:, :2], T[ok, :2], atol=1e-9)
    np.testing.assert_allclose(a.reached[ok, :2], T[ok, :2], atol=1e-9)
    assert np.allclose(np.cos(arm.pose(a.q[ok])[:, 2] - T[ok, 2]), 1.0)
    # unweighted, the millimetre arm's angle error is lost next to its lengths: LM behaves differently
    plain = solve(mm, T * [1000, 1000, 1], [0.3] * 3, method="lm", tol=1e-6, damping=100.0)
    assert (plain.iterations != b.iterations).mean() > 0.5


def test_weighted_arm_answers_the_protocol():
    from ikcourse.protocol import Arm
    w = WeightedArm(PlanarArm([1.0, 1.0, 1.0]), [1.0, 1.0, 3.0])
    assert isinstance(w, Arm) and w.n == 3 and w.task_dim("pose") == 3
    with pytest.raises(ValueError, match="task"):
        w.jacobian([0.0, 0.0, 0.0], "position")


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("call, name", [
    (lambda: qp_rates(np.ones((2, 3)), [1.0, np.nan], np.zeros(3), 0.1), "v"),
    (lambda: qp_rates(np.ones((2, 3)), [1.0, 0.0], np.zeros(3), 0.0), "dt"),
    (lambda: qp_rates(np.ones((2, 3)), [1.0, 0.0], np.zeros(3), 0.1, qdot_max=-1.0), "qdot_max"),
    (lambda: qp_rates(np.ones((2, 3)), [1.0, 0.0], [2.0, 0, 0], 0.1, bounds=[[-1, 1]] * 3), "q"),
    (lambda: qp_rates(np.ones((2, 3)), [1.0, 0.0], np.zeros(3), 0.1, bounds=[[-1, 1]] * 2), "bounds"),
    (lambda: qp_rates(np.ones((2, 3)), [1.0, 0.0], np.zeros(3), 0.1, damping=0.0), "damping"),
    (lambda: nullspace_rates(np.ones((2, 3)), [1.0, 0.0], [1.0, 0.0], 1.0), "gradient"),
    (lambda: nullspace_rates(np.ones((2, 3)), [1.0, 0.0], [1.0, 0.0, 0.0], -1.0), "gain"),
    (lambda: objective("speed", PlanarArm([1.0, 1.0]), [0.0, 0.0]), "secondary"),
    (lambda: manipulability_gradient(PlanarArm([1.0, 1.0]), [0.0, np.inf]), "q"),
    (lambda: limits_problem().follow("project"), "strategy"),
    (lambda: limits_problem().follow("qp", secondary_gain=-1.0), "secondary_gain"),
    (lambda: follow_diffik(PlanarArm([1.0] * 3), np.zeros((5, 2)), [0.0] * 3, np.zeros(5)), "t"),
    (lambda: follow_diffik(PlanarArm([1.0] * 3), np.zeros((5, 2)), [0.0] * 3, np.arange(5.0),
                           "nullspace"), "bounds"),
    (lambda: follow_diffik(PlanarArm([1.0] * 3), np.zeros((5, 2)), [2.0] * 3, np.arange(5.0),
                           "qp", bounds=[[-1, 1]] * 3), "q0"),
    (lambda: weighted_residual(PlanarArm([1.0, 1.0]), [0.0, 0.0], [1.0, 0.0, 0.0], weight=-1.0), "weight"),
    (lambda: WeightedArm(PlanarArm([1.0, 1.0]), [1.0, 1.0]), "weights"),
    (lambda: solve_weighted(PlanarArm([1.0, 1.0]), [1.0, 0.0], [0.0, 0.0]), "target"),
])
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=name) as info:
        call()
    assert not isinstance(info.value, np.linalg.LinAlgError)


def test_import_ikcourse_does_not_import_scipy_or_daqp():
    import subprocess
    import sys
    code = ("import sys, ikcourse, ikcourse.diffik, ikcourse.heuristics, ikcourse.practice, "
            "ikcourse.weighted; print(sorted(m for m in ('scipy', 'daqp') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
