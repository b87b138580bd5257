"""Newton with Armijo backtracking: the descent property, the worked example's overshoot cured,
plain Newton recovered with line_search=False, batching, and bad input."""

import numpy as np
import pytest

from ikcourse import PlanarArm, solve
from ikcourse.linesearch import descent_slope, newton_line_search

ARM3 = PlanarArm([2.0, 1.0, 1.0])
Q0 = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
TARGET = np.array([0.5, 3.0, 2 * np.pi / 3])


def test_newton_direction_is_always_a_descent_direction():
    rng = np.random.default_rng(0)
    arm = PlanarArm([2.0, 1.0])
    q = rng.uniform(-np.pi, np.pi, (500, 2))
    q = q[np.abs(np.sin(q[:, 1])) > 0.05]                 # away from singular J
    target = np.array([1.0, 2.0])
    F = arm.residual(q, target)
    slope = descent_slope(arm, q, target)
    assert np.allclose(slope, -np.sum(F**2, axis=-1))
    assert np.all(slope < 0)


def test_line_search_cures_the_worked_example_overshoot():
    plain = newton_line_search(ARM3, TARGET, Q0, line_search=False)
    ls = newton_line_search(ARM3, TARGET, Q0)
    assert plain.errors[1] > plain.errors[0]              # the full first step goes uphill
    assert ls.errors[1] < ls.errors[0]                    # the line search does not
    assert np.all(np.diff(ls.errors) <= 0)                # ‖F‖ never rises with it
    assert ls.steps[0] < 1 and np.all(ls.steps[1:] == 1)  # shortened once, then full Newton steps
    assert ls.success and np.allclose(ARM3.pose(ls.q), TARGET)


def test_without_line_search_it_is_the_course_newton():
    plain = newton_line_search(ARM3, TARGET, Q0, line_search=False)
    ref = solve(ARM3, TARGET, Q0)
    assert plain.iterations == ref.iterations
    assert np.allclose(plain.errors, ref.errors, rtol=1e-9, atol=1e-15)


def test_batched_equals_one_by_one_and_reports_singular():
    arm = PlanarArm([2.0, 1.0])
    starts = np.radians([[60, 40], [-30, -100], [100, 160], [20, 0]])
    batch = newton_line_search(arm, [1.0, 2.0], starts)
    for i, s in enumerate(starts):
        one = newton_line_search(arm, [1.0, 2.0], s)
        assert one.reason == batch.reason[i]
        assert np.allclose(one.q, batch.q[i])
    assert batch.reason[3] == "singular"                  # θ2 = 0: straight arm, det J = 0
    assert not batch.success[3]


def test_unreachable_target_never_reports_success():
    arm = PlanarArm([2.0, 1.0])
    r = newton_line_search(arm, [5.0, 0.0], [0.3, 0.4])
    assert not r.success and r.reason in ("stalled", "singular", "max_iter")


@pytest.mark.parametrize("kwargs, name", [({"c1": 0.7}, "c1"), ({"shrink": 1.5}, "shrink"),
                                          ({"tol": -1.0}, "tol"), ({"max_iter": 0}, "max_iter")])
def test_bad_parameters_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        newton_line_search(ARM3, TARGET, Q0, **kwargs)


def test_bad_arrays_name_the_argument():
    with pytest.raises(ValueError, match="q0"):
        newton_line_search(ARM3, TARGET, [np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="target"):
        newton_line_search(ARM3, [0.5, 3.0], Q0)           # 2 equations, 3 joints: not square


def test_without_history_the_same_answers_and_no_per_iteration_arrays():
    arm = PlanarArm([2.0, 1.0])
    g = np.linspace(-np.pi, np.pi, 25)
    starts = np.stack(np.meshgrid(g, g), axis=-1)
    full = newton_line_search(arm, [1.0, 2.0], starts, max_iter=30)
    lean = newton_line_search(arm, [1.0, 2.0], starts, max_iter=30, history=False)
    assert lean.errors is None and lean.steps is None
    assert np.array_equal(lean.q, full.q) and np.array_equal(lean.reason, full.reason)
    assert np.array_equal(lean.iterations, full.iterations)
    assert np.array_equal(lean.residual, full.errors[-1])
    with pytest.raises(ValueError, match="history"):
        newton_line_search(arm, [1.0, 2.0], starts, history="no")
