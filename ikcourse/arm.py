"""The planar serial arm: forward kinematics, joint positions and Jacobians.

Notation (used everywhere in the course)
----------------------------------------
* ``n`` revolute joints in the plane, link lengths ``L1 .. Ln`` (any unit, metres in the notebooks).
* Joint angles ``q = (θ1, .., θn)`` in **radians**; θ1 is measured from the x axis, every
  later θi relative to the previous link, counter-clockwise positive.
* Absolute link angles ``φi = θ1 + .. + θi``; the tool orientation is ``φ = φn``.
* Tip (end-effector) position ``x = Σ Li cos φi``, ``y = Σ Li sin φi``.
* Arrays: configurations have shape ``(..., n)``; every method broadcasts over the
  leading axes, so a 500 x 500 grid of configurations is one call.
* Tasks: ``"position"`` (x, y) has m = 2 rows, ``"pose"`` (x, y, φ) has m = 3 rows.
"""

from __future__ import annotations

import numbers
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, choice
from ikcourse.workspace import Reachability, annulus, annulus_gap, chain_reachability, rounding_slack

Task = Literal["position", "pose"]
TASKS: tuple[str, ...] = ("position", "pose")
TASK_DIM: dict[str, int] = {"position": 2, "pose": 3}


def wrap_angle(angle: ArrayLike) -> np.ndarray:
    """Wrap angles to the interval (-π, π].

    Parameters
    ----------
    angle : array_like
        Angles in radians, any shape.

    Returns
    -------
    numpy.ndarray
        The same angles, shifted by multiples of 2π into (-π, π].

    Examples
    --------
    >>> import numpy as np
    >>> wrap_angle([3 * np.pi / 2, -np.pi, np.pi, 0.5]).round(4).tolist()
    [-1.5708, 3.1416, 3.1416, 0.5]
    """
    a = np.asarray(angle, dtype=float)
    wrapped = np.remainder(a + np.pi, 2 * np.pi) - np.pi
    return np.where(wrapped == -np.pi, np.pi, wrapped)


def task_for_target(target: np.ndarray, task: str | None) -> str:
    """Infer the task from a target's last dimension (2 → position, 3 → pose).

    Raises ``ValueError`` naming ``task`` or ``target`` when they disagree.

    Examples
    --------
    >>> import numpy as np
    >>> task_for_target(np.zeros(2), None), task_for_target(np.zeros(3), None)
    ('position', 'pose')
    """
    if task is None:
        if target.ndim == 0 or target.shape[-1] not in (2, 3):
            raise ValueError(
                f"target must have last dimension 2 (x, y) or 3 (x, y, phi), got shape {target.shape}")
        return "position" if target.shape[-1] == 2 else "pose"
    choice(task, "task", TASKS)
    if target.ndim == 0 or target.shape[-1] != TASK_DIM[task]:
        raise ValueError(
            f"target must have last dimension {TASK_DIM[task]} for task={task!r}, got shape {target.shape}")
    return task


