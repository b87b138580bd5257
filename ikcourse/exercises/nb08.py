"""Self-checks of notebook 08, "Velocities in motion".

Every check computes what it needs from the library at check time and tests the property
asked for; see :mod:`ikcourse.exercises` for the three verdicts.

Examples
--------
>>> check_undamped_verdict(...)
⏳ Not attempted yet: replace ... with your answer.
>>> check_singular_s(0.375)
✅ Correct. At s = 0.375 the tip is on the base, r = 0: the arm is folded (θ2 = ±180°) and det J = L1 L2 sin θ2 = 0.
"""

from __future__ import annotations

import numpy as np

from ikcourse.arm import PlanarArm
from ikcourse.exercises import CheckResult, as_vector, run_check
from ikcourse.geometric import two_link_ik
from ikcourse.linearization import linearize, pendulum, stability
from ikcourse.trajectory import (TrackingResult, cubic_coefficients, follow, line_path, polynomial_eval,
                                 sample_times, time_scaling)

#: Exercise 1: end conditions of a cubic q(t) = a0 + a1 t + a2 t² + a3 t³ (rad, s, rad/s).
CUBIC = {"q0": 0.2, "qf": 1.0, "T": 2.0, "v0": 0.0, "vf": 0.4}
#: Exercise 2: the arm and the straight line (from A to B) the tip is asked to follow.
LINE_ARM = PlanarArm([1.0, 1.0])
LINE = ((-0.6, -0.3), (1.0, 0.5))
#: Exercise 3: the near-singular line of the notebook: 2 cm from the base, 2 s, 1000 steps, gain 5/s.
DLS_ARM = PlanarArm([1.0, 1.0])
DLS_LINE = ((-1.2, 0.02), (1.2, 0.02))
DLS_DURATION, DLS_STEPS, DLS_GAIN = 2.0, 1000, 5.0
DLS_MAX_SPEED, DLS_MAX_ERROR = 3.0, 0.05


def dls_run(damping: float) -> TrackingResult:
    """Follow ``DLS_LINE`` with the DLS law and damping λ (what exercise 3 checks).

    Examples
    --------
    >>> res = dls_run(0.1)
    >>> res.completed, bool(res.max_joint_speed < DLS_MAX_SPEED), bool(res.max_error < DLS_MAX_ERROR)
    (True, True, True)
    """
    t = sample_times(DLS_DURATION, DLS_STEPS)
    xs = line_path(*DLS_LINE, time_scaling(t, DLS_DURATION, "quintic")[0])
    q0 = two_link_ik(*DLS_ARM.lengths, xs[0])[0]
    return follow(DLS_ARM, xs, q0, t, law="dls", damping=damping, gain=DLS_GAIN)


def check_cubic(coefficients) -> CheckResult:
    """Exercise 1: ``(a0, a1, a2, a3)`` of the cubic meeting the four end conditions of ``CUBIC``."""
    c = CUBIC
    want = np.array([c["q0"], c["v0"], c["qf"], c["vf"]])

    def checker(a):
        v = as_vector(a, 4, "your coefficients")
        (q_0, q_T), (v_0, v_T), _ = polynomial_eval(v, [0.0, c["T"]])
        got = np.array([q_0, v_0, q_T, v_T])
        bad = [name for name, g, w in zip(["q(0)", "q̇(0)", "q(T)", "q̇(T)"], got, want) if abs(g - w) > 1e-6]
        if not bad:
            return True, (f"q(0) = {q_0:.3f}, q(T) = {q_T:.3f}, q̇(0) = {v_0:.3f}, q̇(T) = {v_T:.3f}: "
                          "four conditions, four coefficients.")
        if np.allclose(v, cubic_coefficients(c["q0"], c["qf"], 1.0, c["v0"], c["vf"]), atol=1e-6):
            return False, ("these are the coefficients for T = 1 s; with T = 2 s divide by T² and T³: "
                           "a2 = 3(qf − q0)/T² − (2v0 + vf)/T, a3 = −2(qf − q0)/T³ + (v0 + vf)/T².")
        if np.allclose(v, cubic_coefficients(c["q0"], c["qf"], c["T"]), atol=1e-6):
            return False, "right for a rest-to-rest move, but the end speed must be q̇(T) = 0.4 rad/s, not 0."
        detail = ", ".join(f"{n} = {g:.4g} (want {w:g})" for n, g, w in zip(["q(0)", "q̇(0)", "q(T)", "q̇(T)"],
                                                                          got, want))
        return False, (f"{', '.join(bad)} wrong: {detail}. Write q(0), q̇(0), q(T), q̇(T) in the "
                       "coefficients and solve the 4 linear equations.")
    return run_check(coefficients, checker)


