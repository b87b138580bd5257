"""Drawing arms, workspaces and residual landscapes with matplotlib.

Nothing here changes global matplotlib settings. Functions take an ``Axes`` and return
the artists they made, so widgets can update those artists in place instead of
redrawing a figure: :class:`ArmArtist` is the arm drawing every notebook uses.
"""

from __future__ import annotations

import io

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
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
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
                   colorbar: bool = True, degrees: bool = False,
                   colorbar_label: str = "‖F(θ)‖") -> AxesImage:
    """Draw ‖F(θ)‖ as a heatmap over the two swept joints.

    Dark (low) is near a solution. Returns the image artist. ``colorbar_label`` names the
    colour bar (give the unit, e.g. "‖F(θ)‖ (m)" for a position task).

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
    # interpolation_stage="data": nearest-neighbour resampling of the values, then the colour map,
    # gives the same pixels as matplotlib's default (colours first, then resampling RGBA in
    # float64) with a fraction of the memory (about 25 MB less for a 500 x 500 map at 150 dpi)
    im = ax.imshow(landscape.norm, origin="lower", extent=(left * scale, right * scale,
                   bottom * scale, top * scale), cmap=cmap, aspect="auto", interpolation="nearest",
                   interpolation_stage="data")
    unit = " (deg)" if degrees else " (rad)"
    i, j = landscape.joints
    ax.set_xlabel(f"θ{i + 1}{unit}")
    ax.set_ylabel(f"θ{j + 1}{unit}")
    if colorbar and isinstance(ax.figure, Figure):
        ax.figure.colorbar(im, ax=ax, label=colorbar_label)
    return im


#: Pixels per inch of the figures a notebook stores (sharp on a projector; displayed at 100 dpi size).
FIGURE_DPI = 150.0
#: Key of the PNG output metadata that lists a figure's unlabelled axes (read by the hygiene check).
UNLABELLED_KEY = "ikcourse_unlabelled_axes"


def unlabelled_axes(fig: Figure) -> list[str]:
    """Which axes of ``fig`` show tick labels without an axis label, e.g. ``["axes 1: y"]``.

    An axis counts when it is visible and has tick labels; axes switched off (``ax.axis("off")``)
    and axes whose ticks are hidden (shared axes, ``twinx``) are not asked for a label. A colour
    bar needs a label on its long axis; 3-D axes need x, y and z.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> fig = Figure(); ax = fig.add_subplot()
    >>> _ = ax.plot([0, 1], [0, 1]); _ = ax.set_xlabel("t (s)")
    >>> unlabelled_axes(fig)
    ['axes 1: y']
    >>> _ = ax.set_ylabel("x (m)"); unlabelled_axes(fig)
    []
    """
    fig.draw_without_rendering()
    return _unlabelled(fig)


def _unlabelled(fig: Figure) -> list[str]:
    """:func:`unlabelled_axes` of a figure that has just been drawn (its layout and ticks are
    current; the tick labels are asked for through ``Axis.get_ticklabels``, which updates them)."""
    missing = []
    for k, ax in enumerate(fig.axes, start=1):
        if not ax.get_visible() or not getattr(ax, "_axis3don", ax.axison):   # 3-D axes keep axison False
            continue
        axes = [("x", ax.xaxis), ("y", ax.yaxis)]
        if hasattr(ax, "zaxis"):
            axes.append(("z", ax.zaxis))
        is_colorbar = ax.get_label() == "<colorbar>"
        names = []
        for name, axis in axes:
            shows_ticks = axis.get_visible() and (len(axes) == 3 or any(
                t.get_visible() and t.get_text() for t in axis.get_ticklabels()))
            if shows_ticks and not axis.get_label_text().strip():
                names.append(name)
        if is_colorbar:       # one long axis carries the label
            long_axis = [n for n, a in axes if a.get_label_text().strip()]
            names = [] if long_axis else (names[:1] or ["colour bar"])
        if names:
            what = "colour bar" if is_colorbar else f"axes {k}"
            missing.append(f"{what}: {', '.join(names)}")
    return missing


class _RendererBuffer(io.RawIOBase):
    """A write-only "file" that keeps what matplotlib's ``rgba`` output writes: the renderer's
    own buffer, a ``(height, width, 4)`` memoryview, instead of a copy of its bytes."""

    def __init__(self) -> None:
        super().__init__()
        self.view: memoryview | None = None

    def writable(self) -> bool:
        return True

    def write(self, data) -> int:
        self.view = memoryview(data)
        return self.view.nbytes


def _png_at_dpi(fig: Figure, dpi: float):
    """PNG of ``fig`` at ``dpi``, with width/height metadata so it displays at its usual size."""
    import struct
    if not fig.axes and not fig.lines:
        return None
    from PIL import Image
    # the pixels matplotlib's PNG would hold (the same drawing, cropped the same way), taken from
    # the renderer: no PNG to encode and decode again before it is palettized
    sink = _RendererBuffer()
    fig.canvas.print_figure(sink, format="rgba", dpi=dpi, bbox_inches="tight",
                            facecolor=fig.get_facecolor(), edgecolor=fig.get_edgecolor())
    view, sink.view = sink.view, None
    if view is None or view.ndim != 3 or view.shape[2] != 4:     # pragma: no cover - matplotlib's contract
        raise RuntimeError("matplotlib's rgba output is not a (height, width, 4) buffer")
    height, width = view.shape[:2]
    image = Image.frombuffer("RGBA", (width, height), view, "raw", "RGBA", 0, 1).convert("RGB")
    del view
    # a 256-colour palette (no dithering): a plot has few colours, so it looks the same and the
    # 150-dpi file is smaller than the default 100-dpi RGBA one
    palette = image.quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    del image
    out = io.BytesIO()
    palette.save(out, format="PNG", optimize=True)
    data = out.getvalue()
    width, height = struct.unpack(">II", data[16:24])
    scale = fig.dpi / dpi
    meta = {"width": int(round(width * scale)), "height": int(round(height * scale))}
    missing = _unlabelled(fig)      # (print_figure has just drawn it: no third draw for this)
    if missing:
        meta[UNLABELLED_KEY] = missing
    return data, meta


def sharp_figures(dpi: float = FIGURE_DPI, shell=None) -> bool:
    """Store a notebook's inline figures at ``dpi`` (default 150), shown at their usual size.

    Call it once in a notebook's import cell; importing :mod:`ikcourse.plotting` changes nothing.
    Every inline figure is then rendered at ``dpi`` pixels per inch with width/height metadata of
    its size at the figure's own dpi (as IPython's "retina" format does at 2×), so it is sharp on a
    projector and no larger on a slide. The PNG metadata also lists the figure's axes that show
    ticks without a label (:func:`unlabelled_axes`), which the hygiene check reports.

    Parameters
    ----------
    dpi : float
        Pixels per inch of the stored PNG.
    shell : IPython shell, optional
        Defaults to the running one.

    Returns
    -------
    bool
        True if registered, False outside IPython (then it does nothing).

    Examples
    --------
    >>> sharp_figures()          # outside IPython: nothing to do
    False
    """
    from functools import partial
    from ikcourse._validate import positive_float
    dpi = positive_float(dpi, "dpi")
    if shell is None:
        try:
            from IPython import get_ipython
        except ImportError:       # pragma: no cover - IPython is a dependency of the course
            return False
        shell = get_ipython()
    if shell is None or not hasattr(shell, "display_formatter"):
        return False
    try:      # load the inline backend now, so its own PNG formatter is registered before ours
        import matplotlib_inline.backend_inline  # noqa: F401
    except ImportError:           # pragma: no cover
        pass
    shell.display_formatter.formatters["image/png"].for_type(Figure, partial(_png_at_dpi, dpi=dpi))
    return True
