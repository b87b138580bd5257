"""Self-checks of notebook 06, "Newton-Raphson IK".

Every check computes the right answer from the library at check time and tests the
property asked for; see :mod:`ikcourse.exercises` for the three verdicts.

Examples
--------
>>> check_two_steps_ahead(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_two_steps_ahead(1e-12)
✅ Correct. Quadratic convergence doubles the number of correct digits: 1e-3 → 1e-6 → 1e-12.
"""

from __future__ import annotations

import numpy as np

from ikcourse.arm import PlanarArm, wrap_angle
from ikcourse.exercises import CheckResult, as_vector, run_check
from ikcourse.solvers import solve

#: Exercise 1: one Newton step by hand for this arm, start and target.
STEP_ARM = PlanarArm([2.0, 1.0])
STEP_Q0 = (0.5, 1.0)
STEP_TARGET = (1.0, 2.0)
#: Exercise 2: from BRANCH_Q0 Newton reaches the elbow with θ2 > 0; find a start for θ2 < 0.
BRANCH_ARM = STEP_ARM
BRANCH_TARGET = STEP_TARGET
BRANCH_Q0 = (0.5, 1.0)
#: Exercise 3: ‖F‖ per iteration of the lecture's worked example (computed at import).
LECTURE_ARM = PlanarArm([2.0, 1.0, 1.0])
LECTURE_Q0 = (np.pi / 3, np.pi / 6, np.pi / 6)
LECTURE_TARGET = (0.5, 3.0, 2 * np.pi / 3)


def newton_step_reference(arm: PlanarArm, q0, target) -> np.ndarray:
    """One Newton-Raphson step ``θ1 = θ0 − h`` with ``J(θ0) h = F(θ0)``, shape (n,).

    Examples
    --------
    >>> newton_step_reference(STEP_ARM, STEP_Q0, STEP_TARGET).round(4).tolist()
    [0.4912, 1.8453]
    """
    q0 = np.asarray(q0, dtype=float)
    J = arm.jacobian(q0, arm.resolve_task(target))
    return q0 - np.linalg.solve(J, arm.residual(q0, target))


def check_newton_step(q1) -> CheckResult:
    """Exercise 1: θ(1) after ONE Newton step for ``STEP_ARM`` from ``STEP_Q0`` to ``STEP_TARGET``."""
    q0 = np.asarray(STEP_Q0)
    expected = newton_step_reference(STEP_ARM, q0, STEP_TARGET)
    h = q0 - expected
    J = STEP_ARM.jacobian(q0)
    F = STEP_ARM.residual(q0, STEP_TARGET)
    root = solve(STEP_ARM, STEP_TARGET, q0).q

    def checker(a):
        v = as_vector(a, 2, "your θ(1)")
        if np.allclose(v, expected, atol=1e-4):
            return True, "That is θ(1); five more steps like it reach machine precision."
        if np.allclose(v, q0 + h, atol=1e-4):
            return False, ("sign: the update is θ(1) = θ(0) − h with J h = F, F = FK(θ) − target. "
                           "You added h (or used F = target − FK).")
        if np.allclose(v, q0 - J.T @ F, atol=1e-4):
            return False, ("that is a Jacobian-transpose step θ − Jᵀ F; Newton solves J h = F: "
                           "h = np.linalg.solve(J, F).")
        if np.allclose(v, root, atol=1e-4):
            return False, "that is the converged root; the exercise asks for the first iterate only."
        if np.allclose(v, q0 - h[::-1], atol=1e-4):
            return False, "the two entries are swapped: h[0] belongs to θ1."
        return False, ("compute J = arm.jacobian(θ0), F = arm.residual(θ0, target), "
                       "h = np.linalg.solve(J, F), then θ(1) = θ(0) − h.")
    return run_check(q1, checker)


def check_other_branch(q0) -> CheckResult:
    """Exercise 2: a start from which Newton reaches ``BRANCH_TARGET`` with the elbow θ2 < 0."""
    def checker(a):
        start = as_vector(a, 2, "your start")
        res = solve(BRANCH_ARM, BRANCH_TARGET, start)
        if not res.success:
            return False, (f"from there Newton does not converge ({res.reason}); "
                           "avoid θ2 = 0 or ±π, where the arm is straight or folded.")
        theta2 = float(wrap_angle(res.q[1]))
        deg = np.degrees(wrap_angle(res.q)).round(1).tolist()
        if theta2 < 0:
            return True, f"Newton converged in {res.iterations} steps to θ = {deg}°, the other elbow."
        return False, (f"Newton converged to θ = {deg}°, the same branch as from {BRANCH_Q0}. "
                       "Start with the elbow bent the other way (θ2 < 0) and θ1 larger.")
    return run_check(q0, checker)


def lecture_errors() -> np.ndarray:
    """‖F‖ per iteration of the lecture's worked example, shape (k+1,).

    Examples
    --------
    >>> len(lecture_errors())
    7
    """
    return solve(LECTURE_ARM, LECTURE_TARGET, LECTURE_Q0).errors


#: Exercise 3: the three errors the task asks for (before the rounding floor, after the uphill first step).
ORDER_TRIPLE = (2, 3, 4)
#: An error below this many ulps of the arm's reach is rounding noise, not a Newton error.
ROUNDING_FLOOR_ULPS = 100.0


def rounding_floor(arm: PlanarArm = LECTURE_ARM) -> float:
    """The error level below which ‖F‖ is rounding noise: ``ROUNDING_FLOOR_ULPS · ε · reach``.

    Examples
    --------
    >>> f"{rounding_floor():.1e}"
    '8.9e-14'
    """
    return ROUNDING_FLOOR_ULPS * np.finfo(float).eps * float(np.sum(arm.lengths))


