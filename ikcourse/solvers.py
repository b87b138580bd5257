"""Numerical inverse kinematics: :func:`solve` and its result, :class:`IKResult`.

The iteration is Newton-Raphson on the residual ``F(θ) = FK(θ) − x_d``::

    θ_{k+1} = θ_k − h_k,   J(θ_k) h_k = F(θ_k)

where the linear system is solved by Gauss elimination (``np.linalg.solve``), never by
forming ``J⁻¹``. The loop is generic:

* **over arm types** – :func:`solve` only uses ``arm.n``, ``arm.resolve_task(target, task)``,
  ``arm.residual(q, target, task)`` (shape ``(..., m)``) and ``arm.jacobian(q, task)``
  (shape ``(..., m, n)``). Whether a target can be reached at all is arm-specific and is
  asked of an optional hook (:func:`default_reachability`), which may answer "unknown".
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

from dataclasses import dataclass, field
from typing import Any, Callable, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ikcourse import methods as _methods
from ikcourse import seeding as _seeding
from ikcourse._validate import as_float_array, choice, positive_float, positive_int
from ikcourse.arm import PlanarArm, wrap_angle

REASONS: tuple[str, ...] = ("converged", "singular", "max_iter", "stalled", "unreachable", "limits")

#: Newton flags a Jacobian "singular" when its step h satisfies ‖F‖ ≤ SINGULAR_RCOND · ‖J‖_F · ‖h‖
#: (an amplification only a reciprocal condition number ≲ this allows), or a pivot is exactly 0.
SINGULAR_RCOND: float = 1e-13

#: A step shorter than this (relative to 1 + ‖θ‖) counts as no progress ("stalled").
STALL_STEP: float = 4 * np.finfo(float).eps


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
            flat = [_message(r, i, e, p, self.method) for r, i, e, p in zip(
                np.ravel(self.reason), np.ravel(self.iterations), np.ravel(self.residual),
                self.reached.reshape(-1, self.reached.shape[-1]))]
            return np.array(flat, dtype=object).reshape(np.shape(self.reason))
        return _message(self.reason, self.iterations, self.residual, self.reached, self.method)


def _message(reason: str, iterations: int, residual: float, reached: np.ndarray,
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


# ---------------------------------------------------------------------------- methods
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


register_method(Method("newton", newton_step, square=True, options={"rcond": SINGULAR_RCOND}))


# ---------------------------------------------------------------------------- reachability
class Reachability(NamedTuple):
    """An arm's answer to "can these targets be reached?".

    Attributes
    ----------
    distance : numpy.ndarray, shape (N,)
        Distance from each target to the closest reachable target (0 if reachable).
    closest_q : numpy.ndarray, shape (N, n)
        For an unreachable target, a configuration reaching the closest reachable target
        (for a reachable one any finite configuration: it is not used).
    """

    distance: np.ndarray
    closest_q: np.ndarray


ReachabilityHook = Callable[[Any, np.ndarray, str], "Reachability | None"]


def _annulus_closest(lengths: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from points ``p`` (N, 2) to the workspace annulus of a planar chain, and a
    configuration (N, k) reaching the closest annulus point."""
    k = lengths.size
    r = np.hypot(p[:, 0], p[:, 1])
    alpha = np.arctan2(p[:, 1], p[:, 0])
    if k == 0:
        return r, np.zeros((p.shape[0], 0))
    total = float(lengths.sum())
    longest = int(np.argmax(lengths))
    r_min = max(0.0, 2.0 * float(lengths[longest]) - total)
    distance = np.maximum(r - total, 0.0) + np.maximum(r_min - r, 0.0)
    # outside: all links stretched towards the target; inside: the longest link towards it,
    # every other link folded back (absolute angles alpha + pi); anywhere else: unused
    folded = np.full(k, np.pi)
    folded[longest] = 0.0
    inner = r < r_min
    phi = alpha[:, None] + np.where(inner[:, None], folded, 0.0)
    q = np.diff(phi, axis=-1, prepend=0.0)
    return distance, q


