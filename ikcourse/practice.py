"""IK in practice (notebook 10): every solver under one call, and the shoot-out that compares them.

:func:`solve_with` calls any of the course's iterative solvers by name and returns an
:class:`~ikcourse.solvers.IKResult`:

* the step rules of :func:`ikcourse.solve` (``"newton"``, ``"transpose"``, ``"pinv"``,
  ``"dls"``, ``"lm"``, see :mod:`ikcourse.methods`),
* the heuristics of games and animation, ``"ccd"`` and ``"fabrik"``
  (:mod:`ikcourse.heuristics`),
* ``"least_squares"``: ``scipy.optimize.least_squares``, the ecosystem's general tool
  (trust-region reflective, ``method="trf"``, with bounds): :func:`least_squares_ik`,

so a notebook compares them like for like: the same targets, start, tolerance, iteration
cap and joint limits, and the same result fields. :func:`shootout` runs that comparison
(success rate, iterations, µs per target, joint-path smoothness along a path, joint limits)
and returns one :class:`ShootoutRow` per solver; ``benchmarks/bench_practice.py`` prints it
for 10⁴ targets, notebook 10 for a smaller sample.

Examples
--------
>>> import numpy as np
>>> from ikcourse import PlanarArm
>>> arm = PlanarArm([2.0, 1.0, 1.0])
>>> for name in ("lm", "ccd", "fabrik", "least_squares"):
...     r = solve_with(arm, [1.0, 2.0], [0.3, 0.3, 0.3], name, tol=1e-9)
...     print(name, r.success, r.reason)
lm True converged
ccd True converged
fabrik True converged
least_squares True converged
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from ikcourse import seeding as _seeding
from ikcourse._validate import as_float_array, choice, positive_float, positive_int
from ikcourse.heuristics import (HEURISTIC_MAX_ITER, HEURISTICS, batch_of, solve_heuristic,
                                 start_within_limits)
from ikcourse.methods import METHODS
from ikcourse.protocol import require_arm
from ikcourse.solvers import IKResult, as_bounds, default_reachability, solve
from ikcourse.tolerances import EPS, LIMIT_SLACK, ROUNDING

__all__ = ["SHOOTOUT_METHODS", "SOLVER_NAMES", "ShootoutRow", "circle_waypoints", "least_squares_ik",
           "path_smoothness", "qp_step_timing", "reachable_targets", "shootout", "solve_with",
           "solver_names"]

#: The solvers :func:`shootout` compares by default ("pinv" is Newton's step for a redundant
#: arm: the minimum-norm solution of J h = F).
SHOOTOUT_METHODS: tuple[str, ...] = ("ccd", "fabrik", "pinv", "dls", "lm", "least_squares")


def solver_names() -> tuple[str, ...]:
    """Every name :func:`solve_with` accepts (the registry of :func:`ikcourse.solve` as it is now).

    Examples
    --------
    >>> solver_names()
    ('dls', 'lm', 'newton', 'pinv', 'transpose', 'ccd', 'fabrik', 'least_squares')
    """
    return tuple(sorted(METHODS)) + tuple(HEURISTICS) + ("least_squares",)


#: The names :func:`solve_with` accepted when the package was imported (see :func:`solver_names`).
SOLVER_NAMES: tuple[str, ...] = solver_names()


def solve_with(arm: Any, target: ArrayLike, q0: ArrayLike, method: str = "lm",
               tol: float = 1e-9, max_iter: int | None = None, *,
               bounds: ArrayLike | None = None, history: bool | None = None,
               **options: Any) -> IKResult:
    """Solve IK with the solver called ``method``: one interface for every solver of the course.

    Parameters
    ----------
    arm : Arm
        The heuristics need a :class:`~ikcourse.arm.PlanarArm` and a position target.
    target, q0 : array_like
        As in :func:`ikcourse.solve` (batches broadcast).
    method : str
        One of :func:`solver_names`.
    tol : float
        Success means ‖F(θ)‖ ≤ tol (default 1e-9, reachable by every solver here).
    max_iter : int, optional
        Default: 50 for the step rules of :func:`ikcourse.solve` (its default) and
        :data:`ikcourse.heuristics.HEURISTIC_MAX_ITER` for CCD and FABRIK.
    bounds : array_like, shape (n, 2), optional
        Joint limits; every solver here keeps its iterates inside them.
    history : bool, optional
    **options
        Passed to :func:`ikcourse.solve` (``damping``, ``restarts``, ...); the heuristics
        and ``"least_squares"`` accept only ``reachability`` (and ``task``, least squares).

    Returns
    -------
    IKResult

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> solve_with(PlanarArm([1.0, 1.0]), [1.0, 1.0], [0.3, 0.3], "simplex")
    Traceback (most recent call last):
    ...
    ValueError: method must be one of 'dls', 'lm', 'newton', 'pinv', 'transpose', 'ccd', 'fabrik', 'least_squares'; got 'simplex'
    """
    method = choice(method, "method", solver_names())
    if method == "least_squares":
        unknown = sorted(set(options) - {"reachability", "task"})
        if unknown:
            raise ValueError(f"method='least_squares' has no option(s) {', '.join(map(repr, unknown))}; "
                             "it accepts 'reachability', 'task'")
        cap = 50 if max_iter is None else max_iter
        return least_squares_ik(arm, target, q0, tol, cap, bounds=bounds, history=history, **options)
    if method in HEURISTICS:
        unknown = sorted(set(options) - {"reachability"})
        if unknown:
            raise ValueError(f"method={method!r} has no option(s) {', '.join(map(repr, unknown))}; "
                             "it accepts 'reachability'")
        cap = HEURISTIC_MAX_ITER if max_iter is None else max_iter
        return solve_heuristic(arm, target, q0, method, tol, cap, bounds=bounds, history=history,
                               **options)
    cap = 50 if max_iter is None else max_iter
    return solve(arm, target, q0, method, tol=tol, max_iter=cap, bounds=bounds, history=history,
                 **options)


# ---------------------------------------------------------------------------- scipy
def least_squares_ik(arm: Any, target: ArrayLike, q0: ArrayLike, tol: float = 1e-9,
                     max_iter: int = 50, *, bounds: ArrayLike | None = None,
                     task: str | None = None, history: bool | None = None,
                     reachability: Callable | None = default_reachability) -> IKResult:
    """IK by ``scipy.optimize.least_squares`` (trust-region reflective, with bounds), as an IKResult.

    Minimises ½‖F(θ)‖² with the arm's residual and analytic Jacobian, ``method="trf"``, the
    joint limits as its bounds (trf keeps every iterate strictly feasible). scipy has no
    absolute residual tolerance, so a callback stops it once ‖F‖ ≤ ``tol`` (the course's
    success test); its own tests (``ftol``, ``xtol``, ``gtol``) are set to machine epsilon.
    One problem at a time (scipy is not batched): a batch is a Python loop.

    Stopping reasons: ``"converged"``; ``"max_iter"``; ``"singular"`` (scipy's gradient test:
    ``JᵀF`` vanished with ‖F‖ > tol, the course's meaning of singular); ``"stalled"`` (its
    step or cost test); ``"limits"`` (with bounds, stopped with a joint on a limit);
    ``"unreachable"`` (the arm's reachability screen, as in :func:`ikcourse.solve`: not
    iterated, ``q`` the closest configuration).

    Parameters
    ----------
    arm : Arm
    target : array_like, shape (m,) or (N, m)
    q0 : array_like, shape (n,) or (N, n)
    tol : float
    max_iter : int
        Iterations of trf (each evaluates one Jacobian); 0 only evaluates q0.
    bounds : array_like, shape (n, 2), optional
        ``q0`` must lie inside.
    task : str, optional
    history : bool, optional
        Record the iterates (default: for one problem).
    reachability : callable or None

    Returns
    -------
    IKResult
        ``method="least_squares"``, ``iterations`` the trf iterations.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> r = least_squares_ik(arm, [[1.0, 2.0], [5.0, 0.0]], [0.3, 0.3, 0.3])
    >>> r.success.tolist(), r.reason.tolist(), bool(r.residual[0] <= 1e-9)
    ([True, False], ['converged', 'unreachable'], True)
    >>> r = least_squares_ik(arm, [0.0, -3.5], [0.0, 0.0, 0.0], bounds=[[-0.5, 0.5]] * 3)
    >>> r.reason, bool(np.all(np.abs(r.q) <= 0.5))
    ('limits', True)
    """
    from scipy.optimize import least_squares   # lazily: keeps `import ikcourse` light

    arm = require_arm(arm)
    tol = positive_float(tol, "tol")
    max_iter = positive_int(max_iter, "max_iter", minimum=0)
    if history is not None and not isinstance(history, bool):
        raise ValueError(f"history must be True, False or None, got {history!r}")
    target = as_float_array(target, "target", ndim_min=1)
    task = arm.resolve_task(target, task)
    n, m = int(arm.n), int(arm.task_dim(task))
    q0 = as_float_array(q0, "q0", last_dim=n, ndim_min=1)
    limits = start_within_limits(q0, bounds, n)
    if target.ndim > 2 or q0.ndim > 2:
        raise ValueError(f"target and q0 must be one problem or a batch (N, ...), got shapes "
                         f"{target.shape} and {q0.shape}")
    batch, N = batch_of(target, q0)
    tgt = np.broadcast_to(target, batch + (m,)).reshape(N, m)
    Q = np.broadcast_to(q0, batch + (n,)).reshape(N, n).copy()
    record = (not batch) if history is None else history
    reason = np.full(N, "max_iter", dtype="<U11")
    iterations = np.zeros(N, dtype=int)
    done, far = _screen(arm, tgt, Q, task, tol, limits, reachability, reason)
    lo, hi = limits if limits is not None else (np.full(n, -np.inf), np.full(n, np.inf))
    hist = []
    for k in range(N):
        if done[k]:
            hist.append([Q[k].copy()])
            continue
        Q[k], iterations[k], reason[k], h = _one_least_squares(least_squares, arm, tgt[k], Q[k], task,
                                                               tol, max_iter, lo, hi, record)
        hist.append(h)
    F = np.asarray(arm.residual(Q, tgt, task), dtype=float)
    err = np.linalg.norm(F, axis=-1)
    reason[(err <= tol) & ~far] = "converged"
    reason[(err > tol) & (reason == "converged")] = "max_iter"     # never a false success
    reason[far & (err > tol)] = "unreachable"     # iterated because the closest q broke a limit
    if limits is not None:
        at = np.any(np.isclose(Q, lo, rtol=0, atol=LIMIT_SLACK) | np.isclose(Q, hi, rtol=0, atol=LIMIT_SLACK), -1)
        reason[np.isin(reason, ("max_iter", "stalled", "singular")) & at] = "limits"
    return _pack_ls(Q, err, iterations, reason, tgt + F, hist if record else None, arm, tgt, task,
                    batch, tol)


def _screen(arm, tgt, Q, task, tol, limits, reachability, reason) -> tuple[np.ndarray, np.ndarray]:
    """Unreachable targets get the closest configuration and are not iterated (in place).

    Returns ``(done, far)``: not to iterate, and unreachable (a far target whose closest
    configuration breaks a limit is iterated from q0, and still unreachable)."""
    done = np.zeros(tgt.shape[0], dtype=bool)
    if reachability is None or tgt.shape[0] == 0:
        return done, done.copy()
    slack = ROUNDING * int(arm.n) * float(arm.scale)
    answer = reachability(arm, tgt, task, tol + slack)
    if answer is None:
        return done, done.copy()
    far = np.asarray(answer.gap, dtype=float) > tol + slack
    if not far.any():
        return done, far
    closest = np.asarray(answer.closest_q, dtype=float)[far]
    fits = np.ones(closest.shape[0], dtype=bool)
    if limits is not None:
        closest, fits = _seeding.shift_into_bounds(closest, limits[0], limits[1])
    idx = np.flatnonzero(far)
    Q[idx[fits]] = closest[fits]
    reason[idx] = "unreachable"
    done[idx[fits]] = True
    return done, far


class _Reached(Exception):
    """Raised inside scipy's callback: the residual is within tol."""


