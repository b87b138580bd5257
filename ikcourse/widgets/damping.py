"""The damping explorer of notebook 07: a λ slider, the DLS path and its error curve, redrawn in place."""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float, positive_int
from ikcourse.arm import PlanarArm
from ikcourse.plotting import COLORS, ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.solvers import solve
from ikcourse.widgets.base import Explorer, make_figure
from ikcourse.widgets.timing import timing_panel


class DampingExplorer(Explorer):
    """Damped least squares with λ on a slider: tip path, final arm and ‖F‖ per iteration.

    The pseudoinverse path (λ = 0) from the same start is drawn once, faint, for comparison;
    moving the slider re-solves with ``solve(..., method="dls", damping=λ)`` and updates the
    DLS artists in place. A click in the workspace moves the target (its tool angle is kept
    for a pose target).

    Parameters
    ----------
    arm : PlanarArm
    target : array_like, shape (2,) or (3,)
        ``(x, y)`` or ``(x, y, φ)``.
    q0 : array_like, shape (n,)
        The start (default: the straight arm, θ = 0, the lecture's singular home position).
    damping : float
        The first λ (Buss's convention: the matrix added is λ²I).
    max_iter : int
    tol : float
    figsize : (float, float)

    Attributes
    ----------
    slider : ipywidgets.FloatLogSlider
        λ; setting ``.value`` re-solves and redraws.
    readout : ipywidgets.HTML
    result : IKResult
        The current DLS result; ``pinv`` the reference pseudoinverse result.
    path : matplotlib.lines.Line2D
        The DLS tip path; ``curve`` its ‖F‖ per iteration; ``steps`` its ‖Δθ‖ per iteration.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> ex = DampingExplorer(PlanarArm([2.0, 1.0, 1.0]), [3.9, 0.4, 0.1], damping=0.3)
    >>> ex.result.reason, bool(ex.max_step <= ex.bound)
    ('converged', True)
    >>> ex.slider.value = 0.01
    >>> bool(ex.max_step > 1.0)       # little damping: big joint jumps near the singularity
    True
    """

    def __init__(self, arm: PlanarArm, target: ArrayLike, q0: ArrayLike | None = None, *,
                 damping: float = 0.3, max_iter: int = 60, tol: float = 1e-10,
                 figsize: tuple[float, float] = (9.5, 4.2)) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        self.arm = arm
        target = as_float_array(target, "target", last_dim=(2, 3))
        if target.ndim != 1:
            raise ValueError(f"target must be one point (2,) or pose (3,), got shape {target.shape}")
        self._target = target.copy()
        self.q0 = np.zeros(arm.n) if q0 is None else as_float_array(q0, "q0", last_dim=arm.n)
        damping = positive_float(damping, "damping")
        self.max_iter = positive_int(max_iter, "max_iter")
        self.tol = positive_float(tol, "tol")

        self.figure = make_figure(figsize)
        ax, ax_e = self.ax, self.ax_e = self.figure.subplots(1, 2, width_ratios=[1.0, 1.15])
        setup_workspace_axes(ax, arm)
        draw_workspace(ax, arm, label=None)
        ax.set_title("tip path from the start (click: new target)", fontsize=10)
        (self.pinv_path,) = ax.plot([], [], ".--", color="0.55", lw=1, ms=4, label="pinv (λ = 0)")
        (self.path,) = ax.plot([], [], ".-", color=COLORS["arm_alt"], lw=1.8, ms=5, label="DLS")
        self.start_arm = ArmArtist(ax, arm, self.q0, color="0.6", alpha=0.45, linewidth=3)
        self.final_arm = ArmArtist(ax, arm, self.q0, label="DLS, last iterate")
        (self.target_marker,) = ax.plot([], [], "*", ms=16, color=COLORS["target"], mec="black",
                                        mew=0.8, zorder=6, label="target")
        ax.legend(loc="lower left", fontsize=7, framealpha=0.9)

        ax_e.set_yscale("log")
        ax_e.set_xlim(0, self.max_iter)
        ax_e.set_ylim(1e-14, 1e3)
        ax_e.set_xlabel("iteration k")
        ax_e.grid(True, which="major", lw=0.5, alpha=0.4)
        ax_e.axhline(self.tol, color="0.5", lw=0.8, ls=":")
        (self.pinv_curve,) = ax_e.plot([], [], "--", color="0.55", lw=1, label="pinv ‖F‖")
        (self.curve,) = ax_e.plot([], [], "o-", color=COLORS["arm_alt"], ms=3, lw=1.5, label="DLS ‖F‖")
        (self.steps,) = ax_e.plot([], [], "s-", color=COLORS["arm"], ms=3, lw=1, label="DLS ‖Δθ‖ (rad)")
        (self.bound_line,) = ax_e.plot([], [], "-", color=COLORS["arm"], lw=0.8, alpha=0.6,
                                       label="bound ‖F₀‖/(2λ)")
        ax_e.legend(loc="upper right", fontsize=7, framealpha=0.9)
        ax_e.set_title("error and joint step per iteration", fontsize=10)

        self.slider = widgets.FloatLogSlider(value=damping, base=10, min=-3, max=0.5, step=0.05,
                                             description="λ", readout_format=".3g",
                                             continuous_update=True,
                                             layout=widgets.Layout(width="420px"))
        self.readout = widgets.HTML(layout=widgets.Layout(width="520px"))
        # Both axes keep their limits, so every move (slider or click) is blitted: everything
        # that changes is animated (with the start arm, which the paths pass under). The legends
        # stay in the cached background (drawing their text on every move would cost more than
        # the rest of the frame together).
        self.animate(*self.in_draw_order(ax, [self.pinv_path, self.path, *self.start_arm.artists,
                                              *self.final_arm.artists, self.target_marker]),
                     self.pinv_curve, self.curve, self.steps, self.bound_line)
        self.slider.observe(self._on_change, names="value")
        self._cid = self.figure.canvas.mpl_connect("button_press_event", self._on_click)
        self.widget = widgets.VBox([self.figure.canvas,
                                    widgets.HBox([self.slider, self.readout])])
        self._solve_reference()
        self._update()

    # ------------------------------------------------------------------ state
    @property
    def target(self) -> np.ndarray:
        """The current target, shape (2,) or (3,)."""
        return self._target.copy()

    @property
    def damping(self) -> float:
        """The current λ (the slider's value)."""
        return float(self.slider.value)

    def set_target(self, target: ArrayLike) -> None:
        """Move the target; the pinv reference and the DLS path are re-solved and redrawn."""
        target = as_float_array(target, "target", last_dim=self._target.size)
        self._target = target.reshape(-1).copy()
        self._solve_reference()
        self._update()

    def _on_change(self, change=None) -> None:
        self._update()

    def _on_click(self, event) -> None:
        if event.inaxes is not self.ax or event.xdata is None:
            return
        new = self._target.copy()
        new[:2] = (event.xdata, event.ydata)
        self.set_target(new)

    # ------------------------------------------------------------------ solving and drawing
    def _solve_reference(self) -> None:
        self.pinv = solve(self.arm, self._target, self.q0, method="pinv", tol=self.tol,
                          max_iter=self.max_iter)
        tips = self.arm.fk(self.pinv.history)
        self.pinv_path.set_data(tips[:, 0], tips[:, 1])
        k = np.arange(self.pinv.errors.size)
        self.pinv_curve.set_data(k, np.maximum(self.pinv.errors, 1e-14))
        self.target_marker.set_data([self._target[0]], [self._target[1]])

    def _update(self) -> None:
        lam = self.damping
        res = self.result = solve(self.arm, self._target, self.q0, method="dls", damping=lam,
                                  tol=self.tol, max_iter=self.max_iter)
        tips = self.arm.fk(res.history)
        self.path.set_data(tips[:, 0], tips[:, 1])
        self.final_arm.update(res.q)
        k = np.arange(res.errors.size)
        self.curve.set_data(k, np.maximum(res.errors, 1e-14))
        dq = np.linalg.norm(np.diff(res.history, axis=0), axis=-1)
        self.steps.set_data(np.arange(1, dq.size + 1), np.maximum(dq, 1e-14))
        self.max_step = float(dq.max()) if dq.size else 0.0
        self.bound = float(res.errors[0] / (2 * lam))
        self.bound_line.set_data([0, self.max_iter], [self.bound, self.bound])
        dq_p = np.linalg.norm(np.diff(self.pinv.history, axis=0), axis=-1)
        pinv_max = float(dq_p.max()) if dq_p.size else 0.0
        color = "#007A33" if res.success else "#B00020"
        self.readout.value = (
            "<div style='font-family:monospace;font-size:13px;line-height:1.45'>"
            f"λ = {lam:.3g} (λ² = {lam * lam:.3g}, the simulation's λ)<br>"
            f"<span style='color:{color}'>DLS: {res.reason} after {res.iterations} iterations, "
            f"‖F‖ = {res.residual:.1e}</span><br>"
            f"largest joint step {self.max_step:.3g} rad ≤ bound ‖F₀‖/(2λ) = {self.bound:.3g}<br>"
            f"pinv: {self.pinv.reason} after {self.pinv.iterations}, largest step {pinv_max:.3g} rad"
            "</div>")
        self.redraw()


