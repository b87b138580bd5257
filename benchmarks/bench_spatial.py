"""Benchmarks of the spatial arm (notebook 09): batched FK and Jacobian, all IK branches, the explorer.

Run: ``python3 tools/course.py bench`` (all benchmarks) or ``.venv/bin/python benchmarks/bench_spatial.py``.

Medians over repeats measured in this one run, and ratios between them (these machines are noisy).

* FK and the 6 x 6 Jacobian of 10,000 PUMA configurations in one call, against a Python loop of
  single-configuration calls. Goal: the batched call ≥ 20 x faster per configuration.
* All branches of one pose: Newton from 200 seeded starts plus clustering (what notebook 09 does),
  against the closed form for the same pose. Goal: the numerical search ≤ 0.5 s.
* Explorer: one slider move of :class:`ikcourse.widgets.spatial.SpatialExplorer` (3-D arm and
  tool frame moved and blitted). Goal ≤ 30 ms.
"""

from __future__ import annotations


import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from ikcourse.solvers import solve  # noqa: E402
from ikcourse.spatial import distinct_solutions, pose_vector, puma560, puma_closed_form  # noqa: E402
from ikcourse.widgets.spatial import SpatialExplorer  # noqa: E402
from timing import median_ms  # noqa: E402  (benchmarks/timing.py)


def main() -> None:
    arm = puma560()
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (10_000, 6))
    few = q[:200]

    fk_batch = median_ms(lambda: arm.fk(q), 7) / len(q)
    fk_loop = median_ms(lambda: [arm.fk(x) for x in few], 5) / len(few)
    jac_batch = median_ms(lambda: arm.jacobian(q), 7) / len(q)
    jac_loop = median_ms(lambda: [arm.jacobian(x) for x in few], 5) / len(few)
    print("spatial arm (PUMA 560), per configuration:")
    print(f"  FK        batched {1e3 * fk_batch:7.2f} us   loop {1e3 * fk_loop:7.2f} us   "
          f"ratio {fk_loop / fk_batch:5.0f} x")
    print(f"  Jacobian  batched {1e3 * jac_batch:7.2f} us   loop {1e3 * jac_loop:7.2f} us   "
          f"ratio {jac_loop / jac_batch:5.0f} x")

    T = arm.fk(np.radians([20.0, -35.0, 15.0, 40.0, 60.0, -30.0]))
    q0 = np.random.default_rng(9).uniform(-np.pi, np.pi, (200, 6))

    def numerical():
        res = solve(arm, pose_vector(T), q0, tol=1e-10, max_iter=100)
        return distinct_solutions(res.q[res.success])

    n_branches = len(numerical())
    t_num = median_ms(numerical, 5)
    t_closed = median_ms(lambda: puma_closed_form(arm, T), 20)
    print(f"all branches of one pose: Newton from 200 starts + clustering {t_num:7.1f} ms "
          f"({n_branches} branches); closed form {t_closed:6.2f} ms; ratio {t_num / t_closed:5.0f} x")

    ex = SpatialExplorer(arm)
    ex.figure.canvas.draw()
    ex.figure.canvas.syncing_data_url = False
    angles = iter(np.linspace(-170, 170, 400))

    def move():
        # the whole callback: artists moved, background restored, arm re-rendered and blitted
        # (ipympl's blit encodes the changed pixels for the browser)
        ex.sliders[0].value = float(next(angles))

    move()   # warm up
    print(f"SpatialExplorer slider move (blitted): {median_ms(move, 60):6.1f} ms")


if __name__ == "__main__":
    main()
