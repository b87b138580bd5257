"""Time scalings, paths, rate laws and resolved-rate following: derived three ways, validated."""

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from ikcourse import PlanarArm
from ikcourse.geometric import two_link_ik
from ikcourse.trajectory import (
    LAWS, SCALINGS, SingularJacobianError, circle_path, cubic_coefficients, follow, joint_interpolation,
    joint_rates, line_path, polyline_path, polynomial_eval, quintic_coefficients, rate_dls, rate_inverse,
    rate_pinv, sample_times, square_path, square_vertices, time_scaling)

ARM2 = PlanarArm([1.0, 1.0])
ARM3 = PlanarArm([2.0, 1.0, 1.0])


# ---------------------------------------------------------------- time scaling
@pytest.mark.parametrize("kind", SCALINGS)
def test_scaling_matches_sympy_and_finite_differences(kind):
    tau = sp.symbols("tau")
    expr = {"linear": tau, "cubic": 3 * tau**2 - 2 * tau**3,
            "quintic": 10 * tau**3 - 15 * tau**4 + 6 * tau**5}[kind]
    T = 2.5
    t = np.linspace(0.01, T - 0.01, 37)
    s, v, a = time_scaling(t, T, kind)
    f = [sp.lambdify(tau, sp.diff(expr, tau, k)) for k in range(3)]
    np.testing.assert_allclose(s, np.broadcast_to(f[0](t / T), t.shape), atol=1e-14)
    np.testing.assert_allclose(v, np.broadcast_to(f[1](t / T), t.shape) / T, atol=1e-13)
    np.testing.assert_allclose(a, np.broadcast_to(f[2](t / T), t.shape) / T**2, atol=1e-12)
    h = 1e-6
    fd = (time_scaling(t + h, T, kind)[0] - time_scaling(t - h, T, kind)[0]) / (2 * h)
    np.testing.assert_allclose(fd, v, atol=1e-7)


def test_scaling_end_conditions_and_hold():
    for kind in ("cubic", "quintic"):
        s, v, a = time_scaling([0.0, 3.0], 3.0, kind)
        assert s.tolist() == [0.0, 1.0] and np.allclose(v, 0.0)
    _, _, a = time_scaling([0.0, 3.0], 3.0, "quintic")
    assert np.allclose(a, 0.0)
    _, _, a = time_scaling([0.0, 3.0], 3.0, "cubic")
    np.testing.assert_allclose(a, [6 / 9, -6 / 9])            # the cubic's acceleration jumps at rest
    s, v, a = time_scaling([-1.0, 4.0], 3.0, "cubic")          # outside: at rest
    assert s.tolist() == [0.0, 1.0] and v.tolist() == [0.0, 0.0] and a.tolist() == [0.0, 0.0]
    # peak speeds: 1.5/T (cubic) and 15/8/T (quintic), at mid-time
    assert time_scaling(1.5, 3.0, "cubic")[1] == pytest.approx(1.5 / 3)
    assert time_scaling(1.5, 3.0, "quintic")[1] == pytest.approx(15 / 8 / 3)


def test_segments_rest_at_each_corner_and_are_monotone():
    t = np.linspace(0, 4, 4001)
    s, v, _ = time_scaling(t, 4.0, "quintic", segments=4)
    assert np.all(np.diff(s) >= 0) and s[0] == 0 and s[-1] == 1
    for k in range(1, 4):
        i = 1000 * k
        assert s[i] == pytest.approx(k / 4) and abs(v[i]) < 1e-12
    np.testing.assert_allclose(np.gradient(s, t)[1:-1], v[1:-1], atol=2e-3)


@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(0.1, 5), st.floats(-2, 2), st.floats(-2, 2))
@settings(max_examples=60)
def test_cubic_coefficients_meet_the_four_conditions(q0, qf, T, v0, vf):
    c = cubic_coefficients(q0, qf, T, v0, vf)
    q, v, _ = polynomial_eval(c, [0.0, T])
    np.testing.assert_allclose(q, [q0, qf], atol=1e-9)
    np.testing.assert_allclose(v, [v0, vf], atol=1e-9)


