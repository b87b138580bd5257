"""The error-ellipse explorer of notebook 04: encoder noise σ on every joint, the tip cloud and J Σ Jᵀ.

:class:`~ikcourse.artists.ErrorCloud` draws, on one or more axes, a seeded Monte-Carlo cloud of tips
``FK(θ + δθ)`` with ``δθ ~ N(0, σ² I)`` and the k-σ ellipse of the linear prediction's
covariance ``J Σ Jᵀ``; it is updated in place and also serves static figures.
:class:`ErrorEllipseExplorer` adds joint-angle and σ sliders and a zoomed view of the tip.
The same seed is used at every redraw, so moving a slider moves the cloud smoothly
instead of re-rolling it.
"""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np
from matplotlib.axes import Axes
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float
from ikcourse.artists import ErrorCloud
from ikcourse.arm import PlanarArm
from ikcourse.joint_errors import coverage
from ikcourse.plotting import ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.widgets.base import Explorer, angle_slider, make_figure


#: The zoomed view is this many times wider than the cloud when it is (re)centred on the tip...
ZOOM_SLACK = 2.0
#: ... and is kept while the cloud stays inside it and at least this fraction of its width.
ZOOM_MIN_FILL = 0.3


class ErrorEllipseExplorer(Explorer):
    """Configuration and encoder noise as sliders; the Monte-Carlo cloud and the error ellipse redraw.

    Parameters
    ----------
    arm : PlanarArm
    q0 : array_like, shape (n,), optional
        Initial joint angles (radians).
    sigma_deg : float
        Initial standard deviation of every joint's error, in degrees.
    k : float
        Ellipse size in standard deviations.
    size, seed : int
        Monte-Carlo samples and the seed (fixed, so the cloud moves smoothly).
    figsize : (float, float)

    Attributes
    ----------
    angle_sliders : list of ipywidgets.FloatSlider
        Joint angles in degrees.
    sigma_slider : ipywidgets.FloatSlider
        σ in degrees.
    readout : ipywidgets.HTML
    cloud : ErrorCloud
    ax, ax_zoom : matplotlib.axes.Axes
        The whole workspace and the view zoomed on the tip.

    Examples
    --------
    >>> ex = ErrorEllipseExplorer(PlanarArm([2.0, 1.0, 1.0]), [0.3, 0.6, 0.9])
    >>> ex.sigma_slider.value = 2.0
    >>> round(float(np.degrees(ex.cloud.sigma)), 6)
    2.0
    >>> ex.set_q([0.0, 0.0, 0.0])           # the straight arm: singular
    >>> ex.cloud.degenerate, "segment" in ex.readout.value
    (True, True)
    """

    def __init__(self, arm: PlanarArm, q0: ArrayLike | None = None, *, sigma_deg: float = 1.0,
                 k: float = 2.0, size: int = 500, seed: int = 0,
                 figsize: tuple[float, float] = (8.4, 4.2)) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        self.arm = arm
        q0 = np.zeros(arm.n) if q0 is None else as_float_array(q0, "q0", last_dim=arm.n)
        if q0.ndim != 1:
            raise ValueError(f"q0 must have shape ({arm.n},), got {q0.shape}")
        sigma_deg = positive_float(sigma_deg, "sigma_deg")
        if sigma_deg > 10:
            raise ValueError(f"sigma_deg must be at most 10 degrees, got {sigma_deg!r}")

        self.figure = make_figure(figsize)
        self.ax, self.ax_zoom = self.figure.subplots(1, 2)
        setup_workspace_axes(self.ax, arm)
        draw_workspace(self.ax, arm, alpha=0.1)
        self.ax.set_title("the arm and its tip cloud")
        self.ax_zoom.set_aspect("equal", adjustable="box")
        self.ax_zoom.grid(True, lw=0.5, alpha=0.4)
        self.ax_zoom.set_xlabel("x")
        self.ax_zoom.set_title("zoomed on the tip")
        self.arm_artist = ArmArtist(self.ax, arm, q0)
        self.cloud = ErrorCloud([self.ax, self.ax_zoom], arm, q0, np.radians(sigma_deg), k=k,
                                size=size, seed=seed)
        self.ax_zoom.legend(loc="upper left", fontsize=8)
        # Blitting: the cloud, the ellipse and the arm are animated. The zoomed view keeps its
        # limits while the cloud fits comfortably (see _zoom_to), so an ordinary slider move redraws
        # only those artists; the limits (and the cached background with their ticks) change only
        # when the cloud leaves the view or shrinks to a small part of it.
        self.animate(*self.in_draw_order(self.ax, [*self.arm_artist.artists, self.cloud.cloud_artists[0],
                                                   self.cloud.ellipse_artists[0], self.cloud.tip_artists[0]]),
                     self.cloud.cloud_artists[1], self.cloud.ellipse_artists[1], self.cloud.tip_artists[1])
        self.zoom_changes = 0

        self.angle_sliders = [angle_slider(f"θ{i + 1}", np.degrees(v)) for i, v in enumerate(q0)]
        self.sigma_slider = widgets.FloatSlider(
            value=sigma_deg, min=0.1, max=10.0, step=0.1, description="s (deg)", readout_format=".1f",
            continuous_update=True, style={"description_width": "4em"}, layout=widgets.Layout(width="320px"))
        self._watch(*self.angle_sliders, self.sigma_slider)
        self.readout = widgets.HTML(layout=widgets.Layout(width="330px"))
        self._layout("Joint angles (degrees)", *self.angle_sliders,
                     "Encoder noise, every joint", self.sigma_slider, self.readout)
        self._update()

    @property
    def q(self) -> np.ndarray:
        """Joint angles in radians, shape (n,)."""
        return np.radians([s.value for s in self.angle_sliders])

    def set_q(self, q: ArrayLike) -> None:
        """Move every angle slider at once to ``q`` (radians); one redraw."""
        q = as_float_array(q, "q", last_dim=self.arm.n)
        self._set_values(zip(self.angle_sliders, np.degrees(q)))

    def _zoom_to(self, xlim: tuple[float, float], ylim: tuple[float, float]) -> None:
        """Keep the zoomed view if the square ``xlim`` x ``ylim`` (the cloud and the ellipse) fits.

        It fits while it lies inside the view and is at least :data:`ZOOM_MIN_FILL` of its width;
        otherwise the view is centred on the tip again, :data:`ZOOM_SLACK` times wider than needed,
        and the next frame is a full draw (new ticks) instead of a blit.
        """
        (x0, x1), (y0, y1) = self.ax_zoom.get_xlim(), self.ax_zoom.get_ylim()
        need = xlim[1] - xlim[0]
        inside = x0 <= xlim[0] and xlim[1] <= x1 and y0 <= ylim[0] and ylim[1] <= y1
        if inside and need >= ZOOM_MIN_FILL * (x1 - x0):
            return
        cx, cy, h = (xlim[0] + xlim[1]) / 2, (ylim[0] + ylim[1]) / 2, ZOOM_SLACK * need / 2
        self.ax_zoom.set_xlim(cx - h, cx + h)
        self.ax_zoom.set_ylim(cy - h, cy + h)
        self.zoom_changes += 1
        self._background = None

    def _update(self) -> None:
        q = self.q
        self.arm_artist.update(q)
        self.cloud.update(q, np.radians(self.sigma_slider.value))
        self._zoom_to(*self.cloud.zoom_limits(margin=1.0))
        major, minor = self.cloud.ellipse.semi_axes
        k = self.cloud.k
        if self.cloud.degenerate:
            inside = ("<b>singular</b>: the ellipse is a segment (J has rank 1); the cloud's "
                      "thickness comes from second-order terms only")
        else:
            inside = (f"inside the ellipse: {100 * self.cloud.inside:.1f} % "
                      f"(Gaussian: {100 * coverage(k):.1f} %)")
        self.readout.value = (
            "<div style='font-family:monospace;font-size:14px;line-height:1.5'>"
            f"semi-axes at {k:g} s: {major:.4f}, {minor:.4f}<br>"
            f"aspect minor/major = {float(self.cloud.ellipse.aspect):.3f}<br>{inside}</div>")
        self.redraw()