def _one_least_squares(least_squares, arm, tgt, q, task, tol, max_iter, lo, hi, record):
    """One problem: (q, iterations, reason, history)."""
    hist = [q.copy()]
    err0 = float(np.linalg.norm(arm.residual(q, tgt, task)))
    if err0 <= tol or max_iter == 0:
        return q, 0, "converged" if err0 <= tol else "max_iter", hist
    if np.any(q <= lo) or np.any(q >= hi):     # trf wants a strictly feasible start
        span = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
        q = np.clip(q, lo + 1e-10 * span, hi - 1e-10 * span)
    count = [0]

    def callback(intermediate_result):
        count[0] += 1
        if record:
            hist.append(np.array(intermediate_result.x, dtype=float))
        if 2.0 * intermediate_result.cost <= tol * tol or count[0] >= max_iter:
            raise StopIteration

    sol = least_squares(lambda x: arm.residual(x, tgt, task), q, jac=lambda x: arm.jacobian(x, task),
                        bounds=(lo, hi), method="trf", ftol=EPS, xtol=EPS, gtol=EPS,
                        max_nfev=max(10 * max_iter, 100), callback=callback)
    status = int(sol.status)
    reason = {1: "singular", 2: "stalled", 3: "stalled", 4: "stalled"}.get(status, "max_iter")
    x = np.clip(np.asarray(sol.x, dtype=float), lo, hi)
    return x, count[0], reason, hist


