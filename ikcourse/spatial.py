"""Spatial serial arms, in one namespace: rotations, the DH arm, the PUMA closed form.

The code lives in one module per concept; this module gathers their names so that
``from ikcourse.spatial import ...`` keeps working:

* :mod:`ikcourse.rotations` – rotation vectors, homogeneous transforms, the 6-D pose error;
* :mod:`ikcourse.dh` – :class:`SpatialArm` (standard DH), :func:`puma560`, branches modulo 2π;
* :mod:`ikcourse.puma` – the PUMA's closed-form IK (8 branches) and which branch a
  configuration is on.

Examples
--------
>>> arm = puma560()
>>> q = np.array([0.3, 0.6, -0.9, 0.4, 0.8, -0.5])
>>> float(np.abs(arm.residual(puma_closed_form(arm, arm.fk(q)), arm.fk(q))).max()) < 1e-12
True
"""

from __future__ import annotations

import numpy as np  # noqa: F401 (doctests)

from ikcourse.dh import (PUMA560_DH, TASK_DIM, TASKS, SpatialArm, SpatialTask, dh_transform,
                         distinct_solutions, puma560, wrap_joints)
from ikcourse.puma import puma_branch, puma_closed_form
from ikcourse.rotations import (as_pose, hat, homogeneous, pose_error, pose_matrix, pose_vector,
                                rotation_from_vector, rotation_vector)

__all__ = ["PUMA560_DH", "TASKS", "TASK_DIM", "SpatialArm", "SpatialTask", "as_pose",
           "dh_transform", "distinct_solutions", "hat", "homogeneous", "pose_error",
           "pose_matrix", "pose_vector", "puma560", "puma_branch", "puma_closed_form",
           "rotation_from_vector", "rotation_vector", "wrap_joints"]
