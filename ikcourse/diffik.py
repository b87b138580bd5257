"""Differential IK with joint limits and secondary tasks: the QP step, null-space objectives, a path follower.

The velocity-level laws of :mod:`ikcourse.trajectory` answer "which θ̇ gives the tip velocity
v?"; a real arm adds "...without leaving the joint limits, nor exceeding its joint speeds,
and using its spare freedom for something useful". This module answers that three ways, on
the same redundant arm and path (notebook 10):

``"clip"``       the course's rate law (DLS, :func:`ikcourse.trajectory.rate_dls`), then the
                 speeds clipped to ``|θ̇| ≤ θ̇_max`` and the new angles clipped into the limits:
                 the limits hold, the path does not (a clipped joint no longer does its share).
``"nullspace"``  the rate law plus a joint-limit avoidance gradient projected into the null
                 space, ``θ̇ = J⁺_λ v + k (I − J⁺J) ∇w`` with ``w`` the joint centring objective
                 (Liégeois 1977): the path holds (to first order the secondary motion does not
                 move the tip), the limits are only *discouraged* — nothing stops a joint whose
                 avoidance is too weak or comes too late. Violations are reported, not clipped.
``"qp"``         differential IK as a quadratic program (Tedrake, *Robotic Manipulation*,
                 ch. 3)::

                     min_θ̇  ‖J θ̇ − v‖² + λ² ‖θ̇‖²  (+ ‖P (θ̇ − θ̇₀)‖², P = I − J⁺J, for a secondary task)
                     s.t.   θ_min ≤ θ + θ̇ Δt ≤ θ_max,   −θ̇_max ≤ θ̇ ≤ θ̇_max

                 Both constraints are bounds on θ̇, so the feasible set is a box that always
                 contains θ̇ = 0 (from inside the limits): the QP is always feasible and, for
                 λ > 0, strictly convex. Solved by DAQP (a dual active-set solver for small
                 dense QPs; see :func:`qp_rates`). Unconstrained, it is exactly the DLS law.

``"ignore"`` is the rate law with no limits at all: the unconstrained solution the other
three are measured against.

Secondary tasks (:data:`OBJECTIVES`) are objectives ``w(θ)`` whose gradient is followed in the
null space of the primary task, ``θ̇ = J⁺_λ v + k_s (I − J⁺J) ∇w``:

``"manipulability"``  Yoshikawa's ``w = √det(J Jᵀ)`` (:func:`manipulability_gradient`): keeps
                      the arm away from singular configurations.
``"centring"``        ``w = −½ Σ ((θ_i − c_i) / Δ_i)²``, ``c`` the middle and ``Δ`` the span of
                      each joint's limits (:func:`joint_centring`).

Examples
--------
>>> p = limits_problem()            # 7 links, the base joint within ±0.15 rad, a path down
>>> for strategy in ("ignore", "clip", "nullspace", "qp"):
...     r = p.follow(strategy)
...     print(f"{strategy:9s} outside the limits by {r.max_violation:.3f} rad, max tip error {r.max_error:.3f}")
ignore    outside the limits by 0.372 rad, max tip error 0.000
clip      outside the limits by 0.000 rad, max tip error 0.079
nullspace outside the limits by 0.000 rad, max tip error 0.000
qp        outside the limits by 0.000 rad, max tip error 0.000
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, choice, positive_float, positive_int
from ikcourse.methods import damped_step, damping_value
from ikcourse.protocol import require_arm
from ikcourse.singularity import manipulability
from ikcourse.solvers import as_bounds
from ikcourse.trajectory import TrackingResult, path_inputs

__all__ = ["AVOIDANCE_GAIN", "DIFFIK_DAMPING", "DiffIKResult", "OBJECTIVES", "STRATEGIES",
           "PathProblem", "follow_diffik", "follow_diffik_gains", "joint_centring", "limits_problem", "manipulability_gradient", "nullspace_rates",
           "objective", "qp_rates"]

STRATEGIES: tuple[str, ...] = ("ignore", "clip", "nullspace", "qp")
#: Default λ of every law here (task units: a length). Small: the QP's λ²‖θ̇‖² only keeps it
#: strictly convex and the speeds bounded near a singularity.
DIFFIK_DAMPING: float = 0.01
#: Default gain k of the null-space joint-limit avoidance (strategy "nullspace"), 1/s. Explicit
#: Euler steps of the centring gradient are stable only for ``k Δt / Δ_i² < 2`` (Δ_i the
#: narrowest joint range): larger gains make the joints oscillate and blow up.
AVOIDANCE_GAIN: float = 1.0
#: Relative slack of the speed check of :class:`DiffIKResult`: rates are recomputed as
#: ``(θ_{k+1} − θ_k) / Δt``, which rounds a speed on its limit by a few ulps.
SPEED_SLACK: float = 1e-9


# ---------------------------------------------------------------------------- objectives
def _planar_jacobian_derivative(arm: Any, q: np.ndarray, task: str) -> np.ndarray:
    """∂J/∂θ_k of a planar arm, shape (..., n, m, n): index k first, then J's rows and columns.

    Column i of the position Jacobian is ``Σ_{j≥i} L_j (−sin φ_j, cos φ_j)``, and
    ``∂φ_j/∂θ_k = 1`` for ``k ≤ j``, so ``∂J_{:,i}/∂θ_k = −Σ_{j ≥ max(i,k)} L_j (cos φ_j, sin φ_j)``.
    The φ row of the pose task is constant."""
    phi = np.cumsum(q, axis=-1)
    c = arm.lengths[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)   # (..., n, 2)
    S = np.flip(np.cumsum(np.flip(c, -2), -2), -2)                              # Σ_{j≥i}
    n = q.shape[-1]
    idx = np.maximum(np.arange(n)[:, None], np.arange(n)[None, :])             # max(k, i)
    d = -np.moveaxis(S[..., idx, :], -1, -2)                                    # (..., n_k, 2, n_i)
    if task == "pose":
        d = np.concatenate([d, np.zeros(d.shape[:-2] + (1, n))], axis=-2)
    return d


def _closed_form_gradient(arm: Any, task: str) -> bool:
    """Whether :func:`manipulability_gradient` has its closed form for ``arm`` and ``task``."""
    return hasattr(arm, "lengths") and task in ("position", "pose")


def _planar_manipulability_gradient(arm: Any, q: np.ndarray, task: str, J: np.ndarray, P: np.ndarray
                                    ) -> np.ndarray:
    """The closed form of :func:`manipulability_gradient`, given ``J = arm.jacobian(q, task)``
    and its pseudoinverse ``P = np.linalg.pinv(J)`` (..., n, m)."""
    w = manipulability(J)
    dJ = _planar_jacobian_derivative(arm, q, task)          # (..., n_k, m, n)
    return w[..., None] * np.einsum("...kmi,...im->...k", dJ, P)


def manipulability_gradient(arm: Any, q: ArrayLike, task: str = "position", *,
                            step: float | None = None) -> np.ndarray:
    """The gradient of Yoshikawa's manipulability ``w(θ) = √det(J Jᵀ)``.

    With ``M = J Jᵀ``, ``∂w/∂θ_k = (w/2) tr(M⁻¹ ∂M/∂θ_k) = w ⟨∂J/∂θ_k, (J⁺)ᵀ⟩``. For a
    :class:`~ikcourse.arm.PlanarArm` ``∂J/∂θ_k`` is in closed form; for any other arm, or with
    ``step`` given, the gradient is a central finite difference of ``w`` with that step
    (default 1e-6). At a singular configuration ``w = 0`` is not differentiable: the
    closed form returns the one-sided limit 0 there.

    Parameters
    ----------
    arm : Arm
    q : array_like, shape (..., n)
    task : str
    step : float, optional
        Use central differences with this step.

    Returns
    -------
    numpy.ndarray, shape (..., n)

    Examples
    --------
    >>> import numpy as np
    >>> from ikcourse import PlanarArm
    >>> arm, q = PlanarArm([2.0, 1.0, 1.0]), np.array([0.3, 0.8, -0.4])
    >>> exact, fd = manipulability_gradient(arm, q), manipulability_gradient(arm, q, step=1e-6)
    >>> bool(np.allclose(exact, fd, atol=1e-8)), bool(abs(exact[0]) < 1e-12)   # θ1 turns the arm: w stays
    (True, True)
    """
    arm = require_arm(arm)
    q = as_float_array(q, "q", last_dim=int(arm.n))
    if step is None and _closed_form_gradient(arm, task):
        J = np.asarray(arm.jacobian(q, task), dtype=float)
        return _planar_manipulability_gradient(arm, q, task, J, np.linalg.pinv(J))
    h = 1e-6 if step is None else positive_float(step, "step")
    n = int(arm.n)
    cols = []
    for k in range(n):
        dq = np.zeros(n)
        dq[k] = h
        cols.append((manipulability(arm.jacobian(q + dq, task))
                     - manipulability(arm.jacobian(q - dq, task))) / (2 * h))
    return np.stack(cols, axis=-1)


def _centre_span(n: int, bounds: ArrayLike | None) -> tuple[np.ndarray, np.ndarray]:
    """Middle and span of each joint's limits; a free joint: centre 0, span 2π."""
    limits = as_bounds(bounds, n)
    if limits is None:
        return np.zeros(n), np.full(n, 2 * np.pi)
    lo, hi = limits
    finite = np.isfinite(lo) & np.isfinite(hi)
    centre = np.where(finite, 0.5 * (np.where(finite, lo, 0) + np.where(finite, hi, 0)), 0.0)
    span = np.where(finite & (hi > lo), np.where(finite, hi - lo, 1.0), 2 * np.pi)
    return centre, span


