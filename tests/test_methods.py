"""Tests of the methods beyond Newton, joint limits and the robust mode of solve()."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ikcourse import PlanarArm, solve
from ikcourse.methods import (damped_step, dls_step, lm_init, lm_step, pinv_step,
                              transpose_step)
from ikcourse.seeding import random_starts, shift_into_bounds
from ikcourse.solvers import METHODS, REASONS, RETRY_REASONS, as_bounds

LECTURE_ARM = PlanarArm([2.0, 1.0, 1.0])
LECTURE_Q0 = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
LECTURE_TARGET = np.array([0.5, 3.0, 2 * np.pi / 3])
ARM2 = PlanarArm([2.0, 1.0])
ARM7 = PlanarArm([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4])
NEW = ("transpose", "pinv", "dls", "lm")


def random_problems(arm, task, count, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (count, arm.n))
    return arm.fk(q) if task == "position" else arm.pose(q)


# ---------------------------------------------------------------------------- the steps
def test_registry_has_the_four_new_methods_none_of_them_square():
    for name in NEW:
        assert name in METHODS and not METHODS[name].square
    assert METHODS["newton"].square


def test_pinv_step_is_the_minimum_norm_least_squares_step():
    rng = np.random.default_rng(0)
    for m, n in [(2, 3), (2, 7), (3, 3), (3, 2)]:
        J = rng.normal(size=(20, m, n))
        F = rng.normal(size=(20, m))
        h, singular = pinv_step(J, F, {}, {})
        assert not singular.any()
        for k in range(20):
            ref = np.linalg.lstsq(J[k], F[k], rcond=None)[0]      # minimum-norm LS solution
            np.testing.assert_allclose(h[k], ref, atol=1e-10)
        if m < n:
            # the lecture's right inverse J^T (J J^T)^-1, and J h = F exactly
            right = np.swapaxes(J, 1, 2) @ np.linalg.inv(J @ np.swapaxes(J, 1, 2))
            np.testing.assert_allclose(h, np.einsum("knm,km->kn", right, F), atol=1e-10)
            np.testing.assert_allclose(np.einsum("kmn,kn->km", J, h), F, atol=1e-10)
            # any other exact step h + z (z in the null space of J) is longer
            z = rng.normal(size=(20, n))
            z -= np.einsum("knm,km->kn", np.linalg.pinv(J), np.einsum("kmn,kn->km", J, z))
            assert np.all(np.linalg.norm(h + z, axis=-1) > np.linalg.norm(h, axis=-1))


def test_damped_step_both_forms_agree_and_respect_the_bound():
    rng = np.random.default_rng(1)
    for m, n in [(2, 3), (3, 3), (3, 2), (2, 7)]:
        J = rng.normal(size=(30, m, n))
        F = rng.normal(size=(30, m))
        lam = rng.uniform(0.01, 1.0, 30)
        h = damped_step(J, F, lam)
        for k in range(30):
            Jk = J[k]
            a = Jk.T @ np.linalg.solve(Jk @ Jk.T + lam[k] ** 2 * np.eye(m), F[k])
            b = np.linalg.solve(Jk.T @ Jk + lam[k] ** 2 * np.eye(n), Jk.T @ F[k])
            np.testing.assert_allclose(h[k], a, atol=1e-10)
            np.testing.assert_allclose(h[k], b, atol=1e-10)
        assert np.all(np.linalg.norm(h, axis=-1) <= np.linalg.norm(F, axis=-1) / (2 * lam) + 1e-12)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6), st.floats(1e-3, 2.0),
       st.lists(st.floats(-2.0, 2.0), min_size=2, max_size=2))
def test_dls_joint_speed_bound_holds_even_at_a_singularity(entries, lam, F):
    J = np.array(entries).reshape(1, 2, 3)
    J[0, 1] = 0.37 * J[0, 0]                       # rank 1 on purpose
    h, _ = dls_step(J, np.array([F]), {}, {"damping": lam})
    assert np.linalg.norm(h) <= np.linalg.norm(F) / (2 * lam) * (1 + 1e-9) + 1e-15


def test_dls_is_buss_lambda_squared_not_the_simulations_lambda():
    J = np.array([[[1.0, 0.0], [0.0, 1.0]]])
    F = np.array([[1.0, 0.0]])
    h, _ = dls_step(J, F, {}, {"damping": 0.5})
    np.testing.assert_allclose(h, [[1.0 / (1.0 + 0.25), 0.0]])    # σ/(σ² + λ²), λ² = 0.25


def test_transpose_alpha_is_the_best_length_along_the_gradient():
    rng = np.random.default_rng(2)
    J = rng.normal(size=(10, 3, 3))
    F = rng.normal(size=(10, 3))
    h, singular = transpose_step(J, F, {}, {})
    assert not singular.any()
    g = np.einsum("kmn,km->kn", J, F)
    for k in range(10):
        alphas = np.linspace(-2, 2, 40001) * np.abs(h[k] / g[k]).max()
        resid = np.linalg.norm(F[k] - np.outer(alphas, J[k] @ g[k]), axis=-1)
        best = alphas[np.argmin(resid)]
        alpha = (h[k] @ g[k]) / (g[k] @ g[k])
        assert abs(best - alpha) <= 2e-4 * abs(alpha) + 1e-12
        assert alpha > 0                                   # a descent step


def test_every_new_step_flags_an_error_orthogonal_to_the_range():
    # the lecture's home position asked to move along the arm: J^T F = 0
    J = LECTURE_ARM.jacobian(np.zeros((1, 3)))
    F = np.array([[1.0, 0.0]])
    for step, opts in [(transpose_step, {}), (pinv_step, {}), (dls_step, {})]:
        h, singular = step(J, F, {}, opts)
        assert singular.tolist() == [True] and np.all(h == 0)
    state = lm_init(1, {})
    h, singular = lm_step(J, F, state, {})
    assert singular.tolist() == [True]
    # asked to move across the arm instead: a step exists
    for step in (transpose_step, pinv_step, dls_step):
        h, singular = step(J, np.array([[0.0, 1.0]]), {}, {})
        assert not singular.any() and np.linalg.norm(h) > 0


# ---------------------------------------------------------------------------- solving
@pytest.mark.parametrize("method", NEW)
def test_every_method_solves_the_lecture_example(method):
    res = solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0, method=method, max_iter=2000)
    assert res.success and res.reason == "converged" and res.method == method
    assert np.linalg.norm(LECTURE_ARM.residual(res.q, LECTURE_TARGET)) <= 1e-12
    assert res.history.shape == (res.iterations + 1, 3)


@pytest.mark.parametrize("method", ["pinv", "dls", "lm"])
@pytest.mark.parametrize("arm", [LECTURE_ARM, ARM7], ids=["3-link", "7-link"])
def test_redundant_position_tasks(method, arm):
    targets = random_problems(arm, "position", 300, seed=3)
    res = solve(arm, targets, np.full(arm.n, 0.3), method=method, tol=1e-10, max_iter=100)
    assert res.success.mean() > 0.98
    ok = res.success
    assert np.all(np.linalg.norm(arm.fk(res.q[ok]) - targets[ok], axis=-1) <= 1e-10)


def test_pinv_first_step_is_the_minimum_norm_one_on_a_redundant_arm():
    res = solve(LECTURE_ARM, [1.0, 2.5], LECTURE_Q0, method="pinv")
    h = res.history[0] - res.history[1]
    J = LECTURE_ARM.jacobian(LECTURE_Q0)
    F = LECTURE_ARM.residual(LECTURE_Q0, [1.0, 2.5])
    np.testing.assert_allclose(h, J.T @ np.linalg.solve(J @ J.T, F), atol=1e-13)
    # orthogonal to the null space of J: no wasted joint motion
    null = np.linalg.svd(J)[2][-1]
    assert abs(h @ null) < 1e-12


def test_lm_undoes_every_step_that_made_things_worse():
    # a start far from the target with a tiny initial damping forces rejected trials
    res = solve(ARM2, [2.14, 0.96], [-2.88, -3.04], method="lm", damping=1e-3, max_iter=200)
    assert res.success
    e, hist = res.errors, res.history
    worse = [k for k in range(1, len(e) - 1) if e[k] >= e[k - 1] and e[k - 1] > res.tol]
    assert worse, "the example should contain a rejected trial"
    for k in worse:
        np.testing.assert_allclose(hist[k + 1], hist[k - 1], atol=1e-12)   # moved back
    accepted = [e[0]] + [e[k] for k in range(1, len(e)) if k not in worse and k - 1 not in worse]
    assert np.all(np.diff(accepted) <= 1e-15)


def test_lm_batch_equals_one_by_one():
    targets = random_problems(LECTURE_ARM, "pose", 30, seed=4)
    starts = np.random.default_rng(5).uniform(-np.pi, np.pi, (30, 3))
    batch = solve(LECTURE_ARM, targets, starts, method="lm", history=True)
    for i in range(30):
        one = solve(LECTURE_ARM, targets[i], starts[i], method="lm")
        assert one.reason == batch.reason[i] and one.iterations == batch.iterations[i]
        np.testing.assert_allclose(one.q, batch.q[i], atol=1e-12)
        np.testing.assert_allclose(one.history, batch.history[:one.iterations + 1, i], atol=1e-12)


def test_near_the_singularity_dls_is_smooth_pinv_jumps_newton_breaks():
    target = LECTURE_ARM.pose(np.array([0.0, 0.0, 0.0])) + [-0.05, 0.4, 0.1]
    newton = solve(LECTURE_ARM, target, np.zeros(3))
    assert newton.reason == "singular" and newton.iterations == 0
    pinv = solve(LECTURE_ARM, target, np.zeros(3), method="pinv", max_iter=100)
    dls = solve(LECTURE_ARM, target, np.zeros(3), method="dls", damping=0.2, max_iter=500)
    jump_p = np.linalg.norm(np.diff(pinv.history, axis=0), axis=-1).max()
    jump_d = np.linalg.norm(np.diff(dls.history, axis=0), axis=-1).max()
    assert jump_d <= np.linalg.norm(dls.errors[0]) / (2 * 0.2) + 1e-12
    assert jump_p > 3 * jump_d


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(NEW), st.lists(st.floats(0.2, 3.0), min_size=2, max_size=4),
       st.lists(st.floats(-4.0, 4.0), min_size=3, max_size=3),
       st.lists(st.floats(-6.0, 6.0), min_size=4, max_size=4),
       st.sampled_from([1e-12, 1e-9, 1e-3]), st.integers(0, 30), st.booleans())
def test_never_a_false_success_for_any_method(method, lengths, target, q0, tol, max_iter, limited):
    arm = PlanarArm(lengths)
    target = np.array(target[:2] if arm.n != 3 else target)
    bounds = [[-1.0, 1.5]] * arm.n if limited else None
    start = np.clip(q0[:arm.n], -1.0, 1.5) if limited else q0[:arm.n]
    res = solve(arm, target, start, method=method, tol=tol, max_iter=max_iter, bounds=bounds,
                restarts=1)
    assert res.reason in REASONS
    assert res.success == (res.reason == "converged")
    assert np.linalg.norm(arm.residual(res.q, target)) == pytest.approx(res.residual, abs=1e-15)
    if res.success:
        assert res.residual <= tol
    if limited:
        assert np.all(res.q >= -1.0) and np.all(res.q <= 1.5)
    else:
        assert res.reason != "limits"


# ---------------------------------------------------------------------------- joint limits
def test_iterates_stay_inside_the_limits_and_reachable_targets_converge():
    bounds = [[-1.0, 1.0], [0.0, 2.5]]
    target = ARM2.fk([0.6, 1.2])
    for method in ("newton", "pinv", "dls", "lm"):
        res = solve(ARM2, target, [-0.9, 0.1], method=method, bounds=bounds, max_iter=300)
        assert res.success, (method, res.message)
        lo, hi = as_bounds(bounds, 2)
        assert np.all(res.history >= lo) and np.all(res.history <= hi)


def test_target_reachable_only_outside_the_limits_is_reported_as_such():
    bounds = [[-0.5, 0.5], [-2.0, 2.0]]
    arm = PlanarArm([1.0, 1.0])
    # both exact solutions of (0, 1.5) need θ1 = 0.72 or 2.42 rad: outside [-0.5, 0.5]
    q, ok, complete = arm.closed_form(np.array([[0.0, 1.5]]), "position")
    assert ok.all() and np.all(np.abs(q[0, :, 0]) > 0.5)
    res = solve(arm, [0.0, 1.5], [0.1, 0.1], method="lm", bounds=bounds, restarts=5)
    assert res.reason == "limits" and not res.success
    assert res.attempts == 1                       # proven by the closed form: no restarts
    assert np.all(res.q >= [-0.5, -2.0]) and np.all(res.q <= [0.5, 2.0])
    assert res.message.startswith("limits: the joint limits block the way")
    # without the limits it is an ordinary target
    assert solve(arm, [0.0, 1.5], [0.1, 0.1], method="lm").success
    # a redundant arm without closed form: every restart ends against a limit
    arm3 = PlanarArm([1.0, 1.0, 1.0])
    r3 = solve(arm3, [0.0, 2.5], [0.1, 0.1, 0.1], method="lm", bounds=[[-0.3, 0.3]] * 3,
               restarts=3)
    assert r3.reason == "limits" and r3.attempts == 4
    assert "limits" in REASONS


def test_limits_equal_to_the_full_circle_change_nothing_for_reachable_targets():
    targets = random_problems(ARM2, "position", 200, seed=6)
    free = solve(ARM2, targets, [0.3, 0.3], method="lm", tol=1e-10, restarts=4)
    wide = solve(ARM2, targets, [0.3, 0.3], method="lm", tol=1e-10, restarts=4,
                 bounds=[[-np.inf, np.inf]] * 2)
    assert free.success.all() and wide.success.all()
    np.testing.assert_allclose(free.q, wide.q, rtol=0, atol=1e-12)


@pytest.mark.parametrize("bounds", [[[0.0, 1.0]], [[0.0, 1.0], [1.0, 0.0]], "abc",
                                    [[0.0, np.nan], [0.0, 1.0]], [[np.inf, 1.0], [0.0, 1.0]]])
def test_bad_bounds_raise_value_error_naming_them(bounds):
    with pytest.raises(ValueError, match="bounds"):
        solve(ARM2, [1.0, 1.0], [0.5, 0.5], bounds=bounds)


def test_start_outside_the_limits_is_refused():
    with pytest.raises(ValueError, match="q0"):
        solve(ARM2, [1.0, 1.0], [2.0, 0.5], bounds=[[-1.0, 1.0], [-1.0, 1.0]])


def test_shift_into_bounds_uses_the_2pi_freedom():
    q = np.array([[3.0, -3.0]])
    s, inside = shift_into_bounds(q, np.array([-np.pi / 2, 2.0]), np.array([np.pi, 4.0]))
    np.testing.assert_allclose(s, [[3.0, -3.0 + 2 * np.pi]])
    assert inside.tolist() == [True]
    _, out = shift_into_bounds(q, np.array([-0.5, -0.5]), np.array([0.5, 0.5]))
    assert out.tolist() == [False]


# ---------------------------------------------------------------------------- robust mode
@pytest.mark.parametrize("arm, task", [(ARM2, "position"), (LECTURE_ARM, "pose"),
                                       (LECTURE_ARM, "position"), (ARM7, "position")],
                         ids=["2-link position", "3-link pose", "3-link position", "7-link position"])
def test_robust_mode_solves_every_reachable_target(arm, task):
    """The documented claim (method="lm", restarts=8) on 5000 targets per task; the
    benchmark measures the same on 10^5."""
    targets = random_problems(arm, task, 5000, seed=7)
    res = solve(arm, targets, np.full(arm.n, 0.3), method="lm", tol=1e-10, restarts=8, seed=0)
    assert res.success.all(), set(res.reason[~res.success].tolist())
    true = np.linalg.norm(arm.residual(res.q, targets), axis=-1)
    assert np.all(true <= 1e-10)
    assert res.attempts.max() <= 9 and res.attempts.min() == 1
    assert np.all(res.total_iterations >= res.iterations)


def test_restarts_come_from_default_rng_seed_and_are_reproducible():
    # straight start, target along the arm: J^T F = 0, no method can move
    arm = LECTURE_ARM
    target = [2.5, 0.0]
    first = solve(arm, target, np.zeros(3), method="lm")
    assert first.reason == "singular"
    res = solve(arm, target, np.zeros(3), method="lm", restarts=3, seed=11)
    assert res.success and res.attempts == 2
    start = random_starts(3, 3, seed=11)[0]
    np.testing.assert_array_equal(start, np.random.default_rng(11).random(3) * 2 * np.pi - np.pi)
    by_hand = solve(arm, target, start, method="lm")
    np.testing.assert_array_equal(res.q, by_hand.q)
    np.testing.assert_array_equal(res.history, by_hand.history)
    assert res.total_iterations == first.iterations + by_hand.iterations
    again = solve(arm, target, np.zeros(3), method="lm", restarts=3, seed=11)
    np.testing.assert_array_equal(again.q, res.q)
    other = solve(arm, target, np.zeros(3), method="lm", restarts=3, seed=12)
    assert other.success and not np.allclose(other.q, res.q)     # a different solution


def test_closed_form_seeds_come_before_random_ones():
    arm = ARM2
    res = solve(arm, [2.0, 0.0], [0.0, 0.0], method="lm", restarts=3)
    assert res.success and res.attempts == 2 and res.iterations <= 1
    q, _, _ = arm.closed_form(np.array([[2.0, 0.0]]), "position")
    assert np.min(np.linalg.norm(q[0] - res.q, axis=-1)) < 1e-9
    no_cf = solve(arm, [2.0, 0.0], [0.0, 0.0], method="lm", restarts=3, closed_form=False)
    assert no_cf.success and no_cf.iterations > 1


def test_each_problem_is_retried_until_a_start_works_and_then_no_more():
    """Rows of one batch done after different rounds: the row whose target is the tip at the
    k-th random start converges at attempt k + 2 (max_iter=0: an attempt only checks its start)
    and is not retried after it; the others keep their first or last attempt."""
    arm = PlanarArm([1.0, 0.8, 0.6, 0.4])                  # no closed form: random starts only
    q0 = np.full(4, 0.3)
    starts = random_starts(4, 5, seed=4)
    order = [3, 0, 4, 1, 2]
    targets = np.concatenate([arm.fk(starts[order]), arm.fk(q0[None]), [[9.0, 0.0]],
                              arm.fk(np.array([[1.2, -0.4, 0.9, 0.2]]))])
    res = solve(arm, targets, q0, method="lm", max_iter=0, restarts=5, seed=4)
    assert res.attempts.tolist() == [k + 2 for k in order] + [1, 1, 6]
    assert res.reason.tolist() == ["converged"] * 6 + ["unreachable", "max_iter"]
    np.testing.assert_array_equal(res.q[:5], starts[order])
    np.testing.assert_array_equal(res.q[5], q0)
    np.testing.assert_array_equal(res.q[7], starts[4])       # the last attempt's start
    assert res.total_iterations.tolist() == [0] * 8


def test_random_starts_follow_the_closed_form_seeds():
    """Both closed-form seeds fail (tol below rounding), so attempts 4-6 start from the random
    starts 0-2: the last is what is returned, and every attempt's iterations are counted."""
    target, q0, kw = ARM2.fk([0.7, 1.1]), np.array([0.3, 0.3]), dict(method="lm", tol=1e-300, max_iter=2)
    res = solve(ARM2, target, q0, restarts=5, seed=5, **kw)
    assert res.attempts == 6 and not res.success
    branches, ok, _ = ARM2.closed_form(target[None], "position")
    assert ok.all()
    starts = random_starts(2, 5, seed=5)
    tries = [solve(ARM2, target, s, **kw) for s in [q0, *branches[0], *starts[:3]]]
    assert all(t.reason in RETRY_REASONS for t in tries)
    last = tries[-1]
    np.testing.assert_array_equal(res.q, last.q)
    np.testing.assert_array_equal(res.history, last.history)
    assert (res.reason, res.iterations) == (last.reason, last.iterations)
    assert res.total_iterations == sum(t.iterations for t in tries)

