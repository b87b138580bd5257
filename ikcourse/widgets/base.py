"""The base of every explorer: an ipympl canvas made without switching backends, and controls.

The design rules every explorer follows are in the docstring of :mod:`ikcourse.widgets`.
"""

from __future__ import annotations

import functools
import struct
import sys
import warnings
import zlib

import ipywidgets as widgets
import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array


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


def frame_png(rgba: np.ndarray, level: int = 1) -> bytes:
    """An RGBA picture (h, w, 4) of uint8 as PNG bytes, quickly: rows unfiltered, zlib ``level``.

    What the course's canvas sends the browser for every frame. Pillow's PNG writer (which
    matplotlib's web canvas uses) tries every row filter and compresses at level 6: about
    8 ms for a 720 x 310 frame here, most of a blitted move's budget. A frame is mostly
    unchanged pixels, sent as zeros, so unfiltered rows at level 1 compress almost as well
    (12.6 kB instead of 11.0 kB measured on the damping explorer) in about a quarter of the
    time. Any PNG reader decodes it to the same pixels.

    Examples
    --------
    >>> import io
    >>> from PIL import Image
    >>> rgba = np.random.default_rng(0).integers(0, 256, (3, 5, 4), dtype=np.uint8)
    >>> np.array_equal(np.asarray(Image.open(io.BytesIO(frame_png(rgba)))), rgba)
    True
    """
    rgba = np.ascontiguousarray(rgba, dtype=np.uint8)
    if rgba.ndim != 3 or rgba.shape[-1] != 4:
        raise ValueError(f"rgba must have shape (h, w, 4), got {rgba.shape}")
    h, w = rgba.shape[:2]
    rows = np.zeros((h, 4 * w + 1), dtype=np.uint8)       # a leading 0 per row: filter "None"
    rows[:, 1:] = rgba.reshape(h, 4 * w)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    header = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)  # 8 bits per channel, RGBA
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(rows.data, level)) + chunk(b"IEND", b""))


