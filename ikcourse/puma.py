"""The closed-form IK of PUMA-like arms (Pieper: three wrist axes meet) and its 8 branches.

:func:`puma_closed_form` returns all 8 solutions of a pose (shoulder × elbow × wrist flip),
:func:`puma_branch` tells which branch a configuration is on. The arm is a
:class:`~ikcourse.dh.SpatialArm` with the PUMA's structure (see :func:`puma_closed_form`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ikcourse.dh import SpatialArm, _wrap, dh_transform, puma560  # noqa: F401 (puma560: doctests)
from ikcourse.rotations import as_pose
from ikcourse.tolerances import ANGLE_RCOND

__all__ = ["puma_branch", "puma_closed_form"]


def puma_closed_form(arm: SpatialArm, target: ArrayLike) -> np.ndarray:
    """All 8 closed-form IK solutions of a PUMA-like arm (Pieper: three wrist axes meet).

    The wrist centre depends on θ1..θ3 only, so position and orientation decouple:

    1. θ1: the wrist centre ``c`` lies at distance ``d3`` from the base axis along ``z1``:
       ``cx sin θ1 − cy cos θ1 = d3`` → two solutions (shoulder left / right).
    2. θ2, θ3: in the arm plane, a 2-link problem with links ``a2`` and ``√(a3² + d4²)`` (law of
       cosines) → two solutions each (elbow up / down).
    3. θ4, θ5, θ6: ``³R₆ = Rot_z(θ4) Rot_y(−θ5) Rot_z(θ6)`` are Z-Y-Z Euler angles of
       ``(⁰R₃)ᵀ R`` → two solutions (wrist flip: ``(θ4 + π, −θ5, θ6 + π)``).

    Parameters
    ----------
    arm : SpatialArm
        Six joints with the PUMA's structure: ``d1 = a1 = d2 = a4 = d5 = a5 = a6 = 0`` and twists
        ``(π/2, 0, −π/2, π/2, −π/2, ·)``; ``a2, a3, d3, d4, d6`` and the offsets are free.
    target : array_like, shape (..., 4, 4)
        Tool poses.

    Returns
    -------
    numpy.ndarray, shape (..., 8, 6)
        Order: shoulder (2) × elbow (2) × wrist (2), angles wrapped to (−π, π]. Every row that
        is not NaN solves the pose (to rounding); a row is NaN only where its branch does not
        exist (the wrist centre out of reach of that shoulder/elbow branch). Arguments of
        arcsin/arccos rounded just outside [−1, 1] (a stretched elbow) are clipped.

    Notes
    -----
    **The wrist singularity** (θ5 = 0 or π: the axes of joints 4 and 6 line up): only θ4 + θ6
    (θ5 = 0) or θ6 − θ4 (θ5 = π) is determined, and infinitely many rows solve the pose. The
    function then returns the representative **θ4 = 0** with θ6 carrying the sum (or
    difference), and the two wrist rows coincide. Near the singularity θ4 is computed from
    the wrist axis and θ6 from the rotation that is left, so a rounding error of θ4 (it grows
    like ε / |sin θ5|) is absorbed by θ6 and the pose stays exact to rounding.

    Examples
    --------
    >>> arm = puma560()
    >>> q = np.array([0.3, 0.6, -0.9, 0.4, 0.8, -0.5])
    >>> Q = puma_closed_form(arm, arm.fk(q))
    >>> Q.shape, float(np.abs(arm.residual(Q, arm.fk(q))).max()) < 1e-12
    ((8, 6), True)
    >>> T0 = arm.fk([0.3, 0.6, -0.9, 0.4, 0.0, -0.5])            # θ5 = 0: the wrist singularity
    >>> Q0 = puma_closed_form(arm, T0)
    >>> float(np.abs(arm.residual(Q0, T0)).max()) < 1e-12, float(Q0[0, 3]), round(float(Q0[0, 5]), 6)
    (True, 0.0, -0.1)
    """
    if not isinstance(arm, SpatialArm) or arm.n != 6:
        raise ValueError(f"arm must be a 6-joint SpatialArm, got {arm!r}")
    if not arm._is_puma():
        raise ValueError("arm must have the PUMA structure (see puma_closed_form's docstring)")
    T = as_pose(target, "target")
    return _wrap(_puma_rows(arm, T, clip=False))


def _puma_rows(arm: SpatialArm, T: np.ndarray, clip: bool) -> np.ndarray:
    """The 8 rows of :func:`puma_closed_form` for poses T (..., 4, 4), not wrapped. With
    ``clip`` the arcsin/arccos arguments are clipped into [−1, 1] however far outside they
    are (every row finite: the configurations that get the wrist centre closest); without it
    only by rounding (:data:`ikcourse.tolerances.ANGLE_RCOND`), and rows beyond are NaN."""
    a2, a3, d3, d4, d6 = arm.a[1], arm.a[2], arm.d[2], arm.d[3], arm.d[5]
    R = T[..., :3, :3]
    c = T[..., :3, 3] - d6 * R[..., :, 2]                      # wrist centre
    cx, cy, cz = c[..., 0], c[..., 1], c[..., 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.hypot(cx, cy)
        s = _arc(np.arcsin, np.where(r > 0, d3 / np.where(r > 0, r, 1.0), np.sign(d3) * np.inf + 0.0 * d3), clip)
        phi = np.arctan2(cy, cx)
        t1 = np.stack([phi + s, phi + np.pi - s], -1)                       # (..., 2)
        u = cx[..., None] * np.cos(t1) + cy[..., None] * np.sin(t1)         # in-plane coordinates
        w = np.broadcast_to(cz[..., None], u.shape)
        L, beta = np.hypot(a3, d4), np.arctan2(d4, a3)
        D = (u**2 + w**2 - a2**2 - L**2) / (2 * a2 * L)
        gamma = _arc(np.arccos, D, clip)                                     # NaN out of reach
        gamma = np.stack([gamma, -gamma], -1)                               # (..., 2, 2)
        t3 = gamma - beta
        t2 = (np.arctan2(w, u)[..., None]
              - np.arctan2(L * np.sin(gamma), a2 + L * np.cos(gamma)))
    t1 = np.broadcast_to(t1[..., None], t2.shape)
    q = np.zeros(t2.shape + (2, 6))                                          # (..., 2, 2, 2, 6)
    q[..., 0] = t1[..., None]
    q[..., 1] = t2[..., None]
    q[..., 2] = t3[..., None]
    q[..., :3] -= arm.offset[:3]
    q3 = np.nan_to_num(q[..., 0, :])                                         # (..., 2, 2, 6)
    R03 = SpatialArm(arm.d[:3], arm.a[:3], arm.alpha[:3], arm.offset[:3]).fk(q3[..., :3])[..., :3, :3]
    # ³R₆ = Rot_z(θ4) Rot_x(π/2) Rot_z(θ5) Rot_x(−π/2) Rot_z(θ6) Rot_x(α6) = Rot_z(θ4) Rot_y(−θ5) Rot_z(θ6) Rot_x(α6)
    Rx6 = dh_transform(0.0, 0.0, 0.0, arm.alpha[5])[:3, :3]
    M = np.swapaxes(R03, -1, -2) @ R[..., None, None, :, :] @ Rx6.T
    sb = np.hypot(M[..., 0, 2], M[..., 1, 2])
    singular = sb <= ANGLE_RCOND
    for k, sign in enumerate((1.0, -1.0)):                                   # the wrist flip
        b = np.arctan2(sign * sb, M[..., 2, 2])
        # θ4 from the wrist axis; at the singularity (sin θ5 = 0) only θ4 ± θ6 is defined: θ4 = 0
        t4 = np.where(singular, 0.0, np.arctan2(sign * M[..., 1, 2], sign * M[..., 0, 2]))
        # θ6 from what is left, Rot_y(−b) Rot_z(−θ4) M = Rot_z(θ6): it absorbs the rounding of
        # θ4 (≈ ε / |sin θ5| near the singularity), so the pose stays exact to rounding
        c4, s4, cb, sbk = np.cos(t4), np.sin(t4), np.cos(b), np.sin(b)
        n00 = cb * (c4 * M[..., 0, 0] + s4 * M[..., 1, 0]) - sbk * M[..., 2, 0]
        n10 = -s4 * M[..., 0, 0] + c4 * M[..., 1, 0]
        q[..., k, 3] = t4
        q[..., k, 4] = -b
        q[..., k, 5] = np.arctan2(n10, n00)
    q[..., 3:] -= arm.offset[3:]
    q = np.where(np.isnan(q).any(-1, keepdims=True), np.nan, q)
    return q.reshape(q.shape[:-4] + (8, 6))


def _arc(fn, x: np.ndarray, clip: bool) -> np.ndarray:
    """``fn`` (arcsin or arccos) of ``x`` clipped into [−1, 1]: always with ``clip``, else only
    within rounding (|x| ≤ 1 + ANGLE_RCOND); NaN beyond."""
    inside = np.abs(x) <= 1.0 + ANGLE_RCOND
    y = fn(np.clip(x, -1.0, 1.0))
    return y if clip else np.where(inside, y, np.nan)


def puma_branch(arm: SpatialArm, q: ArrayLike) -> dict[str, np.ndarray]:
    """Which of the 8 branches of a PUMA-like arm each configuration is on (geometric tests).

    * ``"right"``: seen from above, looking from the base at the wrist centre, the upper arm (its
      shoulder offset ``d3 z1``) is on the right of that line (False: on the left);
    * ``"up"``: the elbow (origin of frame 2) is above the line from the shoulder to the wrist
      centre, in the arm's vertical plane (False: elbow down);
    * ``"flip"``: the wrist is flipped, ``θ5 < 0`` (wrapped).

    Parameters
    ----------
    arm : SpatialArm
        A PUMA-like arm (see :func:`puma_closed_form`).
    q : array_like, shape (..., 6)

    Returns
    -------
    dict of str to numpy.ndarray of bool, each of shape (...)

    Examples
    --------
    >>> arm = puma560()
    >>> b = puma_branch(arm, puma_closed_form(arm, arm.fk(np.array([0.3, 0.6, -0.9, 0.4, 0.8, -0.5]))))
    >>> len(set(zip(b["right"].tolist(), b["up"].tolist(), b["flip"].tolist())))
    8
    """
    F = arm.frames(q)
    z1 = F[..., 1, :3, 2]
    s = F[..., 1, :3, 3]
    e = F[..., 2, :3, 3]
    c = F[..., 6, :3, 3] - arm.d[5] * F[..., 6, :3, 2]          # wrist centre
    up_z = np.array([0.0, 0.0, 1.0])
    right_dir = np.cross(c * [1.0, 1.0, 0.0], up_z)
    m = np.cross(z1, c - s)
    m = np.where((m[..., 2] < 0)[..., None], -m, m)
    return {"right": np.sum(z1 * right_dir, axis=-1) * np.sign(arm.d[2] or 1.0) > 0,
            "up": np.sum((e - s) * m, axis=-1) > 0,
            "flip": _wrap(np.asarray(q, dtype=float)[..., 4] + arm.offset[4]) < 0}
