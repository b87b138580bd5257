"""The heuristic IK solvers that games and animation ship: CCD and FABRIK, for planar arms.

Neither uses a Jacobian; both move the joints (CCD) or the joint positions (FABRIK) one at a
time, geometrically, and repeat. They solve the **position** task of a
:class:`~ikcourse.arm.PlanarArm` (a tip point ``(x, y)``), batched over targets with numpy,
and return the course's :class:`~ikcourse.solvers.IKResult`, so they compare like for like
with :func:`ikcourse.solve`.

``"ccd"``     Cyclic Coordinate Descent (Wang & Chen 1991). One iteration is a sweep from the
              last joint to the first: joint i turns by the angle between ``tip − p_i`` and
              ``target − p_i`` (``p_i`` its position), which puts the tip on the ray from
              ``p_i`` through the target. With joint limits each update is clamped into
              ``[lower_i, upper_i]``, so every iterate respects the limits.
``"fabrik"``  Forward And Backward Reaching IK (Aristidou & Lasenby 2011). One iteration is a
              forward pass (the tip put on the target, each joint pulled along its link towards
              the next one, back to the base) and a backward pass (the base put back at the
              origin, each joint pulled outwards). The configuration is read off the joint
              positions after the backward pass. **Joint limits** (our simplification of the
              paper's cone constraints, stated so it can be checked): in the backward pass each
              relative angle θ_i is projected into ``[lower_i, upper_i]`` (its 2π-representative
              inside them, else the one nearest the previous θ_i clipped onto its limit; see
              :func:`nearest_representative`) and the next joint placed from the projected
              angle, so every iterate respects the limits; the forward pass ignores them, so
              with limits FABRIK can stall short of a target that another method reaches.

Stopping reasons are those of :mod:`ikcourse.solvers`: ``"converged"`` (‖F‖ ≤ tol, the only
success), ``"max_iter"``, ``"stalled"`` (an iteration changed no joint by more than rounding),
``"limits"`` (with bounds: stopped with a joint on a limit) and ``"unreachable"`` (the arm's
reachability test says no configuration reaches the target: like :func:`ikcourse.solve`, the
target is not iterated and ``q`` is the configuration that gets closest).

One target on a :class:`~ikcourse.arm.PlanarArm` is iterated as a plain loop on Python floats
instead of numpy arrays of one row: the same numbers bit for bit, several times faster.

Examples
--------
>>> import numpy as np
>>> from ikcourse import PlanarArm
>>> arm = PlanarArm([2.0, 1.0, 1.0])
>>> res = ccd(arm, [[1.0, 2.0], [2.5, -1.0], [5.0, 0.0]], [0.3, 0.3, 0.3], tol=1e-9)
>>> res.success.tolist(), res.reason.tolist()
([True, True, False], ['converged', 'converged', 'unreachable'])
>>> bool(np.all(np.linalg.norm(arm.fk(res.q[:2]) - [[1.0, 2.0], [2.5, -1.0]], axis=-1) <= 1e-9))
True
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from ikcourse import seeding as _seeding
from ikcourse.arm import PlanarArm
from ikcourse._validate import as_float_array, choice, positive_float, positive_int
from ikcourse.protocol import require_arm
from ikcourse.solvers import IKResult, as_bounds, default_reachability
from ikcourse.tolerances import LIMIT_SLACK, ROUNDING, STALL_STEP

__all__ = ["HEURISTICS", "HEURISTIC_MAX_ITER", "HEURISTIC_TOL", "ccd", "fabrik", "solve_heuristic"]

#: Default tolerance of the heuristics (absolute, like ``solve``'s ``tol``): they converge
#: linearly, so the 1e-12 of Newton would cost them hundreds of sweeps.
HEURISTIC_TOL: float = 1e-9
#: Default iteration cap of the heuristics (sweeps for CCD, forward + backward passes for FABRIK).
HEURISTIC_MAX_ITER: int = 500
TWO_PI = 2.0 * np.pi


# ---------------------------------------------------------------------------- one iteration
def _ccd_sweep(arm: Any, q: np.ndarray, tgt: np.ndarray,
               limits: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
    """One CCD sweep, last joint to first, for K problems: the new q (K, n)."""
    q = q.copy()
    P = arm.joint_positions(q)                        # (K, n + 1, 2); joints below i stay put
    tip = P[:, -1].copy()
    for i in range(q.shape[1] - 1, -1, -1):
        a = tip - P[:, i]
        b = tgt - P[:, i]
        delta = np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1])
        if limits is None:
            q[:, i] += delta
        else:                                         # set the clipped angle itself (no rounding)
            clipped = np.clip(q[:, i] + delta, limits[0][i], limits[1][i])
            delta = clipped - q[:, i]
            q[:, i] = clipped
        c, s = np.cos(delta), np.sin(delta)           # the tip turns about p_i with the joint
        tip = P[:, i] + np.stack([c * a[:, 0] - s * a[:, 1], s * a[:, 0] + c * a[:, 1]], axis=-1)
    return q


def _unit(d: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Rows of ``d`` (K, 2) scaled to length 1; ``fallback`` where a row is zero."""
    norm = np.linalg.norm(d, axis=-1, keepdims=True)
    return np.where(norm > 0, d / np.where(norm > 0, norm, 1.0), fallback)


