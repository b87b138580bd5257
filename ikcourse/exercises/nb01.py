"""Self-checks of notebook 01, "A robot arm lives in two worlds".

Every check computes the right answer from the library at check time and tests the
property asked for; see :mod:`ikcourse.exercises` for the three verdicts.

Examples
--------
>>> check_solution_count(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_solution_count(2)
✅ Correct. Elbow up and elbow down: two configurations, one tip position.
"""

from __future__ import annotations

import numpy as np

from ikcourse.arm import PlanarArm
from ikcourse.exercises import CheckResult, check_point, check_reaches, run_check

#: Exercise 1: the arm and the angles of the hand computation.
HAND_ARM = PlanarArm([2.0, 1.0])
HAND_Q_DEG = (30.0, 45.0)
#: Exercise 2: the arm and the target to reach by choosing angles.
REACH_ARM = PlanarArm([1.0, 1.0])
REACH_TARGET = (1.0, 1.0)
#: Exercise 3: the arm whose reachable annulus to find.
RADII_ARM = PlanarArm([3.0, 1.5, 1.0])


def check_tip_by_hand(tip) -> CheckResult:
    """Exercise 1: the tip ``(x, y)`` of ``HAND_ARM`` at θ = (30°, 45°), to 3 decimals."""
    q = np.radians(HAND_Q_DEG)
    return check_point(tip, HAND_ARM.fk(q), tol=2e-3, what="your tip", hint=(
        "Use x = L1 cos θ1 + L2 cos(θ1 + θ2): the second link's angle is θ1 + θ2 = 75°, "
        "not θ2, and a calculator in degree mode (or np.radians)."))


def check_reaching_angles(q) -> CheckResult:
    """Exercise 2: joint angles (radians) that put ``REACH_ARM``'s tip on ``REACH_TARGET``."""
    return check_reaches(REACH_ARM, q, REACH_TARGET, tol=1e-3, hint=(
        "Try θ1 = 0 first: which θ2 then lifts the tip straight up to (1, 1)? "
        "Remember np.pi / 2 is 90°."))


def check_reach_radii(radii) -> CheckResult:
    """Exercise 3: ``(r_min, r_max)`` of the annulus of ``RADII_ARM`` (lengths 3, 1.5, 1)."""
    return check_point(radii, RADII_ARM.reach, tol=1e-9, what="your (r_min, r_max)", hint=(
        "r_max is the straight arm. For r_min fold the shorter links back over the longest one: "
        "r_min = max(0, L_longest − (sum of the others))."))


def check_solution_count(count) -> CheckResult:
    """Self-check: how many configurations of a 2-link arm reach a point strictly inside its annulus."""
    def checker(a):
        if isinstance(a, bool) or float(a) != int(float(a)):
            return False, "give a whole number."
        k = int(float(a))
        if k == 2:
            return True, "Elbow up and elbow down: two configurations, one tip position."
        if k == 1:
            return False, ("one is the count on the boundary circles only; inside, mirror the elbow "
                           "across the line from the base to the target.")
        if k == 0:
            return False, "points inside the annulus are reachable by definition."
        return False, ("a 2-link arm has exactly two joint angles to choose, and the triangle "
                       "base–elbow–tip is fixed by its three sides up to a mirror image.")
    return run_check(count, checker)
