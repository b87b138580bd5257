"""The explorers of notebook 10, "IK in practice".

* :class:`SolverGallery` — click or drag a target in any panel: every solver (say Newton/LM,
  CCD, FABRIK and the QP with joint limits) solves it from the same start; each panel shows
  its arm, and a table under the panels its result, iterations and joint limits side by side.
* :class:`SecondaryGainExplorer` — a slider sets the gain k_0 of a null-space secondary task;
  the arm's motion along the path, the primary (tip) error and the secondary objective over
  time follow.

Both are generic in what they run (a solver is any callable returning an
:class:`~ikcourse.solvers.IKResult`; a run is any callable of the gain returning a
:class:`SecondaryRun`), so the notebook passes the library's functions and the tests can
pass their own. Callbacks move existing artists and blit them; nothing is redrawn from
scratch on a move.
"""

from __future__ import annotations

import html
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import ipywidgets as widgets
import numpy as np
from matplotlib.backend_bases import MouseButton
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float, positive_int
from ikcourse.arm import PlanarArm
from ikcourse.plotting import COLORS, ArmArtist, draw_workspace, setup_workspace_axes
from ikcourse.solvers import IKResult
from ikcourse.widgets.base import Explorer, make_figure

__all__ = ["SLIDER_STEPS", "SecondaryGainExplorer", "SecondaryRun", "SolverGallery", "qp_solver"]

#: A solver of the gallery: ``solver(arm, target (2,), q0 (n,)) -> IKResult``.
Solver = Callable[[PlanarArm, np.ndarray, np.ndarray], IKResult]

_PANEL_COLORS = (COLORS["arm"], COLORS["arm_alt"], COLORS["ok"], "#555555", COLORS["tip"])


def _limit_violation(q: np.ndarray, bounds: np.ndarray | None) -> float:
    """How far (rad) the joint angles ``q`` lie outside ``bounds``, modulo whole turns (0 inside).

    A solver may return θ + 2πk for a joint: the same configuration, so the excess of joint i is
    that of the representative θ_i + 2πk nearest its interval.

    Examples
    --------
    >>> lim = np.array([[-0.5, 0.5], [-0.5, 0.5]])
    >>> round(_limit_violation(np.array([2 * np.pi + 0.2, 0.7]), lim), 6)
    0.2
    """
    if bounds is None:
        return 0.0
    lo, hi = bounds[:, 0], bounds[:, 1]
    shifted = q + 2 * np.pi * np.arange(-3, 4)[:, None]            # representatives within 3 turns
    excess = np.maximum(lo - shifted, 0.0) + np.maximum(shifted - hi, 0.0)
    return float(np.max(np.min(excess, axis=0)))