def _pack_ls(Q, err, iterations, reason, reached, hist, arm, tgt, task, batch, tol) -> IKResult:
    """The :class:`IKResult` of :func:`least_squares_ik`."""
    n = Q.shape[1]
    success = reason == "converged"
    H = E = None
    if hist is not None:
        length = max(len(h) for h in hist) if hist else 1
        H = np.stack([np.stack(h + [h[-1]] * (length - len(h))) for h in hist], axis=1) if hist \
            else np.zeros((1, 0, n))
        E = np.linalg.norm(arm.residual(H, tgt[None], task), axis=-1)
    if not batch:
        k = int(iterations[0])
        return IKResult(q=Q[0], success=bool(success[0]), iterations=k, residual=float(err[0]),
                        reason=str(reason[0]), history=None if H is None else H[:, 0],
                        errors=None if E is None else E[:, 0], reached=reached[0], attempts=1,
                        method="least_squares", tol=tol, total_iterations=k)
    return IKResult(q=Q.reshape(batch + (n,)), success=success.reshape(batch),
                    iterations=iterations.reshape(batch), residual=err.reshape(batch),
                    reason=reason.reshape(batch),
                    history=None if H is None else H.reshape((H.shape[0],) + batch + (n,)),
                    errors=None if E is None else E.reshape((E.shape[0],) + batch),
                    reached=reached.reshape(batch + reached.shape[-1:]),
                    attempts=np.ones(batch, dtype=int), method="least_squares", tol=tol,
                    total_iterations=iterations.reshape(batch).copy())


