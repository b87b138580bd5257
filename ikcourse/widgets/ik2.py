"""The closed-form IK explorer of notebook 02: pick a target, see both elbow branches live."""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array
from ikcourse.arm import PlanarArm
from ikcourse.geometric import reachability, two_link_ik
from ikcourse.plotting import COLORS, ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.widgets.base import Explorer, make_figure

#: What the explorer can be showing.
STATUSES = ("two solutions", "boundary", "infinite", "unreachable")


class TwoLinkIKExplorer(Explorer):
    """Closed-form IK explorer: x/y sliders or a click set the target; both branches are drawn.

    An unreachable target is never drawn as a broken arm: the explorer says so, marks the
    nearest reachable point and draws the arm reaching that point instead.

    Parameters
    ----------
    arm : PlanarArm
        A 2-link arm.
    target : array_like, shape (2,)
        The first target ``(x, y)``.
    figsize : (float, float)

    Attributes
    ----------
    sliders : list of ipywidgets.FloatSlider
        The target's x and y; setting ``.value`` moves the target.
    readout : ipywidgets.HTML
        Both solutions in degrees, or why there are not two.
    branches : list of ArmArtist
        Branch 0 (θ2 ≥ 0, the lecture's) and branch 1 (θ2 ≤ 0), updated in place.
    status : str
        One of ``STATUSES``.
    solutions : numpy.ndarray, shape (2, 2)
        ``[branch, joint]`` in radians for the point drawn (the target, or its nearest reachable point).

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> ex = TwoLinkIKExplorer(PlanarArm([1.0, 1.0]), target=(1.0, 1.0))
    >>> np.degrees(ex.solutions).round(3).tolist()
    [[0.0, 90.0], [90.0, -90.0]]
    >>> ex.sliders[0].value = 2.0          # target (2, 1): beyond the reach of 2
    >>> ex.status, ex.drawn_point.round(4).tolist()
    ('unreachable', [1.7889, 0.8944])
    """

    def __init__(self, arm: PlanarArm, target: ArrayLike = (1.5, 1.5), *,
                 figsize: tuple[float, float] = (5.0, 5.0)) -> None:
        if not isinstance(arm, PlanarArm) or arm.n != 2:
            raise ValueError(f"arm must be a 2-link PlanarArm, got {arm!r}")
        target = as_float_array(target, "target", last_dim=2)
        if target.ndim != 1:
            raise ValueError(f"target must have shape (2,), got {target.shape}")
        self.arm = arm
        self.l1, self.l2 = (float(v) for v in arm.lengths)
        self.figure = make_figure(figsize)
        ax = self.ax = self.figure.add_subplot()
        setup_workspace_axes(ax, arm)
        draw_workspace(ax, arm, label=None)
        ax.set_title(f"closed-form IK, L = {self.l1:g}, {self.l2:g}  (click to set the target)")
        q0 = np.zeros(2)
        self.branches = [
            ArmArtist(ax, arm, q0, label="branch 0: θ2 ≥ 0 (lecture)"),
            ArmArtist(ax, arm, q0, color=COLORS["arm_alt"], label="branch 1: θ2 ≤ 0", linewidth=3.5),
        ]
        (self.target_marker,) = ax.plot([], [], "*", ms=17, color=COLORS["target"], mec="black",
                                        mew=0.8, zorder=6, label="target")
        (self.nearest_marker,) = ax.plot([], [], "o", ms=11, mfc="none", mec=COLORS["target"], mew=2.5,
                                         zorder=6, label="nearest reachable point")
        (self.gap_line,) = ax.plot([], [], ":", color=COLORS["target"], lw=2, zorder=5)
        self.banner = ax.text(0.5, 0.02, "", transform=ax.transAxes, ha="center", va="bottom",
                              fontsize=11, color="#B00020", zorder=7,
                              bbox=dict(boxstyle="round", fc="white", ec="#B00020", alpha=0.9))
        self.animate(*(a for b in self.branches for a in b.artists), self.target_marker,
                     self.nearest_marker, self.gap_line, self.banner)
        ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
        lim = float(ax.get_xlim()[1])
        self.sliders = [
            widgets.FloatSlider(value=float(v), min=-lim, max=lim, step=0.01, description=name,
                                continuous_update=True, readout_format=".2f",
                                style={"description_width": "2em"}, layout=widgets.Layout(width="320px"))
            for name, v in zip(("x", "y"), target)]
        self.readout = widgets.HTML(layout=widgets.Layout(width="340px"))
        self._watch(*self.sliders)
        self._cid = self.figure.canvas.mpl_connect("button_press_event", self._on_click)
        self._layout("Target (x, y) — or click the figure", *self.sliders, self.readout)
        self._update()

    # ------------------------------------------------------------------ state
    @property
    def target(self) -> np.ndarray:
        """The current target ``(x, y)``, shape (2,)."""
        return np.array([s.value for s in self.sliders], dtype=float)

    def set_target(self, target: ArrayLike) -> None:
        """Move the target to ``(x, y)`` (clamped to the slider range); one redraw."""
        target = as_float_array(target, "target", last_dim=2)
        self._set_values(zip(self.sliders, target.reshape(2)))

    def _on_click(self, event) -> None:
        if event.inaxes is not self.ax or event.xdata is None:
            return
        self.set_target([event.xdata, event.ydata])

    # ------------------------------------------------------------------ drawing
    def _update(self) -> None:
        target = self.target
        rep = reachability(self.l1, self.l2, target)
        point = rep.nearest
        self.solutions = two_link_ik(self.l1, self.l2, point, at_base="choose")
        self.drawn_point = point
        for artist, q in zip(self.branches, self.solutions):
            artist.update(q)
        self.target_marker.set_data([target[0]], [target[1]])
        dist, r_min, r_max = float(rep.distance), rep.r_min, rep.r_max
        head = (f"target ({target[0]:.3f}, {target[1]:.3f}), distance from base {dist:.3f}<br>"
                f"reachable: {r_min:g} ≤ r ≤ {r_max:g}<br>")
        if not rep.reachable:
            self.status = "unreachable"
            side = f"> r_max = {r_max:g}" if dist > r_max else f"< r_min = {r_min:g}"
            self.message = (f"Unreachable: distance {dist:.3f} {side}. Showing the nearest reachable "
                            f"point ({point[0]:.3f}, {point[1]:.3f}), {float(rep.gap):.3f} away.")
            self.nearest_marker.set_data([point[0]], [point[1]])
            self.gap_line.set_data([target[0], point[0]], [target[1], point[1]])
            self.banner.set_text("unreachable: showing the nearest reachable point")
        else:
            self.nearest_marker.set_data([], [])
            self.gap_line.set_data([], [])
            self.banner.set_text("")
            if rep.infinite:
                self.status = "infinite"
                self.message = ("The base of an arm with L1 = L2: infinitely many solutions "
                                "(θ2 = ±180°, any θ1). Drawn: θ1 = 0.")
            elif rep.boundary:
                self.status = "boundary"
                circle = "outer" if abs(dist - r_max) <= abs(dist - r_min) else "inner"
                self.message = f"On the {circle} circle: the two branches coincide (one configuration)."
            else:
                self.status = "two solutions"
                self.message = "Two solutions: the elbow on either side of the base–target line."
        err = float(np.linalg.norm(self.arm.fk(self.solutions) - point, axis=-1).max())
        rows = "".join(
            f"<tr><td style='color:{c}'>&#9632; branch {b}</td><td>{d[0]:8.2f}°</td><td>{d[1]:8.2f}°</td></tr>"
            for b, (c, d) in enumerate(zip((COLORS["arm"], COLORS["arm_alt"]), np.degrees(self.solutions))))
        color = "#B00020" if self.status == "unreachable" else "#222"
        self.readout.value = (
            "<div style='font-family:monospace;font-size:14px;line-height:1.5'>" + head
            + "<table><tr><th></th><th>θ1</th><th>θ2</th></tr>" + rows + "</table>"
            + f"|FK(θ) − drawn point| {'< 1e-12' if err < 1e-12 else f'= {err:.1e}'}<br>"
            + f"<span style='color:{color}'>{self.message}</span></div>")
        self.redraw()
