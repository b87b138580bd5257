"""Where the robust mode of :func:`~ikcourse.solvers.solve` restarts: seeds inside the limits and seeded random starts.

The closed-form seeds are the arm's own answer (``arm.closed_form(target, task)``, see
:mod:`ikcourse.protocol`: :meth:`ikcourse.arm.PlanarArm.closed_form`,
:meth:`ikcourse.spatial.SpatialArm.closed_form`); this module only moves them into the limits.

* :func:`shift_into_bounds` — a revolute joint angle means the same thing plus any multiple
  of 2π: move each candidate into the joint limits if some shift does.
* :func:`random_starts` — ``K`` starts drawn once with ``np.random.default_rng(seed)``,
  uniform inside the limits (in [−π, π) for a free joint).

Examples
--------
>>> import numpy as np
>>> random_starts(2, 3, seed=0).shape
(3, 2)
"""

from __future__ import annotations

import numpy as np

from ikcourse.tolerances import LIMIT_SLACK

TWO_PI = 2.0 * np.pi


def shift_into_bounds(q: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                      slack: float = LIMIT_SLACK) -> tuple[np.ndarray, np.ndarray]:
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
