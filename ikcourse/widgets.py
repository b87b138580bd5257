"""Interactive explorers built from ipywidgets and an ipympl canvas.

Design rules every explorer in the course follows:

* The figure is made once (:func:`make_figure`); callbacks move existing artists
  (``set_data``, ``set_text``) and ask for a redraw with ``draw_idle()``. No figure is
  rebuilt on a slider move, so a callback costs a few milliseconds.
* The figure lives on an ipympl canvas created directly, **without** switching the
  notebook's matplotlib backend: static figures in the same notebook stay ordinary
  inline PNGs, and nothing is shown twice.
* State changes go through widget values, so tests can drive an explorer headlessly
  (``explorer.sliders[0].value = 30``) and then inspect its artists.
* Display an explorer by ending a cell with it (it has a ``_repr_mimebundle_``) or
  with ``display(explorer)``.
"""

from __future__ import annotations

import sys
import warnings

import ipywidgets as widgets
import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array
from ikcourse.arm import PlanarArm
from ikcourse.plotting import COLORS, ArmArtist, draw_workspace, setup_workspace_axes


def _ipympl_classes():
    """ipympl's canvas classes, imported without letting ipympl switch the backend.

    ``import ipympl`` calls ``matplotlib.use("module://ipympl.backend_nbagg")`` when
    matplotlib is loaded; that would turn every later inline figure of the notebook into
    a widget. The previous backend is put back, so importing leaves no trace.
    """
    import matplotlib

    before = matplotlib.rcParams._get_backend_or_none()
    from ipympl.backend_nbagg import Canvas, FigureManager

    if matplotlib.rcParams._get_backend_or_none() != before:
        if before is None:  # the backend had not been chosen yet: leave it to matplotlib again
            matplotlib.rcParams["backend"] = matplotlib.rcsetup._auto_backend_sentinel
            if "matplotlib.pyplot" in sys.modules:
                sys.modules["matplotlib.pyplot"].switch_backend(matplotlib.rcsetup._auto_backend_sentinel)
        else:
            matplotlib.use(before, force=True)
    return Canvas, FigureManager


def make_figure(figsize: tuple[float, float] = (5.0, 5.0), *, dpi: int = 80,
                toolbar: bool = False) -> Figure:
    """A matplotlib ``Figure`` on its own ipympl canvas (a widget), outside pyplot.

    The canvas is ``fig.canvas``; put it in an ipywidgets layout to show it. The
    figure is not registered with pyplot, so it is never shown twice and the
    notebook's backend is left alone.

    Parameters
    ----------
    figsize : (float, float)
        Size in inches; at the default dpi 80 a 5 x 5 figure is 400 x 400 px,
        which leaves room for controls on a 1280 x 720 slide.
    dpi : int
    toolbar : bool
        Show ipympl's pan/zoom toolbar.

    Examples
    --------
    >>> fig = make_figure((4, 3))
    >>> type(fig.canvas).__name__
    'Canvas'
    """
    Canvas, FigureManager = _ipympl_classes()
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    canvas = Canvas(fig)
    with warnings.catch_warnings():  # ipympl's Toolbar trips a traitlets deprecation notice
        warnings.simplefilter("ignore", DeprecationWarning)
        FigureManager(canvas, id(fig))  # gives the canvas its toolbar widget
    canvas.header_visible = False
    canvas.footer_visible = False
    canvas.resizable = False
    canvas.toolbar_visible = "fade-in-fade-out" if toolbar else False
    return fig


class Explorer:
    """Base class of the course's explorers: a figure, some controls, one layout.

    Subclasses build ``self.figure`` with :func:`make_figure`, their controls, and
    ``self.widget`` (the layout shown in the notebook).
    """

    figure: Figure
    widget: widgets.Widget

    def redraw(self) -> None:
        """Ask the canvas to redraw at the next chance (cheap, non-blocking)."""
        self.figure.canvas.draw_idle()

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)

    def close(self) -> None:
        """Close the widgets and the canvas."""
        self.widget.close()


def angle_slider(description: str, value_deg: float = 0.0, *, limit: float = 180.0,
                 step: float = 1.0) -> widgets.FloatSlider:
    """A joint-angle slider in degrees, the unit students read most easily.

    Examples
    --------
    >>> angle_slider("θ1", 30).value
    30.0
    """
    return widgets.FloatSlider(value=float(value_deg), min=-limit, max=limit, step=step,
                               description=description, continuous_update=True,
                               readout_format=".0f", style={"description_width": "3em"},
                               layout=widgets.Layout(width="320px"))


class FKExplorer(Explorer):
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
        self.sliders = [angle_slider(f"θ{i + 1}", np.degrees(v)) for i, v in enumerate(q0)]
        self.readout = widgets.HTML(layout=widgets.Layout(width="320px"))
        for s in self.sliders:
            s.observe(self._on_change, names="value")
        controls = widgets.VBox([widgets.HTML("<b>Joint angles (degrees)</b>"), *self.sliders,
                                 self.readout])
        self.widget = widgets.HBox([self.figure.canvas, controls],
                                   layout=widgets.Layout(align_items="center"))
        self._update()

    @property
    def q(self) -> np.ndarray:
        """The current joint angles in radians, shape (n,)."""
        return np.radians([s.value for s in self.sliders])

    @property
    def tip(self) -> np.ndarray:
        """The current tip position, shape (2,)."""
        return self.arm.fk(self.q)

    def set_q(self, q: ArrayLike) -> None:
        """Move every slider at once to ``q`` (radians); one redraw."""
        q = as_float_array(q, "q", last_dim=self.arm.n)
        with self.widget.hold_trait_notifications():
            for s, v in zip(self.sliders, np.degrees(q)):
                s.unobserve(self._on_change, names="value")
                s.value = float(v)
                s.observe(self._on_change, names="value")
        self._update()

    def _on_change(self, change=None) -> None:
        self._update()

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
