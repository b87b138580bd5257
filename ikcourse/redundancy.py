"""Redundancy: the null space of a wide Jacobian and self-motion, the joint motion that keeps the tool still.

A 3-link planar arm asked for a tip *position* has one joint more than the task needs:
``J`` is 2 x 3, its null space is a line, and moving the joints along it moves the elbow
while the tip stays put, to first order. Following that line (and correcting the drift
with a pseudoinverse step) traces the **self-motion** manifold: every configuration that
reaches the same point.

Examples
--------
>>> import numpy as np
>>> from ikcourse import PlanarArm
>>> arm = PlanarArm([2.0, 1.0, 1.0])
>>> q = np.array([0.3, 0.6, 0.9])
>>> v = null_direction(arm.jacobian(q))
>>> bool(np.abs(arm.jacobian(q) @ v).max() < 1e-12), round(float(np.linalg.norm(v)), 12)
(True, 1.0)
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float, positive_int
from ikcourse.protocol import require_arm


def null_direction(J: ArrayLike) -> np.ndarray:
    """The unit vector spanning the null space of an m x (m+1) Jacobian, smooth in J.

    Computed as the generalized cross product of the rows (component i is
    ``(−1)^i det(J without column i)``), so, unlike an SVD, its sign does not flip between
    neighbouring configurations. At a singular J (rank < m) it is 0.

    Parameters
    ----------
    J : array_like, shape (..., m, m + 1)

    Returns
    -------
    numpy.ndarray, shape (..., m + 1)

    Examples
    --------
    >>> null_direction([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]).tolist()
    [0.0, 0.0, 1.0]
    >>> null_direction([[0.0, 0.0, 0.0], [4.0, 2.0, 1.0]]).tolist()   # singular: no direction
    [0.0, 0.0, 0.0]
    """
    J = as_float_array(J, "J", ndim_min=2)
    m, n = J.shape[-2:]
    if n != m + 1:
        raise ValueError(f"J must have shape (..., m, m + 1), got {J.shape}")
    comps = []
    for i in range(n):
        minor = np.delete(J, i, axis=-1)
        comps.append((-1.0) ** i * np.linalg.det(minor))
    v = np.stack(comps, axis=-1)
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    scale = np.linalg.norm(J, axis=(-2, -1))[..., None] ** m
    unit = np.where(norm > 1e-12 * np.maximum(scale, 1e-300), v / np.where(norm > 0, norm, 1.0), 0.0)
    return unit + 0.0   # + 0.0 turns -0.0 into 0.0


#: Pseudoinverse corrections θ ← θ − J⁺F after every step of :func:`self_motion`.
SELF_MOTION_CORRECTIONS: int = 2


def self_motion(arm: Any, q: ArrayLike, length: float = np.pi, steps: int = 180,
                task: str = "position", *, corrections: int = SELF_MOTION_CORRECTIONS) -> np.ndarray:
    """Configurations along the self-motion through ``q``: the tip stays where ``q`` puts it.

    From ``q`` the path follows :func:`null_direction` both ways (midpoint steps of arc
    length ``length / steps`` in joint space), each step followed by ``corrections``
    pseudoinverse corrections ``θ ← θ − J⁺F`` that pull the tip back onto the target.

    Parameters
    ----------
    arm : Arm
        Any arm answering :class:`ikcourse.protocol.Arm`, with ``n = m + 1`` joints for the
        task (3 joints for a planar position task).
    q : array_like, shape (n,)
    length : float
        Joint-space arc length to follow in each direction.
    steps : int
        Steps in each direction.
    task : str
    corrections : int
        Pseudoinverse corrections after each step (default :data:`SELF_MOTION_CORRECTIONS`).

    Returns
    -------
    numpy.ndarray, shape (2 * steps + 1, n)
        Row ``steps`` is ``q``; rows before it go one way, rows after it the other.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> path = self_motion(arm, [0.3, 0.6, 0.9], length=1.0, steps=50)
    >>> path.shape
    (101, 3)
    >>> tip = arm.fk(np.array([0.3, 0.6, 0.9]))
    >>> bool(np.abs(arm.fk(path) - tip).max() < 1e-9)
    True
    """
    arm = require_arm(arm)
    q = as_float_array(q, "q", last_dim=int(arm.n))
    length = positive_float(length, "length")
    steps = positive_int(steps, "steps")
    corrections = positive_int(corrections, "corrections", minimum=0)
    target = arm.tool(q, arm.resolve_task(np.zeros(arm.task_dim(task)), task))
    ds = length / steps

    def correct(x: np.ndarray) -> np.ndarray:
        for _ in range(corrections):
            x = x - np.linalg.pinv(arm.jacobian(x, task)) @ arm.residual(x, target, task)
        return x

    out = [q]
    for sign in (1.0, -1.0):
        x, branch = q.copy(), []
        ref = null_direction(arm.jacobian(q, task)) * sign
        for _ in range(steps):
            v = null_direction(arm.jacobian(x, task))
            v = v if v @ ref >= 0 else -v
            mid = x + 0.5 * ds * v
            v2 = null_direction(arm.jacobian(mid, task))
            v2 = v2 if v2 @ v >= 0 else -v2
            x = correct(x + ds * v2)
            ref = v2
            branch.append(x)
        out = out + branch if sign > 0 else branch[::-1] + out
    return np.array(out)
