"""The spatial-arm explorer of notebook 09 (controls and callbacks; the 3-D drawing it shares
with the static figures, :class:`~ikcourse.artists3d.SpatialArmArtist` and
:func:`~ikcourse.artists3d.setup_axes3d`, lives in :mod:`ikcourse.artists3d`).

* :class:`SpatialExplorer`: six joint sliders, the arm, its tool frame, and a readout of the tool
  pose, the manipulability ``w = |det J|`` and the smallest singular value of J.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array
from ikcourse.artists3d import SpatialArmArtist, setup_axes3d
from ikcourse.spatial import SpatialArm, puma560, rotation_vector
from ikcourse.widgets.base import JointExplorer, make_figure


class SpatialExplorer(JointExplorer):
    """Six joint sliders driving a 3-D arm, its tool frame and its manipulability.

    Parameters
    ----------
    arm : SpatialArm, optional
        The PUMA 560 by default.
    q0 : array_like, shape (n,), optional
        Initial joint angles in **radians**.
    figsize : (float, float)

    Attributes
    ----------
    sliders : list of ipywidgets.FloatSlider
        Joint angles in degrees; setting ``.value`` moves the arm.
    readout : ipywidgets.HTML
        Tool position, rotation vector, manipulability ``w = √det(J Jᵀ)`` and ``σ_min(J)``.
    arm_artist : SpatialArmArtist

    Examples
    --------
    >>> ex = SpatialExplorer(q0=[0.0, 0.8, -0.5, 0.3, 0.6, 0.2])
    >>> ex.sliders[4].value = 0                      # θ5 = 0: axes 4 and 6 line up
    >>> ex.manipulability < 1e-12 and "wrist singular" in ex.readout.value
    True
    """

    def __init__(self, arm: SpatialArm | None = None, q0: ArrayLike | None = None, *,
                 figsize: tuple[float, float] = (5.6, 5.2)) -> None:
        arm = puma560() if arm is None else arm
        if not isinstance(arm, SpatialArm):
            raise ValueError(f"arm must be a SpatialArm, got {arm!r}")
        self.arm = arm
        q0 = np.zeros(arm.n) if q0 is None else as_float_array(q0, "q0", last_dim=arm.n)
        if q0.ndim != 1:
            raise ValueError(f"q0 must have shape ({arm.n},), got {q0.shape}")
        self.figure = make_figure(figsize)
        ax = self.ax = self.figure.add_subplot(projection="3d")
        setup_axes3d(ax, arm)
        ax.set_title(arm.name or f"{arm.n}-joint arm")
        self.arm_artist = SpatialArmArtist(ax, arm, q0)
        self.animate(*self.arm_artist.artists)   # slider moves are blitted; a view rotation redraws all
        self._joint_controls(q0, readout_width="340px")
        self._update()

    @property
    def pose(self) -> np.ndarray:
        """The current tool pose, a 4 x 4 homogeneous transform."""
        return self.arm.fk(self.q)

    def _update(self) -> None:
        q = self.q
        self.arm_artist.update(q)
        T = self.arm.fk(q)
        sv = np.linalg.svd(self.arm.jacobian(q), compute_uv=False)
        self.manipulability = float(np.prod(sv))
        self.sigma_min = float(sv[-1])
        p, v = T[:3, 3], rotation_vector(T[:3, :3])
        warn = ("<br><span style='color:#D55E00'><b>wrist singular</b>: σ_min ≈ 0</span>"
                if self.sigma_min < 1e-3 else "")
        self.readout.value = (
            "<div style='font-family:monospace;font-size:14px;line-height:1.6'>"
            f"tool p = ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m<br>"
            f"rotation vector = ({v[0]:.2f}, {v[1]:.2f}, {v[2]:.2f}) rad<br>"
            f"manipulability w = {self.manipulability:.2e}<br>"
            f"σ_min(J) = {self.sigma_min:.3f}{warn}</div>")
        self.redraw()
