"""Rotations and poses in space: rotation vectors, homogeneous transforms, the 6-D pose error.

Notation (notebook 09): poses are 4 x 4 homogeneous matrices ``T = [[R, p], [0, 1]]``, shape
``(..., 4, 4)``, or the same pose as 6 numbers ``(p, rotation vector)`` (:func:`pose_vector`).
The **pose error** of ``T`` against a target ``T_d`` is the 6-vector ``(p − p_d, log(R R_dᵀ))``:
the position error and the rotation vector (axis × angle, angle in [0, π]) that turns the target
orientation into the current one. Every function broadcasts over the leading axes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array

__all__ = ["as_matrix", "as_pose", "hat", "homogeneous", "pose_error", "pose_matrix", "pose_vector",
           "rotation_from_vector", "rotation_vector", "target_form"]


def hat(v: ArrayLike) -> np.ndarray:
    """The skew-symmetric matrix ``[v]×`` with ``[v]× w = v × w``.

    Parameters
    ----------
    v : array_like, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> hat([1.0, 2.0, 3.0]) @ np.array([0.0, 0.0, 1.0])
    array([ 2., -1.,  0.])
    """
    v = as_float_array(v, "v", last_dim=3)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    o = np.zeros_like(x)
    return np.stack([np.stack([o, -z, y], -1), np.stack([z, o, -x], -1),
                     np.stack([-y, x, o], -1)], -2)


def rotation_from_vector(v: ArrayLike) -> np.ndarray:
    """The rotation matrix of a rotation vector (axis × angle), by Rodrigues' formula.

    ``R = I + (sin θ / θ) [v]× + ((1 − cos θ) / θ²) [v]×²`` with ``θ = ‖v‖`` (series near 0).

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Rotation vectors; the angle is the norm, in radians.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> rotation_from_vector([0.0, 0.0, np.pi / 2]).round(6) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    v = as_float_array(v, "v", last_dim=3)
    theta = np.linalg.norm(v, axis=-1)[..., None, None]
    small = theta < 1e-6
    t = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta**2 / 6, np.sin(t) / t)
    b = np.where(small, 0.5 - theta**2 / 24, (1.0 - np.cos(t)) / t**2)
    K = hat(v)
    return np.eye(3) + a * K + b * (K @ K)


def rotation_vector(R: ArrayLike) -> np.ndarray:
    """The rotation vector (axis × angle, angle in [0, π]) of rotation matrices: the matrix log.

    Accurate at every angle: ``θ = atan2(‖w‖, (tr R − 1) / 2)`` with ``w`` the axial vector of
    ``(R − Rᵀ) / 2``; near θ = π the axis comes from the symmetric part instead.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices (orthonormal, det +1; not checked here).

    Returns
    -------
    numpy.ndarray, shape (..., 3)

    Examples
    --------
    >>> rotation_vector(rotation_from_vector([0.3, -0.2, 0.1])).round(12).tolist()
    [0.3, -0.2, 0.1]
    >>> np.abs(rotation_vector(np.diag([1.0, -1.0, -1.0]))).round(6).tolist()   # θ = π about x
    [3.141593, 0.0, 0.0]
    """
    R = as_float_array(R, "R")
    if R.shape[-2:] != (3, 3):
        raise ValueError(f"R must have shape (..., 3, 3), got {R.shape}")
    w = 0.5 * np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                        R[..., 1, 0] - R[..., 0, 1]], -1)
    s = np.linalg.norm(w, axis=-1)
    c = np.clip(0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0), -1.0, 1.0)
    theta = np.arctan2(s, c)
    scale = np.where(s > 1e-12, theta / np.where(s > 1e-12, s, 1.0), 1.0 + theta**2 / 6)
    v_regular = scale[..., None] * w
    # near π: (R + Rᵀ)/2 − c I = (1 − c) n nᵀ; take its largest column, fix the sign with w
    B = 0.5 * (R + np.swapaxes(R, -1, -2)) - c[..., None, None] * np.eye(3)
    k = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
    col = np.take_along_axis(B, k[..., None, None], axis=-1)[..., 0]
    n = col / np.maximum(np.linalg.norm(col, axis=-1, keepdims=True), 1e-300)
    n = np.where((np.sum(n * w, axis=-1) < 0)[..., None], -n, n)
    v_pi = theta[..., None] * n
    return np.where((c < -0.99)[..., None], v_pi, v_regular)


