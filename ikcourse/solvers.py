"""Numerical inverse kinematics: :func:`solve` and its result, :class:`IKResult`.

The iteration is Newton-Raphson on the residual ``F(θ) = FK(θ) − x_d``::

    θ_{k+1} = θ_k − h_k,   J(θ_k) h_k = F(θ_k)

where the linear system is solved by Gauss elimination (``np.linalg.solve``), never by
forming ``J⁻¹``. The loop is generic:

* **over arm types** – :func:`solve` asks the arm only what :class:`ikcourse.protocol.Arm`
  lists (``n``, ``scale``, ``task_dim``, ``resolve_task``, ``residual`` (..., m),
  ``jacobian`` (..., m, n), ``tool``), and two optional hooks: whether a target can be
  reached at all (``arm.reachability``, through :func:`default_reachability`; it may answer
  "unknown") and its exact solutions (``arm.closed_form``, the restart seeds). No
  ``isinstance``: ``PlanarArm`` and ``SpatialArm`` are solved by the same code.
* **as a pipeline** – screen (validate, flatten the batch) → reach (unreachable targets are
  not iterated) → seed (closed-form and boundary restart points) → iterate (the first
  attempt, then the restarts) → pack (the :class:`IKResult`), each a short function.
* **over methods** – the step ``h`` comes from a registered :class:`Method`
  (:data:`METHODS`, :func:`register_method`); a new method is a new step function, the
  loop, stopping rules and result stay the same.
* **over problems** – a batch of N targets and/or starts is solved at once, vectorized;
  problems that have converged (or failed) are frozen and no longer stepped.

Stopping reasons (``IKResult.reason``)
--------------------------------------
``"converged"``   ‖F(θ)‖ ≤ tol (the only reason with ``success=True``).
``"singular"``    the Jacobian of the current iterate is singular (numerically), no step exists.
``"max_iter"``    the iteration cap was reached with ‖F‖ > tol.
``"stalled"``     the step became negligible (≲ machine precision) while ‖F‖ > tol.
``"unreachable"`` no configuration reaches the target; ``q`` is the configuration that gets
                  closest (``IKResult.reached`` is where it gets, ``residual`` how far that is).
``"limits"``      (only with ``bounds``) the target is reachable, but not within the joint
                  limits as far as the solver can tell: the iteration ended pressed against a
                  limit (the projected step vanished, or it stopped with a joint on a limit),
                  and, in the robust mode, so did every restart. Where the arm has a closed
                  form (2-link position, 3-link pose) it is a proof: every exact solution, shifted
                  by any multiple of 2π, violates a limit; those problems are not retried.
                  ``q`` is the in-limits configuration the iteration ended at.

Methods beyond Newton (``"transpose"``, ``"pinv"``, ``"dls"``, ``"lm"``) are in
:mod:`ikcourse.methods`; joint limits (``bounds``) and the robust mode (``restarts``,
``seed``, closed-form seeds from :mod:`ikcourse.seeding`) are options of :func:`solve`.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from ikcourse import seeding as _seeding
from ikcourse._validate import as_float_array, choice, positive_float, positive_int
from ikcourse.arm import wrap_angle
from ikcourse.methods import METHODS, Method, newton_step, register_method
from ikcourse.methods import _row_norm, _rows_finite
from ikcourse.protocol import require_arm
from ikcourse.tolerances import LIMIT_SLACK, ROUNDING, SINGULAR_RCOND, STALL_STEP
from ikcourse.workspace import Reachability

__all__ = ["IKResult", "METHODS", "Method", "REASONS", "RETRY_REASONS", "Reachability",
           "SINGULAR_RCOND", "STALL_STEP", "as_bounds", "default_reachability", "newton_step",
           "register_method", "solve"]

REASONS: tuple[str, ...] = ("converged", "singular", "max_iter", "stalled", "unreachable", "limits")


# ---------------------------------------------------------------------------- result
@dataclass(frozen=True)
class IKResult:
    """What :func:`solve` found, and why it stopped.

    For a single problem the fields are scalars (``q`` has shape ``(n,)``); for a batch of
    shape ``B`` (usually ``(N,)``) every field gets the leading shape ``B``.

    Attributes
    ----------
    q : numpy.ndarray, shape (n,) or B + (n,)
        The final joint angles (radians, not wrapped).
    success : bool or numpy.ndarray of bool, shape B
        True exactly when ``residual <= tol`` (never a success with a larger residual).
    iterations : int or numpy.ndarray of int, shape B
        Number of steps taken (by the attempt that produced ``q``, in the robust mode).
    residual : float or numpy.ndarray, shape B
        ‖F(q)‖, the Euclidean norm of the residual at ``q``.
    reason : str or numpy.ndarray of str, shape B
        One of :data:`REASONS`.
    history : numpy.ndarray or None
        The iterates θ_0..θ_k, shape ``(k+1, n)``; for a batch ``(k+1,) + B + (n,)`` with
        finished problems repeating their last value, or None when not recorded. An
        unreachable target is not iterated: its history is just the closest configuration.
    errors : numpy.ndarray or None
        ‖F(θ_j)‖ for each iterate, shape ``(k+1,)`` (batch: ``(k+1,) + B``), or None.
    reached : numpy.ndarray, shape (m,) or B + (m,)
        Where ``q`` puts the tool, in the target's coordinates (``target + F(q)``).
    attempts : int or numpy.ndarray of int
        Number of starts tried (1: no restarts, or the first start succeeded).
    method : str
        The step rule used.
    tol : float
        The tolerance ``success`` was judged by.
    total_iterations : int or numpy.ndarray of int, optional
        Steps summed over all attempts (equals ``iterations`` without restarts).

    Examples
    --------
    >>> import numpy as np
    >>> from ikcourse import PlanarArm
    >>> res = solve(PlanarArm([1.0, 1.0]), [1.0, 1.0], [0.3, 1.2])
    >>> res.success, res.reason, bool(res.residual <= 1e-12)
    (True, 'converged', True)
    >>> res.history.shape == (res.iterations + 1, 2)
    True
    """

    q: np.ndarray
    success: Any
    iterations: Any
    residual: Any
    reason: Any
    history: np.ndarray | None
    errors: np.ndarray | None
    reached: np.ndarray
    attempts: Any = 1
    method: str = "newton"
    tol: float = 1e-12
    total_iterations: Any = None

    @property
    def batched(self) -> bool:
        """True when this result holds a batch of problems."""
        return np.ndim(self.success) > 0

    @property
    def message(self) -> str | np.ndarray:
        """A sentence saying what happened (an array of sentences for a batch).

        Examples
        --------
        >>> from ikcourse import PlanarArm
        >>> solve(PlanarArm([2.0, 1.0]), [5.0, 0.0], [0.1, 0.1]).message
        'unreachable: no configuration reaches the target; the closest point, (3.0000, 0.0000), is 2.0000 away'
        """
        if self.batched:
            flat = [self.sentence(r, i, e, p, self.method) for r, i, e, p in zip(
                np.ravel(self.reason), np.ravel(self.iterations), np.ravel(self.residual),
                self.reached.reshape(-1, self.reached.shape[-1]))]
            return np.array(flat, dtype=object).reshape(np.shape(self.reason))
        return self.sentence(self.reason, self.iterations, self.residual, self.reached, self.method)

    @staticmethod
    def sentence(reason: str, iterations: int, residual: float, reached: np.ndarray,
                 method: str = "newton") -> str:
        """The stop-reason sentence of one problem (the only place it is worded).

        Examples
        --------
        >>> IKResult.sentence("stalled", 7, 3e-16, np.zeros(2))
        'stalled after 7 iterations at residual 3.00e-16'
        """
        return _sentence(reason, iterations, residual, reached, method)


def _sentence(reason: str, iterations: int, residual: float, reached: np.ndarray,
              method: str = "newton") -> str:
    point = "(" + ", ".join(f"{v if abs(v) >= 5e-5 else 0.0:.4f}" for v in reached) + ")"  # no -0.0000
    if reason == "converged":
        return f"converged in {int(iterations)} iterations, residual {residual:.1e}"
    if reason == "unreachable":
        return (f"unreachable: no configuration reaches the target; the closest point, {point}, "
                f"is {residual:.4f} away")
    if reason == "singular":
        if method != "newton":
            return (f"singular: after {int(iterations)} iterations at {point}, residual "
                    f"{residual:.2e}, the error is orthogonal to every direction the tool can move "
                    f"(JᵀF = 0); no {method} step exists there")
        return (f"singular: the Jacobian became singular after {int(iterations)} iterations "
                f"at {point}, residual {residual:.2e}; no Newton step exists there")
    if reason == "limits":
        return (f"limits: the joint limits block the way; stopped after {int(iterations)} iterations "
                f"at {point}, residual {residual:.2e}; no configuration within the limits was found")
    if reason == "stalled":
        return f"stalled after {int(iterations)} iterations at residual {residual:.2e}"
    return f"max_iter: no convergence in {int(iterations)} iterations, residual {residual:.2e}"


# ---------------------------------------------------------------------------- reachability
ReachabilityHook = Callable[[Any, np.ndarray, str, float], "Reachability | None"]


def default_reachability(arm: Any, target: np.ndarray, task: str, slack: float = 0.0
                         ) -> Reachability | None:
    """The reachability hook :func:`solve` uses unless told otherwise: the arm's own answer.

    Asks ``arm.reachability(target, task, slack)`` if the arm defines it (both course arms
    do), and otherwise returns None ("unknown": the solver then just iterates).

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> default_reachability(PlanarArm([2.0, 1.0]), np.array([[5.0, 0.0]]), "position").gap.tolist()
    [2.0]
    >>> default_reachability(object(), np.zeros((1, 2)), "position") is None
    True
    """
    hook = getattr(arm, "reachability", None)
    return hook(target, task, slack) if callable(hook) else None


# ---------------------------------------------------------------------------- joint limits
def as_bounds(bounds: ArrayLike | None, n: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Validate joint limits: ``(lower, upper)`` arrays of shape (n,), or None for no limits.

    ``bounds`` has shape (n, 2), one ``(lower, upper)`` row per joint, in radians;
    ``-inf``/``inf`` leave a side free; ``lower <= upper`` (equal locks the joint).

    Examples
    --------
    >>> lo, hi = as_bounds([[-1.0, 1.0], [-np.inf, 0.5]], 2)
    >>> lo.tolist(), hi.tolist()
    ([-1.0, -inf], [1.0, 0.5])
    >>> as_bounds([[1.0, -1.0], [0.0, 1.0]], 2)
    Traceback (most recent call last):
    ...
    ValueError: bounds must have lower <= upper for every joint, got [[1.0, -1.0], [0.0, 1.0]]
    """
    if bounds is None:
        return None
    try:
        b = np.asarray(bounds, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"bounds must be an array of numbers of shape (n, 2), got {bounds!r}") from exc
    if b.shape != (n, 2):
        raise ValueError(f"bounds must have shape (n, 2) = ({n}, 2), one (lower, upper) row per "
                         f"joint, got shape {b.shape}")
    if np.isnan(b).any() or np.isposinf(b[:, 0]).any() or np.isneginf(b[:, 1]).any():
        raise ValueError(f"bounds must not contain NaN (inf only as a free side), got {bounds!r}")
    if np.any(b[:, 0] > b[:, 1]):
        raise ValueError(f"bounds must have lower <= upper for every joint, got {b.tolist()}")
    return b[:, 0].copy(), b[:, 1].copy()


