"""Self-checks of notebook 10, "IK in practice".

Every check computes what it needs from the library (or from the formula the notebook
states) at check time and tests the property asked for; see :mod:`ikcourse.exercises`
for the three verdicts.

Examples
--------
>>> check_upper_step(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_upper_step(0.05)
✅ Correct. min(θ_max − θ, θ̇_max Δt) = min(0.05, 0.2) = 0.05 rad: here the position limit is the nearer one.
"""

from __future__ import annotations

import numpy as np

from ikcourse.arm import PlanarArm
from ikcourse.exercises import CheckResult, as_vector, run_check

#: Self-check: one joint near its upper limit (rad, rad, rad/s, s).
UPPER = {"theta": 1.45, "theta_max": 1.5, "speed_max": 2.0, "dt": 0.1}

#: Exercise 1: the box of one QP step: joint angles, limits, speed limits and the time step.
BOX_THETA = (0.2, 1.9, -2.55, 0.0)
BOX_LOWER = (-1.0, -2.0, -2.6, -0.1)
BOX_UPPER = (1.0, 2.0, 2.6, 0.1)
BOX_SPEED = (1.0, 1.5, 1.5, 2.0)
BOX_DT = 0.1

#: Exercise 2: a null-space secondary task for the 3-link arm.
NULL_ARM = PlanarArm([2.0, 1.0, 1.0])
NULL_Q = (0.4, 0.9, -0.5)
NULL_XDOT = (0.3, -0.2)          # desired tip velocity (m/s)
NULL_GRADIENT = (0.0, -0.9, 0.5)  # ∇H(θ) of a secondary objective H (to increase)
NULL_GAIN = 2.0                   # k_0

#: Exercise 3: one CCD update of one joint.
CCD_ARM = PlanarArm([1.0, 1.0, 1.0])
CCD_Q = (0.3, 0.4, 0.5)
CCD_TARGET = (-0.5, 2.0)
CCD_JOINT = 1                     # the second joint (index 1)

#: Exercise 4: an arm given in millimetres.
MM_LENGTHS = (400.0, 300.0, 200.0)


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x if abs(x) >= 5e-5 else 0.0:.4f}" for x in np.asarray(v, dtype=float).reshape(-1)) + ")"


# ---------------------------------------------------------------------------- self-check
def check_upper_step(answer) -> CheckResult:
    """Self-check: the largest upward step the QP allows the joint of ``UPPER`` in one Δt."""
    u = UPPER
    room, speed = u["theta_max"] - u["theta"], u["speed_max"] * u["dt"]
    want = min(room, speed)

    def checker(a):
        v = float(a)
        if abs(v - want) <= 1e-9:
            return True, (f"min(θ_max − θ, θ̇_max Δt) = min({room:.2g}, {speed:.2g}) = {want:.2g} rad: "
                          "here the position limit is the nearer one.")
        if abs(v - speed) <= 1e-9:
            return False, (f"{speed:g} rad is what the speed limit allows, but the joint is only "
                           f"{room:.2g} rad below its upper limit: both bounds apply.")
        if abs(v - u["speed_max"]) <= 1e-9:
            return False, "that is a speed (rad/s); a step is a speed times the time step Δt."
        return False, f"{v:g} is not it: compare the room to the limit with how far the speed limit lets it go in Δt."
    return run_check(answer, checker)


# ---------------------------------------------------------------------------- exercise 1
def step_box() -> tuple[np.ndarray, np.ndarray]:
    """The reference box of exercise 1: ``(lower, upper)`` bounds on Δθ, each shape (4,).

    Examples
    --------
    >>> lo, hi = step_box()
    >>> lo.round(3).tolist(), hi.round(3).tolist()
    ([-0.1, -0.15, -0.05, -0.1], [0.1, 0.1, 0.15, 0.1])
    """
    th, lo, hi = (np.asarray(v, dtype=float) for v in (BOX_THETA, BOX_LOWER, BOX_UPPER))
    reach = np.asarray(BOX_SPEED, dtype=float) * BOX_DT
    return np.maximum(lo - th, -reach), np.minimum(hi - th, reach)


