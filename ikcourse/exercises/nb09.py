"""Self-checks of notebook 09, "From the plane to space: a 6-DOF arm".

Every check computes the right answer from the library at check time and tests the
property asked for; see :mod:`ikcourse.exercises` for the three verdicts.

Examples
--------
>>> check_branch_count(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_branch_count(8)
✅ Correct. Shoulder left/right × elbow up/down × wrist flip = 2 × 2 × 2.
"""

from __future__ import annotations

import numpy as np

from ikcourse.exercises import CheckResult, as_vector, run_check
from ikcourse.spatial import dh_transform, puma560, wrap_joints

#: The arm of every exercise: the PUMA 560 (standard DH).
ARM = puma560()
#: Exercise 1: a solution of the PUMA for the pose ``FLIP_POSE = ARM.fk(FLIP_Q)``.
FLIP_Q = (0.5, -0.4, 0.3, 0.7, 1.1, -0.6)
FLIP_POSE = ARM.fk(np.array(FLIP_Q))
#: Exercise 2: θ5 of the singular configuration to find (radians).
SINGULAR_THETA5 = np.pi / 3
#: Exercise 3: the DH row (θ, d, a, α) whose link transform to write by hand.
LINK_ROW = (np.pi / 2, 0.2, 0.3, np.pi / 2)


def _bound(x: float) -> str:
    """A tiny number as a bound, so that a message does not depend on the last bits of a float."""
    return "< 1e-12" if x < 1e-12 else f"= {x:.0e}"


def _same_configuration(q1: np.ndarray, q2: np.ndarray, tol: float = 1e-6) -> bool:
    return bool(np.abs(wrap_joints(q1 - q2)).max() < tol)


def check_branch_count(count) -> CheckResult:
    """Self-check: the number of IK solutions of the PUMA 560 for a generic reachable pose."""
    def checker(a):
        if isinstance(a, bool) or float(a) != int(float(a)):
            return False, "give a whole number."
        k = int(float(a))
        if k == 8:
            return True, "Shoulder left/right × elbow up/down × wrist flip = 2 × 2 × 2."
        if k == 16:
            return False, ("16 is the largest number a *general* 6R arm can have (a degree-16 "
                           "polynomial); the PUMA's spherical wrist and parallel shoulder/elbow "
                           "axes leave fewer. Count the clusters in the branch figure.")
        if k in (2, 4):
            return False, "you counted some of the binary choices; there are three (shoulder, elbow, wrist)."
        return False, "count the distinct configurations in the branch figure of this notebook."
    return run_check(count, checker)


def check_wrist_flip(q) -> CheckResult:
    """Exercise 1: a second configuration, not ``FLIP_Q``, that puts the tool at ``FLIP_POSE``."""
    def checker(a):
        v = as_vector(a, 6, "q")
        err = float(np.linalg.norm(ARM.residual(v, FLIP_POSE)))
        if _same_configuration(v, np.array(FLIP_Q)):
            return False, "that is FLIP_Q itself (up to turns of 2π); find a different branch."
        if err <= 1e-9:
            return True, f"pose error {_bound(err)}: the same tool pose, another branch."
        return False, (f"the tool misses the pose by {err:.3g} (position and rotation vector). "
                       "Keep θ1..θ3 (the wrist centre stays), then turn θ4 and θ6 by π and flip "
                       "the sign of θ5.")
    return run_check(q, checker)


def check_singular_configuration(q) -> CheckResult:
    """Exercise 2: a configuration with θ5 = ``SINGULAR_THETA5`` where the Jacobian is singular."""
    def checker(a):
        v = as_vector(a, 6, "q")
        if abs(wrap_joints(v[4] - SINGULAR_THETA5)) > 1e-9:
            return False, f"θ5 must be π/3 (you gave {v[4]:.4f} rad): the wrist is not the singularity asked for."
        s = np.linalg.svd(ARM.jacobian(v), compute_uv=False)
        if s[-1] <= 1e-6:
            return True, f"σ_min(J) {_bound(s[-1])}: the arm has lost a direction of motion."
        return False, (f"σ_min(J) = {s[-1]:.3g}, not singular. With the wrist fine, the elbow "
                       "must be: stretch (or fold) the arm so that the forearm, from the elbow to the "
                       "wrist centre, lines up with the upper arm. In the arm's plane the forearm "
                       "points at θ2 + θ3 + atan2(d4, a3).")
    return run_check(q, checker)


def check_link_transform(A) -> CheckResult:
    """Exercise 3: the 4 x 4 standard-DH transform of ``LINK_ROW`` = (θ, d, a, α)."""
    expected = dh_transform(*LINK_ROW)

    def checker(a):
        M = as_vector(a, 16, "your matrix").reshape(4, 4)
        err = float(np.abs(M - expected).max())
        if err <= 1e-6:
            return True, ""
        wrong_order = dh_transform(0, 0, 0, LINK_ROW[3]) @ dh_transform(LINK_ROW[0], LINK_ROW[1], LINK_ROW[2], 0)
        if np.abs(M - wrong_order).max() <= 1e-6:
            return False, "the order matters: Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α), the twist comes last."
        return False, (f"an entry is off by {err:.3g}. The last column is (a cos θ, a sin θ, d, 1); "
                       "the third row is (0, sin α, cos α, d).")
    return run_check(A, checker)
