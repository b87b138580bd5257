"""The solver layer (issue 14): the reproducers F1-F6, the bad inputs of its "Also" list, the arm
protocol, and the six guarantees as property tests over random arms (n = 1-7, scales 1e-3-1e3)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ikcourse import PlanarArm, solve
from ikcourse.geometric import UnreachableError, lecture_two_link_ik
from ikcourse.landscape import residual_landscape
from ikcourse.protocol import Arm
from ikcourse.redundancy import self_motion
from ikcourse.singularity import singular_values
from ikcourse.spatial import SpatialArm, homogeneous, puma560, puma_closed_form, rotation_from_vector
from ikcourse.symbolic import finite_difference_jacobian
from ikcourse.trajectory import (circle_path, follow, quintic_coefficients, rate_dls, rate_pinv,
                                 square_vertices)

from strategies import angles, scaled_arms

PUMA = puma560()
PROPERTY = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def solve_quietly(*args, **kwargs):
    """solve, failing the test on any exception: LinAlgError is a ValueError, so say it."""
    try:
        return solve(*args, **kwargs)
    except np.linalg.LinAlgError as exc:           # subclasses ValueError: still a defect
        pytest.fail(f"LinAlgError out of solve: {exc}")
    except UnreachableError as exc:
        pytest.fail(f"UnreachableError out of solve: {exc}")


# ---------------------------------------------------------------------------- the reproducers
def test_f1_lm_never_raises_linalg_error():
    arm = PlanarArm([1000.0, 1000.0, 1250.0])
    res = solve_quietly(arm, arm.fk([1.0, 0, 0]), [0.3] * 3, method="lm", restarts=8)
    assert res.success
    a2 = PlanarArm([2.0, 1.0])
    res = solve_quietly(a2, a2.fk([3.0, 0.0]), [0.3, 0.3], method="lm", tol=1e-15)
    assert res.reason in ("max_iter", "stalled", "converged", "singular")
    assert res.success == (np.linalg.norm(a2.residual(res.q, a2.fk([3.0, 0.0]))) <= 1e-15)


def test_f2_starting_at_the_solution_succeeds_whatever_the_scale():
    arm7 = PlanarArm([1000.0] * 7)
    for q1 in (-2.9, -2.95):            # -2.95: the computed tip is 1.8e-12 beyond r_max = 7000
        q = np.array([q1, 0, 0, 0, 0, 0, 0])
        res = solve_quietly(arm7, arm7.fk(q), q, method="lm")
        assert (res.success, res.reason, res.residual, res.iterations) == (True, "converged", 0.0, 0)


def test_f3_a_batch_is_never_lost_to_an_unreachable_error():
    a2 = PlanarArm([2.0, 1.0])
    res = solve_quietly(a2, [[2.0, 1.0], [3.000888, 0.0]], [0.3, 0.3], method="lm", tol=0.000444,
                        restarts=8)
    assert res.reason.tolist() == ["converged", "unreachable"]
    assert res.residual[1] == pytest.approx(0.000888, abs=1e-12)


def test_f4_robust_mode_solves_targets_on_the_outer_circle():
    arm = PlanarArm([1.0] * 6 + [3.0])
    res = solve_quietly(arm, [9.0, 0.0], [0.3] * 7, method="lm", restarts=8, seed=0)
    assert res.success and res.residual <= 1e-12


def test_f5_puma_closed_form_at_the_wrist_singularity_and_a_stretched_elbow():
    T = PUMA.fk([0.3, 0.6, -0.9, 0.4, 0.0, -0.5])
    Q = puma_closed_form(PUMA, T)
    err = np.linalg.norm(PUMA.residual(Q, T), axis=-1)
    assert np.all(err < 1e-12)
    singular = np.abs(np.sin(Q[:, 4])) < 1e-9                 # rows on the singularity (θ5 = 0)
    assert singular[:2].all() and np.all(Q[singular, 3] == 0.0)   # the documented representative
    # the elbow stretched: arccos of 1 + ε must not make every row NaN
    beta = np.arctan2(PUMA.d[3], PUMA.a[2])
    for q in ([0.2, 0.4, beta, 0.3, 0.7, 0.1], [0.2, 0.4, beta - 1e-9, 0.3, 0.7, 0.1]):
        T = PUMA.fk(q)
        Q = puma_closed_form(PUMA, T)
        ok = ~np.isnan(Q).any(axis=-1)
        assert ok.any() and np.all(np.linalg.norm(PUMA.residual(Q[ok], T), axis=-1) < 1e-9)


def test_f6_a_problem_alone_and_in_a_batch_give_the_same_answer():
    A = PlanarArm([3.0, 2.0])
    q0 = [0.001953125, np.pi]
    alone = solve(A, [1.0, 0.0], q0, tol=1e-10)
    batch = solve(A, [[1.0, 0.0], [5.0, 0.0]], q0, tol=1e-10)
    assert alone.reason == batch.reason[0] and np.array_equal(alone.q, batch.q[0])


def test_fk_has_the_same_bits_alone_and_in_a_batch():
    rng = np.random.default_rng(1)
    for n in range(1, 8):
        arm = PlanarArm(rng.uniform(0.1, 5.0, n))
        Q = rng.uniform(-np.pi, np.pi, (64, n))
        assert np.array_equal(arm.fk(Q), np.array([arm.fk(q) for q in Q]))
        assert np.array_equal(arm.jacobian(Q), np.array([arm.jacobian(q) for q in Q]))
    Q = rng.uniform(-np.pi, np.pi, (32, 6))
    assert np.array_equal(PUMA.fk(Q), np.array([PUMA.fk(q) for q in Q]))
    assert np.array_equal(PUMA.jacobian(Q), np.array([PUMA.jacobian(q) for q in Q]))


# ---------------------------------------------------------------------------- the "Also" list
@pytest.mark.parametrize("call, name", [
    (lambda: solve(PlanarArm([1.0, 1.0]), np.zeros((0, 2)), [0.1, 0.1], history=True), None),
    (lambda: quintic_coefficients(0.0, 1.0, 1e-70), "duration"),
    (lambda: rate_dls([[1.0, 0.0], [0.0, 1.0]], [1.0, 0.0], damping=1e200), "damping"),
    (lambda: circle_path([0.0, 0.0], 1.0, [0.0], start_angle=[0.5]), "start_angle"),
    (lambda: square_vertices([0.0, 0.0], 1.0, angle=[0.5, 1.0]), "angle"),
    (lambda: residual_landscape(PlanarArm([1.0, 1.0]), [1.0, 0.5], joints=(0.5, 1)), "joints"),
    (lambda: rate_pinv(np.zeros((2, 0)), np.zeros(2)), "J"),
    (lambda: lecture_two_link_ik(1.0, 1.0, [1.0]), "target"),
    (lambda: finite_difference_jacobian(np.sin, [0.1], step="a"), "step"),
    (lambda: solve(object(), [1.0, 0.0], [0.0, 0.0]), "arm"),
    (lambda: PlanarArm(["1", "2"]), "lengths"),
    (lambda: PlanarArm([True, True]), "lengths"),
    (lambda: PlanarArm([1.0 + 1j, 1.0]), "lengths"),
    (lambda: solve(PlanarArm([1.0, 1.0]), [1.0 + 1e-3j, 0.5], [0.1, 0.1]), "target"),
    (lambda: PlanarArm([1.0, 1.0]).residual(np.zeros((3, 2)), np.zeros((2, 2))), "target"),
    (lambda: solve(PlanarArm([1.0, 1.0]), np.zeros((3, 2)), np.zeros((2, 2))), "target"),
    (lambda: rate_dls(np.zeros((3, 2, 2)), np.zeros((2, 2))), "xdot"),
])
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    if name is None:                                 # valid input: must not raise
        res = call()
        assert res.q.shape == (0, 2) and res.history.shape[1:] == (0, 2)
        return
    with pytest.raises(ValueError, match=name) as info:
        call()
    assert not isinstance(info.value, np.linalg.LinAlgError)


def test_singular_values_of_two_row_matrices_at_extreme_scales():
    J = np.array([[3.0, 0.0, 1.0], [0.0, -4.0, 2.0]])
    ref = np.linalg.svd(J, compute_uv=False)
    for s in (1e-200, 1e-80, 1.0, 1e80, 1e200):
        np.testing.assert_allclose(singular_values(s * J), s * ref, rtol=1e-13)


# ---------------------------------------------------------------------------- the protocol
def test_both_arms_answer_the_protocol_and_solve_needs_nothing_else():
    assert isinstance(PlanarArm([1.0]), Arm) and isinstance(PUMA, Arm)
    assert not isinstance(object(), Arm)


def test_spatial_arm_is_first_class_closed_form_seeds_and_unreachable():
    q_true = np.array([0.3, 0.6, -0.9, 0.4, 0.8, -0.5])
    T = PUMA.fk(q_true)
    plain = solve(PUMA, T, np.zeros(6), method="lm", max_iter=3)
    assert not plain.success
    robust = solve(PUMA, T, np.zeros(6), method="lm", max_iter=3, restarts=8)
    assert robust.success and robust.attempts == 2          # the first seed: a closed-form branch
    far = homogeneous(rotation_from_vector([0.1, 0.2, 0.3]), [2.0, 0.0, 0.0])
    res = solve(PUMA, far, np.zeros(6), method="lm", restarts=8)
    assert res.reason == "unreachable" and not res.success and res.iterations == 0
    assert res.residual == pytest.approx(np.linalg.norm(PUMA.residual(res.q, far)))
    batch = solve(PUMA, np.stack([T, far]), np.zeros(6), method="lm", restarts=8)
    assert batch.reason.tolist() == ["converged", "unreachable"]


def test_follow_works_on_the_puma():
    q0 = np.array([0.3, -0.5, 0.4, 0.2, 0.6, 0.1])
    t = np.linspace(0.0, 1.0, 51)
    T0 = PUMA.fk(q0)
    poses = np.stack([homogeneous(rotation_from_vector([0.0, 0.0, 0.3 * s]) @ T0[:3, :3],
                                  T0[:3, 3] + [0.0, 0.05 * s, 0.0]) for s in t])
    res = follow(PUMA, poses, q0, t, law="dls", damping=0.01, gain=5.0)
    assert res.completed and res.tip.shape == (51, 6) and res.max_error < 1e-2
    exact = follow(PUMA, poses, q0, t, law="inverse")
    assert exact.completed and exact.max_error < 1e-4


def test_self_motion_takes_any_arm():
    path = self_motion(PlanarArm([2.0, 1.0, 1.0]), [0.3, 0.6, 0.9], length=0.5, steps=10)
    assert path.shape == (21, 3)


def test_millimetres_behave_like_metres():
    rng = np.random.default_rng(3)
    arm, arm_mm = PlanarArm([2.0, 1.0, 1.0]), PlanarArm([2000.0, 1000.0, 1000.0])
    q = rng.uniform(-np.pi, np.pi, (200, 3))
    for task, tgt in (("position", arm.fk(q)), ("pose", arm.pose(q))):
        scale = np.array([1000.0, 1000.0, 1.0])[: tgt.shape[-1]]
        for method, opts in (("newton", {}), ("lm", {"damping": 0.1}), ("dls", {"damping": 0.05})):
            if (method == "newton") != (task == "pose"):
                continue         # Newton needs a square J; a pose mixes metres and radians, so
                # only Newton (whose step is invariant to scaling rows) is scale-free on it
            m = solve(arm, tgt, np.full(3, 0.3), method=method, tol=1e-8, task=task, **opts)
            mm_opts = {k: 1000.0 * v for k, v in opts.items()}
            mm = solve(arm_mm, tgt * scale, np.full(3, 0.3), method=method, tol=1e-5, task=task,
                       **mm_opts)
            assert np.array_equal(m.success, mm.success)
            assert (m.iterations == mm.iterations).mean() > 0.95   # rounding rarely moves a step
            same = m.success & (m.iterations == mm.iterations)
            if task == "pose":       # square: the root is isolated (up to whole turns of a joint)
                turns = np.angle(np.exp(1j * (mm.q[same] - m.q[same])))
                np.testing.assert_allclose(turns, 0.0, atol=1e-6)
    # the reach test and the robust mode are scale-free too
    for s in (1e-3, 1.0, 1e3):
        a = PlanarArm(s * np.array([1.0] * 6 + [3.0]))
        assert solve(a, [9.0 * s, 0.0], [0.3] * 7, method="lm", restarts=8, seed=0, tol=1e-12 * s).success


# ---------------------------------------------------------------------------- guarantees
def _targets(arm, q, task):
    return arm.fk(q) if task == "position" else arm.pose(q)


@st.composite
def special_q(draw, n):
    """Configurations, some stretched (outer boundary), some folded (a joint at π)."""
    q = np.array(draw(st.lists(angles, min_size=n, max_size=n)))
    kind = draw(st.sampled_from(["random", "stretched", "folded"]))
    if kind == "stretched":
        q[1:] = 0.0
    elif kind == "folded" and n > 1:
        q[draw(st.integers(1, n - 1))] = np.pi
    return q


@PROPERTY
@given(st.data())
def test_g1_g2_valid_input_never_raises_and_success_is_honest(data):
    arm = data.draw(scaled_arms())
    task = data.draw(st.sampled_from(["position", "pose"]))
    method = data.draw(st.sampled_from(["newton", "transpose", "pinv", "dls", "lm"]))
    if method == "newton" and arm.n != arm.task_dim(task):
        method = "lm"
    q = np.stack([data.draw(special_q(arm.n)) for _ in range(3)])
    tgt = _targets(arm, q, task)
    tol = 10.0 ** data.draw(st.floats(-17, -6)) * arm.scale    # down to below rounding
    res = solve_quietly(arm, tgt, np.full(arm.n, 0.3), method=method, tol=tol,
                        restarts=data.draw(st.integers(0, 3)), max_iter=30)
    recomputed = np.linalg.norm(arm.residual(res.q, tgt, task), axis=-1)
    assert np.array_equal(res.success, recomputed <= tol)
    assert np.array_equal(res.success, res.reason == "converged")
    at = solve_quietly(arm, tgt, q, method=method, tol=tol)      # start at an exact solution
    assert at.success.all() and (at.iterations == 0).all()
    # beyond the outer circle: unreachable, with the closest point
    d = tgt[:, :2] / np.linalg.norm(tgt[:, :2], axis=-1, keepdims=True).clip(1e-300)
    far = np.where(np.linalg.norm(tgt[:, :2], axis=-1, keepdims=True) > 0, d, [1.0, 0.0]) * 1.5 * arm.scale
    expected = np.full(len(far), 0.5 * arm.scale)
    if task == "pose":                      # the closest pose keeps φ: its wrist misses by the gap
        phi = tgt[:, 2]
        wrist = far - arm.lengths[-1] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        expected = np.linalg.norm(wrist, axis=-1) - (arm.scale - arm.lengths[-1])
        far = np.concatenate([far, tgt[:, 2:]], axis=-1)
    out = solve_quietly(arm, far, np.full(arm.n, 0.3), method=method, tol=tol, restarts=2)
    assert (out.reason == "unreachable").all()
    np.testing.assert_allclose(out.residual, expected, rtol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(arm.residual(out.q, far), axis=-1), out.residual, rtol=1e-12)
    # an empty batch, with and without history
    for history in (True, False, None):
        empty = solve_quietly(arm, np.zeros((0, tgt.shape[-1])), np.full(arm.n, 0.3), method=method,
                              tol=tol, restarts=1, history=history)
        assert empty.q.shape == (0, arm.n) and empty.success.shape == (0,)


@PROPERTY
@given(st.data())
def test_g3_robust_mode_solves_every_reachable_target(data):
    arm = data.draw(scaled_arms())
    task = data.draw(st.sampled_from(["position", "pose"]))
    q = np.stack([data.draw(special_q(arm.n)) for _ in range(4)])
    tgt = _targets(arm, q, task)
    tol = 1e-10 * arm.scale
    res = solve_quietly(arm, tgt, np.full(arm.n, 0.3), method="lm", restarts=8, seed=0, tol=tol)
    assert res.success.all(), (arm, task, q[~res.success], res.reason[~res.success])


@settings(max_examples=20, deadline=None)
@given(st.lists(angles, min_size=6, max_size=6), st.sampled_from([0.0, np.pi, 1e-9, None]),
       st.floats(-3.0, 3.0))
def test_g3_g5_puma_robust_mode_and_closed_form(q, theta5, log_scale):
    s = 10.0 ** log_scale
    arm = SpatialArm(PUMA.d * s, PUMA.a * s, PUMA.alpha)
    q = np.array(q)
    if theta5 is not None:
        q[4] = theta5
    T = arm.fk(q)
    Q = puma_closed_form(arm, T)
    ok = ~np.isnan(Q).any(axis=-1)
    assert ok.any()                                          # never all-NaN for a reachable pose
    err = arm.residual(Q[ok], T)
    assert np.abs(err[:, :3]).max() <= 1e-12 * s and np.abs(err[:, 3:]).max() <= 1e-12
    res = solve_quietly(arm, T, np.zeros(6), method="lm", restarts=8, seed=0, tol=1e-10 * s)
    assert res.success


@PROPERTY
@given(st.data())
def test_g4_alone_and_in_any_batch_the_same(data):
    arm = data.draw(scaled_arms())
    task = data.draw(st.sampled_from(["position", "pose"]))
    method = data.draw(st.sampled_from(["newton", "pinv", "dls", "lm"]))
    if method == "newton" and arm.n != arm.task_dim(task):
        method = "pinv"
    q = np.stack([data.draw(special_q(arm.n)) for _ in range(4)])
    tgt = _targets(arm, q, task)
    tgt[1, :2] *= 2.0                                       # likely unreachable
    q0 = np.full(arm.n, data.draw(angles))
    restarts = data.draw(st.integers(0, 3))
    tol = 1e-10 * arm.scale
    batch = solve_quietly(arm, tgt, q0, method=method, tol=tol, restarts=restarts, max_iter=30)
    for i in data.draw(st.permutations(range(4)))[:2]:
        alone = solve_quietly(arm, tgt[i], q0, method=method, tol=tol, restarts=restarts, max_iter=30)
        assert alone.success == batch.success[i] and alone.reason == batch.reason[i]
        np.testing.assert_allclose(alone.q, batch.q[i], rtol=0, atol=1e-12 * max(1.0, np.abs(alone.q).max()))
