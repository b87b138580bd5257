"""What an arm must answer: the :class:`Arm` protocol that every solver, explorer and trajectory uses.

:func:`ikcourse.solvers.solve`, its restarts, :func:`ikcourse.trajectory.follow` and
:func:`ikcourse.redundancy.self_motion` ask an arm only what this protocol lists, so they work
for every arm that answers it — :class:`~ikcourse.arm.PlanarArm` and
:class:`~ikcourse.spatial.SpatialArm` both do — and none of them tests for an arm's class.

Required
--------
``n``                           number of joints.
``scale``                       a characteristic length (Σ of the link lengths): every comparison
                                of lengths is made relative to it, so an arm in millimetres
                                behaves exactly like the same arm in metres.
``task_dim(task)``              m, the number of residual rows of a task.
``resolve_task(target, task)``  the task a target asks for (checked).
``tool(q, task)``               where the tool is, in the task's coordinates, shape (..., m).
``displacement(start, end, task)``  the task-space step from target ``start`` to ``end``,
                                shape (..., m) (differences of angles wrapped; for spatial
                                poses the rotation vector of ``R_end R_startᵀ``).
``jacobian(q, task)``           shape (..., m, n).
``residual(q, target, task)``   ``F(θ)``, shape (..., m): the displacement from the target to the tool.

Optional hooks (asked with ``getattr``; an arm without them is still solved, by iteration)
------------------------------------------------------------------------------------------
``reachability(target, task, slack)``  a :class:`~ikcourse.workspace.Reachability` for targets
                                (N, m), or None ("unknown").
``closed_form(target, task)``   ``(q (N, S, n), ok (N, S), complete)``: S exact solutions per
                                target (``ok`` False where one does not exist; never raises),
                                ``complete`` True when they are *all* the solutions (modulo 2π),
                                or None when the arm has no closed form for the task.
``_residual_jacobian``          (internal, for speed) None, or a callable ``(q (K, n), target (K, m),
                                task) -> (F, J)`` giving exactly what ``residual`` and ``jacobian``
                                give, from one pass: :func:`~ikcourse.solvers.solve` then calls it
                                once per iteration instead of the two (``PlanarArm`` has it).

Examples
--------
>>> from ikcourse import PlanarArm
>>> from ikcourse.spatial import puma560
>>> isinstance(PlanarArm([1.0, 1.0]), Arm), isinstance(puma560(), Arm), isinstance(object(), Arm)
(True, True, False)
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike


@runtime_checkable
class Arm(Protocol):
    """The questions every arm answers (see the module docstring)."""

    @property
    def n(self) -> int: ...

    @property
    def scale(self) -> float: ...

    def task_dim(self, task: str) -> int: ...

    def resolve_task(self, target: ArrayLike, task: str | None = None) -> str: ...

    def tool(self, q: ArrayLike, task: str) -> np.ndarray: ...

    def displacement(self, start: ArrayLike, end: ArrayLike, task: str) -> np.ndarray: ...

    def jacobian(self, q: ArrayLike, task: str) -> np.ndarray: ...

    def residual(self, q: ArrayLike, target: ArrayLike, task: str | None = None) -> np.ndarray: ...


_ANSWERING: set[type] = set()


def require_arm(arm: Any, name: str = "arm") -> Arm:
    """``arm`` if it answers the :class:`Arm` protocol, else a ``ValueError`` naming what is missing.

    Examples
    --------
    >>> require_arm(object())
    Traceback (most recent call last):
    ...
    ValueError: arm must answer the Arm protocol (ikcourse.protocol.Arm), got <object ...>; it lacks n, scale, task_dim, resolve_task, tool, displacement, jacobian, residual
    """
    if type(arm) in _ANSWERING or isinstance(arm, Arm):
        _ANSWERING.add(type(arm))           # the protocol check walks every member: once per type
        return arm
    missing = [k for k in ("n", "scale", "task_dim", "resolve_task", "tool", "displacement",
                           "jacobian", "residual") if not hasattr(arm, k)]
    shown = f"<{type(arm).__name__} ...>" if type(arm) is object else repr(arm)
    raise ValueError(f"{name} must answer the Arm protocol (ikcourse.protocol.Arm), got {shown}; "
                     f"it lacks {', '.join(missing)}")
