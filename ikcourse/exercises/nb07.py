"""Self-checks of notebook 07, "Beyond Newton".

Every check computes the right answer from the library at check time and tests the
property asked for; see :mod:`ikcourse.exercises` for the three verdicts.

Examples
--------
>>> check_simulation_lambda(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_simulation_lambda(0.01)
✅ Correct. The simulation adds λ_sim·I, the course adds λ²I: λ_sim = λ² = 0.01.
"""

from __future__ import annotations

import numpy as np

from ikcourse.arm import PlanarArm
from ikcourse.exercises import CheckResult, as_vector, run_check
from ikcourse.methods import damped_step

#: Self-check: our damping λ whose simulation equivalent is asked for.
COURSE_LAMBDA = 0.1
#: Exercise 1: one DLS step by hand, position task, from the straight arm.
DLS_ARM = PlanarArm([2.0, 1.0, 1.0])
DLS_Q = (0.0, 0.0, 0.0)
DLS_TARGET = (3.0, 1.0)
DLS_LAMBDA = 0.5
#: Exercise 2: a joint velocity that leaves the tip where it is.
NULL_ARM = PlanarArm([2.0, 1.0, 1.0])
NULL_Q = (0.3, 0.6, 0.9)
#: Exercise 3: the joint-step limit (rad) for errors up to MAX_ERROR (length).
MAX_STEP = 0.25
MAX_ERROR = 1.0


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x if abs(x) >= 5e-5 else 0.0:.4f}" for x in np.asarray(v, dtype=float).reshape(-1)) + ")"


def check_simulation_lambda(answer) -> CheckResult:
    """Self-check: the simulation's λ (it writes ``Jᵀ(JJᵀ + λI)⁻¹``) equal to our damping 0.1."""
    want = COURSE_LAMBDA ** 2

    def checker(a):
        v = float(a)
        if abs(v - want) <= 1e-9:
            return True, (f"The simulation adds λ_sim·I, the course adds λ²I: "
                          f"λ_sim = λ² = {want:g}.")
        if abs(v - COURSE_LAMBDA) <= 1e-9:
            return False, ("that is our λ itself, but the course's matrix is JJᵀ + λ²I and the "
                           "simulation's JJᵀ + λ_sim·I. What must λ_sim be for the two to agree?")
        if abs(v - np.sqrt(COURSE_LAMBDA)) <= 1e-6:
            return False, "the other way round: λ_sim multiplies I directly, our λ is squared first."
        return False, f"{v:g} is not it: write both matrices and compare the terms with I."
    return run_check(answer, checker)


def expected_dls_step() -> np.ndarray:
    """The reference answer of exercise 1 (the check uses it), shape (3,)."""
    q = np.asarray(DLS_Q, dtype=float)
    J = DLS_ARM.jacobian(q)
    F = DLS_ARM.residual(q, DLS_TARGET)
    return damped_step(J[None], F[None], DLS_LAMBDA)[0]


def check_dls_step(h) -> CheckResult:
    """Exercise 1: the DLS step ``h = Jᵀ(JJᵀ + λ²I)⁻¹F`` (θ_new = θ − h) for DLS_ARM at DLS_Q."""
    want = expected_dls_step()
    q = np.asarray(DLS_Q, dtype=float)
    J = DLS_ARM.jacobian(q)
    F = DLS_ARM.residual(q, DLS_TARGET)

    def checker(a):
        v = as_vector(a, 3, "h")
        err = float(np.linalg.norm(v - want))
        if err <= 1e-6:
            return True, (f"h = {_fmt(v)}; only joint motion across the straight arm (y) is possible, "
                          f"and ‖h‖ = {np.linalg.norm(v):.4f} ≤ ‖F‖/(2λ) = "
                          f"{np.linalg.norm(F) / (2 * DLS_LAMBDA):.4f}.")
        if np.linalg.norm(v + want) <= 1e-6:
            return False, "the sign: F = FK(θ) − target and the update is θ_new = θ − h, so h follows +F."
        if np.linalg.norm(v - damped_step(J[None], F[None], np.sqrt(DLS_LAMBDA))[0]) <= 1e-6:
            return False, f"you added λI; the course's convention adds λ²I = {DLS_LAMBDA ** 2:g}·I."
        pinv = np.linalg.pinv(J) @ F
        if np.linalg.norm(v - pinv) <= 1e-6:
            return False, "that is the undamped pseudoinverse step: add λ²I to JJᵀ before inverting."
        return False, (f"h = {_fmt(v)} is {err:.4g} away from the DLS step. With J = arm.jacobian(θ) "
                       f"(2 x 3) and F = arm.residual(θ, target): h = Jᵀ (JJᵀ + λ²I)⁻¹ F.")
    return run_check(h, checker)


def check_null_motion(v) -> CheckResult:
    """Exercise 2: a non-zero joint velocity (3 numbers) that does not move the tip of NULL_ARM at NULL_Q."""
    q = np.asarray(NULL_Q, dtype=float)
    J = NULL_ARM.jacobian(q)

    def checker(a):
        w = as_vector(a, 3, "your joint velocity")
        size = float(np.linalg.norm(w))
        if size <= 1e-9:
            return False, "zero joint velocity keeps the tip still, but the elbow too: find a non-zero one."
        tip = J @ w
        if np.linalg.norm(tip) <= 1e-6 * size:
            return True, (f"J·v = {_fmt(tip)}: the tip stands still while the joints move — "
                          f"v spans the null space of J, the self-motion direction.")
        return False, (f"J·v = {_fmt(tip)}: the tip would move at {np.linalg.norm(tip):.4g} per unit "
                       f"time. You need J v = 0; try the cross product of J's two rows.")
    return run_check(v, checker)


def check_speed_lambda(lam) -> CheckResult:
    """Exercise 3: the smallest λ with ‖h_DLS‖ ≤ MAX_STEP for every J, whenever ‖F‖ ≤ MAX_ERROR."""
    want = MAX_ERROR / (2 * MAX_STEP)

    def checker(a):
        v = float(a)
        if not np.isfinite(v) or v <= 0:
            return False, "λ must be a positive number."
        if abs(v - want) <= 1e-6 * want:
            return True, (f"λ = ‖F‖/(2·h_max) = {want:g}: σ/(σ² + λ²) peaks at σ = λ with 1/(2λ), "
                          f"so no Jacobian can make the step longer than {MAX_STEP:g} rad.")
        # the worst Jacobian: one singular value equal to λ
        J = np.array([[[v, 0.0, 0.0], [0.0, 0.0, 0.0]]])
        h = damped_step(J, np.array([[MAX_ERROR, 0.0]]), v)[0]
        if v < want:
            return False, (f"too little damping: a Jacobian with a singular value σ = {v:g} gives a "
                           f"step of {np.linalg.norm(h):.4g} rad > {MAX_STEP:g}. Where does "
                           f"σ/(σ² + λ²) peak?")
        return False, (f"safe, but more damping than needed (slower convergence): the worst step is "
                       f"only {np.linalg.norm(h):.4g} rad. Find the λ at which it is exactly {MAX_STEP:g}.")
    return run_check(lam, checker)