# ---------------------------------------------------------------------------- the shoot-out
def reachable_targets(arm: Any, count: int, seed: int = 0, bounds: ArrayLike | None = None
                      ) -> np.ndarray:
    """``count`` tip positions ``FK(θ)``, θ uniform in ``bounds`` (default [−π, π) per joint).

    Every target is reachable — within the limits, when ``bounds`` are given.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> T = reachable_targets(PlanarArm([2.0, 1.0, 1.0]), 5, seed=1)
    >>> T.shape, bool(np.all(np.linalg.norm(T, axis=-1) <= 4.0))
    ((5, 2), True)
    """
    arm = require_arm(arm)
    n = int(arm.n)
    limits = as_bounds(bounds, n)
    count = positive_int(count, "count", minimum=0)
    seed = positive_int(seed, "seed", minimum=0)
    q = _seeding.random_starts(n, count, seed, limits)
    return np.asarray(arm.fk(q), dtype=float)


def circle_waypoints(arm: Any, count: int = 100) -> np.ndarray:
    """A closed path for the smoothness test: a circle of radius ``scale / 4`` centred at ``(scale / 2, 0)``.

    Every point is between a quarter and three quarters of the reach from the base, so
    reachable by every planar arm whose inner radius is below ``scale / 4``.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> circle_waypoints(PlanarArm([2.0, 1.0, 1.0]), 4).round(6).tolist()
    [[3.0, 0.0], [2.0, 1.0], [1.0, 0.0], [2.0, -1.0], [3.0, -0.0]]
    """
    arm = require_arm(arm)
    s = float(arm.scale)
    a = np.linspace(0.0, 2 * np.pi, positive_int(count, "count") + 1)
    return np.stack([s / 2 + s / 4 * np.cos(a), s / 4 * np.sin(a)], axis=-1)


