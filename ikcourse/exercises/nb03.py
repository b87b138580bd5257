"""Self-checks of notebook 03, "The Jacobian is the engine".

Every check computes the right answer from the library at check time and tests the
property asked for; see :mod:`ikcourse.exercises` for the three verdicts.

Examples
--------
>>> check_column_length(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_column_length(2.0)
✅ Correct. Column 2 is ẑ × (tip − joint 2): as long as joint 2 is far from the tip.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ikcourse.arm import PlanarArm
from ikcourse.exercises import CheckResult, as_vector, check_expression, run_check
from ikcourse.symbolic import jacobian_expr, symbols

#: Self-check: the lecture's arm at the configuration of its Example 2.
COLUMN_ARM = PlanarArm([2.0, 1.0, 1.0])
COLUMN_Q = (0.0, np.pi / 2, 0.0)
#: Exercise 2: tip velocity for given joint rates.
RATE_ARM = PlanarArm([2.0, 1.0, 1.0])
RATE_Q = (np.pi / 3, np.pi / 6, np.pi / 6)
RATE_QDOT = (0.2, -0.5, 1.0)
#: Exercise 3: joint rates of a 2-link arm that give a wanted tip velocity.
INVERSE_ARM = PlanarArm([2.0, 1.0])
INVERSE_Q = (np.pi / 6, np.pi / 2)
INVERSE_V = (0.0, 1.0)


def check_column_length(length) -> CheckResult:
    """Self-check: ‖J[:, 2]‖ (column of joint 2) of ``COLUMN_ARM`` at ``COLUMN_Q``."""
    J = COLUMN_ARM.jacobian(COLUMN_Q)
    expected = float(np.linalg.norm(J[:, 1]))

    def checker(a):
        value = float(a)
        if abs(value - expected) <= 1e-6:
            return True, "Column 2 is ẑ × (tip − joint 2): as long as joint 2 is far from the tip."
        if abs(value - float(np.linalg.norm(J[:, 0]))) <= 1e-6:
            return False, "that is column 1 (joint 1 at the base). Joint 2 sits at the elbow, (2, 0)."
        return False, (f"{value:.6g} is not it. Joint 2 turning at 1 rad/s swings links 2 and 3 about joint 2, "
                       "so the tip moves at (its distance from joint 2) per rad/s. Where are joint 2 and the "
                       "tip at θ = (0, 90°, 0)?")
    return run_check(length, checker)


def check_dy_dtheta2(expr) -> CheckResult:
    """Exercise 1: ∂y/∂θ2 of the 3-link arm, as a sympy expression in θ1..θ3, L1..L3."""
    expected = jacobian_expr(3)[1, 1]
    (t1, t2, t3), (L1, L2, L3) = symbols(3)

    canonical = {str(sym): sym for sym in (t1, t2, t3, L1, L2, L3)}
    canonical.update({f"l{i}": L for i, L in enumerate((L1, L2, L3), start=1)})   # the lecture's l1, l2, l3

    def checker(a):
        e = sp.sympify(a)
        # symbols the student made with sp.symbols("θ2") (no assumptions) are the same symbols to us
        e = e.subs({sym: canonical[str(sym)] for sym in e.free_symbols if str(sym) in canonical})
        if check_expression(e, expected).correct:
            return True, "θ2 moves links 2 and 3 only, so L1 drops out."
        if check_expression(e, jacobian_expr(3)[0, 1]).correct:
            return False, "that is ∂x/∂θ2 (sines). Differentiate y = Σ Li sin φi: the sines become cosines."
        if check_expression(e, jacobian_expr(3)[1, 0]).correct:
            return False, "that is ∂y/∂θ1: θ2 does not move link 1, so the L1 cos θ1 term must go."
        if check_expression(e, L2 * sp.cos(t1 + t2)).correct:
            return False, "θ2 also turns link 3: add the derivative of L3 sin(θ1 + θ2 + θ3)."
        return False, ("differentiate y = L1 sin θ1 + L2 sin(θ1 + θ2) + L3 sin(θ1 + θ2 + θ3) term by term "
                       "with respect to θ2 (use the symbols from ikcourse.symbolic.symbols(3)).")
    return run_check(expr, checker)


def check_tip_velocity(v) -> CheckResult:
    """Exercise 2: the tip velocity ``J(RATE_Q) @ RATE_QDOT`` of ``RATE_ARM``."""
    J = RATE_ARM.jacobian(RATE_Q)
    expected = J @ np.asarray(RATE_QDOT)

    def checker(a):
        value = as_vector(a, 2, "your velocity")
        if np.linalg.norm(value - expected) <= 1e-3:
            return True, f"ẋ = ({expected[0]:.4f}, {expected[1]:.4f})."
        if value.size == 2 and np.linalg.norm(value - J[:, :2] @ np.asarray(RATE_QDOT)[:2]) <= 1e-3:
            return False, "you left out joint 3's column: ẋ = Σ J[:, i] θ̇i over all three joints."
        if np.linalg.norm(value - J @ np.radians(RATE_QDOT)) <= 1e-3:
            return False, "the rates are already in rad/s: do not convert them."
        return False, (f"({value[0]:.4f}, {value[1]:.4f}) is {np.linalg.norm(value - expected):.4g} away. "
                       "Build J at RATE_Q (2 × 3) and multiply by the rate vector: J @ qdot.")
    return run_check(v, checker)


def check_rates_for_velocity(qdot) -> CheckResult:
    """Exercise 3: joint rates of ``INVERSE_ARM`` at ``INVERSE_Q`` with ``J θ̇ = INVERSE_V``.

    The property is tested: any θ̇ whose tip velocity is the wanted one is right.
    """
    J = INVERSE_ARM.jacobian(INVERSE_Q)
    target = np.asarray(INVERSE_V)

    def checker(a):
        value = as_vector(a, 2, "your rates")
        v = J @ value
        gap = float(np.linalg.norm(v - target))
        where = f"J θ̇ = ({v[0] + 0.0:.4f}, {v[1] + 0.0:.4f})"
        if gap <= 1e-3:
            return True, where + ", the wanted velocity."
        if np.linalg.norm(J @ (J.T @ target) - target) > 1e-3 and np.linalg.norm(value - J.T @ target) <= 1e-3:
            return False, where + ": Jᵀ v is not the inverse. Solve J θ̇ = v with np.linalg.solve(J, v)."
        return False, where + f", {gap:.4g} from {tuple(INVERSE_V)}. Solve the 2 × 2 system J θ̇ = v."
    return run_check(qdot, checker)
