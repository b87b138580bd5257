"""Trajectories: time scalings, paths, joint-space interpolation and resolved-rate following.

A *trajectory* is a *path* (where the tip goes, a function of a path parameter ``s ∈ [0, 1]``)
plus a *time scaling* ``s(t)`` (how fast it goes along it). This module provides both, and
:func:`follow`, which moves an arm's tip along sampled waypoints with the velocity law of the
lecture's slide "Linear Velocities":

    ẋ = J θ̇   ⇒   θ̇ = J⁻¹ ẋ   (or J† ẋ, or the damped least-squares inverse)

cut into short steps Δθ = J⁻¹ Δx — the lecture's "linear approximation" of trajectory following.

Rate laws (:data:`RATE_LAWS`, all of the form ``law(J, xdot, ...) -> (qdot, singular)``)
----------------------------------------------------------------------------------------------
``"inverse"``  θ̇ = J⁻¹ ẋ, solved by Gauss elimination (:func:`ikcourse.solvers.newton_step`);
               square J only; flagged singular when J is (numerically) singular.
``"pinv"``     θ̇ = J† ẋ, the Moore-Penrose pseudoinverse (minimum-norm joint speeds; any m x n).
``"dls"``      θ̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ ẋ, damped least squares with the **λ² convention**
               (Buss; Nakamura-Hanafusa, Wampler): it minimises ‖J θ̇ − ẋ‖² + λ² ‖θ̇‖², so
               ‖θ̇‖ ≤ ‖ẋ‖ / (2λ) everywhere — singular or not — at the price of tracking error.

These are velocity-level laws. They differ from the position-level IK iteration of
:mod:`ikcourse.solvers`, which repeats steps at one target until it converges; here each step
goes to the *next* waypoint and is taken once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, choice, positive_float, positive_int, real_float
from ikcourse.methods import DLS_DAMPING, damped_step, damping_value, newton_step
from ikcourse.protocol import require_arm
from ikcourse.tolerances import RATE_PINV_RCOND, SINGULAR_RCOND

SCALINGS: tuple[str, ...] = ("linear", "cubic", "quintic")
LAWS: tuple[str, ...] = ("inverse", "pinv", "dls")

#: Default damping λ of the "dls" law (same units as the Jacobian's entries, i.e. length): the
#: solvers' :data:`ikcourse.methods.DLS_DAMPING`, defined once.
DEFAULT_DAMPING: float = DLS_DAMPING


class SingularJacobianError(ValueError):
    """Raised by :func:`joint_rates` when the chosen law has no answer at a singular Jacobian."""


# ---------------------------------------------------------------------------- time scaling
def time_scaling(t: ArrayLike, duration: float, kind: str = "quintic", *,
                 segments: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A rest-to-rest time scaling ``s(t)`` from 0 to 1 and its first two time derivatives.

    With ``τ = t / T``:

    * ``"linear"``  ``s = τ`` (constant speed: velocity jumps at both ends),
    * ``"cubic"``   ``s = 3τ² − 2τ³`` (zero end velocities; end accelerations ±6/T²),
    * ``"quintic"`` ``s = 10τ³ − 15τ⁴ + 6τ⁵`` (zero end velocities *and* accelerations).

    Times outside ``[0, T]`` hold still (``s = 0`` before, ``s = 1`` after, derivatives 0).
    With ``segments = k`` the time is cut into k equal slots and the scaling runs once per slot,
    each slot covering 1/k of the path: the tip comes to rest k − 1 times on the way (at the
    corners of a square with k = 4).

    Parameters
    ----------
    t : array_like, any shape
        Times (seconds).
    duration : float
        T > 0.
    kind : {"linear", "cubic", "quintic"}
    segments : int
        Number of rest-to-rest slots (≥ 1).

    Returns
    -------
    s, sdot, sddot : numpy.ndarray, shape of ``t``

    Examples
    --------
    >>> s, v, a = time_scaling([0.0, 1.0, 2.0], 2.0, "cubic")
    >>> s.tolist(), v.tolist(), a.tolist()
    ([0.0, 0.5, 1.0], [0.0, 0.75, 0.0], [1.5, 0.0, -1.5])
    >>> [round(float(x), 6) for x in time_scaling(1.0, 2.0, "quintic")]   # peak speed 15/8 / T
    [0.5, 0.9375, 0.0]
    """
    t = as_float_array(t, "t")
    T = positive_float(duration, "duration")
    choice(kind, "kind", SCALINGS)
    k = positive_int(segments, "segments")
    u = np.clip(t / T, 0.0, 1.0) * k                  # slot index + local phase
    slot = np.minimum(np.floor(u), k - 1)
    tau = u - slot
    if kind == "linear":
        s, ds, dds = tau, np.ones_like(tau), np.zeros_like(tau)
    elif kind == "cubic":
        s = tau * tau * (3 - 2 * tau)
        ds = 6 * tau * (1 - tau)
        dds = 6 - 12 * tau
    else:
        s = tau ** 3 * (10 + tau * (-15 + 6 * tau))
        ds = 30 * tau ** 2 * (1 - tau) ** 2
        dds = 60 * tau * (1 - tau) * (1 - 2 * tau)
    during = (t >= 0) & (t <= T)
    # d/dt of (slot + s(τ)) / k with dτ/dt = k / T
    s_out = (slot + s) / k
    v = np.where(during, ds / T, 0.0)
    a = np.where(during, dds * k / T ** 2, 0.0)
    return s_out, v, a


