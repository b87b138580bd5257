"""Newton-Raphson with a backtracking (Armijo) line search on ½‖F‖².

Newton's direction ``d = −J⁻¹F`` is always a descent direction of ``Φ(θ) = ½‖F(θ)‖²``
(Φ, since φ is the tool angle; η is a step length, as in the course's notation table): its
slope along ``d`` is ``∇Φ·d = (JᵀF)ᵀ(−J⁻¹F) = −‖F‖² < 0``. Only the *full* step ``θ + d`` can
overshoot. A backtracking line search takes ``θ + η d`` with the largest ``η ∈ {1, β, β², …}``
that satisfies Armijo's sufficient-decrease condition

    Φ(θ + η d) ≤ Φ(θ) + c₁ η ∇Φ·d = (1 − 2 c₁ η) Φ(θ),

so near the root (where ``η = 1`` is accepted) it is plain Newton, quadratic convergence included.

The function is vectorized: ``q0`` of shape ``(..., n)`` solves every start at once (a basins map
is one call). It is a teaching companion of :func:`ikcourse.solvers.solve` (the course's solver),
kept separate so the solver layer stays one loop.

Examples
--------
>>> import numpy as np
>>> from ikcourse import PlanarArm
>>> arm = PlanarArm([2.0, 1.0, 1.0])
>>> r = newton_line_search(arm, [0.5, 3.0, 2 * np.pi / 3], [np.pi / 3, np.pi / 6, np.pi / 6])
>>> bool(r.success), int(r.iterations), [f"{e:.3f}" for e in r.errors[:3]]
(True, 5, ['0.598', '0.100', '0.003'])
>>> r.steps[:2].tolist()        # the first full step would overshoot: it is halved
[0.5, 1.0]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float, positive_int

__all__ = ["LineSearchResult", "newton_line_search", "descent_slope"]


@dataclass(frozen=True)
class LineSearchResult:
    """What :func:`newton_line_search` found, for every start of a batch.

    Attributes
    ----------
    q : ndarray, shape (..., n)
        The last iterate.
    success : ndarray of bool, shape (...)
        ``‖F(q)‖ <= tol``.
    reason : ndarray of str, shape (...)
        ``"converged"``, ``"singular"`` (J not invertible at an iterate), ``"stalled"`` (no step
        length down to ``min_step`` decreased ‖F‖ enough) or ``"max_iter"``.
    iterations : ndarray of int, shape (...)
        Newton steps taken.
    residual : ndarray, shape (...)
        ‖F(q)‖ at the last iterate.
    errors : ndarray, shape (iterations_max + 1, ...), or None
        ‖F‖ at every iterate (the last value repeated once a problem has stopped); None when
        called with ``history=False``.
    steps : ndarray, shape (iterations_max, ...), or None
        The accepted step length η of every iteration (NaN once a problem has stopped); None
        when called with ``history=False``.
    """

    q: np.ndarray
    success: np.ndarray
    reason: np.ndarray
    iterations: np.ndarray
    residual: np.ndarray
    errors: np.ndarray | None
    steps: np.ndarray | None


def descent_slope(arm, q: ArrayLike, target: ArrayLike) -> np.ndarray:
    """The slope of ½‖F‖² along Newton's direction ``−J⁻¹F`` at ``q``; equals ``−‖F‖²``.

    Parameters
    ----------
    arm : PlanarArm
        Any arm with ``residual``, ``jacobian`` and ``resolve_task`` and a square Jacobian.
    q : array_like, shape (..., n)
        Joint angles in radians.
    target : array_like, shape (m,) or (..., m)
        The target; m = n (Newton needs a square J).

    Returns
    -------
    ndarray, shape (...)
        ``∇(½‖F‖²) · (−J⁻¹F) = (JᵀF) · (−J⁻¹F)``.

    Examples
    --------
    >>> import numpy as np
    >>> from ikcourse import PlanarArm
    >>> arm, q = PlanarArm([2.0, 1.0]), np.array([0.5, 1.0])
    >>> F = arm.residual(q, [1.0, 2.0])
    >>> bool(np.isclose(descent_slope(arm, q, [1.0, 2.0]), -F @ F))
    True
    """
    q = as_float_array(q, "q", ndim_min=1)
    task = arm.resolve_task(target)
    F = arm.residual(q, target)
    J = arm.jacobian(q, task)
    d = -np.linalg.solve(J, F[..., None])[..., 0]
    grad = np.einsum("...ij,...i->...j", J, F)
    return np.einsum("...i,...i->...", grad, d)


def newton_line_search(arm, target: ArrayLike, q0: ArrayLike, *, tol: float = 1e-12,
                       max_iter: int = 50, c1: float = 1e-4, shrink: float = 0.5,
                       min_step: float = 1e-6, line_search: bool = True,
                       rcond: float = 1e-12, history: bool = True) -> LineSearchResult:
    """Newton-Raphson ``θ ← θ − η J⁻¹F`` with Armijo backtracking on ½‖F‖², batched over starts.

    Parameters
    ----------
    arm : PlanarArm
        The arm (any object with ``residual``, ``jacobian``, ``resolve_task``); J must be square.
    target : array_like, shape (m,) or (..., m)
        The target; broadcasts against ``q0``'s leading axes.
    q0 : array_like, shape (..., n)
        Start(s) in radians.
    tol : float
        Stop when ‖F‖ <= tol.
    max_iter : int
        At most this many Newton steps.
    c1 : float
        Armijo constant, 0 < c1 < 1/2.
    shrink : float
        Backtracking factor β, 0 < β < 1: η = 1, β, β², …
    min_step : float
        Give up (``"stalled"``) when η would fall below this.
    line_search : bool
        False takes the full step η = 1 always (plain Newton), for comparison.
    rcond : float
        J counts as singular where ``|det J| <= rcond · (max |J_ij|)^n``.
    history : bool
        Keep ‖F‖ and η of every iteration (``errors``, ``steps``). False keeps only the final
        ‖F‖ (``residual``): a basins map of 400 x 400 starts and 30 iterations would otherwise
        hold 78 MB of them.

    Returns
    -------
    LineSearchResult

    Raises
    ------
    ValueError
        For a non-finite ``q0`` or ``target``, a non-square task, or a parameter out of range
        (the message names it).

    Examples
    --------
    >>> import numpy as np
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0])
    >>> r = newton_line_search(arm, [1.0, 2.0], np.radians([[60, 40], [170, 100]]))
    >>> r.success.tolist(), r.reason.tolist()
    ([True, True], ['converged', 'converged'])
    >>> newton_line_search(arm, [1.0, 2.0], [0.1, 0.1], history=False).errors is None
    True
    >>> newton_line_search(arm, [1.0, 2.0], [0.1, 0.1], c1=0.7)
    Traceback (most recent call last):
    ...
    ValueError: c1 must be in (0, 0.5), got 0.7
    """
    q = as_float_array(q0, "q0", ndim_min=1)
    target = as_float_array(target, "target", ndim_min=1)
    tol = positive_float(tol, "tol")
    max_iter = positive_int(max_iter, "max_iter")
    min_step = positive_float(min_step, "min_step")
    rcond = positive_float(rcond, "rcond")
    if not 0.0 < float(c1) < 0.5:
        raise ValueError(f"c1 must be in (0, 0.5), got {c1!r}")
    if not 0.0 < float(shrink) < 1.0:
        raise ValueError(f"shrink must be in (0, 1), got {shrink!r}")
    if not isinstance(history, (bool, np.bool_)):
        raise ValueError(f"history must be True or False, got {history!r}")
    task = arm.resolve_task(target)
    if target.shape[-1] != q.shape[-1]:
        raise ValueError(f"target must have as many values as q0 has joints (Newton needs a square J), "
                         f"got target shape {target.shape} and q0 shape {q.shape}")
    batch = np.broadcast_shapes(q.shape[:-1], target.shape[:-1])
    n = q.shape[-1]
    # Flat rows, and only the rows still iterating are computed: every row's arithmetic is the
    # same as a whole-batch step would do, so the answers are those of iterating everything.
    q = np.broadcast_to(q, batch + (n,)).reshape(-1, n).copy()
    rows = target if target.ndim == 1 else np.broadcast_to(target, batch + target.shape[-1:]).reshape(q.shape[0], -1)

    def targets(at=None):                            # the targets of rows `at` (None: every row)
        return rows if rows.ndim == 1 or at is None else rows[at]

    def norm_F(q_, at=None):
        return np.linalg.norm(arm.residual(q_, targets(at), task), axis=-1)

    e = norm_F(q)
    errors, steps = ([e.copy()], []) if history else (None, None)
    reason = np.where(e > tol, "max_iter", "converged").astype("<U9")
    iterations = np.zeros(q.shape[0], dtype=int)
    live = np.flatnonzero(e > tol)                    # indices of the rows still iterating
    for _ in range(max_iter):
        if not live.size:
            break
        q_live = q[live]
        F = arm.residual(q_live, targets(live), task)
        J = arm.jacobian(q_live, task)
        scale = np.abs(J).max(axis=(-2, -1)) ** n
        singular = np.abs(np.linalg.det(J)) <= rcond * np.maximum(scale, 1e-300)
        reason[live[singular]] = "singular"
        live, q_live, F, J = live[~singular], q_live[~singular], F[~singular], J[~singular]
        d = -np.linalg.solve(J, F[..., None])[..., 0]
        phi0 = 0.5 * e[live] ** 2
        alpha = np.ones(live.size)
        q_new = q_live.copy()
        searching = np.arange(live.size)              # positions in `live` still backtracking
        while searching.size:
            trial = q_live[searching] + alpha[searching, None] * d[searching]
            phi = 0.5 * norm_F(trial, live[searching]) ** 2
            ok = (phi <= (1.0 - 2.0 * c1 * alpha[searching]) * phi0[searching]) | (not line_search)
            q_new[searching[ok]] = trial[ok]
            searching = searching[~ok]
            alpha[searching] *= shrink
            give_up = alpha[searching] < min_step
            reason[live[searching[give_up]]] = "stalled"
            alpha[searching[give_up]] = np.nan
            searching = searching[~give_up]
        moved = np.isfinite(alpha)
        live, q_new, alpha = live[moved], q_new[moved], alpha[moved]
        q[live] = q_new
        iterations[live] += 1
        e[live] = norm_F(q_new, live)
        converged = e[live] <= tol
        reason[live[converged]] = "converged"
        if history:
            errors.append(e.copy())
            step = np.full(q.shape[0], np.nan)
            step[live] = alpha
            steps.append(step)
        live = live[~converged]
    q, reason, iterations, e = (x.reshape(batch + x.shape[1:]) for x in (q, reason, iterations, e))
    if history:
        errors = np.array(errors).reshape((-1,) + batch)
        steps = np.array(steps).reshape((-1,) + batch) if steps else np.zeros((0,) + batch)
    return LineSearchResult(q=q, success=reason == "converged", reason=reason, iterations=iterations,
                            residual=e, errors=errors, steps=steps)
