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
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, choice, positive_float, positive_int
from ikcourse.arm import PlanarArm

REASONS: tuple[str, ...] = ("converged", "singular", "max_iter", "stalled", "unreachable")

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
        Number of steps taken.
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
        Number of starts tried (1: no restarts).
    method : str
        The step rule used.
    tol : float
        The tolerance ``success`` was judged by.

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
            flat = [_message(r, i, e, p) for r, i, e, p in zip(
                np.ravel(self.reason), np.ravel(self.iterations), np.ravel(self.residual),
                self.reached.reshape(-1, self.reached.shape[-1]))]
            return np.array(flat, dtype=object).reshape(np.shape(self.reason))
        return _message(self.reason, self.iterations, self.residual, self.reached)


def _message(reason: str, iterations: int, residual: float, reached: np.ndarray) -> str:
    point = "(" + ", ".join(f"{v:.4f}" for v in reached) + ")"
    if reason == "converged":
        return f"converged in {int(iterations)} iterations, residual {residual:.1e}"
    if reason == "unreachable":
        return (f"unreachable: no configuration reaches the target; the closest point, {point}, "
                f"is {residual:.4f} away")
    if reason == "singular":
        return (f"singular: the Jacobian became singular after {int(iterations)} iterations "
                f"at {point}, residual {residual:.2e}; no Newton step exists there")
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
    >>> sorted(METHODS)[:1]
    ['newton']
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


# ---------------------------------------------------------------------------- solve
def solve(arm: Any, target: ArrayLike, q0: ArrayLike, method: str = "newton",
          task: str | None = None, tol: float = 1e-12, max_iter: int = 50, *,
          history: bool | None = None,
          reachability: ReachabilityHook | None = default_reachability,
          **options: Any) -> IKResult:
    """Solve ``FK(θ) = target`` numerically, for one problem or a batch.

    Parameters
    ----------
    arm : PlanarArm or any object with ``n``, ``resolve_task``, ``residual``, ``jacobian``
    target : array_like, shape (m,) or B + (m,)
        Desired ``(x, y)`` (position task) or ``(x, y, φ)`` (pose task) for a PlanarArm.
    q0 : array_like, shape (n,) or B + (n,)
        Start configuration(s), radians; broadcasts against ``target``'s leading axes.
    method : str
        A name in :data:`METHODS` (``"newton"``).
    task : str, optional
        Inferred from the target by the arm (2 values → position, 3 → pose).
    tol : float
        Success means ‖F(θ)‖ ≤ tol (Euclidean norm of the residual).
    max_iter : int
        At most this many steps (0: only evaluate the start).
    history : bool, optional
        Record the iterates and errors; default True for one problem, False for a batch.
    reachability : callable or None
        ``reachability(arm, target (N, m), task) -> Reachability | None``; targets farther
        than ``tol`` from the reachable set are reported "unreachable" without iterating,
        with ``q`` the closest configuration. None skips the check.
    **options
        Options of the method (Newton: ``rcond``, the singularity threshold).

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
    """
    method = choice(method, "method", tuple(METHODS))
    rule = METHODS[method]
    tol = positive_float(tol, "tol")
    max_iter = positive_int(max_iter, "max_iter", minimum=0)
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

    F = np.array(arm.residual(q, tgt, task), dtype=float)   # (N, m), kept up to date
    m_rows = F.shape[-1]
    if rule.square and m_rows != n:
        raise ValueError(
            f"method={method!r} needs a square Jacobian, but task={task!r} has m={m_rows} rows "
            f"and the arm n={n} joints; use method='pinv' or method='dls' for m != n")

    err = np.linalg.norm(F, axis=-1)
    iterations = np.zeros(N, dtype=int)
    reason = np.full(N, "max_iter", dtype="<U32")   # room for reasons a later method adds
    done = np.zeros(N, dtype=bool)

    # arm-specific reachability: unreachable targets are not iterated
    if reachability is not None:
        answer = reachability(arm, tgt, task)
        if answer is not None:
            far = np.asarray(answer.distance) > tol
            if far.any():
                q[far] = np.asarray(answer.closest_q)[far]
                reason[far] = "unreachable"
                done |= far
                F[far] = arm.residual(q[far], tgt[far], task)
                err[far] = np.linalg.norm(F[far], axis=-1)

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
        for key, val in sub.items():
            state[key][active] = val
        singular = singular | ~np.all(np.isfinite(h), axis=-1)
        tiny = ~singular & (np.linalg.norm(h, axis=-1)
                            <= STALL_STEP * (1.0 + np.linalg.norm(qa, axis=-1)))
        reason[active[singular]] = "singular"
        reason[active[tiny]] = "stalled"
        go = ~(singular | tiny)
        stepped = active[go]
        q[stepped] = qa[go] - h[go]
        iterations[stepped] += 1
        F[stepped] = arm.residual(q[stepped], tgt[stepped], task)
        err[stepped] = np.linalg.norm(F[stepped], axis=-1)
        active = stepped
        if record:
            hist_q.append(q.copy())
            hist_e.append(err.copy())

    residual = err
    success = reason == "converged"
    reached = tgt + F
    hq = np.stack(hist_q) if record else None
    he = np.stack(hist_e) if record else None
    if not batched:
        k = int(iterations[0])
        return IKResult(q=q[0], success=bool(success[0]), iterations=k,
                        residual=float(residual[0]), reason=str(reason[0]),
                        history=None if hq is None else hq[:k + 1, 0],
                        errors=None if he is None else he[:k + 1, 0],
                        reached=reached[0], attempts=1, method=method, tol=tol)
    return IKResult(q=q.reshape(batch_shape + (n,)), success=success.reshape(batch_shape),
                    iterations=iterations.reshape(batch_shape),
                    residual=residual.reshape(batch_shape), reason=reason.reshape(batch_shape),
                    history=None if hq is None else hq.reshape((-1,) + batch_shape + (n,)),
                    errors=None if he is None else he.reshape((-1,) + batch_shape),
                    reached=reached.reshape(batch_shape + (m,)),
                    attempts=np.ones(batch_shape, dtype=int), method=method, tol=tol)