def joint_centring(q: ArrayLike, bounds: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The joint centring objective ``w = −½ Σ ((θ_i − c_i) / Δ_i)²`` and its gradient.

    ``c_i`` is the middle of joint i's limits and ``Δ_i`` their span (a joint with a free side,
    or no ``bounds``: ``c_i = 0``, ``Δ_i = 2π``). ``w ≤ 0``, 0 at the centre; following
    ``+∇w = −(θ − c) / Δ²`` moves every joint towards the middle of its range, fastest
    for the joints with the narrowest range.

    Parameters
    ----------
    q : array_like, shape (..., n)
    bounds : array_like, shape (n, 2), optional

    Returns
    -------
    w : numpy.ndarray, shape (...)
    gradient : numpy.ndarray, shape (..., n)

    Examples
    --------
    >>> w, g = joint_centring([0.5, 0.0], [[0.0, 1.0], [-2.0, 2.0]])
    >>> float(w), g.tolist()
    (-0.0, [0.0, 0.0])
    >>> w, g = joint_centring([1.0, 1.0], [[0.0, 1.0], [-2.0, 2.0]])
    >>> float(w), g.tolist()
    (-0.15625, [-0.5, -0.0625])
    """
    q = as_float_array(q, "q", ndim_min=1)
    centre, span = _centre_span(q.shape[-1], bounds)
    u = (q - centre) / span
    return -0.5 * np.sum(u * u, axis=-1), 0.0 - u / span          # 0.0 - x: no -0.0


def _manipulability_objective(arm, q, task, bounds):
    return manipulability(arm.jacobian(q, task)), manipulability_gradient(arm, q, task)


def _centring_objective(arm, q, task, bounds):
    return joint_centring(q, bounds)


#: Secondary objectives by name: ``objective(arm, q, task, bounds) -> (w, ∇w)``.
OBJECTIVES: dict[str, Callable[..., tuple[np.ndarray, np.ndarray]]] = {
    "manipulability": _manipulability_objective, "centring": _centring_objective}


def objective(name: str, arm: Any, q: ArrayLike, task: str = "position",
              bounds: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The value and gradient of the secondary objective called ``name`` (:data:`OBJECTIVES`).

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> w, g = objective("manipulability", PlanarArm([1.0, 1.0, 1.0]), [[0.0, 0.0, 0.0]])
    >>> w.round(12).tolist(), g.round(12).tolist()                 # straight: singular
    ([0.0], [[0.0, 0.0, 0.0]])
    """
    choice(name, "secondary", tuple(OBJECTIVES))
    arm = require_arm(arm)
    q = as_float_array(q, "q", last_dim=int(arm.n))
    return OBJECTIVES[name](arm, q, task, bounds)