def check_step_box(answer) -> CheckResult:
    """Exercise 1: ``(lower, upper)``, the bounds on the joint step Δθ of one QP step."""
    want_lo, want_hi = step_box()
    th, lo, hi = (np.asarray(v, dtype=float) for v in (BOX_THETA, BOX_LOWER, BOX_UPPER))
    reach = np.asarray(BOX_SPEED, dtype=float) * BOX_DT

    def checker(a):
        if len(a) != 2:
            raise ValueError("give two arrays: (lower, upper)")
        got_lo, got_hi = as_vector(a[0], 4, "lower"), as_vector(a[1], 4, "upper")
        if np.allclose(got_lo, want_lo, atol=1e-9) and np.allclose(got_hi, want_hi, atol=1e-9):
            return True, (f"lower = {_fmt(want_lo)}, upper = {_fmt(want_hi)}: every Δθ in this box keeps "
                          "the next θ inside its limits and every joint under its speed limit.")
        if np.allclose(got_lo, lo, atol=1e-9) and np.allclose(got_hi, hi, atol=1e-9):
            return False, "those are limits on θ itself; the QP's variable is the step Δθ: subtract the current θ."
        if np.allclose(got_lo, -reach, atol=1e-9) and np.allclose(got_hi, reach, atol=1e-9):
            return False, ("that is the speed limit alone (±θ̇_max Δt); joints 2 and 3 are close to a "
                           "position limit too: take the tighter of the two bounds on each side.")
        if np.allclose(got_lo, lo - th, atol=1e-9) and np.allclose(got_hi, hi - th, atol=1e-9):
            return False, "that is the position limit alone; each joint may also move at most θ̇_max Δt in one step."
        if np.allclose(got_lo, want_hi, atol=1e-9) and np.allclose(got_hi, want_lo, atol=1e-9):
            return False, "lower and upper are swapped."
        if np.any(got_lo > got_hi + 1e-12):
            return False, "some lower bound is above its upper bound: that box is empty."
        bad = int(np.argmax(np.abs(got_lo - want_lo) + np.abs(got_hi - want_hi)))
        return False, (f"joint {bad + 1} is wrong (lower {got_lo[bad]:.4g}, upper {got_hi[bad]:.4g}). "
                       "lower = max(θ_min − θ, −θ̇_max Δt), upper = min(θ_max − θ, θ̇_max Δt).")
    return run_check(answer, checker)


# ---------------------------------------------------------------------------- exercise 2
def null_space_velocity() -> np.ndarray:
    """The reference answer of exercise 2: θ̇ = J⁺ẋ + (I − J⁺J) k_0 ∇H, shape (3,).

    Examples
    --------
    >>> v = null_space_velocity()
    >>> J = NULL_ARM.jacobian(np.array(NULL_Q))
    >>> bool(np.allclose(J @ v, NULL_XDOT))
    True
    """
    J = NULL_ARM.jacobian(np.asarray(NULL_Q, dtype=float))
    Jp = np.linalg.pinv(J)
    g = np.asarray(NULL_GRADIENT, dtype=float)
    return Jp @ np.asarray(NULL_XDOT, dtype=float) + (np.eye(3) - Jp @ J) @ (NULL_GAIN * g)


def check_null_space_velocity(answer) -> CheckResult:
    """Exercise 2: the joint velocity that does the tip task exactly and climbs H in the null space."""
    J = NULL_ARM.jacobian(np.asarray(NULL_Q, dtype=float))
    Jp = np.linalg.pinv(J)
    xdot = np.asarray(NULL_XDOT, dtype=float)
    g = NULL_GAIN * np.asarray(NULL_GRADIENT, dtype=float)
    want = null_space_velocity()

    def checker(a):
        v = as_vector(a, 3, "θ̇")
        if np.linalg.norm(v - want) <= 1e-6:
            return True, (f"θ̇ = {_fmt(v)}: J θ̇ = {_fmt(J @ v)} is the tip velocity asked for, and "
                          f"∇H·θ̇ = {g @ v / NULL_GAIN:.4f} > ∇H·J⁺ẋ = {g @ (Jp @ xdot) / NULL_GAIN:.4f}: "
                          "the secondary task gained without touching the primary one.")
        if np.linalg.norm(v - Jp @ xdot) <= 1e-6:
            return False, "that is the primary part J⁺ẋ only; add the projected gradient (I − J⁺J) k_0 ∇H."
        if np.linalg.norm(v - (Jp @ xdot + g)) <= 1e-6:
            return False, ("the gradient was added unprojected: then J θ̇ ≠ ẋ, the tip leaves its path. "
                           "Multiply k_0 ∇H by I − J⁺J first.")
        if np.linalg.norm(v - (Jp @ xdot - (np.eye(3) - Jp @ J) @ g)) <= 1e-6:
            return False, "the sign: H is to be increased, so move along +∇H (projected)."
        if np.linalg.norm(J @ v - xdot) > 1e-6:
            return False, (f"J θ̇ = {_fmt(J @ v)} ≠ ẋ = {_fmt(xdot)}: the primary task is not met. "
                           "θ̇ = J⁺ẋ + (I − J⁺J) k_0 ∇H.")
        return False, (f"J θ̇ = ẋ holds, but the null-space part is not (I − J⁺J) k_0 ∇H "
                       f"(θ̇ is {np.linalg.norm(v - want):.4g} away from it).")
    return run_check(answer, checker)


