"""The spatial-arm explorer of notebook 09, and the 3-D arm drawing it (and the static figures) use.

* :class:`SpatialArmArtist` draws a :class:`~ikcourse.spatial.SpatialArm` on 3-D axes — the DH
  skeleton, the joints, and the tool frame (x red, y green, z blue) — and moves it in place.
* :func:`setup_axes3d` gives cubic axes that fit the arm.
* :class:`SpatialExplorer`: six joint sliders, the arm, its tool frame, and a readout of the tool
  pose, the manipulability ``w = |det J|`` and the smallest singular value of J.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.ticker import MaxNLocator
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float
from ikcourse.plotting import COLORS
from ikcourse.spatial import SpatialArm, puma560, rotation_vector
from ikcourse.widgets.base import JointExplorer, make_figure

#: Colours of the tool frame's x, y and z axes.
FRAME_COLORS = ("#D55E00", "#009E73", "#0072B2")
#: Default colour of the links (grey, so that the blue z axis of the tool frame stands out).
LINK_COLOR = "#555555"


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