# ---------------------------------------------------------------------------- the laws
def _null_projector(J: np.ndarray, P: np.ndarray | None = None) -> np.ndarray:
    """``I − J⁺J`` (exact pseudoinverse; ``P = np.linalg.pinv(J)`` if already known), shape (..., n, n)."""
    return np.eye(J.shape[-1]) - (np.linalg.pinv(J) if P is None else P) @ J


def nullspace_rates(J: ArrayLike, v: ArrayLike, gradient: ArrayLike, gain: float, *,
                    damping: float = DIFFIK_DAMPING) -> np.ndarray:
    """``θ̇ = J⁺_λ v + k (I − J⁺J) ∇w``: the DLS law plus a secondary gradient in the null space.

    The primary part is the course's DLS law (:func:`ikcourse.trajectory.rate_dls`, λ²
    convention); the projector uses the exact pseudoinverse, so ``J (I − J⁺J) = 0``: the
    secondary motion does not move the tip, to first order.

    Parameters
    ----------
    J : array_like, shape (m, n)
    v : array_like, shape (m,)
    gradient : array_like, shape (n,)
        ``∇w``, the direction the secondary task wants.
    gain : float
        ``k >= 0``.
    damping : float
        λ of the primary DLS part.

    Returns
    -------
    numpy.ndarray, shape (n,)

    Examples
    --------
    >>> J = np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    >>> qd = nullspace_rates(J, [0.0, 0.0], [1.0, 0.0, 0.0], 2.0)
    >>> qd.round(12).tolist(), (J @ qd).round(12).tolist()         # moves, tip stays
    ([1.0, -1.0, 0.0], [0.0, 0.0])
    """
    J = as_float_array(J, "J", ndim_min=2)
    if J.ndim != 2:
        raise ValueError(f"J must have shape (m, n), got {J.shape}")
    v = as_float_array(v, "v", last_dim=J.shape[0])
    g = as_float_array(gradient, "gradient", last_dim=J.shape[1])
    k = positive_float(gain, "gain", allow_zero=True)
    return _nullspace_core(J, v, k * g, damping_value(damping))