def test_quintic_coefficients_meet_the_six_conditions_batched():
    q0, qf = np.array([0.0, 1.0, -2.0]), np.array([1.0, 0.5, 3.0])
    c = quintic_coefficients(q0, qf, 2.0, v0=0.3, vf=-0.2, acc0=1.0, accf=0.0)
    assert c.shape == (3, 6)
    q, v, a = polynomial_eval(c, [0.0, 2.0])
    np.testing.assert_allclose(q, [q0, qf], atol=1e-12)
    np.testing.assert_allclose(v, [[0.3] * 3, [-0.2] * 3], atol=1e-12)
    np.testing.assert_allclose(a, [[1.0] * 3, [0.0] * 3], atol=1e-12)
    # with zero end speeds/accelerations the quintic is the quintic time scaling
    t = np.linspace(0, 2, 9)
    np.testing.assert_allclose(polynomial_eval(quintic_coefficients(0.0, 1.0, 2.0), t)[0],
                               time_scaling(t, 2.0)[0], atol=1e-12)


def test_joint_interpolation_is_a_straight_line_in_joint_space():
    t = np.linspace(0, 2, 11)
    q, v, a = joint_interpolation([0.0, 1.0, 2.0], [1.0, -1.0, 2.0], t, 2.0, "cubic")
    assert q.shape == v.shape == a.shape == (11, 3)
    d = q - q[0]
    assert np.allclose(-2.0 * d[:, 0] - d[:, 1], 0) and np.allclose(d[:, 2], 0)
    np.testing.assert_allclose(q[-1], [1.0, -1.0, 2.0])
    np.testing.assert_allclose(v[[0, -1]], 0)


# ---------------------------------------------------------------- paths
def test_paths():
    s = np.linspace(0, 1, 9)
    p = line_path([0.0, 1.0], [2.0, 3.0], s)
    np.testing.assert_allclose(np.diff(p, axis=0), np.full((8, 2), 0.25))
    c = circle_path([1.0, 2.0], 0.5, s)
    np.testing.assert_allclose(np.linalg.norm(c - [1.0, 2.0], axis=-1), 0.5)
    np.testing.assert_allclose(c[0], c[-1], atol=1e-15)
    sq = square_path([1.0, 1.0], 0.6, np.linspace(0, 1, 401))
    np.testing.assert_allclose(np.abs(sq - 1.0).max(axis=-1), 0.3, atol=1e-12)  # on the boundary
    seg = np.linalg.norm(np.diff(sq, axis=0), axis=-1)
    np.testing.assert_allclose(seg, 2.4 / 400, atol=1e-12)  # arc-length parametrised
    np.testing.assert_allclose(square_path([0, 0], 2.0, [0.25, 0.5, 0.75]),
                               square_vertices([0, 0], 2.0)[1:], atol=1e-15)
    r = square_vertices([0.0, 0.0], 2.0, angle=np.pi / 4)
    np.testing.assert_allclose(np.linalg.norm(r, axis=-1), np.sqrt(2))


@pytest.mark.parametrize("call, name", [
    (lambda: time_scaling([0.0], -1.0), "duration"),
    (lambda: time_scaling([0.0], 1.0, "septic"), "kind"),
    (lambda: time_scaling([np.nan], 1.0), "t"),
    (lambda: time_scaling([0.0], 1.0, segments=0), "segments"),
    (lambda: cubic_coefficients(0.0, 1.0, 0.0), "duration"),
    (lambda: line_path([0.0, 0.0], [1.0, 1.0, 1.0], 0.5), "end"),
    (lambda: circle_path([0.0, 0.0], -1.0, 0.5), "radius"),
    (lambda: polyline_path([[0.0, 0.0]], 0.5), "vertices"),
    (lambda: polyline_path([[0.0, 0.0], [0.0, 0.0]], 0.5), "vertices"),
    (lambda: polyline_path([[0.0, 0.0], [1.0, 0.0]], 1.5), "s"),
    (lambda: square_path([0.0, 0.0], 0.0, 0.5), "side"),
    (lambda: sample_times(1.0, 0), "steps"),
    (lambda: joint_rates(np.eye(2), [1.0, 1.0], "newton"), "law"),
    (lambda: joint_rates(np.eye(2), [1.0, 1.0], "inverse", damping=0.1), "damping"),
    (lambda: joint_rates(np.ones((2, 3)), [1.0, 1.0], "inverse"), "inverse"),
    (lambda: joint_rates(np.eye(2), [1.0, 1.0, 1.0]), "xdot"),
    (lambda: rate_dls(np.eye(2), [1.0, 1.0], damping=0.0), "damping"),
])
def test_bad_inputs_raise_valueerror_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=name):
        call()


