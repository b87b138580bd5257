"""Step rules beyond Newton: Jacobian transpose, pseudoinverse, damped least squares, Levenberg-Marquardt.

Every rule is a :class:`~ikcourse.solvers.Method` registered in
:data:`~ikcourse.solvers.METHODS` (importing :mod:`ikcourse.solvers` registers them), so
``solve(arm, target, q0, method="dls")`` runs the same loop, stopping rules and result as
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

import numpy as np

from ikcourse._validate import positive_float

#: Default damping λ of "dls" (task units, i.e. length; the matrix added is λ²I).
DLS_DAMPING: float = 0.05
#: Starting damping λ_0 of "lm", and its update factors.
LM_DAMPING: float = 0.1
LM_UP: float = 4.0
LM_DOWN: float = 3.0
#: Smallest λ "lm" uses (pure Gauss-Newton would divide by σ_min near a singularity).
LM_MIN_DAMPING: float = 1e-12
#: A gradient JᵀF this small relative to ‖J‖_F ‖F‖ means "no descent direction".
GRADIENT_RCOND: float = 1e-13
#: "pinv" drops singular values below this times the largest.
PINV_RCOND: float = 1e-12


def _no_descent(J: np.ndarray, F: np.ndarray, g: np.ndarray, rcond: float) -> np.ndarray:
    """Mask (K,) of problems whose gradient g = JᵀF vanishes while F does not."""
    fn = np.linalg.norm(F, axis=-1)
    return (np.linalg.norm(g, axis=-1) <= rcond * np.linalg.norm(J, axis=(-2, -1)) * fn) & (fn > 0)


def damped_step(J: np.ndarray, F: np.ndarray, damping: np.ndarray | float) -> np.ndarray:
    """The damped least-squares step ``h = Jᵀ (J Jᵀ + λ² I)⁻¹ F``, stacked, for any m, n.

    Solves the smaller of the two equivalent symmetric systems (m x m when m ≤ n, else
    ``(JᵀJ + λ²I) h = JᵀF``, n x n). For λ > 0 the matrix is positive definite, so the solve
    never fails; λ = 0 is allowed only for Jacobians of full rank.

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
    """
    K, m, n = J.shape
    lam2 = (np.broadcast_to(np.asarray(damping, dtype=float), (K,)) ** 2)[:, None, None]
    Jt = np.swapaxes(J, -1, -2)
    with np.errstate(all="ignore"):
        if m <= n:
            A = J @ Jt + lam2 * np.eye(m)
            y = np.linalg.solve(A, F[..., None])
            return (Jt @ y)[..., 0]
        A = Jt @ J + lam2 * np.eye(n)
        return np.linalg.solve(A, Jt @ F[..., None])[..., 0]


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
    lam = positive_float(options.get("damping", DLS_DAMPING), "damping")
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
    lam = positive_float(options.get("damping", LM_DAMPING), "damping")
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
