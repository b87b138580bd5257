"""The step rules of :func:`~ikcourse.solvers.solve` and their registry: Newton, Jacobian transpose, pseudoinverse, damped least squares, Levenberg-Marquardt.

Every rule, Newton's included, is a :class:`Method` registered here in :data:`METHODS`
(the only home of the step rules and their registry; :mod:`ikcourse.solvers` re-exports
them), so ``solve(arm, target, q0, method="dls")`` runs the same loop, stopping rules and result as
Newton. With ``F = FK(θ) − x_d`` (so the task-space error is ``e = −F``) and the update
``θ ← θ − h``, the steps for the K active problems (``J`` of shape (K, m, n)) are:

``"transpose"``  ``h = α Jᵀ F`` with Buss's (2004) step length
                 ``α = ⟨F, J Jᵀ F⟩ / ⟨J Jᵀ F, J Jᵀ F⟩`` — the α that makes the predicted
                 change ``J h`` closest to ``F``. Cheap, no linear solve, but linear (slow)
                 convergence. Needs no square J.
``"pinv"``       ``h = J⁺ F`` (Moore-Penrose pseudoinverse, SVD, singular values below
                 ``rcond · σ_max`` dropped): the minimum-norm least-squares step. For
                 ``m < n`` (a redundant arm) it is ``Jᵀ (J Jᵀ)⁻¹ F``, the lecture's right
                 inverse; for ``m > n`` it is the left inverse ``(JᵀJ)⁻¹ Jᵀ F``. Near a
                 singularity ``1/σ_min`` makes the step jump.
``"dls"``        damped least squares, ``h = Jᵀ (J Jᵀ + λ² I)⁻¹ F = (JᵀJ + λ² I)⁻¹ Jᵀ F``.
                 **Convention: Buss's λ²I** — the option ``damping`` is λ, in the units of
                 the task (length), and the matrix added is λ². The simulation writes
                 ``Jᵀ(JJᵀ + λI)⁻¹``: its λ is our λ². The step obeys ``‖h‖ ≤ ‖F‖ / (2λ)``
                 (since ``σ / (σ² + λ²) ≤ 1 / (2λ)``), whatever the configuration: a bound on
                 the joint speed that holds right through a singularity.
``"lm"``         Levenberg-Marquardt: the DLS step with an adaptive damping λ_k per problem.
                 A step that lowers ‖F‖ is kept and λ shrinks (``λ ← λ / down``, towards
                 Gauss-Newton and quadratic convergence); a step that does not lower ‖F‖ is
                 undone (the next "step" moves back) and λ grows (``λ ← λ · up``), so ‖F‖
                 never increases between accepted iterates. Rejected trials and the moves
                 back count as iterations.

A problem is flagged ``"singular"`` (no step exists) by every rule here when the gradient
``JᵀF`` of ½‖F‖² vanishes while ``F ≠ 0``, ``‖JᵀF‖ ≤ rcond · ‖J‖_F · ‖F‖``: ``F`` is
orthogonal to every direction the arm can move its tool (e.g. the straight arm asked to
move along itself), and no damping changes that.

Examples
--------
>>> import numpy as np
>>> J = np.array([[[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]])          # 2 x 3: redundant
>>> F = np.array([[1.0, 2.0]])
>>> pinv_step(J, F, {}, {})[0].tolist()                          # minimum norm
[[1.0, 1.0, 0.0]]
>>> dls_step(J, F, {}, {"damping": 1.0})[0].round(4).tolist()   # shorter, same direction per axis
[[0.5, 0.8, 0.0]]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ikcourse._validate import positive_float
from ikcourse.tolerances import (DAMPING_FLOOR, GRADIENT_RCOND, PINV_RCOND, SINGULAR_RCOND,
                                 STALL_STEP)

#: Default damping λ of "dls" and of the "dls" rate law (task units, i.e. length; the
#: matrix added is λ²I). Defined here only.
DLS_DAMPING: float = 0.05
#: Starting damping λ_0 of "lm", and its update factors.
LM_DAMPING: float = 0.1
LM_UP: float = 4.0
LM_DOWN: float = 3.0
#: Smallest λ "lm" shrinks to (pure Gauss-Newton would divide by σ_min near a singularity);
#: a damped solve that is singular in floating point is redone with λ = DAMPING_FLOOR · ‖J‖_F.
LM_MIN_DAMPING: float = 1e-12
#: The largest damping whose square is a finite float.
MAX_DAMPING: float = 1e150

__all__ = ["DLS_DAMPING", "GRADIENT_RCOND", "LM_DAMPING", "LM_DOWN", "LM_MIN_DAMPING", "LM_UP",
           "METHODS", "Method", "PINV_RCOND", "SINGULAR_RCOND", "STALL_STEP", "damped_step",
           "dls_step", "lm_init", "lm_step", "newton_step", "pinv_step", "register_method",
           "transpose_step"]



# ---------------------------------------------------------------------------- the registry
StepFunction = Callable[[np.ndarray, np.ndarray, dict, dict], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Method:
    """A step rule for :func:`solve`.

    Attributes
    ----------
    name : str
    step : callable
        ``step(J, F, state, options) -> (h, singular)`` for the K active problems:
        ``J`` shape (K, m, n), ``F`` shape (K, m); returns the step ``h`` (K, n) with
        ``θ ← θ − h`` and a bool mask (K,) of problems for which no step exists.
        ``state`` is a dict of per-problem arrays (leading axis K) that the step may
        update in place; ``options`` the method's keyword options. The loop stops a
        problem as "stalled" when its step is negligible (‖h‖ ≤ STALL_STEP (1 + ‖θ‖)),
        so a method that rejects a trial step must return another step, not 0.
    square : bool
        True if the method needs m == n (Newton does).
    options : dict
        The keyword options the method accepts, with their defaults.
    init_state : callable, optional
        ``init_state(N, options) -> dict`` of per-problem arrays (leading axis N).
    kernel : callable, optional
        A faster form of ``step`` for the loop of :func:`~ikcourse.solvers.solve` (the
        built-in rules have one): ``kernel(J, F, F_norm, state, options) -> (h, h_norm,
        singular)``, given ``F_norm`` = ‖F‖ per problem (the loop has it already) and called
        inside ``np.errstate(all="ignore")``; it returns ‖h‖ per problem too, and its
        ``singular`` already flags every problem whose step is not finite (its ``h`` set to
        0, ``h_norm`` arbitrary there). ``step`` must give the same ``h`` and ``singular``.
    """

    name: str
    step: StepFunction
    square: bool = False
    options: dict = field(default_factory=dict)
    init_state: Callable[[int, dict], dict] | None = None
    kernel: Callable | None = None


#: The registry of step rules, by name. Extend it with :func:`register_method`.
METHODS: dict[str, Method] = {}


def register_method(method: Method) -> Method:
    """Add (or replace) a step rule in :data:`METHODS`; returns it.

    Examples
    --------
    >>> sorted(METHODS)
    ['dls', 'lm', 'newton', 'pinv', 'transpose']
    >>> METHODS["newton"].square, METHODS["lm"].options["up"]
    (True, 4.0)
    """
    METHODS[method.name] = method
    return method


def newton_step(J: np.ndarray, F: np.ndarray, state: dict, options: dict
                ) -> tuple[np.ndarray, np.ndarray]:
    """The Newton-Raphson step: solve ``J h = F`` by Gauss elimination, stacked.

    LU with partial pivoting, all K systems at once: 2 x 2 and 3 x 3 systems element by
    element, with LAPACK's own sequence of operations (the same bits as ``np.linalg.solve``,
    an order of magnitude faster than K LAPACK calls), larger ones in one
    ``np.linalg.solve`` call. A problem
    is flagged singular, and gets ``h = 0``, when its Jacobian is exactly singular (a zero
    pivot; for LAPACK, its ``LinAlgError`` is caught and only that problem is flagged) or when
    the step is absurdly large for the residual, ``‖F‖ ≤ rcond · ‖J‖_F · ‖h‖``, which
    happens only if σ_min(J)/σ_max(J) ≲ √n · rcond (since ‖F‖ = ‖J h‖ ≥ σ_min ‖h‖).

    Parameters
    ----------
    J : numpy.ndarray, shape (K, n, n)
    F : numpy.ndarray, shape (K, n)
    state : dict
        Unused by Newton.
    options : dict
        ``rcond`` (default :data:`SINGULAR_RCOND`).

    Returns
    -------
    h : numpy.ndarray, shape (K, n)
    singular : numpy.ndarray of bool, shape (K,)

    Examples
    --------
    >>> J = np.array([[[2.0, 0.0], [0.0, 4.0]], [[1.0, 2.0], [2.0, 4.0]]])
    >>> h, singular = newton_step(J, np.array([[2.0, 2.0], [1.0, 1.0]]), {}, {})
    >>> h.tolist(), singular.tolist()
    ([[1.0, 0.5], [0.0, 0.0]], [False, True])
    """
    with np.errstate(all="ignore"):
        h, _, singular = _newton_kernel(J, F, _row_norm(F), state, options)
    return h, singular


def _newton_kernel(J: np.ndarray, F: np.ndarray, fn: np.ndarray, state: dict, options: dict
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`newton_step` as the loop calls it (see :class:`Method`, ``kernel``): ``fn`` = ‖F‖."""
    rcond = positive_float(options.get("rcond", SINGULAR_RCOND), "rcond", allow_zero=True)
    K, n = F.shape
    exact = None
    if 0 < n <= _SMALL and K >= _SMALL_BATCH[n]:
        # LAPACK's arithmetic element by element (the same bits); an exactly singular
        # system gives a step that is not finite, flagged below
        h = _lu_solve_small(J, F)
    else:
        try:
            h = np.linalg.solve(J, F[..., None])[..., 0]
        except np.linalg.LinAlgError:  # some matrix has an exactly zero pivot
            exact = np.linalg.det(J) == 0
            h = np.zeros(F.shape)
            good = np.flatnonzero(~exact)
            if good.size:
                h[good] = np.linalg.solve(J[good], F[good][..., None])[..., 0]
    hn = _row_norm(h)
    singular = (fn <= rcond * np.sqrt(np.einsum("kij,kij->k", J, J)) * hn) & (hn > 0)
    _flag_not_finite(h, hn, singular)
    if exact is not None:
        singular |= exact
    if singular.any():
        h[singular] = 0.0
    return h, hn, singular


