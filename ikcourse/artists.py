"""Planar figure artists beyond the arm: velocity arrows and joint-error clouds, updated in place.

Used by static figures and by the explorers of :mod:`ikcourse.widgets` alike (the widget
modules keep only controls and callbacks):

* :class:`VelocityArrows` — the tip velocity ``J θ̇`` and its per-joint parts (notebook 03);
* :class:`ErrorCloud` — a seeded Monte-Carlo cloud of tips and the k-σ ellipse of ``J Σ Jᵀ``
  (notebook 04).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from matplotlib.axes import Axes
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float, positive_int
from ikcourse.arm import PlanarArm
from ikcourse.colors import CLOUD_COLOR, ELLIPSE_COLOR, JOINT_COLORS, VELOCITY_COLOR
from ikcourse.joint_errors import (ellipse_axes, ellipse_points, mahalanobis_sq, monte_carlo,
                                   tip_covariance)

__all__ = ["DEGENERATE_ASPECT", "ErrorCloud", "VelocityArrows"]

#: Aspect ratio (minor / major) below which an ellipse is reported as degenerate (a segment).
DEGENERATE_ASPECT = 1e-3


class VelocityArrows:
    """The tip velocity ``J θ̇`` and its per-joint parts ``J[:, i] θ̇_i`` as arrows, updated in place.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    arm : PlanarArm
    q, qdot : array_like, shape (n,)
        Joint angles (radians) and joint rates (rad/s).
    time_scale : float
        Arrows show ``time_scale`` seconds of motion (an arrow of a velocity v is
        ``v · time_scale`` long in the units of the axes).
    total : bool
        Draw the sum (the tip velocity) as well.
    head_to_tail : bool
        Chain the per-joint arrows (their sum is then the tip velocity); with False every
        arrow starts at the tip (the column picture).

    Attributes
    ----------
    columns, velocity : matplotlib.quiver.Quiver
        The per-joint arrows (head to tail from the tip) and the tip-velocity arrow.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> arrows = VelocityArrows(ax, PlanarArm([1.0, 1.0]), [0.0, 0.0], [1.0, 0.0], time_scale=1.0)
    >>> arrows.velocity.get_offsets().tolist(), float(arrows.velocity.U[0]), float(arrows.velocity.V[0])
    ([[2.0, 0.0]], 0.0, 2.0)
    """

    def __init__(self, ax: Axes, arm: PlanarArm, q: ArrayLike, qdot: ArrayLike, *,
                 time_scale: float = 0.5, total: bool = True, head_to_tail: bool = True,
                 width: float = 0.012) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        self.ax, self.arm = ax, arm
        self.time_scale = positive_float(time_scale, "time_scale")
        self.head_to_tail = bool(head_to_tail)
        colors = [JOINT_COLORS[i % len(JOINT_COLORS)] for i in range(arm.n)]
        zeros = np.zeros(arm.n)
        common = dict(angles="xy", scale_units="xy", scale=1.0, zorder=6)
        self.columns = ax.quiver(zeros, zeros, zeros, zeros, color=colors, width=width * 0.8, **common)
        self.velocity = ax.quiver([0.0], [0.0], [0.0], [0.0], color=VELOCITY_COLOR, width=width, **common)
        self.velocity.set_visible(total)
        self.update(q, qdot)

    def update(self, q: ArrayLike, qdot: ArrayLike) -> None:
        """Move the arrows to configuration ``q`` with rates ``qdot`` (no new artists)."""
        q = as_float_array(q, "q", last_dim=self.arm.n)
        qdot = as_float_array(qdot, "qdot", last_dim=self.arm.n)
        tip = self.arm.fk(q)
        parts = self.arm.jacobian(q) * qdot * self.time_scale          # (2, n): column i times θ̇_i
        if self.head_to_tail:
            starts = tip + np.concatenate([np.zeros((2, 1)), np.cumsum(parts, axis=1)[:, :-1]], axis=1).T
        else:
            starts = np.broadcast_to(tip, (self.arm.n, 2))
        self.columns.set_offsets(starts)
        self.columns.set_UVC(parts[0], parts[1])
        total = parts.sum(axis=1)
        self.velocity.set_offsets(tip[None, :])
        self.velocity.set_UVC([total[0]], [total[1]])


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