# ---------------------------------------------------------------------------- exercise 3
def ccd_angle() -> float:
    """The reference answer of exercise 3: the rotation (rad, in (−π, π]) CCD gives joint ``CCD_JOINT``.

    Examples
    --------
    >>> round(ccd_angle(), 4)
    1.3275
    """
    pts = CCD_ARM.joint_positions(np.asarray(CCD_Q, dtype=float))
    pivot, tip = pts[CCD_JOINT], pts[-1]
    a, b = tip - pivot, np.asarray(CCD_TARGET, dtype=float) - pivot
    return float(np.arctan2(a[0] * b[1] - a[1] * b[0], a @ b))


def check_ccd_angle(answer) -> CheckResult:
    """Exercise 3: the angle to add to θ_{i} (i = CCD_JOINT + 1) so the tip points at the target."""
    want = ccd_angle()
    pts = CCD_ARM.joint_positions(np.asarray(CCD_Q, dtype=float))
    pivot = pts[CCD_JOINT]
    target = np.asarray(CCD_TARGET, dtype=float)

    def checker(a):
        v = float(a)
        if not np.isfinite(v):
            raise ValueError("the angle must be a finite number")
        q = np.asarray(CCD_Q, dtype=float).copy()
        q[CCD_JOINT] += v
        tip = CCD_ARM.fk(q)
        u, w = tip - pivot, target - pivot
        off = float(np.arctan2(u[0] * w[1] - u[1] * w[0], u @ w))     # angle left between them
        if abs(off) <= 1e-6:
            extra = "" if abs(v - want) <= 1e-6 else f" (the same as {want:.4f} rad, modulo 2π)"
            return True, (f"Δθ_{CCD_JOINT + 1} = {v:.4f} rad{extra}: joint {CCD_JOINT + 1}, the new tip and the "
                          f"target are on one line; the tip is now {np.linalg.norm(tip - target):.4f} from the target.")
        if abs(abs(off) - np.pi) <= 1e-6:
            return False, "the tip now points directly away from the target: the sign (or the order in atan2) is reversed."
        if abs(v - np.degrees(want)) <= 1e-3:
            return False, "that is the angle in degrees; the course works in radians."
        return False, (f"after that rotation the tip is still {np.degrees(abs(off)):.1f}° off the line from joint "
                       f"{CCD_JOINT + 1} to the target. Use a = tip − p_{CCD_JOINT + 1}, b = target − p_{CCD_JOINT + 1} "
                       "and atan2(a × b, a · b).")
    return run_check(answer, checker)


# ---------------------------------------------------------------------------- exercise 4
def check_weight_length(answer) -> CheckResult:
    """Exercise 4: the length ℓ (mm per rad) that weights the tool-angle error of the arm ``MM_LENGTHS``."""
    want = float(np.sum(MM_LENGTHS))

    def checker(a):
        v = float(a)
        if not np.isfinite(v) or v <= 0:
            return False, "ℓ must be a positive length."
        if abs(v - want) <= 1e-6 * want:
            return True, (f"ℓ = ΣLᵢ = {want:g} mm: a tool-angle error of 1 rad, turned about the base, moves the "
                          f"tip by up to {want:g} mm, so ℓ·Δφ and the position error are in the same unit and the "
                          "arm in millimetres behaves exactly as the same arm in metres.")
        if abs(v - want / 1000.0) <= 1e-9:
            return False, "that is the reach in metres; this arm's lengths, and so its position error, are in millimetres."
        if abs(v - 1.0) <= 1e-12:
            return False, ("ℓ = 1 weights 1 rad like 1 mm: the angle would hardly count. "
                           "Which length turns an angle into the tip motion it can cause?")
        return False, (f"{v:g} mm is not it: take the arm's size (the scale the course compares lengths with, "
                       "arm.scale).")
    return run_check(answer, checker)