def nearest_representative(angle: np.ndarray, reference: np.ndarray, lower: ArrayLike = -np.inf,
                           upper: ArrayLike = np.inf) -> np.ndarray:
    """The angle ``angle + 2πk`` nearest ``reference``, projected into ``[lower, upper]``.

    Read off joint positions, an angle is known only modulo 2π. This picks the
    representative inside the limits if there is one (of those within a turn of
    ``reference``, the nearest), else the one nearest ``reference`` clipped onto the limit
    on its side: the joint stops at the limit it was moving towards instead of jumping to
    the other one. Free limits (±inf) give the representative nearest ``reference``.

    Examples
    --------
    >>> nearest_representative(np.array([3.0]), np.array([-3.0])).round(4).tolist()
    [-3.2832]
    >>> nearest_representative(np.array([3.0, -2.9, 0.5]), np.zeros(3), -1.0, 1.0).tolist()
    [1.0, -1.0, 0.5]
    >>> nearest_representative(np.array([3.3]), np.array([1.9]), -2.0, 2.0).tolist()   # not -2
    [2.0]
    """
    k0 = np.round((reference - angle) / TWO_PI)
    cand = angle[..., None] + TWO_PI * (k0[..., None] + np.array([0.0, -1.0, 1.0]))  # nearest first
    lo = np.asarray(lower, dtype=float)[..., None]
    hi = np.asarray(upper, dtype=float)[..., None]
    inside = (cand >= lo) & (cand <= hi)
    score = np.where(inside, np.abs(cand - reference[..., None]), np.inf)
    pick = np.where(inside.any(axis=-1), np.argmin(score, axis=-1), 0)
    best = np.take_along_axis(cand, pick[..., None], axis=-1)[..., 0]
    return np.clip(best, lower, upper)