def solve_timing_panel(arm, targets: ArrayLike, q0: ArrayLike, methods, **solve_kwargs
                       ) -> widgets.VBox:
    """A button that times ``solve`` per method on a batch of targets, on demand.

    :func:`ikcourse.widgets.timing.timing_panel` applied to one batched ``solve`` call per
    method: the table shows the median µs per target and the ratio to the first method.

    Parameters
    ----------
    arm, targets, q0
        As for :func:`ikcourse.solvers.solve` (targets is a batch).
    methods : sequence of str
    **solve_kwargs
        Passed to every ``solve`` call (e.g. ``tol``, ``max_iter``).

    Returns
    -------
    ipywidgets.VBox
        ``children[0]`` the button, ``children[1]`` the HTML table.

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> panel = solve_timing_panel(PlanarArm([1.0, 1.0]), [[1.0, 1.0], [0.5, 1.2]], [0.3, 0.3],
    ...                            ["newton", "lm"])
    >>> button, table = panel.children
    >>> "Press" in table.value
    True
    >>> button.click(); "µs" in table.value and "lm" in table.value
    True
    """
    targets = np.asarray(targets, dtype=float)
    count = int(np.prod(targets.shape[:-1]))
    tasks = {str(name): (lambda name=name: solve(arm, targets, q0, method=name, **solve_kwargs))
             for name in methods}
    return timing_panel(tasks, repeats=3, per={label: count for label in tasks},
                        heading=f"per target ({count} batched), median of 3")
