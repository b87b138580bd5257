"""Weighted pose error: metres and radians in one residual.

The planar pose residual ``F = (x − x_d, y − y_d, φ − φ_d)`` adds a length to an angle when a
solver takes its norm ‖F‖ or builds ``JᵀF``. Every solver but Newton (whose step does not
change when rows are scaled) then depends on the unit: the same arm in millimetres weighs its
orientation error 1000 times less. The cure (Lynch & Park, *Modern Robotics*, ch. 6) is a
weight ``W = diag(1, 1, ℓ)``: the angle error is multiplied by a length ℓ, so ``ℓ Δφ`` is
"how far the tool's far end moves when it turns by Δφ", in metres like the rest.

:func:`pose_weight` picks ℓ from the arm's size (its reach ``Σ L_i``); :func:`weighted_residual`
is ``W F``; :class:`WeightedArm` is an arm whose residual and Jacobian are weighted, so every
solver of the course (:func:`ikcourse.solve`) runs on the weighted problem unchanged, and
:func:`solve_weighted` does that and reports the answer in the arm's own coordinates.

Examples
--------
>>> import numpy as np
>>> from ikcourse import PlanarArm
>>> arm = PlanarArm([2.0, 1.0, 1.0])
>>> pose_weight(arm)
4.0
>>> weighted_residual(arm, [0.0, 0.0, 0.0], [4.0, 0.0, 0.1]).round(6).tolist()   # 0.1 rad off
[0.0, 0.0, -0.4]
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array
from ikcourse.protocol import require_arm
from ikcourse.solvers import IKResult, solve

__all__ = ["WeightedArm", "pose_weight", "pose_weights", "solve_weighted", "weighted_residual"]


def pose_weight(arm: Any) -> float:
    """The characteristic length ℓ that turns a radian into metres: the arm's reach ``Σ L_i``.

    With this ℓ, an orientation error Δφ counts as much as moving a point at the arm's full
    reach through the arc ``ℓ Δφ``. It scales with the arm, so the weighted problem of an arm
    in millimetres is the same problem as in metres.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> pose_weight(PlanarArm([2.0, 1.0, 1.0])), pose_weight(PlanarArm([2000.0, 1000.0, 1000.0]))
    (4.0, 4000.0)
    """
    return float(require_arm(arm).scale)


def pose_weights(weight: float) -> np.ndarray:
    """The diagonal of ``W`` for the planar pose task: ``(1, 1, weight)``.

    Examples
    --------
    >>> pose_weights(4.0).tolist()
    [1.0, 1.0, 4.0]
    """
    w = as_float_array(weight, "weight")
    if w.ndim != 0 or w <= 0:
        raise ValueError(f"weight must be one number > 0 (a length per radian), got {weight!r}")
    return np.array([1.0, 1.0, float(w)])


def weighted_residual(arm: Any, q: ArrayLike, target: ArrayLike, weight: float | None = None
                      ) -> np.ndarray:
    """``W F(θ)`` of the planar pose task, ``W = diag(1, 1, ℓ)`` (default ℓ = :func:`pose_weight`).

    Parameters
    ----------
    arm : Arm
    q : array_like, shape (..., n)
    target : array_like, shape (..., 3)
        ``(x, y, φ)``.
    weight : float, optional
        ℓ in length units per radian.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``(x − x_d, y − y_d, ℓ wrap(φ − φ_d))``.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> weighted_residual(PlanarArm([1.0, 1.0]), [0.0, 0.0], [2.0, 0.0, 0.5], weight=2.0).tolist()
    [0.0, 0.0, -1.0]
    """
    arm = require_arm(arm)
    W = pose_weights(pose_weight(arm) if weight is None else weight)
    return W * np.asarray(arm.residual(q, target, "pose"), dtype=float)


class WeightedArm:
    """An arm whose task coordinates are scaled by ``W = diag(weights)``: ``(x, y, ℓ φ)`` for a pose.

    It answers :class:`ikcourse.protocol.Arm` by asking the arm it wraps and scaling: the tool
    ``W · tool``, the residual ``W F``, the Jacobian ``W J``; targets are given in the scaled
    coordinates (``W · target``). So :func:`ikcourse.solve` minimises the weighted error without
    knowing it. Joint angles are untouched: a configuration solves the weighted problem
    exactly when it solves the original one.

    Parameters
    ----------
    arm : Arm
    weights : array_like, shape (m,)
        One positive factor per row of ``task``.
    task : str
        The task the weights are for (default ``"pose"``).

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> w = WeightedArm(PlanarArm([2.0, 1.0, 1.0]), [1.0, 1.0, 4.0])
    >>> w.jacobian([0.0, 0.0, 0.0], "pose").tolist()
    [[0.0, 0.0, 0.0], [4.0, 2.0, 1.0], [4.0, 4.0, 4.0]]
    """

    def __init__(self, arm: Any, weights: ArrayLike, task: str = "pose") -> None:
        self.arm = require_arm(arm)
        self.task = arm.resolve_task(np.zeros(arm.task_dim(task)), task)
        w = as_float_array(weights, "weights", last_dim=int(arm.task_dim(self.task)))
        if w.ndim != 1 or np.any(w <= 0):
            raise ValueError(f"weights must be {arm.task_dim(self.task)} numbers > 0, got {weights!r}")
        self.weights = w

    def __repr__(self) -> str:
        return f"WeightedArm({self.arm!r}, weights={self.weights.tolist()}, task={self.task!r})"

    @property
    def n(self) -> int:
        return int(self.arm.n)

    @property
    def scale(self) -> float:
        return float(self.arm.scale)

    def _task(self, task: str | None) -> str:
        if task is not None and task != self.task:
            raise ValueError(f"task must be {self.task!r} (the weighted task), got {task!r}")
        return self.task

    def task_dim(self, task: str) -> int:
        return int(self.arm.task_dim(self._task(task)))

    def resolve_task(self, target: ArrayLike, task: str | None = None) -> str:
        return self.arm.resolve_task(target, self._task(task))

    def tool(self, q: ArrayLike, task: str | None = None) -> np.ndarray:
        return self.weights * np.asarray(self.arm.tool(q, self._task(task)), dtype=float)

    def displacement(self, start: ArrayLike, end: ArrayLike, task: str | None = None) -> np.ndarray:
        W = self.weights
        d = self.arm.displacement(np.asarray(start, dtype=float) / W, np.asarray(end, dtype=float) / W,
                                  self._task(task))
        return W * d

    def jacobian(self, q: ArrayLike, task: str | None = None) -> np.ndarray:
        return self.weights[:, None] * np.asarray(self.arm.jacobian(q, self._task(task)), dtype=float)

    def residual(self, q: ArrayLike, target: ArrayLike, task: str | None = None) -> np.ndarray:
        target = as_float_array(target, "target")
        return self.weights * np.asarray(self.arm.residual(q, target / self.weights, self._task(task)),
                                         dtype=float)

    def reachability(self, target: ArrayLike, task: str | None = None, slack: float = 0.0):
        hook = getattr(self.arm, "reachability", None)
        if not callable(hook):
            return None
        return hook(as_float_array(target, "target") / self.weights, self._task(task), slack)

    def closed_form(self, target: ArrayLike, task: str | None = None):
        hook = getattr(self.arm, "closed_form", None)
        if not callable(hook):
            return None
        return hook(as_float_array(target, "target") / self.weights, self._task(task))


def solve_weighted(arm: Any, target: ArrayLike, q0: ArrayLike, weight: float | None = None,
                   method: str = "lm", **kwargs: Any) -> IKResult:
    """:func:`ikcourse.solve` on the weighted pose problem ``W F = 0``, ``W = diag(1, 1, ℓ)``.

    Parameters
    ----------
    arm : Arm
        A planar arm (pose task ``(x, y, φ)``).
    target : array_like, shape (3,) or (N, 3)
        In the arm's own coordinates (radians for φ).
    q0 : array_like
    weight : float, optional
        ℓ (length per radian); default :func:`pose_weight` (the reach).
    method : str
    **kwargs
        Passed to :func:`ikcourse.solve` (``tol``, ``max_iter``, ``damping``, ...).

    Returns
    -------
    IKResult
        ``residual`` is the weighted norm ‖W F‖ (what ``tol`` judged); ``reached`` is in the
        arm's coordinates ``(x, y, φ)``.

    Examples
    --------
    The same 3-link pose target, the same start: the weight changes how LM gets there.

    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> target, q0 = [0.5, 3.0, 2 * np.pi / 3], [0.1, 0.1, 0.1]
    >>> [solve_weighted(arm, target, q0, w, tol=1e-10, max_iter=500).iterations
    ...  for w in (0.01, 1.0, 4.0, 100.0)]
    [252, 7, 6, 6]
    >>> r = solve_weighted(arm, target, q0, tol=1e-10)             # ℓ = reach = 4
    >>> r.success, bool(np.allclose(arm.pose(r.q)[:2], target[:2], atol=1e-10))
    (True, True)
    """
    arm = require_arm(arm)
    W = pose_weights(pose_weight(arm) if weight is None else weight)
    target = as_float_array(target, "target", last_dim=3)
    res = solve(WeightedArm(arm, W), target * W, q0, method, task="pose", **kwargs)
    return replace(res, reached=np.asarray(res.reached) / W)