def _fabrik_pass(arm: Any, q: np.ndarray, tgt: np.ndarray,
                 limits: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
    """One FABRIK iteration (forward, then backward) for K problems: the new q (K, n)."""
    L = arm.lengths
    n = q.shape[1]
    P = arm.joint_positions(q)
    old_dir = np.diff(P, axis=1) / L[:, None]            # (K, n, 2): each link's unit direction
    P[:, n] = tgt                                        # forward: from the tip to the base
    for i in range(n - 1, -1, -1):
        P[:, i] = P[:, i + 1] - L[i] * _unit(P[:, i + 1] - P[:, i], old_dir[:, i])
    P[:, 0] = 0.0                                        # backward: from the base to the tip
    q_new = np.empty_like(q)
    phi_prev = np.zeros(q.shape[0])
    for i in range(n):
        d = _unit(P[:, i + 1] - P[:, i], old_dir[:, i])
        rel = np.arctan2(d[:, 1], d[:, 0]) - phi_prev
        if limits is None:
            rel = nearest_representative(rel, q[:, i])
        else:
            rel = nearest_representative(rel, q[:, i], limits[0][i], limits[1][i])
        q_new[:, i] = rel
        phi_prev = phi_prev + rel
        P[:, i + 1] = P[:, i] + L[i] * np.stack([np.cos(phi_prev), np.sin(phi_prev)], axis=-1)
    return q_new


Sweep = Callable[[Any, np.ndarray, np.ndarray, "tuple[np.ndarray, np.ndarray] | None"], np.ndarray]

#: The heuristic solvers by name: ``iteration(arm, q (K, n), target (K, 2), limits) -> q``.
HEURISTICS: dict[str, Sweep] = {"ccd": _ccd_sweep, "fabrik": _fabrik_pass}


# ---------------------------------------------------------------------------- one problem, plainly
# For one target most of the batched loop's time is numpy's per-call overhead on arrays of
# one row (about 0.25 ms a CCD sweep of 3 joints, 0.5 ms a FABRIK pass). The functions below
# run the same iteration on Python floats: every elementwise operation of the batched code
# on the same numbers in the same order (Python floats round as numpy's float64 does), the
# cumulative sums summed from the first term, and every cos, sin and arctan2 computed by the
# numpy call of the batched code on arrays laid out as there (contiguous, or the strided
# columns FABRIK's arctan2 reads: numpy's SIMD loops and its strided ones may round
# differently). Used for one target on a PlanarArm (:func:`_iterate`); ``tests/test_heuristics.py``
# checks the two agree bit for bit on many problems, with and without limits.

def _positions_one(L: list[float], q: list[float]) -> tuple[list[float], list[float]]:
    """``arm.joint_positions(q)`` of one configuration (a PlanarArm): the joints' x and y, base first."""
    phi = [q[0]]
    for v in q[1:]:
        phi.append(phi[-1] + v)
    angles = np.array(phi)
    c, s = np.cos(angles).tolist(), np.sin(angles).tolist()
    x, y = [0.0, L[0] * c[0]], [0.0, L[0] * s[0]]
    for i in range(1, len(L)):
        x.append(x[-1] + L[i] * c[i])
        y.append(y[-1] + L[i] * s[i])
    return x, y


def _ccd_one(L, q, tgt, lo, hi):
    """:func:`_ccd_sweep` of one problem (lists; ``lo``/``hi`` None without limits): the new q."""
    q = list(q)
    x, y = _positions_one(L, q)
    tx, ty = x[-1], y[-1]
    for i in range(len(q) - 1, -1, -1):
        ax, ay = tx - x[i], ty - y[i]
        bx, by = tgt[0] - x[i], tgt[1] - y[i]
        delta = float(np.arctan2(np.array([ax * by - ay * bx]), np.array([ax * bx + ay * by]))[0])
        if lo is None:
            q[i] += delta
        else:
            clipped = min(max(q[i] + delta, lo[i]), hi[i])
            delta = clipped - q[i]
            q[i] = clipped
        cs = np.array([delta])
        c, s = float(np.cos(cs)[0]), float(np.sin(cs)[0])
        tx, ty = x[i] + (c * ax - s * ay), y[i] + (s * ax + c * ay)
    return q


def _unit_one(dx: float, dy: float, fx: float, fy: float) -> tuple[float, float]:
    """:func:`_unit` of one row."""
    norm = math.sqrt(dx * dx + dy * dy)
    return (dx / norm, dy / norm) if norm > 0 else (fx, fy)


def _nearest_one(angle: float, reference: float, lower: float, upper: float) -> float:
    """:func:`nearest_representative` of one angle."""
    k0 = float(round((reference - angle) / TWO_PI))
    best, best_score = None, math.inf
    for j, shift in enumerate((0.0, -1.0, 1.0)):
        cand = angle + TWO_PI * (k0 + shift)
        if lower <= cand <= upper and (best is None or abs(cand - reference) < best_score):
            best, best_score = cand, abs(cand - reference)
        if j == 0:
            first = cand
    return min(max(first if best is None else best, lower), upper)


def _fabrik_one(L, q, tgt, lo, hi):
    """:func:`_fabrik_pass` of one problem (lists; ``lo``/``hi`` None without limits): the new q."""
    n = len(q)
    x, y = _positions_one(L, q)
    old = [((x[i + 1] - x[i]) / L[i], (y[i + 1] - y[i]) / L[i]) for i in range(n)]
    x[n], y[n] = tgt[0], tgt[1]                          # forward: from the tip to the base
    for i in range(n - 1, -1, -1):
        ux, uy = _unit_one(x[i + 1] - x[i], y[i + 1] - y[i], *old[i])
        x[i], y[i] = x[i + 1] - L[i] * ux, y[i + 1] - L[i] * uy
    x[0], y[0] = 0.0, 0.0                                # backward: from the base to the tip
    q_new, phi_prev = [], 0.0
    for i in range(n):
        dx, dy = _unit_one(x[i + 1] - x[i], y[i + 1] - y[i], *old[i])
        d = np.array([[dx, dy]])                         # arctan2 on the columns, strided as there
        rel = float(np.arctan2(d[:, 1], d[:, 0])[0]) - phi_prev
        rel = _nearest_one(rel, q[i], -math.inf if lo is None else lo[i], math.inf if hi is None else hi[i])
        q_new.append(rel)
        phi_prev = phi_prev + rel
        p = np.array([phi_prev])
        x[i + 1] = x[i] + L[i] * float(np.cos(p)[0])
        y[i + 1] = y[i] + L[i] * float(np.sin(p)[0])
    return q_new


#: The one-problem versions of :data:`HEURISTICS`' iterations.
_ONE = {_ccd_sweep: _ccd_one, _fabrik_pass: _fabrik_one}


def _tip_error_one(L: list[float], q: list[float], tgt: list[float]) -> float:
    """``‖arm.residual(q, tgt, "position")‖`` of one configuration (a PlanarArm), the same bits."""
    x, y = _positions_one(L, q)
    fx, fy = x[-1] - tgt[0], y[-1] - tgt[1]
    return math.sqrt(fx * fx + fy * fy)


def _iterate_one(arm, tgt, q, sweep, tol, max_iter, limits, record, reason):
    """:func:`_iterate`'s loop for one problem (``q`` (1, n) updated in place), on Python floats."""
    step = _ONE[sweep]
    L, t, qs = arm.lengths.tolist(), tgt[0].tolist(), q[0].tolist()
    lo, hi = (None, None) if limits is None else (limits[0].tolist(), limits[1].tolist())
    err = _tip_error_one(L, qs, t)
    history, errors = [qs], [err]
    for k in range(max_iter + 1):
        if err <= tol:
            reason[0] = "converged"
            break
        if k == max_iter:
            break
        new = step(L, qs, t, lo, hi)
        change = max(abs(a - b) for a, b in zip(new, qs))
        if not change > STALL_STEP * (1.0 + max(abs(v) for v in qs)):
            reason[0] = "stalled"
            break
        qs = new
        err = _tip_error_one(L, qs, t)
        history.append(qs)
        errors.append(err)
    iterations = len(history) - 1
    q[0] = qs
    hq = [np.array([h]) for h in history] if record else None
    he = [np.array([e]) for e in errors] if record else None
    return np.array([err]), np.array([iterations]), hq, he


# ---------------------------------------------------------------------------- the solver
def start_within_limits(q0: np.ndarray, bounds: ArrayLike | None, n: int
                        ) -> tuple[np.ndarray, np.ndarray] | None:
    """``as_bounds(bounds, n)``, after checking that the start ``q0`` lies within them (ValueError)."""
    limits = as_bounds(bounds, n)
    if limits is not None and np.any((q0 < limits[0]) | (q0 > limits[1])):
        raise ValueError(f"q0 must lie within the joint limits bounds, got q0={q0.tolist()} "
                         f"for bounds={np.stack(limits, axis=-1).tolist()}")
    return limits


def batch_of(target: np.ndarray, q0: np.ndarray) -> tuple[tuple[int, ...], int]:
    """Leading shape shared by ``target`` and ``q0`` (broadcast) and its number of problems."""
    try:
        batch = np.broadcast_shapes(target.shape[:-1], q0.shape[:-1])
    except ValueError as exc:
        raise ValueError(f"target {target.shape} and q0 {q0.shape} have leading shapes that "
                         f"do not broadcast") from exc
    return batch, (int(np.prod(batch)) if batch else 1)


def solve_heuristic(arm: Any, target: ArrayLike, q0: ArrayLike, method: str = "ccd",
                    tol: float = HEURISTIC_TOL, max_iter: int = HEURISTIC_MAX_ITER, *,
                    bounds: ArrayLike | None = None, history: bool | None = None,
                    reachability: Callable | None = default_reachability) -> IKResult:
    """Solve the position task ``FK(θ) = target`` by CCD or FABRIK, for one target or a batch.

    Parameters
    ----------
    arm : PlanarArm
        A planar arm (it must answer :class:`ikcourse.protocol.Arm` and give
        ``joint_positions`` and ``lengths``).
    target : array_like, shape (2,) or B + (2,)
        Desired tip positions ``(x, y)``.
    q0 : array_like, shape (n,) or B + (n,)
        Start configuration(s), radians; broadcasts against ``target``'s leading axes.
    method : {"ccd", "fabrik"}
    tol : float
        Success means ‖F(θ)‖ ≤ tol, with ``F`` the arm's residual (the tip from FK, not the
        solver's own bookkeeping).
    max_iter : int
        Iterations: CCD sweeps, or FABRIK forward + backward passes (0: only evaluate q0).
    bounds : array_like, shape (n, 2), optional
        Joint limits ``(lower, upper)`` per joint (see :func:`ikcourse.solvers.as_bounds`);
        ``q0`` must lie inside. Both methods keep every iterate inside (see the module
        docstring for how).
    history : bool, optional
        Record the iterates; default True for one problem, False for a batch.
    reachability : callable or None
        As in :func:`ikcourse.solve`: targets farther than ``tol`` plus rounding from the
        reachable set are reported ``"unreachable"`` without iterating, ``q`` the closest
        configuration (with bounds: shifted by 2π into them; if it does not fit, the target
        is iterated from ``q0`` and still reported unreachable). None skips the screen.

    Returns
    -------
    IKResult
        ``method`` is ``"ccd"`` or ``"fabrik"``; ``attempts`` 1.

    Raises
    ------
    ValueError
        Bad input, naming the argument: a non-planar ``arm``, a target that is not a
        position, NaN or inf, mismatched shapes, ``q0`` outside ``bounds``, an unknown method.

    Examples
    --------
    >>> import numpy as np
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([1.0, 1.0, 1.0])
    >>> r = solve_heuristic(arm, [1.5, 1.0], [0.2, 0.2, 0.2], method="fabrik")
    >>> r.success, r.reason, r.history.shape[1:]
    (True, 'converged', (3,))
    >>> lim = [[-0.5, 0.5]] * 3
    >>> r = solve_heuristic(arm, [0.0, -2.5], [0.0, 0.0, 0.0], method="ccd", bounds=lim)
    >>> r.reason, bool(np.all(np.abs(r.q) <= 0.5))
    ('limits', True)
    >>> solve_heuristic(arm, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    Traceback (most recent call last):
    ...
    ValueError: target must be a tip position (x, y): CCD and FABRIK solve the position task, got shape (3,)
    """
    arm = require_arm(arm)
    if not (hasattr(arm, "joint_positions") and hasattr(arm, "lengths")):
        raise ValueError(f"arm must be a planar arm with joint_positions and lengths "
                         f"(ikcourse.PlanarArm), got {arm!r}")
    method = choice(method, "method", tuple(HEURISTICS))
    tol = positive_float(tol, "tol")
    max_iter = positive_int(max_iter, "max_iter", minimum=0)
    if history is not None and not isinstance(history, bool):
        raise ValueError(f"history must be True, False or None, got {history!r}")
    target = as_float_array(target, "target", ndim_min=1)
    if target.shape[-1] != 2:
        raise ValueError(f"target must be a tip position (x, y): CCD and FABRIK solve the "
                         f"position task, got shape {target.shape}")
    n = int(arm.n)
    q0 = as_float_array(q0, "q0", last_dim=n, ndim_min=1)
    limits = start_within_limits(q0, bounds, n)
    batch, N = batch_of(target, q0)
    tgt = np.broadcast_to(target, batch + (2,)).reshape(N, 2).copy()
    q = np.broadcast_to(q0, batch + (n,)).reshape(N, n).copy()
    record = (not batch) if history is None else history

    reason = np.full(N, "max_iter", dtype="<U11")
    done = _screen_unreachable(arm, tgt, q, tol, limits, reachability, reason)
    err, iterations, hq, he = _iterate(arm, tgt, q, HEURISTICS[method], tol, max_iter, limits,
                                       record, reason, done)
    if reachability is not None:       # iterated from q0 because the closest q broke a limit
        far = _far(arm, tgt, tol, reachability)
        reason[far & (err > tol)] = "unreachable"
    F = np.asarray(arm.residual(q, tgt, "position"), dtype=float)
    return _pack(q, err, iterations, reason, F + tgt, hq, he, batch, method, tol)


def _far(arm: Any, tgt: np.ndarray, tol: float, reachability: Callable) -> np.ndarray:
    """Mask of targets farther than ``tol`` plus rounding from the reachable set."""
    if tgt.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    slack = ROUNDING * int(arm.n) * float(arm.scale)
    answer = reachability(arm, tgt, "position", tol + slack)
    if answer is None:
        return np.zeros(tgt.shape[0], dtype=bool)
    return np.asarray(answer.gap, dtype=float) > tol + slack


def _screen_unreachable(arm, tgt, q, tol, limits, reachability, reason) -> np.ndarray:
    """Unreachable targets get the closest configuration and are not iterated (in place)."""
    done = np.zeros(tgt.shape[0], dtype=bool)
    if reachability is None or tgt.shape[0] == 0:
        return done
    far = _far(arm, tgt, tol, reachability)
    if not far.any():
        return done
    slack = ROUNDING * int(arm.n) * float(arm.scale)
    closest = np.asarray(reachability(arm, tgt[far], "position", tol + slack).closest_q, dtype=float)
    fits = np.ones(closest.shape[0], dtype=bool)
    if limits is not None:
        closest, fits = _seeding.shift_into_bounds(closest, limits[0], limits[1])
    idx = np.flatnonzero(far)[fits]
    q[idx] = closest[fits]
    reason[idx] = "unreachable"
    done[idx] = True
    return done


def _iterate(arm, tgt, q, sweep, tol, max_iter, limits, record, reason, done):
    """The loop over N problems (``q`` updated in place); finished problems are frozen."""
    N = q.shape[0]
    if N == 1 and not done[0] and sweep in _ONE and type(arm) is PlanarArm:
        err, iterations, hq, he = _iterate_one(arm, tgt, q, sweep, tol, max_iter, limits, record, reason)
        return _limits_reason(q, limits, reason, err, iterations, hq, he)
    err = np.linalg.norm(arm.residual(q, tgt, "position"), axis=-1)
    iterations = np.zeros(N, dtype=int)
    hq = [q.copy()] if record else None
    he = [err.copy()] if record else None
    active = np.flatnonzero(~done)
    for k in range(max_iter + 1):
        conv = err[active] <= tol
        reason[active[conv]] = "converged"
        active = active[~conv]
        if k == max_iter or active.size == 0:
            break
        qa = q[active]
        q_new = sweep(arm, qa, tgt[active], limits)
        moved = np.abs(q_new - qa).max(axis=-1) > STALL_STEP * (1.0 + np.abs(qa).max(axis=-1))
        reason[active[~moved]] = "stalled"
        active = active[moved]
        q[active] = q_new[moved]
        iterations[active] += 1
        err[active] = np.linalg.norm(arm.residual(q[active], tgt[active], "position"), axis=-1)
        if record:
            hq.append(q.copy())
            he.append(err.copy())
    return _limits_reason(q, limits, reason, err, iterations, hq, he)


def _limits_reason(q, limits, reason, *results):
    """A problem that stopped short with a joint on a limit: reason "limits" (in place); ``results`` back."""
    if limits is not None:
        lo, hi = limits
        at = np.any(np.isclose(q, lo, rtol=0, atol=LIMIT_SLACK) | np.isclose(q, hi, rtol=0, atol=LIMIT_SLACK),
                    axis=-1)
        reason[np.isin(reason, ("max_iter", "stalled")) & at] = "limits"
    return results


def _pack(q, err, iterations, reason, reached, hq, he, batch, method, tol) -> IKResult:
    """The :class:`IKResult`, shaped like the batch (scalars for one problem)."""
    n = q.shape[1]
    success = reason == "converged"
    if not batch:
        k = int(iterations[0])
        return IKResult(q=q[0], success=bool(success[0]), iterations=k, residual=float(err[0]),
                        reason=str(reason[0]),
                        history=None if hq is None else np.stack(hq)[:k + 1, 0],
                        errors=None if he is None else np.stack(he)[:k + 1, 0],
                        reached=reached[0], attempts=1, method=method, tol=tol, total_iterations=k)
    H = None if hq is None else np.stack(hq)
    E = None if he is None else np.stack(he)
    return IKResult(q=q.reshape(batch + (n,)), success=success.reshape(batch),
                    iterations=iterations.reshape(batch), residual=err.reshape(batch),
                    reason=reason.reshape(batch),
                    history=None if H is None else H.reshape((H.shape[0],) + batch + (n,)),
                    errors=None if E is None else E.reshape((E.shape[0],) + batch),
                    reached=reached.reshape(batch + (2,)), attempts=np.ones(batch, dtype=int),
                    method=method, tol=tol, total_iterations=iterations.reshape(batch).copy())


def ccd(arm: Any, target: ArrayLike, q0: ArrayLike, tol: float = HEURISTIC_TOL,
        max_iter: int = HEURISTIC_MAX_ITER, **kwargs: Any) -> IKResult:
    """Cyclic Coordinate Descent: :func:`solve_heuristic` with ``method="ccd"``.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> r = ccd(PlanarArm([1.0, 1.0]), [1.0, 1.0], [0.3, 0.3])
    >>> r.success, r.q.round(6).tolist() in ([0.0, 1.570796], [1.570796, -1.570796])
    (True, True)
    """
    return solve_heuristic(arm, target, q0, "ccd", tol, max_iter, **kwargs)


def fabrik(arm: Any, target: ArrayLike, q0: ArrayLike, tol: float = HEURISTIC_TOL,
           max_iter: int = HEURISTIC_MAX_ITER, **kwargs: Any) -> IKResult:
    """Forward And Backward Reaching IK: :func:`solve_heuristic` with ``method="fabrik"``.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> r = fabrik(PlanarArm([2.0, 1.0, 1.0]), [[1.0, 2.0], [0.0, 0.1]], [0.3, 0.3, 0.3])
    >>> r.success.tolist(), bool(r.residual.max() <= 1e-9)
    ([True, True], True)
    """
    return solve_heuristic(arm, target, q0, "fabrik", tol, max_iter, **kwargs)
