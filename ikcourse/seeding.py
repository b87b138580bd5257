"""Where the robust mode of :func:`~ikcourse.solvers.solve` restarts: closed-form seeds and seeded random starts.

* :func:`closed_form_candidates` — the exact solutions of the arms that have a closed form
  (2-link position task: :func:`~ikcourse.geometric.two_link_ik`, both branches; 3-link pose
  task: :func:`~ikcourse.geometric.three_link_pose_ik`), or ``None``. An arm of another
  type may offer ``arm.closed_form_ik(target, task)`` returning the same pair.
* :func:`shift_into_bounds` — a revolute joint angle means the same thing plus any multiple
  of 2π: move each candidate into the joint limits if some shift does.
* :func:`random_starts` — ``K`` starts drawn once with ``np.random.default_rng(seed)``,
  uniform inside the limits (in [−π, π) for a free joint).

Examples
--------
>>> import numpy as np
>>> from ikcourse import PlanarArm
>>> q, ok = closed_form_candidates(PlanarArm([1.0, 1.0]), np.array([[1.0, 1.0]]), "position")
>>> np.degrees(q).round(6).tolist(), ok.tolist()
([[[0.0, 90.0], [90.0, -90.0]]], [[True, True]])
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ikcourse.arm import PlanarArm
from ikcourse.geometric import DEFAULT_TOL, three_link_pose_ik, two_link_ik

TWO_PI = 2.0 * np.pi


def closed_form_candidates(arm: Any, target: np.ndarray, task: str, tol: float = 0.0
                           ) -> tuple[np.ndarray, np.ndarray] | None:
    """Closed-form IK solutions of a batch of targets, where the arm has a closed form.

    Parameters
    ----------
    arm : PlanarArm (or an object with ``closed_form_ik(target, task)``)
    target : numpy.ndarray, shape (N, m)
    task : str
    tol : float
        The solver's tolerance: targets up to ``tol`` outside the workspace (counted
        reachable by the solver) are solved as if on its boundary.

    Returns
    -------
    (q, ok) or None
        ``q`` shape (N, S, n): S candidate configurations per target (2 elbow branches);
        ``ok`` shape (N, S): the candidate exists (False for unreachable targets).
        None when no closed form is known for this arm and task.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> q, ok = closed_form_candidates(arm, np.array([[0.5, 3.0, 2 * np.pi / 3], [9.0, 0.0, 0.0]]), "pose")
    >>> q.shape, ok.tolist()
    ((2, 2, 3), [[True, True], [False, False]])
    >>> bool(np.abs(arm.residual(q[0], [0.5, 3.0, 2 * np.pi / 3])).max() < 1e-12)
    True
    >>> closed_form_candidates(PlanarArm([1.0, 1.0, 1.0]), np.zeros((1, 2)), "position") is None
    True
    """
    hook = getattr(arm, "closed_form_ik", None)
    if callable(hook):
        return hook(target, task)
    if not isinstance(arm, PlanarArm):
        return None
    L = arm.lengths
    if arm.n == 2 and task == "position":
        l1, l2 = float(L[0]), float(L[1])
        point = target[:, :2]
    elif arm.n == 3 and task == "pose":
        l1, l2 = float(L[0]), float(L[1])
        phi = target[:, 2]
        point = target[:, :2] - L[2] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    else:
        return None
    r = np.hypot(point[:, 0], point[:, 1])
    r_min, r_max = abs(l1 - l2), l1 + l2
    slack = max(DEFAULT_TOL * r_max, 2.0 * tol)
    ok = (r >= r_min - slack) & (r <= r_max + slack)
    safe = np.where(ok[:, None], target, _inside_target(arm, task, target.shape[-1]))
    if task == "position":
        q = two_link_ik(l1, l2, safe, tol=slack / r_max, at_base="choose")
    else:
        q = three_link_pose_ik(l1, l2, float(L[2]), safe, tol=slack / r_max, at_base="choose")
    return q, np.repeat(ok[:, None], 2, axis=1)


def _inside_target(arm: PlanarArm, task: str, m: int) -> np.ndarray:
    """A target certainly reachable (the tip of the configuration θ = (0, π/2, ..)), shape (m,)."""
    q = np.zeros(arm.n)
    q[1] = np.pi / 2
    return arm.fk(q) if task == "position" else arm.pose(q)


def shift_into_bounds(q: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                      slack: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """Shift every angle by a multiple of 2π into ``[lower, upper]`` where possible.

    Parameters
    ----------
    q : numpy.ndarray, shape (..., n)
    lower, upper : numpy.ndarray, shape (n,)
        Joint limits (±inf for a free side).
    slack : float
        Angles within ``slack`` outside a limit count as on it (and are clipped onto it).

    Returns
    -------
    shifted : numpy.ndarray, shape (..., n)
        The angle ``q + 2πk`` with the smallest ``k`` that reaches ``lower`` (a free joint
        is left alone), clipped into the limits (so a configuration that does not fit is
        still a valid start).
    inside : numpy.ndarray of bool, shape (...)
        Every joint of the configuration fits its limits.

    Examples
    --------
    >>> s, inside = shift_into_bounds(np.array([[3.0, 0.0], [3.0, 2.0]]),
    ...                               np.array([-4.0, -1.0]), np.array([-3.0, 1.0]))
    >>> s.round(4).tolist(), inside.tolist()
    ([[-3.2832, 0.0], [-3.2832, 1.0]], [True, False])
    """
    q = np.asarray(q, dtype=float)
    lo = np.broadcast_to(lower, q.shape)
    hi = np.broadcast_to(upper, q.shape)
    fin_lo, fin_hi = np.isfinite(lo), np.isfinite(hi)
    base_lo = np.where(fin_lo, lo, 0.0)
    base_hi = np.where(fin_hi, hi, 0.0)
    from_lo = base_lo - slack + np.mod(q - base_lo + slack, TWO_PI)
    from_hi = base_hi + slack - np.mod(base_hi + slack - q, TWO_PI)
    shifted = np.where(fin_lo, from_lo, np.where(fin_hi, from_hi, q))
    fits = (shifted >= lo - slack) & (shifted <= hi + slack)
    shifted = np.clip(shifted, lo, hi)
    return shifted, np.all(fits, axis=-1)


def random_starts(n: int, count: int, seed: int,
                  limits: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """``count`` random start configurations, drawn with ``np.random.default_rng(seed)``.

    Uniform in the joint limits; a free side is replaced by the other side ∓ 2π, a free
    joint draws from [−π, π).

    Parameters
    ----------
    n : int
        Number of joints.
    count : int
    seed : int
    limits : (lower, upper), optional

    Returns
    -------
    numpy.ndarray, shape (count, n)

    Examples
    --------
    >>> a = random_starts(3, 4, seed=7)
    >>> a.shape, bool(np.array_equal(a, random_starts(3, 4, seed=7)))
    ((4, 3), True)
    >>> b = random_starts(2, 1000, 0, (np.array([0.0, -np.inf]), np.array([0.5, np.inf])))
    >>> bool(b[:, 0].min() >= 0 and b[:, 0].max() <= 0.5 and b[:, 1].min() >= -np.pi)
    True
    """
    lo = np.full(n, -np.pi)
    hi = np.full(n, np.pi)
    if limits is not None:
        low, up = limits
        both = np.isfinite(low) & np.isfinite(up)
        lo = np.where(both, low, np.where(np.isfinite(low), low, np.where(np.isfinite(up), up - TWO_PI, lo)))
        hi = np.where(both, up, np.where(np.isfinite(low), low + TWO_PI, np.where(np.isfinite(up), up, hi)))
    u = np.random.default_rng(seed).random((count, n))
    return lo + u * (hi - lo)
