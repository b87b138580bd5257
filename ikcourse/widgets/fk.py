"""The forward-kinematics explorer of notebook 01: a slider per joint, the arm, the tip readout."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array
from ikcourse.arm import PlanarArm
from ikcourse.plotting import COLORS, ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.widgets.base import JointExplorer, make_figure


class FKExplorer(JointExplorer):
    """Forward-kinematics explorer: a slider per joint, the arm and its tip readout.

    Parameters
    ----------
    arm : PlanarArm
    q0 : array_like, shape (n,), optional
        Initial joint angles in **radians** (zeros by default).
    trace : bool
        Leave a faint trail of tip positions as the sliders move.
    figsize : (float, float)

    Attributes
    ----------
    sliders : list of ipywidgets.FloatSlider
        Joint angles in degrees; setting ``.value`` moves the arm.
    readout : ipywidgets.HTML
        The live end-effector coordinates.
    arm_artist : ArmArtist
        The drawing, updated in place.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> ex = FKExplorer(PlanarArm([1.0, 1.0]))
    >>> ex.sliders[1].value = 90
    >>> ex.tip.round(6).tolist()
    [1.0, 1.0]
    >>> "(1.000, 1.000)" in ex.readout.value
    True
    """

    def __init__(self, arm: PlanarArm, q0: ArrayLike | None = None, *, trace: bool = True,
                 figsize: tuple[float, float] = (5.0, 5.0)) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        self.arm = arm
        q0 = np.zeros(arm.n) if q0 is None else as_float_array(q0, "q0", last_dim=arm.n)
        if q0.ndim != 1:
            raise ValueError(f"q0 must have shape ({arm.n},), got {q0.shape}")
        self.figure = make_figure(figsize)
        ax = self.ax = self.figure.add_subplot()
        setup_workspace_axes(ax, arm)
        draw_workspace(ax, arm)
        ax.set_title(f"{arm.n}-link arm, L = {', '.join(f'{L:g}' for L in arm.lengths)}")
        self.arm_artist = ArmArtist(ax, arm, q0)
        self._trace = trace
        (self.trail,) = ax.plot([], [], ".", color=COLORS["tip"], ms=2, alpha=0.5, zorder=2)
        self._trail_xy: list[np.ndarray] = []
        self.animate(*self.arm_artist.artists, self.trail)
        self._joint_controls(q0, readout_width="380px")
        self._update()

    @property
    def tip(self) -> np.ndarray:
        """The current tip position, shape (2,)."""
        return self.arm.fk(self.q)

    def _update(self) -> None:
        q = self.q
        self.arm_artist.update(q)
        x, y, phi = self.arm.pose(q)
        if self._trace:
            self._trail_xy.append(np.array([x, y]))
            pts = np.array(self._trail_xy[-400:])
            self.trail.set_data(pts[:, 0], pts[:, 1])
        self.readout.value = (
            "<div style='font-family:monospace;font-size:15px;line-height:1.6'>"
            f"end-effector (x, y) = ({x:.3f}, {y:.3f})<br>"
            f"orientation φ = {np.degrees(phi):.1f}°<br>"
            f"distance from base = {np.hypot(x, y):.3f}</div>")
        self.redraw()