# ---------------------------------------------------------------- rate laws
def test_rate_laws_agree_on_a_regular_square_jacobian():
    rng = np.random.default_rng(0)
    q = rng.uniform(0.3, 2.5, (50, 2))
    J = ARM2.jacobian(q)
    xd = rng.normal(size=(50, 2))
    a, sa = rate_inverse(J, xd)
    b, sb = rate_pinv(J, xd)
    c, sc = rate_dls(J, xd, damping=1e-7)
    assert not (sa.any() or sb.any() or sc.any())
    np.testing.assert_allclose(np.einsum("kij,kj->ki", J, a), xd, atol=1e-10)
    np.testing.assert_allclose(a, b, atol=1e-8)
    np.testing.assert_allclose(a, c, atol=1e-4)


def test_pinv_is_minimum_norm_and_dls_is_the_regularised_least_squares():
    rng = np.random.default_rng(1)
    q = rng.uniform(-3, 3, (20, 3))
    J, xd = ARM3.jacobian(q), rng.normal(size=(20, 2))
    qd, _ = rate_pinv(J, xd)
    np.testing.assert_allclose(np.einsum("kij,kj->ki", J, qd), xd, atol=1e-9)
    # adding a null-space motion never makes it shorter
    null = np.linalg.svd(J)[2][:, -1]
    assert np.all(np.linalg.norm(qd + 0.1 * null, axis=-1) >= np.linalg.norm(qd, axis=-1))
    lam = 0.3
    dls, _ = rate_dls(J, xd, damping=lam)
    # the normal equations of min ‖J θ̇ − ẋ‖² + λ² ‖θ̇‖²: (JᵀJ + λ²I) θ̇ = Jᵀ ẋ
    lhs = np.einsum("kji,kjl,kl->ki", J, J, dls) + lam**2 * dls
    np.testing.assert_allclose(lhs, np.einsum("kji,kj->ki", J, xd), atol=1e-10)


@given(st.floats(-np.pi, np.pi), st.floats(0.01, 1.0))
@settings(max_examples=50)
def test_dls_speed_bound_holds_even_at_the_singularity(theta1, lam):
    for theta2 in (0.0, np.pi, 1e-9):                        # stretched, folded, nearly stretched
        J = ARM2.jacobian([theta1, theta2])
        for xd in ([1.0, 0.0], [0.0, 1.0], [0.6, -0.8]):
            qd, singular = rate_dls(J, xd, damping=lam)
            assert not singular
            assert np.linalg.norm(qd) <= np.linalg.norm(xd) / (2 * lam) + 1e-12


def test_singular_jacobian_is_reported_not_a_linalgerror():
    J = ARM2.jacobian([0.4, 0.0])                             # stretched: rank 1
    for law in ("inverse", "pinv"):
        with pytest.raises(SingularJacobianError, match="singular"):
            joint_rates(J, [1.0, 0.0], law)
    assert np.all(np.isfinite(joint_rates(J, [1.0, 0.0], "dls")))
    batch = np.stack([ARM2.jacobian([0.4, 1.0]), J, np.zeros((2, 2))])
    qd, singular = rate_inverse(batch, [1.0, 0.0])
    assert singular.tolist() == [False, True, True] and np.all(qd[1:] == 0)


# ---------------------------------------------------------------- following
def _line_run(N, gain=None, law="inverse", **kw):
    t = sample_times(1.0, N)
    xs = line_path([1.2, 0.5], [1.2, -0.5], time_scaling(t, 1.0)[0])
    return follow(ARM2, xs, two_link_ik(1.0, 1.0, xs[0])[0], t, law=law, gain=gain, **kw)


def test_tracking_error_orders_corrected_two_open_loop_one():
    Ns = [20, 40, 80, 160]
    closed = [_line_run(N).max_error for N in Ns]
    opened = [_line_run(N, gain=0.0).max_error for N in Ns]
    slope_c = np.polyfit(np.log(Ns), np.log(closed), 1)[0]
    slope_o = np.polyfit(np.log(Ns), np.log(opened), 1)[0]
    assert -2.1 < slope_c < -1.9 and -1.1 < slope_o < -0.9
    assert all(c < o for c, o in zip(closed, opened))