def planar_reachability(arm: PlanarArm, target: np.ndarray, task: str) -> Reachability:
    """Reachability of targets for a :class:`~ikcourse.arm.PlanarArm`.

    * position: the tip must lie in the annulus ``r_min ≤ ‖(x, y)‖ ≤ r_max``;
    * pose: the wrist ``(x, y) − L_n (cos φ, sin φ)`` must be reachable by the first
      n − 1 links (for one link: the wrist is the base). The closest pose keeps φ.

    Parameters
    ----------
    arm : PlanarArm
    target : numpy.ndarray, shape (N, 2) or (N, 3)
    task : {"position", "pose"}

    Returns
    -------
    Reachability

    Examples
    --------
    >>> arm = PlanarArm([2.0, 1.0])
    >>> r = planar_reachability(arm, np.array([[5.0, 0.0], [0.5, 0.0], [2.0, 0.0]]), "position")
    >>> r.distance.tolist()
    [2.0, 0.5, 0.0]
    >>> arm.fk(r.closest_q[:2]).round(6).tolist()
    [[3.0, 0.0], [1.0, 0.0]]
    """
    lengths = arm.lengths
    if task == "position":
        return Reachability(*_annulus_closest(lengths, target[:, :2]))
    phi = target[:, 2]
    wrist = target[:, :2] - lengths[-1] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    distance, q_sub = _annulus_closest(lengths[:-1], wrist)
    q_last = phi - q_sub.sum(axis=-1)
    return Reachability(distance, np.concatenate([q_sub, q_last[:, None]], axis=-1))


def default_reachability(arm: Any, target: np.ndarray, task: str) -> Reachability | None:
    """The reachability hook :func:`solve` uses unless told otherwise.

    Asks ``arm.reachability(target, task)`` if the arm defines it, uses
    :func:`planar_reachability` for a :class:`~ikcourse.arm.PlanarArm`, and otherwise
    returns None ("unknown": the solver then just iterates).

    Examples
    --------
    >>> default_reachability(object(), np.zeros((1, 2)), "position") is None
    True
    """
    hook = getattr(arm, "reachability", None)
    if callable(hook):
        return hook(target, task)
    if isinstance(arm, PlanarArm):
        return planar_reachability(arm, target, task)
    return None


# ---------------------------------------------------------------------------- the other methods
register_method(Method("transpose", _methods.transpose_step,
                       options={"rcond": _methods.GRADIENT_RCOND}))
register_method(Method("pinv", _methods.pinv_step, options={"rcond": _methods.PINV_RCOND}))
register_method(Method("dls", _methods.dls_step,
                       options={"damping": _methods.DLS_DAMPING, "rcond": _methods.GRADIENT_RCOND}))