@functools.cache
def _canvas_classes():
    """The course's canvas class (ipympl's, with :func:`frame_png` for its frames) and
    ipympl's figure manager; made on first use, so importing this module imports no ipympl."""
    IpymplCanvas, FigureManager = _ipympl_classes()

    class Canvas(IpymplCanvas):
        """ipympl's canvas; the frames it sends are encoded by :func:`frame_png`.

        ``get_diff_image`` is matplotlib's (``backend_webagg_core``), step for step: a full
        frame when forced, resized or not opaque, else only the changed pixels (the rest 0);
        only the PNG writer differs. The picture kept in the widget state for static exports
        (``_data_url``) is still ipympl's own.
        """

        def get_diff_image(self):
            if not self._png_is_old:
                return None
            buff = np.asarray(self.get_renderer().buffer_rgba()).view(np.uint32).squeeze(2)
            pixels = buff.view(np.uint8).reshape((*buff.shape, 4))
            if (self._force_full or buff.shape != self._last_buff.shape
                    or (pixels[:, :, 3] != 255).any()):
                self.set_image_mode("full")
                output = buff
            else:
                self.set_image_mode("diff")
                output = np.where(buff != self._last_buff, buff, 0)
            self._last_buff = buff.copy()
            self._force_full = False
            self._png_is_old = False
            return frame_png(output.view(np.uint8).reshape((*output.shape, 4)))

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
    Canvas, FigureManager = _canvas_classes()
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    canvas = Canvas(fig)
    # No explorer has a pickable artist: matplotlib's pick on every click (a walk over
    # every artist of the figure, about 2 ms) is switched off.
    pick = getattr(fig, "_button_pick_id", None)
    if pick is not None:
        canvas.mpl_disconnect(pick)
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
    ``self.widget`` (the layout shown in the notebook), change artists in their callbacks
    and then call :meth:`redraw`.

    Blitting: a subclass that registers the artists its callbacks change with
    :meth:`animate` gets fast redraws — the static background (axes, ticks, workspace) is
    rendered once and cached, and a move only redraws the registered artists. Without
    registration :meth:`redraw` falls back to a full ``draw_idle``.
    """

    figure: Figure
    widget: widgets.Widget
    _animated: tuple = ()
    _background = None

    def animate(self, *artists) -> None:
        """Register the artists that change on every move (they are then blitted)."""
        for a in artists:
            a.set_animated(True)
        self._animated = tuple(self._animated) + tuple(artists)
        if not getattr(self, "_draw_cid", None):
            self._draw_cid = self.figure.canvas.mpl_connect("draw_event", self._on_full_draw)

    @staticmethod
    def in_draw_order(ax, artists) -> list:
        """``artists`` of ``ax`` in the order a full draw paints them (by zorder, then as created).

        Registered in this order with :meth:`animate`, blitted artists overlap as in a full
        draw (a legend over the lines below it, the target over the arm).
        """
        wanted = set(map(id, artists))
        return [a for a in sorted(ax.get_children(), key=lambda a: a.get_zorder()) if id(a) in wanted]

    def _on_full_draw(self, event) -> None:
        canvas = self.figure.canvas
        if canvas.is_saving():          # savefig draws animated artists itself: cache nothing
            self._background = None
            return
        self._background = canvas.copy_from_bbox(self.figure.bbox)
        self._draw_animated()

    def _draw_animated(self) -> None:
        for a in self._animated:
            self.figure.draw_artist(a)

    def redraw(self) -> None:
        """Show the current state: blit the animated artists, or ask for a full redraw."""
        canvas = self.figure.canvas
        if self._background is None:
            canvas.draw_idle()
            return
        canvas.restore_region(self._background)
        self._draw_animated()
        canvas.blit(self.figure.bbox)

    # -------------------------------------------------------------- controls
    def _update(self) -> None:
        """Redraw from the current control values (every explorer defines it)."""
        raise NotImplementedError

    def _on_change(self, change=None) -> None:
        self._update()

    def _watch(self, *controls) -> None:
        """Call :meth:`_update` whenever one of ``controls`` changes its value."""
        for c in controls:
            c.observe(self._on_change, names="value")

    def _set_values(self, pairs) -> None:
        """Set several watched controls at once, ``pairs`` of (control, value), with one redraw."""
        for control, value in pairs:
            control.unobserve(self._on_change, names="value")
            control.value = float(value)
            control.observe(self._on_change, names="value")
        self._update()

    def _layout(self, *panel) -> None:
        """``self.widget``: the canvas beside a column of controls (fits a 1280 x 720 slide).

        ``panel`` items are widgets, or strings that become bold headings.
        """
        items = [widgets.HTML(f"<b>{p}</b>") if isinstance(p, str) else p for p in panel]
        self.widget = widgets.HBox([self.figure.canvas, widgets.VBox(items)],
                                   layout=widgets.Layout(align_items="center"))

    def _repr_mimebundle_(self, **kwargs):
        # Rendering the canvas once stores its picture in the widget state, so a static
        # export (HTML, slides) shows the figure even though the canvas sits in a layout.
        self.figure.canvas._repr_mimebundle_(**kwargs)
        return self.widget._repr_mimebundle_(**kwargs)

    def close(self) -> None:
        """Close the widgets and the canvas."""
        self.widget.close()


class JointExplorer(Explorer):
    """An explorer driven by one angle slider per joint: degrees on screen, radians in code.

    Subclasses set ``self.arm`` and call :meth:`_joint_controls` after building the figure.
    """

    arm: object

    def _joint_controls(self, q0: np.ndarray, *, readout_width: str = "340px") -> None:
        """Make ``self.sliders`` (one per joint, from ``q0`` in radians) and ``self.readout``."""
        self.sliders = [angle_slider(f"θ{i + 1}", np.degrees(v)) for i, v in enumerate(q0)]
        self.readout = widgets.HTML(layout=widgets.Layout(width=readout_width))
        self._watch(*self.sliders)
        self._layout("Joint angles (degrees)", *self.sliders, self.readout)

    @property
    def q(self) -> np.ndarray:
        """The current joint angles in radians, shape (n,)."""
        return np.radians([s.value for s in self.sliders])

    def set_q(self, q: ArrayLike) -> None:
        """Move every slider at once to ``q`` (radians); one redraw."""
        q = as_float_array(q, "q", last_dim=self.arm.n)
        self._set_values(zip(self.sliders, np.degrees(q)))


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
