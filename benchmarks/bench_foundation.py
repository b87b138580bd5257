"""Benchmarks of the foundation: FK explorer callback, ‖F‖ heatmap, whole test command.

Run: ``python3 tools/course.py bench`` (all benchmarks) or ``.venv/bin/python benchmarks/bench_foundation.py``
(add ``--with-tests`` to time the whole test command too; it takes a few minutes).

Figures are medians over repeats measured in this one run, and ratios between them, because
these machines are noisy; absolute numbers vary from run to run, ratios much less.

* Explorer callback: one slider move of :class:`ikcourse.widgets.FKExplorer` (artists updated in
  place and blitted over the cached background, rendered with Agg, the changed pixels encoded
  for the browser), against a naive ``interact``-style callback that
  builds a new figure, draws it and encodes the PNG the inline backend would send.
  Goal: ≤ 15 ms and ≤ 0.25 x the naive one.
* ‖F‖ heatmap: :func:`ikcourse.landscape.residual_landscape` on a 500 x 500 grid. Goal ≤ 30 ms.
"""

from __future__ import annotations

import io
import subprocess
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ikcourse import PlanarArm  # noqa: E402
from ikcourse.landscape import residual_landscape  # noqa: E402
from ikcourse.plotting import ArmArtist, draw_workspace, setup_workspace_axes  # noqa: E402
from ikcourse.widgets import FKExplorer  # noqa: E402
from timing import median_ms  # noqa: E402  (benchmarks/timing.py)

ROOT = Path(__file__).resolve().parents[1]


def bench_explorer(repeats: int = 60) -> tuple[float, float]:
    arm = PlanarArm([2.0, 1.0])
    ex = FKExplorer(arm)
    ex.figure.canvas.draw()
    # A connected browser tells ipympl to stop mirroring every frame into a static PNG
    # (ipympl's syncing_data_url); without a browser it would encode each frame twice.
    ex.figure.canvas.syncing_data_url = False
    angles = iter(np.linspace(-170, 170, 10 * repeats))

    def explorer_move():
        # the whole callback as in a live kernel: artists moved, background restored,
        # arm re-rendered with Agg and blitted, the changed pixels PNG-encoded for the browser
        ex.sliders[0].value = float(next(angles))

    def naive_move(t1=np.radians(30.0), t2=np.radians(40.0)):
        fig, ax = plt.subplots(figsize=(5, 5), dpi=80)
        setup_workspace_axes(ax, arm)
        draw_workspace(ax, arm)
        ArmArtist(ax, arm, [t1, t2])
        ax.set_title("2-link arm")
        buf = io.BytesIO()
        fig.savefig(buf, format="png")    # what the inline backend sends on every move
        plt.close(fig)

    explorer_move(), naive_move()      # warm up
    return median_ms(explorer_move, repeats), median_ms(naive_move, max(10, repeats // 3))


def bench_heatmap(repeats: int = 15) -> float:
    arm = PlanarArm([2.0, 1.0])
    target = arm.fk(np.radians([30.0, 60.0]))
    residual_landscape(arm, target, resolution=500)
    return median_ms(lambda: residual_landscape(arm, target, resolution=500), repeats)


def bench_test_command() -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "tools/course.py", "test", "-q"], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(argv: list[str]) -> None:
    explorer, naive = bench_explorer()
    print("FK explorer, one slider move, render and frame encoding included (median):")
    print(f"  in place  {explorer:7.2f} ms   (goal <= 15 ms)")
    print(f"  naive     {naive:7.2f} ms   (new figure + PNG per move)")
    print(f"  ratio     {explorer / naive:7.3f}      (goal <= 0.25)")
    heat = bench_heatmap()
    print(f"‖F‖ heatmap 500 x 500 (median): {heat:.2f} ms   (goal <= 30 ms)")
    if "--with-tests" in argv:
        print(f"whole test command, main pass (python3 tools/course.py test -q): {bench_test_command():.1f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