def _nullspace_core(J: np.ndarray, v: np.ndarray, secondary: np.ndarray | None, lam: float
                    ) -> np.ndarray:
    """``J⁺_λ v + (I − J⁺J) θ̇₀`` for checked input (``secondary`` is θ̇₀ = k ∇w, or None)."""
    primary = damped_step(J[None], v[None], lam)[0]
    if secondary is None or not np.any(secondary):
        return primary
    return primary + _null_projector(J) @ secondary


def qp_rates(J: ArrayLike, v: ArrayLike, q: ArrayLike, dt: float, *,
             bounds: ArrayLike | None = None, qdot_max: ArrayLike | None = None,
             damping: float = DIFFIK_DAMPING, nominal: ArrayLike | None = None) -> np.ndarray:
    """One step of differential IK as a QP: the joint speeds θ̇ that the limits allow.

    Solves ::

        min  ‖J θ̇ − v‖² + λ² ‖θ̇‖² + ‖P (θ̇ − θ̇₀)‖²        (P = I − J⁺J; the last term only with ``nominal``)
        s.t. θ_min ≤ θ + θ̇ Δt ≤ θ_max,   |θ̇_i| ≤ θ̇_max,i

    with DAQP (``daqp.solve``, imported here so that ``import ikcourse`` stays light). The
    constraints are a box on θ̇ that contains 0, so a solution always exists; the answer is
    clipped into the box (a change of at most the solver's ~1e-14 tolerance) so that the
    limits hold exactly. Without active constraints and without ``nominal`` it equals the DLS
    law ``Jᵀ (J Jᵀ + λ² I)⁻¹ v``.

    Parameters
    ----------
    J : array_like, shape (m, n)
    v : array_like, shape (m,)
        The desired task velocity.
    q : array_like, shape (n,)
        The current joint angles, within ``bounds``.
    dt : float
        The step's duration Δt > 0.
    bounds : array_like, shape (n, 2), optional
        Joint position limits (radians; ±inf free).
    qdot_max : float or array_like, shape (n,), optional
        Joint speed limits (rad/s, > 0).
    damping : float
        λ > 0.
    nominal : array_like, shape (n,), optional
        θ̇₀, the speeds a secondary task asks for (e.g. ``k ∇w``), pursued in the null space.

    Returns
    -------
    numpy.ndarray, shape (n,)

    Examples
    --------
    >>> J = np.array([[1.0, 1.0]])
    >>> qp_rates(J, [2.0], [0.0, 0.0], 0.1, damping=1e-6).round(6).tolist()     # shares the work
    [1.0, 1.0]
    >>> qp_rates(J, [2.0], [0.0, 0.0], 0.1, bounds=[[-1, 0.05], [-1, 1]], damping=1e-6).round(6).tolist()
    [0.5, 1.5]
    """
    J = as_float_array(J, "J", ndim_min=2)
    if J.ndim != 2:
        raise ValueError(f"J must have shape (m, n), got {J.shape}")
    m, n = J.shape
    v = as_float_array(v, "v", last_dim=m)
    q = as_float_array(q, "q", last_dim=n)
    dt = positive_float(dt, "dt")
    lam = damping_value(damping)
    limits = as_bounds(bounds, n)
    if limits is not None and np.any((q < limits[0]) | (q > limits[1])):
        raise ValueError(f"q must lie within the joint limits bounds, got q={q.tolist()}")
    vmax = _speed_limits(qdot_max, n)
    q0dot = None if nominal is None else as_float_array(nominal, "nominal", last_dim=n)
    return _qp_core(J, v, q, dt, limits, vmax, lam, q0dot)


def _speed_limits(qdot_max: ArrayLike | None, n: int) -> np.ndarray | None:
    """``qdot_max`` as an array (n,) of speeds > 0, or None."""
    if qdot_max is None:
        return None
    vmax = np.broadcast_to(as_float_array(qdot_max, "qdot_max"), (n,)).copy() if np.ndim(qdot_max) <= 1 \
        else as_float_array(qdot_max, "qdot_max", last_dim=n)
    if vmax.shape != (n,) or np.any(vmax <= 0):
        raise ValueError(f"qdot_max must be > 0, a number or one per joint ({n}), got {qdot_max!r}")
    return vmax


