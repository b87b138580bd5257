"""The velocity-ellipse explorer of notebook 05: move the joints, watch the ellipse collapse.

The ellipse at the tip is the set of tip velocities reachable with joint rates ``‖θ̇‖ <= 1``
(drawn as the displacement in ``scale`` seconds). As the arm straightens (θ2 → 0) or folds
(θ2 → ±180°) its minor axis shrinks to zero: the tip cannot move along the arm.
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Polygon
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float
from ikcourse.arm import PlanarArm
from ikcourse.plotting import COLORS, ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.singularity import (RANK_RCOND, condition_number, ellipse_points, is_singular,
                                  manipulability, velocity_ellipse)
from ikcourse.widgets.base import JointExplorer, make_figure


class EllipseExplorer(JointExplorer):
    """Sliders move the arm; the velocity ellipse at the tip and the singularity measures follow.

    Parameters
    ----------
    arm : PlanarArm
    q0 : array_like, shape (n,), optional
        Initial joint angles in **radians** (default: 30° at every joint).
    scale : float
        Seconds of motion the ellipse shows (> 0): semi-axes are ``scale · σi``.
    rcond : float
        Relative tolerance of the "singular" flag (the convention of :mod:`ikcourse.singularity`).
    figsize : (float, float)

    Attributes
    ----------
    sliders : list of ipywidgets.FloatSlider
        Joint angles in degrees; setting ``.value`` updates everything in place.
    readout : ipywidgets.HTML
        σ1, σ2, manipulability, condition number and the singular flag.
    ellipse : matplotlib.patches.Polygon
        The velocity ellipse (its vertices move, the patch is never rebuilt).
    major, minor : matplotlib.lines.Line2D
        The two axes of the ellipse, ``tip ± scale · σi ui``.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> ex = EllipseExplorer(PlanarArm([2.0, 1.0]), q0=[0.0, np.pi / 2])
    >>> ex.axes.round(4).tolist()                      # σ1, σ2 at the elbow-90° pose
    [2.2882, 0.874]
    >>> ex.sliders[1].value = 0                         # straighten the arm
    >>> ex.axes.round(6).tolist(), "singular" in ex.readout.value
    ([3.162278, 0.0], True)
    """

    def __init__(self, arm: PlanarArm, q0: ArrayLike | None = None, *, scale: float = 0.3,
                 rcond: float = RANK_RCOND, figsize: tuple[float, float] = (5.0, 5.0)) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        self.arm = arm
        q0 = np.full(arm.n, np.pi / 6) if q0 is None else as_float_array(q0, "q0", last_dim=arm.n)
        if q0.ndim != 1:
            raise ValueError(f"q0 must have shape ({arm.n},), got {q0.shape}")
        self.scale = positive_float(scale, "scale")
        self.rcond = positive_float(rcond, "rcond", allow_zero=True)
        self.figure = make_figure(figsize)
        ax = self.ax = self.figure.add_subplot()
        setup_workspace_axes(ax, arm)
        draw_workspace(ax, arm, label=None)
        ax.set_title(f"velocity ellipse (‖θ̇‖ ≤ 1 rad/s, {self.scale:g} s)")
        self.arm_artist = ArmArtist(ax, arm, q0)
        self.ellipse = Polygon(np.zeros((3, 2)), closed=True, facecolor=COLORS["tip"], alpha=0.35,
                               edgecolor=COLORS["arm_alt"], lw=2, zorder=6)
        ax.add_patch(self.ellipse)
        (self.major,) = ax.plot([], [], "-", color=COLORS["arm_alt"], lw=2, zorder=7)
        (self.minor,) = ax.plot([], [], "-", color=COLORS["ok"], lw=3, zorder=7)
        self.animate(*self.arm_artist.artists, self.ellipse, self.major, self.minor)
        self._joint_controls(q0, readout_width="320px")
        self._update()

    @property
    def jacobian(self) -> np.ndarray:
        """The current 2 x n position Jacobian."""
        return self.arm.jacobian(self.q)

    @property
    def axes(self) -> np.ndarray:
        """The current semi-axes ``(σ1, σ2)`` of the velocity ellipse (per 1 rad/s, unscaled)."""
        return velocity_ellipse(self.jacobian).axes

    def _update(self) -> None:
        q = self.q
        J = self.arm.jacobian(q)
        tip = self.arm.fk(q)
        self.arm_artist.update(q)
        self.ellipse.set_xy(ellipse_points(J, tip, scale=self.scale))
        e = velocity_ellipse(J)
        for line, k in ((self.major, 0), (self.minor, 1)):
            half = self.scale * e.axes[k] * e.directions[:, k]
            line.set_data([tip[0] - half[0], tip[0] + half[0]], [tip[1] - half[1], tip[1] + half[1]])
        singular = bool(is_singular(J, rcond=self.rcond))
        cond = float(condition_number(J))
        # at a singularity (by the module's tolerance) σ2 is round-off: show ∞, not 1e16
        cond_text = "∞" if singular or not np.isfinite(cond) else f"{cond:.1f}" if cond < 1e4 else f"{cond:.1e}"
        flag = ("<span style='color:#D55E00'><b>singular</b>: the tip cannot move along the minor axis</span>"
                if singular else "<span style='color:#009E73'>not singular</span>")
        self.readout.value = (
            "<div style='font-family:monospace;font-size:15px;line-height:1.6'>"
            f"σ1 = {e.axes[0]:.3f} &nbsp; σ2 = {e.axes[1]:.3f}<br>"
            f"manipulability w = {float(manipulability(J)):.3f}<br>"
            f"condition number = {cond_text}<br>{flag}</div>")
        self.redraw()