def test_robust_batch_equals_one_by_one_and_restarts_do_not_depend_on_the_batch():
    targets = np.array([[2.5, 0.0], [1.0, 2.0], [3.5, 0.0], [-2.0, 0.0], [9.0, 0.0]])
    batch = solve(LECTURE_ARM, targets, np.zeros(3), method="lm", restarts=4, seed=3,
                  history=True)
    assert batch.reason.tolist()[-1] == "unreachable" and batch.attempts[-1] == 1
    assert batch.attempts.max() > 1
    for i in range(len(targets)):
        one = solve(LECTURE_ARM, targets[i], np.zeros(3), method="lm", restarts=4, seed=3)
        assert one.reason == batch.reason[i] and one.attempts == batch.attempts[i]
        np.testing.assert_array_equal(one.q, batch.q[i])
        np.testing.assert_array_equal(one.history, batch.history[:one.iterations + 1, i])
        assert one.total_iterations == batch.total_iterations[i]


@pytest.mark.parametrize("kwargs, name", [
    ({"restarts": -1}, "restarts"), ({"restarts": 1.5}, "restarts"), ({"seed": -3}, "seed"),
    ({"seed": "x"}, "seed"), ({"closed_form": "yes"}, "closed_form"),
    ({"method": "dls", "damping": -0.1}, "damping"), ({"method": "dls", "damping": 0.0}, "damping"),
    ({"method": "lm", "up": 0.5}, "up"), ({"method": "pinv", "damping": 0.1}, "damping"),
    ({"method": "transpose", "rcond": "x"}, "rcond"),
])
def test_bad_robust_arguments_raise_value_error_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0, **kwargs)