def homogeneous(R: ArrayLike, p: ArrayLike) -> np.ndarray:
    """The 4 x 4 homogeneous transform ``[[R, p], [0, 1]]``.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
    p : array_like, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (..., 4, 4)

    Examples
    --------
    >>> homogeneous(np.eye(3), [1.0, 2.0, 3.0])[:, 3].tolist()
    [1.0, 2.0, 3.0, 1.0]
    """
    R = as_float_array(R, "R")
    p = as_float_array(p, "p", last_dim=3)
    if R.shape[-2:] != (3, 3):
        raise ValueError(f"R must have shape (..., 3, 3), got {R.shape}")
    shape = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = np.zeros(shape + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def as_pose(T: ArrayLike, name: str = "target", *, tol: float = 1e-6) -> np.ndarray:
    """``T`` as a float array of homogeneous transforms, or a ``ValueError`` naming ``name``.

    Checks the shape ``(..., 4, 4)``, the last row ``(0, 0, 0, 1)`` and that the rotation part is
    orthonormal with determinant +1 (to ``tol``).

    Examples
    --------
    >>> as_pose(np.eye(4)).shape
    (4, 4)
    >>> try:
    ...     as_pose(2 * np.eye(4))
    ... except ValueError as e:
    ...     print(e)
    target must be a homogeneous transform [[R, p], [0, 0, 0, 1]] with R a rotation (orthonormal, det +1)
    """
    T = as_float_array(T, name)
    if T.ndim < 2 or T.shape[-2:] != (4, 4):
        raise ValueError(f"{name} must have shape (..., 4, 4), got {T.shape}")
    R = T[..., :3, :3]
    ok = (np.allclose(T[..., 3, :], [0.0, 0.0, 0.0, 1.0], atol=tol)
          and np.allclose(R @ np.swapaxes(R, -1, -2), np.eye(3), atol=tol)
          and np.allclose(np.linalg.det(R), 1.0, atol=tol))
    if not ok:
        raise ValueError(f"{name} must be a homogeneous transform [[R, p], [0, 0, 0, 1]] "
                         "with R a rotation (orthonormal, det +1)")
    return T


def pose_error(T: ArrayLike, T_target: ArrayLike) -> np.ndarray:
    """The 6-D pose error ``(p − p_d, log(R R_dᵀ))`` of poses ``T`` against ``T_target``.

    Parameters
    ----------
    T, T_target : array_like, shape (..., 4, 4)
        Homogeneous transforms; they broadcast against each other.

    Returns
    -------
    numpy.ndarray, shape (..., 6)
        Position error (metres) then the rotation vector (radians) that turns the target
        orientation into the current one, both in the base frame. Zero iff the poses are equal.

    Examples
    --------
    >>> Td = homogeneous(rotation_from_vector([0.0, 0.0, 0.5]), [1.0, 0.0, 0.0])
    >>> pose_error(np.eye(4), Td).round(6).tolist()
    [-1.0, 0.0, 0.0, 0.0, 0.0, -0.5]
    """
    T = as_pose(T, "T")
    Td = as_pose(T_target, "T_target")
    dp = T[..., :3, 3] - Td[..., :3, 3]
    dR = T[..., :3, :3] @ np.swapaxes(Td[..., :3, :3], -1, -2)
    return np.concatenate(np.broadcast_arrays(dp, rotation_vector(dR)), axis=-1)


def as_matrix(target: ArrayLike, name: str) -> np.ndarray:
    """A pose target as homogeneous matrices (..., 4, 4), from matrices or pose vectors (..., 6).

    Examples
    --------
    >>> as_matrix(np.zeros(6), "target").tolist() == np.eye(4).tolist()
    True
    """
    t = as_float_array(target, name)
    return pose_matrix(t) if target_form(t) == "vector" else as_pose(t, name)


def target_form(t: np.ndarray) -> str | None:
    """What a spatial target array holds, from its shape: ``"matrix"`` (..., 4, 4), ``"vector"``
    (..., 6: a pose vector), ``"point"`` (..., 3), or None.

    Examples
    --------
    >>> target_form(np.eye(4)), target_form(np.zeros(6)), target_form(np.zeros((2, 3))), target_form(np.zeros(5))
    ('matrix', 'vector', 'point', None)
    """
    if t.ndim >= 2 and t.shape[-2:] == (4, 4):
        return "matrix"
    if t.ndim >= 1 and t.shape[-1] == 6:
        return "vector"
    if t.ndim >= 1 and t.shape[-1] == 3:
        return "point"
    return None


def pose_vector(T: ArrayLike) -> np.ndarray:
    """A pose as 6 numbers: position and rotation vector, ``(x, y, z, v1, v2, v3)``.

    The inverse of :func:`pose_matrix`. Use it to hand a pose target to a solver that expects
    a target vector.

    Parameters
    ----------
    T : array_like, shape (..., 4, 4)

    Returns
    -------
    numpy.ndarray, shape (..., 6)

    Examples
    --------
    >>> pose_vector(homogeneous(rotation_from_vector([0.0, 0.2, 0.0]), [1.0, 2.0, 3.0])).round(6).tolist()
    [1.0, 2.0, 3.0, 0.0, 0.2, 0.0]
    """
    T = as_pose(T, "T")
    return np.concatenate([T[..., :3, 3], rotation_vector(T[..., :3, :3])], axis=-1)


def pose_matrix(x: ArrayLike) -> np.ndarray:
    """The homogeneous transform of a pose vector ``(p, rotation vector)``; see :func:`pose_vector`.

    Parameters
    ----------
    x : array_like, shape (..., 6)

    Returns
    -------
    numpy.ndarray, shape (..., 4, 4)

    Examples
    --------
    >>> x = np.array([0.3, 0.1, 0.5, 0.4, -0.2, 1.0])
    >>> bool(np.allclose(pose_vector(pose_matrix(x)), x))
    True
    """
    x = as_float_array(x, "x", last_dim=6)
    return homogeneous(rotation_from_vector(x[..., 3:]), x[..., :3])
