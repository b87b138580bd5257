"""Forward kinematics and Jacobians of an n-link planar arm, derived with sympy.

The symbols follow the lecture: joint angles ``θ1..θn`` and link lengths ``L1..Ln``.
:func:`fk_expr` builds the forward kinematics, :func:`jacobian_expr` differentiates it,
and :func:`lambdify_fk` / :func:`lambdify_jacobian` turn either into a vectorized numpy
function, so the course can prove that three independent routes agree: sympy, the
closed-form numpy of :class:`ikcourse.PlanarArm`, and finite differences.

Examples
--------
>>> J = jacobian_expr(2)
>>> J[0, 1]
-L2*sin(θ1 + θ2)
"""

from __future__ import annotations

from functools import lru_cache
from typing import Callable

import numpy as np
import sympy as sp

from ikcourse._validate import as_float_array, choice, positive_float, positive_int

TASKS = ("position", "pose")


def symbols(n: int) -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    """The joint-angle and link-length symbols of an n-link arm.

    Parameters
    ----------
    n : int
        Number of links, >= 1.

    Returns
    -------
    (thetas, lengths) : tuple of tuples of sympy.Symbol
        ``(θ1, .., θn)`` (real) and ``(L1, .., Ln)`` (positive).

    Examples
    --------
    >>> symbols(2)
    ((θ1, θ2), (L1, L2))
    """
    n = positive_int(n, "n")
    thetas = sp.symbols(f"θ1:{n + 1}", real=True)
    lengths = sp.symbols(f"L1:{n + 1}", positive=True)
    return tuple(thetas), tuple(lengths)


@lru_cache(maxsize=None)
def fk_expr(n: int, task: str = "position") -> sp.Matrix:
    """Forward kinematics as a sympy column: ``(x, y)`` or ``(x, y, φ)``.

    ``x = Σ Li cos(θ1 + .. + θi)``, ``y = Σ Li sin(θ1 + .. + θi)``, ``φ = θ1 + .. + θn``.

    Examples
    --------
    >>> fk_expr(2)
    Matrix([
    [L1*cos(θ1) + L2*cos(θ1 + θ2)],
    [L1*sin(θ1) + L2*sin(θ1 + θ2)]])
    """
    n = positive_int(n, "n")
    choice(task, "task", TASKS)
    thetas, lengths = symbols(n)
    phis = [sum(thetas[: i + 1]) for i in range(n)]
    x = sum(L * sp.cos(p) for L, p in zip(lengths, phis))
    y = sum(L * sp.sin(p) for L, p in zip(lengths, phis))
    rows = [x, y] + ([phis[-1]] if task == "pose" else [])
    return sp.Matrix(rows)


@lru_cache(maxsize=None)
def jacobian_expr(n: int, task: str = "position") -> sp.Matrix:
    """The Jacobian ``∂FK/∂θ`` as a sympy matrix, shape (2, n) or (3, n).

    Examples
    --------
    >>> jacobian_expr(2)
    Matrix([
    [-L1*sin(θ1) - L2*sin(θ1 + θ2), -L2*sin(θ1 + θ2)],
    [ L1*cos(θ1) + L2*cos(θ1 + θ2),  L2*cos(θ1 + θ2)]])
    """
    thetas, _ = symbols(n)
    return fk_expr(n, task).jacobian(sp.Matrix(thetas))


def _lambdify_matrix(expr: sp.Matrix, n: int) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    thetas, lengths = symbols(n)
    entries = [[sp.lambdify((thetas, lengths), e, modules="numpy") for e in row]
               for row in expr.tolist()]
    shape = expr.shape

    def evaluate(q, lengths_value) -> np.ndarray:
        q = as_float_array(q, "q", last_dim=n)
        lv = as_float_array(lengths_value, "lengths", last_dim=n)
        if np.any(lv <= 0):
            raise ValueError(f"lengths must all be > 0, got {lengths_value!r}")
        lead = np.broadcast_shapes(q.shape[:-1], lv.shape[:-1])
        qs = tuple(np.moveaxis(q, -1, 0))
        ls = tuple(np.moveaxis(lv, -1, 0))
        out = np.empty(lead + shape)
        for i, row in enumerate(entries):
            for j, f in enumerate(row):
                out[..., i, j] = np.broadcast_to(f(qs, ls), lead)
        return out

    return evaluate


@lru_cache(maxsize=None)
def lambdify_fk(n: int, task: str = "position") -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """A numpy function ``f(q, lengths) -> (..., m)`` made from :func:`fk_expr`.

    Examples
    --------
    >>> f = lambdify_fk(2)
    >>> f([0.0, 0.0], [2.0, 1.0]).tolist()
    [3.0, 0.0]
    """
    evaluate = _lambdify_matrix(fk_expr(n, task), n)

    def fk(q, lengths):
        return evaluate(q, lengths)[..., 0]

    return fk


@lru_cache(maxsize=None)
def lambdify_jacobian(n: int, task: str = "position") -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """A numpy function ``J(q, lengths) -> (..., m, n)`` made from :func:`jacobian_expr`.

    Broadcasts over leading axes of ``q`` (and of ``lengths``); constant entries (the
    row of ones of the pose task) are broadcast too.

    Examples
    --------
    >>> J = lambdify_jacobian(3, "pose")
    >>> J(np.zeros((5, 3)), [2.0, 1.0, 1.0]).shape
    (5, 3, 3)
    """
    return _lambdify_matrix(jacobian_expr(n, task), n)


def finite_difference_jacobian(f: Callable[[np.ndarray], np.ndarray], q, step: float = 1e-6,
                               wrap: Callable[[np.ndarray], np.ndarray] | None = None) -> np.ndarray:
    """Central finite-difference Jacobian of ``f`` at ``q``: the third, independent route.

    Parameters
    ----------
    f : callable
        Maps ``(..., n)`` to ``(..., m)``, vectorized over leading axes.
    q : array_like, shape (..., n)
    step : float
        The difference step h; the error is O(h²) plus rounding O(ε/h).
    wrap : callable, optional
        Applied to each difference ``f(q + h) − f(q − h)`` (e.g. to wrap angles).

    Returns
    -------
    numpy.ndarray, shape (..., m, n)

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0])
    >>> q = np.array([0.3, 0.4])
    >>> bool(np.allclose(finite_difference_jacobian(arm.fk, q), arm.jacobian(q), atol=1e-8))
    True
    """
    q = as_float_array(q, "q", ndim_min=1)
    step = positive_float(step, "step")
    n = q.shape[-1]
    cols = []
    for i in range(n):
        dq = np.zeros(n)
        dq[i] = step
        diff = f(q + dq) - f(q - dq)
        if wrap is not None:
            diff = wrap(diff)
        cols.append(diff / (2 * step))
    return np.stack(cols, axis=-1)
