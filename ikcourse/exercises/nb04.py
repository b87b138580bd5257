"""Self-checks of notebook 04, "Small joint errors, how big at the tip?".

Every check computes the right answer from the library at check time and tests the
property asked for; see :mod:`ikcourse.exercises` for the three verdicts.

Examples
--------
>>> check_example1_theta3(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_example1_theta3((0.0, 0.1))
✅ Correct. Only link 3 swings, about joint 3: δy = l3 δθ3.
"""

from __future__ import annotations

import numpy as np

from ikcourse.arm import PlanarArm
from ikcourse.exercises import CheckResult, as_vector, run_check
from ikcourse.joint_errors import ellipse_axes, exact_tip_error, linear_tip_error, tip_covariance

#: Self-check: the lecture's arm at home, θ3 off by 0.1 rad.
HOME_ARM = PlanarArm([2.0, 1.0, 1.0])
HOME_Q = (0.0, 0.0, 0.0)
HOME_DQ = (0.0, 0.0, 0.1)
#: Exercises 1 and 2: the lecture's Example 2 with other link lengths.
EX2_ARM = PlanarArm([1.5, 0.8, 0.4])
EX2_Q = (0.0, np.pi / 2, 0.0)
EX2_DQ = (0.0, 0.1, 0.0)
#: Exercise 3: the 2σ error ellipse of encoder noise σ = 0.5° on every joint.
ELLIPSE_ARM = PlanarArm([2.0, 1.0, 1.0])
ELLIPSE_Q = (np.pi / 3, np.pi / 6, np.pi / 6)
ELLIPSE_SIGMA = np.radians(0.5)
ELLIPSE_K = 2.0


def check_example1_theta3(dx) -> CheckResult:
    """Self-check: the linear tip error ``(δx, δy)`` of ``HOME_ARM`` at home for δθ3 = 0.1 rad."""
    expected = linear_tip_error(HOME_ARM, HOME_Q, HOME_DQ)

    def checker(a):
        value = as_vector(a, 2, "your (δx, δy)")
        if np.linalg.norm(value - expected) <= 1e-6:
            return True, "Only link 3 swings, about joint 3: δy = l3 δθ3."
        if np.linalg.norm(value - exact_tip_error(HOME_ARM, HOME_Q, HOME_DQ)) <= 1e-6:
            return False, "that is the exact change FK(θ + δθ) − FK(θ); the question asks for J δθ."
        if abs(value[1] - 0.1 * 2.0) <= 1e-6 or abs(value[1] - 0.1 * 4.0) <= 1e-6:
            return False, "δθ3 uses column 3 of J(0, 0, 0), which is (0, l3), not column 2 or 1."
        return False, "multiply J(0, 0, 0) = [[0, 0, 0], [l1+l2+l3, l2+l3, l3]] by δθ = (0, 0, 0.1)."
    return run_check(dx, checker)


def check_example2_linear(dx) -> CheckResult:
    """Exercise 1: the linear prediction ``J δθ`` of Example 2 for ``EX2_ARM``."""
    expected = linear_tip_error(EX2_ARM, EX2_Q, EX2_DQ)
    exact = exact_tip_error(EX2_ARM, EX2_Q, EX2_DQ)

    def checker(a):
        value = as_vector(a, 2, "your (δx, δy)")
        if np.linalg.norm(value - expected) <= 1e-6:
            return True, "δx = −(l2 + l3)/10, δy = 0, as the lecture's formula says."
        if np.linalg.norm(value - exact) <= 1e-6:
            return False, "that is the exact change; the linear prediction is J δθ (no sines of 0.1)."
        if np.linalg.norm(value - np.array([-(1.5 + 0.8 + 0.4) / 10, 0.0])) <= 1e-6:
            return False, "θ2 does not move link 1: only l2 and l3 enter column 2."
        return False, ("take column 2 of J(0, π/2, 0) = [[−(l2+l3), −(l2+l3), −l3], [l1, 0, 0]] "
                       "with the new lengths, times 0.1.")
    return run_check(dx, checker)


def check_example2_exact(dx) -> CheckResult:
    """Exercise 2: the exact change ``FK(θ + δθ) − FK(θ)`` of Example 2 for ``EX2_ARM``."""
    expected = exact_tip_error(EX2_ARM, EX2_Q, EX2_DQ)
    linear = linear_tip_error(EX2_ARM, EX2_Q, EX2_DQ)

    def checker(a):
        value = as_vector(a, 2, "your (δx, δy)")
        if np.linalg.norm(value - expected) <= 1e-6:
            gap = float(np.linalg.norm(expected - linear))
            return True, f"It differs from J δθ by {gap:.4f}, about (l2 + l3) · 0.1² / 2: second order."
        if np.linalg.norm(value - linear) <= 1e-6:
            return False, "that is the linear prediction J δθ; evaluate FK at θ + δθ and at θ and subtract."
        return False, ("compute EX2_ARM.fk(np.add(EX2_Q, EX2_DQ)) − EX2_ARM.fk(EX2_Q), or by hand: "
                       "links 2 and 3 turn from 90° to 90° + 0.1 rad about joint 2.")
    return run_check(dx, checker)


def check_major_semi_axis(a) -> CheckResult:
    """Exercise 3: the major semi-axis of the 2σ ellipse at ``ELLIPSE_Q`` for σ = 0.5° on every joint."""
    cov = tip_covariance(ELLIPSE_ARM, ELLIPSE_Q, ELLIPSE_SIGMA)
    expected = float(ellipse_axes(cov, ELLIPSE_K).semi_axes[0])
    one_sigma = float(ellipse_axes(cov, 1.0).semi_axes[0])
    wrong_units = float(ellipse_axes(tip_covariance(ELLIPSE_ARM, ELLIPSE_Q, 0.5), ELLIPSE_K).semi_axes[0])

    def checker(ans):
        value = float(ans)
        if abs(value - expected) <= 1e-5:
            return True, (f"{expected:.5f}: the ellipse's longest half-width; 86 % of the tips fall "
                             "inside it.")
        if abs(value - one_sigma) <= 1e-5:
            return False, "that is the 1σ semi-axis; the exercise asks for the 2σ ellipse (k = 2)."
        if abs(value - wrong_units) <= 1e-3:
            return False, "σ must be in radians: np.radians(0.5)."
        if abs(value - expected ** 2) <= 1e-7 or abs(value - one_sigma ** 2) <= 1e-7:
            return False, "that is a variance (an eigenvalue); the semi-axis is k times its square root."
        return False, (f"{value:.6g} is off by {abs(value - expected):.3g}. Σ = σ² I, cov = J Σ Jᵀ, and the "
                       "major semi-axis is k √(largest eigenvalue of cov) (ikcourse.joint_errors.ellipse_axes).")
    return run_check(a, checker)