def test_follow_result_is_consistent():
    res = _line_run(50, gain=3.0, law="dls", damping=0.01)
    assert res.completed and res.q.shape == (51, 2) and res.qdot.shape == (50, 2)
    np.testing.assert_allclose(res.tip, ARM2.fk(res.q))
    np.testing.assert_allclose(res.error, np.linalg.norm(res.tip - res.desired, axis=-1))
    np.testing.assert_allclose(res.q[1:] - res.q[:-1], res.qdot * 0.02, atol=1e-14)
    assert res.max_joint_speed == pytest.approx(np.abs(res.qdot).max())
    assert res.gain == 3.0 and res.damping == 0.01 and "completed 50 steps" in res.message


def test_redundant_arm_follows_circle_and_square_with_pinv_and_dls():
    q0 = np.array([0.3, 1.2, 0.8])
    start = ARM3.fk(q0)
    t = sample_times(4.0, 400)
    s = time_scaling(t, 4.0)[0]
    circle = circle_path(start - [0.6, 0.0], 0.6, s)
    for law in ("pinv", "dls"):
        res = follow(ARM3, circle, q0, t, law=law)
        assert res.completed and res.max_error < 5e-3
    sq = square_path(start + [-0.4, 0.4], 0.8, time_scaling(t, 4.0, segments=4)[0])
    res = follow(ARM3, sq, q0, t, law="pinv")
    assert res.completed and res.max_error < 1e-3
    with pytest.raises(ValueError, match="square"):
        follow(ARM3, circle, q0, t, law="inverse")


def test_pose_task_is_followed_too():
    q0 = np.array([0.3, 1.2, 0.8])
    t = sample_times(1.0, 100)
    s = time_scaling(t, 1.0)[0]
    p0 = ARM3.pose(q0)
    poses = np.column_stack([line_path(p0[:2], p0[:2] + [-0.5, 0.2], s), p0[2] + 0.5 * s])
    res = follow(ARM3, poses, q0, t, law="inverse")
    assert res.completed and res.max_error < 1e-3 and res.tip.shape == (101, 3)


def test_near_singularity_inverse_blows_up_and_dls_bounds_the_speed():
    t = sample_times(2.0, 1000)
    xs = line_path([-1.2, 0.02], [1.2, 0.02], time_scaling(t, 2.0)[0])
    q0 = two_link_ik(1.0, 1.0, xs[0])[0]
    inv = follow(ARM2, xs, q0, t, law="inverse", gain=5.0)
    dls = follow(ARM2, xs, q0, t, law="dls", damping=0.1, gain=5.0)
    assert inv.completed and dls.completed
    assert inv.max_joint_speed > 50 * dls.max_joint_speed
    assert dls.max_error > 3 * inv.max_error


def test_follow_stops_honestly_at_an_exact_singularity():
    # start stretched out (exactly singular) and ask to move along the arm: J⁻¹ has no answer
    t = sample_times(1.0, 10)
    xs = line_path([2.0, 0.0], [1.5, 0.0], time_scaling(t, 1.0)[0])
    res = follow(ARM2, xs, [0.0, 0.0], t, law="inverse")
    assert res.reason == "singular" and not res.completed and res.q.shape == (1, 2)
    assert res.message.startswith("singular: stopped after 0 steps")
    assert follow(ARM2, xs, [0.0, 0.0], t, law="dls").completed


@pytest.mark.parametrize("kwargs, name", [
    (dict(waypoints=[[1.0, 1.0]]), "waypoints"),
    (dict(t=[0.0, 0.0, 1.0]), "t"),
    (dict(t=[0.0, 1.0]), "t"),
    (dict(q0=[0.0, 0.0, 0.0]), "q0"),
    (dict(law="jacobi"), "law"),
    (dict(gain=-1.0), "gain"),
    (dict(waypoints=[[1.0, np.nan], [1.0, 1.0], [1.0, 0.5]]), "waypoints"),
])
def test_follow_validates(kwargs, name):
    args = dict(waypoints=[[1.2, 0.5], [1.2, 0.4], [1.2, 0.3]], q0=[0.5, 1.0], t=[0.0, 0.5, 1.0])
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        follow(ARM2, args.pop("waypoints"), args.pop("q0"), args.pop("t"), **args)


def test_laws_tuple():
    assert LAWS == ("inverse", "pinv", "dls")
