"""The lecture's 3-R (spherical, Z-Y-Z) wrist: its angular-velocity Jacobian, derived in sympy.

The wrist turns the tool by ``R = Rz(θ1) · Ry(θ2) · Rz(θ3)``. Its Jacobian maps the joint rates to
the angular velocity ``ω = J θ̇``; column ``i`` is the axis of joint ``i`` in the base frame, so
two independent derivations are available:

* :func:`wrist_jacobian_expr` stacks the joint axes ``z0 = e_z``, ``z1 = Rz(θ1) e_y``,
  ``z2 = Rz(θ1) Ry(θ2) e_z``;
* :func:`wrist_jacobian_from_rotation` differentiates ``R`` and reads ω off ``Ṙ Rᵀ = [ω]×``.

Both give the lecture's matrix ``[[0, −s1, c1 s2], [0, c1, s1 s2], [1, 0, c2]]`` with
``det J = −sin θ2``: the wrist is singular when θ2 = 0 or 180°, where the first and last axes line up.

Examples
--------
>>> J = wrist_jacobian_expr()
>>> J
Matrix([
[0, -sin(θ1), sin(θ2)*cos(θ1)],
[0,  cos(θ1), sin(θ1)*sin(θ2)],
[1,        0,         cos(θ2)]])
>>> sp.simplify(J.det())
-sin(θ2)
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array


def wrist_symbols() -> tuple[sp.Symbol, sp.Symbol, sp.Symbol]:
    """The joint angles ``(θ1, θ2, θ3)`` of the wrist (real sympy symbols, same names as the arm's).

    Examples
    --------
    >>> wrist_symbols()
    (θ1, θ2, θ3)
    """
    return tuple(sp.symbols("θ1:4", real=True))


def rot_z(angle: sp.Expr) -> sp.Matrix:
    """The 3 x 3 rotation about z by ``angle``.

    Examples
    --------
    >>> rot_z(sp.pi / 2)
    Matrix([
    [0, -1, 0],
    [1,  0, 0],
    [0,  0, 1]])
    """
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rot_y(angle: sp.Expr) -> sp.Matrix:
    """The 3 x 3 rotation about y by ``angle``.

    Examples
    --------
    >>> rot_y(sp.pi / 2)
    Matrix([
    [ 0, 0, 1],
    [ 0, 1, 0],
    [-1, 0, 0]])
    """
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


@lru_cache(maxsize=None)
def wrist_rotation_expr() -> sp.Matrix:
    """The wrist's orientation ``R = Rz(θ1) Ry(θ2) Rz(θ3)`` (Z-Y-Z Euler angles).

    Examples
    --------
    >>> wrist_rotation_expr()[2, 2]
    cos(θ2)
    """
    t1, t2, t3 = wrist_symbols()
    return rot_z(t1) * rot_y(t2) * rot_z(t3)


@lru_cache(maxsize=None)
def wrist_jacobian_expr() -> sp.Matrix:
    """The angular-velocity Jacobian from the joint axes: columns ``z0, z1, z2`` in the base frame.

    Examples
    --------
    >>> wrist_jacobian_expr()[:, 1].T
    Matrix([[-sin(θ1), cos(θ1), 0]])
    """
    t1, t2, _ = wrist_symbols()
    ez, ey = sp.Matrix([0, 0, 1]), sp.Matrix([0, 1, 0])
    return sp.Matrix.hstack(ez, rot_z(t1) * ey, rot_z(t1) * rot_y(t2) * ez)


@lru_cache(maxsize=None)
def wrist_jacobian_from_rotation() -> sp.Matrix:
    """The same Jacobian, the second way: ``ω`` read off ``[ω]× = Ṙ Rᵀ``, then ``∂ω/∂θ̇``.

    Examples
    --------
    >>> sp.simplify(wrist_jacobian_from_rotation() - wrist_jacobian_expr())
    Matrix([
    [0, 0, 0],
    [0, 0, 0],
    [0, 0, 0]])
    """
    thetas = wrist_symbols()
    rates = sp.symbols("θ̇1:4", real=True)
    R = wrist_rotation_expr()
    R_dot = sum((R.diff(t) * r for t, r in zip(thetas, rates)), sp.zeros(3, 3))
    W = R_dot * R.T                                               # skew-symmetric [ω]×
    omega = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
    # ω is linear in the rates, so ∂ω/∂θ̇ holds no rate: simplifying its nine entries one by one
    # gives the same matrix as simplifying [ω]× first, in a sixth of the time
    return omega.jacobian(sp.Matrix(rates)).applyfunc(sp.simplify)


def wrist_jacobian(q: ArrayLike) -> np.ndarray:
    """The wrist Jacobian in numpy, vectorized.

    Parameters
    ----------
    q : array_like, shape (..., 3)
        Wrist angles ``(θ1, θ2, θ3)`` in radians (θ3 does not enter J).

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> wrist_jacobian([0.0, np.pi / 2, 0.0]).round(6).tolist()
    [[0.0, -0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
    >>> wrist_jacobian(np.zeros((4, 5, 3))).shape
    (4, 5, 3, 3)
    """
    q = as_float_array(q, "q", last_dim=3)
    c1, s1 = np.cos(q[..., 0]), np.sin(q[..., 0])
    c2, s2 = np.cos(q[..., 1]), np.sin(q[..., 1])
    zero, one = np.zeros_like(c1), np.ones_like(c1)
    rows = [[zero, -s1, c1 * s2], [zero, c1, s1 * s2], [one, zero, c2]]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)