class PlanarArm:
    """A planar serial arm of ``n`` revolute joints.

    Parameters
    ----------
    lengths : array_like, shape (n,)
        Link lengths L1..Ln; each finite and > 0.

    Examples
    --------
    The 3-link arm of the lecture's worked Newton-Raphson example:

    >>> import numpy as np
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> arm.n, arm.reach
    (3, (0.0, 4.0))
    >>> q0 = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
    >>> arm.pose(q0).round(4).tolist()        # x, y, phi
    [0.5, 3.5981, 2.0944]
    """

    def __init__(self, lengths: ArrayLike) -> None:
        arr = np.array(lengths, dtype=float, copy=True) if _is_real_sequence(lengths) else None
        if arr is None or arr.ndim != 1 or arr.size == 0:
            raise ValueError(f"lengths must be a non-empty 1-D sequence of numbers, got {lengths!r}")
        if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
            raise ValueError(f"lengths must all be finite and > 0, got {lengths!r}")
        arr.setflags(write=False)
        self._lengths = arr

    # ------------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of joints (and links)."""
        return int(self._lengths.size)

    @property
    def lengths(self) -> np.ndarray:
        """Link lengths, shape ``(n,)`` (read-only)."""
        return self._lengths

    @property
    def reach(self) -> tuple[float, float]:
        """Inner and outer radius ``(r_min, r_max)`` of the reachable annulus.

        ``r_max = Σ Li``; ``r_min = max(0, 2 max(Li) − Σ Li)``: the longest link folded
        back by all the others.

        Examples
        --------
        >>> PlanarArm([2.0, 1.0]).reach
        (1.0, 3.0)
        """
        return annulus(self._lengths)

    @property
    def scale(self) -> float:
        """The arm's size, ``Σ Li``: lengths are compared relative to it (see :mod:`ikcourse.protocol`).

        Examples
        --------
        >>> PlanarArm([2.0, 1.0, 1.0]).scale
        4.0
        """
        return float(self._lengths.sum())

    def __repr__(self) -> str:
        return f"PlanarArm(lengths={self._lengths.tolist()})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, PlanarArm) and np.array_equal(self._lengths, other._lengths)

    def __hash__(self) -> int:
        return hash(tuple(self._lengths.tolist()))

    # ------------------------------------------------------------------ kinematics
    def _angles(self, q: ArrayLike, name: str = "q") -> np.ndarray:
        q = as_float_array(q, name, last_dim=self.n)
        return np.cumsum(q, axis=-1)

    def _link_angles(self, q: np.ndarray) -> np.ndarray:
        """The absolute angles φ1..φn of configurations ``q`` (..., n), links first: shape
        (n, ...), contiguous. The same sums, in the same order, as ``np.cumsum(q, axis=-1)``
        (so the same bits), without cumsum's slow pass along a short last axis."""
        by_joint = q.transpose((q.ndim - 1,) + tuple(range(q.ndim - 1)))   # (np.moveaxis, faster)
        phi = np.empty(by_joint.shape)
        phi[0] = by_joint[0]
        for i in range(1, self.n):
            phi[i] = phi[i - 1] + by_joint[i]
        return phi

    def joint_positions(self, q: ArrayLike) -> np.ndarray:
        """Positions of the base, every joint and the tip.

        Parameters
        ----------
        q : array_like, shape (..., n)
            Joint angles in radians.

        Returns
        -------
        numpy.ndarray, shape (..., n + 1, 2)
            Row 0 is the base (0, 0), row n the tip.

        Examples
        --------
        >>> PlanarArm([1.0, 1.0]).joint_positions([0.0, np.pi / 2]).round(6).tolist()
        [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
        """
        phi = self._angles(q)
        steps = self._lengths[..., None] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        zero = np.zeros(steps.shape[:-2] + (1, 2))
        return np.concatenate([zero, np.cumsum(steps, axis=-2)], axis=-2)

    def fk(self, q: ArrayLike) -> np.ndarray:
        """Forward kinematics: the tip position.

        Parameters
        ----------
        q : array_like, shape (..., n)
            Joint angles in radians.

        Returns
        -------
        numpy.ndarray, shape (..., 2)
            ``x = Σ Li cos(θ1 + .. + θi)``, ``y = Σ Li sin(θ1 + .. + θi)``.

        Examples
        --------
        >>> arm = PlanarArm([2.0, 1.0])
        >>> arm.fk([0.0, 0.0]).tolist()
        [3.0, 0.0]
        >>> arm.fk(np.zeros((500, 500, 2))).shape        # a whole grid in one call
        (500, 500, 2)
        """
        return self._tip(self._link_angles(as_float_array(q, "q", last_dim=self.n)))

    def _tip(self, by_link: np.ndarray, extra: int = 0, cs: tuple | None = None) -> np.ndarray:
        # a sum over the links written out (not a matmul, whose BLAS path differs between a
        # batch and a single configuration): the same q gives the same bits in any batch.
        # ``by_link`` is the link angles, links first and contiguous (:meth:`_link_angles`):
        # every per-link row is one fast pass, and cos/sin see a contiguous array for one
        # configuration and for a batch alike (numpy may use another, differently rounded,
        # loop for strided input). ``cs`` = (cos, sin) of it when already computed; ``extra``
        # leaves that many more columns after (x, y), uninitialised.
        L = self._lengths
        c, s = (np.cos(by_link), np.sin(by_link)) if cs is None else cs
        x, y = L[0] * c[0], L[0] * s[0]
        for i in range(1, self.n):
            x = x + L[i] * c[i]
            y = y + L[i] * s[i]
        out = np.empty(by_link.shape[1:] + (2 + extra,))
        out[..., 0], out[..., 1] = x, y
        return out

    def pose(self, q: ArrayLike) -> np.ndarray:
        """Tip position and orientation ``(x, y, φ)`` with ``φ = θ1 + .. + θn`` (not wrapped).

        Parameters
        ----------
        q : array_like, shape (..., n)

        Returns
        -------
        numpy.ndarray, shape (..., 3)

        Examples
        --------
        >>> PlanarArm([1.0, 1.0]).pose([np.pi / 2, -np.pi / 2]).round(6).tolist()
        [1.0, 1.0, 0.0]
        """
        phi = self._link_angles(as_float_array(q, "q", last_dim=self.n))
        out = self._tip(phi, extra=1)
        out[..., 2] = phi[-1]
        return out

    def jacobian(self, q: ArrayLike, task: Task = "position") -> np.ndarray:
        """The Jacobian ``J = ∂(x, y[, φ]) / ∂(θ1..θn)``, in closed form.

        Column i is the tip velocity when joint i alone turns at 1 rad/s:
        ``∂x/∂θi = −Σ_{k≥i} Lk sin φk``, ``∂y/∂θi = Σ_{k≥i} Lk cos φk``, ``∂φ/∂θi = 1``.

        Parameters
        ----------
        q : array_like, shape (..., n)
            Joint angles in radians.
        task : {"position", "pose"}
            ``"position"`` gives the 2 x n Jacobian of (x, y); ``"pose"`` adds the row of φ.

        Returns
        -------
        numpy.ndarray, shape (..., 2, n) or (..., 3, n)

        Examples
        --------
        >>> arm = PlanarArm([2.0, 1.0, 1.0])
        >>> arm.jacobian([0.0, 0.0, 0.0]).tolist()       # the lecture's singular home position
        [[0.0, 0.0, 0.0], [4.0, 2.0, 1.0]]
        >>> arm.jacobian(np.zeros((4, 3)), task="pose").shape
        (4, 3, 3)
        """
        choice(task, "task", TASKS)
        phi = self._link_angles(as_float_array(q, "q", last_dim=self.n))
        J = self._jacobian_links(np.cos(phi), np.sin(phi), TASK_DIM[task])
        return np.ascontiguousarray(np.moveaxis(J, (0, 1), (-2, -1)))

    def _jacobian_links(self, c: np.ndarray, s: np.ndarray, m: int) -> np.ndarray:
        """The Jacobian from cos φi, sin φi (n, ...), rows and columns first: shape (m, n, ...).

        Column i collects links i..n, summed from the tip inwards (``lx[n-1] + lx[n-2] + ...``,
        the order of a reversed cumulative sum); ``0.0 - x`` avoids printing -0.0."""
        n = self.n
        L = self._lengths.reshape((n,) + (1,) * (c.ndim - 1))
        lx, ly = L * c, L * s
        J = np.empty((m, n) + c.shape[1:])
        sx, sy = lx[n - 1], ly[n - 1]
        J[0, n - 1], J[1, n - 1] = 0.0 - sy, sx
        for i in range(n - 2, -1, -1):
            sx, sy = sx + lx[i], sy + ly[i]
            J[0, i], J[1, i] = 0.0 - sy, sx
        if m == 3:
            J[2] = 1.0
        return J

    @property
    def _residual_jacobian(self):
        """The solvers' optional hook (see :mod:`ikcourse.protocol`): :meth:`_fused`, or None
        for a subclass that redefines the kinematics (the solvers then call its own methods).
        """
        cls = type(self)
        if cls is not PlanarArm and any(getattr(cls, name) is not getattr(PlanarArm, name)
                                        for name in ("residual", "jacobian", "pose", "fk")):
            return None
        return self._fused

    def _fused(self, q: np.ndarray, target: np.ndarray, task: str
               ) -> tuple[np.ndarray, np.ndarray]:
        """``(residual(q, target, task), jacobian(q, task))`` from one pass over the links, for
        the solvers: q (K, n) and target (K, m), float arrays already checked, so nothing is
        validated here. The same bits (and memory layout) as the two public methods: the
        same sums in the same order, the same cos/sin of contiguous link-major angles."""
        n, K, m = self.n, q.shape[0], TASK_DIM[task]
        phi = np.empty((n, K))                          # (n, K), as _link_angles
        phi[0] = q[:, 0]
        for i in range(1, n):
            np.add(phi[i - 1], q[:, i], out=phi[i])
        lc = np.empty((2, n, K))
        np.cos(phi, out=lc[0])
        np.sin(phi, out=lc[1])
        lc *= self._lengths[:, None]                    # L_i cos φ_i, L_i sin φ_i
        tip = lc[:, 0] + lc[:, 1] if n > 1 else lc[:, 0]
        for i in range(2, n):                           # the tip, from the base outwards
            tip += lc[:, i]
        F = np.empty((K, m))
        np.subtract(tip, target[:, :2].T, out=F[:, :2].T)
        if m == 3:                                      # wrap_angle, inlined
            w = F[:, 2]
            np.subtract(phi[n - 1], target[:, 2], out=w)
            w += np.pi
            np.remainder(w, 2 * np.pi, out=w)
            w -= np.pi
            np.copyto(w, np.pi, where=w == -np.pi)
        back = np.empty((2, n, K))                      # Jacobian columns, from the tip inwards
        back[:, n - 1] = lc[:, n - 1]
        for i in range(n - 2, -1, -1):
            np.add(back[:, i + 1], lc[:, i], out=back[:, i])
        J = np.empty((K, m, n))
        by_row = J.transpose(1, 2, 0)                   # (m, n, K), a view
        np.subtract(0.0, back[1], out=by_row[0])        # 0.0 - x avoids printing -0.0
        by_row[1] = back[0]
        if m == 3:
            J[:, 2] = 1.0
        return F, J

    def resolve_task(self, target: ArrayLike, task: Task | None = None) -> str:
        """The task a target asks for: ``task`` if given (checked), else 2 values → position, 3 → pose.

        Solvers call this so that any arm type can define its own tasks.

        Examples
        --------
        >>> PlanarArm([1.0, 1.0]).resolve_task([1.0, 0.5])
        'position'
        """
        return task_for_target(as_float_array(target, "target"), task)

    def task_dim(self, task: Task) -> int:
        """Rows of a task: 2 for ``"position"``, 3 for ``"pose"``.

        Examples
        --------
        >>> PlanarArm([1.0]).task_dim("pose")
        3
        """
        return TASK_DIM[choice(task, "task", TASKS)]

    def tool(self, q: ArrayLike, task: Task = "position") -> np.ndarray:
        """Where the tool is in the task's coordinates: :meth:`fk` (position) or :meth:`pose`.

        Examples
        --------
        >>> PlanarArm([1.0, 1.0]).tool([0.0, 0.0], "pose").tolist()
        [2.0, 0.0, 0.0]
        """
        return self.pose(q) if choice(task, "task", TASKS) == "pose" else self.fk(q)

    def displacement(self, start: ArrayLike, end: ArrayLike, task: Task = "position") -> np.ndarray:
        """The task-space step from ``start`` to ``end``: ``end − start``, the angle wrapped to (−π, π].

        Examples
        --------
        >>> PlanarArm([1.0]).displacement([0.0, 0.0, 3.0], [1.0, 0.0, -3.0], "pose").round(4).tolist()
        [1.0, 0.0, 0.2832]
        """
        m = self.task_dim(task)
        a = as_float_array(start, "start", last_dim=m)
        b = as_float_array(end, "end", last_dim=m)
        d = b - a
        if task == "position":
            return d
        return np.concatenate([d[..., :2], wrap_angle(d[..., 2:])], axis=-1)

    def reachability(self, target: ArrayLike, task: Task = "position", slack: float = 0.0
                     ) -> Reachability:
        """Which targets the arm reaches: the annulus test of :mod:`ikcourse.workspace`.

        * position: the tip must lie in the annulus ``r_min ≤ ‖(x, y)‖ ≤ r_max``;
        * pose: the wrist ``(x, y) − L_n (cos φ, sin φ)`` must be reachable by the first
          n − 1 links (for one link: the wrist is the base). The closest pose keeps φ.

        Parameters
        ----------
        target : array_like, shape (..., 2) or (..., 3)
        task : {"position", "pose"}
        slack : float
            A length: targets that close to a boundary count as on it (default 0).

        Returns
        -------
        Reachability
            ``gap`` how far each target is from the reachable set, ``closest_q`` (..., n) a
            configuration reaching the closest reachable target (the target itself on a boundary).

        Examples
        --------
        >>> arm = PlanarArm([2.0, 1.0])
        >>> r = arm.reachability([[5.0, 0.0], [0.5, 0.0], [2.0, 0.0]], "position")
        >>> r.gap.tolist()
        [2.0, 0.5, 0.0]
        >>> arm.fk(r.closest_q[:2]).round(6).tolist()
        [[3.0, 0.0], [1.0, 0.0]]
        """
        m = self.task_dim(task)
        target = as_float_array(target, "target", last_dim=m)
        L = self._lengths
        if task == "position":
            return chain_reachability(L, target, slack)
        phi = target[..., 2]
        wrist = target[..., :2] - L[-1] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        rep = chain_reachability(L[:-1], wrist, slack)
        q_last = phi - rep.closest_q.sum(axis=-1)
        return Reachability(gap=rep.gap, closest_q=np.concatenate([rep.closest_q, q_last[..., None]], -1),
                            boundary=rep.boundary, reachable=rep.reachable,
                            distance=rep.distance, infinite=rep.infinite, r_min=rep.r_min,
                            r_max=rep.r_max, target=wrist)

    def closed_form(self, target: ArrayLike, task: Task = "position"
                    ) -> tuple[np.ndarray, np.ndarray, bool] | None:
        """Every exact solution, where the arm has a closed form (2 links: position; 3 links: pose).

        Never raises for an unreachable target: its rows are flagged in ``ok`` (the returned
        angles are those of the nearest boundary point, a valid start).

        Parameters
        ----------
        target : array_like, shape (N, m)
        task : {"position", "pose"}

        Returns
        -------
        (q, ok, complete) or None
            ``q`` shape (N, 2, n), the two elbow branches (:func:`ikcourse.geometric.two_link_ik`,
            :func:`ikcourse.geometric.three_link_pose_ik`); ``ok`` shape (N, 2): the solution
            exists (to rounding); ``complete`` True: these are all the solutions. None for
            other arms and tasks.

        Examples
        --------
        >>> q, ok, complete = PlanarArm([1.0, 1.0]).closed_form(np.array([[1.0, 1.0], [3.0, 0.0]]))
        >>> np.degrees(q[0]).round(6).tolist(), ok.tolist(), complete
        ([[0.0, 90.0], [90.0, -90.0]], [[True, True], [False, False]], True)
        >>> PlanarArm([1.0, 1.0, 1.0]).closed_form(np.zeros((1, 2))) is None
        True
        """
        from ikcourse.geometric import two_link_branches   # geometric imports this module

        m = self.task_dim(task)
        target = as_float_array(target, "target", last_dim=m)
        L = self._lengths
        if self.n == 2 and task == "position":
            point = target
        elif self.n == 3 and task == "pose":
            phi = target[..., 2]
            point = np.empty(target.shape[:-1] + (2,))      # the wrist (one array op per axis)
            point[..., 0] = target[..., 0] - L[2] * np.cos(phi)
            point[..., 1] = target[..., 1] - L[2] * np.sin(phi)
        else:
            return None
        # the reachable test of chain_reachability(L[:2], point, rounding_slack(L)), alone
        r_min, r_max = annulus(L[:2])
        r = np.hypot(point[..., 0], point[..., 1])
        reachable = annulus_gap(r, r_min, r_max) <= rounding_slack(L)
        q2 = two_link_branches(float(L[0]), float(L[1]), point)
        if task == "pose":
            q = np.empty(q2.shape[:-1] + (3,))
            q[..., :2] = q2
            q[..., 2] = wrap_angle(target[..., None, 2] - q2.sum(axis=-1))
        else:
            q = q2
        ok = np.empty(reachable.shape + (2,), dtype=bool)
        ok[...] = reachable[..., None]
        return q, ok, True

    def residual(self, q: ArrayLike, target: ArrayLike, task: Task | None = None) -> np.ndarray:
        """The IK residual ``F(θ) = FK(θ) − target``.

        Parameters
        ----------
        q : array_like, shape (..., n)
            Joint angles in radians.
        target : array_like, shape (..., 2) or (..., 3)
            Desired ``(x, y)`` or ``(x, y, φ)``; broadcasts against ``q``'s leading axes.
        task : {"position", "pose"}, optional
            Inferred from the target when omitted (2 values → position, 3 → pose).

        Returns
        -------
        numpy.ndarray, shape (..., m)
            For the pose task the angle error is wrapped to (−π, π], so a target
            orientation of 2π/3 and one of 2π/3 − 2π are the same target.

        Examples
        --------
        >>> arm = PlanarArm([2.0, 1.0, 1.0])
        >>> q0 = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
        >>> arm.residual(q0, [0.5, 3.0, 2 * np.pi / 3]).round(4).tolist()
        [0.0, 0.5981, 0.0]
        """
        target = as_float_array(target, "target")
        task = task_for_target(target, task)
        tool = self.pose(q) if task == "pose" else self.fk(q)
        try:
            f = tool - target
        except ValueError as exc:
            raise ValueError(f"target {target.shape} does not broadcast against q's leading "
                             f"axes {tool.shape[:-1]}") from exc
        if task == "position":
            return f
        return np.concatenate([f[..., :2], wrap_angle(f[..., 2:])], axis=-1)


def _is_real_sequence(value) -> bool:
    """True for a sequence (or array) of real numbers: no strings, booleans or complex numbers."""
    try:
        items = np.asarray(value, dtype=object).ravel().tolist()
    except (TypeError, ValueError):
        return False
    return all(isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_)) for v in items)