class SolverGallery(Explorer):
    """Click (or drag) a target: each solver's answer drawn in its own panel, side by side.

    Every solver starts from the same ``q0`` for every target, so the iteration counts
    compare like for like; the table under the panels (``readout``) gives each solver's
    result, iterations, residual and (with ``bounds``) whether the answer keeps the joint
    limits, one column per panel. The table is HTML, drawn by the browser: text in the figure
    would cost the canvas about 2.5 ms a line (matplotlib lays out and renders every glyph
    on every blit), more than the four solvers together.

    Parameters
    ----------
    arm : PlanarArm
    solvers : mapping of str to callable
        ``name -> solver(arm, target, q0)`` returning an :class:`~ikcourse.solvers.IKResult`
        for the tip position ``target`` (2,). At most 5 panels.
    q0 : array_like, shape (n,)
        The common start.
    bounds : array_like, shape (n, 2), optional
        Joint limits, only to report violations in the captions (the solvers enforce their own),
        modulo whole turns: θ + 2πk is the same configuration.
    target : array_like, shape (2,), optional
        Solved once at construction.
    figsize : (float, float)

    Attributes
    ----------
    axes : list of matplotlib.axes.Axes
        One panel per solver, in the order of ``solvers``.
    results : dict of str to IKResult
        The last solve of every solver.
    captions : list of str
        Each solver's column of the table as text (``"LM: converged\n6 iterations, ..."``), in
        the order of ``solvers``.
    readout : ipywidgets.HTML
        The target and the table of results.

    Examples
    --------
    >>> from ikcourse import PlanarArm, solve
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> lm = lambda arm, t, q0: solve(arm, t, q0, method="lm", tol=1e-9, max_iter=100)
    >>> dls = lambda arm, t, q0: solve(arm, t, q0, method="dls", tol=1e-9, max_iter=100)
    >>> g = SolverGallery(arm, {"LM": lm, "DLS": dls}, [0.3, 0.3, 0.3])
    >>> res = g.solve_to((1.0, 2.0))
    >>> sorted(res), bool(res["LM"].success), "LM: converged" in g.captions[0]
    (['DLS', 'LM'], True, True)
    """

    def __init__(self, arm: PlanarArm, solvers: Mapping[str, Solver], q0: ArrayLike, *,
                 bounds: ArrayLike | None = None, target: ArrayLike | None = None,
                 figsize: tuple[float, float] = (10.5, 3.3)) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        if not isinstance(solvers, Mapping) or not 1 <= len(solvers) <= len(_PANEL_COLORS):
            raise ValueError(f"solvers must be a mapping of 1 to {len(_PANEL_COLORS)} name -> solver, got {solvers!r}")
        if not all(callable(s) for s in solvers.values()):
            raise ValueError("solvers must map names to callables solver(arm, target, q0)")
        q0 = as_float_array(q0, "q0", last_dim=arm.n)
        if q0.ndim != 1:
            raise ValueError(f"q0 must have shape ({arm.n},), got {q0.shape}")
        self.bounds = None if bounds is None else as_float_array(bounds, "bounds")
        if self.bounds is not None and self.bounds.shape != (arm.n, 2):
            raise ValueError(f"bounds must have shape ({arm.n}, 2), got {self.bounds.shape}")
        self.arm, self.solvers, self.q0 = arm, dict(solvers), q0.copy()
        self.results: dict[str, IKResult] = {}
        self._dragging = False

        self.figure = make_figure(figsize)
        self.axes = list(np.atleast_1d(self.figure.subplots(1, len(self.solvers), sharex=True, sharey=True)))
        self.arm_artists, self.targets = [], []
        self.captions: list[str] = []
        for k, (ax, name) in enumerate(zip(self.axes, self.solvers)):
            setup_workspace_axes(ax, arm, margin=0.08)
            draw_workspace(ax, arm, label=None)
            if k:
                ax.set_ylabel("")
            self.arm_artists.append(ArmArtist(ax, arm, q0, color=_PANEL_COLORS[k], linewidth=3.5))
            (marker,) = ax.plot([], [], "*", ms=14, color=COLORS["target"], mec="black", mew=0.7, zorder=6)
            self.targets.append(marker)
            ax.set_title(name, fontsize=10, color=_PANEL_COLORS[k])
        self.animate(*[a for art in self.arm_artists for a in art.artists], *self.targets)

        self.readout = widgets.HTML(layout=widgets.Layout(width="95%"))
        canvas = self.figure.canvas
        self._cids = [canvas.mpl_connect("button_press_event", self._on_press),
                      canvas.mpl_connect("motion_notify_event", self._on_motion),
                      canvas.mpl_connect("button_release_event", self._on_release)]
        self.widget = widgets.VBox([canvas, self.readout])
        self.readout.value = ("<div style='font-family:monospace;font-size:13px'>Click or drag a target in any "
                              "panel: every solver starts from the same θ₀.</div>")
        if target is not None:
            self.solve_to(target)

    # ------------------------------------------------------------------ actions
    def solve_to(self, xy: ArrayLike) -> dict[str, IKResult]:
        """Run every solver from ``q0`` to the tip position ``xy`` and show the answers."""
        xy = as_float_array(xy, "xy", last_dim=2)
        if xy.ndim != 1:
            raise ValueError(f"xy must have shape (2,), got {xy.shape}")
        rows = []
        for k, (name, solver) in enumerate(self.solvers.items()):
            res = solver(self.arm, xy, self.q0.copy())
            self.results[name] = res
            self.arm_artists[k].update(res.q)
            self.targets[k].set_data([xy[0]], [xy[1]])
            rows.append(self._row(name, res))
        self.captions = ["\n".join(r) for r in rows]
        best = min(self.results, key=lambda m: (not bool(self.results[m].success), int(self.results[m].iterations)))
        self.readout.value = ("<div style='font-family:monospace;font-size:13px'>"
                              f"target ({xy[0]:.2f}, {xy[1]:.2f}) from θ₀ = ("
                              + ", ".join(f"{np.degrees(v):.0f}°" for v in self.q0) + f"): fewest iterations {best}"
                              + self._table(rows) + "</div>")
        self.redraw()
        return dict(self.results)

    def _row(self, name: str, res: IKResult) -> list[str]:
        """A solver's result as text: the result, iterations and residual, the joint limits."""
        tip_err = float(res.residual)
        row = [f"{name}: {res.reason}", f"{int(res.iterations)} iterations, ‖F‖ {tip_err:.0e}"]
        if self.bounds is not None:
            out = _limit_violation(np.asarray(res.q), self.bounds)
            row.append("limits kept" if out <= 1e-9 else f"limits broken by {np.degrees(out):.0f}°")
        return row

    def _table(self, rows: list[list[str]]) -> str:
        """The rows as an HTML table, one column per panel (as wide), each headed in its panel's colour."""
        cell = (f"<td style='width:{100 / len(rows):.0f}%;padding:2px 10px 2px 0;vertical-align:top;"
                "white-space:nowrap;line-height:1.35'>")
        cols = []
        for k, (name, row) in enumerate(zip(self.solvers, rows)):
            lines = [html.escape(row[0][len(name) + 2:])] + [html.escape(line) for line in row[1:]]
            cols.append(f"{cell}<b style='color:{_PANEL_COLORS[k]}'>{html.escape(name)}</b>: "
                        + "<br>".join(lines) + "</td>")
        return ("<table style='width:100%;border-collapse:collapse;margin-top:4px'><tr>" + "".join(cols)
                + "</tr></table>")

    # ------------------------------------------------------------------ mouse
    def _on_press(self, event) -> None:
        if event.inaxes in self.axes and event.xdata is not None and event.button in (MouseButton.LEFT, 1, None):
            self._dragging = True
            self.solve_to((event.xdata, event.ydata))

    def _on_motion(self, event) -> None:
        if self._dragging and event.inaxes in self.axes and event.xdata is not None:
            self.solve_to((event.xdata, event.ydata))

    def _on_release(self, event) -> None:
        self._dragging = False