def _flag_not_finite(h: np.ndarray, hn: np.ndarray, singular: np.ndarray) -> None:
    """``singular |= ~_rows_finite(h)`` (in place), given ``hn`` = ‖h‖ per row: a row with a
    value that is not finite has a norm that is not finite, so only those rows are looked at
    (a finite row whose norm overflows is not flagged)."""
    if math.isfinite(np.add.reduce(hn)):      # (a sum of norms is finite when every norm is)
        return
    rows = np.flatnonzero(~np.isfinite(hn))
    if rows.size:
        singular[rows] |= ~_rows_finite(h[rows])


def _row_norm(x: np.ndarray) -> np.ndarray:
    """``np.linalg.norm(x, axis=-1)`` for x (K, d), the same bits, without its checks.

    numpy sums the squares of a short last axis (d < 8) one after the other, starting from
    the first (its pairwise sum only splits longer rows); for many rows the columns are added
    here in that order, as d vector operations over K rows instead of a slow reduction over a
    3-element axis. Few rows, or longer ones, go to numpy's own reduction."""
    if x.ndim != 2 or not 0 < x.shape[-1] < 8 or x.shape[0] < 64:
        return np.sqrt(np.add.reduce(x * x, axis=-1))
    sq = x * x
    if x.shape[-1] == 1:
        return np.sqrt(sq[:, 0])
    acc = sq[:, 0] + sq[:, 1]
    for i in range(2, x.shape[-1]):
        acc += sq[:, i]
    return np.sqrt(acc, out=acc)


