"""Tests of ikcourse.solvers: solve / IKResult, Newton-Raphson, batches, honest failure."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ikcourse import IKResult, PlanarArm, solve
from ikcourse.solvers import METHODS, REASONS, Method, Reachability, newton_step, register_method

LECTURE_ARM = PlanarArm([2.0, 1.0, 1.0])
LECTURE_Q0 = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
LECTURE_TARGET = np.array([0.5, 3.0, 2 * np.pi / 3])


def newton_by_hand(arm, target, q0, steps):
    """The textbook loop, written independently of solve."""
    q = np.array(q0, dtype=float)
    out = [q.copy()]
    for _ in range(steps):
        F = arm.residual(q, target)
        J = arm.jacobian(q, "pose" if len(target) == 3 else "position")
        q = q - np.linalg.solve(J, F)
        out.append(q.copy())
    return np.array(out)


# ---------------------------------------------------------------------------- single problems
def test_lecture_example_converges_to_a_true_root():
    res = solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0)
    assert isinstance(res, IKResult)
    assert res.success and res.reason == "converged" and res.method == "newton"
    assert res.residual <= 1e-12
    assert np.allclose(LECTURE_ARM.pose(res.q), LECTURE_TARGET, atol=1e-12)
    assert res.history.shape == (res.iterations + 1, 3)
    assert res.errors.shape == (res.iterations + 1,)
    assert np.array_equal(res.history[0], LECTURE_Q0)
    assert np.array_equal(res.history[-1], res.q)
    assert res.errors[-1] == res.residual
    assert res.attempts == 1
    assert np.allclose(res.reached, LECTURE_TARGET, atol=1e-12)


def test_solve_equals_the_hand_written_newton_loop():
    res = solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0)
    by_hand = newton_by_hand(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0, res.iterations)
    np.testing.assert_allclose(res.history, by_hand, rtol=0, atol=1e-14)
    errors = np.linalg.norm(LECTURE_ARM.residual(by_hand, LECTURE_TARGET), axis=-1)
    np.testing.assert_allclose(res.errors, errors, rtol=0, atol=1e-15)


def test_quadratic_convergence_near_the_root():
    res = solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0)
    e = res.errors
    # the last steps: e_{k+1} ≈ C e_k^2 with a moderate C, and order log(e_{k+1})/log(e_k) ≈ 2
    ratios = e[3:-1] / e[2:-2] ** 2
    assert np.all(ratios < 5.0)
    order = np.log(e[4] / e[3]) / np.log(e[3] / e[2])
    assert 1.7 < order < 2.3


def test_position_task_two_links():
    arm = PlanarArm([1.0, 1.0])
    res = solve(arm, [1.0, 1.0], [0.3, 1.2])
    assert res.success
    assert np.allclose(arm.fk(res.q), [1.0, 1.0], atol=1e-12)


def test_angle_target_is_wrapped():
    shifted = LECTURE_TARGET + np.array([0.0, 0.0, -2 * np.pi])
    a = solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0)
    b = solve(LECTURE_ARM, shifted, LECTURE_Q0)
    assert b.success
    np.testing.assert_allclose(a.q, b.q, atol=1e-12)


def test_max_iter_is_honest():
    res = solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0, max_iter=2)
    assert not res.success and res.reason == "max_iter" and res.iterations == 2
    assert res.residual > 1e-12 and res.history.shape == (3, 3)
    zero = solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0, max_iter=0)
    assert zero.iterations == 0 and zero.reason == "max_iter"
    assert np.array_equal(zero.q, LECTURE_Q0)


def test_already_solved_start_takes_zero_steps():
    q = np.array([0.2, 0.4, -0.3])
    res = solve(LECTURE_ARM, LECTURE_ARM.pose(q), q)
    assert res.success and res.iterations == 0 and np.array_equal(res.q, q)


def test_singular_start_is_reported_not_raised():
    # the lecture's home position: J(0) has a zero row (all links on the x axis)
    res = solve(LECTURE_ARM, [3.0, 1.0, 0.5], np.zeros(3))
    assert not res.success and res.reason == "singular" and res.iterations == 0
    assert np.array_equal(res.q, np.zeros(3))
    assert "singular" in res.message
    arm2 = PlanarArm([1.0, 1.0])
    res2 = solve(arm2, [0.5, 0.5], [0.3, 0.0])  # elbow straight: singular 2x2 Jacobian
    assert res2.reason == "singular" and not res2.success


def test_stalled_when_the_tolerance_is_below_machine_precision():
    """tol = 1e-300 cannot be met unless rounding happens to give ‖F‖ = 0 exactly (the lecture's
    example does on some CPUs): otherwise the answer is "stalled" at the rounding floor, never a
    false success, and the iteration stops long before max_iter."""
    rng = np.random.default_rng(5)
    targets = LECTURE_ARM.pose(rng.uniform(-np.pi, np.pi, (20, 3)))
    res = solve(LECTURE_ARM, np.vstack([LECTURE_TARGET, targets]), LECTURE_Q0, tol=1e-300, max_iter=200)
    stalled = res.reason == "stalled"
    assert np.all(res.residual[res.success] == 0.0)
    assert stalled.sum() >= 10 and not np.any(res.success & stalled)
    assert np.all(res.iterations[stalled] < 200) and np.all(res.residual[stalled] < 1e-13)


# ---------------------------------------------------------------------------- unreachable
def test_unreachable_position_reports_the_closest_point():
    arm = PlanarArm([2.0, 1.0])
    res = solve(arm, [0.0, 5.0], [0.1, 0.1])
    assert not res.success and res.reason == "unreachable"
    np.testing.assert_allclose(arm.fk(res.q), [0.0, 3.0], atol=1e-12)
    np.testing.assert_allclose(res.reached, [0.0, 3.0], atol=1e-12)
    assert res.residual == pytest.approx(2.0)
    assert "(0.0000, 3.0000)" in res.message and "2.0000 away" in res.message
    inner = solve(arm, [0.25, 0.0], [0.1, 0.1])            # inside the hole r < 1
    assert inner.reason == "unreachable"
    np.testing.assert_allclose(arm.fk(inner.q), [1.0, 0.0], atol=1e-12)
    assert inner.residual == pytest.approx(0.75)


def test_unreachable_pose_wrist_outside_the_sub_arm():
    # wrist = (3.9, 0) − 1·(cos π, sin π) = (4.9, 0): the first two links reach only 3
    res = solve(LECTURE_ARM, [3.9, 0.0, np.pi], LECTURE_Q0)
    assert res.reason == "unreachable" and not res.success
    pose = LECTURE_ARM.pose(res.q)
    np.testing.assert_allclose(pose[:2], [2.0, 0.0], atol=1e-12)
    assert np.isclose(np.cos(pose[2]), -1.0)
    assert res.residual == pytest.approx(1.9)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.2, 3.0), min_size=1, max_size=5),
       st.floats(-8.0, 8.0), st.floats(-8.0, 8.0))
def test_closest_point_is_really_closest(lengths, x, y):
    arm = PlanarArm(lengths)
    r = arm.reachability(np.array([[x, y]]), "position")
    if r.gap[0] > 0:
        reached = arm.fk(r.closest_q[0])
        assert np.linalg.norm(reached - [x, y]) == pytest.approx(r.gap[0], abs=1e-9)
    # no sampled configuration gets closer than the reported distance
    rng = np.random.default_rng(0)
    qs = rng.uniform(-np.pi, np.pi, (4000, arm.n))
    sampled = np.linalg.norm(arm.fk(qs) - [x, y], axis=-1).min()
    assert sampled >= r.gap[0] - 1e-9
    lo, hi = arm.reach
    rad = np.hypot(x, y)
    assert (r.gap[0] == 0) == (lo <= rad <= hi) == bool(r.reachable[0])


def test_reachability_hook_can_be_disabled_and_replaced():
    arm = PlanarArm([2.0, 1.0])
    res = solve(arm, [0.0, 5.0], [0.1, 0.1], reachability=None, max_iter=20)
    assert not res.success and res.reason in ("max_iter", "singular", "stalled")
    calls = []

    def hook(a, target, task, slack):
        calls.append((target.shape, task))
        assert 1e-12 < slack < 1e-11             # tol + rounding relative to the arm's size
        return None

    solve(arm, [[1.0, 1.0], [0.5, 2.0]], [0.3, 1.0], reachability=hook)
    assert calls == [((2, 2), "position")]


def test_arm_with_its_own_reachability_method():
    class FussyArm(PlanarArm):
        def reachability(self, target, task, slack):
            k = len(target)
            return Reachability(np.ones(k), np.zeros((k, self.n)), np.zeros(k, dtype=bool),
                                np.zeros(k, dtype=bool))

    res = solve(FussyArm([1.0, 1.0]), [1.0, 1.0], [0.3, 1.0])
    assert res.reason == "unreachable" and np.array_equal(res.q, [0.0, 0.0])


# ---------------------------------------------------------------------------- batches
def test_batch_equals_one_by_one():
    rng = np.random.default_rng(1)
    q_true = rng.uniform(-np.pi, np.pi, (40, 3))
    targets = LECTURE_ARM.pose(q_true)
    targets[::7, 0] += 10.0                    # some unreachable
    starts = rng.uniform(-np.pi, np.pi, (40, 3))
    starts[3] = 0.0                            # a singular start
    batch = solve(LECTURE_ARM, targets, starts, history=True)
    assert batch.batched and batch.q.shape == (40, 3) and batch.success.shape == (40,)
    assert batch.history.shape[1:] == (40, 3) and batch.errors.shape[1:] == (40,)
    for i in range(40):
        one = solve(LECTURE_ARM, targets[i], starts[i])
        assert one.reason == batch.reason[i]
        assert one.iterations == batch.iterations[i]
        np.testing.assert_allclose(one.q, batch.q[i], atol=1e-12)
        np.testing.assert_allclose(one.history, batch.history[:one.iterations + 1, i], atol=1e-12)
    assert set(batch.reason.tolist()) >= {"converged", "unreachable", "singular"}
    assert np.array_equal(batch.success, batch.reason == "converged")


def test_batch_defaults_and_broadcasting():
    targets = LECTURE_ARM.pose(np.array([[0.1, 0.2, 0.3], [1.0, -0.5, 0.2]]))
    res = solve(LECTURE_ARM, targets, LECTURE_Q0)
    assert res.history is None and res.errors is None
    assert res.success.all() and res.attempts.tolist() == [1, 1]
    # one target, a grid of starts (basins of attraction)
    grid = np.stack(np.meshgrid(np.linspace(-3, 3, 4), np.linspace(-3, 3, 5)), axis=-1)
    arm2 = PlanarArm([1.0, 1.0])
    g = solve(arm2, [1.2, 0.5], grid)
    assert g.q.shape == (5, 4, 2) and g.reason.shape == (5, 4) and g.reached.shape == (5, 4, 2)
    ok = g.success
    assert np.allclose(arm2.fk(g.q[ok]), [1.2, 0.5], atol=1e-12)


def test_converged_problems_are_frozen():
    q_done = np.array([0.2, 0.4, -0.3])
    targets = np.stack([LECTURE_ARM.pose(q_done), LECTURE_TARGET])
    starts = np.stack([q_done, LECTURE_Q0])
    res = solve(LECTURE_ARM, targets, starts, history=True)
    assert res.iterations.tolist() == [0, 6]
    assert np.all(res.history[:, 0] == q_done)    # never stepped, bit for bit


def test_batch_is_vectorized_no_per_target_calls():
    """The arm is called once per iteration for the whole batch, not once per target."""
    calls = []

    class CountingArm(PlanarArm):
        def jacobian(self, q, task="position"):
            calls.append(np.shape(q))
            return super().jacobian(q, task)

    arm = CountingArm([2.0, 1.0, 1.0])
    rng = np.random.default_rng(2)
    targets = arm.pose(rng.uniform(-np.pi, np.pi, (500, 3)))
    res = solve(arm, targets, rng.uniform(-np.pi, np.pi, (500, 3)))
    assert len(calls) <= 50
    assert calls[0] == (500, 3)
    assert res.success.mean() > 0.5


# ---------------------------------------------------------------------------- honesty property
@settings(max_examples=80, deadline=None)
@given(st.lists(st.floats(0.2, 3.0), min_size=2, max_size=3),
       st.lists(st.floats(-4.0, 4.0), min_size=3, max_size=3),
       st.lists(st.floats(-6.0, 6.0), min_size=3, max_size=3),
       st.sampled_from([1e-12, 1e-9, 1e-3]), st.integers(0, 30))
def test_never_a_false_success(lengths, target, q0, tol, max_iter):
    arm = PlanarArm(lengths)
    target = np.array(target[:2] if arm.n == 2 else target)
    res = solve(arm, target, q0[:arm.n], tol=tol, max_iter=max_iter)
    assert res.reason in REASONS
    assert res.success == (res.reason == "converged")
    true_residual = np.linalg.norm(arm.residual(res.q, target))
    assert true_residual == pytest.approx(res.residual, abs=1e-15)
    if res.success:
        assert res.residual <= tol
    else:
        assert res.reason != "converged"
    assert res.iterations <= max_iter
    if res.reason == "unreachable":
        assert res.residual > tol


# ---------------------------------------------------------------------------- methods
def test_newton_step_is_gauss_elimination_and_flags_singular():
    rng = np.random.default_rng(3)
    J = rng.normal(size=(6, 3, 3))
    J[2] = [[1, 2, 3], [2, 4, 6], [0, 0, 1.0]]
    F = rng.normal(size=(6, 3))
    h, singular = newton_step(J, F, {}, {})
    assert singular.tolist() == [False, False, True, False, False, False]
    ok = ~singular
    np.testing.assert_allclose(np.einsum("kij,kj->ki", J[ok], h[ok]), F[ok], atol=1e-12)
    assert np.all(h[2] == 0)


def test_newton_step_catches_the_linalg_error_of_an_exactly_singular_matrix():
    J = np.array([[[1.0, 0.0], [0.0, 1.0]], [[0.0, 0.0], [0.0, 0.0]], [[2.0, 0.0], [0.0, 2.0]]])
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.solve(J, np.ones((3, 2, 1)))          # what numpy alone would do
    h, singular = newton_step(J, np.ones((3, 2)), {}, {})
    assert singular.tolist() == [False, True, False]
    np.testing.assert_allclose(h, [[1, 1], [0, 0], [0.5, 0.5]])


def test_near_singular_jacobian_flagged_only_when_the_step_explodes():
    J = np.array([np.diag([1.0, 1e-15])] * 2)
    h, singular = newton_step(J, np.array([[1.0, 1.0], [1.0, 0.0]]), {}, {})
    # along the weak direction the step would be 1e15: no usable step;
    # orthogonal to it the step (1, 0) is perfectly fine
    assert singular.tolist() == [True, False]
    np.testing.assert_allclose(h[1], [1.0, 0.0])
    J2 = np.array([np.diag([1.0, 1e-8])])
    assert not newton_step(J2, np.array([[1.0, 1.0]]), {}, {})[1].item()


def test_registry_accepts_a_new_method_without_touching_the_loop():
    def half_newton(J, F, state, options):
        state["count"] += 1
        h, singular = newton_step(J, F, state, {})
        return options["factor"] * h, singular

    register_method(Method("half", half_newton, square=True, options={"factor": 0.5},
                           init_state=lambda N, opts: {"count": np.zeros(N, int)}))
    try:
        res = solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0, method="half", max_iter=200)
        assert res.success and res.method == "half"
        assert res.iterations > 10                    # damped: linear, not quadratic
        fast = solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0, method="half", factor=1.0)
        assert fast.iterations == 6
    finally:
        METHODS.pop("half")


def test_duck_typed_arm_protocol():
    """solve needs only what ikcourse.protocol.Arm lists: any arm that answers it is solved."""
    A = np.array([[2.0, 1.0], [0.0, 3.0]])

    class LinearArm:
        n = 2
        scale = 1.0

        def task_dim(self, task):
            return 2

        def resolve_task(self, target, task=None):
            return "linear"

        def tool(self, q, task):
            return np.einsum("ij,...j->...i", A, q) ** 3

        def displacement(self, start, end, task):
            return np.asarray(end) - np.asarray(start)

        def residual(self, q, target, task=None):
            return np.einsum("ij,...j->...i", A, q) ** 3 - target

        def jacobian(self, q, task=None):
            v = np.einsum("ij,...j->...i", A, q)
            return 3 * v[..., :, None] ** 2 * A

    res = solve(LinearArm(), [1.0, 8.0], [0.5, 0.5])
    assert res.success
    np.testing.assert_allclose((A @ res.q) ** 3, [1.0, 8.0], atol=1e-12)


# ---------------------------------------------------------------------------- validation
@pytest.mark.parametrize("kwargs, name", [
    ({"method": "gauss"}, "method"),
    ({"method": 3}, "method"),
    ({"tol": -1.0}, "tol"),
    ({"tol": float("nan")}, "tol"),
    ({"max_iter": -1}, "max_iter"),
    ({"max_iter": 2.5}, "max_iter"),
    ({"history": "yes"}, "history"),
    ({"damping": 0.1}, "damping"),
    ({"rcond": "small"}, "rcond"),
    ({"task": "orientation"}, "task"),
])
def test_bad_arguments_raise_value_error_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0, **kwargs)


@pytest.mark.parametrize("target, q0, name", [
    ([0.5, np.nan, 1.0], LECTURE_Q0, "target"),
    ([0.5, 3.0, 1.0, 2.0], LECTURE_Q0, "target"),
    (LECTURE_TARGET, [0.1, 0.2], "q0"),
    (LECTURE_TARGET, [0.1, np.inf, 0.2], "q0"),
    (LECTURE_TARGET, "abc", "q0"),
    (np.zeros((3, 3)), np.zeros((2, 3)), "broadcast"),
])
def test_bad_arrays_raise_value_error(target, q0, name):
    with pytest.raises(ValueError, match=name):
        solve(LECTURE_ARM, target, q0)


def test_non_square_newton_suggests_pinv_or_dls():
    with pytest.raises(ValueError, match="pinv") as info:
        solve(LECTURE_ARM, [1.0, 1.0], LECTURE_Q0)     # 2 rows, 3 joints
    assert "dls" in str(info.value) and "square" in str(info.value)


def test_messages_for_every_reason():
    assert solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0).message.startswith("converged in 6")
    assert "max_iter" in solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0, max_iter=1).message
    batch = solve(LECTURE_ARM, [LECTURE_TARGET, [9.0, 0.0, 0.0]], LECTURE_Q0)
    msgs = batch.message
    assert msgs.shape == (2,) and msgs[1].startswith("unreachable")
