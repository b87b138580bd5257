"""Benchmarks of notebook 06: batched Newton-Raphson, the ‖F‖ heatmap, the basins map.

Run: ``.venv/bin/python benchmarks/bench_newton.py`` (or ``bash tools/course bench``).

Figures are medians over repeats measured in this one run, and ratios between them, because
these machines are noisy (2 shared cores); absolute numbers vary from run to run, ratios less.

* Batched Newton, 3-link pose task (L = 2, 1, 1), 10⁵ random reachable targets, one
  :func:`ikcourse.solve` call; starts within ±0.3 rad of a solution (a robot tracking a path)
  and, harder, from the lecture's fixed start (π/3, π/6, π/6). µs per target; goal ≤ 8 µs.
  Against it, in the same run, a Python loop calling ``solve`` once per target (on a 2 000-target
  subset, per target).
* Gauss elimination against the explicit inverse: 10⁵ stacked 3×3 systems.
* ‖F‖ heatmap: :func:`ikcourse.landscape.residual_landscape`, 500 x 500 grid. Goal ≤ 30 ms.
* Basins of attraction: ``solve`` from every start of a 400 x 400 grid, ``max_iter=30``, 2-link
  arm. Goal ≤ 1 s.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from ikcourse import PlanarArm, solve
from ikcourse.landscape import residual_landscape


def median_s(fn, repeats: int) -> float:
    fn()  # warm up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def bench_batched(n_targets: int = 100_000, n_loop: int = 2_000, repeats: int = 5) -> dict:
    arm = PlanarArm([2.0, 1.0, 1.0])
    rng = np.random.default_rng(0)
    q_true = rng.uniform(-np.pi, np.pi, (n_targets, 3))
    targets = arm.pose(q_true)
    near = q_true + rng.uniform(-0.3, 0.3, q_true.shape)
    lecture = np.array([np.pi / 3, np.pi / 6, np.pi / 6])
    out = {}
    for name, starts in (("near", near), ("lecture start", lecture)):
        res = solve(arm, targets, starts)
        t = median_s(lambda: solve(arm, targets, starts), repeats)
        out[name] = dict(us=1e6 * t / n_targets, success=float(res.success.mean()),
                         median_iter=float(np.median(res.iterations[res.success])))

    def loop():
        for i in range(n_loop):
            solve(arm, targets[i], near[i])

    out["loop"] = 1e6 * median_s(loop, max(1, repeats // 2)) / n_loop
    return out


def bench_gauss_vs_inverse(n: int = 100_000, repeats: int = 7) -> tuple[float, float]:
    arm = PlanarArm([2.0, 1.0, 1.0])
    J = arm.jacobian(np.random.default_rng(0).uniform(-np.pi, np.pi, (n, 3)), "pose")
    F = np.random.default_rng(1).normal(size=(n, 3, 1))
    return (1e3 * median_s(lambda: np.linalg.solve(J, F), repeats),
            1e3 * median_s(lambda: np.linalg.inv(J) @ F, repeats))


def bench_heatmap(repeats: int = 15) -> float:
    arm = PlanarArm([2.0, 1.0])
    return 1e3 * median_s(lambda: residual_landscape(arm, [1.0, 2.0], resolution=500), repeats)


def bench_basins(size: int = 400, max_iter: int = 30, repeats: int = 3) -> tuple[float, float]:
    arm = PlanarArm([2.0, 1.0])
    grid = np.linspace(-np.pi, np.pi, size)
    starts = np.stack(np.meshgrid(grid, grid), axis=-1)
    res = solve(arm, [1.0, 2.0], starts, max_iter=max_iter)
    return median_s(lambda: solve(arm, [1.0, 2.0], starts, max_iter=max_iter), repeats), \
        float(res.success.mean())


def main(argv: list[str]) -> None:
    b = bench_batched()
    print("Batched Newton, 3-link pose task, 10^5 random reachable targets (median):")
    for name in ("near", "lecture start"):
        r = b[name]
        print(f"  starts {name:>13}: {r['us']:6.2f} µs/target   (goal <= 8 µs; converged "
              f"{r['success']:.2%}, median {r['median_iter']:.0f} iterations)")
    print(f"  loop over targets  : {b['loop']:6.1f} µs/target   (one solve() per target, 2000 targets)")
    print(f"  batched speed-up   : {b['loop'] / b['near']['us']:6.1f} x")
    g, inv = bench_gauss_vs_inverse()
    print(f"10^5 stacked 3x3 systems: np.linalg.solve {g:.1f} ms, inv(J) @ F {inv:.1f} ms "
          f"(inverse / solve = {inv / g:.2f})")
    print(f"‖F‖ heatmap 500 x 500 (median): {bench_heatmap():.2f} ms   (goal <= 30 ms)")
    t, ok = bench_basins()
    print(f"basins 400 x 400 starts x 30 iterations (median): {1e3 * t:.0f} ms   (goal <= 1000 ms; "
          f"{ok:.1%} converged)")


if __name__ == "__main__":
    main(sys.argv[1:])
