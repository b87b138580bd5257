"""The self-motion explorer of notebook 07: a slider moves the elbow while the tip stays put."""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float, positive_int
from ikcourse.arm import PlanarArm
from ikcourse.plotting import COLORS, ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.redundancy import self_motion
from ikcourse.widgets.base import Explorer, make_figure


class NullSpaceExplorer(Explorer):
    """Self-motion of a 3-link arm reaching a point: slide along the null space of J.

    The self-motion through ``q`` is computed once (:func:`ikcourse.redundancy.self_motion`);
    the slider ``s`` (joint-space arc length, radians) picks a configuration on it, and the
    arm is redrawn in place. The tip stays on the target; the readout shows by how little
    it moves.

    Parameters
    ----------
    arm : PlanarArm
        3 joints (position task: one redundant joint).
    q : array_like, shape (3,)
        The configuration at ``s = 0``; its tip is the target.
    length : float
        How far the slider reaches each way.
    steps : int
        Samples of the self-motion each way.
    figsize : (float, float)

    Attributes
    ----------
    slider : ipywidgets.FloatSlider
    readout : ipywidgets.HTML
    path : numpy.ndarray, shape (2 * steps + 1, 3)
    arm_artist : ArmArtist
    elbow_trace : matplotlib.lines.Line2D
        Where joints 2 and 3 go along the whole self-motion (drawn once).

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> ex = NullSpaceExplorer(PlanarArm([2.0, 1.0, 1.0]), [0.3, 0.6, 0.9], length=1.0, steps=40)
    >>> ex.slider.value = 0.8
    >>> bool(ex.tip_error < 1e-9), bool(np.linalg.norm(ex.q - [0.3, 0.6, 0.9]) > 0.5)
    (True, True)
    """

    def __init__(self, arm: PlanarArm, q: ArrayLike, *, length: float = 2.5, steps: int = 250,
                 figsize: tuple[float, float] = (5.0, 5.0)) -> None:
        if not isinstance(arm, PlanarArm) or arm.n != 3:
            raise ValueError(f"arm must be a 3-link PlanarArm, got {arm!r}")
        q = as_float_array(q, "q", last_dim=3)
        if q.ndim != 1:
            raise ValueError(f"q must have shape (3,), got {q.shape}")
        self.arm = arm
        self.length = positive_float(length, "length")
        self.n_steps = positive_int(steps, "steps")
        self.path = self_motion(arm, q, self.length, self.n_steps)
        self.s_values = np.linspace(-self.length, self.length, self.path.shape[0])
        self.tip_target = arm.fk(q)

        self.figure = make_figure(figsize)
        ax = self.ax = self.figure.add_subplot()
        setup_workspace_axes(ax, arm)
        draw_workspace(ax, arm, label=None)
        joints = arm.joint_positions(self.path)
        (self.elbow_trace,) = ax.plot(joints[:, 1, 0], joints[:, 1, 1], "-", color=COLORS["arm"],
                                      lw=1, alpha=0.5, label="joint 2 along the self-motion")
        (self.wrist_trace,) = ax.plot(joints[:, 2, 0], joints[:, 2, 1], "-", color=COLORS["arm_alt"],
                                      lw=1, alpha=0.5, label="joint 3 along the self-motion")
        self.arm_artist = ArmArtist(ax, arm, q)
        ax.plot(*self.tip_target, "*", ms=16, color=COLORS["target"], mec="black", mew=0.8,
                zorder=6, label="target (the tip stays here)")
        ax.legend(loc="lower left", fontsize=7, framealpha=0.9)
        ax.set_title("self-motion: J Δθ = 0", fontsize=10)
        self.animate(*self.arm_artist.artists)

        self.slider = widgets.FloatSlider(value=0.0, min=-self.length, max=self.length,
                                          step=self.length / self.n_steps, description="s",
                                          readout_format=".2f", continuous_update=True,
                                          layout=widgets.Layout(width="360px"))
        self.readout = widgets.HTML(layout=widgets.Layout(width="360px"))
        self.slider.observe(self._on_change, names="value")
        controls = widgets.VBox([widgets.HTML("<b>Move along the null space</b> (s in rad)"),
                                 self.slider, self.readout])
        self.widget = widgets.HBox([self.figure.canvas, controls],
                                   layout=widgets.Layout(align_items="center"))
        self._update()

    def _on_change(self, change=None) -> None:
        self._update()

    def _update(self) -> None:
        i = int(np.clip(np.rint((self.slider.value + self.length) / self.length * self.n_steps),
                        0, self.path.shape[0] - 1))
        self.q = self.path[i].copy()
        self.arm_artist.update(self.q)
        self.tip_error = float(np.linalg.norm(self.arm.fk(self.q) - self.tip_target))
        elbow = self.arm.joint_positions(self.q)[1]
        deg = np.degrees(self.q)
        self.readout.value = (
            "<div style='font-family:monospace;font-size:13px;line-height:1.5'>"
            f"θ = ({deg[0]:.1f}°, {deg[1]:.1f}°, {deg[2]:.1f}°)<br>"
            f"joint 2 at ({elbow[0]:.3f}, {elbow[1]:.3f})<br>"
            f"tip moved {'< 1e-9' if self.tip_error < 1e-9 else f'{self.tip_error:.1e}'}</div>")
        self.redraw()