def test_unreachable_target_with_limits_keeps_q_inside_them():
    bounds = [[-0.5, 0.5], [-1.0, 1.0]]
    # closest configuration (θ = (π/2, 0)) violates the limits: iterate within them instead
    res = solve(ARM2, [0.0, 5.0], [0.1, 0.1], method="lm", bounds=bounds, restarts=3)
    assert res.reason == "unreachable" and res.attempts == 1 and not res.success
    assert np.all(res.q >= [-0.5, -1.0]) and np.all(res.q <= [0.5, 1.0])
    assert res.residual > 2.0
    # closest configuration (θ = (0.2, 0)) fits: it is used as is
    fit = solve(ARM2, 4.0 * np.array([np.cos(0.2), np.sin(0.2)]), [0.1, 0.1], bounds=bounds)
    assert fit.reason == "unreachable" and fit.iterations == 0
    np.testing.assert_allclose(fit.q, [0.2, 0.0], atol=1e-12)
    assert fit.residual == pytest.approx(1.0)


def test_messages_of_the_new_reasons_and_methods():
    res = solve(ARM2, [2.0, 0.0], [0.0, 0.0], method="dls")
    assert res.reason == "singular" and "JᵀF = 0" in res.message and "no dls step" in res.message
    assert "Newton" in solve(ARM2, [2.0, 0.0], [0.0, 0.0]).message