def order_estimates(errors) -> np.ndarray:
    """``p_k = log(e_{k+1}/e_k) / log(e_k/e_{k-1})`` for k = 1 … len(errors) − 2, shape (len − 2,).

    Entry ``i`` uses the three errors ``e_i, e_{i+1}, e_{i+2}``.

    Examples
    --------
    >>> order_estimates([1e-1, 1e-2, 1e-4, 1e-8]).round(3).tolist()
    [2.0, 2.0]

    An error of exactly 0 (the rounding floor hit exactly) gives ``nan`` or ``±inf`` for the
    triples that contain it, without a warning: there is no order to estimate there.

    >>> order_estimates([1e-1, 1e-2, 1e-4, 0.0]).round(3).tolist()
    [2.0, inf]
    """
    e = np.asarray(errors, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.log(e[2:] / e[1:-1]) / np.log(e[1:-1] / e[:-2])


def check_convergence_order(p) -> CheckResult:
    """Exercise 3: the order of convergence estimated from ``lecture_errors()`` (near 2).

    The usable triples are the ones before the rounding floor and after the first step (which
    went uphill, e1 > e0). A value that comes from a triple containing the last error (at the
    rounding floor) or the first step is recognised and explained, as is 1/p.

    Examples
    --------
    >>> e = lecture_errors()
    >>> check_convergence_order(np.log(e[4] / e[3]) / np.log(e[3] / e[2])).correct
    True
    >>> print(check_convergence_order(np.log(e[6] / e[5]) / np.log(e[5] / e[4])).message)  # doctest: +ELLIPSIS
    that estimate uses e6 = ..., which is at the rounding floor ...
    """
    e = lecture_errors()
    floor = rounding_floor()
    estimates = order_estimates(e)
    triples = [(i, i + 1, i + 2) for i in range(len(estimates))]
    at_floor = [any(e[j] <= floor for j in t) for t in triples]
    uphill = [any(e[j] > e[j - 1] for j in t[1:]) for t in triples]
    usable = [k for k in range(len(triples)) if not at_floor[k] and not uphill[k]]
    recommended = ORDER_TRIPLE[0]
    measured = estimates[recommended]

    def names(t):
        return ", ".join(f"e{j}" for j in t)

    def same(value, estimate):     # an error exactly 0 at the floor makes the estimate ±inf or nan
        if np.isfinite(estimate):
            return abs(value - estimate) <= 0.005
        return value == estimate or (np.isnan(value) and np.isnan(estimate))

    def checker(a):
        value = float(a)
        for k in range(len(triples)):     # a value computed from an unusable triple
            if (at_floor[k] or uphill[k]) and same(value, estimates[k]):
                if at_floor[k]:
                    j = max(j for j in triples[k] if e[j] <= floor)
                    return False, (f"that estimate uses e{j} = {e[j]:.1e}, which is at the rounding floor "
                                   f"(about {ROUNDING_FLOOR_ULPS:.0f} ulp of the reach, {floor:.0e}): there ‖F‖ is "
                                   f"rounding noise, not C·e{j - 1}², so the ratio e{j}/e{j - 1} means nothing. "
                                   f"Use three errors before the floor, e.g. {names(triples[recommended])}.")
                return False, ("that estimate uses the first step, which went uphill (e1 > e0): "
                               "the asymptotic law e_{k+1} ≈ C e_k^p only holds near the root. "
                               f"Use {names(triples[recommended])}.")
        if not np.isfinite(value):
            return False, "give a finite number."
        if abs(value - 2.0) <= 0.25:
            return True, (f"Quadratic: p ≈ 2 (from {names(triples[recommended])} the estimate is {measured:.2f}); "
                          "the number of correct digits doubles each step.")
        if abs(value - 1.0) <= 0.25:
            return False, ("p ≈ 1 is linear convergence. Use p ≈ log(e_{k+1}/e_k) / log(e_k/e_{k-1}) "
                           "with the small errors before the rounding floor.")
        if any(abs(value - 1.0 / estimates[k]) <= 0.01 for k in usable) or abs(value - 0.5) <= 0.05:
            return False, "that is 1/p: put the later ratio e_{k+1}/e_k in the numerator."
        return False, (f"{value:.3g} is not the order. Take three consecutive errors before the rounding "
                       f"floor, e.g. {names(triples[recommended])}, and compute log(e_{{k+1}}/e_k) / log(e_k/e_{{k-1}}).")
    return run_check(p, checker)


def check_two_steps_ahead(e2) -> CheckResult:
    """Self-check: e_k = 1e-3 and e_{k+1} = C e_k² with C = 1: what is e_{k+2}?"""
    def checker(a):
        value = float(a)
        if not value > 0:
            return False, "an error norm is positive."
        decades = np.log10(value)
        if abs(decades + 12) <= 0.05:
            return True, ("Quadratic convergence doubles the number of correct digits: "
                          "1e-3 → 1e-6 → 1e-12.")
        if abs(decades + 9) <= 0.05:
            return False, ("1e-9 would be 1000× smaller per step: that is linear convergence (the "
                           "simulation's '1mm → 1μm → 1nm'). Square: (1e-6)² = 1e-12.")
        if abs(decades + 6) <= 0.05:
            return False, "1e-6 is e_{k+1}, one step ahead; square once more."
        return False, "apply e_{k+1} = e_k² twice, starting from e_k = 1e-3."
    return run_check(e2, checker)
