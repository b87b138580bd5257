"""Self-checks of notebook 05, "Singularities, manipulability and the pseudoinverse".

Every check computes what it needs from the library at check time and tests the property
asked for (the configuration is singular, the joint rates produce the tip velocity with the
smallest norm, the ellipse is a circle); see :mod:`ikcourse.exercises` for the three verdicts.

Examples
--------
>>> check_rank_example1(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_rank_example1(1)
✅ Correct. One non-zero row: the tip can only move along y.
"""

from __future__ import annotations

import numpy as np

from ikcourse.arm import PlanarArm, wrap_angle
from ikcourse.exercises import CheckResult, as_vector, run_check
from ikcourse.singularity import condition_number, numerical_rank, pseudoinverse, smallest_singular_value

#: The lecture's 3-link arm (Examples 1 and 2, and exercises 1 and 2).
ARM3 = PlanarArm([2.0, 1.0, 1.0])
#: Exercise 2: the configuration (radians) and the tip velocity (m/s) to produce.
MIN_NORM_Q = (0.3, 1.2, -0.6)
MIN_NORM_XDOT = (0.5, -0.2)
#: Exercise 3: the arm whose velocity ellipse can become a circle.
ISO_ARM = PlanarArm([np.sqrt(2.0), 1.0])

#: How close to singular an answer must be (σ_min / σ_max), so that 3.1416 counts as π.
_ANSWER_RTOL = 1e-3


def check_rank_example1(rank) -> CheckResult:
    """Self-check: the rank of the lecture's Example-1 Jacobian, ``ARM3`` at θ = (0, 0, 0)."""
    expected = int(numerical_rank(ARM3.jacobian([0.0, 0.0, 0.0])))

    def checker(a):
        if isinstance(a, bool) or float(a) != int(float(a)):
            return False, "a rank is a whole number."
        k = int(float(a))
        if k == expected:
            return True, "One non-zero row: the tip can only move along y."
        if k == 2:
            return False, "look at the first row of J(0, 0, 0): it is all zeros, so at most one row is independent."
        if k == 0:
            return False, "only the zero matrix has rank 0; the second row (L1+L2+L3, L2+L3, L3) is not zero."
        return False, "a 2 x 3 matrix has rank at most 2 (rank ≤ min(m, n))."
    return run_check(rank, checker)


def _pairs(answer) -> np.ndarray:
    arr = np.asarray(answer, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError("give a list of (θ2, θ3) pairs, e.g. [(0.0, 0.0), ...]")
    if not np.all(np.isfinite(arr)):
        raise ValueError("your pairs contain NaN or inf")
    return arr


def check_singular_configurations(pairs) -> CheckResult:
    """Exercise 1: every ``(θ2, θ3)`` (radians) at which ``ARM3``'s 2 x 3 position Jacobian is singular.

    Each pair is tested at θ1 = 0 (θ1 only rotates the arm, it cannot change the rank); pairs that
    differ by multiples of 2π count once.
    """
    def checker(a):
        arr = _pairs(a)
        q = np.concatenate([np.zeros((len(arr), 1)), arr], axis=1)
        J = ARM3.jacobian(q)
        ratio = smallest_singular_value(J) / np.linalg.norm(J, 2, axis=(-2, -1))
        wrong = [tuple(np.round(p, 4).tolist()) for p, r in zip(arr, ratio) if r > _ANSWER_RTOL]
        if wrong:
            if np.any(np.abs(arr) > 2 * np.pi + 1e-9):
                return False, f"{wrong} are not singular. Angles are in radians: 180° is np.pi."
            return False, (f"J is not singular at {wrong}: its two rows are still independent there. "
                           "The rank drops only when every link lies on one line.")
        classes = {tuple(np.round(np.abs(wrap_angle(p)) / np.pi).astype(int).tolist()) for p in arr}
        if len(classes) < 4:
            return False, (f"all {len(arr)} are singular, but they are only {len(classes)} distinct "
                           "configuration(s) of 4 (modulo 2π). A folded joint, θ = π, also puts two links "
                           "on one line.")
        return True, ("θ2, θ3 ∈ {0, π}: the arm is singular exactly when all three links are collinear, "
                      "whatever θ1 and the link lengths.")
    return run_check(pairs, checker)


def check_min_norm_rates(qdot) -> CheckResult:
    """Exercise 2: the joint rates of smallest norm that give ``ARM3`` the tip velocity ``MIN_NORM_XDOT``."""
    J = ARM3.jacobian(MIN_NORM_Q)
    xdot = np.asarray(MIN_NORM_XDOT)
    best = pseudoinverse(J) @ xdot

    def checker(a):
        v = as_vector(a, ARM3.n, "θ̇")
        produced = J @ v
        miss = float(np.linalg.norm(produced - xdot))
        if miss > 1e-6:
            return False, (f"J θ̇ = ({produced[0]:.4f}, {produced[1]:.4f}), not the tip velocity "
                           f"{tuple(MIN_NORM_XDOT)}: use the right inverse Jᵀ(J Jᵀ)⁻¹ of the 2 x 3 J.")
        norm, norm_best = float(np.linalg.norm(v)), float(np.linalg.norm(best))
        if norm > norm_best + 1e-6:
            return False, (f"θ̇ moves the tip correctly, but ‖θ̇‖ = {norm:.4f} > {norm_best:.4f}: it carries "
                           "a null-space part (joint motion that moves no tip). The right inverse removes it.")
        return True, f"J θ̇ = ẋ with ‖θ̇‖ = {norm:.4f} rad/s, the smallest possible."
    return run_check(qdot, checker)


def check_isotropic_angle(theta2) -> CheckResult:
    """Exercise 3: a θ2 (radians) at which ``ISO_ARM``'s velocity ellipse is a circle (condition number 1)."""
    def checker(a):
        if isinstance(a, bool):
            raise ValueError("give an angle in radians, not a bool")
        t2 = float(a)
        if not np.isfinite(t2):
            raise ValueError("the angle is NaN or inf")
        cond = float(condition_number(ISO_ARM.jacobian([0.0, t2])))
        if cond <= 1 + 1e-3:
            return True, f"condition number {cond:.4f}: σ1 = σ2, the tip is equally fast in every direction."
        hint = ("Angles are in radians (np.radians(135) converts). " if abs(t2) > 2 * np.pi else "")
        return False, (f"the condition number at θ2 = {t2:.4f} is {cond:.3f}, not 1. {hint}"
                       "Evaluate condition_number(ISO_ARM.jacobian(...)) over a grid of θ2 in one call and "
                       "look for its minimum.")
    return run_check(theta2, checker)