# ---------------------------------------------------------------------------- the fast paths
def _lapack_is_openblas() -> bool:
    return "openblas" in np.show_config(mode="dicts")["Build Dependencies"]["lapack"]["name"].lower()


@pytest.mark.parametrize("size", [1, 2, 3])
def test_small_lu_is_lapacks_arithmetic(size):
    """The element-by-element LU of 2 x 2 / 3 x 3 batches gives np.linalg.solve's bits (with
    numpy's OpenBLAS; to rounding elsewhere), ties and exactly singular systems included."""
    from ikcourse.methods import _lu_solve_small
    rng = np.random.default_rng(size)
    K = 4000
    A = np.concatenate([rng.normal(size=(K, size, size)),
                        rng.integers(-2, 3, size=(K, size, size)).astype(float),   # ties, zeros
                        LECTURE_ARM.jacobian(rng.uniform(-4, 4, (K, 3)), "pose")[:, :size, :size]])
    b = rng.normal(size=(A.shape[0], size))
    with np.errstate(all="ignore"):
        x = _lu_solve_small(A, b)
    singular = np.linalg.det(A) == 0
    assert singular.any() and not np.isfinite(x[singular]).all(axis=-1).any()
    ref = np.linalg.solve(A[~singular], b[~singular][..., None])[..., 0]
    if _lapack_is_openblas():
        assert np.array_equal(x[~singular], ref)
    else:
        np.testing.assert_allclose(x[~singular], ref, rtol=1e-9, atol=1e-12)


