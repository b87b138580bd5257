"""Spatial serial arms: Denavit-Hartenberg parameters, FK, the 6 x n Jacobian, pose errors.

Notation (notebook 09)
----------------------
* **Standard (distal) Denavit-Hartenberg convention**, as in Spong & Vidyasagar and Corke's
  Robotics Toolbox (``DHRobot``), *not* Craig's modified (proximal) one. Link ``i`` is the
  homogeneous transform ``A_i = Rot_z(θi) · Trans_z(di) · Trans_x(ai) · Rot_x(αi)`` from frame
  ``i−1`` to frame ``i``; joint ``i`` turns about ``z_{i−1}``.
* FK is the product ``⁰T₆ = A₁(θ1) A₂(θ2) ⋯ A₆(θ6)``; a point with tool coordinates
  ``P_uvw`` is at ``P_xyz = ⁰T₆ P_uvw`` (homogeneous coordinates) in the base frame.
* Joint angles ``q = (θ1, .., θn)`` in radians, shape ``(..., n)``; every function broadcasts
  over the leading axes. Lengths in metres.
* Poses are 4 x 4 homogeneous matrices ``T = [[R, p], [0, 1]]``, shape ``(..., 4, 4)``.
* The **geometric Jacobian** ``J(q)``, shape ``(..., 6, n)``, maps joint rates to the tool's
  linear velocity (rows 0-2) and angular velocity (rows 3-5), both in the base frame:
  column i is ``(z_{i−1} × (p − o_{i−1}), z_{i−1})``.
* The **pose error** of ``T`` against a target ``T_d`` is the 6-vector
  ``(p − p_d, log(R R_dᵀ))``: the position error and the rotation vector (axis × angle, angle in
  [0, π]) that turns the target orientation into the current one. Its derivative along a joint
  motion is exactly ``J q̇`` at the target and differs from it by O(‖error‖) elsewhere, which
  keeps Newton-Raphson quadratic (notebook 09 measures it).

The arm type :class:`SpatialArm` implements the protocol of the course's solvers: ``n``,
``resolve_task(target, task)``, ``residual(q, target, task)`` and ``jacobian(q, task)``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, choice, positive_float
from ikcourse.tolerances import ANGLE_RCOND

SpatialTask = Literal["position", "pose"]
TASKS: tuple[str, ...] = ("position", "pose")
TASK_DIM: dict[str, int] = {"position": 3, "pose": 6}

#: The Unimation PUMA 560 in standard DH parameters (Corke's Robotics Toolbox model
#: ``Puma560``, after Corke & Armstrong-Hélouvry 1994); metres and radians. The base frame is at
#: the shoulder; the pedestal below it is left out (its height would only shift z).
PUMA560_DH: dict[str, tuple[float, ...]] = {
    "d": (0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0),
    "a": (0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0),
    "alpha": (np.pi / 2, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0.0),
}


# ---------------------------------------------------------------------------- rotations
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


# ---------------------------------------------------------------------------- DH
def dh_transform(theta: ArrayLike, d: ArrayLike, a: ArrayLike, alpha: ArrayLike) -> np.ndarray:
    """One standard-DH link transform ``Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α)``.

    ::

        [[cθ, −sθ cα,  sθ sα, a cθ],
         [sθ,  cθ cα, −cθ sα, a sθ],
         [ 0,     sα,     cα,    d],
         [ 0,      0,      0,    1]]

    Parameters
    ----------
    theta, d, a, alpha : array_like
        Broadcast against each other (shape ``(...)``).

    Returns
    -------
    numpy.ndarray, shape (..., 4, 4)

    Examples
    --------
    >>> dh_transform(np.pi / 2, 0.1, 0.5, 0.0).round(6) + 0.0
    array([[ 0. , -1. ,  0. ,  0. ],
           [ 1. ,  0. ,  0. ,  0.5],
           [ 0. ,  0. ,  1. ,  0.1],
           [ 0. ,  0. ,  0. ,  1. ]])
    """
    theta, d, a, alpha = np.broadcast_arrays(*(as_float_array(x, n) for x, n in
                                               ((theta, "theta"), (d, "d"), (a, "a"), (alpha, "alpha"))))
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    o, one = np.zeros_like(ct), np.ones_like(ct)
    rows = [np.stack([ct, -st * ca, st * sa, a * ct], -1),
            np.stack([st, ct * ca, -ct * sa, a * st], -1),
            np.stack([o, sa, ca, d], -1),
            np.stack([o, o, o, one], -1)]
    return np.stack(rows, -2)


class SpatialArm:
    """A serial arm of ``n`` revolute joints in space, given by its standard DH table.

    Parameters
    ----------
    d, a, alpha : array_like, shape (n,)
        DH link offsets (along ``z_{i−1}``), link lengths (along ``x_i``) and link twists
        (about ``x_i``, radians). Lengths may be negative (they are coordinates).
    offset : array_like, shape (n,), optional
        Joint-angle offsets: the DH angle is ``θi + offset_i`` (zeros by default).
    name : str
        Shown in the repr and in figure titles.

    The arm implements the solver protocol of the course: ``n``, ``resolve_task``, ``residual``
    and ``jacobian``. Tasks: ``"pose"`` (6 rows: position and rotation-vector orientation
    error; the target is a 4 x 4 homogeneous matrix or a ``(..., 4, 4)`` batch, or the same pose
    as a vector ``(p, rotation vector)``, shape ``(..., 6)``) and ``"position"`` (3 rows: the
    target is a point, shape ``(..., 3)``). A target is recognized by its shape: trailing
    ``(4, 4)`` or ``6`` → pose, trailing ``3`` → position (:meth:`resolve_task`).

    Examples
    --------
    >>> arm = puma560()
    >>> arm.n, arm.name
    (6, 'PUMA 560')
    >>> arm.fk(np.zeros(6))[:3, 3].round(5).tolist()      # the zero pose: (a2 + a3, −d3, d4)
    [0.4521, -0.15005, 0.4318]
    >>> arm.jacobian(np.zeros((10, 6))).shape
    (10, 6, 6)
    """

    def __init__(self, d: ArrayLike, a: ArrayLike, alpha: ArrayLike,
                 offset: ArrayLike | None = None, *, name: str = "") -> None:
        d = as_float_array(d, "d")
        if d.ndim != 1 or d.size == 0:
            raise ValueError(f"d must be a non-empty 1-D sequence of numbers, got shape {d.shape}")
        n = d.size
        a = as_float_array(a, "a")
        alpha = as_float_array(alpha, "alpha")
        offset = np.zeros(n) if offset is None else as_float_array(offset, "offset")
        for arr, label in ((a, "a"), (alpha, "alpha"), (offset, "offset")):
            if arr.shape != (n,):
                raise ValueError(f"{label} must have shape ({n},) like d, got {arr.shape}")
        if not isinstance(name, str):
            raise ValueError(f"name must be a string, got {name!r}")
        self._dh = {}
        for label, arr in (("d", d), ("a", a), ("alpha", alpha), ("offset", offset)):
            arr = np.array(arr, dtype=float, copy=True)
            arr.setflags(write=False)
            self._dh[label] = arr
        self.name = name

    # ------------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self._dh["d"].size)

    @property
    def d(self) -> np.ndarray:
        """DH link offsets, shape ``(n,)`` (read-only)."""
        return self._dh["d"]

    @property
    def a(self) -> np.ndarray:
        """DH link lengths, shape ``(n,)`` (read-only)."""
        return self._dh["a"]

    @property
    def alpha(self) -> np.ndarray:
        """DH link twists in radians, shape ``(n,)`` (read-only)."""
        return self._dh["alpha"]

    @property
    def offset(self) -> np.ndarray:
        """Joint-angle offsets in radians, shape ``(n,)`` (read-only)."""
        return self._dh["offset"]

    @property
    def reach(self) -> float:
        """An upper bound of the distance from the base origin to the tool: Σ (|ai| + |di|)."""
        return float(np.abs(self.a).sum() + np.abs(self.d).sum())

    def dh_rows(self) -> list[tuple[float, float, float, float]]:
        """The DH table as rows ``(offset, d, a, alpha)``, one per link.

        Examples
        --------
        >>> puma560().dh_rows()[2]
        (0.0, 0.15005, 0.0203, -1.5707963267948966)
        """
        return [tuple(float(x) for x in row) for row in
                zip(self.offset, self.d, self.a, self.alpha)]

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        return f"SpatialArm({label}n={self.n}, standard DH)"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SpatialArm) and all(
            np.array_equal(self._dh[k], other._dh[k]) for k in self._dh)

    def __hash__(self) -> int:
        return hash(tuple(tuple(v.tolist()) for v in self._dh.values()))

    # ------------------------------------------------------------------ kinematics
    def _q(self, q: ArrayLike, name: str = "q") -> np.ndarray:
        return as_float_array(q, name, last_dim=self.n)

    def link_transforms(self, q: ArrayLike) -> np.ndarray:
        """The link transforms ``A_1(θ1) .. A_n(θn)``.

        Parameters
        ----------
        q : array_like, shape (..., n)

        Returns
        -------
        numpy.ndarray, shape (..., n, 4, 4)

        Examples
        --------
        >>> puma560().link_transforms(np.zeros((2, 6))).shape
        (2, 6, 4, 4)
        """
        q = self._q(q)
        return dh_transform(q + self.offset, self.d, self.a, self.alpha)

    def frames(self, q: ArrayLike) -> np.ndarray:
        """Every frame in base coordinates: ``⁰T₀ = I, ⁰T₁, .., ⁰Tₙ``.

        Parameters
        ----------
        q : array_like, shape (..., n)

        Returns
        -------
        numpy.ndarray, shape (..., n + 1, 4, 4)

        Examples
        --------
        >>> F = puma560().frames(np.zeros(6))
        >>> F.shape, F[0].tolist() == np.eye(4).tolist()
        ((7, 4, 4), True)
        """
        A = self.link_transforms(q)
        out = np.empty(A.shape[:-3] + (self.n + 1, 4, 4))
        out[..., 0, :, :] = np.eye(4)
        for i in range(self.n):   # a loop over the joints, never over a batch
            out[..., i + 1, :, :] = out[..., i, :, :] @ A[..., i, :, :]
        return out

    def fk(self, q: ArrayLike) -> np.ndarray:
        """Forward kinematics: the tool pose ``⁰Tₙ = A₁(θ1) ⋯ Aₙ(θn)``.

        Parameters
        ----------
        q : array_like, shape (..., n)

        Returns
        -------
        numpy.ndarray, shape (..., 4, 4)

        Examples
        --------
        >>> T = puma560().fk([0.0, np.pi / 2, -np.pi / 2, 0.0, 0.0, 0.0])   # Corke's "ready" pose
        >>> T[:3, 3].round(5).tolist()
        [0.0203, -0.15005, 0.8636]
        """
        return self.frames(q)[..., -1, :, :]

    def joint_positions(self, q: ArrayLike) -> np.ndarray:
        """The origins of frames ``0 .. n`` in base coordinates.

        Parameters
        ----------
        q : array_like, shape (..., n)

        Returns
        -------
        numpy.ndarray, shape (..., n + 1, 3)

        Examples
        --------
        >>> puma560().joint_positions(np.zeros(6))[-1].round(5).tolist()
        [0.4521, -0.15005, 0.4318]
        """
        return self.frames(q)[..., :3, 3]

    def skeleton(self, q: ArrayLike) -> np.ndarray:
        """The points of a stick drawing: every frame origin and, between them, the DH corner.

        Link ``i`` is drawn as ``o_{i−1} → o_{i−1} + di z_{i−1}`` (the offset along the joint
        axis) ``→ o_i`` (the length along ``x_i``), so every DH parameter is a visible segment.

        Parameters
        ----------
        q : array_like, shape (..., n)

        Returns
        -------
        numpy.ndarray, shape (..., 2n + 1, 3)

        Examples
        --------
        >>> puma560().skeleton(np.zeros(6)).shape
        (13, 3)
        """
        F = self.frames(q)
        o = F[..., :3, 3]
        corner = o[..., :-1, :] + self.d[:, None] * F[..., :-1, :3, 2]
        pts = np.empty(o.shape[:-2] + (2 * self.n + 1, 3))
        pts[..., 0::2, :] = o
        pts[..., 1::2, :] = corner
        return pts

    def jacobian(self, q: ArrayLike, task: SpatialTask = "pose") -> np.ndarray:
        """The geometric Jacobian in the base frame.

        Column i is ``(z_{i−1} × (p − o_{i−1}), z_{i−1})``: the tool's linear and angular
        velocity when joint i alone turns at 1 rad/s.

        Parameters
        ----------
        q : array_like, shape (..., n)
        task : {"pose", "position"}
            ``"pose"`` gives all 6 rows, ``"position"`` the 3 linear-velocity rows.

        Returns
        -------
        numpy.ndarray, shape (..., 6, n) or (..., 3, n)

        Examples
        --------
        >>> J = puma560().jacobian(np.zeros(6))
        >>> J[5].round(6).tolist()        # z-components of the joint axes: z3 and z5 both vertical
        [1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
        """
        choice(task, "task", TASKS)
        F = self.frames(q)
        z = F[..., :-1, :3, 2]                    # (..., n, 3) joint axes z_0..z_{n-1}
        o = F[..., :-1, :3, 3]                    # (..., n, 3) their origins
        p = F[..., -1:, :3, 3]                    # (..., 1, 3) the tool origin
        lin = np.swapaxes(np.cross(z, p - o), -1, -2)
        if task == "position":
            return lin
        return np.concatenate([lin, np.swapaxes(z, -1, -2)], axis=-2)

    def manipulability(self, q: ArrayLike) -> np.ndarray:
        """Yoshikawa's manipulability ``w = √det(J Jᵀ)`` of the 6-row Jacobian (``|det J|`` for n = 6).

        Parameters
        ----------
        q : array_like, shape (..., n)

        Returns
        -------
        numpy.ndarray, shape (...)

        Examples
        --------
        >>> arm = puma560()
        >>> float(arm.manipulability([0.0, 0.8, -0.5, 0.3, 0.0, 0.2])) < 1e-12   # θ5 = 0: wrist singular
        True
        """
        J = self.jacobian(q)
        return np.prod(np.linalg.svd(J, compute_uv=False), axis=-1)

    # ------------------------------------------------------------------ solver protocol
    @property
    def scale(self) -> float:
        """The arm's size, Σ (|ai| + |di|) (= :attr:`reach`): lengths are compared relative to it."""
        return self.reach

    def task_dim(self, task: SpatialTask) -> int:
        """Rows of a task: 6 for ``"pose"``, 3 for ``"position"``.

        Examples
        --------
        >>> puma560().task_dim("pose")
        6
        """
        return TASK_DIM[choice(task, "task", TASKS)]

    def tool(self, q: ArrayLike, task: SpatialTask = "pose") -> np.ndarray:
        """Where the tool is in the task's coordinates: the pose vector ``(p, rotation vector)``
        (:func:`pose_vector`) or the position ``p``.

        Examples
        --------
        >>> puma560().tool(np.zeros(6), "position").round(5).tolist()
        [0.4521, -0.15005, 0.4318]
        """
        T = self.fk(q)
        return pose_vector(T) if choice(task, "task", TASKS) == "pose" else T[..., :3, 3]

    def displacement(self, start: ArrayLike, end: ArrayLike, task: SpatialTask = "pose") -> np.ndarray:
        """The task-space step from ``start`` to ``end``: the pose error of ``end`` against ``start``
        (:func:`pose_error`: position difference and the rotation vector of ``R_end R_startᵀ``),
        or ``end − start`` for points. Poses as 4 x 4 matrices or pose vectors.

        Examples
        --------
        >>> a = np.eye(4); b = homogeneous(rotation_from_vector([0.0, 0.0, 0.1]), [1.0, 0.0, 0.0])
        >>> puma560().displacement(a, b).round(6).tolist()
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.1]
        """
        if choice(task, "task", TASKS) == "position":
            return as_float_array(end, "end", last_dim=3) - as_float_array(start, "start", last_dim=3)
        return pose_error(_as_matrix(end, "end"), _as_matrix(start, "start"))

    def _is_puma(self) -> bool:
        zero = (self.d[0], self.a[0], self.d[1], self.a[3], self.d[4], self.a[4], self.a[5])
        twist = np.array([np.pi / 2, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2])
        return (self.n == 6 and not np.any(np.abs(zero) > 1e-12)
                and not np.any(np.abs(_wrap(self.alpha[:5] - twist)) > 1e-12))

    def closed_form(self, target: ArrayLike, task: SpatialTask = "pose"
                    ) -> tuple[np.ndarray, np.ndarray, bool] | None:
        """The 8 closed-form branches (:func:`puma_closed_form`) of a PUMA-like arm's pose targets.

        Returns ``(q (N, 8, 6), ok (N, 8), complete=False)`` (at the wrist singularity there are
        infinitely many solutions), or None for another arm or the position task. Never raises.

        Examples
        --------
        >>> arm = puma560()
        >>> q, ok, complete = arm.closed_form(arm.fk(np.array([[0.3, 0.6, -0.9, 0.4, 0.8, -0.5]])))
        >>> q.shape, bool(ok.all()), complete
        ((1, 8, 6), True, False)
        """
        if task != "pose" or not self._is_puma():
            return None
        rows = _puma_rows(self, _as_matrix(target, "target"), clip=False)
        ok = np.all(np.isfinite(rows), axis=-1)
        return _wrap(np.nan_to_num(rows)), ok, False

    def reachability(self, target: ArrayLike, task: SpatialTask = "pose", slack: float = 0.0):
        """Which pose targets a PUMA-like arm reaches (None: unknown, for other arms and tasks).

        A pose is reachable when some branch of :func:`puma_closed_form` exists (its wrist
        centre is within reach, to ``slack``). For an unreachable one, ``closest_q`` is the
        branch with the arcsin/arccos arguments clipped that comes closest (the wrist centre
        moved onto the edge of its reach, the orientation kept) and ``gap`` its ‖F‖.

        Examples
        --------
        >>> arm = puma560()
        >>> far = homogeneous(np.eye(3), [2.0, 0.0, 0.0])
        >>> rep = arm.reachability(np.stack([arm.fk(np.full(6, 0.3)), far]))
        >>> rep.reachable.tolist(), bool(rep.gap[1] > 1.0)
        ([True, False], True)
        """
        from ikcourse.workspace import Reachability

        if task != "pose" or not self._is_puma():
            return None
        T = _as_matrix(target, "target")
        exact = _puma_rows(self, T, clip=False)
        clipped = _puma_rows(self, T, clip=True)
        F = self.residual(np.nan_to_num(clipped), T[..., None, :, :])
        err = np.where(np.all(np.isfinite(clipped), axis=-1), np.linalg.norm(F, axis=-1), np.inf)
        best = np.argmin(err, axis=-1)
        gap = np.take_along_axis(err, best[..., None], axis=-1)[..., 0]
        exists = np.any(np.all(np.isfinite(exact), axis=-1), axis=-1)
        gap = np.where(exists, 0.0, gap)
        closest = np.take_along_axis(np.nan_to_num(clipped), best[..., None, None], axis=-2)[..., 0, :]
        return Reachability(gap=gap, closest_q=_wrap(closest), boundary=np.zeros(gap.shape, dtype=bool),
                            reachable=gap <= slack)

    def resolve_task(self, target: ArrayLike, task: SpatialTask | None = None) -> str:
        """The task a target asks for, from its shape.

        * trailing ``(4, 4)``: a pose as a homogeneous transform → ``"pose"``;
        * trailing ``6``: a pose as a vector ``(p, rotation vector)`` (:func:`pose_vector`) → ``"pose"``;
        * trailing ``3``: a point → ``"position"``.

        The shapes cannot be confused: 4 is never the length of a target vector, so ``(4, 4)`` is
        one matrix and ``(k, 4, 4)`` a batch of k. The vector form exists for solvers that treat a
        target as a vector of m numbers (``ikcourse.solvers.solve`` does). A given ``task`` is
        checked against the shape; a matrix target must be a homogeneous transform (:func:`as_pose`).

        Examples
        --------
        >>> arm = puma560()
        >>> arm.resolve_task(np.eye(4)), arm.resolve_task(np.zeros(6)), arm.resolve_task([0.5, 0.1, 0.3])
        ('pose', 'pose', 'position')
        """
        t = as_float_array(target, "target")
        form = _target_form(t)
        if task is not None:
            choice(task, "task", TASKS)
        shape_task = None if form is None else ("position" if form == "point" else "pose")
        if shape_task is None or (task is not None and task != shape_task):
            want = {"pose": "(..., 4, 4) (a homogeneous transform) or (..., 6) (p, rotation vector)",
                    "position": "(..., 3)"}
            expected = want[task] if task else f"{want['pose']}, or {want['position']} for a point"
            raise ValueError(f"target must have shape {expected}"
                             f"{f' for task={task!r}' if task else ''}, got {t.shape}")
        if form == "matrix":
            as_pose(t, "target")
        return shape_task

    def residual(self, q: ArrayLike, target: ArrayLike, task: SpatialTask | None = None) -> np.ndarray:
        """The IK residual ``F(θ)``: the pose error of ``FK(θ)`` against ``target``.

        Parameters
        ----------
        q : array_like, shape (..., n)
        target : array_like, shape (..., 4, 4), (..., 6) or (..., 3)
            A pose (homogeneous transform, or ``(p, rotation vector)``) or a point; broadcasts
            against ``q``'s leading axes. See :meth:`resolve_task`.
        task : {"pose", "position"}, optional
            Inferred from the target's shape when omitted.

        Returns
        -------
        numpy.ndarray, shape (..., 6) or (..., 3)
            ``(p − p_d, log(R R_dᵀ))`` for a pose (see :func:`pose_error`), ``p − p_d`` for a point.

        Examples
        --------
        >>> arm = puma560()
        >>> q = np.array([0.1, 0.7, -0.4, 0.3, 0.9, -0.2])
        >>> float(np.abs(arm.residual(q, arm.fk(q))).max()) < 1e-12
        True
        >>> float(np.abs(arm.residual(q, pose_vector(arm.fk(q)))).max()) < 1e-12
        True
        >>> arm.residual(np.zeros(6), [0.4521, -0.15005, 0.4318]).round(6).tolist()
        [0.0, 0.0, 0.0]
        """
        task = self.resolve_task(target, task)
        target = np.asarray(target, dtype=float)
        T = self.fk(q)
        if task == "position":
            return T[..., :3, 3] - target
        if _target_form(target) == "vector":
            target = pose_matrix(target)
        return pose_error(T, target)


def _as_matrix(target: ArrayLike, name: str) -> np.ndarray:
    """A pose target as homogeneous matrices (..., 4, 4), from matrices or pose vectors."""
    t = as_float_array(target, name)
    return pose_matrix(t) if _target_form(t) == "vector" else as_pose(t, name)


def _target_form(t: np.ndarray) -> str | None:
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


def puma560() -> SpatialArm:
    """The PUMA 560 of :data:`PUMA560_DH` (standard DH, metres, base frame at the shoulder).

    Examples
    --------
    >>> puma560().dh_rows()[1]
    (0.0, 0.0, 0.4318, 0.0)
    """
    return SpatialArm(**PUMA560_DH, name="PUMA 560")


# ---------------------------------------------------------------------------- branches
def wrap_joints(q: ArrayLike) -> np.ndarray:
    """Joint angles wrapped into (−π, π] (revolute joints without limits: θ and θ + 2π are one).

    Examples
    --------
    >>> wrap_joints([3 * np.pi / 2, -np.pi, 0.25]).round(4).tolist()
    [-1.5708, 3.1416, 0.25]
    """
    return _wrap(as_float_array(q, "q"))


def _wrap(q: np.ndarray) -> np.ndarray:
    w = np.remainder(q + np.pi, 2 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def distinct_solutions(q: ArrayLike, tol: float = 1e-6) -> np.ndarray:
    """The distinct configurations among many IK solutions (angles compared modulo 2π).

    Two solutions are the same branch when every wrapped joint angle differs by less than ``tol``
    (radians, on the circle). Greedy clustering; the first solution of each cluster represents it.

    Parameters
    ----------
    q : array_like, shape (k, n)
        Solutions, e.g. the converged results of many seeded starts.
    tol : float
        Joint-space tolerance in radians.

    Returns
    -------
    numpy.ndarray, shape (b, n)
        One wrapped representative per branch, sorted by θ1, then θ2, ... (deterministic).

    Examples
    --------
    >>> q = [[0.1, 0.2], [0.1 + 2 * np.pi, 0.2 - 1e-9], [0.1, -0.2]]
    >>> distinct_solutions(q).round(3).tolist()
    [[0.1, -0.2], [0.1, 0.2]]
    """
    q = wrap_joints(as_float_array(q, "q"))
    tol = positive_float(tol, "tol")
    if q.ndim != 2:
        raise ValueError(f"q must have shape (k, n), got {q.shape}")
    reps: list[np.ndarray] = []
    for row in q:       # k is small (a few hundred starts); greedy clustering is clear and exact
        if not any(np.abs(wrap_joints(row - r)).max() < tol for r in reps):
            reps.append(row)
    if not reps:
        return np.empty((0, q.shape[1]))
    out = np.array(reps)
    return out[np.lexsort(out.T[::-1].round(9))]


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
    zero = (arm.d[0], arm.a[0], arm.d[1], arm.a[3], arm.d[4], arm.a[4], arm.a[5])
    twist = np.array([np.pi / 2, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2])
    if np.any(np.abs(zero) > 1e-12) or np.any(np.abs(wrap_joints(arm.alpha[:5] - twist)) > 1e-12):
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