def qp_solver(bounds: ArrayLike, *, step: float = 0.5, tol: float = 1e-9, max_iter: int = 100) -> Solver:
    """A gallery solver: differential IK as a QP, iterated to a fixed target inside the limits.

    Each iteration is one QP step of :func:`ikcourse.diffik.qp_rates` with Δt = 1 and the
    velocity ``v = −F(θ)`` (aim at the target from where the tip is), the joint limits as
    bounds and ``|Δθ_i| ≤ step`` as the speed limit: a projected, damped Gauss-Newton step in
    a box, so every iterate keeps the limits. It stops at ‖F‖ ≤ ``tol`` ("converged"), after
    ``max_iter`` iterations ("max_iter"), or when a step no longer moves ("limits" if a joint
    is on a limit, else "stalled").

    Parameters
    ----------
    bounds : array_like, shape (n, 2)
        Joint limits (radians).
    step : float
        The largest change of a joint per iteration (radians).
    tol : float
    max_iter : int

    Returns
    -------
    callable
        ``solver(arm, target (2,), q0 (n,)) -> IKResult`` (``method`` "qp").

    Examples
    --------
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([2.0, 1.0, 1.0])
    >>> limits = [[-3.0, 3.0], [-0.2, 2.0], [-1.2, 0.8]]
    >>> res = qp_solver(limits)(arm, np.array([1.0, 2.0]), np.array([0.3, 0.3, 0.3]))
    >>> res.success, bool(np.all((res.q >= [-3.0, -0.2, -1.2]) & (res.q <= [3.0, 2.0, 0.8])))
    (True, True)
    """
    limits = as_float_array(bounds, "bounds", last_dim=2)
    if limits.ndim != 2 or np.any(limits[:, 0] > limits[:, 1]):
        raise ValueError(f"bounds must have shape (n, 2) with lower <= upper, got {limits.tolist()}")
    step = positive_float(step, "step")
    tol = positive_float(tol, "tol")
    max_iter = positive_int(max_iter, "max_iter")

    def run(arm: PlanarArm, target: np.ndarray, q0: np.ndarray) -> IKResult:
        from ikcourse.diffik import qp_rates       # the QP solver is imported when first used

        if limits.shape[0] != arm.n:
            raise ValueError(f"bounds must have shape ({arm.n}, 2), got {limits.shape}")
        q = np.clip(np.asarray(q0, dtype=float), limits[:, 0], limits[:, 1])
        history, errors = [q], []
        reason = "max_iter"
        for _ in range(max_iter + 1):
            F = arm.residual(q, target)
            errors.append(float(np.linalg.norm(F)))
            if errors[-1] <= tol:
                reason = "converged"
                break
            if len(history) > max_iter:
                break
            dq = qp_rates(arm.jacobian(q), -F, q, 1.0, bounds=limits, qdot_max=step)
            if np.max(np.abs(dq)) <= 1e-15 * max(1.0, float(np.max(np.abs(q)))):
                on_limit = np.any(np.isclose(q, limits[:, 0]) | np.isclose(q, limits[:, 1]))
                reason = "limits" if on_limit else "stalled"
                break
            q = np.clip(q + dq, limits[:, 0], limits[:, 1])
            history.append(q)
        H = np.array(history)
        residual = errors[-1]
        return IKResult(q=q, success=reason == "converged", iterations=len(history) - 1, residual=residual,
                        reason=reason, history=H, errors=np.array(errors[:len(history)]),
                        reached=np.asarray(target, dtype=float) + arm.residual(q, target),
                        method="qp", tol=tol)
    return run