def path_smoothness(arm: Any, method: str, waypoints: ArrayLike, q0: ArrayLike, *,
                    tol: float = 1e-9, max_iter: int | None = None,
                    bounds: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Solve waypoint after waypoint, each from the previous answer (per-frame IK, as in animation).

    Parameters
    ----------
    arm, method, tol, max_iter, bounds
        As in :func:`solve_with`.
    waypoints : array_like, shape (K, m)
    q0 : array_like, shape (n,)
        The start (a solution of the first waypoint, for a fair comparison).

    Returns
    -------
    q : numpy.ndarray, shape (K, n)
        The answers; the joint path is ``np.diff(q, axis=0)``.
    success : numpy.ndarray of bool, shape (K,)

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> path = circle_waypoints(arm, 20)
    >>> q, ok = path_smoothness(arm, "lm", path, [0.0, 0.5, -1.0])
    >>> q.shape, bool(ok.all())
    ((21, 3), True)
    """
    pts = as_float_array(waypoints, "waypoints", ndim_min=2)
    q = as_float_array(q0, "q0", ndim_min=1)
    out, ok = [], []
    for p in pts:
        r = solve_with(arm, p, q, method, tol, max_iter, bounds=bounds, history=False)
        q = np.asarray(r.q, dtype=float)
        out.append(q)
        ok.append(bool(r.success))
    return np.array(out), np.array(ok)


@dataclass(frozen=True)
class ShootoutRow:
    """One solver's results in :func:`shootout`.

    Attributes
    ----------
    method : str
    success : float
        Fraction of the targets solved (‖F‖ ≤ tol).
    median_iterations : float
        Median iterations over all targets (a failure counts its iterations).
    us_per_target : float or None
        Wall time of the batch divided by the number of targets, µs (None: not timed).
    path_length : float or None
        Σ_k ‖θ_{k+1} − θ_k‖ along the path (radians; smaller is smoother).
    path_max_step : float or None
        max_k max_i |θ_{k+1,i} − θ_{k,i}| along the path: a jump shows up here.
    path_success : float or None
        Fraction of the path's waypoints solved.
    limited_success : float or None
        Fraction of the targets solved when the solver is given the joint limits.
    limit_violations : int or None
        Answers outside the limits when the solver is given them (every solver here: 0).
    outside_unlimited : float or None
        Fraction of the answers *without* limits that lie outside them.
    """

    method: str
    success: float
    median_iterations: float
    us_per_target: float | None
    path_length: float | None = None
    path_max_step: float | None = None
    path_success: float | None = None
    limited_success: float | None = None
    limit_violations: int | None = None
    outside_unlimited: float | None = None


def shootout(arm: Any, targets: ArrayLike, q0: ArrayLike,
             methods: tuple[str, ...] = SHOOTOUT_METHODS, *, tol: float = 1e-9,
             max_iter: int = 500, bounds: ArrayLike | None = None,
             path: ArrayLike | None = None, timed: bool = True) -> list[ShootoutRow]:
    """Every solver on the same targets, from the same start, with the same tolerance and cap.

    Parameters
    ----------
    arm : PlanarArm
    targets : array_like, shape (N, 2)
        Reachable targets (e.g. :func:`reachable_targets`, within ``bounds``).
    q0 : array_like, shape (n,)
        The start of every problem (within ``bounds``).
    methods : tuple of str
        Names for :func:`solve_with` (default :data:`SHOOTOUT_METHODS`).
    tol, max_iter : float, int
        The same for every solver.
    bounds : array_like, shape (n, 2), optional
        Joint limits: each solver is run a second time with them.
    path : array_like, shape (K, 2), optional
        Waypoints for the smoothness test (:func:`path_smoothness`), all started from one
        LM solution of the first waypoint.
    timed : bool
        Measure µs per target (wall time: differs between runs; False for stored outputs).

    Returns
    -------
    list of ShootoutRow

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> lim = [[-2.0, 2.0]] * 3
    >>> T = reachable_targets(arm, 20, seed=0, bounds=lim)
    >>> rows = shootout(arm, T, [0.3] * 3, ("ccd", "lm"), bounds=lim, timed=False)
    >>> [(r.method, r.success, r.limit_violations) for r in rows]
    [('ccd', 1.0, 0), ('lm', 1.0, 0)]
    """
    arm = require_arm(arm)
    T = as_float_array(targets, "targets", last_dim=2)
    q_start = as_float_array(q0, "q0", last_dim=int(arm.n))
    for name in methods:
        choice(name, "methods", solver_names())
    limits = as_bounds(bounds, int(arm.n))
    q_path = None
    if path is not None:
        path = as_float_array(path, "path", last_dim=2)
        first = solve_with(arm, path[0], q_start, "lm", tol, max_iter, bounds=bounds)
        if not first.success:
            raise ValueError("path must start at a point the arm reaches from q0 (LM did not solve it)")
        q_path = first.q
    rows = []
    for name in methods:
        t0 = time.perf_counter()
        res = solve_with(arm, T, q_start, name, tol, max_iter, history=False)
        elapsed = time.perf_counter() - t0
        row = dict(method=name, success=float(np.mean(res.success)),
                   median_iterations=float(np.median(res.iterations)),
                   us_per_target=1e6 * elapsed / max(T.shape[0], 1) if timed else None)
        if q_path is not None:
            qs, ok = path_smoothness(arm, name, path, q_path, tol=tol, max_iter=max_iter, bounds=bounds)
            steps = np.diff(qs, axis=0)
            row.update(path_length=float(np.linalg.norm(steps, axis=-1).sum()),
                       path_max_step=float(np.abs(steps).max()), path_success=float(ok.mean()))
        if limits is not None:
            lim = solve_with(arm, T, q_start, name, tol, max_iter, bounds=bounds, history=False)
            row.update(limited_success=float(np.mean(lim.success)),
                       limit_violations=int(_outside(lim.q, limits).sum()),
                       outside_unlimited=float(_outside(res.q, limits).mean()))
        rows.append(ShootoutRow(**row))
    return rows


def _outside(q: np.ndarray, limits: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Mask of configurations with a joint outside its limits."""
    return np.any((q < limits[0]) | (q > limits[1]), axis=-1)


def qp_step_timing(arm: Any, steps: int = 2000, seed: int = 0, *, repeats: int = 3
                   ) -> dict[str, float]:
    """µs per differential-IK step: the QP (:func:`ikcourse.diffik.qp_rates`) and the DLS law.

    Random configurations within ±1 rad, random task velocities, limits ±1.2 rad and
    2 rad/s, Δt = 0.01 s (so some limits are active). Medians of ``repeats`` runs of
    ``steps`` steps; wall time (varies between machines and runs).

    Returns
    -------
    dict
        ``"qp"`` (the public, checked :func:`~ikcourse.diffik.qp_rates`), ``"qp_core"``
        (the follower's unchecked step), ``"dls"`` (:func:`ikcourse.trajectory.rate_dls`).
    """
    from ikcourse import diffik
    from ikcourse.trajectory import rate_dls

    arm = require_arm(arm)
    n = int(arm.n)
    rng = np.random.default_rng(positive_int(seed, "seed", minimum=0))
    steps = positive_int(steps, "steps")
    Q = rng.uniform(-1.0, 1.0, (steps, n))
    J = np.asarray(arm.jacobian(Q), dtype=float)
    V = rng.normal(size=(steps, J.shape[-2])) * float(arm.scale)
    bounds = np.column_stack([np.full(n, -1.2), np.full(n, 1.2)])
    limits = as_bounds(bounds, n)
    vmax = np.full(n, 2.0)
    lam = diffik.DIFFIK_DAMPING
    laws = {
        "qp": lambda k: diffik.qp_rates(J[k], V[k], Q[k], 0.01, bounds=bounds, qdot_max=2.0),
        "qp_core": lambda k: diffik._qp_core(J[k], V[k], Q[k], 0.01, limits, vmax, lam, None),
        "dls": lambda k: rate_dls(J[k], V[k], damping=lam),
    }
    out = {}
    for name, step in laws.items():
        times = []
        for _ in range(positive_int(repeats, "repeats")):
            t0 = time.perf_counter()
            for k in range(steps):
                step(k)
            times.append((time.perf_counter() - t0) / steps * 1e6)
        out[name] = float(np.median(times))
    return out
