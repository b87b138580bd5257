"""Self-checks of notebook 02, "Geometric IK of the 2-link arm".

Every check computes the right answer from the library at check time and tests the
property asked for; see :mod:`ikcourse.exercises` for the three verdicts.

Examples
--------
>>> check_tan_quadrants(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_tan_quadrants({2, 3})
✅ Correct. There x < 0, and tan⁻¹(y/x) points at (−x, −y), half a turn away: use atan2(y, x).
"""

from __future__ import annotations

import numpy as np

from ikcourse.arm import PlanarArm, wrap_angle
from ikcourse.exercises import CheckResult, as_vector, run_check
from ikcourse.geometric import lecture_two_link_ik, reachability, two_link_ik

#: Exercise 1: the arm and the target of the hand computation (quadrant II on purpose).
HAND_ARM = PlanarArm([2.0, 1.0])
HAND_TARGET = (-1.5, 1.0)
#: Exercise 2: the arm for which to find a target where the branches coincide.
COINCIDE_ARM = PlanarArm([2.0, 1.0])
#: Exercise 3: the lecture's 3-link arm and its Newton-Raphson target pose (x, y, φ).
POSE_ARM = PlanarArm([2.0, 1.0, 1.0])
POSE_TARGET = (0.5, 3.0, 2 * np.pi / 3)


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:.4f}" for x in np.asarray(v, dtype=float).reshape(-1)) + ")"


def check_lecture_branch(q) -> CheckResult:
    """Exercise 1: ``(θ1, θ2)`` in radians of the lecture's branch (θ2 ≥ 0) for ``HAND_TARGET``."""
    target = np.asarray(HAND_TARGET, dtype=float)
    l1, l2 = HAND_ARM.lengths

    def checker(a):
        v = as_vector(a, 2, "q")
        err = float(np.linalg.norm(HAND_ARM.fk(v) - target))
        if err <= 1e-3:
            if wrap_angle(v[1]) < 0:
                return False, ("these angles reach the target, but with θ2 < 0: that is branch 1, the mirror "
                               "image. The lecture's formulas give θ2 = 180° − α ≥ 0 and θ1 = γ − β.")
            return True, f"FK(q) = {_fmt(HAND_ARM.fk(v))}: the lecture's branch, with γ from atan2."
        lecture = lecture_two_link_ik(l1, l2, target)
        if np.linalg.norm(wrap_angle(v - lecture)) < 1e-2:
            return False, ("this is exactly what γ = tan⁻¹(y/x) gives: the target has x < 0, so tan⁻¹ "
                           "is off by 180° and the arm points the other way. Use np.arctan2(y, x).")
        if np.linalg.norm(HAND_ARM.fk(np.radians(v)) - target) <= 1e-3:
            return False, "right angles, but in degrees: the check wants radians (np.radians)."
        return False, (f"FK(q) = {_fmt(HAND_ARM.fk(v))}, {err:.4g} from the target {_fmt(target)}. Work through "
                       "P² = x² + y², α and β from the law of cosines, γ = atan2(y, x), then θ2 = π − α, "
                       "θ1 = γ − β.")
    return run_check(q, checker)


def check_coinciding_target(target) -> CheckResult:
    """Exercise 2: a target ``(x, y)`` at which the two branches of ``COINCIDE_ARM`` coincide."""
    l1, l2 = COINCIDE_ARM.lengths
    r_min, r_max = COINCIDE_ARM.reach

    def checker(a):
        t = as_vector(a, 2, "your target")
        r = float(np.hypot(*t))
        rep = reachability(l1, l2, t, tol=1e-6)
        if not rep.reachable:
            return False, (f"{_fmt(t)} is {r:.4g} from the base, outside {r_min:g} <= r <= {r_max:g}: "
                           "no branch reaches it at all.")
        if rep.boundary:
            q = two_link_ik(l1, l2, t, tol=1e-6)
            circle = "outer" if abs(r - r_max) < abs(r - r_min) else "inner"
            note = " (θ2 = +180° and −180° are one angle)" if circle == "inner" else ""
            return True, (f"r = {r:.4g}, on the {circle} circle: both branches are "
                          f"θ = {_fmt(np.degrees(q[0]))}°{note}.")
        q = two_link_ik(l1, l2, t)
        return False, (f"r = {r:.4g} is strictly inside the annulus, where the branches differ "
                       f"(θ2 = ±{np.degrees(q[0, 1]):.1f}°). They meet where the arm is straight (θ2 = 0) "
                       "or folded (θ2 = 180°): which distances r are those?")
    return run_check(target, checker)


def check_pose_angles(q) -> CheckResult:
    """Exercise 3: joint angles (radians) that put ``POSE_ARM`` exactly on ``POSE_TARGET``, φ included."""
    pose = np.asarray(POSE_TARGET, dtype=float)

    def checker(a):
        v = as_vector(a, 3, "q")
        res = POSE_ARM.residual(v, pose)
        pos, ang = float(np.linalg.norm(res[:2])), float(abs(res[2]))
        if pos <= 1e-3 and ang <= 1e-3:
            return True, f"pose {_fmt(POSE_ARM.pose(v))} — the exact root Newton-Raphson approaches in notebook 06."
        if pos <= 1e-3:
            return False, (f"the tip is on (0.5, 3) but the tool angle is off by {np.degrees(ang):.2f}°: "
                           "θ3 = φ − θ1 − θ2.")
        return False, (f"the tip is at {_fmt(POSE_ARM.fk(v))}, {pos:.4g} from (0.5, 3). Solve the 2-link arm "
                       "(2, 1) for the wrist w = (x − L3 cos φ, y − L3 sin φ), then θ3 = φ − θ1 − θ2.")
    return run_check(q, checker)


def check_tan_quadrants(quadrants) -> CheckResult:
    """Self-check: the quadrants (1–4) of the target in which γ = tan⁻¹(y/x) gives a wrong angle."""
    def checker(a):
        values = [a] if np.isscalar(a) else list(a)
        if any(isinstance(x, bool) or float(x) != int(float(x)) for x in values):
            return False, "give the quadrant numbers 1, 2, 3, 4 as whole numbers, e.g. {1, 4}."
        chosen = {int(float(x)) for x in values}
        if not chosen <= {1, 2, 3, 4}:
            return False, "quadrants are numbered 1 to 4, counter-clockwise from the +x/+y quadrant."
        if chosen == {2, 3}:
            return True, ("There x < 0, and tan⁻¹(y/x) points at (−x, −y), half a turn away: "
                          "use atan2(y, x).")
        if chosen & {1, 4}:
            return False, ("for x > 0 tan⁻¹(y/x) is right: its range (−90°, 90°) is exactly the half-plane "
                           "x > 0. Which quadrants lie outside it?")
        return False, ("tan⁻¹(y/x) cannot tell (x, y) from (−x, −y): both give the same ratio. Which "
                       "quadrants have x < 0?")
    return run_check(quadrants, checker)
