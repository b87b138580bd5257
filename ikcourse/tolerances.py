"""Every numerical threshold of the solvers, named once.

One keyword name per idea: ``rcond`` is always a *relative* cut-off on a ratio of sizes
(a singular value against the largest one, a step against what the residual allows);
``tol`` is always the caller's absolute tolerance on a residual; lengths are compared
relative to the arm's size (:attr:`ikcourse.arm.PlanarArm.scale`), so an arm in millimetres
behaves exactly like the same arm in metres.

Examples
--------
>>> SINGULAR_RCOND < PINV_RCOND, DAMPING_FLOOR ** 2 > EPS
(True, True)
"""

from __future__ import annotations

import numpy as np

EPS: float = float(np.finfo(float).eps)

#: The rank test of :mod:`ikcourse.singularity` (notebook 05): a matrix is singular when
#: σ_min <= RANK_RCOND · σ_max (1e-8 ≈ √ε: below it the normal-equation inverses lose every digit).
RANK_RCOND: float = 1e-8
#: Newton flags a Jacobian "singular" when its step h satisfies ‖F‖ ≤ rcond · ‖J‖_F · ‖h‖
#: (an amplification only a reciprocal condition number ≲ this allows), or a pivot is exactly 0.
SINGULAR_RCOND: float = 1e-13
#: A gradient JᵀF this small relative to ‖J‖_F ‖F‖ means "no descent direction".
GRADIENT_RCOND: float = 1e-13
#: "pinv" drops singular values below this times the largest.
PINV_RCOND: float = 1e-12
#: The velocity-level law "pinv" (:func:`ikcourse.trajectory.rate_pinv`) flags a Jacobian
#: singular, and drops its singular values, below this times the largest: a rate law meets
#: near-singular Jacobians on purpose, so its cut-off is wider than the IK step's.
RATE_PINV_RCOND: float = 1e-10
#: A step shorter than this (relative to 1 + ‖θ‖) counts as no progress ("stalled").
STALL_STEP: float = 4 * EPS
#: The smallest damping of a damped least-squares solve, relative to ‖J‖_F: λ² below
#: ε ‖J‖² is lost in J Jᵀ + λ² I, which is then singular in floating point (2.2e-8 > √ε).
DAMPING_FLOOR: float = 2 ** -25
#: Rounding of a computed tip position, per link and relative to the arm's size: a target
#: that far outside the workspace may be an exact FK value, so it is iterated, not rejected.
ROUNDING: float = 16 * EPS
#: Joint angles within this many radians of a limit count as on it.
LIMIT_SLACK: float = 1e-12
#: A DH parameter this small relative to the arm's size (a twist: in radians) counts as 0
#: when recognising the PUMA's structure.
STRUCTURE_RCOND: float = 1e-12
#: Relative size below which a cosine/sine pair no longer fixes an angle (the PUMA wrist:
#: |sin θ5| below this is the wrist singularity, θ4 is set to 0 and θ6 carries θ4 + θ6).
ANGLE_RCOND: float = 64 * EPS