# ---------------------------------------------------------------------------- secondary gain
@dataclass(frozen=True)
class SecondaryRun:
    """One run of a path follower with a null-space secondary task, as the explorer draws it.

    Attributes
    ----------
    t : numpy.ndarray, shape (K,)
        Times (s).
    q : numpy.ndarray, shape (K, n)
        Joint angles along the run.
    primary_error : numpy.ndarray, shape (K,)
        Tip error ‖x − x_d‖ (m) at every time.
    secondary : numpy.ndarray, shape (K,)
        The secondary objective H(θ) at every time.
    """

    t: np.ndarray
    q: np.ndarray
    primary_error: np.ndarray
    secondary: np.ndarray


_ERROR_FLOOR = 1e-16
#: Steps of the k₀ slider of :class:`SecondaryGainExplorer` (its values: ``linspace(low, high, 51)``).
SLIDER_STEPS = 50


class SecondaryGainExplorer(Explorer):
    """A slider sets the secondary-task gain k_0; the run along the path is redrawn in place.

    Left: the arm at a few instants (a strobe) and the tip's path. Right: the primary error
    ‖x − x_d‖ over time (log axis: it should not change with k_0) and the secondary objective
    H(θ(t)) (it should improve faster with a larger k_0).

    Parameters
    ----------
    arm : PlanarArm
    run : callable
        ``run(k_0) -> SecondaryRun``, called on every slider release; or, with ``batched``,
        ``run(gains) -> sequence of SecondaryRun`` for an array of gains (G,).
    gains : (float, float)
        Slider range of k_0 (≥ 0). The slider has :data:`SLIDER_STEPS` steps.
    gain : float
        Initial k_0.
    objective : str
        Axis label of the secondary objective, e.g. ``"manipulability w(θ)"``.
    strobe : int
        How many arms are drawn along the run.
    figsize : (float, float)
    batched : bool
        ``run`` takes an array of gains: it is called once, at construction, for every value
        the slider can take (e.g. on :func:`ikcourse.diffik.follow_diffik_gains`, which steps
        the runs together), and a slider move then only draws the run of its value. A value
        off the slider's steps (set from code) is run on its own, ``run([k_0])[0]``.

    Attributes
    ----------
    slider : ipywidgets.FloatSlider
    current : SecondaryRun
    readout : ipywidgets.HTML
    steps : numpy.ndarray, shape (SLIDER_STEPS + 1,)
        The slider's values ``linspace(low, high, SLIDER_STEPS + 1)``.

    Examples
    --------
    >>> import numpy as np
    >>> from ikcourse import PlanarArm
    >>> arm = PlanarArm([1.0, 1.0, 1.0])
    >>> def run(k):          # a toy run: the arm turns its last joint at rate k, the tip error stays 0
    ...     t = np.linspace(0.0, 1.0, 11)
    ...     q = np.stack([np.zeros(11), np.ones(11), k * t], axis=-1)
    ...     return SecondaryRun(t, q, np.zeros(11), k * t)
    >>> ex = SecondaryGainExplorer(arm, run, gains=(0.0, 2.0), gain=1.0, objective="H")
    >>> ex.slider.value = 2.0
    >>> float(ex.secondary_line.get_ydata()[-1])
    2.0

    Batched: every slider value's run made at once, at construction.

    >>> runs = lambda ks: [run(k) for k in ks]       # a real one steps the runs together
    >>> ex = SecondaryGainExplorer(arm, runs, gains=(0.0, 2.0), gain=1.0, objective="H", batched=True)
    >>> ex.slider.value = 0.4
    >>> float(ex.secondary_line.get_ydata()[-1])
    0.4
    """

    def __init__(self, arm: PlanarArm,
                 run: Callable[[float], SecondaryRun] | Callable[[np.ndarray], Sequence[SecondaryRun]], *,
                 gains: tuple[float, float] = (0.0, 5.0), gain: float = 1.0,
                 objective: str = "secondary objective H(θ)", strobe: int = 5,
                 figsize: tuple[float, float] = (11.0, 3.8), batched: bool = False) -> None:
        if not isinstance(arm, PlanarArm):
            raise ValueError(f"arm must be a PlanarArm, got {arm!r}")
        if not callable(run):
            raise ValueError("run must be a callable run(gain) -> SecondaryRun")
        lo = positive_float(gains[0], "gains[0]", allow_zero=True)
        hi = positive_float(gains[1], "gains[1]")
        if not lo < hi:
            raise ValueError(f"gains must be (low, high) with low < high, got {gains!r}")
        gain = positive_float(gain, "gain", allow_zero=True)
        if not lo <= gain <= hi:
            raise ValueError(f"gain must lie in gains {gains!r}, got {gain!r}")
        if not isinstance(strobe, int) or strobe < 2:
            raise ValueError(f"strobe must be an integer >= 2, got {strobe!r}")
        if not isinstance(batched, bool):
            raise ValueError(f"batched must be True or False, got {batched!r}")
        self.arm, self.run, self.batched = arm, run, batched
        self.steps = np.linspace(lo, hi, SLIDER_STEPS + 1)
        self._step_runs: list[SecondaryRun] | None = None
        if batched:
            self._step_runs = self._run_many(self.steps)
        self.figure = make_figure(figsize)
        self.ax_arm, self.ax_err, self.ax_sec = self.figure.subplots(1, 3, width_ratios=(1.0, 1.0, 1.0))
        # axis limits fixed from the two ends of the slider, so a move only blits
        ends = [self._run_at(g) for g in (lo, hi)]
        first = self._run_at(gain)
        self._fixed_limits(ends + [first])

        setup_workspace_axes(self.ax_arm, arm, margin=0.08)
        draw_workspace(self.ax_arm, arm, label=None)
        self.ax_arm.set_title("the arm along the path", fontsize=10)
        alphas = np.linspace(0.25, 1.0, strobe)
        self.strobe = [ArmArtist(self.ax_arm, arm, first.q[0], alpha=a, linewidth=2.5) for a in alphas]
        (self.tip_path,) = self.ax_arm.plot([], [], "-", color=COLORS["tip"], lw=2, zorder=6, label="tip")
        self.ax_err.set_yscale("log")
        self.ax_err.set(xlabel="t (s)", ylabel="primary error ‖x − x_d‖ (m)", title="primary task")
        self.ax_sec.set(xlabel="t (s)", ylabel=objective, title="secondary task")
        for ax in (self.ax_err, self.ax_sec):
            ax.grid(True, lw=0.5, alpha=0.4)
        (self.error_zero,) = self.ax_err.plot(first.t, np.maximum(ends[0].primary_error, _ERROR_FLOOR), ":",
                                              color="0.5", lw=1.5, label=f"k₀ = {lo:g}")
        (self.secondary_zero,) = self.ax_sec.plot(first.t, ends[0].secondary, ":", color="0.5", lw=1.5,
                                                  label=f"k₀ = {lo:g}")
        (self.error_line,) = self.ax_err.plot([], [], color=COLORS["arm"], lw=2, label="k₀ (slider)")
        (self.secondary_line,) = self.ax_sec.plot([], [], color=COLORS["arm_alt"], lw=2, label="k₀ (slider)")
        self.ax_err.legend(fontsize=8, loc="lower right")
        self.ax_sec.legend(fontsize=8, loc="best")
        self.animate(*[a for art in self.strobe for a in art.artists], self.tip_path, self.error_line,
                     self.secondary_line)

        self.slider = widgets.FloatSlider(value=gain, min=lo, max=hi, step=(hi - lo) / SLIDER_STEPS, description="k₀",
                                          readout_format=".2f", continuous_update=False,
                                          layout=widgets.Layout(width="360px"))
        self.readout = widgets.HTML(layout=widgets.Layout(width="480px"))
        self.slider.observe(self._on_change, names="value")
        self.widget = widgets.VBox([self.figure.canvas,
                                    widgets.HBox([self.slider, self.readout],
                                                 layout=widgets.Layout(align_items="center"))])
        self._show(first)

    @staticmethod
    def _checked(run: SecondaryRun) -> SecondaryRun:
        if not isinstance(run, SecondaryRun):
            raise ValueError(f"run(gain) must return a SecondaryRun, got {type(run).__name__}")
        return run

    def _run_many(self, gains: np.ndarray) -> list[SecondaryRun]:
        """``run(gains)`` of a batched ``run``, checked: one SecondaryRun per gain."""
        runs = self.run(gains.copy())
        if not hasattr(runs, "__len__") or len(runs) != gains.size:
            raise ValueError(f"run(gains) must return one SecondaryRun per gain ({gains.size}), got {runs!r:.80}")
        return [self._checked(r) for r in runs]

    def _run_at(self, gain: float) -> SecondaryRun:
        """The run of ``gain``: looked up when the runs of the slider's steps were made at once
        (a value within 1e-9 step widths of a step counts as that step), else run now."""
        if self._step_runs is not None:
            i = int(np.clip(np.rint((gain - self.steps[0]) / (self.steps[1] - self.steps[0])), 0, SLIDER_STEPS))
            if abs(gain - self.steps[i]) <= 1e-9 * (self.steps[1] - self.steps[0]):
                return self._step_runs[i]
            return self._run_many(np.array([gain]))[0]
        return self._checked(self.run(gain))

    def _fixed_limits(self, runs: list[SecondaryRun]) -> None:
        t = np.concatenate([r.t for r in runs])
        err = np.maximum(np.concatenate([r.primary_error for r in runs]), _ERROR_FLOOR)
        sec = np.concatenate([r.secondary for r in runs])
        self.ax_err.set_xlim(t.min(), t.max())
        self.ax_sec.set_xlim(t.min(), t.max())
        self.ax_err.set_ylim(min(err.min() / 3, 1e-9), max(err.max() * 30, 1e-3))
        pad = 0.08 * (np.ptp(sec) or 1.0)
        self.ax_sec.set_ylim(sec.min() - pad, sec.max() + pad)

    def _on_change(self, change=None) -> None:
        self._show(self._run_at(float(self.slider.value)))

    def _update(self) -> None:
        self._on_change()

    def _show(self, run: SecondaryRun) -> None:
        self.current = run
        picks = np.linspace(0, len(run.t) - 1, len(self.strobe)).round().astype(int)
        for art, i in zip(self.strobe, picks):
            art.update(run.q[i])
        tips = self.arm.fk(run.q)
        self.tip_path.set_data(tips[:, 0], tips[:, 1])
        self.error_line.set_data(run.t, np.maximum(run.primary_error, _ERROR_FLOOR))
        self.secondary_line.set_data(run.t, run.secondary)
        gain = float(self.slider.value)
        self.readout.value = ("<div style='font-family:monospace;font-size:13px'>"
                              f"k₀ = {gain:.2f}: max tip error {run.primary_error.max():.1e} m<br>"
                              f"H from {run.secondary[0]:.3f} to {run.secondary[-1]:.3f}</div>")
        self.redraw()