# ---------------------------------------------------------------------------- the loop
def _iterate(arm: Any, tgt: np.ndarray, q: np.ndarray, task: str, rule: Method, opts: dict,
             tol: float, max_iter: int, record: bool, reason: np.ndarray, done: np.ndarray,
             limits: tuple[np.ndarray, np.ndarray] | None):
    """The iteration for N problems (``q`` (N, n) is updated in place). Returns
    ``(F, err, iterations, hist_q, hist_e)``; ``reason`` is filled in place.

    Only the active problems are stepped: they are kept packed (``idx`` their rows, ``qa``,
    ``Fa``, ``ea``, ``ta``, ``sa`` their iterates, residuals, errors, targets and method
    state, ``Ja`` their Jacobians) and written back to the full arrays when they stop (every
    iteration when the history is recorded). An arm with the optional hook
    ``_residual_jacobian(q, target, task)`` gives F and J of the new iterates in one pass."""
    N = q.shape[0]
    fused = getattr(arm, "_residual_jacobian", None)
    if not callable(fused):
        fused = None
    kernel = rule.kernel
    # the built-in rules' kernels are called inside one np.errstate for the whole loop
    with np.errstate(all="ignore") if kernel is not None else contextlib.nullcontext():
        return _loop(arm, tgt, q, task, rule, opts, tol, max_iter, record, reason, done, limits,
                     fused, kernel)