def cubic_coefficients(q0: ArrayLike, qf: ArrayLike, duration: float, v0: ArrayLike = 0.0,
                       vf: ArrayLike = 0.0) -> np.ndarray:
    """Coefficients of the cubic ``q(t) = a0 + a1 t + a2 t² + a3 t³`` with given end values and speeds.

    The four conditions q(0) = q0, q̇(0) = v0, q(T) = qf, q̇(T) = vf give::

        a0 = q0,  a1 = v0,  a2 = 3 (qf − q0) / T² − (2 v0 + vf) / T,
        a3 = −2 (qf − q0) / T³ + (v0 + vf) / T²

    Parameters
    ----------
    q0, qf, v0, vf : array_like, broadcasting shapes
    duration : float
        T > 0.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``(a0, a1, a2, a3)`` on the last axis.

    Examples
    --------
    >>> cubic_coefficients(0.0, 1.0, 2.0).tolist()
    [0.0, 0.0, 0.75, -0.25]
    """
    q0, qf = as_float_array(q0, "q0"), as_float_array(qf, "qf")
    v0, vf = as_float_array(v0, "v0"), as_float_array(vf, "vf")
    T = positive_float(duration, "duration")
    d = qf - q0
    a2 = 3 * d / T ** 2 - (2 * v0 + vf) / T
    a3 = -2 * d / T ** 3 + (v0 + vf) / T ** 2
    return np.stack(np.broadcast_arrays(q0, v0, a2, a3), axis=-1)


def quintic_coefficients(q0: ArrayLike, qf: ArrayLike, duration: float, v0: ArrayLike = 0.0,
                         vf: ArrayLike = 0.0, acc0: ArrayLike = 0.0, accf: ArrayLike = 0.0
                         ) -> np.ndarray:
    """Coefficients ``(a0..a5)`` of the quintic with given end values, speeds and accelerations.

    The six boundary conditions, solved in closed form (with ``d = qf − q0``)::

        a0 = q0,  a1 = v0,  a2 = acc0 / 2,
        a3 = (20 d − (8 vf + 12 v0) T − (3 acc0 − accf) T²) / (2 T³),
        a4 = (−30 d + (14 vf + 16 v0) T + (3 acc0 − 2 accf) T²) / (2 T⁴),
        a5 = (12 d − 6 (vf + v0) T + (accf − acc0) T²) / (2 T⁵).

    Raises ``ValueError`` naming ``duration`` when it is so short that a coefficient overflows.

    Returns
    -------
    numpy.ndarray, shape (..., 6)

    Examples
    --------
    >>> (quintic_coefficients(0.0, 1.0, 1.0) + 0.0).round(9).tolist()     # the quintic scaling
    [0.0, 0.0, 0.0, 10.0, -15.0, 6.0]
    """
    vals = [as_float_array(v, name) for v, name in
            [(q0, "q0"), (v0, "v0"), (acc0, "acc0"), (qf, "qf"), (vf, "vf"), (accf, "accf")]]
    T = positive_float(duration, "duration")
    q0, v0, a0, qf, vf, af = np.broadcast_arrays(*vals)
    d = qf - q0
    with np.errstate(all="ignore"):
        a3 = (20 * d - (8 * vf + 12 * v0) * T - (3 * a0 - af) * T ** 2) / (2 * T ** 3)
        a4 = (-30 * d + (14 * vf + 16 * v0) * T + (3 * a0 - 2 * af) * T ** 2) / (2 * T ** 4)
        a5 = (12 * d - 6 * (vf + v0) * T + (af - a0) * T ** 2) / (2 * T ** 5)
    out = np.stack([q0, v0, 0.5 * a0, a3, a4, a5], axis=-1)
    if not np.all(np.isfinite(out)):
        raise ValueError(f"duration {duration!r} is too short: the quintic's coefficients overflow")
    return out


