"""The error-ellipse explorer of notebook 04: encoder noise σ on every joint, the tip cloud and J Σ Jᵀ.

:class:`ErrorCloud` draws, on one or more axes, a seeded Monte-Carlo cloud of tips
``FK(θ + δθ)`` with ``δθ ~ N(0, σ² I)`` and the k-σ ellipse of the linear prediction's
covariance ``J Σ Jᵀ``; it is updated in place and also serves static figures.
:class:`ErrorEllipseExplorer` adds joint-angle and σ sliders and a zoomed view of the tip.
The same seed is used at every redraw, so moving a slider moves the cloud smoothly
instead of re-rolling it.
"""

from __future__ import annotations

from typing import Sequence

import ipywidgets as widgets
import numpy as np
from matplotlib.axes import Axes
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float, positive_int
from ikcourse.arm import PlanarArm
from ikcourse.joint_errors import (coverage, ellipse_axes, ellipse_points, mahalanobis_sq, monte_carlo,
                                   tip_covariance)
from ikcourse.plotting import ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.widgets.base import Explorer, angle_slider, make_figure

#: Aspect ratio (minor / major) below which an ellipse is reported as degenerate (a segment).
DEGENERATE_ASPECT = 1e-3
CLOUD_COLOR = "#0072B2"
ELLIPSE_COLOR = "#D55E00"


class ErrorCloud:
    """Monte-Carlo tips and the linear k-σ error ellipse at one configuration, updated in place.

    Parameters
    ----------
    axes : Axes or sequence of Axes
        Every axes gets the same cloud, ellipse and nominal-tip marker.
    arm : PlanarArm
    q : array_like, shape (n,)
        Nominal joint angles (radians).
    sigma : float
        Standard deviation of every joint's error (radians).
    k : float
        The ellipse is drawn at k standard deviations (k = 2 holds 86.5 % of a Gaussian).
    size : int
        Number of Monte-Carlo samples.
    seed : int
        Seed of ``np.random.default_rng``, reused at every update.

    Attributes
    ----------
    tips : numpy.ndarray, shape (size, 2)
        The current cloud.
    samples : ikcourse.joint_errors.Samples
        The Monte-Carlo draws behind it (joint errors, exact and linear tips).
    cov : numpy.ndarray, shape (2, 2)
        ``J Σ Jᵀ`` at the current configuration.
    ellipse : ikcourse.joint_errors.Ellipse
    inside : float or None
        Fraction of the cloud inside the ellipse (None when the ellipse is degenerate).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> cloud = ErrorCloud(ax, PlanarArm([2.0, 1.0, 1.0]), [0.3, 0.6, 0.9], np.radians(1.0))
    >>> cloud.tips.shape, cloud.degenerate
    ((500, 2), False)
    >>> abs(cloud.inside - 0.8647) < 0.05
    True
    """

    def __init__(self, axes: Axes | Sequence[Axes], arm: PlanarArm, q: ArrayLike, sigma: float, *,
                 k: float = 2.0, size: int = 500, seed: int = 0, markersize: float = 2.0) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        self.arm = arm
        self.k = positive_float(k, "k")
        self.size = positive_int(size, "size")
        self.seed = positive_int(seed, "seed", minimum=0)
        self.axes = [axes] if isinstance(axes, Axes) else list(axes)
        self.cloud_artists, self.ellipse_artists, self.tip_artists = [], [], []
        for ax in self.axes:
            (c,) = ax.plot([], [], ".", color=CLOUD_COLOR, ms=markersize, alpha=0.45, zorder=5,
                           label="Monte Carlo, FK(θ + δθ)")
            (e,) = ax.plot([], [], "-", color=ELLIPSE_COLOR, lw=2, zorder=6,
                           label=f"{self.k:g}σ ellipse of J Σ Jᵀ")
            (t,) = ax.plot([], [], "+", color="k", ms=10, mew=1.5, zorder=7, label="nominal tip")
            self.cloud_artists.append(c)
            self.ellipse_artists.append(e)
            self.tip_artists.append(t)
        self.update(q, sigma)

    @property
    def degenerate(self) -> bool:
        """True when the ellipse is (numerically) a segment: the arm is at a singularity."""
        return bool(self.ellipse.aspect < DEGENERATE_ASPECT)

    def update(self, q: ArrayLike, sigma: float) -> None:
        """Recompute the cloud and the ellipse for ``q`` (radians) and ``sigma`` (radians)."""
        q = as_float_array(q, "q", last_dim=self.arm.n)
        sigma = positive_float(sigma, "sigma")
        self.q, self.sigma = q, sigma
        self.center = self.arm.fk(q)
        self.samples = monte_carlo(self.arm, q, sigma, np.random.default_rng(self.seed), self.size)
        self.tips = self.samples.tip
        self.cov = tip_covariance(self.arm, q, sigma)
        self.ellipse = ellipse_axes(self.cov, self.k)
        outline = ellipse_points(self.center, self.cov, self.k, num=120)
        if self.degenerate:
            self.inside = None
        else:
            self.inside = float(np.mean(mahalanobis_sq(self.tips, self.center, self.cov) <= self.k ** 2))
        for c, e, t in zip(self.cloud_artists, self.ellipse_artists, self.tip_artists):
            c.set_data(self.tips[:, 0], self.tips[:, 1])
            e.set_data(outline[:, 0], outline[:, 1])
            t.set_data([self.center[0]], [self.center[1]])

    def zoom_limits(self, margin: float = 1.25) -> tuple[tuple[float, float], tuple[float, float]]:
        """Square ``(xlim, ylim)`` around the nominal tip that hold the cloud and the ellipse."""
        spread = max(float(np.abs(self.tips - self.center).max()), float(self.ellipse.semi_axes[0]), 1e-9)
        h = margin * spread
        (x, y) = self.center
        return (x - h, x + h), (y - h, y + h)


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

    def _update(self) -> None:
        q = self.q
        self.arm_artist.update(q)
        self.cloud.update(q, np.radians(self.sigma_slider.value))
        xlim, ylim = self.cloud.zoom_limits()
        self.ax_zoom.set_xlim(*xlim)
        self.ax_zoom.set_ylim(*ylim)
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