def _rows_finite(x: np.ndarray) -> np.ndarray:
    """``np.all(np.isfinite(x), axis=-1)`` for x (K, d), column by column."""
    if x.ndim != 2 or x.shape[-1] == 0 or x.shape[-1] > 8 or x.shape[0] < 64:
        return np.all(np.isfinite(x), axis=-1)
    finite = np.isfinite(x)
    if x.shape[-1] == 1:
        return finite[:, 0]
    ok = finite[:, 0] & finite[:, 1]
    for i in range(2, x.shape[-1]):
        ok &= finite[:, i]
    return ok


#: Largest system that :func:`_lu_solve_small` solves element by element, and, per size, the
#: number of systems from which that is faster than one LAPACK call per system (measured on
#: 2 cores; below it, LAPACK: the same bits either way, so the choice never changes a result).
_SMALL = 3
_SMALL_BATCH = {1: 64, 2: 64, 3: 320}


def _lu_solve_small(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve K small systems ``A x = b``: A (K, s, s) with s <= 3, b (K, s); returns x (K, s).

    The arithmetic is LAPACK's ``dgesv`` as numpy calls it (OpenBLAS: left-looking LU with
    partial pivoting, the first largest pivot, multipliers scaled by the pivot's reciprocal;
    forward then back substitution, column by column) written out operation by operation over
    all K systems at once, so x has the same bits as ``np.linalg.solve(A, b[..., None])`` but
    costs a few dozen vector operations instead of K LAPACK calls. Where a pivot is exactly 0
    (an exactly singular system, where LAPACK raises) x is not finite. Call it inside
    ``np.errstate(all="ignore")``.
    """
    K, s = b.shape
    if s == 3:
        M = np.empty((3, 4, K))
        M[:, :3] = A.transpose(1, 2, 0)
        M[:, 3] = b.T
        return _lu_solve3(M).T
    if s == 1:
        return b / A[:, 0]
    c0, c1 = A[:, 0, 0], A[:, 1, 0]
    s0 = np.abs(c1) > np.abs(c0)              # rows exchanged
    u00, o = np.where(s0, c1, c0), np.where(s0, c0, c1)
    l10 = o * (1.0 / u00)
    u01 = np.where(s0, A[:, 1, 1], A[:, 0, 1])
    u11 = np.where(s0, A[:, 0, 1], A[:, 1, 1]) - l10 * u01
    f0, f1 = np.where(s0, b[:, 1], b[:, 0]), np.where(s0, b[:, 0], b[:, 1])
    x = np.empty((2, K))
    np.divide(f1 - f0 * l10, u11, out=x[1])
    np.divide(f0 - x[1] * u01, u00, out=x[0])
    return x.T


def _lu_solve3(M: np.ndarray) -> np.ndarray:
    """:func:`_lu_solve_small` for 3 x 3 systems, M (3, 4, K) the augmented rows [A | b];
    returns x (3, K). Rows are exchanged whole (the same values as LAPACK's exchanges)."""
    m = np.abs(M[:, 0])
    p1 = m[1] > m[0]                           # the first largest |a_i0| is the pivot
    p2 = m[2] > np.maximum(m[0], m[1])
    p1 &= ~p2
    R0 = np.where(p2, M[2], np.where(p1, M[1], M[0]))           # the pivot row (4, K)
    u00, u01, u02, f0 = R0
    r00 = 1.0 / u00
    # rows 1 and 2 after the exchange, eliminated: W[i] = (a_i1 - l u01, a_i2, l u02, b_i - l f0)
    # (column 2 waits: LAPACK sums l20 u02 + l21 u12)
    W = np.empty((2, 4) + u00.shape)
    for i, (swap, row) in enumerate(((p1, M[1]), (p2, M[2]))):
        B = np.where(swap, M[0], row)
        l = B[0] * r00                         # the multiplier
        np.subtract(B[1], l * u01, out=W[i, 0])
        W[i, 1] = B[2]
        np.multiply(l, u02, out=W[i, 2])
        np.subtract(B[3], l * f0, out=W[i, 3])
    t = np.abs(W[:, 0])
    q = t[1] > t[0]
    P = np.where(q, W[1], W[0])                # the second pivot row
    O = np.where(q, W[0], W[1])
    u11, t1, s1, y1 = P
    o, t2, s2, f2 = O
    l21 = o * (1.0 / u11)
    u12 = t1 - s1
    u22 = t2 - (s2 + l21 * u12)
    x = np.empty((3,) + u00.shape)
    np.divide(f2 - y1 * l21, u22, out=x[2])
    np.divide(y1 - x[2] * u12, u11, out=x[1])
    np.divide((f0 - x[2] * u02) - x[1] * u01, u00, out=x[0])
    return x


def damping_value(value: object, name: str = "damping") -> float:
    """A damping λ: finite, > 0, and small enough that λ² is a finite float (≤ :data:`MAX_DAMPING`).

    Examples
    --------
    >>> damping_value(0.1)
    0.1
    >>> damping_value(1e200)
    Traceback (most recent call last):
    ...
    ValueError: damping must be <= 1e+150 (its square must be a finite number), got 1e+200
    """
    lam = positive_float(value, name)
    if lam > MAX_DAMPING:
        raise ValueError(f"{name} must be <= {MAX_DAMPING:g} (its square must be a finite number), "
                         f"got {value!r}")
    return lam


def _no_descent(J: np.ndarray, F: np.ndarray, g: np.ndarray, rcond: float,
                fn: np.ndarray | None = None) -> np.ndarray:
    """Mask (K,) of problems whose gradient g = JᵀF vanishes while F does not (``fn``: ‖F‖)."""
    fn = _row_norm(F) if fn is None else fn
    K, m, n = J.shape
    top = float(np.abs(J).max()) if K >= 64 else math.inf
    if not math.isfinite(top):               # (few problems: the test itself)
        return _no_descent_rows(J, g, rcond, fn)
    # ‖J‖_F ≤ √(mn) max|J| and ‖g‖ ≥ |g_0| (the margin covers every rounding, the 1e-150
    # underflow): only problems below that bound can fail the test (usually none), and only
    # they are tested
    ceiling = rcond * math.sqrt(m * n) * top * (1.0 + 1e-6) * fn
    ceiling += 1e-150
    rows = np.flatnonzero(np.abs(g[:, 0]) <= ceiling)
    out = np.zeros(K, dtype=bool)
    if rows.size:
        out[rows] = _no_descent_rows(J[rows], g[rows], rcond, fn[rows])
    return out


def _no_descent_rows(J: np.ndarray, g: np.ndarray, rcond: float, fn: np.ndarray) -> np.ndarray:
    """The test of :func:`_no_descent` itself."""
    return (_row_norm(g) <= rcond * np.sqrt(np.einsum("kij,kij->k", J, J)) * fn) & (fn > 0)


def damped_step(J: np.ndarray, F: np.ndarray, damping: np.ndarray | float) -> np.ndarray:
    """The damped least-squares step ``h = Jᵀ (J Jᵀ + λ² I)⁻¹ F``, stacked, for any m, n.

    Solves the smaller of the two equivalent symmetric systems (m x m when m ≤ n, else
    ``(JᵀJ + λ²I) h = JᵀF``, n x n). For λ > 0 the matrix is positive definite, but in
    floating point λ² is lost next to ‖J‖² when λ ≲ √ε ‖J‖ (a millimetre arm with λ = 1e-12):
    such a problem, and one with λ = 0 and a rank-deficient J, is solved again with
    ``λ = DAMPING_FLOOR · ‖J‖_F`` (:mod:`ikcourse.tolerances`) — never a ``LinAlgError``.

    Parameters
    ----------
    J : numpy.ndarray, shape (K, m, n)
    F : numpy.ndarray, shape (K, m)
    damping : float or numpy.ndarray, shape (K,)
        λ (not λ²).

    Returns
    -------
    numpy.ndarray, shape (K, n)

    Examples
    --------
    >>> J = np.array([[[0.0, 0.0, 0.0], [4.0, 2.0, 1.0]]])   # the lecture's singular home position
    >>> damped_step(J, np.array([[1.0, 0.0]]), 0.1).tolist()  # asked to move along the arm: nothing
    [[0.0, 0.0, 0.0]]
    >>> bool(np.linalg.norm(damped_step(J, np.array([[0.0, 1.0]]), 0.1)) <= 1 / (2 * 0.1))
    True
    >>> bool(np.isfinite(damped_step(1e3 * J, np.array([[0.0, 1.0]]), 1e-12)).all())  # λ² lost
    True
    """
    with np.errstate(all="ignore"):
        return _damped_kernel(J, F, damping)[0]


def _damped_kernel(J: np.ndarray, F: np.ndarray, damping: np.ndarray | float
                   ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`damped_step` and the norm of each step, ``(h, ‖h‖)``; inside ``np.errstate``."""
    K, m, n = J.shape
    if isinstance(damping, np.ndarray) and damping.shape == (K,) and damping.dtype == float:
        lam = damping                         # (only read)
    elif type(damping) is float:
        lam = np.full(K, damping)
    else:
        lam = np.array(np.broadcast_to(np.asarray(damping, dtype=float), (K,)))
    h = _damped_solve(J, F, lam)
    hn = _row_norm(h)
    bad = np.zeros(K, dtype=bool)
    _flag_not_finite(h, hn, bad)
    if bad.any():
        # singular in floating point (λ² lost next to ‖J‖²): redo those problems alone, with
        # the smallest damping that keeps J Jᵀ + λ² I invertible; the others are untouched
        floor = DAMPING_FLOOR * np.linalg.norm(J[bad], axis=(-2, -1))
        lam_b = np.maximum(lam[bad], np.where(floor > 0, floor, 1.0))
        h[bad] = _damped_solve(J[bad], F[bad], lam_b)
        hn[bad] = _row_norm(h[bad])
    return h, hn


#: from this many problems :func:`_gram` adds the products row by row (K-long vectors) instead of
#: forming all of them at once (the same bits either way)
_GRAM_ROWS = 64


def _gram(J: np.ndarray, wide: bool, out: np.ndarray | None = None) -> np.ndarray:
    """``J Jᵀ`` (``wide``) or ``Jᵀ J`` of K matrices J (K, m, n), as an (s, s, K) array.

    Each entry is the sum of its products in index order, ``(p_0 + p_1) + p_2 + ...``, each
    product rounded (no fused multiply-add), whatever K: a problem's matrix does not depend on the
    rest of its batch. BLAS (which ``J @ Jᵀ`` calls once per matrix) would chain fused
    multiply-adds, and costs about four times as much for thousands of small matrices.
    """
    K, m, n = J.shape
    C = J.transpose(1, 2, 0) if wide else J.transpose(2, 1, 0)     # (s, d, K): rows of the products
    s, d = C.shape[:2]
    if out is None:
        out = np.empty((s, s, K))
    if d == 0:
        out[...] = 0.0
        return out
    if K < _GRAM_ROWS:
        P = C[:, None] * C[None, :]                                 # (s, s, d, K)
        if d == 1:
            out[...] = P[:, :, 0]
        else:
            np.add(P[:, :, 0], P[:, :, 1], out=out)
            for k in range(2, d):
                out += P[:, :, k]
        return out
    C = np.ascontiguousarray(C)
    tmp = np.empty(K)
    for i in range(s):
        for j in range(i, s):
            row = out[i, j]
            np.multiply(C[i, 0], C[j, 0], out=row)
            for k in range(1, d):
                np.multiply(C[i, k], C[j, k], out=tmp)
                row += tmp
            if j > i:
                out[j, i] = row
    return out


def _ldl_solve(G: np.ndarray, lam2: np.ndarray | float, b: np.ndarray) -> np.ndarray:
    """Solve ``(G + λ² I) y = b`` for K symmetric s x s systems, s ≤ 3: G (s, s, K) of which
    only the upper triangle is read, λ² (K,) or a float, b (s, K); returns y (s, K).

    Gaussian elimination without pivoting, symmetric (LDLᵀ): for λ > 0 a damped matrix is
    positive definite, where no pivoting is needed for stability. Element by element over the
    K systems: for 2000 3 x 3 systems 0.39x the time of partial pivoting written out the same
    way (``benchmarks/bench_numerics.py``), and
    the same operations in the same order as :func:`_ldl_solve_floats`, so a problem's bits
    do not depend on its batch. Where a pivot is 0 (λ² lost next to ‖J‖², or λ = 0 and J
    rank-deficient) y is not finite. Call it inside ``np.errstate(all="ignore")``.
    """
    s = b.shape[0]
    a00 = G[0, 0] + lam2
    if s == 1:
        return (b[0] / a00)[None]
    a01 = G[0, 1] + 0.0                           # (+ 0.0: no -0.0 from an empty row)
    l10 = a01 / a00
    z1 = b[1] - l10 * b[0]
    y = np.empty((s, a00.shape[0]))
    if s == 2:
        d1 = (G[1, 1] + lam2) - l10 * a01
        np.divide(z1, d1, out=y[1])
        np.divide(b[0] - a01 * y[1], a00, out=y[0])
        return y
    a02, a12 = G[0, 2] + 0.0, G[1, 2] + 0.0
    l20 = a02 / a00
    d1 = (G[1, 1] + lam2) - l10 * a01
    u12 = a12 - l10 * a02
    l21 = u12 / d1
    d2 = ((G[2, 2] + lam2) - l20 * a02) - l21 * u12
    z2 = (b[2] - l20 * b[0]) - l21 * z1
    np.divide(z2, d2, out=y[2])
    np.divide(z1 - u12 * y[2], d1, out=y[1])
    np.divide((b[0] - a01 * y[1]) - a02 * y[2], a00, out=y[0])
    return y


def _ldl_solve_floats(G: list, lam2: float, b: list) -> list:
    """:func:`_ldl_solve` for one system on Python floats (G s x s nested lists, b s floats):
    the same operations in the same order, each rounding alike, so the same bits. Raises
    ZeroDivisionError where a pivot is exactly 0 (the array version's result is not finite).

    Examples
    --------
    >>> _ldl_solve_floats([[4.0, 2.0], [2.0, 3.0]], 0.0, [2.0, 1.0])
    [0.5, 0.0]
    """
    s = len(b)
    a00 = G[0][0] + lam2
    if s == 1:
        return [b[0] / a00]
    a01 = G[0][1] + 0.0
    l10 = a01 / a00
    z1 = b[1] - l10 * b[0]
    if s == 2:
        y1 = z1 / ((G[1][1] + lam2) - l10 * a01)
        return [(b[0] - a01 * y1) / a00, y1]
    a02, a12 = G[0][2] + 0.0, G[1][2] + 0.0
    l20 = a02 / a00
    d1 = (G[1][1] + lam2) - l10 * a01
    u12 = a12 - l10 * a02
    l21 = u12 / d1
    d2 = ((G[2][2] + lam2) - l20 * a02) - l21 * u12
    y2 = ((b[2] - l20 * b[0]) - l21 * z1) / d2
    y1 = (z1 - u12 * y2) / d1
    return [((b[0] - a01 * y1) - a02 * y2) / a00, y1, y2]


#: below this many problems :func:`_damped_solve` solves 1 x 1 to 3 x 3 systems one by one on
#: Python floats (:func:`_ldl_solve_floats`: the same bits, without the vector operations' setup)
_LDL_FLOATS = 4


def _damped_solve(J: np.ndarray, F: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """The damped solve for K problems; NaN rows where a matrix is singular (never raises).
    Call it inside ``np.errstate(all="ignore")``."""
    K, m, n = J.shape
    lam2 = lam ** 2
    Jt = np.swapaxes(J, -1, -2)
    s = min(m, n)
    if 0 < s <= _SMALL:
        # J Jᵀ + λ² I (or Jᵀ J + λ² I), symmetric: _ldl_solve, the same bits for any K
        rhs = F if m <= n else (Jt @ F[..., None])[..., 0]           # (K, s)
        if K < _LDL_FLOATS:
            G, b, l2, h = _gram(J, m <= n).tolist(), rhs.tolist(), lam2.tolist(), np.empty((K, n))
            for k in range(K):
                try:
                    y = _ldl_solve_floats([[row[k] for row in Gi] for Gi in G], l2[k], b[k])
                except ZeroDivisionError:
                    y = [math.nan] * s
                if m > n:
                    h[k] = y
                else:         # Jᵀ y summed as below (a row of J at a time)
                    h[k] = J[k, 0] * y[0]
                    for i in range(1, m):
                        h[k] += J[k, i] * y[i]
            return h
        y = _ldl_solve(_gram(J, m <= n), lam2, rhs.T)                  # (s, K)
        if m > n:
            return y.T
        # Jᵀ y, summed in the order of the matmul's: h = Σ_i J[:, i, :] y_i
        h = J[:, 0] * y[0][:, None]
        for i in range(1, m):
            h += J[:, i] * y[i][:, None]
        return h
    A = _gram(J, m <= n).transpose(2, 0, 1).copy()
    A += 0.0
    if s:
        A.reshape(K, s * s)[:, ::s + 1] += lam2[:, None]     # the diagonal (A is contiguous)
    rhs = F[..., None] if m <= n else Jt @ F[..., None]
    try:
        y = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:      # an exactly zero pivot somewhere: one by one
        y = np.full(rhs.shape, np.nan)
        for k in range(K):
            try:
                y[k] = np.linalg.solve(A[k], rhs[k])
            except np.linalg.LinAlgError:
                pass
    return (Jt @ y)[..., 0] if m <= n else y[..., 0]


def transpose_step(J: np.ndarray, F: np.ndarray, state: dict, options: dict
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Jacobian transpose step ``h = α JᵀF`` with Buss's ``α = ⟨F, JJᵀF⟩ / ‖JJᵀF‖²``.

    Parameters
    ----------
    J : numpy.ndarray, shape (K, m, n)
    F : numpy.ndarray, shape (K, m)
    state : dict
        Unused.
    options : dict
        ``rcond`` (default :data:`GRADIENT_RCOND`).

    Returns
    -------
    h : numpy.ndarray, shape (K, n)
    singular : numpy.ndarray of bool, shape (K,)

    Examples
    --------
    >>> J = np.array([[[2.0, 0.0], [0.0, 1.0]]])
    >>> h, singular = transpose_step(J, np.array([[1.0, 0.0]]), {}, {})
    >>> h.tolist(), singular.tolist()            # along an eigen-direction α = 1/σ²: exact
    ([[0.5, 0.0]], [False])
    """
    rcond = positive_float(options.get("rcond", GRADIENT_RCOND), "rcond", allow_zero=True)
    g = np.einsum("kmn,km->kn", J, F)                  # JᵀF
    Jg = np.einsum("kmn,kn->km", J, g)                 # JJᵀF
    num = np.einsum("km,km->k", F, Jg)
    den = np.einsum("km,km->k", Jg, Jg)
    singular = _no_descent(J, F, g, rcond) | (den == 0) & (np.linalg.norm(F, axis=-1) > 0)
    with np.errstate(all="ignore"):
        alpha = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    h = alpha[:, None] * g
    if singular.any():
        h[singular] = 0.0
    return h, singular


def pinv_step(J: np.ndarray, F: np.ndarray, state: dict, options: dict
              ) -> tuple[np.ndarray, np.ndarray]:
    """Pseudoinverse step ``h = J⁺F``: the least-squares step of minimum norm, for any m, n.

    ``J⁺`` from the SVD (``numpy.linalg.pinv``, stacked), singular values below
    ``rcond · σ_max`` treated as zero.

    Parameters
    ----------
    J : numpy.ndarray, shape (K, m, n)
    F : numpy.ndarray, shape (K, m)
    state : dict
        Unused.
    options : dict
        ``rcond`` (default :data:`PINV_RCOND`): the cut-off of small singular values.

    Returns
    -------
    h : numpy.ndarray, shape (K, n)
    singular : numpy.ndarray of bool, shape (K,)
        No step exists: ``F`` is orthogonal to the range of ``J``.

    Examples
    --------
    >>> J = np.array([[[1.0, 1.0]]])                  # one equation, two joints
    >>> pinv_step(J, np.array([[2.0]]), {}, {})[0].round(12).tolist()
    [[1.0, 1.0]]
    """
    rcond = positive_float(options.get("rcond", PINV_RCOND), "rcond", allow_zero=True)
    with np.errstate(all="ignore"):
        P = np.linalg.pinv(J, rcond=rcond)
    h = np.einsum("knm,km->kn", P, F)
    g = np.einsum("kmn,km->kn", J, F)
    singular = _no_descent(J, F, g, GRADIENT_RCOND) | ~np.all(np.isfinite(h), axis=-1)
    if singular.any():
        h[singular] = 0.0
    return h, singular


def dls_step(J: np.ndarray, F: np.ndarray, state: dict, options: dict
             ) -> tuple[np.ndarray, np.ndarray]:
    """Damped least-squares step ``h = Jᵀ (JJᵀ + λ²I)⁻¹ F`` with a fixed λ (Buss's convention).

    Parameters
    ----------
    J : numpy.ndarray, shape (K, m, n)
    F : numpy.ndarray, shape (K, m)
    state : dict
        Unused.
    options : dict
        ``damping`` λ (default :data:`DLS_DAMPING`), ``rcond`` (default :data:`GRADIENT_RCOND`).

    Returns
    -------
    h : numpy.ndarray, shape (K, n)
    singular : numpy.ndarray of bool, shape (K,)

    Examples
    --------
    >>> J = np.array([[[1.0, 0.0], [0.0, 1e-9]]])             # nearly singular
    >>> h, _ = dls_step(J, np.array([[1.0, 1.0]]), {}, {"damping": 0.1})
    >>> h.round(6).tolist()                                    # no jump along the weak axis
    [[0.990099, 0.0]]
    """
    with np.errstate(all="ignore"):
        h, _, singular = _dls_kernel(J, F, _row_norm(F), state, options)
    return h, singular


def _dls_kernel(J: np.ndarray, F: np.ndarray, fn: np.ndarray, state: dict, options: dict
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`dls_step` as the loop calls it (see :class:`Method`, ``kernel``): ``fn`` = ‖F‖."""
    lam = damping_value(options.get("damping", DLS_DAMPING))
    rcond = positive_float(options.get("rcond", GRADIENT_RCOND), "rcond", allow_zero=True)
    h, hn = _damped_kernel(J, F, lam)
    g = np.einsum("kmn,km->kn", J, F)
    singular = _no_descent(J, F, g, rcond, fn)
    _flag_not_finite(h, hn, singular)
    if singular.any():
        h[singular] = 0.0
    return h, hn, singular


def lm_init(N: int, options: dict) -> dict:
    """Per-problem state of "lm": the damping λ, the error of the last accepted iterate, a flag.

    Examples
    --------
    >>> sorted(lm_init(3, {"damping": 0.1}))
    ['base_error', 'damping', 'returning']
    """
    lam = damping_value(options.get("damping", LM_DAMPING))
    return {"damping": np.full(N, lam), "base_error": np.full(N, np.inf),
            "returning": np.zeros(N, dtype=bool)}


def lm_step(J: np.ndarray, F: np.ndarray, state: dict, options: dict
            ) -> tuple[np.ndarray, np.ndarray]:
    """Levenberg-Marquardt step: DLS with a per-problem damping adapted to success.

    The loop always applies the step it is given, so a rejected trial is undone by the
    next step: if the last step did not lower ‖F‖ below the error of the last accepted
    iterate, ``h`` moves back (``h = −applied_step``) and λ grows by ``up``; otherwise λ
    shrinks by ``down`` (not below :data:`LM_MIN_DAMPING`) and ``h`` is the DLS step with
    that λ. ``state["applied_step"]`` is the step the loop really applied (after joint
    limits clipped it); the loop writes it back.

    Parameters
    ----------
    J : numpy.ndarray, shape (K, m, n)
    F : numpy.ndarray, shape (K, m)
    state : dict
        ``damping``, ``base_error``, ``returning`` (from :func:`lm_init`) and
        ``applied_step`` (added on the first call).
    options : dict
        ``damping`` (λ_0), ``up``, ``down``, ``rcond``.

    Returns
    -------
    h : numpy.ndarray, shape (K, n)
    singular : numpy.ndarray of bool, shape (K,)

    Examples
    --------
    >>> J = np.array([[[1.0, 0.0], [0.0, 1.0]]])
    >>> state = lm_init(1, {"damping": 0.1})
    >>> h, _ = lm_step(J, np.array([[1.0, 0.0]]), state, {})
    >>> h.round(4).tolist(), state["damping"].round(4).tolist()
    ([[0.9901, 0.0]], [0.1])
    """
    with np.errstate(all="ignore"):
        h, _, singular = _lm_kernel(J, F, _row_norm(F), state, options)
    return h.copy(), singular        # (the state keeps h itself)


def _lm_kernel(J: np.ndarray, F: np.ndarray, err: np.ndarray, state: dict, options: dict
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`lm_step` as the loop calls it (see :class:`Method`, ``kernel``): ``err`` = ‖F‖."""
    up = positive_float(options.get("up", LM_UP), "up")
    down = positive_float(options.get("down", LM_DOWN), "down")
    if up <= 1 or down <= 1:
        raise ValueError(f"up and down must be > 1, got up={up!r}, down={down!r}")
    rcond = positive_float(options.get("rcond", GRADIENT_RCOND), "rcond", allow_zero=True)
    K, m, n = J.shape
    if "applied_step" not in state:
        state["applied_step"] = np.zeros((K, n))
    lam, base, returning = state["damping"], state["base_error"], state["returning"]
    judged = ~returning & np.isfinite(base)
    worse = judged & (err >= base)
    better = judged & ~worse
    # λ ← λ·up where worse, λ ← max(λ / down, LM_MIN_DAMPING) where better (in place)
    np.multiply(lam, up, out=lam, where=worse)
    np.divide(lam, down, out=lam, where=better)
    np.maximum(lam, LM_MIN_DAMPING, out=lam, where=better)
    h, hn = _damped_kernel(J, F, lam)
    g = np.einsum("kmn,km->kn", J, F)
    kept = ~worse
    singular = _no_descent(J, F, g, rcond, err) & kept
    back = np.flatnonzero(worse)
    if back.size:
        h[back] = -state["applied_step"][back]
        hn[back] = _row_norm(h[back])
    np.copyto(base, err, where=kept)
    returning[...] = worse
    _flag_not_finite(h, hn, singular)
    if singular.any():
        h[singular] = 0.0
    state["applied_step"] = h        # (the loop does not change h in place)
    return h, hn, singular


# ---------------------------------------------------------------------------- registered rules
register_method(Method("newton", newton_step, square=True, options={"rcond": SINGULAR_RCOND},
                       kernel=_newton_kernel))
register_method(Method("transpose", transpose_step, options={"rcond": GRADIENT_RCOND}))
register_method(Method("pinv", pinv_step, options={"rcond": PINV_RCOND}))
register_method(Method("dls", dls_step, options={"damping": DLS_DAMPING, "rcond": GRADIENT_RCOND},
                       kernel=_dls_kernel))
register_method(Method("lm", lm_step, options={"damping": LM_DAMPING, "up": LM_UP,
                                               "down": LM_DOWN, "rcond": GRADIENT_RCOND},
                       init_state=lm_init, kernel=_lm_kernel))
