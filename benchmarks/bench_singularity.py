"""Benchmarks of notebook 05's code: singularity measures over a grid, the ellipse explorer's callback.

Run: ``python3 tools/course.py bench`` (all benchmarks) or ``.venv/bin/python benchmarks/bench_singularity.py``.

Figures are medians over repeats measured in this one run, and ratios between them (these machines
are noisy; ratios vary less than absolute numbers).

* Measures: manipulability, condition number and σ_min of the 2-link arm on a 500 x 500 grid,
  one vectorized call each (Jacobians included), against a Python loop of ``np.linalg.svd`` per
  configuration (timed on 5 000 configurations and scaled to the grid).
* Explorer: one slider move of :class:`ikcourse.widgets.ellipse.EllipseExplorer` (artists updated
  in place and blitted over the cached background, frame encoded), against a full Agg re-render.
"""

from __future__ import annotations


import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from ikcourse import PlanarArm  # noqa: E402
from ikcourse.singularity import condition_number, manipulability, smallest_singular_value  # noqa: E402
from ikcourse.widgets.ellipse import EllipseExplorer  # noqa: E402
from timing import median_ms  # noqa: E402  (benchmarks/timing.py)


def bench_measures(repeats: int = 5) -> None:
    arm = PlanarArm([2.0, 1.0])
    g = np.linspace(-np.pi, np.pi, 500)
    q = np.stack(np.meshgrid(g, g), axis=-1)
    loop_q = q.reshape(-1, 2)[:5000]

    def loop():
        for qi in loop_q:
            s = np.linalg.svd(arm.jacobian(qi), compute_uv=False)
            _ = s.prod(), s[0] / s[-1], s[-1]

    loop_ms = median_ms(loop, 3) * q.size / 2 / len(loop_q)
    print("singularity measures, 2-link arm, 500 x 500 grid (Jacobians included):")
    for f in (manipulability, condition_number, smallest_singular_value):
        ms = median_ms(lambda: f(arm.jacobian(q)), repeats)
        print(f"  {f.__name__:<24} {ms:8.1f} ms   (Python loop, all three: ~{loop_ms:7.0f} ms; "
              f"{loop_ms / ms:5.0f}x)")


def bench_explorer(repeats: int = 40) -> None:
    ex = EllipseExplorer(PlanarArm([2.0, 1.0]))
    ex.figure.canvas.draw()
    ex.figure.canvas.syncing_data_url = False
    angles = iter(np.linspace(-170, 170, 10 * repeats))

    def move():
        ex.sliders[1].value = float(next(angles))
        ex.figure.canvas.draw()

    update_ms = median_ms(lambda: setattr(ex.sliders[1], "value", float(next(angles))), repeats)
    total_ms = median_ms(move, repeats)
    print(f"ellipse explorer: slider move (blitted) {update_ms:.1f} ms, with a full Agg redraw "
          f"{total_ms:.1f} ms ({update_ms / total_ms:.2f} x)")


if __name__ == "__main__":
    bench_measures()
    bench_explorer()