def _loop(arm, tgt, q, task, rule, opts, tol, max_iter, record, reason, done, limits, fused, kernel):
    """The body of :func:`_iterate`."""
    N, n = q.shape
    if fused is not None and N:
        F, J0 = fused(q, tgt, task)
    else:
        F, J0 = np.array(arm.residual(q, tgt, task), dtype=float), None   # (N, m)
    err = _row_norm(F)
    iterations = np.zeros(N, dtype=int)
    state = rule.init_state(N, opts) if rule.init_state is not None else {}
    hist_q = [q.copy()] if record else None
    hist_e = [err.copy()] if record else None
    idx = np.flatnonzero(~done)
    everyone = idx.size == N
    # (aliases of the full arrays when every problem is active: neither is changed in place)
    qa, Fa, ea, ta = ((q, F, err, tgt) if everyone else
                      (q.take(idx, 0), F.take(idx, 0), err[idx], tgt.take(idx, 0)))
    sa = {key: val.take(idx, 0) for key, val in state.items()}
    Ja = None if J0 is None else (J0 if everyone else J0.take(idx, 0))

    def leave(rows: np.ndarray, k: int) -> None:
        """Write the packed problems at positions ``rows`` back: they took k steps."""
        out = idx[rows]
        q[out], F[out], err[out] = qa.take(rows, axis=0), Fa.take(rows, axis=0), ea[rows]
        iterations[out] = k

    k = 0
    for k in range(max_iter + 1):
        if idx.size == 0:
            break
        conv = ea <= tol
        if np.count_nonzero(conv):
            reason[idx[conv]] = "converged"
            leave(np.flatnonzero(conv), k)
            keep = np.flatnonzero(~conv)        # (integer takes: faster than boolean masks)
            idx, qa, Fa, ea, ta = idx[keep], qa.take(keep, 0), Fa.take(keep, 0), ea[keep], ta.take(keep, 0)
            sa = {key: val.take(keep, 0) for key, val in sa.items()}
            if Ja is not None:
                Ja = Ja.take(keep, 0)
        if k == max_iter or idx.size == 0:
            break  # the rest keep reason "max_iter"
        J = np.asarray(arm.jacobian(qa, task), dtype=float) if Ja is None else Ja
        if kernel is not None:
            h, hn, singular = kernel(J, Fa, ea, sa, opts)
        else:
            h, singular = rule.step(J, Fa, sa, opts)
            singular = singular | ~_rows_finite(h)
            hn = _row_norm(h)
        if limits is None:
            short = _short(hn, qa)              # "tiny" unless singular
            q_new = qa - h
            stop = singular | short
            blocked = None
        else:
            small = STALL_STEP * (1.0 + _row_norm(qa))
            short = hn <= small
            q_new = np.clip(qa - h, limits[0], limits[1])
            blocked = ~singular & ~short & (_row_norm(qa - q_new) <= small)
            if "applied_step" in sa:
                sa["applied_step"] = qa - q_new
            stop = singular | short | blocked
        if np.count_nonzero(stop):
            reason[idx[singular]] = "singular"
            reason[idx[~singular & short]] = "stalled"
            if blocked is not None:
                reason[idx[blocked]] = "limits"
            leave(np.flatnonzero(stop), k)
            go = np.flatnonzero(~stop)
            idx, q_new, ta = idx[go], q_new.take(go, 0), ta.take(go, 0)
            sa = {key: val.take(go, 0) for key, val in sa.items()}
        qa = q_new
        if fused is not None:
            Fa, Ja = fused(qa, ta, task)
        else:
            Fa = np.asarray(arm.residual(qa, ta, task), dtype=float)
        ea = _row_norm(Fa)
        if record:
            q[idx], F[idx], err[idx] = qa, Fa, ea
            hist_q.append(q.copy())
            hist_e.append(err.copy())
    if idx.size:
        leave(np.arange(idx.size), k)
    if limits is not None:
        # stopped for another reason with a joint pressed against a finite limit
        lo, hi = limits
        at = np.any(np.isclose(q, lo, rtol=0, atol=LIMIT_SLACK) | np.isclose(q, hi, rtol=0, atol=LIMIT_SLACK),
                    axis=-1)
        reason[np.isin(reason, ("max_iter", "stalled")) & at] = "limits"
    return F, err, iterations, hist_q, hist_e


