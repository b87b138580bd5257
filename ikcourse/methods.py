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
    """

    name: str
    step: StepFunction
    square: bool = False
    options: dict = field(default_factory=dict)
    init_state: Callable[[int, dict], dict] | None = None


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

    All K systems go to one ``np.linalg.solve`` call (LU with partial pivoting). A problem
    is flagged singular, and gets ``h = 0``, when its Jacobian is exactly singular (a zero
    pivot: LAPACK's ``LinAlgError`` is caught and only that problem is flagged) or when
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
    rcond = positive_float(options.get("rcond", SINGULAR_RCOND), "rcond", allow_zero=True)
    singular = np.zeros(F.shape[0], dtype=bool)
    h = np.zeros(F.shape)
    with np.errstate(all="ignore"):
        try:
            h = np.linalg.solve(J, F[..., None])[..., 0]
        except np.linalg.LinAlgError:  # some matrix has an exactly zero pivot
            exact = np.linalg.det(J) == 0
            singular |= exact
            good = np.flatnonzero(~exact)
            if good.size:
                h[good] = np.linalg.solve(J[good], F[good][..., None])[..., 0]
        size = np.linalg.norm(h, axis=-1)
        huge = np.linalg.norm(F, axis=-1) <= rcond * np.linalg.norm(J, axis=(-2, -1)) * size
        singular |= (huge & (size > 0)) | ~np.all(np.isfinite(h), axis=-1)
    h[singular] = 0.0
    return h, singular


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


def _no_descent(J: np.ndarray, F: np.ndarray, g: np.ndarray, rcond: float) -> np.ndarray:
    """Mask (K,) of problems whose gradient g = JᵀF vanishes while F does not."""
    fn = np.linalg.norm(F, axis=-1)
    return (np.linalg.norm(g, axis=-1) <= rcond * np.linalg.norm(J, axis=(-2, -1)) * fn) & (fn > 0)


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
    K, m, n = J.shape
    lam = np.array(np.broadcast_to(np.asarray(damping, dtype=float), (K,)))
    h = _damped_solve(J, F, lam)
    bad = ~np.all(np.isfinite(h), axis=-1)
    if bad.any():
        # singular in floating point (λ² lost next to ‖J‖²): redo those problems alone, with
        # the smallest damping that keeps J Jᵀ + λ² I invertible; the others are untouched
        floor = DAMPING_FLOOR * np.linalg.norm(J[bad], axis=(-2, -1))
        lam_b = np.maximum(lam[bad], np.where(floor > 0, floor, 1.0))
        h[bad] = _damped_solve(J[bad], F[bad], lam_b)
    return h


def _damped_solve(J: np.ndarray, F: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """The damped solve for K problems; NaN rows where a matrix is singular (never raises)."""
    K, m, n = J.shape
    lam2 = (lam ** 2)[:, None, None]
    Jt = np.swapaxes(J, -1, -2)
    with np.errstate(all="ignore"):
        A = J @ Jt + lam2 * np.eye(m) if m <= n else Jt @ J + lam2 * np.eye(n)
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
    lam = damping_value(options.get("damping", DLS_DAMPING))
    rcond = positive_float(options.get("rcond", GRADIENT_RCOND), "rcond", allow_zero=True)
    h = damped_step(J, F, lam)
    g = np.einsum("kmn,km->kn", J, F)
    singular = _no_descent(J, F, g, rcond) | ~np.all(np.isfinite(h), axis=-1)
    h[singular] = 0.0
    return h, singular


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
    up = positive_float(options.get("up", LM_UP), "up")
    down = positive_float(options.get("down", LM_DOWN), "down")
    if up <= 1 or down <= 1:
        raise ValueError(f"up and down must be > 1, got up={up!r}, down={down!r}")
    rcond = positive_float(options.get("rcond", GRADIENT_RCOND), "rcond", allow_zero=True)
    K, m, n = J.shape
    err = np.linalg.norm(F, axis=-1)
    if "applied_step" not in state:
        state["applied_step"] = np.zeros((K, n))
    lam, base, returning = state["damping"], state["base_error"], state["returning"]
    judged = ~returning & np.isfinite(base)
    worse = judged & (err >= base)
    better = judged & ~worse
    lam[worse] *= up
    lam[better] = np.maximum(lam[better] / down, LM_MIN_DAMPING)
    h = damped_step(J, F, lam)
    g = np.einsum("kmn,km->kn", J, F)
    singular = _no_descent(J, F, g, rcond) & ~worse
    h[worse] = -state["applied_step"][worse]
    base[~worse] = err[~worse]
    returning[:] = worse
    singular |= ~np.all(np.isfinite(h), axis=-1)
    h[singular] = 0.0
    state["applied_step"] = h.copy()
    return h, singular


# ---------------------------------------------------------------------------- registered rules
register_method(Method("newton", newton_step, square=True, options={"rcond": SINGULAR_RCOND}))
register_method(Method("transpose", transpose_step, options={"rcond": GRADIENT_RCOND}))
register_method(Method("pinv", pinv_step, options={"rcond": PINV_RCOND}))
register_method(Method("dls", dls_step, options={"damping": DLS_DAMPING, "rcond": GRADIENT_RCOND}))
register_method(Method("lm", lm_step, options={"damping": LM_DAMPING, "up": LM_UP,
                                               "down": LM_DOWN, "rcond": GRADIENT_RCOND},
                       init_state=lm_init))