def test_fused_kinematics_are_the_public_ones_bit_for_bit():
    rng = np.random.default_rng(4)
    for arm in (ARM2, LECTURE_ARM, PlanarArm([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4])):
        q = rng.uniform(-7, 7, (300, arm.n))
        for task in ("position", "pose"):
            target = rng.uniform(-3, 3, (300, arm.task_dim(task)))
            F, J = arm._residual_jacobian(q, target, task)
            assert np.array_equal(F, arm.residual(q, target, task))
            assert np.array_equal(J, arm.jacobian(q, task)) and J.flags.c_contiguous

    class Offset(PlanarArm):           # a subclass with its own kinematics is asked for them
        def residual(self, q, target, task=None):
            return super().residual(q, target, task) + 0.5

    assert Offset([1.0, 1.0])._residual_jacobian is None
    res = solve(Offset([1.0, 1.0]), [1.0, 1.0], [0.3, 1.2])      # its residual, not PlanarArm's
    assert res.success
    np.testing.assert_allclose(PlanarArm([1.0, 1.0]).fk(res.q), [0.5, 0.5], atol=1e-12)


def _hard_steps(rng, K, m, n):
    """Jacobians and residuals with the cases the shortcuts must not change: exactly singular
    and rank-deficient J, F orthogonal to the range of J (no descent), zero rows, huge and tiny
    scales."""
    J = rng.normal(size=(K, m, n)) * 10.0 ** rng.integers(-6, 6, size=(K, 1, 1))
    F = rng.normal(size=(K, m)) * 10.0 ** rng.integers(-160, 3, size=(K, 1))
    J[:K // 8] = 0.0                                        # no Jacobian at all
    J[K // 8:K // 4, :, 0] = J[K // 8:K // 4, :, 1]         # two equal columns
    if m <= n:
        J[K // 4:3 * K // 8, -1] = 0.0                      # a zero row, F along it: no descent
        F[K // 4:3 * K // 8] = 0.0
        F[K // 4:3 * K // 8, -1] = 1.0
    F[3 * K // 8:K // 2] = 0.0
    return J, F


def _symmetric_elimination(A, b):
    """Textbook Gaussian elimination without pivoting on a symmetric matrix, reading its
    upper triangle (row k's entries as the multipliers' numerators), then back substitution
    left to right: one system, Python floats. None where a pivot is 0."""
    A, b, s = [list(map(float, row)) for row in A], list(map(float, b)), len(b)
    for k in range(s):
        if A[k][k] == 0.0:
            return None
        for i in range(k + 1, s):
            lk = A[k][i] / A[k][k]
            for j in range(i, s):
                A[i][j] = A[i][j] - lk * A[k][j]
            b[i] = b[i] - lk * b[k]
    x = [0.0] * s
    for i in range(s - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, s):
            acc = acc - A[i][j] * x[j]
        x[i] = acc / A[i][i]
    return x


def _plain_damped(J, F, lam):
    """The damped step written plainly (λ²·I added, one system at a time, no shortcuts): for
    systems up to 3 x 3 by symmetric Gaussian elimination without pivoting (as the course
    solves them: the damped matrix is positive definite), larger ones by LAPACK. J Jᵀ (or
    Jᵀ J) is the sum of the products in index order, each rounded, as the course computes it
    (not BLAS, whose fused multiply-adds round differently)."""
    K, m, n = J.shape
    Jt = np.swapaxes(J, -1, -2)
    rows = J if m <= n else Jt                               # (K, s, d): A = rows rowsᵀ
    A = np.zeros((K, rows.shape[1], rows.shape[1]))
    for k in range(rows.shape[2]):
        A = A + rows[:, :, None, k] * rows[:, None, :, k]
    A = A + (lam ** 2)[:, None, None] * np.eye(min(m, n))
    rhs = F[..., None] if m <= n else Jt @ F[..., None]
    y = np.full(rhs.shape, np.nan)
    for k in range(K):
        if min(m, n) <= 3:
            x = _symmetric_elimination(A[k], rhs[k, :, 0])
            if x is not None:
                y[k, :, 0] = x
            continue
        try:
            y[k] = np.linalg.solve(A[k], rhs[k])
        except np.linalg.LinAlgError:
            pass
    h = (Jt @ y)[..., 0] if m <= n else y[..., 0]
    bad = ~np.all(np.isfinite(h), axis=-1)
    if bad.any():
        from ikcourse.tolerances import DAMPING_FLOOR
        floor = DAMPING_FLOOR * np.linalg.norm(J[bad], axis=(-2, -1))
        h[bad] = _plain_damped(J[bad], F[bad], np.maximum(lam[bad], np.where(floor > 0, floor, 1.0)))
    return h


def _plain_no_descent(J, F, rcond):
    g = np.einsum("kmn,km->kn", J, F)
    fn = np.linalg.norm(F, axis=-1)
    return (np.linalg.norm(g, axis=-1) <= rcond * np.sqrt(np.einsum("kij,kij->k", J, J)) * fn) & (fn > 0)


def _plain_step(name, J, F, state):
    """The step rules as first written (before the loop's kernels): the reference."""
    K, m, n = J.shape
    if name == "newton":
        h, singular = np.zeros(F.shape), np.zeros(K, dtype=bool)
        for k in range(K):
            try:
                h[k] = np.linalg.solve(J[k], F[k])
            except np.linalg.LinAlgError:
                singular[k] = True
        size = np.linalg.norm(h, axis=-1)
        huge = np.linalg.norm(F, axis=-1) <= 1e-13 * np.sqrt(np.einsum("kij,kij->k", J, J)) * size
        singular |= (huge & (size > 0)) | ~np.all(np.isfinite(h), axis=-1)
    elif name == "dls":
        h = _plain_damped(J, F, np.full(K, 0.05))
        singular = _plain_no_descent(J, F, 1e-13) | ~np.all(np.isfinite(h), axis=-1)
    else:
        err = np.linalg.norm(F, axis=-1)
        state.setdefault("applied_step", np.zeros((K, n)))
        lam, base, returning = state["damping"], state["base_error"], state["returning"]
        judged = ~returning & np.isfinite(base)
        worse = judged & (err >= base)
        better = judged & ~worse
        lam[worse] *= 4.0
        lam[better] = np.maximum(lam[better] / 3.0, 1e-12)
        h = _plain_damped(J, F, lam)
        singular = _plain_no_descent(J, F, 1e-13) & ~worse
        h[worse] = -state["applied_step"][worse]
        base[~worse] = err[~worse]
        returning[:] = worse
        singular |= ~np.all(np.isfinite(h), axis=-1)
    h[singular] = 0.0
    if name == "lm":
        state["applied_step"] = h.copy()
    return h, singular


@pytest.mark.parametrize("name", ["newton", "dls", "lm"])
def test_kernels_are_the_steps_bit_for_bit(name):
    """The loop's fast form of a rule (``Method.kernel``: ‖F‖ given, ‖h‖ returned, the
    finiteness test from the norm, element-by-element solves for batches) gives the public step's
    h and singular mask exactly, and both equal the rule written plainly (one solve per problem:
    LAPACK for Newton, symmetric elimination for the damped systems; numpy's norms): the
    shortcuts change no bit."""
    from ikcourse.methods import _row_norm
    rule = METHODS[name]
    rng = np.random.default_rng(7)
    for K in (1, 5, 63, 64, 400):
        for m, n in ([(2, 2), (3, 3)] if name == "newton" else [(2, 2), (2, 3), (3, 3), (3, 2), (2, 7)]):
            J, F = _hard_steps(rng, K, m, n)
            state = rule.init_state(K, rule.options) if rule.init_state else {}
            twin = {key: val.copy() for key, val in state.items()}
            plain = {key: val.copy() for key, val in state.items()}
            for _ in range(3):                  # LM: its state carries over between steps
                h, singular = rule.step(J, F, state, rule.options)
                with np.errstate(all="ignore"):
                    hk, hn, sk = rule.kernel(J, F, _row_norm(F), twin, rule.options)
                    hp, sp = _plain_step(name, J, F, plain)
                assert np.array_equal(h, hk) and np.array_equal(singular, sk)
                if _lapack_is_openblas():
                    assert np.array_equal(h, hp) and np.array_equal(singular, sp)
                    assert all(np.array_equal(state[key], plain[key]) for key in state)
                assert np.array_equal(hn[~sk], _row_norm(hk)[~sk])
                assert sorted(state) == sorted(twin)
                assert all(np.array_equal(state[key], twin[key]) for key in state)
                F = F * 0.5 + rng.normal(size=F.shape) * 1e-3


def test_no_descent_shortcut_is_the_test_itself():
    """The vanishing-gradient test is run only on problems below a cheap bound; the answer is
    the full test's, vanishing gradients, underflowing residuals and rcond = 0 included."""
    from ikcourse.methods import _no_descent, _no_descent_rows, _row_norm
    rng = np.random.default_rng(8)
    flagged = 0
    for K in (3, 64, 500):
        for m, n in [(2, 3), (3, 3), (2, 7)]:
            J, F = _hard_steps(rng, K, m, n)
            g = np.einsum("kmn,km->kn", J, F)
            for rcond in (1e-13, 0.0, 1.0):
                fast = _no_descent(J, F, g, rcond)
                full = _no_descent_rows(J, g, rcond, _row_norm(F))
                assert np.array_equal(fast, full)
                flagged += int(full.sum())
    assert flagged > 0


def test_stall_shortcut_is_the_stall_test():
    """solve's stall test ‖h‖ ≤ STALL_STEP (1 + ‖θ‖) with its cheap bound first: the same mask,
    steps right at the threshold, q = 0 and one huge |q| included."""
    from ikcourse.methods import _row_norm
    from ikcourse.solvers import STALL_STEP, _short
    rng = np.random.default_rng(9)
    for K, n in [(1, 2), (70, 3), (500, 7)]:
        q = rng.normal(size=(K, n)) * 10.0 ** rng.integers(-3, 4, size=(K, 1))
        q[0] = 0.0
        exact = STALL_STEP * (1.0 + _row_norm(q))
        hn = exact * rng.choice([0.5, 1.0, np.nextafter(1.0, 2.0), 2.0, 1e6], size=K)
        assert np.array_equal(_short(hn, q), hn <= exact)
        q[-1, 0] = 1e300                      # ‖q‖ overflows: that row's bound is inf
        with np.errstate(over="ignore"):
            exact = STALL_STEP * (1.0 + _row_norm(q))
            assert np.array_equal(_short(exact, q), np.ones(K, dtype=bool))


@pytest.mark.parametrize("shape", [(3, 3), (2, 7), (3, 2), (2, 2), (6, 6), (2, 9), (1, 4)])
def test_gram_is_the_sum_of_products_in_order_whatever_the_batch(shape):
    """J Jᵀ / Jᵀ J of the damped solve: each entry (p_0 + p_1) + p_2 + ..., each product rounded,
    the same bits for a problem alone as in any batch (both sides of _GRAM_ROWS), symmetric."""
    from ikcourse.methods import _GRAM_ROWS, _gram
    m, n = shape
    J = np.random.default_rng(m * 10 + n).normal(size=(_GRAM_ROWS + 9, m, n)) * 3.0
    J[0] = 0.0
    J[1, 0] = -0.0
    for wide in (True, False):
        rows = J if wide else np.swapaxes(J, -1, -2)
        plain = np.empty((rows.shape[1], rows.shape[1], J.shape[0]))
        for a in range(rows.shape[1]):
            for b in range(rows.shape[1]):
                for k in range(J.shape[0]):
                    acc = float(rows[k, a, 0] * rows[k, b, 0])
                    for j in range(1, rows.shape[2]):
                        acc = acc + float(rows[k, a, j] * rows[k, b, j])
                    plain[a, b, k] = acc
        batch = _gram(J, wide)
        assert np.array_equal(batch + 0.0, plain + 0.0)
        alone = np.concatenate([_gram(J[k:k + 1], wide) for k in range(J.shape[0])], axis=-1)
        small = _gram(J[:_GRAM_ROWS - 1], wide)
        assert np.array_equal(batch, alone) and np.array_equal(batch[..., :_GRAM_ROWS - 1], small)
        assert np.array_equal(batch, np.swapaxes(batch, 0, 1))
        ref = np.einsum("kij,kpj->ipk", rows, rows)
        assert np.allclose(batch, ref, rtol=1e-14, atol=1e-12)
        broken = plain.copy()
        broken[0, -1, 5] = np.nextafter(broken[0, -1, 5], np.inf)       # one ulp: the check sees it
        assert not np.array_equal(batch + 0.0, broken + 0.0)


@pytest.mark.parametrize("shape", [(3, 3), (2, 3), (3, 2), (2, 2), (2, 7), (1, 4), (3, 1)])
def test_damped_solve_is_the_same_alone_or_in_any_batch_and_solves_the_system(shape):
    """The damped solve up to 3 x 3 (symmetric elimination, methods._ldl_solve): on Python floats
    below _LDL_FLOATS problems, as vectors from there: a problem's h has the same bits alone as
    in a batch of either kind, and it solves (J Jᵀ + λ² I) y = F (or the Jᵀ J form) to rounding;
    exactly singular systems (λ = 0, J = 0) come out not finite, never raise."""
    from ikcourse.methods import _LDL_FLOATS, _damped_solve, _ldl_solve, _ldl_solve_floats
    m, n = shape
    rng = np.random.default_rng(m * 10 + n)
    K = 300
    J = rng.normal(size=(K, m, n)) * 10.0 ** rng.integers(-3, 3, size=(K, 1, 1))
    F = rng.normal(size=(K, m))
    lam = 10.0 ** rng.uniform(-4, 1, K)
    J[:3] = 0.0
    lam[:2] = 0.0                                        # 0 x 0 + 0: singular
    J[3, 0] = -0.0
    with np.errstate(all="ignore"):
        batch = _damped_solve(J, F, lam)
        alone = np.concatenate([_damped_solve(J[k:k + 1], F[k:k + 1], lam[k:k + 1]) for k in range(K)])
        few = np.concatenate([_damped_solve(J[k:k + _LDL_FLOATS - 1], F[k:k + _LDL_FLOATS - 1],
                                            lam[k:k + _LDL_FLOATS - 1])
                              for k in range(0, K, _LDL_FLOATS - 1)])
    assert np.array_equal(batch, alone, equal_nan=True) and np.array_equal(batch, few, equal_nan=True)
    assert not np.isfinite(batch[:2]).any() and np.isfinite(batch[2:]).all()
    s = min(m, n)
    for k in range(2, K):
        A = (J[k] @ J[k].T if m <= n else J[k].T @ J[k]) + lam[k] ** 2 * np.eye(s)
        y = np.linalg.solve(A, F[k] if m <= n else J[k].T @ F[k])
        h = J[k].T @ y if m <= n else y
        assert np.allclose(batch[k], h, rtol=1e-8, atol=1e-12 * np.abs(h).max()), k
    # the float and vector forms of the elimination itself, bit for bit; an ulp in G shows
    G = rng.normal(size=(s, s, 50))
    G = G + np.swapaxes(G, 0, 1)
    b = rng.normal(size=(s, 50))
    with np.errstate(all="ignore"):
        vec = _ldl_solve(G, 0.5, b)
    floats = np.array([_ldl_solve_floats(G[..., k].tolist(), 0.5, b[:, k].tolist()) for k in range(50)]).T
    assert np.array_equal(vec, floats)
    G[0, s - 1, 7] = np.nextafter(G[0, s - 1, 7], np.inf)
    assert s == 1 or not np.array_equal(_ldl_solve(G, 0.5, b), vec)
