"""IK in practice (notebook 10): every solver under one call, and the shoot-out that compares them.

:func:`solve_with` calls any of the course's iterative solvers by name and returns an
:class:`~ikcourse.solvers.IKResult`:

* the step rules of :func:`ikcourse.solve` (``"newton"``, ``"transpose"``, ``"pinv"``,
  ``"dls"``, ``"lm"``, see :mod:`ikcourse.methods`),
* the heuristics of games and animation, ``"ccd"`` and ``"fabrik"``
  (:mod:`ikcourse.heuristics`),

so a notebook compares them like for like: the same targets, start, tolerance, iteration
cap and joint limits, and the same result fields.

Examples
--------
>>> import numpy as np
>>> from ikcourse import PlanarArm
>>> arm = PlanarArm([2.0, 1.0, 1.0])
>>> for name in ("lm", "ccd", "fabrik"):
...     r = solve_with(arm, [1.0, 2.0], [0.3, 0.3, 0.3], name, tol=1e-9)
...     print(name, r.success, r.reason)
lm True converged
ccd True converged
fabrik True converged
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from ikcourse._validate import choice
from ikcourse.heuristics import HEURISTIC_MAX_ITER, HEURISTICS, solve_heuristic
from ikcourse.methods import METHODS
from ikcourse.solvers import IKResult, solve

__all__ = ["SOLVER_NAMES", "solve_with"]


def solver_names() -> tuple[str, ...]:
    """Every name :func:`solve_with` accepts (the registry of :func:`ikcourse.solve` as it is now).

    Examples
    --------
    >>> solver_names()
    ('dls', 'lm', 'newton', 'pinv', 'transpose', 'ccd', 'fabrik')
    """
    return tuple(sorted(METHODS)) + tuple(HEURISTICS)


#: The names :func:`solve_with` accepted when the package was imported (see :func:`solver_names`).
SOLVER_NAMES: tuple[str, ...] = solver_names()


def solve_with(arm: Any, target: ArrayLike, q0: ArrayLike, method: str = "lm",
               tol: float = 1e-9, max_iter: int | None = None, *,
               bounds: ArrayLike | None = None, history: bool | None = None,
               **options: Any) -> IKResult:
    """Solve IK with the solver called ``method``: one interface for every solver of the course.

    Parameters
    ----------
    arm : Arm
        The heuristics need a :class:`~ikcourse.arm.PlanarArm` and a position target.
    target, q0 : array_like
        As in :func:`ikcourse.solve` (batches broadcast).
    method : str
        One of :func:`solver_names`.
    tol : float
        Success means ‖F(θ)‖ ≤ tol (default 1e-9, reachable by every solver here).
    max_iter : int, optional
        Default: 50 for the step rules of :func:`ikcourse.solve` (its default) and
        :data:`ikcourse.heuristics.HEURISTIC_MAX_ITER` for CCD and FABRIK.
    bounds : array_like, shape (n, 2), optional
        Joint limits; every solver here keeps its iterates inside them.
    history : bool, optional
    **options
        Passed to :func:`ikcourse.solve` (``damping``, ``restarts``, ...); the heuristics
        accept only ``reachability``.

    Returns
    -------
    IKResult

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> solve_with(PlanarArm([1.0, 1.0]), [1.0, 1.0], [0.3, 0.3], "simplex")
    Traceback (most recent call last):
    ...
    ValueError: method must be one of 'dls', 'lm', 'newton', 'pinv', 'transpose', 'ccd', 'fabrik'; got 'simplex'
    """
    method = choice(method, "method", solver_names())
    if method in HEURISTICS:
        unknown = sorted(set(options) - {"reachability"})
        if unknown:
            raise ValueError(f"method={method!r} has no option(s) {', '.join(map(repr, unknown))}; "
                             "it accepts 'reachability'")
        cap = HEURISTIC_MAX_ITER if max_iter is None else max_iter
        return solve_heuristic(arm, target, q0, method, tol, cap, bounds=bounds, history=history,
                               **options)
    cap = 50 if max_iter is None else max_iter
    return solve(arm, target, q0, method, tol=tol, max_iter=cap, bounds=bounds, history=history,
                 **options)
