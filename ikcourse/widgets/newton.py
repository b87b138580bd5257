"""The click-to-target explorer of notebook 06: Newton-Raphson runs where you click.

Click anywhere in the workspace: :func:`ikcourse.solvers.solve` runs Newton from the arm's
current configuration, the arm is shown at every iterate (the ``step`` slider, driven by a
play button, walks through them) and the convergence plot shows ‖F‖ per iteration on a
log axis; a click on the convergence plot shows the iterate nearest to it. An unreachable
click says so and shows the closest point the arm can reach.
"""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float, positive_int
from ikcourse.arm import PlanarArm
from ikcourse.plotting import COLORS, ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.solvers import IKResult, solve
from ikcourse.widgets.base import Explorer, make_figure

#: How far (rad) the elbow joints are bent when a click starts from a singular configuration.
NUDGE = 0.05
#: The log axis of the convergence plot: ‖F‖ from 1e-17 to 1e2.
ERROR_LIMITS = (1e-17, 1e2)
_FLOOR = 1e-17  # zero errors are drawn on the floor of the log axis


class NewtonExplorer(Explorer):
    """Click a target; watch Newton-Raphson converge from the current configuration.

    Parameters
    ----------
    arm : PlanarArm
        With 2 joints the task is the tip position; with 3 joints the pose task is used
        with the tool angle ``phi`` (Newton needs as many equations as joints).
    q0 : array_like, shape (n,), optional
        Starting configuration in radians (default 30°, 60°, ... : not singular).
    phi : float
        Tool angle (radians) of the targets for a 3-joint arm.
    tol, max_iter
        Passed to :func:`~ikcourse.solvers.solve`.
    figsize : (float, float)

    Attributes
    ----------
    step : ipywidgets.IntSlider
        Which iterate is drawn; setting ``.value`` moves the arm to that iterate.
    play : ipywidgets.Play
        Linked to ``step``; after every click it replays the iterates from k = 0.
    readout : ipywidgets.HTML
        What happened: iterations, residual, or why Newton stopped.
    result : IKResult or None
        The last solve.
    nudged : bool
        True when the last click started from a singular configuration (say the straight
        arm left by an unreachable click) and Newton started from the elbows bent by
        :data:`NUDGE` instead; the readout says so.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> ex = NewtonExplorer(PlanarArm([2.0, 1.0]))
    >>> res = ex.solve_to((1.0, 2.0))
    >>> res.success, ex.step.value == res.iterations
    (True, True)
    >>> ex.tip.round(6).tolist()
    [1.0, 2.0]
    """

    def __init__(self, arm: PlanarArm, q0: ArrayLike | None = None, *, phi: float = 0.0,
                 tol: float = 1e-12, max_iter: int = 30,
                 figsize: tuple[float, float] = (9.0, 3.9)) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        if arm.n not in (2, 3):
            raise ValueError(f"arm must have 2 or 3 joints for Newton's square system, got n={arm.n}")
        self.arm = arm
        if q0 is None:
            q0 = np.radians(np.linspace(30.0, 30.0 * arm.n, arm.n))
        q0 = as_float_array(q0, "q0", last_dim=arm.n)
        if q0.ndim != 1:
            raise ValueError(f"q0 must have shape ({arm.n},), got {q0.shape}")
        self.phi = float(as_float_array(phi, "phi"))
        self.tol = positive_float(tol, "tol")
        self.max_iter = positive_int(max_iter, "max_iter")
        self.q = q0.copy()
        self.result: IKResult | None = None
        self.nudged = False

        self.figure = make_figure(figsize)
        self.ax, self.ax_err = self.figure.subplots(1, 2, width_ratios=(1.0, 1.1))
        ax = self.ax
        setup_workspace_axes(ax, arm)
        draw_workspace(ax, arm)
        ax.set_title("click a target")
        self.arm_artist = ArmArtist(ax, arm, q0)
        (self.path,) = ax.plot([], [], ".-", color=COLORS["tip"], lw=1, ms=5, zorder=2,
                               label="tip at each iterate")
        (self.target_marker,) = ax.plot([], [], "*", ms=15, color=COLORS["target"], zorder=6,
                                        label="target")
        (self.closest_marker,) = ax.plot([], [], "X", ms=11, color=COLORS["arm_alt"], zorder=6,
                                         label="closest reachable")
        ax.legend(loc="lower left", fontsize=8)

        e = self.ax_err
        e.set_yscale("log")
        e.set_ylim(*ERROR_LIMITS)
        e.set_xlim(-0.3, 8.3)
        e.set_xlabel("iteration k")
        e.set_ylabel("‖F(θ_k)‖")
        e.set_title("convergence: error per iteration")
        e.grid(True, which="major", lw=0.5, alpha=0.4)
        e.axhline(self.tol, color=COLORS["ok"], ls="--", lw=1)
        e.text(0.02, self.tol * 3, f"tol = {self.tol:.0e}", color=COLORS["ok"], fontsize=8,
               transform=e.get_yaxis_transform())
        (self.error_line,) = e.plot([], [], "o-", color=COLORS["arm"], ms=5)
        (self.error_now,) = e.plot([], [], "o", ms=11, mfc="none", mec=COLORS["arm_alt"], mew=2)
        self.animate(*self.arm_artist.artists, self.path, self.target_marker,
                     self.closest_marker, self.error_line, self.error_now, ax.title)

        self.step = widgets.IntSlider(value=0, min=0, max=0, description="iterate k",
                                      style={"description_width": "5em"},
                                      layout=widgets.Layout(width="320px"))
        self.play = widgets.Play(value=0, min=0, max=0, interval=450, description="play")
        widgets.link((self.play, "value"), (self.step, "value"))
        self.step.observe(self._on_step, names="value")
        self.readout = widgets.HTML(layout=widgets.Layout(width="420px"))
        self._cid = self.figure.canvas.mpl_connect("button_press_event", self._on_click)
        controls = widgets.HBox([self.play, self.step, self.readout],
                                layout=widgets.Layout(align_items="center"))
        self.widget = widgets.VBox([self.figure.canvas, controls])
        self._say("Click anywhere in the workspace: Newton-Raphson starts from the arm as drawn.")

    # ------------------------------------------------------------------ state
    @property
    def tip(self) -> np.ndarray:
        """The drawn configuration's tip position, shape (2,)."""
        return self.arm.fk(self._drawn_q())

    def _drawn_q(self) -> np.ndarray:
        if self.result is None:
            return self.q
        return self.result.history[min(self.step.value, len(self.result.history) - 1)]

    def target_for(self, xy: ArrayLike) -> np.ndarray:
        """The solver's target for a clicked point: ``(x, y)``, or ``(x, y, φ)`` for 3 joints."""
        xy = as_float_array(xy, "xy", last_dim=2)
        return xy if self.arm.n == 2 else np.append(xy, self.phi)

    # ------------------------------------------------------------------ actions
    def solve_to(self, xy: ArrayLike) -> IKResult:
        """Run Newton from the current configuration to the point ``xy`` and show it.

        The arm ends at the last iterate (for an unreachable point: at the closest
        reachable point), which becomes the start of the next click.
        """
        target = self.target_for(xy)
        res = solve(self.arm, target, self.q, tol=self.tol, max_iter=self.max_iter,
                    history=True)
        self.nudged = res.reason == "singular" and res.iterations == 0
        if self.nudged:
            # the arm is straight or folded (e.g. after an unreachable click): no Newton step
            # exists there, so start from the elbow(s) bent by NUDGE instead of staying stuck
            start = self.q + np.r_[0.0, np.full(self.arm.n - 1, NUDGE)]
            res = solve(self.arm, target, start, tol=self.tol, max_iter=self.max_iter,
                        history=True)
        self.result = res
        self.q = res.q.copy()
        tips = self.arm.fk(res.history)
        self.path.set_data(tips[:, 0], tips[:, 1])
        self.target_marker.set_data([target[0]], [target[1]])
        if res.reason == "unreachable":
            self.closest_marker.set_data([res.reached[0]], [res.reached[1]])
        else:
            self.closest_marker.set_data([], [])
        k = np.arange(len(res.errors))
        self.error_line.set_data(k, np.maximum(res.errors, _FLOOR))
        xlim = (-0.3, max(8, len(k) - 1) + 0.3)
        rescaled = tuple(self.ax_err.get_xlim()) != xlim
        self.ax_err.set_xlim(*xlim)
        self.ax.set_title(f"target ({target[0]:.2f}, {target[1]:.2f})")
        last = len(res.history) - 1
        self.step.unobserve(self._on_step, names="value")
        self.play.playing = False
        self.play.max = self.step.max = last
        self.step.value = last            # linked: the play button's value follows
        self.step.observe(self._on_step, names="value")
        self._show_iterate(last)
        if rescaled:                      # more than 8 iterations: new ticks, a full draw
            self._background = None
        self.redraw()                     # else the new path, errors and title are blitted
        if last > 0:
            self.play.playing = True      # in the browser: replay the iterates from k = 0
        return res

    def _on_click(self, event) -> None:
        if event.xdata is None:
            return
        if event.inaxes is self.ax:
            self.solve_to((event.xdata, event.ydata))
        elif event.inaxes is self.ax_err and self.result is not None:
            # a click on the convergence plot shows the iterate nearest to it
            self.step.value = int(np.clip(round(event.xdata), 0, self.step.max))

    def _on_step(self, change=None) -> None:
        self._show_iterate(self.step.value)
        self.redraw()

    def _show_iterate(self, k: int) -> None:
        res = self.result
        k = min(int(k), len(res.history) - 1)
        self.arm_artist.update(res.history[k])
        self.error_now.set_data([k], [max(res.errors[k], _FLOOR)])
        q_deg = ", ".join(f"{v:.1f}°" for v in np.degrees(res.history[k]))
        colour = COLORS["ok"] if res.success else COLORS["arm_alt"]
        note = (f"The arm was straight or folded (J singular): started with the elbow bent by "
                f"{np.degrees(NUDGE):.0f}°.<br>") if self.nudged else ""
        self._say(f"<span style='color:{colour}'><b>{_headline(res, self._phi_text())}</b></span><br>{note}"
                  f"iterate k = {k}: θ = ({q_deg}), ‖F‖ = {res.errors[k]:.1e}")

    def _phi_text(self) -> str:
        return "" if self.arm.n == 2 else f" with the tool angle φ = {np.degrees(self.phi):.0f}°"

    def _say(self, html: str) -> None:
        self.readout.value = f"<div style='font-family:monospace;font-size:13px'>{html}</div>"


def _headline(res: IKResult, phi_text: str = "") -> str:
    if res.reason == "converged":
        return f"converged in {res.iterations} iterations (‖F‖ ≤ {res.tol:.0e})"
    if res.reason == "unreachable":
        x, y = res.reached[:2]
        where = "outside the workspace" if not phi_text else f"not reachable{phi_text}"
        return (f"unreachable: {where}. Closest reachable point ({x:.2f}, {y:.2f}), "
                f"{res.residual:.2f} away")
    if res.reason == "singular":
        return (f"stopped: the Jacobian is singular after {res.iterations} iterations "
                f"(arm straight or folded); click again from here")
    if res.reason == "stalled":
        return f"stalled after {res.iterations} iterations at ‖F‖ = {res.residual:.1e}"
    return f"no convergence in {res.iterations} iterations: ‖F‖ = {res.residual:.1e}"
