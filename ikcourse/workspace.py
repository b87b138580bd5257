"""The workspace of a planar chain: the reachable annulus, computed once, and :class:`Reachability`.

A chain of links ``L1 .. Lk`` (revolute joints in the plane, base at the origin) reaches
exactly the points of the annulus ``r_min ≤ r ≤ r_max`` with ``r_max = Σ Li`` and
``r_min = max(0, 2 max Li − Σ Li)`` (the longest link folded back by all the others).
:func:`annulus` gives the two radii; :func:`chain_reachability` tests a batch of points and
returns a :class:`Reachability`: how far each point is from the annulus, the nearest
reachable point, and a configuration that reaches it. Every arm's reachability test
(:meth:`ikcourse.arm.PlanarArm.reachability`, :func:`ikcourse.geometric.reachability`, the
solvers' screen) is this one computation.

All comparisons are relative to the chain's size: a point counts as on a boundary circle
when it is within ``slack`` of it, and the slack is given as a length by the caller
(``tol · r_max`` in :func:`ikcourse.geometric.reachability`, the solver's tolerance plus
:data:`ikcourse.tolerances.ROUNDING` · r_max in :func:`ikcourse.solvers.solve`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ikcourse.tolerances import ROUNDING


def annulus(lengths: np.ndarray) -> tuple[float, float]:
    """Inner and outer radius ``(r_min, r_max)`` of the annulus a chain of links reaches.

    Parameters
    ----------
    lengths : numpy.ndarray, shape (k,)
        Link lengths, > 0 (k = 0: only the base point).

    Examples
    --------
    >>> annulus(np.array([2.0, 1.0])), annulus(np.array([1.0, 1.0, 1.0])), annulus(np.zeros(0))
    ((1.0, 3.0), (0.0, 3.0), (0.0, 0.0))
    """
    if lengths.size == 0:
        return 0.0, 0.0
    total = float(lengths.sum())
    return max(0.0, 2.0 * float(lengths.max()) - total), total


def rounding_slack(lengths: np.ndarray) -> float:
    """How far a computed tip can be from the exact one by rounding alone: ``ROUNDING · Σ Li · k``.

    Examples
    --------
    >>> rounding_slack(np.array([1000.0] * 7)) > 1e-10 > rounding_slack(np.array([1.0]))
    True
    """
    return ROUNDING * float(lengths.sum()) * max(int(lengths.size), 1)


@dataclass(frozen=True, repr=False)
class Reachability:
    """Which targets of a batch an arm can reach, reported without raising.

    Attributes
    ----------
    gap : numpy.ndarray, shape (...)
        How far each target lies outside the reachable set (0 inside it): what the closest
        reachable target misses it by.
    closest_q : numpy.ndarray, shape (..., n)
        A configuration reaching the closest reachable target. For a target on the boundary
        it reaches the target itself (an exact solution at a singular configuration, where
        iterations converge only linearly: the solvers use it as a seed); for a target inside
        it is only a valid configuration.
    boundary : numpy.ndarray of bool, shape (...)
        Within ``slack`` of a boundary (either side), so ``closest_q`` solves it to ``slack``.
    reachable : numpy.ndarray of bool, shape (...)
        ``gap <= slack``: reachable, counting a target rounded just outside as on the boundary.
    distance : numpy.ndarray, shape (...), optional
        Distance of every tested point from the base.
    infinite : numpy.ndarray of bool, shape (...), optional
        Exactly the base point, and reachable (a 2-link chain with ``L1 = L2``, to within
        ``slack``): infinitely many solutions.
    r_min, r_max : float, optional
        The reach of the tested chain.
    target : numpy.ndarray, shape (..., 2), optional
        The tested points: the targets, as given (for a planar pose task: their wrists).

    Examples
    --------
    >>> rep = chain_reachability(np.array([2.0, 1.0]), np.array([[5.0, 0.0], [2.0, 0.0], [3.0, 0.0]]))
    >>> rep
    Reachability(3 targets: 2 reachable (1 on a boundary circle, 0 with infinitely many solutions), 1 unreachable; r_min = 1, r_max = 3)
    >>> rep.gap.tolist(), rep.reachable.tolist()
    ([2.0, 0.0, 0.0], [False, True, True])
    """

    gap: np.ndarray
    closest_q: np.ndarray
    boundary: np.ndarray
    reachable: np.ndarray
    distance: np.ndarray | None = None
    infinite: np.ndarray | None = None
    r_min: float | None = None
    r_max: float | None = None
    target: np.ndarray | None = None

    @property
    def nearest(self) -> np.ndarray | None:
        """The nearest reachable point of each tested point, shape (..., 2) (None if unknown).

        The point itself when reachable, else its radial projection on the nearer circle (for
        the base of an arm with ``r_min > 0``, whose nearest points form a circle, the one in
        direction +x).
        """
        if self.target is None or self.r_max is None:
            return None
        r = self.distance
        radius = np.clip(r, self.r_min, self.r_max)
        direction = np.where((r > 0)[..., None], self.target / np.where(r > 0, r, 1.0)[..., None],
                             np.array([1.0, 0.0]))
        return np.where(self.reachable[..., None], self.target, radius[..., None] * direction)

    @property
    def all_reachable(self) -> bool:
        """True when every target of the batch is reachable."""
        return bool(np.all(self.reachable))

    def __repr__(self) -> str:
        n = int(np.size(self.gap))
        ok = int(np.sum(self.reachable))
        inf = 0 if self.infinite is None else int(np.sum(self.infinite))
        reach = "" if self.r_max is None else f"; r_min = {self.r_min:g}, r_max = {self.r_max:g}"
        return (f"Reachability({n} target{'s' if n != 1 else ''}: {ok} reachable "
                f"({int(np.sum(self.boundary))} on a boundary circle, {inf} with "
                f"infinitely many solutions), {n - ok} unreachable{reach})")


def annulus_gap(r: np.ndarray, r_min: float, r_max: float) -> np.ndarray:
    """How far points at distance ``r`` from the base are outside the annulus ``[r_min, r_max]``.

    Examples
    --------
    >>> annulus_gap(np.array([0.5, 2.0, 4.0]), 1.0, 3.0).tolist()
    [0.5, 0.0, 1.0]
    """
    return np.maximum(r - r_max, 0.0) + np.maximum(r_min - r, 0.0)


def chain_reachability(lengths: np.ndarray, point: np.ndarray, slack: float = 0.0) -> Reachability:
    """Reachability of points ``(..., 2)`` by a planar chain with links ``lengths`` (k,).

    A point within ``slack`` (a length) outside the annulus counts as reachable, on the
    boundary (its ``gap`` is still the exact distance). ``closest_q`` (..., k): all links
    stretched towards the point (outer circle and beyond), or the longest link towards it and
    every other folded back (inner circle and inside it); elsewhere the stretched
    configuration (valid, not a solution).

    Examples
    --------
    >>> rep = chain_reachability(np.array([2.0, 1.0]), np.array([[0.0, 4.0], [0.5, 0.0]]))
    >>> rep.gap.tolist(), rep.nearest.tolist()
    ([1.0, 0.5], [[0.0, 3.0], [1.0, 0.0]])
    >>> np.degrees(rep.closest_q).round(6).tolist()        # stretched up; folded back
    [[90.0, 0.0], [0.0, 180.0]]
    """
    k = lengths.size
    r_min, r_max = annulus(lengths)
    r = np.hypot(point[..., 0], point[..., 1])
    alpha = np.arctan2(point[..., 1], point[..., 0])
    outside = annulus_gap(r, r_min, r_max)
    reachable = outside <= slack
    boundary = (np.abs(r - r_max) <= slack) | (np.abs(r - r_min) <= slack)
    infinite = reachable & (r == 0)
    closest = np.zeros(r.shape + (k,))
    if k:
        closest[..., 0] = alpha                       # stretched towards the point
        if r_min > 0:
            inner = (r <= r_min + slack) & (r < 0.5 * (r_min + r_max))
            if np.any(inner):                         # folded: longest link out, the rest back
                folded = np.full(k, np.pi)
                folded[int(np.argmax(lengths))] = 0.0
                closest[inner] = np.diff(alpha[inner][..., None] + folded, axis=-1, prepend=0.0)
    return Reachability(gap=outside, closest_q=closest, boundary=boundary, reachable=reachable,
                        distance=r, infinite=infinite, r_min=r_min, r_max=r_max, target=point)


__all__ = ["Reachability", "annulus", "annulus_gap", "chain_reachability", "rounding_slack", "ROUNDING"]
