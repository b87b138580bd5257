"""Planar homogeneous transforms: FK as the product ⁰T₁ ¹T₂ … and the Jacobian taken from it.

The lecture writes the PUMA's forward kinematics as a chain of homogeneous transforms,
``P_xyz = ⁰T₁(θ1) ¹T₂(θ2) … ⁵T₆(θ6) P_uvw``. For a planar arm every link is the same
3 × 3 matrix: turn by θi about the joint, then walk Li along the new x axis,

.. math::

    {}^{i-1}T_i = \\begin{pmatrix} \\cos θ_i & -\\sin θ_i & L_i \\cos θ_i \\\\
                                 \\sin θ_i & \\cos θ_i & L_i \\sin θ_i \\\\ 0 & 0 & 1 \\end{pmatrix}.

Frame i sits at the end of link i, its x axis along the link, so the tip is the origin of
frame n, ``P_uvw = (0, 0, 1)``. Two routes are here, both independent of
:mod:`ikcourse.symbolic` and of :class:`ikcourse.PlanarArm` (so they can check them):

* sympy: :func:`link_transform_expr`, :func:`chain_transform_expr` (the product, simplified),
  :func:`fk_from_transforms_expr` and :func:`jacobian_from_transforms_expr` (its derivative);
* numpy: :func:`chain_transforms` (every ⁰Tᵢ of a batch of configurations) and
  :func:`geometric_jacobian`, which reads the Jacobian off the frames without differentiating:
  column i is ``ẑ × (p_tip − p_{i−1})``, the tip velocity of a rotation about joint i.

Examples
--------
>>> import sympy as sp
>>> from ikcourse.symbolic import fk_expr
>>> sp.simplify(fk_from_transforms_expr(3) - fk_expr(3)) == sp.zeros(2, 1)
True
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, choice, positive_int
from ikcourse.arm import PlanarArm
from ikcourse.symbolic import symbols


def _planar_transform_expr(theta: sp.Expr, length: sp.Expr) -> sp.Matrix:
    c, s = sp.cos(theta), sp.sin(theta)
    return sp.Matrix([[c, -s, length * c], [s, c, length * s], [0, 0, 1]])


def link_transform_expr(i: int, n: int) -> sp.Matrix:
    """The homogeneous transform ⁱ⁻¹Tᵢ of link ``i`` (1-based) of an n-link arm, in sympy.

    Parameters
    ----------
    i : int
        Link number, 1 <= i <= n.
    n : int
        Number of links (it fixes the symbols ``θ1..θn``, ``L1..Ln``).

    Returns
    -------
    sympy.Matrix, shape (3, 3)
        Rotation by θi, then translation by Li along the rotated x axis.

    Examples
    --------
    >>> link_transform_expr(2, 3)
    Matrix([
    [cos(θ2), -sin(θ2), L2*cos(θ2)],
    [sin(θ2),  cos(θ2), L2*sin(θ2)],
    [      0,        0,          1]])
    """
    n = positive_int(n, "n")
    i = positive_int(i, "i")
    if i > n:
        raise ValueError(f"i must be between 1 and n = {n}, got {i}")
    thetas, lengths = symbols(n)
    return _planar_transform_expr(thetas[i - 1], lengths[i - 1])


@lru_cache(maxsize=None)
def chain_transform_expr(n: int) -> sp.Matrix:
    """The product ⁰Tₙ = ⁰T₁ ¹T₂ … ⁿ⁻¹Tₙ, simplified with sum-angle identities.

    Returns
    -------
    sympy.Matrix, shape (3, 3)
        ``[[cos φ, −sin φ, x], [sin φ, cos φ, y], [0, 0, 1]]`` with ``φ = θ1 + .. + θn``
        and ``(x, y)`` the tip.

    Examples
    --------
    >>> chain_transform_expr(2)[:2, 2]
    Matrix([
    [L1*cos(θ1) + L2*cos(θ1 + θ2)],
    [L1*sin(θ1) + L2*sin(θ1 + θ2)]])
    """
    n = positive_int(n, "n")
    rot, pos = sp.eye(2), sp.zeros(2, 1)
    for i in range(1, n + 1):
        link = link_transform_expr(i, n)
        # the product in blocks, [R p; 0 1] [Ri pi; 0 1] = [R Ri, p + R pi; 0 1], simplified link by
        # link so each sum-angle identity (cos a cos b − sin a sin b → cos(a + b)) stays small
        step = (rot * link[:2, 2]).applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
        rot = (rot * link[:2, :2]).applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
        pos = pos + step
    return sp.Matrix(sp.BlockMatrix([[rot, pos], [sp.zeros(1, 2), sp.eye(1)]]))


def fk_from_transforms_expr(n: int, task: str = "position") -> sp.Matrix:
    """Forward kinematics read off ⁰Tₙ · (0, 0, 1): ``(x, y)``, or ``(x, y, φ)`` for ``task="pose"``.

    φ is read from the rotation block, ``atan2(T[1, 0], T[0, 0])``, which simplifies to
    the sum of the joint angles.

    Examples
    --------
    >>> fk_from_transforms_expr(1, "pose")
    Matrix([
    [L1*cos(θ1)],
    [L1*sin(θ1)],
    [        θ1]])
    """
    choice(task, "task", ("position", "pose"))
    T = chain_transform_expr(n)
    tip = T * sp.Matrix([0, 0, 1])
    rows = [tip[0], tip[1]]
    if task == "pose":
        thetas, _ = symbols(n)
        phi = sp.atan2(T[1, 0], T[0, 0])
        # atan2(sin φ, cos φ) = φ up to a multiple of 2π; the Jacobian row is the same either way
        if sp.simplify(T[1, 0] - sp.sin(sum(thetas))) == 0 and sp.simplify(T[0, 0] - sp.cos(sum(thetas))) == 0:
            phi = sum(thetas)
        rows.append(phi)
    return sp.Matrix(rows)


def jacobian_from_transforms_expr(n: int, task: str = "position") -> sp.Matrix:
    """The Jacobian of :func:`fk_from_transforms_expr` with respect to ``θ1..θn``.

    Examples
    --------
    >>> jacobian_from_transforms_expr(2)
    Matrix([
    [-L1*sin(θ1) - L2*sin(θ1 + θ2), -L2*sin(θ1 + θ2)],
    [ L1*cos(θ1) + L2*cos(θ1 + θ2),  L2*cos(θ1 + θ2)]])
    """
    thetas, _ = symbols(n)
    return fk_from_transforms_expr(n, task).jacobian(sp.Matrix(thetas))


def link_transforms(arm: PlanarArm, q: ArrayLike) -> np.ndarray:
    """Every link transform ⁱ⁻¹Tᵢ of a batch of configurations, in numpy.

    Parameters
    ----------
    arm : PlanarArm
    q : array_like, shape (..., n)
        Joint angles in radians.

    Returns
    -------
    numpy.ndarray, shape (..., n, 3, 3)

    Examples
    --------
    >>> link_transforms(PlanarArm([2.0]), [0.0]).tolist()
    [[[1.0, -0.0, 2.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]]
    """
    arm = _check_arm(arm)
    q = as_float_array(q, "q", last_dim=arm.n)
    c, s = np.cos(q), np.sin(q)
    zero, one = np.zeros_like(q), np.ones_like(q)
    rows = [np.stack([c, -s, arm.lengths * c], -1), np.stack([s, c, arm.lengths * s], -1),
            np.stack([zero, zero, one], -1)]
    return np.stack(rows, axis=-2)


def chain_transforms(arm: PlanarArm, q: ArrayLike) -> np.ndarray:
    """The frames ⁰T₀ = I, ⁰T₁, …, ⁰Tₙ of a batch of configurations (cumulative products).

    Parameters
    ----------
    arm : PlanarArm
    q : array_like, shape (..., n)

    Returns
    -------
    numpy.ndarray, shape (..., n + 1, 3, 3)
        Entry i is ⁰Tᵢ; its last column holds the origin of frame i (joint i + 1, or the
        tip for i = n) and its rotation block the absolute angle φᵢ.

    Examples
    --------
    >>> T = chain_transforms(PlanarArm([1.0, 1.0]), [0.0, np.pi / 2])
    >>> T[-1, :2, 2].round(6).tolist()        # the tip
    [1.0, 1.0]
    >>> chain_transforms(PlanarArm([1.0, 1.0]), np.zeros((7, 5, 2))).shape
    (7, 5, 3, 3, 3)
    """
    links = link_transforms(arm, q)
    frames = [np.broadcast_to(np.eye(3), links.shape[:-3] + (3, 3))]
    for i in range(arm.n):  # a loop over the links of the chain, not over the batch
        frames.append(frames[-1] @ links[..., i, :, :])
    return np.stack(frames, axis=-3)


def tip_from_transforms(arm: PlanarArm, q: ArrayLike) -> np.ndarray:
    """The tip ⁰Tₙ · (0, 0, 1), shape (..., 2).

    Examples
    --------
    >>> tip_from_transforms(PlanarArm([2.0, 1.0]), [0.0, 0.0]).tolist()
    [3.0, 0.0]
    """
    return chain_transforms(arm, q)[..., -1, :2, 2]


def geometric_jacobian(arm: PlanarArm, q: ArrayLike, task: str = "position") -> np.ndarray:
    """The Jacobian read off the frames: column i is ``ẑ × (p_tip − p_{i−1})``.

    Joint i turning at 1 rad/s swings everything beyond it about its own axis, so the
    tip moves perpendicular to the line from joint i to the tip, at a speed equal to that
    distance. No derivative is taken: a third route to the same matrix.

    Parameters
    ----------
    arm : PlanarArm
    q : array_like, shape (..., n)
    task : {"position", "pose"}
        ``"pose"`` adds the row of ones (every joint turns the tool at 1 rad/s).

    Returns
    -------
    numpy.ndarray, shape (..., 2, n) or (..., 3, n)

    Examples
    --------
    >>> geometric_jacobian(PlanarArm([2.0, 1.0, 1.0]), [0.0, np.pi / 2, 0.0]).round(6).tolist()
    [[-2.0, -2.0, -1.0], [2.0, 0.0, 0.0]]
    """
    choice(task, "task", ("position", "pose"))
    frames = chain_transforms(arm, q)
    origins = frames[..., :, :2, 2]                   # (..., n + 1, 2): joints 1..n, then the tip
    r = origins[..., -1:, :] - origins[..., :-1, :]   # (..., n, 2): joint i → tip
    rows = [0.0 - r[..., 1], r[..., 0]]               # ẑ × r = (−r_y, r_x); 0.0 − avoids −0.0
    if task == "pose":
        rows.append(np.ones_like(r[..., 0]))
    return np.stack(rows, axis=-2)


def _check_arm(arm) -> PlanarArm:
    if not isinstance(arm, PlanarArm):
        raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
    return arm
