"""Drawing arms, workspaces and residual landscapes with matplotlib.

Nothing here changes global matplotlib settings. Functions take an ``Axes`` and return
the artists they made, so widgets can update those artists in place instead of
redrawing a figure: :class:`ArmArtist` is the arm drawing every notebook uses.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.patches import Circle, Wedge
from numpy.typing import ArrayLike

from ikcourse.arm import PlanarArm
from ikcourse.colors import COLORS
from ikcourse.landscape import Landscape


class ArmArtist:
    """An arm drawn on an ``Axes``: links, joints and tip, updated in place.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    arm : PlanarArm
    q : array_like, shape (n,)
        The configuration drawn first.
    color : str
        Link colour.
    label : str, optional
        Legend label of the links.
    alpha : float
        Opacity (ghost arms use < 1).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from ikcourse import PlanarArm
    >>> fig = Figure(); ax = fig.add_subplot()
    >>> art = ArmArtist(ax, PlanarArm([1.0, 1.0]), [0.0, 0.0])
    >>> art.update([np.pi / 2, 0.0])
    >>> art.links.get_xydata().round(6).tolist()
    [[0.0, 0.0], [0.0, 1.0], [0.0, 2.0]]
    """

    def __init__(self, ax: Axes, arm: PlanarArm, q: ArrayLike, *, color: str = COLORS["arm"],
                 label: str | None = None, alpha: float = 1.0, linewidth: float = 5.0) -> None:
        self.ax = ax
        self.arm = arm
        pts = arm.joint_positions(q)
        (self.links,) = ax.plot(pts[:, 0], pts[:, 1], "-", color=color, lw=linewidth,
                                solid_capstyle="round", alpha=alpha, label=label, zorder=3)
        (self.joints,) = ax.plot(pts[:-1, 0], pts[:-1, 1], "o", color=COLORS["joint"],
                                 ms=linewidth + 2, mfc="white", mew=2, alpha=alpha, zorder=4)
        (self.tip,) = ax.plot(pts[-1:, 0], pts[-1:, 1], "o", color=COLORS["tip"],
                              ms=linewidth + 3, mec=COLORS["joint"], alpha=alpha, zorder=5)

    @property
    def artists(self) -> list:
        """The matplotlib artists of this drawing."""
        return [self.links, self.joints, self.tip]

    def update(self, q: ArrayLike) -> None:
        """Move the drawing to configuration ``q`` (no new artists are created)."""
        pts = self.arm.joint_positions(q)
        self.links.set_data(pts[:, 0], pts[:, 1])
        self.joints.set_data(pts[:-1, 0], pts[:-1, 1])
        self.tip.set_data(pts[-1:, 0], pts[-1:, 1])

    def set_visible(self, visible: bool) -> None:
        """Show or hide the whole arm."""
        for a in self.artists:
            a.set_visible(visible)


def setup_workspace_axes(ax: Axes, arm: PlanarArm, *, margin: float = 0.15,
                         grid: bool = True) -> None:
    """Square, equal-aspect axes that fit the whole workspace of ``arm``.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from ikcourse import PlanarArm
    >>> ax = Figure().add_subplot()
    >>> setup_workspace_axes(ax, PlanarArm([2.0, 1.0]))
    >>> [round(float(v), 6) for v in ax.get_xlim()]
    [-3.45, 3.45]
    """
    r = arm.reach[1] * (1 + margin)
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if grid:
        ax.grid(True, lw=0.5, alpha=0.4)
    ax.plot([0], [0], "s", color=COLORS["joint"], ms=9, zorder=2)


def draw_workspace(ax: Axes, arm: PlanarArm, *, label: str | None = "reachable workspace",
                   alpha: float = 0.18, boundary: bool = True) -> Wedge:
    """Shade the reachable annulus ``r_min <= r <= r_max`` of ``arm``.

    Returns the annulus patch (a full ``Wedge`` with a hole of radius ``r_min``).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from ikcourse import PlanarArm
    >>> patch = draw_workspace(Figure().add_subplot(), PlanarArm([2.0, 1.0]))
    >>> patch.r, patch.width
    (3.0, 2.0)
    """
    r_min, r_max = arm.reach
    patch = Wedge((0, 0), r_max, 0, 360, width=r_max - r_min, facecolor=COLORS["workspace"],
                  alpha=alpha, edgecolor="none", label=label, zorder=0)
    ax.add_patch(patch)
    if boundary:
        for r in (r_min, r_max):
            if r > 0:
                ax.add_patch(Circle((0, 0), r, fill=False, ls="--", lw=1,
                                    edgecolor=COLORS["workspace"], zorder=1))
    return patch


def plot_landscape(ax: Axes, landscape: Landscape, *, cmap: str = "viridis",
                   colorbar: bool = True, degrees: bool = False) -> AxesImage:
    """Draw ‖F(θ)‖ as a heatmap over the two swept joints.

    Dark (low) is near a solution. Returns the image artist.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from ikcourse import PlanarArm
    >>> from ikcourse.landscape import residual_landscape
    >>> fig = Figure(); ax = fig.add_subplot()
    >>> im = plot_landscape(ax, residual_landscape(PlanarArm([1.0, 1.0]), [1.0, 1.0], 50))
    >>> im.get_array().shape
    (50, 50)
    """
    scale = 180 / np.pi if degrees else 1.0
    left, right, bottom, top = landscape.extent
    im = ax.imshow(landscape.norm, origin="lower", extent=(left * scale, right * scale,
                   bottom * scale, top * scale), cmap=cmap, aspect="auto", interpolation="nearest")
    unit = " (deg)" if degrees else " (rad)"
    i, j = landscape.joints
    ax.set_xlabel(f"θ{i + 1}{unit}")
    ax.set_ylabel(f"θ{j + 1}{unit}")
    if colorbar and isinstance(ax.figure, Figure):
        ax.figure.colorbar(im, ax=ax, label="‖F(θ)‖")
    return im
