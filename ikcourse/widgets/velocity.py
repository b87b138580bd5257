"""The velocity explorer of notebook 03: joint angles and joint rates as sliders, ẋ = J θ̇ as arrows.

Column i of the Jacobian is the tip velocity when joint i alone turns at 1 rad/s; with
rates θ̇ the tip velocity is the sum of the columns weighted by the rates. The drawing
shows exactly that: one arrow per joint (``J[:, i] θ̇_i``), placed head to tail from the
tip, and their sum, the tip velocity, as a thicker arrow. :class:`~ikcourse.artists.VelocityArrows` is
the drawing (also used for static figures); :class:`VelocityExplorer` adds the sliders.
"""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float
from ikcourse.artists import VelocityArrows
from ikcourse.colors import JOINT_COLORS
from ikcourse.arm import PlanarArm
from ikcourse.plotting import ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.widgets.base import Explorer, angle_slider, make_figure


class VelocityExplorer(Explorer):
    """Joint angles and joint rates as sliders; the tip velocity and the columns of J as arrows.

    Parameters
    ----------
    arm : PlanarArm
    q0 : array_like, shape (n,), optional
        Initial joint angles in radians (zeros by default).
    qdot0 : array_like, shape (n,), optional
        Initial joint rates in rad/s (0.5 for joint 1, zero for the others by default).
    time_scale : float
        Arrows show this many seconds of motion.
    rate_limit : float
        The rate sliders go from −rate_limit to +rate_limit rad/s.
    figsize : (float, float)

    Attributes
    ----------
    angle_sliders : list of ipywidgets.FloatSlider
        Joint angles in degrees.
    rate_sliders : list of ipywidgets.FloatSlider
        Joint rates in rad/s.
    readout : ipywidgets.HTML
        ẋ = J θ̇, the speed and each joint's part.
    arrows : VelocityArrows
    arm_artist : ArmArtist

    Examples
    --------
    >>> ex = VelocityExplorer(PlanarArm([1.0, 1.0]))
    >>> ex.rate_sliders[0].value = 1.0
    >>> ex.velocity.round(6).tolist()          # straight arm along x, joint 1 at 1 rad/s
    [0.0, 2.0]
    >>> "(0.000, 2.000)" in ex.readout.value
    True
    """

    def __init__(self, arm: PlanarArm, q0: ArrayLike | None = None, qdot0: ArrayLike | None = None, *,
                 time_scale: float = 1.0, rate_limit: float = 1.0,
                 figsize: tuple[float, float] = (5.0, 5.0)) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        self.arm = arm
        q0 = np.zeros(arm.n) if q0 is None else as_float_array(q0, "q0", last_dim=arm.n)
        if qdot0 is None:
            qdot0 = np.zeros(arm.n)
            qdot0[0] = 0.5
        qdot0 = as_float_array(qdot0, "qdot0", last_dim=arm.n)
        if q0.ndim != 1 or qdot0.ndim != 1:
            raise ValueError(f"q0 and qdot0 must have shape ({arm.n},)")
        rate_limit = positive_float(rate_limit, "rate_limit")
        if np.any(np.abs(qdot0) > rate_limit):
            raise ValueError(f"qdot0 must lie within ±rate_limit = ±{rate_limit:g} rad/s, got {qdot0.tolist()}")

        self.figure = make_figure(figsize)
        ax = self.ax = self.figure.add_subplot()
        setup_workspace_axes(ax, arm)
        draw_workspace(ax, arm, alpha=0.1)
        ax.set_title(f"ẋ = J θ̇   (arrows: {time_scale:g} s of motion)")
        self.arm_artist = ArmArtist(ax, arm, q0)
        self.arrows = VelocityArrows(ax, arm, q0, qdot0, time_scale=time_scale)
        self.animate(*self.arm_artist.artists, self.arrows.columns, self.arrows.velocity)

        self.angle_sliders = [angle_slider(f"θ{i + 1}", np.degrees(v)) for i, v in enumerate(q0)]
        self.rate_sliders = [
            widgets.FloatSlider(value=float(v), min=-rate_limit, max=rate_limit, step=0.05,
                                description=f"θ̇{i + 1}", readout_format=".2f", continuous_update=True,
                                style={"description_width": "3em"}, layout=widgets.Layout(width="320px"))
            for i, v in enumerate(qdot0)]
        self._watch(*self.angle_sliders, *self.rate_sliders)
        self.readout = widgets.HTML(layout=widgets.Layout(width="340px"))
        self._layout("Joint angles (degrees)", *self.angle_sliders,
                     "Joint rates (rad/s)", *self.rate_sliders, self.readout)
        self._update()

    @property
    def q(self) -> np.ndarray:
        """Joint angles in radians, shape (n,)."""
        return np.radians([s.value for s in self.angle_sliders])

    @property
    def qdot(self) -> np.ndarray:
        """Joint rates in rad/s, shape (n,)."""
        return np.array([s.value for s in self.rate_sliders], dtype=float)

    @property
    def velocity(self) -> np.ndarray:
        """The tip velocity ``J(θ) θ̇``, shape (2,)."""
        return self.arm.jacobian(self.q) @ self.qdot

    def set_state(self, q: ArrayLike | None = None, qdot: ArrayLike | None = None) -> None:
        """Move the sliders to ``q`` (radians) and/or ``qdot`` (rad/s) at once; one redraw."""
        pairs = []
        if q is not None:
            q = as_float_array(q, "q", last_dim=self.arm.n)
            pairs += list(zip(self.angle_sliders, np.degrees(q)))
        if qdot is not None:
            qdot = as_float_array(qdot, "qdot", last_dim=self.arm.n)
            pairs += list(zip(self.rate_sliders, qdot))
        self._set_values(pairs)

    def _update(self) -> None:
        q, qdot = self.q, self.qdot
        self.arm_artist.update(q)
        self.arrows.update(q, qdot)
        J = self.arm.jacobian(q)
        v = J @ qdot
        parts = "<br>".join(
            f"<span style='color:{JOINT_COLORS[i % len(JOINT_COLORS)]}'>■</span> joint {i + 1}: "
            f"J[:, {i + 1}] θ̇{i + 1} = ({_f(J[0, i] * qdot[i])}, {_f(J[1, i] * qdot[i])})"
            for i in range(self.arm.n))
        self.readout.value = (
            "<div style='font-family:monospace;font-size:14px;line-height:1.5'>"
            f"tip velocity ẋ = J θ̇ = ({_f(v[0])}, {_f(v[1])})<br>speed |ẋ| = {_f(np.hypot(*v))}<br>"
            f"{parts}</div>")
        self.redraw()


def _f(x: float) -> str:
    """Three decimals, never "-0.000"."""
    return f"{round(float(x), 3) + 0.0:.3f}"