def _short(hn: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``hn <= STALL_STEP * (1 + ‖q‖)`` per row (the stall test), the same answer with fewer
    operations: ‖q‖ ≤ n max|q| (and twice the bound covers every rounding), so only rows with
    ``hn`` below the bound for the largest |q| are looked at (usually none)."""
    n = q.shape[-1]
    top = float(np.abs(q).max()) if q.size else 0.0
    if not top < 1e150:                        # (‖q‖ may overflow; or NaN): the test itself
        return hn <= STALL_STEP * (1.0 + _row_norm(q))
    bound = 2.0 * STALL_STEP * (1.0 + n * top)
    short = hn <= bound
    if np.count_nonzero(short):
        rows = np.flatnonzero(short)
        short[rows] = hn[rows] <= STALL_STEP * (1.0 + _row_norm(q[rows]))
    return short


# ---------------------------------------------------------------------------- solve
def solve(arm: Any, target: ArrayLike, q0: ArrayLike, method: str = "newton",
          task: str | None = None, tol: float = 1e-12, max_iter: int = 50, *,
          history: bool | None = None,
          reachability: ReachabilityHook | None = default_reachability,
          bounds: ArrayLike | None = None, restarts: int = 0, seed: int = 0,
          closed_form: bool = True, **options: Any) -> IKResult:
    """Solve ``FK(θ) = target`` numerically, for one problem or a batch.

    Parameters
    ----------
    arm : Arm
        Any arm answering :class:`ikcourse.protocol.Arm` (``PlanarArm``, ``SpatialArm``).
    target : array_like, shape (m,) or B + (m,)
        Desired ``(x, y)`` (position task) or ``(x, y, φ)`` (pose task) for a PlanarArm.
    q0 : array_like, shape (n,) or B + (n,)
        Start configuration(s), radians; broadcasts against ``target``'s leading axes.
    method : str
        A name in :data:`METHODS`: ``"newton"``, ``"transpose"``, ``"pinv"``, ``"dls"``,
        ``"lm"`` (see :mod:`ikcourse.methods`).
    task : str, optional
        Inferred from the target by the arm (2 values → position, 3 → pose).
    tol : float
        Success means ‖F(θ)‖ ≤ tol (Euclidean norm of the residual).
    max_iter : int
        At most this many steps per attempt (0: only evaluate the start).
    history : bool, optional
        Record the iterates and errors; default True for one problem, False for a batch.
        With restarts, the history is that of the attempt that produced ``q``.
    reachability : callable or None
        ``reachability(arm, target (N, m), task, slack) -> Reachability | None`` (default: ask
        the arm); targets farther than ``tol + slack`` from the reachable set are reported
        "unreachable" without iterating, with ``q`` the closest configuration (with
        ``bounds``: shifted by 2π into the limits; if it does not fit them, ``q`` is where the
        projected iteration from ``q0`` gets, still reported "unreachable"). ``slack`` is the
        rounding of a computed tip (:data:`ikcourse.tolerances.ROUNDING` · n · ``arm.scale``):
        a target between ``tol`` and ``tol + slack`` outside is iterated and, if no attempt
        converges, reported "unreachable". Targets on a boundary of the workspace (solved
        only at a singular configuration) get the boundary configuration as their first
        restart. None skips the check.
    bounds : array_like, shape (n, 2), optional
        Joint limits ``(lower, upper)`` per joint, radians (±inf: free). Every iterate is
        clipped into them (projected steps), ``q0`` must lie inside, restarts are drawn
        inside. A target the arm reaches only outside the limits ends with reason
        ``"limits"`` (see :data:`REASONS`).
    restarts : int
        The robust mode: after a failed attempt (reason in :data:`RETRY_REASONS`) try
        again, up to ``restarts`` more times. The first retries start from the arm's
        closed-form solutions when it has them (``closed_form``), the others from starts
        drawn once with ``np.random.default_rng(seed)`` — the same list for every problem
        of a batch, so a problem's answer does not depend on the rest of the batch, and the
        same seed gives the same answers. ``IKResult.attempts`` says how many starts it took.
        Measured (``benchmarks/bench_methods.py``, 10⁵ targets FK(uniform random θ) each,
        tol 1e-10, start θ = 0.3 on every joint): ``method="lm", restarts=8`` solves
        100.000 % of the 2-link position, 3-link pose, 3-link position and 7-link position
        problems.
    seed : int
        Seed of the random restarts.
    closed_form : bool
        Use the arm's closed-form solutions (``arm.closed_form``: 2-link position, 3-link
        pose, the PUMA's 8 branches) as restart points where they exist.
    **options
        Options of the method (Newton: ``rcond``; dls: ``damping`` λ; lm: ``damping``
        λ_0, ``up``, ``down``; see :mod:`ikcourse.methods`).

    Returns
    -------
    IKResult

    Raises
    ------
    ValueError
        Bad input (naming the argument), an unknown ``method`` or option, or a non-square
        Jacobian for a method that needs a square one.

    Examples
    --------
    The lecture's worked example: three links, target (x, y, φ) = (0.5, 3, 2π/3).

    >>> import numpy as np
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> res = solve(arm, [0.5, 3.0, 2 * np.pi / 3], [np.pi / 3, np.pi / 6, np.pi / 6])
    >>> res.success, res.reason, res.iterations
    (True, 'converged', 6)
    >>> res.q.round(4).tolist()
    [0.6989, 1.4319, -0.0364]

    A batch: 3 targets from one start; the singular home position fails honestly.

    >>> batch = solve(arm, [[0.5, 3.0, 2.0], [2.0, 2.0, 1.0], [5.0, 0.0, 0.0]], [0.4, 0.4, 0.4])
    >>> batch.success.tolist(), batch.reason.tolist()
    ([True, True, False], ['converged', 'converged', 'unreachable'])
    >>> solve(arm, [3.0, 1.0, 0.5], [0.0, 0.0, 0.0]).reason   # J(0) is singular
    'singular'

    Damping does not help the straight arm asked to move along itself (F ⊥ range J); the
    robust mode restarts, reproducibly:

    >>> two = PlanarArm([2.0, 1.0])
    >>> solve(two, [2.0, 0.0], [0.0, 0.0], method="lm").reason
    'singular'
    >>> r = solve(two, [2.0, 0.0], [0.0, 0.0], method="lm", restarts=8, seed=0)
    >>> r.success, r.attempts, r.reason
    (True, 2, 'converged')

    A redundant arm (3 joints, a 2-D target) and joint limits:

    >>> solve(arm, [1.0, 2.0], [0.3, 0.3, 0.3], method="pinv").success
    True
    >>> unit = PlanarArm([1.0, 1.0])
    >>> solve(unit, [0.0, 1.5], [0.1, 0.1], method="lm", bounds=[[-0.5, 0.5], [-2.0, 2.0]]).reason
    'limits'
    """
    p = _screen(arm, target, q0, method, task, tol, max_iter, history, bounds, restarts, seed,
                closed_form, options)
    reach = _reach(p, reachability)
    seeds = _seed(p, reach) if p.limits is not None else None  # None: only when retried
    run = _attempts(p, reach, seeds)
    return _pack(p, run)


# ---------------------------------------------------------------------------- the pipeline
@dataclass
class _Problem:
    """A screened call of :func:`solve`: N problems of n joints, targets (N, m)."""

    arm: Any
    rule: Method
    opts: dict
    task: str
    tol: float
    max_iter: int
    record: bool
    limits: tuple[np.ndarray, np.ndarray] | None
    restarts: int
    seed: int
    closed_form: bool
    batch_shape: tuple[int, ...]
    batched: bool
    tgt: np.ndarray
    q: np.ndarray

    @property
    def N(self) -> int:
        return self.tgt.shape[0]

    @property
    def n(self) -> int:
        return self.q.shape[1]


def _screen(arm, target, q0, method, task, tol, max_iter, history, bounds, restarts, seed,
            closed_form, options) -> _Problem:
    """Validate every argument of :func:`solve` (a ``ValueError`` naming it) and flatten the batch."""
    arm = require_arm(arm)
    method = choice(method, "method", tuple(METHODS))
    rule = METHODS[method]
    tol = positive_float(tol, "tol")
    max_iter = positive_int(max_iter, "max_iter", minimum=0)
    restarts = positive_int(restarts, "restarts", minimum=0)
    seed = positive_int(seed, "seed", minimum=0)
    if not isinstance(closed_form, bool):
        raise ValueError(f"closed_form must be True or False, got {closed_form!r}")
    unknown = sorted(set(options) - set(rule.options))
    if unknown:
        raise ValueError(f"method={method!r} has no option(s) {', '.join(map(repr, unknown))}; "
                         f"it accepts {sorted(rule.options) or 'none'}")
    if history is not None and not isinstance(history, bool):
        raise ValueError(f"history must be True, False or None, got {history!r}")
    target = as_float_array(target, "target", ndim_min=1)
    task = arm.resolve_task(target, task)
    n = int(arm.n)
    m = int(arm.task_dim(task))
    q0 = as_float_array(q0, "q0", last_dim=n, ndim_min=1)
    limits = as_bounds(bounds, n)
    if limits is not None and np.any((q0 < limits[0]) | (q0 > limits[1])):
        raise ValueError(f"q0 must lie within the joint limits bounds, got q0={q0.tolist()} "
                         f"for bounds={np.stack(limits, axis=-1).tolist()}")
    lead = target.shape[:_target_axes(target, m)]
    try:
        batch_shape = np.broadcast_shapes(lead, q0.shape[:-1])
    except ValueError as exc:
        raise ValueError(f"target {target.shape} and q0 {q0.shape} have leading shapes that "
                         f"do not broadcast") from exc
    tail = target.shape[len(lead):]
    N = int(np.prod(batch_shape)) if batch_shape else 1
    tgt = np.broadcast_to(target, batch_shape + tail).reshape((N,) + tail)
    q = np.broadcast_to(q0, batch_shape + (n,)).reshape(N, n).copy()
    if rule.square and m != n:
        raise ValueError(
            f"method={method!r} needs a square Jacobian, but task={task!r} has m={m} rows "
            f"and the arm n={n} joints; use method='pinv' or method='dls' for m != n")
    record = (not batch_shape) if history is None else history
    return _Problem(arm, rule, {**rule.options, **options}, task, tol, max_iter, record, limits,
                    restarts, seed, closed_form, batch_shape, bool(batch_shape), tgt, q)


def _target_axes(target: np.ndarray, m: int) -> int:
    """Leading (batch) axes of a target array: all but its last, or all but the trailing (4, 4)
    of a spatial pose given as matrices (m = 6 rows, 16 numbers)."""
    if target.ndim >= 2 and target.shape[-2:] == (4, 4) and m == 6:
        return target.ndim - 2
    return target.ndim - 1


@dataclass
class _Reach:
    """What the reachability screen found: per problem reasons so far, and where to fall back."""

    reason: np.ndarray          # (N,) "unreachable" for targets not to iterate, else "max_iter"
    done: np.ndarray            # (N,) not iterated
    far_unfit: np.ndarray       # (N,) unreachable, closest configuration outside the limits
    border: np.ndarray          # (N,) within rounding of unreachable: iterate, else unreachable
    closest_q: np.ndarray | None  # (N, n)
    boundary: np.ndarray        # (N,) on a boundary: closest_q solves it, a first restart


def _reach(p: _Problem, reachability: ReachabilityHook | None) -> _Reach:
    """Screen the targets: unreachable ones get the closest configuration and are not iterated."""
    N = p.N
    out = _Reach(np.full(N, "max_iter", dtype="<U32"), np.zeros(N, dtype=bool),
                 np.zeros(N, dtype=bool), np.zeros(N, dtype=bool), None, np.zeros(N, dtype=bool))
    if reachability is None or N == 0:
        return out
    slack = ROUNDING * p.n * float(p.arm.scale)
    answer = reachability(p.arm, p.tgt, p.task, p.tol + slack)
    if answer is None:
        return out
    gap = np.asarray(answer.gap, dtype=float)
    closest = np.asarray(answer.closest_q, dtype=float)
    far = gap > p.tol + slack
    out.border = (gap > p.tol) & ~far
    out.boundary = np.asarray(answer.boundary, dtype=bool) & ~far
    out.closest_q = closest
    if far.any():
        q_far = closest[far]
        if p.limits is not None:
            # the closest configuration, if some 2π shift fits the limits; else the projected
            # iteration from q0 finds the closest it can (still unreachable)
            q_far, fits = _seeding.shift_into_bounds(q_far, p.limits[0], p.limits[1])
            idx = np.flatnonzero(far)
            out.far_unfit[idx[~fits]] = True
            far[idx[~fits]] = False
            q_far = q_far[fits]
        p.q[far] = q_far
        out.reason[far] = "unreachable"
        out.done |= far
    return out


@dataclass
class _Seeds:
    """Restart points per problem, nearest to the start first, and the limits proof."""

    q: np.ndarray | None        # (N, S, n)
    ok: np.ndarray | None       # (N, S)
    proven: np.ndarray          # (N,) every exact solution violates the limits

    def count(self, N: int) -> np.ndarray:
        return self.ok.sum(axis=-1) if self.ok is not None else np.zeros(N, dtype=int)


def _seed(p: _Problem, reach: _Reach, rows: np.ndarray | None = None,
          q_from: np.ndarray | None = None) -> _Seeds:
    """Restart points: the boundary configuration of a boundary target, then the arm's closed form.

    With ``rows`` (indices), only those problems' seeds, nearest to ``q_from`` first (a
    problem's seeds do not depend on the rest of the batch): without joint limits the robust
    mode asks only for the problems it retries (see :func:`_restart`)."""
    sel = slice(None) if rows is None else rows
    N = p.N if rows is None else rows.size
    q_ref = p.q if q_from is None else q_from
    proven = np.zeros(N, dtype=bool)
    if not (p.restarts > 0 or p.limits is not None) or not (~reach.done[sel]).any():
        return _Seeds(None, None, proven)
    parts_q, parts_ok, complete = [], [], False
    if reach.closest_q is not None and p.restarts > 0:
        parts_q.append(reach.closest_q[sel][:, None, :])
        parts_ok.append(reach.boundary[sel][:, None])
    hook = getattr(p.arm, "closed_form", None) if p.closed_form else None
    form = hook(p.tgt[sel], p.task) if callable(hook) else None
    if form is not None:
        parts_q.append(np.asarray(form[0], dtype=float))
        parts_ok.append(np.asarray(form[1], dtype=bool) & np.all(np.isfinite(form[0]), axis=-1))
        complete = bool(form[2])
    if not parts_q:
        return _Seeds(None, None, proven)
    cand_q = np.concatenate(parts_q, axis=1) if len(parts_q) > 1 else parts_q[0]
    if not np.isfinite(cand_q).all():             # (nan_to_num's work only where it has some)
        cand_q = np.nan_to_num(cand_q)
    cand_ok = np.concatenate(parts_ok, axis=1) if len(parts_ok) > 1 else parts_ok[0]
    if p.limits is not None:
        cand_q, inside = _seeding.shift_into_bounds(cand_q, p.limits[0], p.limits[1])
        cand_ok = cand_ok & inside
        if complete:       # closed-form rows come last; the boundary row is one of them too
            proven = ~reach.done[sel] & ~reach.far_unfit[sel] & ~cand_ok.any(axis=-1)
    d = wrap_angle(cand_q - q_ref[:, None, :])
    dist = np.sqrt(np.add.reduce(d * d, axis=-1))   # np.linalg.norm(d, axis=-1), without its checks
    order = np.argsort(np.where(cand_ok, dist, np.inf), axis=-1, kind="stable")
    rows_n = np.arange(N)[:, None]                # (np.take_along_axis's gather, indexed)
    return _Seeds(cand_q[rows_n, order], cand_ok[rows_n, order], proven)


@dataclass
class _Run:
    """The state of N problems after the attempts."""

    F: np.ndarray
    err: np.ndarray
    iterations: np.ndarray
    attempts: np.ndarray
    total: np.ndarray
    reason: np.ndarray
    hq: np.ndarray | None
    he: np.ndarray | None


def _attempts(p: _Problem, reach: _Reach, seeds: _Seeds | None) -> _Run:
    """The first attempt from q0, then the restarts of the robust mode; the final reasons.
    ``seeds`` None: made by :func:`_restart` for the problems it retries (no limits)."""
    reason = reach.reason
    q_start = p.q.copy() if seeds is None and p.restarts > 0 else None
    F, err, iterations, hq, he = _iterate(p.arm, p.tgt, p.q, p.task, p.rule, p.opts, p.tol,
                                          p.max_iter, p.record, reason, reach.done.copy(), p.limits)
    run = _Run(F, err, iterations, np.ones(p.N, dtype=int), iterations.copy(), reason,
               np.stack(hq) if p.record else None, np.stack(he) if p.record else None)
    if p.restarts > 0:
        _restart(p, reach, seeds, run, q_start)
    if seeds is not None:
        reason[seeds.proven & (reason != "converged")] = "limits"
    reason[reach.far_unfit] = "unreachable"
    _border_fallback(p, reach, run)
    return run


def _restart(p: _Problem, reach: _Reach, seeds: _Seeds | None, run: _Run,
             q_start: np.ndarray | None = None) -> None:
    """Retry failed problems from the seeds, then from seeded random starts (in place).

    ``seeds`` None: the seeds are made here, at the first retry, for the problems retried
    then (``q_start`` the starts they are ordered by); later retries are among them.

    Only the problems retried in a round can need another: a problem not retried keeps its
    reason (and a proven one stays proven), so after the first round the retry test looks only
    at the rows just retried. The random starts depend only on ``(n, restarts, seed, limits)``:
    they are drawn when a round first needs one."""
    starts = None                     # the random starts, drawn at their first use
    base = None                       # the rows the seeds belong to (None: every row)
    retry = None
    for r in range(1, p.restarts + 1):
        if retry is None:             # one comparison over the batch ("converged" is no retry reason)
            retry = np.flatnonzero((run.reason != "converged") & ~reach.far_unfit)
        retry = retry[_retrying(run.reason[retry])]
        if seeds is None:
            seeds = _seed(p, reach, retry, q_start[retry])
            base, n_cand = retry, seeds.count(retry.size)
        elif r == 1:
            n_cand = seeds.count(p.N)
        at = retry if base is None else np.searchsorted(base, retry)
        retry = retry[~seeds.proven[at]]
        at = at[~seeds.proven[at]]
        if retry.size == 0:
            break
        q_r = np.empty((retry.size, p.n))
        use_cand = n_cand[at] >= r
        if use_cand.any():
            q_r[use_cand] = seeds.q[at[use_cand], r - 1]
        rand = ~use_cand
        if rand.any():
            if starts is None:
                starts = _seeding.random_starts(p.n, p.restarts, p.seed, p.limits)
            q_r[rand] = starts[(r - 1 - n_cand[at[rand]])]
        reason_r = np.full(retry.size, "max_iter", dtype="<U11")
        F_r, err_r, it_r, hq_r, he_r = _iterate(
            p.arm, p.tgt[retry], q_r, p.task, p.rule, p.opts, p.tol, p.max_iter, p.record,
            reason_r, np.zeros(retry.size, dtype=bool), p.limits)
        p.q[retry], run.F[retry], run.err[retry] = q_r, F_r, err_r
        run.reason[retry], run.iterations[retry] = reason_r, it_r
        run.total[retry] += it_r
        run.attempts[retry] += 1
        if p.record:
            hq_r, he_r = np.stack(hq_r), np.stack(he_r)
            length = max(run.hq.shape[0], hq_r.shape[0])
            run.hq, run.he = _pad_history(run.hq, length), _pad_history(run.he, length)
            run.hq[:, retry] = _pad_history(hq_r, length)
            run.he[:, retry] = _pad_history(he_r, length)


def _retrying(reason: np.ndarray) -> np.ndarray:
    """Where ``reason`` is one of :data:`RETRY_REASONS` (``np.isin``'s answer, without its sort)."""
    out = reason == RETRY_REASONS[0]
    for name in RETRY_REASONS[1:]:
        out |= reason == name
    return out


def _border_fallback(p: _Problem, reach: _Reach, run: _Run) -> None:
    """A target within rounding of unreachable that no attempt solved is "unreachable"; it keeps
    the closest configuration when that gets closer than the iteration did, and is "converged"
    if that configuration is within ``tol`` (in place)."""
    fail = np.flatnonzero(reach.border & (run.reason != "converged"))
    if fail.size == 0:
        return
    q_c = reach.closest_q[fail]
    if p.limits is not None:
        q_c, fits = _seeding.shift_into_bounds(q_c, p.limits[0], p.limits[1])
    else:
        fits = np.ones(fail.size, dtype=bool)
    F_c = np.asarray(p.arm.residual(q_c, p.tgt[fail], p.task), dtype=float)
    better = fits & (np.linalg.norm(F_c, axis=-1) < run.err[fail])
    idx = fail[better]
    p.q[idx], run.F[idx], run.err[idx] = q_c[better], F_c[better], np.linalg.norm(F_c[better], axis=-1)
    # the closest configuration may be within tol after all (the gap and its FK round apart)
    run.reason[fail] = np.where(run.err[fail] <= p.tol, "converged", "unreachable")


def _pack(p: _Problem, run: _Run) -> IKResult:
    """The :class:`IKResult` of the problems, shaped like the batch (scalars for one problem)."""
    method = p.rule.name
    reached = _reached(p, run)
    success = run.reason == "converged"
    if not p.batched:
        k = int(run.iterations[0])
        return IKResult(q=p.q[0], success=bool(success[0]), iterations=k,
                        residual=float(run.err[0]), reason=str(run.reason[0]),
                        history=None if run.hq is None else run.hq[:k + 1, 0],
                        errors=None if run.he is None else run.he[:k + 1, 0],
                        reached=reached[0], attempts=int(run.attempts[0]), method=method,
                        tol=p.tol, total_iterations=int(run.total[0]))
    hq, he = run.hq, run.he
    if p.record:
        length = int(run.iterations.max()) + 1 if p.N else 1
        hq, he = hq[:length], he[:length]
    B, n = p.batch_shape, p.n
    return IKResult(q=p.q.reshape(B + (n,)), success=success.reshape(B),
                    iterations=run.iterations.reshape(B), residual=run.err.reshape(B),
                    reason=run.reason.reshape(B),
                    history=None if hq is None else hq.reshape((hq.shape[0],) + B + (n,)),
                    errors=None if he is None else he.reshape((he.shape[0],) + B),
                    reached=reached.reshape(B + reached.shape[1:]),
                    attempts=run.attempts.reshape(B), method=method, tol=p.tol,
                    total_iterations=run.total.reshape(B))


def _reached(p: _Problem, run: _Run) -> np.ndarray:
    """Where q puts the tool, in the target's coordinates: ``target + F(q)`` for vector targets,
    the tool's task coordinates otherwise (a spatial pose given as a matrix)."""
    if p.tgt.ndim == 2:
        return p.tgt + run.F
    return np.asarray(p.arm.tool(p.q, p.task), dtype=float)


#: Reasons after which the robust mode tries another start.
RETRY_REASONS: tuple[str, ...] = ("singular", "max_iter", "stalled", "limits")


def _pad_history(h: np.ndarray, length: int) -> np.ndarray:
    """Repeat the last entry of a history (axis 0) up to ``length`` entries."""
    if h.shape[0] >= length:
        return h
    return np.concatenate([h, np.repeat(h[-1:], length - h.shape[0], axis=0)], axis=0)