def polynomial_eval(coefficients: ArrayLike, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Value, first and second derivative of ``Σ a_k t^k`` at times ``t``.

    Parameters
    ----------
    coefficients : array_like, shape (..., K)
        ``a0..a_{K−1}`` on the last axis (as :func:`cubic_coefficients` returns them).
    t : array_like, shape (N,) or scalar

    Returns
    -------
    q, qdot, qddot : numpy.ndarray, shape t.shape + coefficients.shape[:-1]

    Examples
    --------
    >>> q, v, a = polynomial_eval([0.0, 0.0, 0.75, -0.25], [0.0, 2.0])
    >>> q.tolist(), v.tolist(), a.tolist()
    ([0.0, 1.0], [0.0, 0.0], [1.5, -1.5])
    """
    c = as_float_array(coefficients, "coefficients", ndim_min=1)
    t = as_float_array(t, "t")
    K = c.shape[-1]
    k = np.arange(K)
    tt = t.reshape(t.shape + (1,) * (c.ndim - 1) + (1,))
    powers = tt ** k                                         # t^k
    d1 = np.where(k >= 1, k * tt ** np.maximum(k - 1, 0), 0.0)
    d2 = np.where(k >= 2, k * (k - 1) * tt ** np.maximum(k - 2, 0), 0.0)
    return (powers * c).sum(-1), (d1 * c).sum(-1), (d2 * c).sum(-1)


# ---------------------------------------------------------------------------- paths
def line_path(start: ArrayLike, end: ArrayLike, s: ArrayLike) -> np.ndarray:
    """Points of the straight segment from ``start`` to ``end``: ``p(s) = start + s (end − start)``.

    Parameters
    ----------
    start, end : array_like, shape (m,)
    s : array_like, shape (N,) or scalar
        Path parameter, 0 at ``start``, 1 at ``end``.

    Returns
    -------
    numpy.ndarray, shape s.shape + (m,)

    Examples
    --------
    >>> line_path([0.0, 1.0], [2.0, 1.0], [0.0, 0.25, 1.0]).tolist()
    [[0.0, 1.0], [0.5, 1.0], [2.0, 1.0]]
    """
    a = as_float_array(start, "start", ndim_min=1)
    b = as_float_array(end, "end", last_dim=a.shape[-1])
    s = as_float_array(s, "s")
    return a + s[..., None] * (b - a)


def circle_path(center: ArrayLike, radius: float, s: ArrayLike, start_angle: float = 0.0) -> np.ndarray:
    """Points of one counter-clockwise turn of a circle, starting at angle ``start_angle``.

    Parameters
    ----------
    center : array_like, shape (2,)
    radius : float
        > 0.
    s : array_like, any shape
        0 → 1 is one full turn.
    start_angle : float
        Radians.

    Returns
    -------
    numpy.ndarray, shape s.shape + (2,)

    Examples
    --------
    >>> circle_path([1.0, 0.0], 0.5, [0.0, 0.25]).round(6).tolist()
    [[1.5, 0.0], [1.0, 0.5]]
    """
    c = as_float_array(center, "center", last_dim=2)
    r = positive_float(radius, "radius")
    s = as_float_array(s, "s")
    a = real_float(start_angle, "start_angle") + 2 * np.pi * s
    return c + r * np.stack([np.cos(a), np.sin(a)], axis=-1)


def polyline_path(vertices: ArrayLike, s: ArrayLike, *, closed: bool = False) -> np.ndarray:
    """Points of a polyline, parametrised by the fraction ``s`` of its total length.

    Parameters
    ----------
    vertices : array_like, shape (V, m), V ≥ 2
    s : array_like, any shape, values in [0, 1]
    closed : bool
        Go back from the last vertex to the first.

    Returns
    -------
    numpy.ndarray, shape s.shape + (m,)

    Examples
    --------
    >>> polyline_path([[0.0, 0.0], [1.0, 0.0], [1.0, 3.0]], [0.0, 0.125, 0.5, 1.0]).tolist()
    [[0.0, 0.0], [0.5, 0.0], [1.0, 1.0], [1.0, 3.0]]
    """
    v = as_float_array(vertices, "vertices", ndim_min=2)
    if v.ndim != 2 or v.shape[0] < 2:
        raise ValueError(f"vertices must have shape (V, m) with V >= 2, got {v.shape}")
    if closed:
        v = np.concatenate([v, v[:1]], axis=0)
    seg = np.linalg.norm(np.diff(v, axis=0), axis=-1)
    if np.any(seg == 0):
        raise ValueError("vertices must not repeat a point (a segment of length 0)")
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = as_float_array(s, "s")
    if np.any((s < 0) | (s > 1)):
        raise ValueError("s must lie in [0, 1]")
    dist = s * cum[-1]
    i = np.clip(np.searchsorted(cum, dist, side="right") - 1, 0, len(seg) - 1)
    frac = (dist - cum[i]) / seg[i]
    return v[i] + frac[..., None] * (v[i + 1] - v[i])


def square_vertices(center: ArrayLike, side: float, angle: float = 0.0) -> np.ndarray:
    """The corners of a square (counter-clockwise, starting at the lower-right before rotation).

    Examples
    --------
    >>> square_vertices([0.0, 0.0], 2.0).tolist()
    [[1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0]]
    """
    c = as_float_array(center, "center", last_dim=2)
    h = positive_float(side, "side") / 2
    a = real_float(angle, "angle")
    corners = h * np.array([[1.0, -1.0], [1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0]])
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return c + corners @ rot.T


def square_path(center: ArrayLike, side: float, s: ArrayLike, angle: float = 0.0) -> np.ndarray:
    """Points of a closed square path (see :func:`square_vertices`); s = k/4 are the corners.

    Examples
    --------
    >>> square_path([0.0, 0.0], 2.0, [0.0, 0.125, 0.25, 1.0]).tolist()
    [[1.0, -1.0], [1.0, 0.0], [1.0, 1.0], [1.0, -1.0]]
    """
    return polyline_path(square_vertices(center, side, angle), s, closed=True)


def joint_interpolation(q0: ArrayLike, qf: ArrayLike, t: ArrayLike, duration: float,
                        kind: str = "quintic") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint-space interpolation ``q(t) = q0 + s(t) (qf − q0)``, with its speed and acceleration.

    Every joint starts and stops together; the *tip* moves on whatever curve FK makes of the
    straight line in joint space — in general not a straight line.

    Parameters
    ----------
    q0, qf : array_like, shape (n,)
    t : array_like, shape (N,)
    duration : float
    kind : {"linear", "cubic", "quintic"}

    Returns
    -------
    q, qdot, qddot : numpy.ndarray, shape (N, n)

    Examples
    --------
    >>> q, v, a = joint_interpolation([0.0, 1.0], [1.0, 0.0], [0.0, 1.0, 2.0], 2.0, "cubic")
    >>> q.tolist(), v[1].tolist()
    ([[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]], [0.75, -0.75])
    """
    a = as_float_array(q0, "q0", ndim_min=1)
    b = as_float_array(qf, "qf", last_dim=a.shape[-1])
    s, sd, sdd = time_scaling(t, duration, kind)
    d = b - a
    return a + s[..., None] * d, sd[..., None] * d, sdd[..., None] * d


def sample_times(duration: float, steps: int) -> np.ndarray:
    """``steps + 1`` equally spaced times from 0 to ``duration``.

    Examples
    --------
    >>> sample_times(1.0, 4).tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    """
    return np.linspace(0.0, positive_float(duration, "duration"), positive_int(steps, "steps") + 1)


# ---------------------------------------------------------------------------- rate laws
def _check_jx(J: ArrayLike, xdot: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    J = as_float_array(J, "J", ndim_min=2)
    if 0 in J.shape[-2:]:
        raise ValueError(f"J must have at least one row and one column, got shape {J.shape}")
    xdot = as_float_array(xdot, "xdot", last_dim=J.shape[-2])
    try:
        shape = np.broadcast_shapes(J.shape[:-2], xdot.shape[:-1])
    except ValueError as exc:
        raise ValueError(f"J {J.shape} and xdot {xdot.shape} have leading shapes that do not "
                         "broadcast") from exc
    return np.broadcast_to(J, shape + J.shape[-2:]), np.broadcast_to(xdot, shape + xdot.shape[-1:])


def rate_inverse(J: ArrayLike, xdot: ArrayLike, *, rcond: float = SINGULAR_RCOND
                 ) -> tuple[np.ndarray, np.ndarray]:
    """θ̇ = J⁻¹ ẋ by Gauss elimination (never forming J⁻¹); square J only.

    Uses :func:`ikcourse.solvers.newton_step`, so "singular" means exactly what it means for
    Newton-Raphson (a zero pivot, or ``rcond(J) ≲ rcond``). Singular problems get θ̇ = 0.

    Parameters
    ----------
    J : array_like, shape (..., n, n)
    xdot : array_like, shape (..., n)

    Returns
    -------
    qdot : numpy.ndarray, shape (..., n)
    singular : numpy.ndarray of bool, shape (...)

    Examples
    --------
    >>> qd, sing = rate_inverse([[[2.0, 0.0], [0.0, 4.0]], [[1.0, 2.0], [2.0, 4.0]]], [1.0, 1.0])
    >>> qd.tolist(), sing.tolist()
    ([[0.5, 0.25], [0.0, 0.0]], [False, True])
    """
    J, xdot = _check_jx(J, xdot)
    if J.shape[-1] != J.shape[-2]:
        raise ValueError(f"law 'inverse' needs a square Jacobian, got J of shape {J.shape[-2:]}: "
                         "use 'pinv' or 'dls' for a redundant arm")
    lead = J.shape[:-2]
    n = J.shape[-1]
    h, singular = newton_step(J.reshape(-1, n, n), xdot.reshape(-1, n), {}, {"rcond": rcond})
    return h.reshape(lead + (n,)), singular.reshape(lead)


def rate_pinv(J: ArrayLike, xdot: ArrayLike, *, rcond: float = RATE_PINV_RCOND) -> tuple[np.ndarray, np.ndarray]:
    """θ̇ = J† ẋ, the minimum-norm least-squares joint speeds (Moore-Penrose pseudoinverse).

    Singular values below ``rcond · σ_max`` are treated as zero (``np.linalg.pinv``); a
    problem is flagged singular when that happens (J lost rank: some ẋ are impossible, and
    the ones kept can need huge speeds just before it happens).

    Returns
    -------
    qdot : numpy.ndarray, shape (..., n)
    singular : numpy.ndarray of bool, shape (...)

    Examples
    --------
    >>> qd, sing = rate_pinv([[1.0, 1.0]], [2.0])      # 1 task row, 2 joints: share the work
    >>> qd.round(12).tolist(), bool(sing)
    ([1.0, 1.0], False)
    """
    J, xdot = _check_jx(J, xdot)
    rcond = positive_float(rcond, "rcond")
    sv = np.linalg.svd(J, compute_uv=False)
    singular = sv[..., -1] <= rcond * sv[..., 0]        # rank lost (a zero J included)
    qdot = (np.linalg.pinv(J, rcond=rcond) @ xdot[..., None])[..., 0]
    return qdot, np.asarray(singular)


def rate_dls(J: ArrayLike, xdot: ArrayLike, *, damping: float = DEFAULT_DAMPING
             ) -> tuple[np.ndarray, np.ndarray]:
    """Damped least squares: θ̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ ẋ (λ² convention, as in Buss's notes).

    It is the θ̇ minimising ‖J θ̇ − ẋ‖² + λ² ‖θ̇‖². In the SVD ``J = Σ σ_i u_i v_iᵀ``, each
    direction is scaled by ``σ_i / (σ_i² + λ²)`` instead of ``1/σ_i``, which is at most
    ``1/(2λ)``: the joint speeds stay bounded, ‖θ̇‖ ≤ ‖ẋ‖/(2λ), even at a singularity.
    ``J Jᵀ + λ² I`` is symmetric positive definite for λ > 0, so the solve never fails.

    Parameters
    ----------
    J : array_like, shape (..., m, n)
    xdot : array_like, shape (..., m)
    damping : float
        λ > 0 (the unit of J's entries: a length for a position task).

    Returns
    -------
    qdot : numpy.ndarray, shape (..., n)
    singular : numpy.ndarray of bool, shape (...)
        Always False (DLS has an answer everywhere).

    Examples
    --------
    >>> J = [[0.0, 0.0], [2.0, 1.0]]                     # the stretched 2-link arm: rank 1
    >>> qd, sing = rate_dls(J, [1.0, 0.0], damping=0.1)    # ask for the impossible direction
    >>> qd.tolist(), bool(sing)
    ([0.0, 0.0], False)
    """
    J, xdot = _check_jx(J, xdot)
    lam = damping_value(damping)
    lead, (m, n) = J.shape[:-2], J.shape[-2:]
    qdot = damped_step(J.reshape(-1, m, n), xdot.reshape(-1, m), lam)   # the solvers' DLS step
    return qdot.reshape(lead + (n,)), np.zeros(lead, dtype=bool)


#: The velocity-level laws by name; each is ``law(J, xdot, **options) -> (qdot, singular)``.
RATE_LAWS: dict[str, Callable[..., tuple[np.ndarray, np.ndarray]]] = {
    "inverse": rate_inverse, "pinv": rate_pinv, "dls": rate_dls}


def _law_options(law: str, damping: float | None) -> dict:
    if law == "dls":
        return {"damping": DEFAULT_DAMPING if damping is None else damping}
    if damping is not None:
        raise ValueError(f"damping is only used by law 'dls', got law={law!r} with damping={damping!r}")
    return {}


def joint_rates(J: ArrayLike, xdot: ArrayLike, law: str = "dls", *,
                damping: float | None = None) -> np.ndarray:
    """Joint speeds θ̇ for tip velocities ẋ under a rate law; raises at a singularity.

    Parameters
    ----------
    J : array_like, shape (..., m, n)
    xdot : array_like, shape (..., m)
    law : {"inverse", "pinv", "dls"}
    damping : float, optional
        λ of ``"dls"`` (default :data:`DEFAULT_DAMPING`); an error for the other laws.

    Returns
    -------
    numpy.ndarray, shape (..., n)

    Raises
    ------
    SingularJacobianError
        (a ``ValueError``) when ``law`` is "inverse" or "pinv" and some J is singular.

    Examples
    --------
    >>> joint_rates([[1.0, 0.0], [0.0, 2.0]], [1.0, 1.0], "inverse").tolist()
    [1.0, 0.5]
    >>> try:
    ...     joint_rates([[0.0, 0.0], [2.0, 1.0]], [1.0, 0.0], "inverse")
    ... except ValueError as e:
    ...     print(type(e).__name__)
    SingularJacobianError
    """
    choice(law, "law", LAWS)
    qdot, singular = RATE_LAWS[law](J, xdot, **_law_options(law, damping))
    if np.any(singular):
        raise SingularJacobianError(
            f"law {law!r}: the Jacobian is singular at {int(np.count_nonzero(singular))} of "
            f"{singular.size} configuration(s); no finite joint speed gives every tip velocity. "
            "Use law='dls' (bounded speeds, some tracking error) or move away from the singularity.")
    return qdot


# ---------------------------------------------------------------------------- following
@dataclass(frozen=True)
class TrackingResult:
    """What :func:`follow` did.

    Attributes
    ----------
    t : numpy.ndarray, shape (K+1,)
        Times of the configurations actually reached (K ≤ N steps taken).
    q : numpy.ndarray, shape (K+1, n)
        Joint angles θ(t_k).
    tip : numpy.ndarray, shape (K+1, m)
        FK(θ(t_k)) in the task's coordinates (``arm.tool``) — the path the tip really took.
    desired : numpy.ndarray, shape (K+1, m) or (K+1, 4, 4)
        The waypoints x_d(t_k), as given.
    error : numpy.ndarray, shape (K+1,)
        Tracking error ‖tip − desired‖.
    qdot : numpy.ndarray, shape (K, n)
        Joint speeds of each step, Δθ_k / Δt_k.
    law : str
    damping : float or None
    gain : float or None
        The feedback gain used (None: every step aims at the next waypoint from where the tip is).
    reason : str
        ``"completed"``, or ``"singular"`` (law "inverse"/"pinv" met a singular Jacobian and
        stopped there rather than returning a made-up step).
    """

    t: np.ndarray
    q: np.ndarray
    tip: np.ndarray
    desired: np.ndarray
    error: np.ndarray
    qdot: np.ndarray
    law: str
    damping: float | None
    gain: float | None
    reason: str

    @property
    def completed(self) -> bool:
        """True if every step was taken."""
        return self.reason == "completed"

    @property
    def max_error(self) -> float:
        """Largest tracking error over the waypoints reached."""
        return float(self.error.max())

    @property
    def joint_speed(self) -> np.ndarray:
        """Largest |θ̇_i| over the joints at each step, shape (K,)."""
        return np.abs(self.qdot).max(axis=-1) if self.qdot.size else np.zeros(0)

    @property
    def max_joint_speed(self) -> float:
        """Largest |θ̇_i| of the whole motion (rad/s)."""
        return float(self.joint_speed.max()) if self.qdot.size else 0.0

    @property
    def message(self) -> str:
        """One sentence: what happened.

        Examples
        --------
        >>> from ikcourse import PlanarArm
        >>> arm = PlanarArm([1.0, 1.0])
        >>> xs = line_path([1.2, 0.5], [1.2, -0.5], np.linspace(0, 1, 11))
        >>> res = follow(arm, xs, [0.9, -1.4], np.linspace(0, 1, 11), law="dls", damping=0.1)
        >>> res.message[:35]
        "completed 10 steps with law 'dls': "
        """
        steps = self.qdot.shape[0]
        head = (f"completed {steps} steps" if self.completed else
                f"singular: stopped after {steps} steps at t = {self.t[-1]:.4g}, tip "
                f"({', '.join(f'{v:.4f}' for v in self.tip[-1])}); law {self.law!r} has no step there")
        if not self.completed:
            return head
        return (f"{head} with law {self.law!r}: max tracking error {self.max_error:.2e}, "
                f"max joint speed {self.max_joint_speed:.3g} rad/s")


def path_inputs(arm: Any, waypoints: ArrayLike, q0: ArrayLike, t: ArrayLike, task: str | None,
                poses: bool = False) -> tuple[np.ndarray, str, np.ndarray, np.ndarray, np.ndarray]:
    """Checked inputs of a path follower: ``(waypoints, task, q0, t, dt)``.

    ``waypoints`` has shape (N+1, m) with N >= 1 (or (N+1, 4, 4) poses when ``poses``), ``q0``
    shape (n,), ``t`` shape (N+1,) and strictly increasing; ``dt = diff(t)``. Bad input raises
    ValueError naming the argument.

    >>> from ikcourse import PlanarArm
    >>> path_inputs(PlanarArm([1.0, 1.0]), [[1.0, 0.5], [1.0, 0.4]], [0.1, 0.2], [0.0, 0.0], None)
    Traceback (most recent call last):
    ...
    ValueError: t must be strictly increasing
    """
    xs = as_float_array(waypoints, "waypoints", ndim_min=2)
    if xs.shape[0] < 2:
        raise ValueError(f"waypoints must have shape (N+1, ...) with N >= 1, got {xs.shape}")
    task = arm.resolve_task(xs[0], task)
    if xs.ndim != 2 and not (poses and xs.ndim == 3 and xs.shape[1:] == (4, 4)):
        shapes = "(N+1, m) (or (N+1, 4, 4) poses)" if poses else "(N+1, m)"
        raise ValueError(f"waypoints must have shape {shapes}, got {xs.shape}")
    n = int(arm.n)
    q = as_float_array(q0, "q0", last_dim=n)
    if q.ndim != 1:
        raise ValueError(f"q0 must have shape ({n},), got {q.shape}")
    t = as_float_array(t, "t")
    if t.shape != (xs.shape[0],):
        raise ValueError(f"t must have shape ({xs.shape[0]},) like the waypoints, got {t.shape}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError("t must be strictly increasing")
    return xs, task, q, t, dt


def follow(arm: Any, waypoints: ArrayLike, q0: ArrayLike, t: ArrayLike, law: str = "dls", *,
           damping: float | None = None, gain: float | None = None, task: str | None = None
           ) -> TrackingResult:
    """Move the tip along waypoints by resolved-rate steps: Δθ_k = law(J(θ_k), Δx_k).

    This is the lecture's "linear approximation" of trajectory following: the path is cut
    into short segments and each is covered by *one* Jacobian step,

    * ``gain=None`` (default) Δx_k = x_d(t_{k+1}) − FK(θ_k): aim at the next waypoint from where
      the tip really is (one Newton step per waypoint; errors do not pile up, they are O(Δs²)),
    * ``gain=0``  Δx_k = x_d(t_{k+1}) − x_d(t_k): integrate θ̇ = J⁻¹ ẋ_d open-loop
      (explicit Euler; errors pile up, O(Δs) at the end),
    * ``gain=K > 0``  Δx_k = x_d(t_{k+1}) ⊖ x_d(t_k) + K Δt_k (x_d(t_k) ⊖ FK(θ_k)): the resolved-rate
      *controller* θ̇ = law(J, ẋ_d + K e), which pulls a lagging tip back at rate K (1/s)
      without demanding the whole error back in one step.

    Parameters
    ----------
    arm : Arm
        Any arm answering :class:`ikcourse.protocol.Arm` (``PlanarArm``, ``SpatialArm``).
    waypoints : array_like, shape (N+1, m) or (N+1, 4, 4)
        Desired tool positions or poses at the times ``t``, as the arm's targets: (x, y) or
        (x, y, φ) for a PlanarArm; a point, a pose vector or a 4 x 4 pose for a SpatialArm.
    q0 : array_like, shape (n,)
        Start configuration (usually from IK of ``waypoints[0]``).
    t : array_like, shape (N+1,)
        Strictly increasing times.
    law : {"inverse", "pinv", "dls"}
    damping : float, optional
        λ for ``"dls"``.
    gain : float or None
        Feedback gain K (1/s), see above.
    task : str, optional
        Inferred from ``waypoints`` (2 columns → position, 3 → pose).

    Differences of waypoints (``⊖``) are the arm's :meth:`displacement` (angles wrapped; for
    spatial poses the rotation vector of ``R_{k+1} R_kᵀ``), errors its :meth:`residual`.

    Returns
    -------
    TrackingResult
        Stopped early with ``reason="singular"`` when "inverse"/"pinv" meets a singular J.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> from ikcourse.geometric import two_link_ik
    >>> arm = PlanarArm([1.0, 1.0])
    >>> t = np.linspace(0.0, 1.0, 201)
    >>> xs = line_path([1.2, 0.5], [1.2, -0.5], time_scaling(t, 1.0)[0])
    >>> q0 = two_link_ik(1.0, 1.0, xs[0])[0]                  # start on the path
    >>> res = follow(arm, xs, q0, t, law="inverse")
    >>> res.reason, res.q.shape, bool(res.max_error < 1e-4)
    ('completed', (201, 2), True)
    """
    arm = require_arm(arm)
    choice(law, "law", LAWS)
    opts = _law_options(law, damping)
    K_gain = None if gain is None else positive_float(gain, "gain", allow_zero=True)
    xs, task, q, t, dt = path_inputs(arm, waypoints, q0, t, task, poses=True)
    m = int(arm.task_dim(task))
    if law == "inverse" and arm.n != m:
        raise ValueError(f"law 'inverse' needs a square Jacobian: the arm has {arm.n} joints for "
                         f"{m} task coordinates; use law='pinv' or 'dls'")

    qs, rates = [q], []
    reason = "completed"
    for k in range(len(dt)):
        if K_gain is None:
            dx = -arm.residual(q, xs[k + 1], task)               # x_d(k+1) − FK(θ_k), angle wrapped
        else:
            dx = (arm.displacement(xs[k], xs[k + 1], task)
                  - K_gain * dt[k] * arm.residual(q, xs[k], task))
        step, singular = RATE_LAWS[law](arm.jacobian(q, task), dx, **opts)
        if bool(singular) or not np.all(np.isfinite(step)):
            reason = "singular"
            break
        q = q + step
        qs.append(q)
        rates.append(step / dt[k])
    Q = np.array(qs)
    K = len(qs)
    tip = arm.tool(Q, task)
    desired = xs[:K]
    err = np.linalg.norm(arm.residual(Q, desired, task), axis=-1)
    return TrackingResult(t=t[:K], q=Q, tip=tip, desired=desired, error=err,
                          qdot=np.array(rates).reshape(K - 1, arm.n), law=law,
                          damping=opts.get("damping"), gain=K_gain, reason=reason)
