"""The 3-D arm drawing: :class:`SpatialArmArtist` and :func:`setup_axes3d` (notebook 09).

* :class:`SpatialArmArtist` draws a :class:`~ikcourse.spatial.SpatialArm` on 3-D axes — the DH
  skeleton, the joints, and the tool frame (x red, y green, z blue) — and moves it in place.
* :func:`setup_axes3d` gives cubic axes that fit the arm.

Used by static figures and by :class:`ikcourse.widgets.spatial.SpatialExplorer`.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.ticker import MaxNLocator
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float
from ikcourse.colors import COLORS, FRAME_COLORS, LINK_COLOR
from ikcourse.spatial import SpatialArm

__all__ = ["SpatialArmArtist", "setup_axes3d"]


def setup_axes3d(ax: Axes, arm: SpatialArm, *, radius: float | None = None, margin: float = 0.0,
                 elev: float = 22.0, azim: float = -55.0) -> None:
    """Cubic 3-D axes centred on the base, big enough for every configuration of ``arm``.

    ``radius`` (half the cube's side) defaults to the bound ``arm.reach``; pass a smaller one to
    zoom in on particular configurations. A grey pedestal is drawn under the base (the DH table
    starts at the shoulder).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot(projection="3d")
    >>> from ikcourse.spatial import puma560
    >>> setup_axes3d(ax, puma560())
    >>> [round(float(v), 3) for v in ax.get_xlim()]
    [-1.034, 1.034]
    """
    r = (_radius(arm) if radius is None else positive_float(radius, "radius")) * (1 + margin)
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_zlim(-r, r)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    ax.view_init(elev=elev, azim=azim)
    ax.plot([0, 0], [0, 0], [-r, 0], "-", color="#BBBBBB", lw=9, solid_capstyle="butt")  # a pedestal
    ax.plot([0], [0], [0], "s", color=COLORS["joint"], ms=8)


def _radius(arm: SpatialArm) -> float:
    """A bound of every point of the arm's distance from the base: Σ (|ai| + |di|)."""
    return arm.reach


class SpatialArmArtist:
    """A spatial arm on 3-D axes: links, joints and the tool frame, updated in place.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
    arm : SpatialArm
    q : array_like, shape (n,)
    color : str
        Link colour.
    frame_length : float, optional
        Length of the tool-frame arrows (a fifth of the arm's size by default); 0 hides them.
    alpha : float
    label : str, optional

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot(projection="3d")
    >>> from ikcourse.spatial import puma560
    >>> arm = puma560()
    >>> art = SpatialArmArtist(ax, arm, np.zeros(6))
    >>> art.update([0.0, np.pi / 2, -np.pi / 2, 0.0, 0.0, 0.0])
    >>> np.round(art.tool_position, 5).tolist()
    [0.0203, -0.15005, 0.8636]
    """

    def __init__(self, ax: Axes, arm: SpatialArm, q: ArrayLike, *, color: str = LINK_COLOR,
                 frame_length: float | None = None, alpha: float = 1.0, label: str | None = None,
                 linewidth: float = 5.0) -> None:
        if not isinstance(arm, SpatialArm):
            raise ValueError(f"arm must be a SpatialArm, got {arm!r}")
        self.ax = ax
        self.arm = arm
        self.frame_length = (0.2 * _radius(arm) if frame_length is None
                             else positive_float(frame_length, "frame_length", allow_zero=True))
        (self.links,) = ax.plot([], [], [], "-", color=color, lw=linewidth, alpha=alpha,
                                label=label, solid_capstyle="round")
        (self.joints,) = ax.plot([], [], [], "o", color=COLORS["joint"], mfc="white", mew=1.5,
                                 ms=linewidth + 1, alpha=alpha)
        self.frame = [ax.plot([], [], [], "-", color=c, lw=2.5, alpha=alpha)[0] for c in FRAME_COLORS]
        self.update(q)

    @property
    def artists(self) -> list:
        """The matplotlib artists of this drawing."""
        return [self.links, self.joints, *self.frame]

    def update(self, q: ArrayLike) -> None:
        """Move the drawing to configuration ``q`` (radians); no new artists are made."""
        q = as_float_array(q, "q", last_dim=self.arm.n)
        if q.ndim != 1:
            raise ValueError(f"q must have shape ({self.arm.n},), got {q.shape}")
        frames = self.arm.frames(q)
        pts = self.arm.skeleton(q)
        self.links.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
        o = frames[:-1, :3, 3]
        self.joints.set_data_3d(o[:, 0], o[:, 1], o[:, 2])
        T = frames[-1]
        for k, line in enumerate(self.frame):
            end = T[:3, 3] + self.frame_length * T[:3, k]
            line.set_data_3d(*np.stack([T[:3, 3], end], axis=1))
        self.tool_position = T[:3, 3].copy()

    def set_visible(self, visible: bool) -> None:
        """Show or hide the whole drawing."""
        for a in self.artists:
            a.set_visible(visible)