register_method(Method("lm", _methods.lm_step,
                       options={"damping": _methods.LM_DAMPING, "up": _methods.LM_UP,
                                "down": _methods.LM_DOWN, "rcond": _methods.GRADIENT_RCOND},
                       init_state=_methods.lm_init))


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
    ``(F, err, iterations, hist_q, hist_e)``; ``reason`` is filled in place."""
    N = q.shape[0]
    F = np.array(arm.residual(q, tgt, task), dtype=float)   # (N, m), kept up to date
    err = np.linalg.norm(F, axis=-1)
    iterations = np.zeros(N, dtype=int)
    state = rule.init_state(N, opts) if rule.init_state is not None else {}
    hist_q = [q.copy()] if record else None
    hist_e = [err.copy()] if record else None
    active = np.flatnonzero(~done)
    for k in range(max_iter + 1):
        if active.size == 0:
            break
        conv = err[active] <= tol
        if conv.any():
            reason[active[conv]] = "converged"
            active = active[~conv]
        if k == max_iter or active.size == 0:
            break  # the rest keep reason "max_iter"
        qa = q[active]
        J = np.asarray(arm.jacobian(qa, task), dtype=float)
        sub = {key: val[active] for key, val in state.items()}
        h, singular = rule.step(J, F[active], sub, opts)
        singular = singular | ~np.all(np.isfinite(h), axis=-1)
        small = STALL_STEP * (1.0 + np.linalg.norm(qa, axis=-1))
        tiny = ~singular & (np.linalg.norm(h, axis=-1) <= small)
        if limits is None:
            q_new = qa - h
            blocked = np.zeros_like(tiny)
        else:
            q_new = np.clip(qa - h, limits[0], limits[1])
            blocked = ~singular & ~tiny & (np.linalg.norm(qa - q_new, axis=-1) <= small)
            if "applied_step" in sub:
                sub["applied_step"] = qa - q_new
        for key, val in sub.items():
            if key not in state:      # a step may add per-problem arrays on its first call
                state[key] = np.zeros((N,) + val.shape[1:], dtype=val.dtype)
            state[key][active] = val
        reason[active[singular]] = "singular"
        reason[active[tiny]] = "stalled"
        reason[active[blocked]] = "limits"
        go = ~(singular | tiny | blocked)
        stepped = active[go]
        q[stepped] = q_new[go]
        iterations[stepped] += 1
        F[stepped] = arm.residual(q[stepped], tgt[stepped], task)
        err[stepped] = np.linalg.norm(F[stepped], axis=-1)
        active = stepped
        if record:
            hist_q.append(q.copy())
            hist_e.append(err.copy())
    if limits is not None:
        # stopped for another reason with a joint pressed against a finite limit
        lo, hi = limits
        at = np.any(np.isclose(q, lo, rtol=0, atol=1e-12) | np.isclose(q, hi, rtol=0, atol=1e-12),
                    axis=-1)
        reason[np.isin(reason, ("max_iter", "stalled")) & at] = "limits"
    return F, err, iterations, hist_q, hist_e


#: Reasons after which the robust mode tries another start.
RETRY_REASONS: tuple[str, ...] = ("singular", "max_iter", "stalled", "limits")


def _pad_history(h: np.ndarray, length: int) -> np.ndarray:
    """Repeat the last entry of a history (axis 0) up to ``length`` entries."""
    if h.shape[0] >= length:
        return h
    return np.concatenate([h, np.repeat(h[-1:], length - h.shape[0], axis=0)], axis=0)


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
    arm : PlanarArm or any object with ``n``, ``resolve_task``, ``residual``, ``jacobian``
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
        ``reachability(arm, target (N, m), task) -> Reachability | None``; targets farther
        than ``tol`` from the reachable set are reported "unreachable" without iterating,
        with ``q`` the closest configuration (with ``bounds``: shifted by 2π into the limits;
        if it does not fit them, ``q`` is where the projected iteration from ``q0`` gets,
        still reported "unreachable"). None skips the check.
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
        Use closed-form solutions as restart points where they exist (2-link position,
        3-link pose: :func:`ikcourse.seeding.closed_form_candidates`).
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
    opts = {**rule.options, **options}
    if history is not None and not isinstance(history, bool):
        raise ValueError(f"history must be True, False or None, got {history!r}")

    target = as_float_array(target, "target", ndim_min=1)
    task = arm.resolve_task(target, task)
    n = int(arm.n)
    q0 = as_float_array(q0, "q0", last_dim=n, ndim_min=1)
    limits = as_bounds(bounds, n)
    if limits is not None and np.any((q0 < limits[0]) | (q0 > limits[1])):
        raise ValueError(f"q0 must lie within the joint limits bounds, got q0={q0.tolist()} "
                         f"for bounds={np.stack(limits, axis=-1).tolist()}")
    try:
        batch_shape = np.broadcast_shapes(target.shape[:-1], q0.shape[:-1])
    except ValueError as exc:
        raise ValueError(f"target {target.shape} and q0 {q0.shape} have leading shapes that "
                         f"do not broadcast") from exc
    batched = len(batch_shape) > 0
    record = (not batched) if history is None else history
    N = int(np.prod(batch_shape)) if batched else 1
    m = target.shape[-1]
    tgt = np.broadcast_to(target, batch_shape + (m,)).reshape(N, m)
    q = np.broadcast_to(q0, batch_shape + (n,)).reshape(N, n).copy()

    F0 = np.array(arm.residual(q[:1], tgt[:1], task), dtype=float)
    m_rows = F0.shape[-1]
    if rule.square and m_rows != n:
        raise ValueError(
            f"method={method!r} needs a square Jacobian, but task={task!r} has m={m_rows} rows "
            f"and the arm n={n} joints; use method='pinv' or method='dls' for m != n")

    reason = np.full(N, "max_iter", dtype="<U32")   # room for reasons a later method adds
    done = np.zeros(N, dtype=bool)
    far_unfit = np.zeros(N, dtype=bool)     # unreachable, closest point outside the limits

    # arm-specific reachability: unreachable targets are not iterated
    if reachability is not None:
        answer = reachability(arm, tgt, task)
        if answer is not None:
            far = np.asarray(answer.distance) > tol
            if far.any():
                closest = np.asarray(answer.closest_q, dtype=float)[far]
                if limits is not None:
                    # the closest configuration, if some 2π shift fits the limits; else the
                    # projected iteration from q0 finds the closest it can (still unreachable)
                    closest, fits = _seeding.shift_into_bounds(closest, limits[0], limits[1])
                    idx = np.flatnonzero(far)
                    far_unfit[idx[~fits]] = True
                    far[idx[~fits]] = False
                    closest = closest[fits]
                q[far] = closest
                reason[far] = "unreachable"
                done |= far

    # closed-form solutions: restart points, and a proof when all of them violate the limits
    candidates = None
    if closed_form and (restarts > 0 or limits is not None) and (~done).any():
        candidates = _seeding.closed_form_candidates(arm, tgt, task, tol)
    proven = np.zeros(N, dtype=bool)
    if candidates is not None:
        cand_q, cand_ok = candidates
        if limits is not None:
            cand_q, inside = _seeding.shift_into_bounds(cand_q, limits[0], limits[1])
            cand_ok = cand_ok & inside
        # nearest to the start first
        dist = np.linalg.norm(wrap_angle(cand_q - q[:, None, :]), axis=-1)
        order = np.argsort(np.where(cand_ok, dist, np.inf), axis=-1, kind="stable")
        cand_q = np.take_along_axis(cand_q, order[..., None], axis=1)
        cand_ok = np.take_along_axis(cand_ok, order, axis=1)
        proven = ~done & ~far_unfit & ~cand_ok.any(axis=-1) if limits is not None else proven
        candidates = (cand_q, cand_ok)

    F, err, iterations, hq, he = _iterate(arm, tgt, q, task, rule, opts, tol, max_iter, record,
                                          reason, done.copy(), limits)
    attempts = np.ones(N, dtype=int)
    total = iterations.copy()
    if record:
        hq, he = np.stack(hq), np.stack(he)

    if restarts > 0:
        starts = _seeding.random_starts(n, restarts, seed, limits)
        n_cand = candidates[1].sum(axis=-1) if candidates is not None else np.zeros(N, dtype=int)
        for r in range(1, restarts + 1):
            retry = np.flatnonzero(np.isin(reason, RETRY_REASONS) & ~proven & ~far_unfit)
            if retry.size == 0:
                break
            q_r = np.empty((retry.size, n))
            use_cand = n_cand[retry] >= r
            if use_cand.any():
                q_r[use_cand] = candidates[0][retry[use_cand], r - 1]
            rand = ~use_cand
            if rand.any():
                q_r[rand] = starts[(r - 1 - n_cand[retry[rand]])]
            reason_r = np.full(retry.size, "max_iter", dtype="<U11")
            F_r, err_r, it_r, hq_r, he_r = _iterate(
                arm, tgt[retry], q_r, task, rule, opts, tol, max_iter, record, reason_r,
                np.zeros(retry.size, dtype=bool), limits)
            q[retry], F[retry], err[retry] = q_r, F_r, err_r
            reason[retry], iterations[retry] = reason_r, it_r
            total[retry] += it_r
            attempts[retry] += 1
            if record:
                hq_r, he_r = np.stack(hq_r), np.stack(he_r)
                length = max(hq.shape[0], hq_r.shape[0])
                hq, he = _pad_history(hq, length), _pad_history(he, length)
                hq[:, retry] = _pad_history(hq_r, length)
                he[:, retry] = _pad_history(he_r, length)
    reason[proven & (reason != "converged")] = "limits"
    reason[far_unfit] = "unreachable"

    residual = err
    success = reason == "converged"
    reached = tgt + F
    if not batched:
        k = int(iterations[0])
        return IKResult(q=q[0], success=bool(success[0]), iterations=k,
                        residual=float(residual[0]), reason=str(reason[0]),
                        history=None if hq is None else hq[:k + 1, 0],
                        errors=None if he is None else he[:k + 1, 0],
                        reached=reached[0], attempts=int(attempts[0]), method=method, tol=tol,
                        total_iterations=int(total[0]))
    if record:
        length = int(iterations.max()) + 1
        hq, he = hq[:length], he[:length]
    return IKResult(q=q.reshape(batch_shape + (n,)), success=success.reshape(batch_shape),
                    iterations=iterations.reshape(batch_shape),
                    residual=residual.reshape(batch_shape), reason=reason.reshape(batch_shape),
                    history=None if hq is None else hq.reshape((-1,) + batch_shape + (n,)),
                    errors=None if he is None else he.reshape((-1,) + batch_shape),
                    reached=reached.reshape(batch_shape + (m,)),
                    attempts=attempts.reshape(batch_shape), method=method, tol=tol,
                    total_iterations=total.reshape(batch_shape))
