"""The IK residual norm ‖F(θ)‖ = ‖FK(θ) − target‖ over a grid of configurations.

Its zeros are the IK solutions; the landscape shows why there are several of them and
why an iterative solver's start matters. Computed as one vectorized call, no loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_int
from ikcourse.arm import PlanarArm


@dataclass(frozen=True)
class Landscape:
    """‖F‖ on a grid over two joint angles.

    Attributes
    ----------
    theta_i, theta_j : numpy.ndarray, shape (resolution,)
        Grid values of the two swept joints (radians).
    norm : numpy.ndarray, shape (resolution, resolution)
        ``norm[a, b] = ‖F(θ)‖`` with ``θ_j = theta_j[a]`` (rows) and ``θ_i = theta_i[b]`` (columns),
        the layout ``imshow(origin="lower")`` expects.
    joints : tuple of int
        Which joints were swept (0-based).
    """

    theta_i: np.ndarray
    theta_j: np.ndarray
    norm: np.ndarray
    joints: tuple[int, int]

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(left, right, bottom, top)`` for ``imshow``."""
        return (float(self.theta_i[0]), float(self.theta_i[-1]),
                float(self.theta_j[0]), float(self.theta_j[-1]))

    def minima(self, threshold: float) -> np.ndarray:
        """Grid points where ‖F‖ < threshold, as rows ``(θ_i, θ_j)``."""
        rows, cols = np.nonzero(self.norm < threshold)
        return np.stack([self.theta_i[cols], self.theta_j[rows]], axis=-1)


#: Joint angles per block of the landscape's grid (about 0.5 MB of them).
_BLOCK = 65_536


def residual_landscape(arm: PlanarArm, target: ArrayLike, resolution: int = 200,
                       joints: tuple[int, int] = (0, 1), q_fixed: ArrayLike | None = None,
                       span: tuple[float, float] = (-np.pi, np.pi)) -> Landscape:
    """‖FK(θ) − target‖ over a square grid of two joint angles.

    Parameters
    ----------
    arm : PlanarArm
    target : array_like, shape (2,) or (3,)
        ``(x, y)`` or ``(x, y, φ)``; the task follows from its length.
    resolution : int
        Grid points per axis (the grid has ``resolution**2`` configurations).
    joints : (int, int)
        The two joints swept (0-based); the others stay at ``q_fixed``.
    q_fixed : array_like, shape (n,), optional
        Values of the joints not swept (zeros by default).
    span : (float, float)
        Range of both swept angles, radians.

    Returns
    -------
    Landscape

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> land = residual_landscape(PlanarArm([1.0, 1.0]), [1.0, 1.0], resolution=101)
    >>> land.norm.shape
    (101, 101)
    >>> round(float(land.norm.min()), 3) < 0.05        # the two solutions lie on the grid's valleys
    True
    """
    if not isinstance(arm, PlanarArm):
        raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
    resolution = positive_int(resolution, "resolution", minimum=2)
    target = as_float_array(target, "target", last_dim=(2, 3))
    if target.ndim != 1:
        raise ValueError(f"target must be one point of shape (2,) or (3,), got shape {target.shape}")
    if (not isinstance(joints, (tuple, list)) or len(joints) != 2
            or not all(isinstance(k, (int, np.integer)) and not isinstance(k, bool) for k in joints)):
        raise ValueError(f"joints must be two different joint indices in 0..{arm.n - 1}, got {joints!r}")
    i, j = joints
    if not (0 <= i < arm.n and 0 <= j < arm.n and i != j):
        raise ValueError(f"joints must be two different joint indices in 0..{arm.n - 1}, got {joints!r}")
    lo, hi = as_float_array(span, "span", last_dim=2)
    if not lo < hi:
        raise ValueError(f"span must be (low, high) with low < high, got {span!r}")
    base = np.zeros(arm.n) if q_fixed is None else as_float_array(q_fixed, "q_fixed", last_dim=arm.n)
    grid = np.linspace(lo, hi, resolution)
    norm = np.empty((resolution, resolution))
    # A block of rows at a time: FK's temporaries stay a few MB for a 500 x 500 grid (a kernel's
    # peak memory), and the values are the same bits (FK gives the same bits in any batch).
    rows = max(1, _BLOCK // (resolution * arm.n))
    for start in range(0, resolution, rows):
        block = grid[start:start + rows]
        q = np.broadcast_to(base, (block.size, resolution, arm.n)).copy()
        q[..., i] = grid[None, :]
        q[..., j] = block[:, None]
        norm[start:start + rows] = np.linalg.norm(arm.residual(q, target), axis=-1)
    return Landscape(theta_i=grid, theta_j=grid.copy(), norm=norm, joints=(i, j))