def _qp_core(J: np.ndarray, v: np.ndarray, q: np.ndarray, dt: float,
             limits: tuple[np.ndarray, np.ndarray] | None, vmax: np.ndarray | None, lam: float,
             q0dot: np.ndarray | None) -> np.ndarray:
    """The QP step for checked input: the box, the cost, DAQP."""
    n = J.shape[1]
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    if limits is not None:
        with np.errstate(invalid="ignore"):            # inf - inf cannot occur: q is finite
            lo = (limits[0] - q) / dt
            hi = (limits[1] - q) / dt
    if vmax is not None:
        lo, hi = np.maximum(lo, -vmax), np.minimum(hi, vmax)
    H = J.T @ J
    H[np.diag_indices(n)] += lam * lam
    f = -(J.T @ v)
    if q0dot is not None and np.any(q0dot):
        P = _null_projector(J)
        H = H + P            # P is symmetric and idempotent: PᵀP = P
        f = f - P @ q0dot
    return _solve_box_qp(H, f, lo, hi)


def _solve_box_qp(H: np.ndarray, f: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``min ½ xᵀHx + fᵀx`` s.t. ``lo ≤ x ≤ hi`` with DAQP; the answer clipped into the box."""
    import daqp        # lazily: keeps `import ikcourse` light

    n = f.shape[0]
    if not np.any(np.isfinite(lo) | np.isfinite(hi)):
        return np.linalg.solve(H, -f)
    x, _, flag, _ = daqp.solve(H, f, np.zeros((0, n)), hi, lo, np.zeros(n, dtype=np.int32))
    if flag < 1:       # cannot happen for a strictly convex QP on a box containing 0
        raise RuntimeError(f"the QP solver DAQP failed (exit flag {flag}) on a feasible box QP")
    return np.clip(x, lo, hi)


# ---------------------------------------------------------------------------- the demo problem
@dataclass(frozen=True)
class PathProblem:
    """A path for an arm to follow: what :func:`follow_diffik` takes, in one object.

    Attributes
    ----------
    arm : Arm
    waypoints : numpy.ndarray, shape (N+1, m)
    q0 : numpy.ndarray, shape (n,)
        On the path (FK(q0) = waypoints[0]) and within ``bounds``.
    t : numpy.ndarray, shape (N+1,)
    bounds : numpy.ndarray, shape (n, 2)
    qdot_max : float
    """

    arm: Any
    waypoints: np.ndarray
    q0: np.ndarray
    t: np.ndarray
    bounds: np.ndarray
    qdot_max: float

    def follow(self, strategy: str = "qp", **options: Any) -> "DiffIKResult":
        """:func:`follow_diffik` on this problem."""
        return follow_diffik(self.arm, self.waypoints, self.q0, self.t, strategy,
                             bounds=self.bounds, qdot_max=self.qdot_max, **options)


def limits_problem(steps: int = 100) -> PathProblem:
    """The joint-limit comparison of notebook 10: a 7-link arm whose base joint has a narrow range.

    Seven unit links, curled (θ = (0, 0.4, .., 0.4)); the base joint may turn only ±0.15 rad,
    the others ±1 rad, at most 2 rad/s each. The tip moves 3 straight down in 2 s (quintic
    time scaling). The minimum-norm rate law turns the base joint most (it has the longest
    lever), so the unconstrained solution leaves its limits; a solution within them exists
    all along (the QP finds it).

    Parameters
    ----------
    steps : int
        Number of steps (N).

    Examples
    --------
    >>> p = limits_problem()
    >>> p.arm, p.waypoints.shape, p.bounds[0].tolist()
    (PlanarArm(lengths=[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]), (101, 2), [-0.15, 0.15])
    """
    from ikcourse.arm import PlanarArm
    from ikcourse.trajectory import line_path, time_scaling

    arm = PlanarArm([1.0] * 7)
    q0 = np.array([0.0] + [0.4] * 6)
    t = np.linspace(0.0, 2.0, positive_int(steps, "steps") + 1)
    start = arm.fk(q0)
    waypoints = line_path(start, start + np.array([0.0, -3.0]), time_scaling(t, 2.0, "quintic")[0])
    bounds = np.column_stack([np.full(7, -1.0), np.full(7, 1.0)])
    bounds[0] = [-0.15, 0.15]
    return PathProblem(arm, waypoints, q0, t, bounds, 2.0)


# ---------------------------------------------------------------------------- following
@dataclass(frozen=True)
class DiffIKResult(TrackingResult):
    """What :func:`follow_diffik` did: a :class:`~ikcourse.trajectory.TrackingResult` plus limits.

    Extra attributes
    ----------------
    strategy : str
        One of :data:`STRATEGIES`.
    secondary : str or None
        The secondary objective followed in the null space.
    secondary_gain : float
    objective : numpy.ndarray or None, shape (K+1,)
        The secondary objective ``w(θ(t_k))`` along the motion.
    violation : numpy.ndarray, shape (K+1,)
        How far the farthest joint is outside its limits at each time (radians; 0 inside).
    speed_violation : numpy.ndarray, shape (K,)
        How far the fastest joint exceeds its speed limit in each step (rad/s; 0 within).
    """

    strategy: str = "qp"
    secondary: str | None = None
    secondary_gain: float = 0.0
    objective: np.ndarray | None = None
    violation: np.ndarray | None = None
    speed_violation: np.ndarray | None = None

    @property
    def within_limits(self) -> bool:
        """True if no joint ever left its limits nor exceeded its speed limit."""
        return bool(self.max_violation == 0.0 and
                    (self.speed_violation is None or not np.any(self.speed_violation > 0)))

    @property
    def max_violation(self) -> float:
        """The largest excursion of a joint outside its limits (radians)."""
        return float(self.violation.max()) if self.violation is not None and self.violation.size else 0.0


def follow_diffik(arm: Any, waypoints: ArrayLike, q0: ArrayLike, t: ArrayLike,
                  strategy: str = "qp", *, bounds: ArrayLike | None = None,
                  qdot_max: ArrayLike | None = None, damping: float = DIFFIK_DAMPING,
                  secondary: str | None = None, secondary_gain: float = 1.0,
                  avoidance_gain: float = AVOIDANCE_GAIN, task: str | None = None) -> DiffIKResult:
    """Follow waypoints with joint limits handled by ``strategy``, and an optional secondary task.

    Each step aims at the next waypoint from where the tip is, ``v_k = (x_d(t_{k+1}) − FK(θ_k)) / Δt_k``
    (as :func:`ikcourse.trajectory.follow` with ``gain=None``), and moves ``θ ← θ + θ̇ Δt``:

    * ``"ignore"``: ``θ̇ = J⁺_λ v + k_s P ∇w`` (no limits);
    * ``"clip"``: the same, the speeds clipped to ``θ̇_max`` and the new angles into the limits;
    * ``"nullspace"``: adds the joint centring gradient with gain ``avoidance_gain`` in the null
      space (nothing is clipped: violations are reported);
    * ``"qp"``: :func:`qp_rates`, the secondary task as its ``nominal`` θ̇₀ = k_s ∇w.

    Parameters
    ----------
    arm : Arm
    waypoints : array_like, shape (N+1, m)
    q0 : array_like, shape (n,)
        Within ``bounds`` (for "clip" and "qp").
    t : array_like, shape (N+1,)
        Strictly increasing times.
    strategy : {"ignore", "clip", "nullspace", "qp"}
    bounds : array_like, shape (n, 2), optional
        Joint limits; needed by "nullspace" (its centre) and what "clip"/"qp" keep.
    qdot_max : float or array_like, shape (n,), optional
        Speed limits, kept by "clip" and "qp" (reported for all).
    damping : float
        λ of the DLS law and of the QP.
    secondary : {"manipulability", "centring"} or None
        A secondary objective (:data:`OBJECTIVES`) followed in the null space.
    secondary_gain : float
        k_s >= 0 (the slider of notebook 10).
    avoidance_gain : float
        The gain of the "nullspace" strategy's joint-limit avoidance.
    task : str, optional

    Returns
    -------
    DiffIKResult
        ``law`` is ``"qp"`` for the QP strategy, else ``"dls"``.

    Examples
    --------
    The 3-link position task holding its tip still, manipulability in its null space: the tip
    error stays small while w grows.

    >>> from ikcourse import PlanarArm
    >>> arm, q0 = PlanarArm([2.0, 1.0, 1.0]), np.array([0.2, 1.2, 1.5])
    >>> t = np.linspace(0.0, 2.0, 101)
    >>> xs = np.repeat(arm.fk(q0)[None], t.size, axis=0)
    >>> r = follow_diffik(arm, xs, q0, t, "ignore", secondary="manipulability", secondary_gain=1.0)
    >>> bool(r.max_error < 1e-4), r.objective[[0, 50, -1]].round(3).tolist()
    (True, [3.438, 3.81, 3.892])
    """
    arm = require_arm(arm)
    strategy = choice(strategy, "strategy", STRATEGIES)
    if secondary is not None:
        choice(secondary, "secondary", tuple(OBJECTIVES))
    k_s = positive_float(secondary_gain, "secondary_gain", allow_zero=True)
    k_a = positive_float(avoidance_gain, "avoidance_gain", allow_zero=True)
    lam = damping_value(damping)
    xs, task, q, t, dt = path_inputs(arm, waypoints, q0, t, task)
    n = int(arm.n)
    limits = as_bounds(bounds, n)
    if strategy == "nullspace" and limits is None:
        raise ValueError("bounds are needed by strategy 'nullspace' (the centre it steers to)")
    if strategy in ("clip", "qp") and limits is not None and np.any((q < limits[0]) | (q > limits[1])):
        raise ValueError(f"q0 must lie within the joint limits bounds, got q0={q.tolist()}")
    vmax = _speed_limits(qdot_max, n)

    qs, rates = [q], []
    for k in range(dt.size):
        J = np.asarray(arm.jacobian(q, task), dtype=float)
        v = -np.asarray(arm.residual(q, xs[k + 1], task), dtype=float) / dt[k]
        grad = OBJECTIVES[secondary](arm, q, task, bounds)[1] if secondary and k_s > 0 else None
        if strategy == "qp":
            qdot = _qp_core(J, v, q, float(dt[k]), limits, vmax, lam,
                            None if grad is None else k_s * grad)
            q_new = q + qdot * dt[k]
            if limits is not None:            # rounding of q + θ̇Δt only (θ̇ is inside the box)
                q_new = np.clip(q_new, limits[0], limits[1])
        else:
            g = np.zeros(n) if grad is None else k_s * grad
            if strategy == "nullspace":
                g = g + k_a * joint_centring(q, bounds)[1]
            q_new = _advance(q, _nullspace_core(J, v, g, lam), dt[k], strategy, vmax, limits)
        rates.append((q_new - q) / dt[k])
        q = q_new
        qs.append(q)
    return _pack_follow(arm, np.array(qs), np.array(rates).reshape(-1, n), xs, t, task, strategy,
                        lam, secondary, k_s, limits, vmax, bounds)


def follow_diffik_gains(arm: Any, waypoints: ArrayLike, q0: ArrayLike, t: ArrayLike, gains: ArrayLike,
                        strategy: str = "ignore", *, secondary: str, bounds: ArrayLike | None = None,
                        qdot_max: ArrayLike | None = None, damping: float = DIFFIK_DAMPING,
                        avoidance_gain: float = AVOIDANCE_GAIN, task: str | None = None) -> list[DiffIKResult]:
    """:func:`follow_diffik` for many secondary gains at once: one run per gain, the same bits.

    The runs of a gain sweep (the k₀ slider of notebook 10) differ only in ``secondary_gain``,
    so they are stepped together: every step makes one stacked call per operation for all the
    gains (G Jacobians, G pseudoinverses, G damped solves) instead of G separate calls. Every
    row goes through the same numpy operations, on the same numbers, in the same order as in
    :func:`follow_diffik`, so each run equals ``follow_diffik(..., secondary_gain=k)`` bit for
    bit (``tests/test_diffik.py`` checks it on many gains). Strategy ``"qp"`` (one DAQP call per
    problem anyway) runs the gains one by one.

    Parameters
    ----------
    arm, waypoints, q0, t, strategy, bounds, qdot_max, damping, avoidance_gain, task
        As for :func:`follow_diffik`.
    gains : array_like, shape (G,)
        The secondary gains k_s >= 0.
    secondary : {"manipulability", "centring"}
        The secondary objective (:data:`OBJECTIVES`).

    Returns
    -------
    list of DiffIKResult
        One per gain, in the order of ``gains``.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm, q0 = PlanarArm([2.0, 1.0, 1.0]), np.array([0.2, 1.2, 1.5])
    >>> t = np.linspace(0.0, 2.0, 101)
    >>> xs = np.repeat(arm.fk(q0)[None], t.size, axis=0)
    >>> runs = follow_diffik_gains(arm, xs, q0, t, [0.0, 1.0], secondary="manipulability")
    >>> [round(float(r.objective[-1]), 3) for r in runs]          # k_s = 0 keeps w, k_s = 1 raises it
    [3.438, 3.892]
    >>> one = follow_diffik(arm, xs, q0, t, "ignore", secondary="manipulability", secondary_gain=1.0)
    >>> bool(np.array_equal(runs[1].q, one.q))
    True
    """
    arm = require_arm(arm)
    strategy = choice(strategy, "strategy", STRATEGIES)
    choice(secondary, "secondary", tuple(OBJECTIVES))
    ks = as_float_array(gains, "gains")
    if ks.ndim != 1 or np.any(ks < 0):
        raise ValueError(f"gains must be a 1-D array of secondary gains >= 0, got {np.asarray(gains).tolist()!r}")
    options = {"bounds": bounds, "qdot_max": qdot_max, "damping": damping, "secondary": secondary,
               "avoidance_gain": avoidance_gain, "task": task}
    if strategy == "qp" or ks.size < 2:
        return [follow_diffik(arm, waypoints, q0, t, strategy, secondary_gain=float(k), **options) for k in ks]
    k_a = positive_float(avoidance_gain, "avoidance_gain", allow_zero=True)
    lam = damping_value(damping)
    xs, task, q, t, dt = path_inputs(arm, waypoints, q0, t, task)
    n, G = int(arm.n), ks.size
    limits = as_bounds(bounds, n)
    if strategy == "nullspace" and limits is None:
        raise ValueError("bounds are needed by strategy 'nullspace' (the centre it steers to)")
    if strategy == "clip" and limits is not None and np.any((q < limits[0]) | (q > limits[1])):
        raise ValueError(f"q0 must lie within the joint limits bounds, got q0={q.tolist()}")
    vmax = _speed_limits(qdot_max, n)

    # the manipulability gradient's closed form and the null projector share one J⁺ per step
    shared = secondary == "manipulability" and _closed_form_gradient(arm, task)
    Q = np.repeat(q[None], G, axis=0)                     # (G, n): one row per gain
    on = ks > 0                                           # follow_diffik skips the gradient at k_s = 0
    qs, rates = [Q], []
    for k in range(dt.size):
        J = np.asarray(arm.jacobian(Q, task), dtype=float)                       # (G, m, n)
        v = -np.asarray(arm.residual(Q, xs[k + 1], task), dtype=float) / dt[k]   # (G, m)
        P = np.linalg.pinv(J) if shared else None
        g = np.zeros((G, n))
        if on.any():
            grad = (_planar_manipulability_gradient(arm, Q[on], task, J[on], P[on]) if shared
                    else OBJECTIVES[secondary](arm, Q[on], task, bounds)[1])
            g[on] = ks[on, None] * grad
        if strategy == "nullspace":
            g = g + k_a * joint_centring(Q, bounds)[1]
        Q_new = _advance(Q, _nullspace_rows(J, v, g, lam, P), dt[k], strategy, vmax, limits)
        rates.append((Q_new - Q) / dt[k])
        Q = Q_new
        qs.append(Q)
    Qs, R = np.stack(qs, axis=1), np.stack(rates, axis=1)   # (G, K+1, n), (G, K, n)
    return [_pack_follow(arm, Qs[i], R[i], xs, t, task, strategy, lam, secondary, float(ks[i]), limits, vmax,
                         bounds) for i in range(G)]


def _advance(q: np.ndarray, qdot: np.ndarray, dt: float, strategy: str, vmax: np.ndarray | None,
             limits: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
    """One explicit step ``q + θ̇ Δt`` of the non-QP strategies; ``"clip"`` first caps the rates at
    ``vmax`` and then the joints at the limits (q and θ̇ of one problem or of a row per problem)."""
    if strategy != "clip":
        return q + qdot * dt
    if vmax is not None:
        qdot = np.clip(qdot, -vmax, vmax)
    q_new = q + qdot * dt
    return q_new if limits is None else np.clip(q_new, limits[0], limits[1])


def _nullspace_rows(J: np.ndarray, v: np.ndarray, secondary: np.ndarray, lam: float,
                    P: np.ndarray | None = None) -> np.ndarray:
    """:func:`_nullspace_core` for G problems at once, row by row the same bits: J (G, m, n),
    v (G, m), secondary (G, n), optionally ``P = np.linalg.pinv(J)`` -> (G, n)."""
    qdot = damped_step(J, v, lam)
    moving = np.any(secondary, axis=-1)                    # rows whose θ̇₀ is not all zero
    if moving.any():
        N = _null_projector(J[moving], None if P is None else P[moving])
        qdot[moving] = qdot[moving] + (N @ secondary[moving][..., None])[..., 0]
    return qdot


def _pack_follow(arm, Q, rates, xs, t, task, strategy, lam, secondary, k_s, limits, vmax, bounds):
    """The :class:`DiffIKResult` of a finished motion."""
    err = np.linalg.norm(arm.residual(Q, xs, task), axis=-1)
    if limits is None:
        violation = np.zeros(Q.shape[0])
    else:
        violation = np.maximum(np.maximum(limits[0] - Q, Q - limits[1]), 0.0).max(axis=-1)
    # a speed counts as over its limit beyond the rounding of (θ_{k+1} − θ_k) / Δt
    over = np.abs(rates) - vmax * (1.0 + SPEED_SLACK) if vmax is not None else None
    speed = np.maximum(over, 0.0).max(axis=-1) if over is not None else np.zeros(rates.shape[0])
    obj = OBJECTIVES[secondary](arm, Q, task, bounds)[0] if secondary else None
    return DiffIKResult(t=t, q=Q, tip=arm.tool(Q, task), desired=xs, error=err, qdot=rates,
                        law="qp" if strategy == "qp" else "dls", damping=lam, gain=None,
                        reason="completed", strategy=strategy, secondary=secondary,
                        secondary_gain=k_s, objective=obj, violation=violation,
                        speed_violation=speed)