def check_singular_s(s) -> CheckResult:
    """Exercise 2: the path parameter s ∈ [0, 1] at which ``LINE`` meets a singularity of ``LINE_ARM``."""
    l1, l2 = LINE_ARM.lengths
    radii = sorted({abs(l1 - l2), l1 + l2})

    def checker(a):
        v = float(as_vector(a, 1, "s")[0])
        if not 0.0 <= v <= 1.0:
            return False, "s must lie between 0 (at A) and 1 (at B)."
        r = float(np.hypot(*line_path(*LINE, v)))
        if min(abs(r - rr) for rr in radii) <= 2e-3:
            return True, (f"At s = {v:.3f} the tip is on the base, r = 0: the arm is folded (θ2 = ±180°) "
                          "and det J = L1 L2 sin θ2 = 0.")
        return False, (f"at s = {v:.3f} the tip is at r = {r:.3f} from the base, where J is regular. "
                       f"det J = L1 L2 sin θ2 vanishes only at θ2 = 0 or 180°, i.e. at r = "
                       f"{' or '.join(f'{x:g}' for x in radii)}. Where does the line cross such a circle?")
    return run_check(s, checker)


def check_damping(damping) -> CheckResult:
    """Exercise 3: a DLS damping λ that keeps joint speeds ≤ 3 rad/s and tracking error ≤ 0.05 on ``DLS_LINE``."""
    def checker(a):
        lam = float(as_vector(a, 1, "λ")[0])
        if lam <= 0:
            return False, "λ must be > 0 (λ = 0 is the plain inverse, whose speeds blow up here)."
        res = dls_run(lam)
        fast, off = res.max_joint_speed > DLS_MAX_SPEED, res.max_error > DLS_MAX_ERROR
        where = f"λ = {lam:g}: max joint speed {res.max_joint_speed:.2f} rad/s, max tracking error {res.max_error:.3f}"
        if not fast and not off:
            return True, f"{where}. Bounded speeds, bounded error: that is the trade-off DLS buys."
        if fast:
            return False, f"{where}: too fast. A larger λ damps the near-singular direction more."
        return False, f"{where}: the tip strays too far. A smaller λ tracks more closely."
    return run_check(damping, checker)


def check_undamped_verdict(verdict) -> CheckResult:
    """Self-check: what the eigenvalues of A say about the *undamped* pendulum hanging at rest."""
    x, f = pendulum(b=0.0)
    ev, expected = stability(linearize(f, x, [0.0, 0.0]))
    options = ("stable", "unstable", "inconclusive")

    def checker(a):
        if not isinstance(a, str) or a.strip().lower() not in options:
            return False, f"answer one of {', '.join(repr(o) for o in options)}."
        ans = a.strip().lower()
        if ans == expected:
            return True, (f"λ = ±{abs(ev[0].imag):.3f}i have zero real part: the linear model only "
                          "oscillates, and whether the true pendulum is stable is decided by the terms the "
                          "linearization dropped (here energy conservation says: stable, not asymptotically).")
        if ans == "stable":
            return False, ("the true pendulum is indeed stable — but the eigenvalues alone cannot show it: "
                           "their real parts are 0, neither < 0 nor > 0.")
        return False, "no eigenvalue has a positive real part, so the linearization does not say unstable."
    return run_check(verdict, checker)
