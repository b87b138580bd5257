"""The spatial serial arm of a Denavit-Hartenberg table: FK, the 6 x n Jacobian, the PUMA 560.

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

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, choice, positive_float
from ikcourse.rotations import as_matrix, as_pose, pose_error, pose_matrix, pose_vector, target_form
from ikcourse.tolerances import STRUCTURE_RCOND

__all__ = ["PUMA560_DH", "SpatialArm", "dh_transform", "distinct_solutions", "puma560", "wrap_joints"]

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
        >>> from ikcourse.rotations import homogeneous, rotation_from_vector
        >>> a = np.eye(4); b = homogeneous(rotation_from_vector([0.0, 0.0, 0.1]), [1.0, 0.0, 0.0])
        >>> puma560().displacement(a, b).round(6).tolist()
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.1]
        """
        if choice(task, "task", TASKS) == "position":
            return as_float_array(end, "end", last_dim=3) - as_float_array(start, "start", last_dim=3)
        return pose_error(as_matrix(end, "end"), as_matrix(start, "start"))

    def _is_puma(self) -> bool:
        """True for the PUMA's structure (see :func:`ikcourse.puma.puma_closed_form`)."""
        zero = (self.d[0], self.a[0], self.d[1], self.a[3], self.d[4], self.a[4], self.a[5])
        twist = np.array([np.pi / 2, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2])
        return (self.n == 6 and not np.any(np.abs(zero) > STRUCTURE_RCOND * self.scale)
                and not np.any(np.abs(_wrap(self.alpha[:5] - twist)) > STRUCTURE_RCOND))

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
        from ikcourse.puma import _puma_rows   # puma imports this module

        rows = _puma_rows(self, as_matrix(target, "target"), clip=False)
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
        >>> from ikcourse.rotations import homogeneous
        >>> far = homogeneous(np.eye(3), [2.0, 0.0, 0.0])
        >>> rep = arm.reachability(np.stack([arm.fk(np.full(6, 0.3)), far]))
        >>> rep.reachable.tolist(), bool(rep.gap[1] > 1.0)
        ([True, False], True)
        """
        from ikcourse.puma import _puma_rows   # puma imports this module
        from ikcourse.workspace import Reachability

        if task != "pose" or not self._is_puma():
            return None
        T = as_matrix(target, "target")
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
        form = target_form(t)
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
        if target_form(target) == "vector":
            target = pose_matrix(target)
        return pose_error(T, target)


def puma560() -> SpatialArm:
    """The PUMA 560 of :data:`PUMA560_DH` (standard DH, metres, base frame at the shoulder).

    Examples
    --------
    >>> puma560().dh_rows()[1]
    (0.0, 0.0, 0.4318, 0.0)
    """
    return SpatialArm(**PUMA560_DH, name="PUMA 560")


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
