"""Every explorer's slider (or click) callback against a naive full redraw of the same figure.

Run: ``.venv/bin/python benchmarks/bench_explorers.py [--repeat N] [--only NAME]`` (or
``tools/course.py bench``);
about two minutes on 2 quiet cores (the full draws take most of it).

Every explorer of the ten notebooks (the twelve classes in ``ikcourse/widgets/``; sixteen moves)
is built as its notebook builds it, on its ipympl canvas, headlessly (no browser: the canvas
still renders with Agg and encodes the changed pixels as the PNG it would send,
``ikcourse.widgets.base.frame_png``, so both columns include that). After one full draw (which
caches the background of the blitting explorers; ``syncing_data_url`` is switched off, as ipympl
does once a browser has connected: headless, ipympl would also re-encode the whole picture for the
widget state on every frame, which no student's session does), the benchmark times

* ``callback``: one control move, from setting the widget value (or dispatching a mouse click)
  until the figure shows the new state, median of ``--repeat`` moves between two values. A
  callback that asks for a full redraw (``draw_idle``, which on ipympl makes the browser request
  one) is charged that redraw: ``draw_idle`` is replaced by a synchronous ``canvas.draw()`` here;
* ``full draw``: ``fig.canvas.draw()`` of the same figure (what a callback that rebuilds or
  redraws everything costs at least), median of ``--repeat``;
* ``ratio`` = callback / full draw, and ``blit`` = whether the moves were blitted (no full draw);
* ``build``: the explorer's construction, once (ms; no figure drawn yet). An explorer that makes
  its slider's runs up front (``SecondaryGainExplorer(batched=True)``) pays for them here, so the
  work a move no longer does stays in view.

Goals (issue 17): every callback ≤ 15 ms and ≤ 0.25 x the full redraw. Medians and ratios are
measured in this one run (these machines are noisy).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.backend_bases import MouseButton, MouseEvent  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ikcourse import PlanarArm, solve  # noqa: E402
from ikcourse.spatial import puma560  # noqa: E402
from ikcourse.trajectory import circle_path, follow, sample_times, time_scaling  # noqa: E402
from timing import median_ms  # noqa: E402  (benchmarks/timing.py)

GOAL_MS, GOAL_RATIO = 15.0, 0.25
ARM2, ARM3 = PlanarArm([2.0, 1.0]), PlanarArm([2.0, 1.0, 1.0])
ARM7 = PlanarArm([1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4])      # notebook 10's redundant chain


def slider_move(control, a: float, b: float):
    """A move that alternates ``control`` between ``a`` and ``b``."""
    state = {"i": 0}

    def move():
        state["i"] += 1
        control.value = a if state["i"] % 2 else b
    return move


def click_move(ex, ax, a, b):
    """A move that alternates a left click in ``ax`` between data points ``a`` and ``b``."""
    canvas, state = ex.figure.canvas, {"i": 0}

    def move():
        state["i"] += 1
        x, y = ax.transData.transform(a if state["i"] % 2 else b)
        canvas.callbacks.process("button_press_event",
                                 MouseEvent("button_press_event", canvas, x, y, button=MouseButton.LEFT))
    return move


def cases():
    """(name, notebook, what is moved, make explorer, make the move) for the explorers of all ten
    notebooks (notebook 10's two as it builds them: ``SolverGallery`` with LM, CCD, FABRIK and the
    QP in limits; ``SecondaryGainExplorer`` on the 7-link arm's circle, batched over the slider's steps)."""
    from ikcourse.widgets.damping import DampingExplorer
    from ikcourse.widgets.ellipse import EllipseExplorer
    from ikcourse.widgets.error_ellipse import ErrorEllipseExplorer
    from ikcourse.widgets.fk import FKExplorer
    from ikcourse.widgets.ik2 import TwoLinkIKExplorer
    from ikcourse.widgets.newton import NewtonExplorer
    from ikcourse.widgets.nullspace import NullSpaceExplorer
    from ikcourse.widgets.spatial import SpatialExplorer
    from ikcourse.widgets.trajectory import TrajectoryScrubber
    from ikcourse.widgets.velocity import VelocityExplorer
    from ikcourse.widgets.practice import SecondaryGainExplorer, SecondaryRun, SolverGallery, qp_solver

    def trajectory():
        q_home, t = np.array([0.3, 1.2, 0.8]), sample_times(2.0, 200)
        path = circle_path(ARM3.fk(q_home) - [0.6, 0.0], 0.6, time_scaling(t, 2.0)[0])
        return TrajectoryScrubber(ARM3, follow(ARM3, path, q_home, t, law="pinv"))

    def newton():
        ex = NewtonExplorer(ARM2)
        ex.solve_to((-1.0, 2.2))
        return ex

    limits = np.array([[-np.pi, np.pi], [-0.2, 2.0], [-1.2, 0.8]])   # notebook 10's LIMITS

    def gallery():
        from ikcourse.heuristics import ccd, fabrik

        def lm(arm, target, q0):
            return solve(arm, target, q0, method="lm", tol=1e-9, max_iter=100)
        return SolverGallery(ARM3, {"LM": lm, "CCD": ccd, "FABRIK": fabrik, "QP in limits": qp_solver(limits)},
                             np.full(3, 0.3), bounds=limits, target=(-1.5, 2.0))

    def secondary():
        from ikcourse.diffik import follow_diffik_gains
        t_sec = sample_times(4.0, 200)
        circle7 = circle_path([2.0, 1.5], 1.0, time_scaling(t_sec, 4.0)[0])
        q_sec = solve(ARM7, circle7[0], np.full(7, 0.3), method="lm", tol=1e-12, max_iter=100).q

        def manipulability_runs(gains):
            runs = follow_diffik_gains(ARM7, circle7, q_sec, t_sec, gains, secondary="manipulability")
            return [SecondaryRun(r.t, r.q, r.error, r.objective) for r in runs]
        return SecondaryGainExplorer(ARM7, manipulability_runs, batched=True, gains=(0.0, 10.0), gain=2.0,
                                     objective="manipulability w(θ) (m²)")

    return [
        ("fk", "01", "θ1 slider", lambda: FKExplorer(ARM2, q0=np.radians([40.0, 70.0])),
         lambda ex: slider_move(ex.sliders[0], 40.0, 41.0)),
        ("ik2", "02", "θ1 slider", lambda: TwoLinkIKExplorer(ARM2, target=(1.2, 1.9)),
         lambda ex: slider_move(ex.sliders[0], ex.sliders[0].value, ex.sliders[0].value + 1.0)),
        ("ik2 click", "02", "click a target", lambda: TwoLinkIKExplorer(ARM2, target=(1.2, 1.9)),
         lambda ex: click_move(ex, ex.ax, (1.2, 1.9), (1.3, 1.8))),
        ("velocity", "03", "θ1 slider",
         lambda: VelocityExplorer(ARM3, q0=np.radians([30.0, 40.0, 50.0]), qdot0=[0.5, -0.3, 0.2]),
         lambda ex: slider_move(ex.angle_sliders[0], 30.0, 31.0)),
        ("error_ellipse", "04", "θ1 slider",
         lambda: ErrorEllipseExplorer(ARM3, q0=np.radians([60.0, 30.0, 30.0]), sigma_deg=2.0),
         lambda ex: slider_move(ex.angle_sliders[0], 60.0, 61.0)),
        ("error_ellipse σ", "04", "σ slider",
         lambda: ErrorEllipseExplorer(ARM3, q0=np.radians([60.0, 30.0, 30.0]), sigma_deg=2.0),
         lambda ex: slider_move(ex.sigma_slider, 2.0, 2.1)),
        ("ellipse", "05", "θ1 slider", lambda: EllipseExplorer(ARM2, q0=np.radians([30.0, 60.0])),
         lambda ex: slider_move(ex.sliders[0], 30.0, 31.0)),
        ("newton", "06", "iterate slider", newton,
         lambda ex: slider_move(ex.step, 1, 2)),
        ("newton click", "06", "click a target", newton,
         lambda ex: click_move(ex, ex.ax, (-1.0, 2.2), (-1.2, 2.0))),
        ("damping", "07", "λ slider", lambda: DampingExplorer(ARM3, [3.9, 0.4, 0.1], np.zeros(3), damping=0.3),
         lambda ex: slider_move(ex.slider, 0.3, 0.35)),
        ("damping click", "07", "click a target",
         lambda: DampingExplorer(ARM3, [3.9, 0.4, 0.1], np.zeros(3), damping=0.3),
         lambda ex: click_move(ex, ex.ax, (3.9, 0.4), (3.7, 0.8))),
        ("nullspace", "07", "self-motion slider", lambda: NullSpaceExplorer(ARM3, np.array([0.3, 0.6, 0.9])),
         lambda ex: slider_move(ex.slider, 0.0, 0.1)),
        ("trajectory", "08", "step slider", trajectory, lambda ex: slider_move(ex.slider, 30, 31)),
        ("spatial", "09", "θ1 slider",
         lambda: SpatialExplorer(puma560(), q0=np.radians([30.0, 45.0, -60.0, 20.0, 50.0, -10.0])),
         lambda ex: slider_move(ex.sliders[0], 30.0, 31.0)),
        ("gallery click", "10", "click a target", gallery,
         lambda ex: click_move(ex, ex.axes[0], (-1.5, 2.0), (-1.3, 2.1))),
        ("secondary gain", "10", "k₀ slider", secondary, lambda ex: slider_move(ex.slider, 2.0, 2.2)),
    ]


def measure(make, make_move, repeat: int) -> tuple[float, float, float, bool]:
    """Ms to build the explorer (once), median ms of one move and of one full draw; whether every
    move was blitted."""
    t0 = time.perf_counter()
    ex = make()
    build = 1e3 * (time.perf_counter() - t0)
    canvas = ex.figure.canvas
    full = {"n": 0}
    canvas.mpl_connect("draw_event", lambda event: full.__setitem__("n", full["n"] + 1))
    canvas.draw_idle = canvas.draw        # what the browser does when asked: a full draw
    canvas.syncing_data_url = False       # as ipympl sets it once a browser shows the canvas
    canvas.draw()
    move = make_move(ex)
    move(); move()                        # warm up (first text layouts, caches)
    before = full["n"]
    callback = median_ms(move, repeat)
    blitted = full["n"] == before
    naive = median_ms(canvas.draw, repeat)
    ex.close()
    return build, callback, naive, blitted


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=40, help="moves and full draws timed per explorer")
    parser.add_argument("--only", metavar="TEXT", default="",
                        help="only the explorers whose name contains TEXT (e.g. damping)")
    args = parser.parse_args()
    chosen = [case for case in cases() if args.only in case[0]]
    if not chosen:
        parser.error(f"no explorer's name contains {args.only!r}")
    print(f"explorer callbacks, median of {args.repeat} (ms); goal: ≤ {GOAL_MS:g} ms and ≤ {GOAL_RATIO:g} x full draw")
    print(f"{'explorer':<16} {'nb':>2}  {'control':<19} {'build':>7} {'callback':>8} {'full draw':>9} {'ratio':>6}  blit  goal")
    met_all = True
    for name, nb, what, make, make_move in chosen:
        build, cb, naive, blitted = measure(make, make_move, args.repeat)
        met = cb <= GOAL_MS and cb <= GOAL_RATIO * naive
        met_all &= met
        print(f"{name:<16} {nb:>2}  {what:<19} {build:7.0f} {cb:8.2f} {naive:9.2f} {cb / naive:6.2f}  "
              f"{'yes' if blitted else 'no ':<4}  {'met' if met else 'NOT met'}", flush=True)
    print(f"{'all' if len(chosen) == len(cases()) else 'these'} callbacks: goal {'met' if met_all else 'NOT met'}")


if __name__ == "__main__":
    main()
